"""Tracking metrics and their bootstrap statistics: pure functions on arrays.

Traces are ``(T,)`` for one episode or ``(T, N)`` for N episodes (time along axis 0). NaN
marks a missing sample: an episode that ended early is NaN-padded to the common length.
Per-episode functions return a float for ``(T,)`` and an ``(N,)`` array for ``(T, N)``.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Sequence

import numpy as np
from scipy import stats

ArrayLike = np.ndarray | Sequence[float]


def _arr(x: ArrayLike) -> np.ndarray:
    return np.asarray(x, dtype=np.float64)


def _out(v: np.ndarray) -> float | np.ndarray:
    return float(v) if np.ndim(v) == 0 else v


def rms(x: ArrayLike) -> float | np.ndarray:
    """Root mean square over the valid samples."""
    return _out(np.sqrt(np.nanmean(_arr(x) ** 2, axis=0)))


def mean_abs(x: ArrayLike) -> float | np.ndarray:
    """Mean of |x| over the valid samples."""
    return _out(np.nanmean(np.abs(_arr(x)), axis=0))


def percentile_abs(x: ArrayLike, q: float) -> float | np.ndarray:
    """q-th percentile (0-100, linear interpolation as ``numpy.percentile``) of |x|."""
    return _out(np.nanpercentile(np.abs(_arr(x)), q, axis=0))


def max_abs(x: ArrayLike) -> float | np.ndarray:
    return _out(np.nanmax(np.abs(_arr(x)), axis=0))


def fraction_within(x: ArrayLike, threshold: float = 0.5) -> float | np.ndarray:
    """Fraction of the valid samples with |x| <= threshold (= fraction of the episode's time)."""
    a = _arr(x)
    valid = ~np.isnan(a)
    return _out((valid & (np.abs(a) <= threshold)).sum(axis=0) / valid.sum(axis=0))


def convergence_time(x: ArrayLike, t: ArrayLike, threshold: float = 1.0,
                     never: float = np.inf) -> float | np.ndarray:
    """Earliest sample time after which |x| stays below ``threshold`` until the episode's end.

    With k the last valid sample where |x| >= threshold: ``t[k + 1]``; ``t[0]`` if there is
    none (converged from the start); ``never`` if sample k is the episode's last one (it
    ended outside the band, e.g. terminated or still off at the time limit).
    """
    a = _arr(x)
    tt = _arr(t)
    single = a.ndim == 1
    a2 = a[:, None] if single else a
    if tt.shape != a2.shape[:1]:
        raise ValueError(f"times of shape {tt.shape} do not match traces of shape {a.shape}")
    valid = ~np.isnan(a2)
    T = a2.shape[0]
    idx = np.arange(T)[:, None]
    last_valid = np.where(valid, idx, -1).max(axis=0)
    last_bad = np.where(valid & (np.abs(a2) >= threshold), idx, -1).max(axis=0)
    out = np.where(last_bad < 0, tt[0], tt[np.minimum(last_bad + 1, T - 1)])
    out = np.where((last_bad >= 0) & (last_bad == last_valid), never, out)
    return float(out[0]) if single else out


def total_variation(x: ArrayLike) -> float | np.ndarray:
    """Sum of |x[k+1] - x[k]| over consecutive valid samples."""
    return _out(np.nansum(np.abs(np.diff(_arr(x), axis=0)), axis=0))


def win_indicator(a: ArrayLike, b: ArrayLike) -> np.ndarray:
    """Per pair: 1 where a < b (a beats b: lower error), 0.5 on a tie, 0 otherwise.

    NaN (no value: an episode that ended before a steady-state window) counts as the worst
    value: a finite a beats a NaN b, and two NaNs tie, so p(a, b) + p(b, a) = 1 always.
    """
    a, b = _arr(a), _arr(b)
    if a.shape != b.shape:
        raise ValueError(f"paired samples of shapes {a.shape} and {b.shape}")
    a, b = np.where(np.isnan(a), np.inf, a), np.where(np.isnan(b), np.inf, b)
    return np.where(a < b, 1.0, np.where(a == b, 0.5, 0.0))


def p_beats(a: ArrayLike, b: ArrayLike) -> float:
    """Probability that a has the lower value on a paired episode (ties count half)."""
    return float(win_indicator(a, b).mean())


def iqm(x: ArrayLike, axis: int = -1) -> float | np.ndarray:
    """Interquartile mean: the mean of the middle 50 % (``scipy.stats.trim_mean(x, 0.25)``)."""
    return _out(stats.trim_mean(_arr(x), 0.25, axis=axis))


def _mean_last(x: np.ndarray, axis: int = -1) -> np.ndarray:
    return np.mean(x, axis=axis)


def bootstrap_ci(x: ArrayLike, statistic: Callable[..., np.ndarray] = _mean_last, confidence: float = 0.95,
                 n_resamples: int = 9999, seed: int = 0) -> tuple[float, float]:
    """Percentile bootstrap CI of ``statistic`` over the samples x (episodes).

    ``statistic(x, axis=-1)`` must be vectorised. The generator is seeded (``seed``), so
    the interval is deterministic. Fewer than two finite samples: (nan, nan).
    """
    a = _arr(x).ravel()
    a = a[np.isfinite(a)]
    if a.size < 2:
        return float("nan"), float("nan")
    if np.all(a == a[0]):  # degenerate: every resample gives the same value
        v = float(statistic(a[None], axis=-1)[0])
        return v, v
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = stats.bootstrap((a,), statistic, n_resamples=n_resamples, confidence_level=confidence,
                              method="percentile", vectorized=True, axis=-1, rng=np.random.default_rng(seed))
    return float(res.confidence_interval.low), float(res.confidence_interval.high)


def stratified_bootstrap_ci(groups: Sequence[ArrayLike], statistic: Callable[..., np.ndarray] = iqm,
                            confidence: float = 0.95, n_resamples: int = 9999,
                            seed: int = 0) -> tuple[float, float]:
    """Bootstrap CI of ``statistic`` of the pooled samples, resampling within each group.

    The groups (strata, e.g. sea states) are resampled independently and concatenated, as
    rliable's stratified bootstrap (Agarwal et al. 2021). Groups with < 2 samples are kept fixed.
    """
    gs = [_arr(g).ravel() for g in groups]
    gs = [g[np.isfinite(g)] for g in gs]
    fixed = [g for g in gs if g.size < 2]
    free = [g for g in gs if g.size >= 2]
    if not free:
        return float("nan"), float("nan")

    def pooled(*xs: np.ndarray, axis: int = -1) -> np.ndarray:
        batch = xs[0].shape[:-1]
        parts = list(xs) + [np.broadcast_to(f, (*batch, f.size)) for f in fixed]
        return statistic(np.concatenate(parts, axis=-1), axis=-1)

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = stats.bootstrap(tuple(free), pooled, n_resamples=n_resamples, confidence_level=confidence,
                              method="percentile", vectorized=True, axis=-1, rng=np.random.default_rng(seed))
    return float(res.confidence_interval.low), float(res.confidence_interval.high)


def paired_stratified_bootstrap(strata: Sequence[np.ndarray], statistic: Callable[[np.ndarray], np.ndarray],
                                confidence: float = 0.95, n_resamples: int = 9999,
                                seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(value, CI low, CI high) of ``statistic`` of paired samples, resampling within each stratum.

    ``strata[k]`` is a (P, n_k) array: P quantities (e.g. policies) measured on the same n_k
    episodes. Episodes are drawn with replacement within each stratum and every quantity keeps its
    own value of a drawn episode (paired: one draw, all policies), the strata concatenated.
    ``statistic`` maps (..., P, n) to (..., Q) along the last axis. Strata with < 2 episodes are
    kept fixed. Percentile interval, seeded generator (deterministic).
    """
    mats = [np.atleast_2d(_arr(m)) for m in strata]
    if not mats or len({m.shape[0] for m in mats}) != 1:
        raise ValueError(f"strata of shapes {[m.shape for m in mats]}: need one row count (quantities)")
    value = np.asarray(statistic(np.concatenate(mats, axis=-1)), dtype=np.float64)
    if not any(m.shape[1] >= 2 for m in mats):
        return value, np.full_like(value, np.nan), np.full_like(value, np.nan)
    rng = np.random.default_rng(seed)
    parts = []
    for m in mats:
        if m.shape[1] < 2:
            parts.append(np.broadcast_to(m, (n_resamples, *m.shape)))
        else:
            idx = rng.integers(0, m.shape[1], size=(n_resamples, m.shape[1]))
            parts.append(m[:, idx].transpose(1, 0, 2))  # (R, P, n_k)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        dist = np.asarray(statistic(np.concatenate(parts, axis=-1)), dtype=np.float64)
        alpha = 100.0 * (1.0 - confidence) / 2.0
        lo, hi = np.nanpercentile(dist, [alpha, 100.0 - alpha], axis=0)
    return value, lo, hi


def normalised_score(x: ArrayLike, zero: ArrayLike, one: ArrayLike) -> float | np.ndarray:
    """(zero - x) / (zero - one): 0 at ``zero``, 1 at ``one`` (for errors, lower is better), as
    Atari's human-normalised score; NaN where zero == one (no room between them)."""
    z, o = _arr(zero), _arr(one)
    with np.errstate(invalid="ignore", divide="ignore"):
        return _out(np.where(z != o, (z - _arr(x)) / (z - o), np.nan))


def after(x: ArrayLike, t: ArrayLike, t0_s: float) -> np.ndarray:
    """The samples at times >= ``t0_s`` (the steady-state window), axis 0."""
    a, tt = _arr(x), _arr(t)
    if tt.shape != a.shape[:1]:
        raise ValueError(f"times of shape {tt.shape} do not match traces of shape {a.shape}")
    return a[tt >= t0_s - 1e-9]


def split_frequencies(x: ArrayLike, dt_s: float, cutoff_hz: float = 0.05,
                      order: int = 4) -> tuple[np.ndarray, np.ndarray]:
    """(low-frequency, wave-frequency) parts of a trace, ``low + wave = x``.

    A zero-phase Butterworth low-pass (``scipy.signal.butter`` + ``sosfiltfilt``, ``order`` and
    ``cutoff_hz``) over each episode's valid samples; NaN stays NaN. The default 0.05 Hz (20 s)
    lies below the wave band of sea states 2-6 (peak periods 3-10 s, encounter frequencies higher
    still on a hull moving into the waves) and above the slow drift that current, wind and mean
    wave drift cause, which a controller can cancel.
    """
    from scipy import signal

    a = _arr(x)
    single = a.ndim == 1
    a2 = a[:, None] if single else a
    low = np.full_like(a2, np.nan)
    sos = signal.butter(order, cutoff_hz, fs=1.0 / dt_s, output="sos")
    pad = 3 * (2 * len(sos) + 1)  # sosfiltfilt's default padlen
    for j in range(a2.shape[1]):
        v = a2[:, j]
        ok = ~np.isnan(v)
        if ok.sum() > pad:
            low[ok, j] = signal.sosfiltfilt(sos, v[ok])
        elif ok.any():
            low[ok, j] = np.mean(v[ok])  # too short to filter: its mean is its slow part
    wave = a2 - low
    return (low[:, 0], wave[:, 0]) if single else (low, wave)


def propulsive_energy_j(thrust_n: ArrayLike, speed_m_s: ArrayLike, dt_s: float) -> float | np.ndarray:
    """Sum of thrust x speed x dt over the valid samples (J): the work the thruster does."""
    return _out(np.nansum(_arr(thrust_n) * _arr(speed_m_s), axis=0) * dt_s)


__all__ = ["after", "split_frequencies", "propulsive_energy_j", "rms", "mean_abs", "percentile_abs", "max_abs",
           "fraction_within", "convergence_time",
           "total_variation", "win_indicator", "p_beats", "iqm", "bootstrap_ci", "stratified_bootstrap_ci",
           "paired_stratified_bootstrap", "normalised_score"]
