"""Rollouts, paired seeds, determinism and the report files (tiny in-test policies)."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
from eval_helpers import SMALL, ConstantPolicy, TinyPolicy, tiny_specs

from asv_gym import seeds as S
from eval.evaluate import evaluate
from eval.report import results_json, write_report
from eval.rollout import make_env, run_episodes


def test_rollout_is_one_batched_predict_per_step_and_passes_state_back() -> None:
    env = make_env(4, 3, "line", 5.0)
    pol = TinyPolicy()
    ro = run_episodes(env, pol, S.test_seeds(4))
    steps = env.config.episode_steps
    assert pol.calls == steps and pol.max_batch == 4 and pol.state_errors == 0
    assert ro["tracking_error"].shape == (steps + 1, 4)
    assert (ro.length == steps + 1).all() and not ro.terminated.any()
    np.testing.assert_allclose(ro.time[:3], [0.0, 0.1, 0.2])
    assert np.isfinite(ro["x"]).all()


def test_terminated_episodes_are_nan_padded_and_the_rest_keep_running() -> None:
    # full rudder with a 3 m distance limit: the episodes end early, at different steps
    env = make_env(3, 2, "line", 30.0, max_distance_m=6.0)
    ro = run_episodes(env, ConstantPolicy((1.0,)), S.test_seeds(3))
    steps = env.config.episode_steps
    assert ro.terminated.all() and (ro.length < steps + 1).all()
    for i, n in enumerate(ro.length):
        assert np.isfinite(ro["tracking_error"][:n, i]).all()
        assert np.isnan(ro["tracking_error"][n:, i]).all()
        assert ro["tracking_error"][n - 1, i] > 6.0


def test_every_policy_sees_the_same_seeds_and_initial_conditions(small_report) -> None:
    ev, out = small_report
    res = json.loads((out / "results.json").read_text())
    seeds = S.test_seeds(SMALL["episodes"], SMALL["seed_offset"])
    assert res["config"]["seeds"] == seeds
    recs = res["results"]
    assert {r["policy"] for r in recs} == {"lyapunov", "tiny_soft", "straight_thrust"}
    assert all(r["seeds"] == seeds for r in recs)
    init = [np.array(r["per_episode"]["initial_state"]) for r in recs]
    for a in init[1:]:
        np.testing.assert_array_equal(a, init[0])  # rudder and rudder_thrust envs alike
    assert len({tuple(row) for row in init[0]}) == len(seeds)  # episodes differ from each other
    hs = [r["per_episode"]["hs_m"] for r in recs]
    assert all(h == hs[0] for h in hs)
    assert {r["policy"]: r["action_mode"] for r in recs}["straight_thrust"] == "rudder_thrust"


def test_record_keys_and_paired_comparison(small_report) -> None:
    ev, _ = small_report
    keys = {"policy", "sea_state", "trajectory", "episodes", "rms_error_m", "rms_error_ci95", "mean_abs_error_m",
            "median_error_m", "p95_error_m", "max_error_m", "within_0_5m", "convergence_time_s",
            "steering_effort_rad", "steering_rate_rad", "rms_cross_track_m", "iqm_rms_error_m", "p_beats_lyapunov",
            "seeds"}
    by = {r["policy"]: r for r in ev.records}
    for r in ev.records:
        assert keys <= set(r)
        lo, hi = r["rms_error_ci95"]
        assert lo <= r["rms_error_m"] <= hi
        assert 0.0 <= r["within_0_5m"] <= 1.0
        assert 0.0 <= r["convergence_time_s"] <= SMALL["episode_s"]
    assert by["lyapunov"]["p_beats_lyapunov"] is None
    a = np.array(by["tiny_soft"]["per_episode"]["rms_error_m"])
    b = np.array(by["lyapunov"]["per_episode"]["rms_error_m"])
    expected = np.mean(np.where(a < b, 1.0, np.where(a == b, 0.5, 0.0)))
    assert by["tiny_soft"]["p_beats_lyapunov"] == expected
    assert by["straight_thrust"]["steering_effort_rad"] == 0.0 and by["straight_thrust"]["steering_rate_rad"] == 0.0


def test_same_arguments_give_identical_results_json(small_report, tmp_path: Path) -> None:
    ev, out = small_report
    ev2 = evaluate(tiny_specs(), progress=False, **SMALL)
    write_report(ev2, tmp_path)
    assert (tmp_path / "results.json").read_bytes() == (out / "results.json").read_bytes()
    assert results_json(ev2) == results_json(ev)
    assert "wall" not in (out / "results.json").read_text().lower()
    ev3 = evaluate(tiny_specs(), progress=False, **{**SMALL, "seed_offset": 6})
    assert results_json(ev3) != results_json(ev)


def test_report_images_exist_and_html_inlines_them(small_report) -> None:
    _, out = small_report
    pngs = sorted(p.name for p in out.glob("*.png"))
    assert {"rms_vs_sea_state.png", "episode.png", "histogram_3_line.png"} <= set(pngs)
    for name in pngs:
        data = (out / name).read_bytes()
        assert len(data) > 5000 and data[:8] == b"\x89PNG\r\n\x1a\n"
    md = (out / "report.md").read_text()
    for name in pngs:
        assert f"]({name})" in md
    assert "cannot control its progress" in md and "RMS cross-track" in md
    html = (out / "report.html").read_text()
    assert html.count('src="data:image/png;base64,') == len(pngs)
    assert not re.search(r'src="[^"]*\.png"', html)
