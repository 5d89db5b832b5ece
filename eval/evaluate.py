"""Evaluation runs: every policy on every (sea state, trajectory), on the same test seeds.

``evaluate`` returns the per-(policy, sea state, trajectory) records of ``results.json``
plus the traces the figures need. Per-episode statistics are taken over the samples at
t = 0, dt, ..., episode end (the reset state included); a record holds the mean over
episodes of each, with a 95 % percentile-bootstrap CI over episodes.
"""

from __future__ import annotations

import platform
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from asv_gym.seeds import test_seeds

from . import metrics as M
from .policies import PolicySpec
from .rollout import Rollout, make_env, run_episodes

REFERENCE_POLICY = "lyapunov"  # p_beats_lyapunov is against this one
WITHIN_M = 0.5
CONVERGED_M = 1.0
# per-episode metric -> name of its CI key in results.json
EPISODE_METRICS: dict[str, str] = {
    "rms_error_m": "rms_error_ci95", "mean_abs_error_m": "mean_abs_error_ci95",
    "median_error_m": "median_error_ci95", "p95_error_m": "p95_error_ci95", "max_error_m": "max_error_ci95",
    "within_0_5m": "within_0_5m_ci95", "convergence_time_s": "convergence_time_ci95",
    "steering_effort_rad": "steering_effort_ci95", "steering_rate_rad": "steering_rate_ci95",
    "rms_cross_track_m": "rms_cross_track_ci95", "rms_along_track_m": "rms_along_track_ci95",
    "within_0_5m_cross_track": "within_0_5m_cross_track_ci95",
    "convergence_time_cross_track_s": "convergence_time_cross_track_ci95",
}


def episode_metrics(ro: Rollout, episode_s: float) -> dict[str, np.ndarray]:
    """(N,) arrays of the per-episode metrics of a rollout.

    Convergence time: ``metrics.convergence_time`` with |e| < 1 m; an episode that never
    settles counts as ``episode_s`` (censored at the time limit). The ``*_cross_track``
    variants use the cross-track error alone (what the rudder controls).
    """
    e = ro["tracking_error"]
    c = ro["cross_track_error"]
    alpha = ro["rudder_angle"]
    return {
        "rms_error_m": M.rms(e), "mean_abs_error_m": M.mean_abs(e), "median_error_m": M.percentile_abs(e, 50),
        "p95_error_m": M.percentile_abs(e, 95), "max_error_m": M.max_abs(e),
        "within_0_5m": M.fraction_within(e, WITHIN_M),
        "convergence_time_s": M.convergence_time(e, ro.time, CONVERGED_M, never=episode_s),
        "steering_effort_rad": M.mean_abs(alpha), "steering_rate_rad": M.total_variation(alpha),
        "rms_cross_track_m": M.rms(c), "rms_along_track_m": M.rms(ro["along_track_error"]),
        "within_0_5m_cross_track": M.fraction_within(c, WITHIN_M),
        "convergence_time_cross_track_s": M.convergence_time(c, ro.time, CONVERGED_M, never=episode_s),
    }


def solve_time_summary(timings: Sequence[tuple[float, int]]) -> dict[str, float]:
    """Mean and 99th percentile of the wall time per control step (one ``predict`` call for the
    whole vector env), in ms, and the mean per vehicle-step."""
    t = np.array([s for s, _ in timings], dtype=float)
    n = np.array([k for _, k in timings], dtype=float)
    return {"steps": float(len(t)), "mean_ms": float(1e3 * t.mean()), "p99_ms": float(1e3 * np.percentile(t, 99)),
            "vehicles_mean": float(n.mean()), "per_vehicle_step_ms": float(1e3 * t.sum() / n.sum())}


def _f(x: Any) -> float | None:
    """JSON-safe float: NaN/inf -> None."""
    x = float(x)
    return x if np.isfinite(x) else None


def _ci(lo_hi: tuple[float, float]) -> list[float | None]:
    return [_f(lo_hi[0]), _f(lo_hi[1])]


def summarize(per_ep: dict[str, np.ndarray], converged: np.ndarray, ro: Rollout) -> dict[str, Any]:
    """Record fields of one (policy, sea state, trajectory) from its per-episode metrics."""
    rec: dict[str, Any] = {}
    for key, ci_key in EPISODE_METRICS.items():
        v = per_ep[key]
        rec[key] = _f(np.mean(v))
        rec[ci_key] = _ci(M.bootstrap_ci(v))
    rms = per_ep["rms_error_m"]
    rec["iqm_rms_error_m"] = _f(M.iqm(rms))
    rec["iqm_rms_error_ci95"] = _ci(M.bootstrap_ci(rms, M.iqm))
    rec["converged_fraction"] = _f(np.mean(converged))
    rec["terminated"] = int(ro.terminated.sum())
    return rec


@dataclass
class Evaluation:
    """Everything a report needs."""

    config: dict[str, Any]
    records: list[dict[str, Any]]
    errors: dict[tuple[str, Any, str], np.ndarray]  # (policy, sea, traj) -> valid tracking-error samples
    cross_errors: dict[tuple[str, Any, str], np.ndarray]  # ... and |cross-track error| samples
    showcase: dict[str, Rollout]  # policy -> rollout of the Fig. 5 (sea, trajectory)
    showcase_key: tuple[Any, str]
    showcase_episode: int
    wall_time_s: float = 0.0
    notes: list[str] = field(default_factory=list)
    # policy -> solve-time summary (``solve_time_summary``) for policies that time themselves
    # (``policy.timings``: (wall s, vehicles) per predict call, e.g. mpc); report only, not results.json
    solve_times: dict[str, dict[str, float]] = field(default_factory=dict)

    def results(self) -> dict[str, Any]:
        return {"config": self.config, "results": self.records}


def versions() -> dict[str, str]:
    import gymnasium
    import scipy

    import asv_gym
    out = {"python": platform.python_version(), "asv_gym": asv_gym.__version__, "numpy": np.__version__,
           "scipy": scipy.__version__, "gymnasium": gymnasium.__version__}
    try:
        import torch
        out["torch"] = torch.__version__
    except ImportError:
        pass
    return out


def showcase_choice(sea_states: Sequence[Any]) -> Any:
    """The sea state of the Fig. 5 analogue: the paper's sea if evaluated, else the first."""
    return "paper" if "paper" in sea_states else sea_states[0]


def evaluate(specs: Sequence[PolicySpec], sea_states: Sequence[Any], trajectories: Sequence[str], episodes: int,
             seed_offset: int = 0, episode_s: float = 120.0, progress: bool = True,
             config_extra: dict[str, Any] | None = None) -> Evaluation:
    """Roll out every policy on ``test_seeds(episodes, seed_offset)`` in every (sea state, trajectory)."""
    from tqdm.auto import tqdm

    t0 = time.perf_counter()
    seeds = test_seeds(episodes, seed_offset)
    names = [s.name for s in specs]
    if len(set(names)) != len(names):
        raise ValueError(f"policies given twice: {names}")
    show_sea, show_traj = showcase_choice(list(sea_states)), trajectories[0]
    records: list[dict[str, Any]] = []
    errors: dict[tuple[str, Any, str], np.ndarray] = {}
    cross_errors: dict[tuple[str, Any, str], np.ndarray] = {}
    showcase: dict[str, Rollout] = {}
    per_ep_all: dict[tuple[str, Any, str], dict[str, np.ndarray]] = {}
    timings: dict[str, list[tuple[float, int]]] = {}
    jobs = [(traj, sea, spec) for traj in trajectories for sea in sea_states for spec in specs]
    bar = tqdm(total=len(jobs), desc="eval", unit="run", disable=not progress, dynamic_ncols=True)
    try:
        for traj in trajectories:
            for sea in sea_states:
                envs: dict[tuple, Any] = {}  # one vector env per policy interface (action_mode, ...)
                for spec in specs:
                    bar.set_postfix_str(f"{spec.name} sea={sea} {traj}")
                    key = tuple(sorted(spec.env_kwargs.items()))
                    if key not in envs:
                        envs[key] = make_env(episodes, sea, traj, episode_s, **spec.env_kwargs)
                    env = envs[key]
                    policy = spec.build(env)
                    ro = run_episodes(env, policy, seeds)
                    if getattr(policy, "timings", None):
                        timings.setdefault(spec.name, []).extend(policy.timings)
                    k = (spec.name, sea, traj)
                    per_ep = episode_metrics(ro, episode_s)
                    per_ep_all[k] = per_ep
                    e = ro["tracking_error"]
                    errors[k] = e[~np.isnan(e)]
                    c = ro["cross_track_error"]
                    cross_errors[k] = np.abs(c[~np.isnan(c)])
                    converged = np.isfinite(M.convergence_time(e, ro.time, CONVERGED_M))
                    rec = {"policy": spec.name, "sea_state": sea, "trajectory": traj, "episodes": episodes,
                           "action_mode": spec.env_kwargs.get("action_mode", "rudder")}
                    rec.update(summarize(per_ep, converged, ro))
                    rec["per_episode"] = {
                        "rms_error_m": [_f(v) for v in per_ep["rms_error_m"]],
                        "rms_cross_track_m": [_f(v) for v in per_ep["rms_cross_track_m"]],
                        "convergence_time_s": [_f(v) for v in per_ep["convergence_time_s"]],
                        "initial_state": [[_f(v) for v in row] for row in ro.initial_state],
                        "hs_m": [_f(v) for v in ro.sea.get("hs_m", [])],
                    }
                    rec["seeds"] = list(seeds)
                    records.append(rec)
                    if (sea, traj) == (show_sea, show_traj):
                        showcase[spec.name] = ro
                    bar.update(1)
                for env in envs.values():
                    env.close()
    finally:
        bar.close()
    # paired comparison against the Lyapunov baseline, per (sea state, trajectory)
    for rec in records:
        ref = per_ep_all.get((REFERENCE_POLICY, rec["sea_state"], rec["trajectory"]))
        mine = per_ep_all[(rec["policy"], rec["sea_state"], rec["trajectory"])]
        for key, metric in (("p_beats_lyapunov", "rms_error_m"), ("p_beats_lyapunov_cross_track", "rms_cross_track_m")):
            if ref is None or rec["policy"] == REFERENCE_POLICY:
                rec[key], rec[f"{key}_ci95"] = None, None
                continue
            wins = M.win_indicator(mine[metric], ref[metric])
            rec[key] = _f(wins.mean())
            rec[f"{key}_ci95"] = _ci(M.bootstrap_ci(wins))
    # key order: identification, metrics, paired comparison, per-episode data, seeds
    tail = ("p_beats_lyapunov", "p_beats_lyapunov_ci95", "p_beats_lyapunov_cross_track",
            "p_beats_lyapunov_cross_track_ci95", "per_episode", "seeds")
    records = [{**{k: v for k, v in r.items() if k not in tail}, **{k: r[k] for k in tail}} for r in records]
    # the Fig. 5 episode: median RMS of the reference (or first) policy, the same seed for all
    ref_name = REFERENCE_POLICY if REFERENCE_POLICY in names else names[0]
    rms = per_ep_all[(ref_name, show_sea, show_traj)]["rms_error_m"]
    show_ep = int(np.argsort(rms, kind="stable")[(len(rms) - 1) // 2])
    config = {
        "policies": [{"name": s.name, "source": s.source, "env_kwargs": dict(s.env_kwargs), **s.info} for s in specs],
        "sea_states": list(sea_states), "trajectories": list(trajectories), "episodes": episodes,
        "seed_offset": seed_offset, "episode_s": episode_s, "seeds": list(seeds),
        "seed_rule": f"asv_gym.seeds.test_seeds({episodes}, {seed_offset}); sub-env i of each vector env "
                     "is reset with seeds[i] for every policy",
        "bootstrap": {"method": "percentile", "n_resamples": 9999, "confidence": 0.95, "seed": 0},
        "versions": versions(), **(config_extra or {}),
    }
    ev = Evaluation(config, records, errors, cross_errors, showcase, (show_sea, show_traj), show_ep)
    ev.solve_times = {name: solve_time_summary(t) for name, t in timings.items()}
    for s in specs:
        if s.info.get("ignored_env_kwargs"):
            ev.notes.append(f"{s.name} was trained with env kwargs {s.info['ignored_env_kwargs']}; it is evaluated "
                            "on the benchmark's task (default values for these).")
    ev.wall_time_s = time.perf_counter() - t0
    return ev


def aggregate_iqm(ev: Evaluation, trajectory: str) -> dict[str, tuple[float, float, float]]:
    """Per policy: IQM of per-episode RMS pooled over sea states, stratified-bootstrap CI (strata = seas)."""
    out: dict[str, tuple[float, float, float]] = {}
    for name in [p["name"] for p in ev.config["policies"]]:
        groups = [np.array(r["per_episode"]["rms_error_m"], dtype=float) for r in ev.records
                  if r["policy"] == name and r["trajectory"] == trajectory]
        pooled = np.concatenate(groups)
        lo, hi = M.stratified_bootstrap_ci(groups, M.iqm)
        out[name] = (float(M.iqm(pooled)), lo, hi)
    return out


__all__ = ["evaluate", "Evaluation", "episode_metrics", "summarize", "aggregate_iqm", "EPISODE_METRICS",
           "REFERENCE_POLICY"]
