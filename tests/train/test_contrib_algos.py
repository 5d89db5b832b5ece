"""sb3-contrib's RecurrentPPO (``--algo ppo_lstm``) and TQC (``--algo tqc``) through the trainer, the
export and the evaluation, and their config checks."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from train_helpers import tiny_config

from train import ALGO_NAMES
from train import config as C


@pytest.fixture(scope="module")
def contrib_runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """One tiny finished residual run per added algorithm (trained in-process, seconds)."""
    from train.trainer import train

    runs = {}
    for algo in ("ppo_lstm", "tqc"):
        out = tmp_path_factory.mktemp(f"run_{algo}")
        cfg = tiny_config(algo, residual={"base": "los_pid", "scale": 0.25}, env_version=2)
        train(cfg, out, progress=False, argv=["--algo", algo], args={"algo": algo})
        runs[algo] = out
    return runs


def test_the_cli_names_are_the_config_algorithms() -> None:
    assert set(ALGO_NAMES) == set(C.ALGOS) == set(C.FAMILY) == set(C.POLICY_NAME)


@pytest.mark.parametrize("algo", ["ppo_lstm", "tqc"])
def test_a_run_trains_validates_and_exports(contrib_runs: dict[str, Path], algo: str) -> None:
    out = contrib_runs[algo]
    state = json.loads((out / "run_state.json").read_text())
    assert state["status"] == "finished"
    meta = json.loads((out / "export/policy.json").read_text())
    assert meta["algo"] == algo and meta["training"]["trained"] and meta["env_id"] == "ASVTracking-v2"
    assert ("lstm" in meta["architecture"]) == (algo == "ppo_lstm")
    assert meta["residual"] == {"base": "los_pid", "scale": 0.25}
    with np.load(out / "eval/evaluations.npz") as z:
        assert len(z["timesteps"]) >= 1 and np.all(np.isfinite(z["rms_tracking_error"]))


def test_the_evaluation_runs_the_recurrent_agent_as_sb3_does(contrib_runs: dict[str, Path]) -> None:
    """An eval rollout of the exported residual ppo_lstm equals stepping the env with LOS-PID plus
    0.25 x the sb3-contrib model's own ``predict`` (its LSTM state carried, VecNormalize applied)."""
    from sb3_contrib import RecurrentPPO

    import baselines
    from asv_gym.envs.vector import ASVTrackingVectorEnv
    from asv_gym.policy.residual import compose
    from eval.policies import run_folder_spec
    from train.common import custom_objects

    out = contrib_runs["ppo_lstm"]
    cfg = C.load_yaml(out / "config.yaml")
    model = RecurrentPPO.load(out / "model.zip", device="cpu", custom_objects=custom_objects(cfg))
    spec = run_folder_spec(out, "lstm")  # the run's export, rebuilt as eval rebuilds it
    kwargs = {**C.env_kwargs_of(cfg), "episode_s": 6.0}
    env_a, env_b = ASVTrackingVectorEnv(2, **kwargs), ASVTrackingVectorEnv(2, **kwargs)
    pol = spec.build(env_a)
    from asv_gym.policy.loader import load_policy

    exported = load_policy(out / "export")  # its VecNormalize statistics (the run's vecnormalize.npz)
    base = baselines.make("los_pid", env_b)
    obs_a, _ = env_a.reset(seed=[5, 6])
    obs_b, _ = env_b.reset(seed=[5, 6])
    start = np.ones(2, dtype=bool)
    state, sb3_state, base_state = None, None, None
    moved = 0.0
    for _ in range(40):
        action, state = pol.predict(obs_a, state=state, episode_start=start)
        base_action, base_state = base.predict(obs_b, base_state, start)
        agent, sb3_state = model.predict(exported.normalize(obs_b), state=sb3_state, episode_start=start,
                                         deterministic=True)
        expected = compose(base_action, agent, 0.25)
        np.testing.assert_allclose(action, expected, atol=2e-6)
        moved = max(moved, float(np.abs(agent).max()))
        start[:] = False
        obs_a, *_ = env_a.step(action)
        obs_b, *_ = env_b.step(expected)
    assert moved > 0  # the agent's correction is not zero
    env_a.close()
    env_b.close()


def test_contrib_config_checks() -> None:
    with pytest.raises(C.ConfigError, match="ppo_lstm trains 'MlpLstmPolicy' only"):
        C.resolve("ppo_lstm", None, {"policy": "MlpPolicy"})
    with pytest.raises(C.ConfigError, match="caps .* is for sac"):
        C.resolve("tqc", None, {"caps": {"temporal": 1.0, "spatial": 0.1, "sigma": 0.05}})
    with pytest.raises(C.ConfigError, match="tqc would never train"):
        C.resolve("tqc", None, {"n_timesteps": 100, "learning_starts": 1000})
    with pytest.raises(C.ConfigError, match="net_arch .* keys \\('pi', 'vf'\\)"):
        C.resolve("ppo_lstm", None, {"policy_kwargs": {"net_arch": {"qf": [8]}}})
    assert C.normalize_kwargs(C.resolve("ppo_lstm"))["norm_reward"] is True
    assert C.normalize_kwargs(C.resolve("tqc"))["norm_reward"] is False
    assert C.rounded_target(C.resolve("ppo_lstm", None, {"n_timesteps": 5000}))[1] == 16 * 256
    with pytest.warns(C.ConfigWarning, match="n_steps for tqc is the n of n-step returns"):
        C.resolve("tqc", None, {"n_steps": 3})


@pytest.mark.parametrize("algo", ALGO_NAMES)
def test_every_tuning_space_gives_valid_configs(algo: str) -> None:
    from train.tune import DEFAULT_SPACES, check_space, check_space_configs

    check_space_configs(C.resolve(algo), check_space(DEFAULT_SPACES[algo]))
