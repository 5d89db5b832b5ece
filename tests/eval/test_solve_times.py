"""Solve-time reporting of self-timing policies (the ``mpc`` baseline): summary, report line,
and that results.json stays free of timings (same evaluation, same bytes)."""

from __future__ import annotations

import json

import eval_helpers  # noqa: F401  (puts the repository on sys.path)
import numpy as np
import pytest

from eval.evaluate import evaluate, solve_time_summary
from eval.policies import resolve_policy
from eval.report import write_report


def test_solve_time_summary() -> None:
    t = [(0.001, 10)] * 99 + [(0.101, 10)]  # 99 calls of 1 ms and one of 101 ms, 10 vehicles each
    s = solve_time_summary(t)
    assert s["steps"] == 100 and s["vehicles_mean"] == 10
    assert s["mean_ms"] == pytest.approx(2.0)
    assert s["p99_ms"] == pytest.approx(np.percentile([1.0] * 99 + [101.0], 99))
    assert s["per_vehicle_step_ms"] == pytest.approx(0.2)


def test_mpc_solve_time_in_report_not_in_results(tmp_path) -> None:
    specs = [resolve_policy("lyapunov"), resolve_policy("mpc")]
    ev = evaluate(specs, [3], ["line", "circle"], episodes=2, episode_s=3.0, progress=False)
    assert set(ev.solve_times) == {"mpc"}  # lyapunov does not time itself
    st = ev.solve_times["mpc"]
    assert st["steps"] == 2 * 30 and st["vehicles_mean"] == 2  # 2 trajectories x 30 control steps, 2 envs
    assert 0 < st["mean_ms"] and 0 < st["p99_ms"]
    write_report(ev, tmp_path)
    md = (tmp_path / "report.md").read_text()
    assert "Solve time of `mpc` per control step" in md and "p99" in md
    res = (tmp_path / "results.json").read_text()
    assert "solve" not in res and "mpc" in {r["policy"] for r in json.loads(res)["results"]}
