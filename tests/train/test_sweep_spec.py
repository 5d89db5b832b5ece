"""The sweep file (``train.sweep_spec``): parsing and expansion into trials (no Ray needed)."""

from __future__ import annotations

from train_helpers import PPO_STEPS, REPO, TINY, tiny_sweep

from train import sweep_spec as SP


def test_trials_are_the_grid_with_resolved_configs() -> None:
    spec = SP.parse_sweep(tiny_sweep())
    trials = SP.build_trials(spec)
    assert [t["id"] for t in trials] == ["ppo__line3__s0", "ppo__line3__s1", "sac__line3__s0", "sac__line3__s1"]
    t = trials[1]
    assert t["config"]["seed"] == 1 and t["config"]["n_timesteps"] == PPO_STEPS
    assert t["config"]["env_kwargs"]["sea_state"] == 3 and t["config"]["env_kwargs"]["episode_s"] == 10.0
    assert t["config"]["policy_kwargs"] == TINY["ppo"]["policy_kwargs"]
    # a default task name comes from its kwargs, so reordering tasks keeps trial ids
    assert SP.parse_sweep({"algos": ["ppo"], "tasks": [{"env_kwargs": {"sea_state": 2, "trajectory": "circle"}}]}
                         )["tasks"].keys() == {SP._task_name({"sea_state": 2, "trajectory": "circle"})}


def test_shipped_example_sweep_resolves() -> None:
    spec = SP.load_sweep(REPO / "train" / "sweeps" / "ppo_vs_sac.yaml")
    trials = SP.build_trials(spec)
    assert len(trials) == 2 * 5 * 3 and len({t["id"] for t in trials}) == 30
    assert {t["config"]["n_timesteps"] for t in trials if t["algo"] == "ppo"} == {3_000_000}  # from train/configs


def test_the_v2_study_sweep_trains_what_the_documented_commands_train() -> None:
    """``train/sweeps/v2_study.yaml``: 4 agents x 5 seeds, each trial's config the one
    ``python -m train --algo A --config train/configs/<A>_residual_v2.yaml --seed S`` resolves."""
    from train import config as C
    from train.sweep_spec import build_trials, load_sweep

    spec = load_sweep(REPO / "train" / "sweeps" / "v2_study.yaml")
    trials = build_trials(spec)
    assert sorted({t["algo"] for t in trials}) == ["ppo", "ppo_lstm", "sac", "tqc"] and len(trials) == 20
    for t in trials:
        a = spec["agents"][t["agent"]]
        assert a["config"].rsplit("/", 1)[-1] == f"{t['agent'].replace('_tuned', '')}_residual_v2.yaml"
        assert t["config"] == C.resolve(a["algo"], a["config"], {"seed": t["seed"]})
        assert t["config"]["env_version"] == 2 and t["config"]["residual"] == {"base": "los_pid", "scale": 0.25}
