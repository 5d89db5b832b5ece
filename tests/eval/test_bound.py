"""The bound in eval: ``oracle`` / ``mppi`` as policies, the bound and the normalised score
(0 = lyapunov, 1 = oracle) with a paired stratified bootstrap CI."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from eval_helpers import REPO  # noqa: F401  (puts the repo on sys.path)

from eval import metrics as M
from eval.evaluate import Evaluation, evaluate, leaderboard
from eval.policies import resolve_policy


def test_normalised_score_is_zero_at_lyapunov_one_at_the_bound() -> None:
    assert M.normalised_score(2.0, zero=2.0, one=0.5) == pytest.approx(0.0)
    assert M.normalised_score(0.5, zero=2.0, one=0.5) == pytest.approx(1.0)
    assert M.normalised_score(1.25, zero=2.0, one=0.5) == pytest.approx(0.5)
    assert M.normalised_score(3.5, zero=2.0, one=0.5) == pytest.approx(-1.0)  # worse than lyapunov
    assert np.isnan(M.normalised_score(1.0, zero=2.0, one=2.0))  # no room between the two


def test_paired_bootstrap_draws_one_episode_set_for_all_quantities() -> None:
    rng = np.random.default_rng(3)
    a = rng.normal(size=12)
    # b = a + 1 on every episode: paired, every resample's mean difference is exactly 1
    diff = lambda x: (x[..., 1, :].mean(-1) - x[..., 0, :].mean(-1))[..., None]  # noqa: E731
    v, lo, hi = M.paired_stratified_bootstrap([np.stack([a, a + 1.0])], diff, n_resamples=500)
    assert v[0] == pytest.approx(1.0) and lo[0] == pytest.approx(1.0) and hi[0] == pytest.approx(1.0)
    # an unpaired quantity spreads
    v, lo, hi = M.paired_stratified_bootstrap([np.stack([a, rng.normal(size=12)])], diff, n_resamples=500)
    assert hi[0] - lo[0] > 0.3


def test_paired_bootstrap_resamples_within_strata_and_keeps_singletons() -> None:
    mean = lambda x: x.mean(-1)  # noqa: E731
    # stratum 0 all 0, stratum 1 all 10: a within-stratum resample always has mean 5
    v, lo, hi = M.paired_stratified_bootstrap([np.zeros((1, 4)), np.full((1, 4), 10.0)], mean, n_resamples=300)
    assert (v[0], lo[0], hi[0]) == (5.0, 5.0, 5.0)
    # a one-episode stratum stays fixed; the other varies
    v, lo, hi = M.paired_stratified_bootstrap([np.array([[0.0, 2.0]]), np.array([[7.0]])], mean, n_resamples=300)
    assert v[0] == pytest.approx(3.0) and lo[0] == pytest.approx(7.0 / 3.0) and hi[0] == pytest.approx(3.0 + 2.0 / 3.0)
    with pytest.raises(ValueError, match="one row count"):
        M.paired_stratified_bootstrap([np.zeros((2, 3)), np.zeros((1, 3))], mean)


def _ev(values: dict[str, dict[tuple, list[float]]]) -> Evaluation:
    """An Evaluation of hand-set per-episode headline values (every metric the same numbers)."""
    from eval.evaluate import EPISODE_METRICS

    recs = []
    for name, per in values.items():
        for (sea, traj), v in per.items():
            recs.append({"policy": name, "sea_state": sea, "trajectory": traj, "episodes": len(v), "terminated": 0,
                         "per_episode": {m: list(v) for m in EPISODE_METRICS}})
    cfg = {"policies": [{"name": n} for n in values], "headline_metric": "steady_rms_error_m"}
    return Evaluation(cfg, recs, {}, {}, {}, (3, "line"), 0)


def test_leaderboard_bound_and_scores_by_hand() -> None:
    lyap = {(3, "line"): [1.0, 3.0], (4, "line"): [2.0, 2.0, 6.0]}  # mean 14 / 5 = 2.8
    orc = {(3, "line"): [0.2, 0.4], (4, "line"): [0.4, 0.2, 0.8]}  # mean 2.0 / 5 = 0.4
    pid = {(3, "line"): [0.5, 1.5], (4, "line"): [1.0, 2.0, 3.0]}  # mean 8.0 / 5 = 1.6
    lb = leaderboard(_ev({"lyapunov": lyap, "oracle": orc, "los_pid": pid}))
    bd = lb["bound"]
    assert bd["policy"] == "oracle" and bd["mean"] == pytest.approx(0.4) and bd["clairvoyant"]
    assert bd["ci95"] == lb["rows"]["oracle"]["steady_rms_error_m"]["ci95"]
    s = {n: lb["rows"][n]["normalised_score"] for n in ("lyapunov", "oracle", "los_pid")}
    assert s["lyapunov"]["mean"] == pytest.approx(0.0) and s["oracle"]["mean"] == pytest.approx(1.0)
    assert s["los_pid"]["mean"] == pytest.approx((2.8 - 1.6) / (2.8 - 0.4))
    assert s["lyapunov"]["ci95"] == pytest.approx([0.0, 0.0]) and s["oracle"]["ci95"] == pytest.approx([1.0, 1.0])
    lo, hi = s["los_pid"]["ci95"]
    assert lo < s["los_pid"]["mean"] < hi and hi - lo > 0.01
    json.dumps(lb, allow_nan=False)


def test_no_oracle_no_bound_keys() -> None:
    lb = leaderboard(_ev({"lyapunov": {(3, "line"): [1.0, 2.0]}, "los_pid": {(3, "line"): [0.5, 1.0]}}))
    assert "bound" not in lb and all("normalised_score" not in r for r in lb["rows"].values())


def test_planners_resolve_and_are_not_defaults() -> None:
    from eval.__main__ import DEFAULT_POLICIES

    orc, mppi = resolve_policy("oracle"), resolve_policy("mppi")
    assert orc.info == {"kind": "planner", "clairvoyant": True} and mppi.info["clairvoyant"] is False
    assert not {"oracle", "mppi"} & set(DEFAULT_POLICIES)


def test_evaluate_runs_the_oracle_on_a_task_and_reports_the_bound(tmp_path) -> None:
    """A small oracle (K = 8, H = 40) through evaluate on task ``line``'s env: it reads the eval env's
    state at every step, so it beats Lyapunov on the same seeds; the report states the bound."""
    import baselines
    from asv_gym.tasks import get_task
    from eval.report import write_report

    spec = resolve_policy("oracle")
    small = dataclasses.replace(spec, factory=lambda env: baselines.make("oracle", env, samples=8, horizon=40))
    task = get_task("line")
    ev = evaluate([resolve_policy("lyapunov"), small], [3], ["line"], 2, episode_s=34.0, progress=False, task=task)
    bd = ev.leaderboard["bound"]
    rows = ev.leaderboard["rows"]
    assert bd["mean"] == rows["oracle"]["steady_rms_error_m"]["mean"]
    assert rows["oracle"]["steady_rms_error_m"]["mean"] < rows["lyapunov"]["steady_rms_error_m"]["mean"]
    assert rows["oracle"]["normalised_score"]["mean"] == pytest.approx(1.0)
    assert ev.config["policies"][1]["clairvoyant"] is True
    write_report(ev, tmp_path)
    md = (tmp_path / "report.md").read_text()
    assert "The bound and the normalised score" in md and "clairvoyant" in md and "not a deployable" in md
