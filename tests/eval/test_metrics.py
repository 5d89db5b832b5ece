"""eval.metrics against hand-computed values on synthetic traces."""

from __future__ import annotations

import math

import numpy as np
import pytest

from eval import metrics as M

NAN = np.nan


def test_rms_mean_abs_max() -> None:
    assert M.rms([3.0, 4.0]) == pytest.approx(math.sqrt(12.5))
    assert M.mean_abs([-1.0, 3.0]) == pytest.approx(2.0)
    assert M.max_abs([0.5, -4.0, 2.0]) == pytest.approx(4.0)
    two = np.array([[1.0, 2.0], [3.0, NAN]])  # episode 1 ended after one sample
    np.testing.assert_allclose(M.rms(two), [math.sqrt(5.0), 2.0])
    np.testing.assert_allclose(M.mean_abs(two), [2.0, 2.0])


def test_percentiles() -> None:
    x = np.arange(21.0)  # 0..20: linear interpolation
    assert M.percentile_abs(x, 95) == pytest.approx(19.0)
    assert M.percentile_abs(x, 50) == pytest.approx(10.0)
    assert M.percentile_abs([1.0, 2.0, 3.0, 4.0], 95) == pytest.approx(3.85)
    padded = np.array([[0.0, 1.0], [10.0, 2.0], [NAN, 3.0]])
    np.testing.assert_allclose(M.percentile_abs(padded, 50), [5.0, 2.0])


def test_default_thresholds_are_the_documented_half_metre_and_one_metre() -> None:
    # README: fraction of time within 0.5 m; convergence = |e| below 1 m for good
    assert M.fraction_within([0.2, 0.5, 0.7, 1.0]) == pytest.approx(0.5)
    t = np.arange(4) * 0.1
    assert M.convergence_time([1.5, 1.0, 0.99, 0.2], t) == pytest.approx(0.2)  # 1.0 itself is not below


def test_fraction_within() -> None:
    assert M.fraction_within([0.2, 0.5, 0.7, 1.0], 0.5) == pytest.approx(0.5)  # 0.5 itself counts as within
    padded = np.array([[0.1, 0.9], [0.6, 0.2], [NAN, 0.3]])
    np.testing.assert_allclose(M.fraction_within(padded, 0.5), [0.5, 2 / 3])


def test_convergence_time() -> None:
    t = np.arange(6) * 0.1
    # last sample >= 1 m is index 3 (1.2 m): converged from t[4] = 0.4 s on
    assert M.convergence_time([3.0, 2.0, 0.5, 1.2, 0.8, 0.3], t, 1.0) == pytest.approx(0.4)
    assert M.convergence_time([0.5, 0.2, 0.1, 0.1, 0.1, 0.1], t, 1.0) == pytest.approx(0.0)  # from the start
    assert M.convergence_time([0.5, 0.2, 0.1, 0.1, 0.1, 1.0], t, 1.0) == math.inf  # ends at the threshold
    assert M.convergence_time([0.5, 0.2, 0.1, 0.1, 0.1, 1.5], t, 1.0, never=120.0) == 120.0
    padded = np.array([[3.0, 0.2], [0.5, 0.3], [NAN, 2.0]])  # ep 0: ok from t[1]; ep 1: ends off
    np.testing.assert_allclose(M.convergence_time(padded, t[:3], 1.0, never=9.0), [0.1, 9.0])
    # an episode whose only valid sample is off (index 0 is both the last bad and the last valid)
    single = np.array([[2.0, 0.5], [NAN, 0.5], [NAN, 0.5]])
    np.testing.assert_allclose(M.convergence_time(single, t[:3], 1.0, never=9.0), [9.0, 0.0])
    assert M.convergence_time([2.0], [0.0], 1.0) == math.inf
    with pytest.raises(ValueError, match=r"^times of shape \(6,\) do not match traces of shape \(2,\)$"):
        M.convergence_time([1.0, 2.0], t, 1.0)


def test_total_variation() -> None:
    assert M.total_variation([0.0, 0.1, -0.1, -0.1]) == pytest.approx(0.3)
    padded = np.array([[0.0, 1.0], [0.5, 0.0], [NAN, 1.0]])
    np.testing.assert_allclose(M.total_variation(padded), [0.5, 2.0])


def test_paired_win_probability() -> None:
    a, b = [1.0, 2.0, 3.0, 4.0], [2.0, 2.0, 1.0, 5.0]
    np.testing.assert_allclose(M.win_indicator(a, b), [1.0, 0.5, 0.0, 1.0])
    assert M.p_beats(a, b) == pytest.approx(0.625)
    assert M.p_beats(b, a) == pytest.approx(0.375)
    with pytest.raises(ValueError, match=r"^paired samples of shapes \(1,\) and \(2,\)$"):
        M.p_beats([1.0], [1.0, 2.0])


def test_iqm() -> None:
    assert M.iqm(np.arange(1.0, 9.0)) == pytest.approx(4.5)  # mean of 3, 4, 5, 6
    assert M.iqm([1.0, 2.0, 3.0, 4.0, 100.0, 5.0, 6.0, 7.0]) == pytest.approx(4.5)  # robust to the outlier


def test_iqm_of_asymmetric_samples_trims_a_quarter_at_each_end() -> None:
    from scipy import stats

    x = [1.0, 2.0, 4.0, 8.0, 16.0, 32.0, 64.0, 128.0]  # skewed: trimming 1/8 (20 %) would give 126 / 6 = 21
    assert M.iqm(x) == pytest.approx((4 + 8 + 16 + 32) / 4)  # the middle four of eight: 15
    y = np.random.default_rng(2).lognormal(0.0, 1.5, 101)  # skewed, odd size: 25 cut at each end
    srt = np.sort(y)
    assert M.iqm(y) == pytest.approx(srt[25:76].mean(), rel=1e-12)
    assert M.iqm(y) == pytest.approx(stats.trim_mean(y, 0.25), rel=1e-12)
    assert abs(M.iqm(y) - stats.trim_mean(y, 0.2)) > 0.1  # 1.082 vs 1.200: the test can tell 25 % from 20 %
    # along an axis: one IQM per row
    np.testing.assert_allclose(M.iqm(np.array([x, x[::-1]])), [15.0, 15.0])


def test_p_beats_on_a_hand_built_paired_case() -> None:
    # controller a has the lower error on 6 of 10 episodes, ties on 2, loses 2: (6 + 2 / 2) / 10 = 0.7
    a = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 2.0, 2.0, 5.0, 5.0]
    b = [2.0, 3.0, 4.0, 1.5, 9.0, 1.1, 2.0, 2.0, 4.0, 0.0]
    assert M.p_beats(a, b) == pytest.approx(0.7)
    assert M.p_beats(a, b) + M.p_beats(b, a) == pytest.approx(1.0)  # ties split evenly
    # paired, not pooled: every a beats its own b though the pooled samples overlap
    assert M.p_beats([1.0, 5.0, 9.0], [2.0, 6.0, 10.0]) == 1.0


@pytest.mark.parametrize("confidence,lo,hi", [(0.95, 0.93, 0.97), (0.80, 0.75, 0.85)])
def test_bootstrap_ci_covers_the_true_mean_at_the_requested_rate(confidence, lo, hi) -> None:
    # 400 seeded samples of N(1, 2^2), n = 30. Binomial sd of a coverage of 400 trials is
    # sqrt(0.95 * 0.05 / 400) = 0.011 (0.020 at 0.80): the bounds are ~2 sd around the nominal
    # level; the percentile bootstrap undercovers slightly at n = 30 (measured 0.945 at 0.95,
    # 0.9125 if the level were stuck at 0.9, 0.7900 at 0.80).
    hits = 0
    for s in range(400):
        x = np.random.default_rng(1000 + s).normal(1.0, 2.0, 30)
        a, b = M.bootstrap_ci(x, confidence=confidence, n_resamples=2000, seed=s)
        hits += a <= 1.0 <= b
    assert lo <= hits / 400 <= hi


def test_bootstrap_ci_width_follows_the_normal_quantiles() -> None:
    # mean of n = 200 normal samples: the bootstrap distribution is ~ N(mean, s^2 / n), so the
    # width at level c is ~ 2 z_{(1+c)/2} s / sqrt(n) and widths scale as the z ratio
    # (z_0.995 / z_0.95 = 2.5758 / 1.6449 = 1.566; measured 1.587). Tolerances 4 % absolute and
    # 3 % on the ratio: the Monte-Carlo error of a 9999-resample tail quantile is ~1-2 %.
    x = np.random.default_rng(5).normal(0.0, 1.0, 200)
    width = {c: np.diff(M.bootstrap_ci(x, confidence=c))[0] for c in (0.5, 0.9, 0.95, 0.99)}
    se = x.std() / math.sqrt(200)
    for c, z in ((0.5, 0.67449), (0.9, 1.64485), (0.95, 1.95996), (0.99, 2.57583)):
        assert width[c] == pytest.approx(2 * z * se, rel=0.04), c
    assert width[0.99] / width[0.9] == pytest.approx(2.57583 / 1.64485, rel=0.03)
    slo, shi = M.stratified_bootstrap_ci([x[:100], x[100:]], lambda v, axis=-1: np.mean(v, axis=axis),
                                         confidence=0.99)
    assert shi - slo == pytest.approx(2 * 2.57583 * se, rel=0.05)  # the stratified CI honours the level too


def test_bootstrap_ci() -> None:
    rng = np.random.default_rng(1)
    x = rng.normal(2.0, 1.0, 40)
    lo, hi = M.bootstrap_ci(x)
    assert lo < x.mean() < hi and hi - lo < 1.5
    assert M.bootstrap_ci(x) == (lo, hi)  # seeded: deterministic
    assert M.bootstrap_ci(x, seed=3) != (lo, hi)
    ilo, ihi = M.bootstrap_ci(x, M.iqm)
    assert ilo < M.iqm(x) < ihi
    assert M.bootstrap_ci([0.7, 0.7, 0.7]) == pytest.approx((0.7, 0.7))
    assert all(math.isnan(v) for v in M.bootstrap_ci([1.0]))
    # two samples suffice: resample means are 1, 2 or 3 (probabilities 1/4, 1/2, 1/4), so the
    # 95 % percentile interval is (1, 3)
    assert M.bootstrap_ci([1.0, 3.0]) == pytest.approx((1.0, 3.0))


def test_stratified_bootstrap_resamples_within_groups() -> None:
    zeros, ones = np.zeros(10), np.ones(10)
    # each resample keeps 10 of each group: the pooled mean is always 0.5 ...
    assert M.stratified_bootstrap_ci([zeros, ones], lambda x, axis=-1: np.mean(x, axis=axis)) == (0.5, 0.5)
    # ... which an unstratified bootstrap of the pooled sample does not
    lo, hi = M.bootstrap_ci(np.concatenate([zeros, ones]))
    assert lo < 0.5 < hi
    rng = np.random.default_rng(0)
    groups = [rng.normal(m, 1.0, 15) for m in (1.0, 2.0, 3.0)]
    lo, hi = M.stratified_bootstrap_ci(groups)
    assert lo < M.iqm(np.concatenate(groups)) < hi


# ---------------------------------------------------------------------- steady state, frequency split, energy
def test_steady_state_window_and_rms_on_a_known_series() -> None:
    """e = 5 m for t < 30 s (convergence), then a 0.2 m-amplitude sine: steady RMS = 0.2 / sqrt(2)."""
    from eval.evaluate import episode_metrics
    from eval.rollout import CHANNELS, Rollout

    dt, T = 0.1, 1200
    t = np.arange(T + 1) * dt
    e = np.where(t < 30.0, 5.0, 0.2 * np.abs(np.sin(2 * np.pi * 0.25 * t)))
    c = np.where(t < 30.0, 5.0, 0.2 * np.sin(2 * np.pi * 0.25 * t))
    traces = {k: np.zeros((T + 1, 1)) for k in CHANNELS}
    traces.update(tracking_error=e[:, None], cross_track_error=c[:, None], control_error=e[:, None] + 0.5,
                  control_cross_track_error=c[:, None], reward=np.ones((T + 1, 1)))
    traces["reward"][0] = np.nan
    ro = Rollout([0], t, traces, np.array([T + 1]), np.array([False]), np.array([0]))
    m = episode_metrics(ro, 120.0)
    assert m["steady_rms_error_m"][0] == pytest.approx(0.2 / math.sqrt(2), rel=1e-3)
    assert m["rms_error_m"][0] > 2.0  # the whole episode is dominated by the start
    assert m["steady_within_0_5m"][0] == 1.0 and m["within_0_5m"][0] == pytest.approx(0.75, abs=0.01)
    assert m["convergence_time_s"][0] == pytest.approx(30.0)
    assert m["steady_rms_control_error_m"][0] > m["steady_rms_error_m"][0] + 0.4  # its own trace
    assert m["episode_return"][0] == pytest.approx(1200.0)  # the reset sample has no reward
    # the 0.25 Hz sine is wave-frequency: (almost) all of it above the 0.05 Hz split
    assert m["steady_cross_track_wave_m"][0] == pytest.approx(0.2 / math.sqrt(2), rel=0.05)
    assert m["steady_cross_track_low_m"][0] < 0.02


def test_after_keeps_the_samples_from_t0() -> None:
    t = np.arange(6) * 10.0
    x = np.arange(6.0)
    np.testing.assert_array_equal(M.after(x, t, 30.0), [3.0, 4.0, 5.0])
    with pytest.raises(ValueError, match="do not match"):
        M.after(x, t[:-1], 30.0)


def test_split_frequencies_separates_a_slow_drift_from_a_wave() -> None:
    dt = 0.1
    t = np.arange(3000) * dt
    slow, wave = 0.8 * np.sin(2 * np.pi * 0.005 * t), 0.3 * np.sin(2 * np.pi * 0.2 * t)
    x = np.stack([slow + wave, slow + wave], axis=1)
    x[2500:, 1] = np.nan  # an episode that ended early
    low, high = M.split_frequencies(x, dt)
    np.testing.assert_allclose(low + high, x, atol=1e-12)  # complement (NaN where x is NaN)
    assert np.isnan(low[2600, 1]) and np.isfinite(low[2400, 1])
    inner = slice(300, 2700)  # away from the edges
    np.testing.assert_allclose(low[inner, 0], slow[inner], atol=0.01)
    np.testing.assert_allclose(high[inner, 0], wave[inner], atol=0.01)


def test_propulsive_energy_is_thrust_times_speed_times_time() -> None:
    thrust, speed = np.full((100, 2), 20.0), np.full((100, 2), 1.5)
    speed[:, 1] = 0.0
    np.testing.assert_allclose(M.propulsive_energy_j(thrust, speed, 0.1), [20.0 * 1.5 * 10.0, 0.0])


def test_a_missing_value_loses_the_pair_and_two_missing_values_tie() -> None:
    a, b = np.array([np.nan, 0.3, np.nan, 0.2]), np.array([0.5, np.nan, np.nan, 0.4])
    np.testing.assert_array_equal(M.win_indicator(a, b), [0.0, 1.0, 0.5, 1.0])
    assert M.p_beats(a, b) + M.p_beats(b, a) == pytest.approx(1.0)


# ------------------------------------------------------------------ defaults and edge branches (mutation testing)
def test_bootstrap_defaults_are_the_documented_seed_level_and_resamples() -> None:
    # the reports' intervals are reproducible only with these defaults (seed 0, 95 %, 9999 resamples)
    x = np.random.default_rng(11).normal(0.0, 1.0, 25)
    assert M.bootstrap_ci(x) == M.bootstrap_ci(x, confidence=0.95, n_resamples=9999, seed=0)
    assert M.bootstrap_ci(x) != M.bootstrap_ci(x, n_resamples=10000)
    groups = [x[:12], x[12:]]
    assert M.stratified_bootstrap_ci(groups) == M.stratified_bootstrap_ci(groups, M.iqm, 0.95, 9999, 0)
    assert M.stratified_bootstrap_ci(groups) != M.stratified_bootstrap_ci(groups, seed=1)
    assert M.stratified_bootstrap_ci(groups) != M.stratified_bootstrap_ci(groups, n_resamples=10000)


def test_bootstrap_of_a_constant_sample_is_that_value_for_any_statistic() -> None:
    assert M.bootstrap_ci([2.5, 2.5], M.iqm) == (2.5, 2.5)
    assert M.bootstrap_ci([np.nan, 4.0, 4.0, np.inf]) == (4.0, 4.0)  # non-finite samples dropped first
    assert all(math.isnan(v) for v in M.bootstrap_ci([np.nan, 1.0, np.inf]))


def test_stratified_bootstrap_resamples_two_sample_groups_and_keeps_single_samples_fixed() -> None:
    mean = lambda v, axis=-1: np.mean(v, axis=axis)  # noqa: E731
    # one group of two: as the plain bootstrap, the 95 % interval of the mean is (1, 3)
    assert M.stratified_bootstrap_ci([[1.0, 3.0]], mean) == pytest.approx((1.0, 3.0))
    # plus a fixed single sample 5: pooled means (x1 + x2 + 5) / 3 take 7/3, 3, 11/3 with
    # probabilities 1/4, 1/2, 1/4, so the interval is (7/3, 11/3)
    assert M.stratified_bootstrap_ci([[1.0, 3.0], [5.0]], mean) == pytest.approx((7 / 3, 11 / 3))
    assert all(math.isnan(v) for v in M.stratified_bootstrap_ci([[1.0], [np.nan, 2.0]], mean))


def test_after_tolerates_rounding_of_the_window_start_only() -> None:
    t = np.array([29.0, 29.5, 30.0 - 1e-12, 30.5])  # 30 s reached by an accumulating clock
    np.testing.assert_array_equal(M.after(np.arange(4.0), t, 30.0), [2.0, 3.0])


def test_split_frequencies_is_a_fourth_order_butterworth_at_0_05_hz_applied_twice() -> None:
    # sosfiltfilt squares the magnitude: |H|^2 = 1 / (1 + (f / fc)^(2 n)). At the cutoff 1/2 for
    # any order; at twice the cutoff 1/257 for n = 4 (1/1025 for n = 5). Sines away from the edges.
    dt = 0.1
    t = np.arange(20000) * dt
    mid = slice(5000, 15000)
    for f, gain in ((0.05, 0.5), (0.1, 1 / 257), (0.025, 1 / (1 + 0.5**8))):
        low, _ = M.split_frequencies(np.sin(2 * np.pi * f * t), dt)
        assert np.abs(low[mid]).max() == pytest.approx(gain, rel=0.01), f


def test_split_frequencies_of_short_and_one_dimensional_traces() -> None:
    x = np.random.default_rng(3).normal(size=40)
    # 15 valid samples (sosfiltfilt's padlen for order 4): too short, the slow part is the mean
    low, wave = M.split_frequencies(x[:15], 0.1)
    np.testing.assert_allclose(low, np.full(15, x[:15].mean()), rtol=0, atol=1e-15)
    np.testing.assert_allclose(wave, x[:15] - x[:15].mean(), atol=1e-15)
    # 16 samples are filtered (with sosfiltfilt's odd extension): no longer the mean
    low16, _ = M.split_frequencies(x[:16], 0.1)
    assert np.abs(low16 - x[:16].mean()).min() > 1.0
    # a 1-D trace gives 1-D parts equal to the column of the same trace in a (T, N) array
    two = np.stack([x, -x], axis=1)
    low2, wave2 = M.split_frequencies(two, 0.1)
    low1, wave1 = M.split_frequencies(x, 0.1)
    assert low1.shape == (40,) and wave1.shape == (40,)
    np.testing.assert_array_equal(low1, low2[:, 0])
    np.testing.assert_array_equal(wave1, wave2[:, 0])
    np.testing.assert_allclose(low2[:, 1], -low1, atol=1e-14)
    # an episode with no valid sample stays NaN and does not disturb the others
    two[:, 1] = np.nan
    low3, _ = M.split_frequencies(two, 0.1)
    assert np.isnan(low3[:, 1]).all() and np.allclose(low3[:, 0], low1)
