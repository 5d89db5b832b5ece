"""Aggregate statistics of a multi-seed sweep (rliable's recommendations, computed with scipy).

Data model: for one agent, ``strata`` is a list over tasks; each stratum is a list over runs
(seeds); each run is a 1-D array of per-episode scores (here: held-out RMS tracking error, m,
lower is better). Within a stratum every run has the same number of episodes (the same
held-out seeds).

* **IQM / mean across seeds and episodes**: of all episodes of all runs pooled
  (``scipy.stats.trim_mean(x, 0.25)`` for the IQM).
* **Stratified bootstrap CI across runs** (Agarwal et al. 2021, "Deep RL at the edge of the
  statistical precipice"): runs are resampled with replacement *within each task*, every
  episode of a drawn run comes along, and the statistic is recomputed on the pooled episodes.
  The run, not the episode, is the unit: episodes of one seed share its network and are not
  independent draws. Strata with a single run are kept fixed. Percentile intervals from
  ``scipy.stats.bootstrap`` with a seeded generator (deterministic output).
* **Probability of improvement** P(X < Y): per task, the Mann-Whitney statistic of the two
  sets of per-run scores (share of (x run, y run) pairs where X has the lower score, ties
  count half), averaged over tasks; CI by resampling the runs of X and of Y within each task.
* **Performance profile** (rliable's score distribution): at each threshold tau, the share of
  runs whose score is better than tau (score > tau; for an error, lower is better: score < tau),
  averaged over tasks; CI by resampling runs within each task.
* **Learning curves**: median across seeds at each evaluation step, with a bootstrap CI of
  that median (resampling seeds).
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from scipy import stats

from eval.metrics import iqm  # the one interquartile mean (eval's); a float for 1-D input, an array along axis

ArrayLike = np.ndarray | Sequence[float]
Strata = Sequence[Sequence[ArrayLike]]

CONFIDENCE = 0.95
N_RESAMPLES = 9999


def mean(x: ArrayLike, axis: int = -1) -> Any:
    return np.mean(np.asarray(x, dtype=np.float64), axis=axis)


STATISTICS: dict[str, Callable[..., Any]] = {"iqm": iqm, "mean": mean}


def stack_runs(runs: Sequence[ArrayLike], where: str = "stratum") -> np.ndarray:
    """(n_runs, n_episodes) array of one stratum; every run must have the same episode count."""
    rows = [np.asarray(r, dtype=np.float64).ravel() for r in runs]
    if not rows:
        raise ValueError(f"{where} holds no runs")
    sizes = {r.size for r in rows}
    if len(sizes) != 1 or 0 in sizes:
        raise ValueError(f"{where}: runs have episode counts {sorted(sizes)}; they must be equal and >= 1")
    m = np.stack(rows)
    if not np.isfinite(m).all():
        raise ValueError(f"{where} holds non-finite scores")
    return m


def pooled(strata: Strata, statistic: str | Callable[..., Any] = "iqm") -> float:
    """``statistic`` of every episode of every run of every stratum, pooled."""
    fn = STATISTICS[statistic] if isinstance(statistic, str) else statistic
    parts = [stack_runs(s, f"stratum {k}").ravel() for k, s in enumerate(strata)]
    return float(fn(np.concatenate(parts), axis=-1))


def _bootstrap(samples: tuple[np.ndarray, ...], stat: Callable[..., np.ndarray], confidence: float,
               n_resamples: int, seed: int) -> tuple[float, float]:
    with warnings.catch_warnings():  # scipy warns on degenerate (all-equal) resamples
        warnings.simplefilter("ignore")
        res = stats.bootstrap(samples, stat, n_resamples=n_resamples, confidence_level=confidence,
                              method="percentile", vectorized=True, axis=-1, batch=500,
                              rng=np.random.default_rng(seed))
    return float(res.confidence_interval.low), float(res.confidence_interval.high)


def stratified_run_ci(strata: Strata, statistic: str | Callable[..., Any] = "iqm", confidence: float = CONFIDENCE,
                      n_resamples: int = N_RESAMPLES, seed: int = 0) -> tuple[float, float]:
    """Percentile CI of the pooled ``statistic``, resampling runs within each stratum (see module doc).

    Returns (nan, nan) when no stratum has two runs (nothing to resample).
    """
    fn = STATISTICS[statistic] if isinstance(statistic, str) else statistic
    mats = [stack_runs(s, f"stratum {k}") for k, s in enumerate(strata)]
    free = [m for m in mats if m.shape[0] >= 2]
    fixed = [m.ravel() for m in mats if m.shape[0] < 2]
    if not free:
        return float("nan"), float("nan")

    def stat(*idx: np.ndarray, axis: int = -1) -> np.ndarray:
        # idx[k]: (*batch, n_runs_k) run indices drawn for stratum k (scipy resamples the index arrays)
        batch = idx[0].shape[:-1]
        parts = [m[i.astype(np.intp)].reshape(*batch, -1) for m, i in zip(free, idx, strict=True)]
        parts += [np.broadcast_to(f, (*batch, f.size)) for f in fixed]
        return fn(np.concatenate(parts, axis=-1), axis=-1)

    return _bootstrap(tuple(np.arange(m.shape[0]) for m in free), stat, confidence, n_resamples, seed)


def run_scores(strata: Strata) -> list[np.ndarray]:
    """Per stratum, the (n_runs,) per-run scores: mean over the run's episodes."""
    return [stack_runs(s, f"stratum {k}").mean(axis=1) for k, s in enumerate(strata)]


def _poi_task(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    # x: (..., n), y: (..., m) -> (...,): share of pairs with x < y, ties half (lower is better)
    a, b = x[..., :, None], y[..., None, :]
    return ((a < b) + 0.5 * (a == b)).mean(axis=(-1, -2))


def probability_of_improvement(x: Sequence[ArrayLike], y: Sequence[ArrayLike]) -> float:
    """P(X better than Y) = mean over tasks of P(x run score < y run score); ``x[k]``, ``y[k]``: per-run scores."""
    if len(x) != len(y) or not x:
        raise ValueError(f"probability of improvement needs the same tasks for both: {len(x)} vs {len(y)}")
    return float(np.mean([_poi_task(np.asarray(a, float), np.asarray(b, float)) for a, b in zip(x, y, strict=True)]))


def probability_of_improvement_ci(x: Sequence[ArrayLike], y: Sequence[ArrayLike], confidence: float = CONFIDENCE,
                                  n_resamples: int = N_RESAMPLES, seed: int = 0) -> tuple[float, float]:
    """Percentile CI of ``probability_of_improvement``: runs of X and of Y resampled within each task."""
    xs = [np.asarray(a, dtype=np.float64).ravel() for a in x]
    ys = [np.asarray(b, dtype=np.float64).ravel() for b in y]
    if len(xs) != len(ys) or not xs:
        raise ValueError(f"probability of improvement needs the same tasks for both: {len(xs)} vs {len(ys)}")
    groups = [g for pair in zip(xs, ys, strict=True) for g in pair]
    free = [k for k, g in enumerate(groups) if g.size >= 2]
    if not free:
        return float("nan"), float("nan")

    def stat(*idx: np.ndarray, axis: int = -1) -> np.ndarray:
        batch = idx[0].shape[:-1]
        drawn = {k: groups[k][i.astype(np.intp)] for k, i in zip(free, idx, strict=True)}
        cols = [drawn[k] if k in drawn else np.broadcast_to(groups[k], (*batch, groups[k].size))
                for k in range(len(groups))]
        return np.mean([_poi_task(cols[2 * t], cols[2 * t + 1]) for t in range(len(xs))], axis=0)

    return _bootstrap(tuple(np.arange(groups[k].size) for k in free), stat, confidence, n_resamples, seed)


def _profile_task(scores: np.ndarray, taus: np.ndarray, lower_is_better: bool) -> np.ndarray:
    # scores: (..., n_runs) -> (..., n_taus): share of runs better than each tau
    s = scores[..., None, :]
    t = taus[:, None]
    return ((s < t) if lower_is_better else (s > t)).mean(axis=-1)


def performance_profile(runs: Sequence[ArrayLike], taus: ArrayLike, lower_is_better: bool = False) -> np.ndarray:
    """(n_taus,) share of runs with a score better than tau, averaged over tasks; ``runs[k]``: the
    per-run scores of task k (``run_scores``). rliable's ``score_distributions`` (equal run counts)."""
    t = np.asarray(taus, dtype=np.float64).ravel()
    xs = [np.asarray(r, dtype=np.float64).ravel() for r in runs]
    if not xs or any(x.size == 0 for x in xs):
        raise ValueError("a performance profile needs at least one run per task")
    return np.mean([_profile_task(x, t, lower_is_better) for x in xs], axis=0)


def performance_profile_ci(runs: Sequence[ArrayLike], taus: ArrayLike, lower_is_better: bool = False,
                           confidence: float = CONFIDENCE, n_resamples: int = N_RESAMPLES,
                           seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Pointwise percentile CI of ``performance_profile``: runs resampled within each task (NaN where
    no task has two runs)."""
    t = np.asarray(taus, dtype=np.float64).ravel()
    xs = [np.asarray(r, dtype=np.float64).ravel() for r in runs]
    free = [k for k, x in enumerate(xs) if x.size >= 2]
    if not free:
        return np.full(t.size, np.nan), np.full(t.size, np.nan)
    rng = np.random.default_rng(seed)
    dist = np.zeros((n_resamples, t.size))
    for k, x in enumerate(xs):
        draws = x[rng.integers(0, x.size, size=(n_resamples, x.size))] if k in free else x[None]
        dist += _profile_task(draws, t, lower_is_better)
    dist /= len(xs)
    alpha = 100.0 * (1.0 - confidence) / 2.0
    lo, hi = np.percentile(dist, [alpha, 100.0 - alpha], axis=0)
    return lo, hi


def align_curves(curves: Sequence[tuple[ArrayLike, ArrayLike]]) -> tuple[np.ndarray, np.ndarray]:
    """Put per-seed curves ``(timesteps, values)`` on one grid: (grid (T,), values (n_seeds, T)).

    The grid is the first curve's timesteps inside the range every curve covers; each curve is
    linearly interpolated onto it (exact where the evaluation steps coincide, the usual case).
    """
    if not curves:
        raise ValueError("no curves")
    ts = [np.asarray(t, dtype=np.float64) for t, _ in curves]
    vs = [np.asarray(v, dtype=np.float64) for _, v in curves]
    for t, v in zip(ts, vs, strict=True):
        if t.shape != v.shape or t.size == 0:
            raise ValueError(f"a curve with {t.size} timesteps and {v.size} values")
    lo, hi = max(t[0] for t in ts), min(t[-1] for t in ts)
    grid = ts[0][(ts[0] >= lo) & (ts[0] <= hi)]
    return grid, np.stack([np.interp(grid, t, v) for t, v in zip(ts, vs, strict=True)])


def curve_band(values: np.ndarray, confidence: float = CONFIDENCE, n_resamples: int = 2000,
               seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Median across seeds (axis 0) at each point and its percentile-bootstrap CI (NaN for one seed)."""
    v = np.asarray(values, dtype=np.float64)
    med = np.median(v, axis=0)
    if v.shape[0] < 2:
        return med, np.full_like(med, np.nan), np.full_like(med, np.nan)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = stats.bootstrap((v,), np.median, n_resamples=n_resamples, confidence_level=confidence,
                              method="percentile", vectorized=True, axis=0, rng=np.random.default_rng(seed))
    return med, np.asarray(res.confidence_interval.low), np.asarray(res.confidence_interval.high)


__all__ = ["iqm", "mean", "pooled", "stratified_run_ci", "run_scores", "probability_of_improvement",
           "probability_of_improvement_ci", "performance_profile", "performance_profile_ci",
           "align_curves", "curve_band", "stack_runs"]
