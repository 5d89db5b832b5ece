"""Aggregation statistics of a sweep on synthetic per-seed data with known answers."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from train import aggregate as A


def test_iqm_hand_computed_on_asymmetric_data() -> None:
    # 8 pooled values 1..7 and 100: trim int(0.25 * 8) = 2 from each end -> mean(3, 4, 5, 6) = 4.5
    runs = [[1, 2, 100, 3], [4, 5, 6, 7]]
    assert A.pooled([runs], "iqm") == pytest.approx(4.5, abs=1e-12)
    assert A.pooled([runs], "mean") == pytest.approx(128 / 8, abs=1e-12)
    # n = 10: trim int(2.5) = 2 from each end -> mean(3..8) = 5.5; pooled across two strata
    assert A.pooled([[[1, 2, 3]], [[4, 1000], [5, 6]], [[7, 8, 9]]], "iqm") == pytest.approx(5.5, abs=1e-12)


def test_ragged_runs_are_refused() -> None:
    with pytest.raises(ValueError, match="episode counts"):
        A.pooled([[[1.0, 2.0], [3.0]]])


def test_probability_of_improvement_hand_built() -> None:
    # task 1: pairs (1<3, 1<1.5, 2<3, 2<1.5) -> 3/4; task 2: (5 vs 5 tie, 5 vs 4 loss) x2 -> (0.5 + 0) / 2 = 1/4
    x = [[1.0, 2.0], [5.0, 5.0]]
    y = [[3.0, 1.5], [5.0, 4.0]]
    assert A.probability_of_improvement(x, y) == pytest.approx(0.5, abs=1e-12)
    assert A.probability_of_improvement([[1.0, 2.0]], [[3.0, 1.5]]) == pytest.approx(0.75, abs=1e-12)
    # P(X < Y) + P(Y < X) = 1 (ties count half on both sides)
    assert A.probability_of_improvement(y, x) == pytest.approx(1 - A.probability_of_improvement(x, y), abs=1e-12)
    # X better on every pair of every task: 1, and every resample keeps it 1
    assert A.probability_of_improvement([[0.0, 1.0]], [[2.0, 3.0]]) == 1.0
    assert A.probability_of_improvement_ci([[0.0, 1.0]], [[2.0, 3.0]], n_resamples=200) == (1.0, 1.0)


def test_probability_of_improvement_ci_brackets_the_estimate() -> None:
    rng = np.random.default_rng(0)
    x = [rng.normal(0.0, 1.0, 6), rng.normal(0.0, 1.0, 5)]
    y = [rng.normal(0.5, 1.0, 6), rng.normal(0.5, 1.0, 4)]
    p = A.probability_of_improvement(x, y)
    lo, hi = A.probability_of_improvement_ci(x, y, n_resamples=999)
    assert 0.0 <= lo < p < hi <= 1.0


def test_bootstrap_is_stratified_by_task() -> None:
    # stratum A: two runs of exactly 1.0; stratum B: runs 10 and 20 (one episode each). Resampling runs within
    # each stratum keeps two A runs and two B runs, so the pooled mean is (2 + 20) / 4, (2 + 30) / 4 or (2 + 40) / 4:
    # every resample lies in [5.5, 10.5]. Pooling the strata before resampling could draw four A runs (mean 1).
    strata = [[[1.0], [1.0]], [[10.0], [20.0]]]
    lo, hi = A.stratified_run_ci(strata, "mean", n_resamples=2000)
    assert 5.5 <= lo < hi <= 10.5
    assert lo == pytest.approx(5.5) and hi == pytest.approx(10.5)
    # a stratum of one run (four episodes of 1.0) is kept fixed, only B varies: (4 + 20) / 6 .. (4 + 40) / 6
    lo1, hi1 = A.stratified_run_ci([[[1.0] * 4], [[10.0], [20.0]]], "mean", n_resamples=2000)
    assert (lo1, hi1) == pytest.approx((24 / 6, 44 / 6))


def test_run_ci_coverage_on_a_known_distribution() -> None:
    """Coverage of the 95 % run-level CI of the IQM, 200 simulated sweeps of 10 seeds x 10 episodes.

    Episode score = exp(a_run + b_episode), a ~ N(0, 0.5^2) per seed, b ~ N(0, 0.25^2): the pooled
    scores are lognormal with sigma = hypot(0.5, 0.25), whose IQM is 2 e^(s^2/2) [Phi(z75 - s) - Phi(-z75 - s)].
    Tolerance: a percentile bootstrap over 10 clusters undercovers (its spread is that of n, not n - 1,
    and z- rather than t-quantiles: ~0.90 expected); with 200 replications the binomial sd of the
    coverage is ~0.02, so [0.82, 0.99] holds the correct method with > 3 sd margin. Resampling
    episodes as if independent (ignoring the seed effect) covers ~0.55 here and fails the test.
    """
    sa, sb = 0.5, 0.25
    s = np.hypot(sa, sb)
    z = stats.norm.ppf(0.75)
    true_iqm = 2 * np.exp(s * s / 2) * (stats.norm.cdf(z - s) - stats.norm.cdf(-z - s))
    rng = np.random.default_rng(2024)
    reps, hits = 200, 0
    for k in range(reps):
        runs = np.exp(rng.normal(0, sa, (10, 1)) + rng.normal(0, sb, (10, 10)))
        lo, hi = A.stratified_run_ci([list(runs)], "iqm", n_resamples=999, seed=k)
        hits += lo <= true_iqm <= hi
    assert 0.82 <= hits / reps <= 0.99


def test_learning_curve_median_and_band() -> None:
    # seed 2 evaluated on a finer grid: interpolated onto seed 1's steps inside the common range
    grid, vals = A.align_curves([([100, 200, 300], [3.0, 2.0, 1.0]), ([100, 150, 200, 250, 300], [5, 4, 3, 2, 1]),
                                 ([100, 200, 300, 400], [1.0, 1.0, 1.0, 0.0])])
    assert grid.tolist() == [100, 200, 300]
    assert vals.tolist() == [[3, 2, 1], [5, 3, 1], [1, 1, 1]]
    med, lo, hi = A.curve_band(vals, n_resamples=500)
    assert med.tolist() == [3, 2, 1]
    assert np.all(lo <= med) and np.all(med <= hi)
    assert np.all(lo >= vals.min(axis=0)) and np.all(hi <= vals.max(axis=0))
    med1, lo1, _ = A.curve_band(vals[:1])
    assert med1.tolist() == [3, 2, 1] and np.isnan(lo1).all()


def test_performance_profile_hand_built() -> None:
    # task 1 runs 1, 2, 3; task 2 runs 10, 20: share above tau = 1.5 -> (2/3 + 1) / 2
    runs = [[1.0, 2.0, 3.0], [10.0, 20.0]]
    np.testing.assert_allclose(A.performance_profile(runs, [0.0, 1.5, 15.0, 25.0]), [1.0, 5 / 6, 0.25, 0.0])
    # lower is better (an error): share of runs below tau
    np.testing.assert_allclose(A.performance_profile(runs, [1.5, 15.0], lower_is_better=True), [1 / 6, 0.75])
    lo, hi = A.performance_profile_ci(runs, [1.5, 25.0], n_resamples=400)
    assert lo[0] < 5 / 6 < hi[0] and lo[1] == hi[1] == 0.0  # nothing above 25 in any resample
    lo, hi = A.performance_profile_ci([[1.0], [2.0]], [1.5])  # single runs: nothing to resample
    assert np.isnan(lo).all() and np.isnan(hi).all()
    with pytest.raises(ValueError, match="at least one run"):
        A.performance_profile([[]], [1.0])


def _scores(seed: int = 7, runs: int = 6, tasks: int = 3) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    return rng.lognormal(0.0, 0.5, (runs, tasks)), rng.lognormal(0.2, 0.5, (runs, tasks))


def test_estimators_agree_with_rliable() -> None:
    """The project's estimators against rliable 1.2.0 (the reference implementation of Agarwal et al.
    2021) on per-run scores (runs x tasks): IQM, the performance profile, P(improvement) exactly; the
    stratified-bootstrap CIs (other generator) within a few percent."""
    pytest.importorskip("rliable")
    from rliable import library as rly
    from rliable import metrics as rm

    x, y = _scores()
    strata = [[[v] for v in x[:, t]] for t in range(x.shape[1])]  # one episode per run
    assert A.pooled(strata, "iqm") == pytest.approx(rm.aggregate_iqm(x), rel=1e-12)
    taus = np.linspace(0.3, 3.0, 12)
    ours = A.performance_profile([x[:, t] for t in range(x.shape[1])], taus)
    profiles, cis = rly.create_performance_profile({"x": x}, taus, reps=4000)
    np.testing.assert_allclose(ours, profiles["x"], atol=1e-12)
    lo, hi = A.performance_profile_ci([x[:, t] for t in range(x.shape[1])], taus, n_resamples=4000)
    np.testing.assert_allclose(lo, cis["x"][0], atol=0.06)
    np.testing.assert_allclose(hi, cis["x"][1], atol=0.06)
    # rliable's P(X > Y) (higher is better) is ours P(X < Y) of the negated scores
    cols = lambda m: [m[:, t] for t in range(m.shape[1])]  # noqa: E731
    assert A.probability_of_improvement(cols(-x), cols(-y)) == pytest.approx(
        rm.probability_of_improvement(x, y), abs=1e-12)
    est, ci = rly.get_interval_estimates({"x": x}, lambda s: np.array([rm.aggregate_iqm(s)]), reps=4000)
    lo, hi = A.stratified_run_ci(strata, "iqm", n_resamples=4000)
    assert lo == pytest.approx(ci["x"][0, 0], rel=0.05) and hi == pytest.approx(ci["x"][1, 0], rel=0.05)
