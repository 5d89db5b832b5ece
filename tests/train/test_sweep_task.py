"""Benchmark tasks in sweep files: ``{task: NAME}`` trains as ``python -m train --task NAME`` and is
evaluated (trials and classical baselines) on the task's protocol (no Ray needed)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import gymnasium as gym
import pytest

from asv_gym.envs.vector import ASVTrackingVectorEnv
from asv_gym.tasks import task_env_id
from train import aggregate as A
from train import config as C
from train import sweep as S
from train import sweep_report as R
from train import sweep_spec as SP


def _env_config(env_kwargs: dict[str, Any]) -> Any:
    env = ASVTrackingVectorEnv(1, **C.build_env_kwargs(env_kwargs))
    cfg = env.config
    env.close()
    return cfg


def _train_task_cfg(monkeypatch, argv: list[str]) -> dict[str, Any]:
    """The config ``python -m train ARGV`` would train with (the trainer replaced by a recorder)."""
    import train.__main__ as M
    import train.trainer

    seen: dict[str, Any] = {}
    monkeypatch.setattr(train.trainer, "train", lambda cfg, out, **kw: seen.update(cfg=cfg))
    assert M.main(argv) == 0
    return seen["cfg"]


def test_task_entry_trains_as_train_task_and_on_the_task_env(monkeypatch, tmp_path: Path) -> None:
    spec = SP.parse_sweep({"algos": ["ppo"], "seeds": [3], "tasks": [{"task": "line"}], "timesteps": 128})
    (trial,) = SP.build_trials(spec)
    assert trial["id"] == "ppo__line__s3" and trial["benchmark"] == "line"
    cfg = _train_task_cfg(monkeypatch, ["--algo", "ppo", "--task", "line", "--timesteps", "128", "--seed", "3",
                                        "--out", str(tmp_path / "run")])
    assert trial["config"] == cfg
    env = gym.make(task_env_id("line"))  # the env python -m eval --tasks line and the task id build
    assert _env_config(trial["config"]["env_kwargs"]) == env.unwrapped.config
    env.close()


def test_task_entry_keeps_interface_overrides() -> None:
    spec = SP.parse_sweep({"algos": ["ppo"], "tasks": [
        {"task": "realistic", "name": "real_int", "env_kwargs": {"observation_memory": "integral"}}]})
    (trial,) = SP.build_trials(spec)
    kw = trial["config"]["env_kwargs"]
    assert trial["task"] == "real_int" and trial["benchmark"] == "realistic"
    assert kw["observation_memory"] == "integral" and kw["sensors"] == "rtk" and kw["sea_state"] == [3, 4, 5]


@pytest.mark.parametrize("entry, words", [
    ({"task": "nope"}, ["'nope'", "unknown task", "realistic"]),
    ({"task": "paper"}, ["'paper'", "reset options", "line"]),
    ({"task": "line", "env_kwargs": {"current_m_s": 0.3}}, ["current_m_s", "observation_memory", "n_preview"]),
    ({"task": "line", "env_kwargs": {"env_version": 2}}, ["env_version", "preview_dt_s"]),
])
def test_bad_task_entries_are_refused(entry: dict[str, Any], words: list[str], tmp_path: Path, capsys) -> None:
    with pytest.raises(SP.SweepError) as e:
        SP.parse_sweep({"algos": ["ppo"], "tasks": [entry]})
    for w in words:
        assert w in str(e.value)
    path = tmp_path / "sweep.yaml"
    path.write_text(json.dumps({"algos": ["ppo"], "tasks": [entry]}))  # JSON is YAML
    with pytest.raises(SystemExit) as ex:
        S.main([str(path), "--out", str(tmp_path / "out")])
    assert ex.value.code == 2 and words[0] in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_run_trial_evaluates_on_its_benchmark_task(monkeypatch, tmp_path: Path) -> None:
    import train.trainer

    def fake_train(cfg: dict[str, Any], out: Path, **kw: Any) -> None:
        out.mkdir(parents=True, exist_ok=True)
        (out / "run_state.json").write_text(json.dumps({"status": "finished", "num_timesteps": cfg["n_timesteps"]}))

    seen: list[Any] = []
    monkeypatch.setattr(train.trainer, "train", fake_train)
    monkeypatch.setattr(S, "heldout_evaluation", lambda folder, cfg, n, off, task=None: seen.append(task) or {})
    (trial,) = SP.build_trials(SP.parse_sweep({"algos": ["ppo"], "tasks": [{"task": "realistic"}], "timesteps": 64}))
    r = S.run_trial(trial, str(tmp_path))
    assert seen == ["realistic"] and r["benchmark"] == "realistic"
    assert json.loads((tmp_path / "trials" / trial["id"] / "result.json").read_text())["benchmark"] == "realistic"


def test_heldout_evaluation_and_classical_baselines_use_the_task() -> None:
    from eval.evaluate import evaluate
    from eval.policies import baseline_spec

    h = S.evaluate_heldout(baseline_spec("lyapunov"), {"env_kwargs": {}}, 1, 0, "realistic")
    # every (sea state, trajectory) of the task, in its env: sensors, current, wind, faults
    assert h["sea_states"] == [3, 4, 5] and h["trajectories"] == ["line", "random"] and h["task"]["name"] == "realistic"
    assert h["env_kwargs"]["sensors"] == "rtk" and h["env_kwargs"]["current_m_s"] == [0.1, 0.5]
    assert h["env_kwargs"]["wind_m_s"] == "sea" and "actuator_faults" in h["env_kwargs"]
    assert h["headline_metric"] == "steady_rms_error_m" and len(h["headline"]) == 6
    assert h["headline"] != h["rms_error_m"]  # the steady-state window, not the whole episode
    # the report's baselines on the same protocol: a deterministic baseline scores what the trial scored
    results = [{"task": "realistic", "agent": "lyap", "env_kwargs": {}, "heldout": h}]
    assert R.scores(results[0]) == h["headline"]
    classical = R.classical_heldout(results, ("lyapunov", "los_pid"))
    assert classical["realistic"]["lyapunov"] == h["headline"]
    plain = evaluate([baseline_spec("los_pid")], [3], ["line"], 1, 0, 120.0, progress=False)
    assert classical["realistic"]["los_pid"][0] != plain.records[0]["per_episode"]["steady_rms_error_m"][0]
    # the report aggregates the headline across seeds, against the baselines on the same protocol
    runs = [{**results[0], "id": f"lyap__realistic__s{k}", "algo": "ppo", "seed": k, "num_timesteps": 1,
             "generation": 0, "resumed": False, "host": "h", "train_s": 0.0, "eval_s": 0.0,
             "validation": {"timesteps": [], "rms_error_m": [], "mean_reward": []}} for k in (0, 1)]
    s = R.summarize(runs, 200, classical)
    assert s["aggregate"]["lyap"]["iqm"] == pytest.approx(A.iqm(h["headline"] * 2))
    assert "steady_rms_error_m" in s["metric"]
    poi = {p["y"]: p["p"] for p in s["probability_of_improvement_over_classical"]}
    assert poi["lyapunov"] == 0.5 and set(poi) == {"lyapunov", "los_pid"}  # a tie with itself


def test_the_documented_task_sweep_parses() -> None:
    import re

    import yaml

    text = (Path(__file__).resolve().parents[2] / "docs" / "training.md").read_text()
    block = next(b for b in re.findall(r"```yaml\n(.*?)```", text, re.S) if "task: realistic" in b)
    spec = SP.parse_sweep(yaml.safe_load(block))
    assert spec["benchmarks"] == {"realistic": "realistic", "line_int": "line"}
    assert spec["tasks"]["line_int"] == {"observation_memory": "integral"}


def test_tune_refuses_a_benchmark_task_entry(tmp_path: Path) -> None:
    import argparse

    from train import tune as T

    path = tmp_path / "s.yaml"
    path.write_text("algos: [ppo]\ntasks: [{task: line}, {name: line3, env_kwargs: {sea_state: 3}}]\n")
    args = argparse.Namespace(task="line", tasks=str(path), sea_states=None, trajectories=None)
    with pytest.raises(T.TuneError, match="benchmark task entry.*valid: line3"):
        T.resolve_task(args)
    assert T.resolve_task(argparse.Namespace(**{**vars(args), "task": "line3"})) == ("line3", {"sea_state": 3})


def test_an_episode_that_left_the_track_scores_its_distance() -> None:
    assert R.censored([0.5, None, float("nan")], {"max_distance_m": 20.0}) == [0.5, 20.0, 20.0]
    assert R.censored([None], {}) == [50.0]  # the env's default max_distance_m
