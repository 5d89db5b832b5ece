"""The sweep report against the classical baselines: P(run beats baseline), performance profiles, and
the baselines' held-out scores on the agents' seeds."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from train_helpers import REPO  # noqa: F401  (repo on sys.path)

from asv_gym import seeds as S
from train import sweep_report as SR


def _result(agent: str, task: str, seed: int, rms: list[float]) -> dict:
    h = {"sea_states": [3], "trajectories": ["line"], "episodes": len(rms), "seed_offset": 0,
         "seeds": S.test_seeds(len(rms)), "rms_error_m": rms}
    return {"id": f"{agent}-{task}-{seed}", "agent": agent, "algo": agent, "task": task, "seed": seed,
            "num_timesteps": 10, "generation": 0, "resumed": False, "host": "h", "train_s": 1.0, "eval_s": 1.0,
            "env_kwargs": {"episode_s": 10.0}, "validation": {"timesteps": [], "rms_error_m": []}, "heldout": h}


def test_probability_over_classical_and_profiles_by_hand() -> None:
    # task a: ppo runs 1.0, 3.0 against lyapunov 2.0 -> 1/2; task b: runs 0.5, 0.7 against 1.0 -> 1
    results = [_result("ppo", "a", 0, [1.0, 1.0]), _result("ppo", "a", 1, [3.0, 3.0]),
               _result("ppo", "b", 0, [0.5, 0.5]), _result("ppo", "b", 1, [0.6, 0.8])]
    classical = {"a": {"lyapunov": [2.0, 2.0]}, "b": {"lyapunov": [1.5, 0.5]}}
    s = SR.summarize(results, 200, classical)
    (p,) = s["probability_of_improvement_over_classical"]
    assert (p["x"], p["y"], p["tasks"]) == ("ppo", "lyapunov", ["a", "b"]) and p["p"] == pytest.approx(0.75)
    assert p["ci95"][0] <= 0.75 <= p["ci95"][1]
    pp = s["performance_profile"]
    taus = np.array(pp["taus_m"])
    assert taus[0] == pytest.approx(0.9 * 0.5) and taus[-1] == pytest.approx(1.1 * 3.0)
    k = int(np.searchsorted(taus, 1.2))  # first tau above 1.2: ppo a {1.0} of 2 below, b both -> (1/2 + 1) / 2
    assert pp["profiles"]["ppo"]["profile"][k] == pytest.approx(0.75)
    assert pp["profiles"]["lyapunov"]["profile"][k] == pytest.approx(0.5)  # b's 1.0 < tau, a's 2.0 not
    assert pp["profiles"]["lyapunov"]["classical"] and not pp["profiles"]["ppo"]["classical"]
    assert "probability_of_improvement_over_classical" not in SR.summarize(results, 200)
    json.dumps(s, allow_nan=False)


def test_classical_heldout_runs_on_the_agents_seeds_and_the_report_shows_it(tmp_path: Path) -> None:
    from eval.evaluate import evaluate
    from eval.policies import baseline_spec

    res = [_result("ppo", "line3", k, [0.5 + k, 0.6 + k]) for k in (0, 1)]
    got = SR.classical_heldout(res, ("lyapunov",))
    ev = evaluate([baseline_spec("lyapunov")], [3], ["line"], 2, 0, 10.0, progress=False)
    assert got["line3"]["lyapunov"] == ev.records[0]["per_episode"]["rms_error_m"]
    for r in res:
        folder = tmp_path / "trials" / r["id"]
        folder.mkdir(parents=True)
        (folder / "result.json").write_text(json.dumps(r))
    paths = SR.write_sweep_report(tmp_path, n_resamples=200, classical=("lyapunov",))
    md = paths["markdown"].read_text()
    assert "Against the classical baselines" in md and "profile.png" in md
    assert (tmp_path / "report" / "profile.png").stat().st_size > 0
