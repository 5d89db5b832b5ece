"""Evaluation runs: every policy on every (sea state, trajectory), on the same test seeds.

``evaluate`` returns the per-(policy, sea state, trajectory) records of ``results.json``
plus the traces the figures need. Per-episode statistics are taken over the samples at
t = 0, dt, ..., episode end (the reset state included); a record holds the mean over
episodes of each, with a 95 % percentile-bootstrap CI over episodes.
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from asv_gym.provenance import versions
from asv_gym.seeds import SELECTION_OFFSET, test_seeds

from . import metrics as M
from .policies import PolicySpec
from .rollout import Rollout

# recorded in results.json's config.versions, in this order (torch left out where not installed)
EVAL_PACKAGES = ("asv_gym", "numpy", "scipy", "gymnasium", "torch")
REFERENCE_POLICY = "lyapunov"  # p_beats_lyapunov is against this one; 0 of the normalised score
BOUND_POLICY = "oracle"  # clairvoyant MPPI (baselines/oracle.py): its headline is the bound, 1 of the normalised score
CLASSICAL = ("lyapunov", "los_pid", "mpc")  # p_beats[...] is against each of these that ran
WITHIN_M = 0.5
CONVERGED_M = 1.0
STEADY_STATE_AFTER_S = 30.0  # asv_gym.tasks.STEADY_STATE_AFTER_S (the rule is documented there)
LOW_FREQUENCY_CUTOFF_HZ = 0.05  # metrics.split_frequencies
# per-episode metric -> name of its CI key in results.json
EPISODE_METRICS: dict[str, str] = {
    "rms_error_m": "rms_error_ci95", "mean_abs_error_m": "mean_abs_error_ci95",
    "median_error_m": "median_error_ci95", "p95_error_m": "p95_error_ci95", "max_error_m": "max_error_ci95",
    "within_0_5m": "within_0_5m_ci95", "convergence_time_s": "convergence_time_ci95",
    "steering_effort_rad": "steering_effort_ci95", "steering_rate_rad": "steering_rate_ci95",
    "rms_cross_track_m": "rms_cross_track_ci95", "rms_along_track_m": "rms_along_track_ci95",
    "within_0_5m_cross_track": "within_0_5m_cross_track_ci95",
    "convergence_time_cross_track_s": "convergence_time_cross_track_ci95",
    # steady state: the samples after STEADY_STATE_AFTER_S (the same window for every policy)
    "steady_rms_error_m": "steady_rms_error_ci95", "steady_rms_cross_track_m": "steady_rms_cross_track_ci95",
    "steady_within_0_5m": "steady_within_0_5m_ci95", "steady_p95_error_m": "steady_p95_error_ci95",
    # the steady-state cross-track error split at LOW_FREQUENCY_CUTOFF_HZ: what a controller can
    # cancel (low) and the wave-frequency motion (wave)
    "steady_cross_track_low_m": "steady_cross_track_low_ci95",
    "steady_cross_track_wave_m": "steady_cross_track_wave_ci95",
    # control error: the navigation estimate against the reference (= the true error without sensors)
    "rms_control_error_m": "rms_control_error_ci95", "steady_rms_control_error_m": "steady_rms_control_error_ci95",
    "steady_rms_control_cross_track_m": "steady_rms_control_cross_track_ci95",
    "propulsive_energy_kj": "propulsive_energy_ci95", "episode_return": "episode_return_ci95",
}
# the metric a task's headline uses, by its ``headline_error``
HEADLINE_METRIC = {"true": "steady_rms_error_m", "control": "steady_rms_control_error_m"}
# higher is better for these; lower for every other metric
HIGHER_IS_BETTER = ("within_0_5m", "within_0_5m_cross_track", "steady_within_0_5m", "episode_return")


def episode_metrics(ro: Rollout, episode_s: float, steady_after_s: float = STEADY_STATE_AFTER_S,
                    params: Any = None) -> dict[str, np.ndarray]:
    """(N,) arrays of the per-episode metrics of a rollout (definitions: ``_episode_metrics``)."""
    # an episode shorter than the steady-state window (or ended before it) has NaN steady metrics
    with warnings.catch_warnings(), np.errstate(invalid="ignore", divide="ignore"):
        warnings.simplefilter("ignore", RuntimeWarning)
        return _episode_metrics(ro, episode_s, steady_after_s, params)


def _episode_metrics(ro: Rollout, episode_s: float, steady_after_s: float = STEADY_STATE_AFTER_S,
                     params: Any = None) -> dict[str, np.ndarray]:
    """(N,) arrays of the per-episode metrics of a rollout.

    Convergence time: ``metrics.convergence_time`` with |e| < 1 m; an episode that never
    settles counts as ``episode_s`` (censored at the time limit). The ``*_cross_track``
    variants use the cross-track error alone (what the rudder controls). ``steady_*``: the
    samples at t >= ``steady_after_s``. Propulsive energy: sum of thrust x speed over ground x
    dt, with the thrust of eq. 8 (``KayakParams``: f T_max (1 - U / u_0), U over ground as the
    advance-speed proxy); the fixed cruise thrust in ``rudder`` mode makes it nearly the same for
    every policy there. ``episode_return``: the sum of the env's rewards.
    """
    from asv_gym.physics.params import KayakParams
    from baselines.common import HullModel

    hull = HullModel(params if params is not None else KayakParams())
    e = ro["tracking_error"]
    c = ro["cross_track_error"]
    alpha = ro["rudder_angle"]
    t = ro.time
    dt = float(t[1] - t[0]) if len(t) > 1 else 0.1
    # split the steady-state window alone: the convergence transient before it would ring into both parts
    low, wave = M.split_frequencies(M.after(c, t, steady_after_s), dt, LOW_FREQUENCY_CUTOFF_HZ)
    thrust = hull.thrust_n(ro["thrust_fraction"], ro["speed"])  # eq. 8, U over ground as the advance speed
    e_ss, ce = M.after(e, t, steady_after_s), ro["control_error"]
    return {
        "rms_error_m": M.rms(e), "mean_abs_error_m": M.mean_abs(e), "median_error_m": M.percentile_abs(e, 50),
        "p95_error_m": M.percentile_abs(e, 95), "max_error_m": M.max_abs(e),
        "within_0_5m": M.fraction_within(e, WITHIN_M),
        "convergence_time_s": M.convergence_time(e, ro.time, CONVERGED_M, never=episode_s),
        "steering_effort_rad": M.mean_abs(alpha), "steering_rate_rad": M.total_variation(alpha),
        "rms_cross_track_m": M.rms(c), "rms_along_track_m": M.rms(ro["along_track_error"]),
        "within_0_5m_cross_track": M.fraction_within(c, WITHIN_M),
        "convergence_time_cross_track_s": M.convergence_time(c, ro.time, CONVERGED_M, never=episode_s),
        "steady_rms_error_m": M.rms(e_ss), "steady_rms_cross_track_m": M.rms(M.after(c, t, steady_after_s)),
        "steady_within_0_5m": M.fraction_within(e_ss, WITHIN_M), "steady_p95_error_m": M.percentile_abs(e_ss, 95),
        "steady_cross_track_low_m": M.rms(low), "steady_cross_track_wave_m": M.rms(wave),
        "rms_control_error_m": M.rms(ce), "steady_rms_control_error_m": M.rms(M.after(ce, t, steady_after_s)),
        "steady_rms_control_cross_track_m": M.rms(M.after(ro["control_cross_track_error"], t, steady_after_s)),
        "propulsive_energy_kj": M.propulsive_energy_j(thrust[1:], ro["speed"][1:], dt) / 1e3,
        "episode_return": np.nansum(ro["reward"], axis=0),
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
        rec[key] = _f(_nanmean_last(v)) if np.isfinite(v).any() else None  # NaN: ended before the window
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
    leaderboard: dict[str, Any] = field(default_factory=dict)  # ``leaderboard(ev)``, in results.json

    def results(self) -> dict[str, Any]:
        return {"config": self.config, "leaderboard": self.leaderboard, "results": self.records}


def showcase_choice(sea_states: Sequence[Any]) -> Any:
    """The sea state of the Fig. 5 analogue: the paper's sea if evaluated, else the first."""
    return "paper" if "paper" in sea_states else sea_states[0]


SPLITS = ("test", "validation")


def seeds_of(split: str, n: int, offset: int = 0) -> list[int]:
    """The ``n`` episode seeds of ``split`` from ``offset`` (``asv_gym.seeds``; range-checked).
    Validation seeds start at ``SELECTION_OFFSET``: the training-time EvalCallback's seeds
    (``validation_seed(0 .. eval_envs)``) picked the runs' checkpoints and are not reused."""
    if isinstance(offset, bool) or not isinstance(offset, int) or offset < 0:
        raise ValueError(f"seed offset {offset!r} must be an integer >= 0 (negative offsets reach the seeds of "
                         "training and of the training-time validation)")
    if split == "test":
        return test_seeds(n, offset)
    from asv_gym.seeds import validation_seed

    start = validation_seed(SELECTION_OFFSET + offset, n)
    return [start + k for k in range(n)]


def version_kwargs(env_version: int) -> dict[str, Any]:
    """The env kwargs of version ``env_version``'s hull model: none for v1 (``KayakParams()`` is v1's, so a
    v1 evaluation builds the very env it always built), ``params`` otherwise."""
    if env_version == 1:
        return {}
    from asv_gym.physics.params import params_for_env_version

    return {"params": params_for_env_version(env_version)}


def task_env_kwargs(spec: PolicySpec, task: Any) -> dict[str, Any] | None:
    """The env kwargs of ``spec`` on ``task`` (None: the task is not for this policy).

    A classical baseline adapts to any task (it reads the env's config), so the task's kwargs
    win. An agent's interface (action mode, preview, timing, memory) is fixed by its training:
    it runs on tasks of its action mode only, its interface kwargs over the task's.
    """
    if task is None:
        return dict(spec.env_kwargs)
    kw = task.kwargs()
    if spec.info.get("kind") in ("baseline", "planner"):  # they read the env's config: any task
        return {**spec.env_kwargs, **kw}
    if spec.env_kwargs.get("action_mode", "rudder") != task.action_mode:
        return None
    if any(k in kw and spec.env_kwargs[k] != kw[k] for k in spec.env_kwargs):
        return None  # e.g. a hull-timing agent on a clock-timing task: another error definition
    return {**kw, **spec.env_kwargs}


def evaluate(specs: Sequence[PolicySpec], sea_states: Sequence[Any], trajectories: Sequence[str], episodes: int,
             seed_offset: int = 0, episode_s: float = 120.0, progress: bool = True,
             config_extra: dict[str, Any] | None = None, task: Any = None,
             split: str = "test", env_version: int = 1, workers: int | str = 1, pool: Any = None) -> Evaluation:
    """Roll out every policy on ``test_seeds(episodes, seed_offset)`` in every (sea state, trajectory).

    ``task`` (an ``asv_gym.tasks.Task``, optional) adds its env kwargs, reset options,
    steady-state window and headline error; ``sea_states``, ``trajectories``, ``episodes`` and
    ``episode_s`` are still the caller's (``python -m eval --tasks`` passes the task's own).
    ``split="validation"`` runs the validation seeds instead of the held-out test seeds: for
    choosing between trained agents without touching the test episodes (``asv_gym.seeds``).
    ``env_version`` picks the hull model (``ASVTracking-v<N>``); an agent trained on another
    version is not evaluated (a note says so), the classical baselines and planners run on any.
    ``workers``: processes for the rollouts (an int >= 1 or "auto", ``eval.jobs``); 1 runs them here,
    more give the same results (each job in a fresh env, gathered in job order); ``pool``: an open
    ``eval.jobs.worker_pool`` to run them in.
    """
    from tqdm.auto import tqdm

    from .jobs import EvalJob, resolve_workers, run_job, run_job_in_fresh_env, run_jobs  # it imports this module

    t0 = time.perf_counter()
    if split not in SPLITS:
        raise ValueError(f"unknown seed split {split!r}; valid: {', '.join(SPLITS)}")
    seeds = seeds_of(split, episodes, seed_offset)
    names = [s.name for s in specs]
    if len(set(names)) != len(names):
        raise ValueError(f"policies given twice: {names}")
    notes: list[str] = []
    if split == "validation":
        notes.append("Validation seeds (model selection), not the held-out test seeds: not a benchmark result.")
    from asv_gym.versions import ENV_VERSIONS

    if env_version not in ENV_VERSIONS:
        raise ValueError(f"unknown env version {env_version!r}; valid: {', '.join(map(str, ENV_VERSIONS))}")
    hull = version_kwargs(env_version)
    runnable = []
    for spec in specs:
        kw = task_env_kwargs(spec, task)
        trained_on = spec.info.get("env_version")
        if trained_on is not None and trained_on != env_version:
            notes.append(f"{spec.name} was trained on ASVTracking-v{trained_on} and is not evaluated on "
                         f"ASVTracking-v{env_version}'s hull model.")
            continue
        if kw is None:
            clash = {k: v for k, v in spec.env_kwargs.items() if task.kwargs().get(k, v) != v}
            notes.append(f"{spec.name} (trained with {clash or spec.env_kwargs}) is not evaluated on task "
                         f"{task.name!r}, which sets {({k: task.kwargs().get(k) for k in clash}) or task.action_mode}.")
        else:
            runnable.append((spec, kw))
    if not runnable:
        where = f"task {task.name!r} ({task.action_mode!r} actions)" if task is not None else "this env"
        raise ValueError(f"no policy of {names} can run {where} on ASVTracking-v{env_version}")
    specs = [s for s, _ in runnable]
    names = [s.name for s in specs]
    reset_options = dict(task.reset_options) if task is not None and task.reset_options else None
    steady_after = task.steady_state_after_s if task is not None else STEADY_STATE_AFTER_S
    headline = HEADLINE_METRIC[task.headline_error if task is not None else "true"]
    show_sea, show_traj = showcase_choice(list(sea_states)), trajectories[0]
    records: list[dict[str, Any]] = []
    errors: dict[tuple[str, Any, str], np.ndarray] = {}
    cross_errors: dict[tuple[str, Any, str], np.ndarray] = {}
    showcase: dict[str, Rollout] = {}
    per_ep_all: dict[tuple[str, Any, str], dict[str, np.ndarray]] = {}
    timings: dict[str, list[tuple[float, int]]] = {}
    jobs = [EvalJob(traj, sea, spec, kw, episodes, episode_s, hull, list(seeds), reset_options, steady_after,
                    (sea, traj) == (show_sea, show_traj)) for traj in trajectories for sea in sea_states
            for spec, kw in runnable]
    n_workers = resolve_workers(workers, len(jobs))
    bar = tqdm(total=len(jobs), desc="eval", unit="run", disable=not progress, dynamic_ncols=True)
    try:
        if n_workers == 1:  # serial: one vector env per (trajectory, sea, policy interface), shared
            results, envs, group = [], {}, None
            for job in jobs:
                if (job.traj, job.sea) != group:  # the next (trajectory, sea): the last one's envs are done
                    for env in envs.values():
                        env.close()
                    envs, group = {}, (job.traj, job.sea)
                bar.set_postfix_str(f"{job.spec.name} sea={job.sea} {job.traj}")
                key = tuple(sorted((k, repr(v)) for k, v in job.kw.items()))
                if key not in envs:
                    envs[key] = job.make_env()
                results.append(run_job(job, envs[key]))
                bar.update(1)
            for env in envs.values():
                env.close()
        else:  # each job in a fresh env of the same construction, in a worker process (eval.jobs)
            def done(i: int, _: Any) -> None:
                bar.set_postfix_str(f"{jobs[i].spec.name} sea={jobs[i].sea} {jobs[i].traj}")
                bar.update(1)

            results = run_jobs(run_job_in_fresh_env, jobs, n_workers, done, pool)
    finally:
        bar.close()
    for job, res in zip(jobs, results, strict=True):
        k = (job.spec.name, job.sea, job.traj)
        records.append(res.record)
        per_ep_all[k], errors[k], cross_errors[k] = res.per_ep, res.errors, res.cross_errors
        if res.timings:
            timings.setdefault(job.spec.name, []).extend(res.timings)
        if res.rollout is not None:
            showcase[job.spec.name] = res.rollout
    # paired comparisons per (sea state, trajectory): against Lyapunov (whole-episode RMS, the
    # historical keys) and against every classical baseline that ran (the headline metric)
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
        rec["p_beats"] = {}
        for base in CLASSICAL:
            other = per_ep_all.get((base, rec["sea_state"], rec["trajectory"]))
            if other is None or base == rec["policy"]:
                continue
            wins = M.win_indicator(mine[headline], other[headline])
            rec["p_beats"][base] = {"metric": headline, "p": _f(wins.mean()), "ci95": _ci(M.bootstrap_ci(wins))}
    # key order: identification, metrics, paired comparison, per-episode data, seeds
    tail = ("p_beats_lyapunov", "p_beats_lyapunov_ci95", "p_beats_lyapunov_cross_track",
            "p_beats_lyapunov_cross_track_ci95", "p_beats", "per_episode", "seeds")
    records = [{**{k: v for k, v in r.items() if k not in tail}, **{k: r[k] for k in tail}} for r in records]
    # the Fig. 5 episode: median RMS of the reference (or first) policy, the same seed for all
    ref_name = REFERENCE_POLICY if REFERENCE_POLICY in names else names[0]
    rms = per_ep_all[(ref_name, show_sea, show_traj)]["rms_error_m"]
    show_ep = int(np.argsort(rms, kind="stable")[(len(rms) - 1) // 2])
    config = {
        "policies": [{"name": s.name, "source": s.source, "env_kwargs": dict(kw), **s.info} for s, kw in runnable],
        "sea_states": list(sea_states), "trajectories": list(trajectories), "episodes": episodes,
        "seed_offset": seed_offset, "episode_s": episode_s, "seeds": list(seeds),
        "seed_rule": (f"asv_gym.seeds.test_seeds({episodes}, {seed_offset})" if split == "test" else
                      f"asv_gym.seeds.validation_seed({SELECTION_OFFSET + seed_offset} + k), k < {episodes}")
        + "; sub-env i of each vector env is reset with seeds[i] for every policy", "split": split,
        "bootstrap": {"method": "percentile", "n_resamples": 9999, "confidence": 0.95, "seed": 0},
        "steady_state_after_s": steady_after, "headline_metric": headline,
        "low_frequency_cutoff_hz": LOW_FREQUENCY_CUTOFF_HZ,
        "task": task.to_dict() if task is not None else None, "env_id": f"ASVTracking-v{env_version}",
        "versions": versions(EVAL_PACKAGES), **(config_extra or {}),
    }
    ev = Evaluation(config, records, errors, cross_errors, showcase, (show_sea, show_traj), show_ep)
    ev.solve_times = {name: solve_time_summary(t) for name, t in timings.items()}
    ev.notes.extend(notes)
    for s in specs:
        if s.info.get("ignored_env_kwargs"):
            ev.notes.append(f"{s.name} was trained with env kwargs {s.info['ignored_env_kwargs']}; it is evaluated "
                            "on the benchmark's conditions (" + (f"task {task.name!r}" if task is not None
                                                                 else "the env's defaults") + ").")
    ev.leaderboard = leaderboard(ev)
    ev.wall_time_s = time.perf_counter() - t0
    return ev


# the leaderboard's columns: (metric, label); the task's headline metric leads
LEADERBOARD_METRICS: tuple[tuple[str, str], ...] = (
    ("steady_rms_error_m", "steady RMS (m)"), ("steady_rms_control_error_m", "steady RMS, control (m)"),
    ("rms_error_m", "RMS (m)"), ("convergence_time_s", "convergence (s)"),
    ("steady_within_0_5m", "steady within 0.5 m"), ("steady_p95_error_m", "steady p95 (m)"),
    ("steady_cross_track_low_m", "steady cross, low-freq (m)"),
    ("steady_cross_track_wave_m", "steady cross, wave-freq (m)"),
    ("steering_effort_rad", "steering |alpha| (rad)"), ("steering_rate_rad", "steering TV (rad)"),
    ("propulsive_energy_kj", "energy (kJ)"), ("episode_return", "return"),
)


def leaderboard(ev: Evaluation) -> dict[str, Any]:
    """Per policy and metric: the mean over every episode of the evaluation (all sea states and
    trajectories), a stratified-bootstrap 95 % CI (strata = the (sea, trajectory) combinations),
    and per classical baseline the paired probability of beating it on the headline metric."""
    names = [p["name"] for p in ev.config["policies"]]
    headline = ev.config.get("headline_metric", "steady_rms_error_m")
    metrics = [headline] + [m for m, _ in LEADERBOARD_METRICS if m != headline]
    rows: dict[str, Any] = {}
    for name in names:
        recs = [r for r in ev.records if r["policy"] == name]
        row: dict[str, Any] = {}
        for m in metrics:
            groups = [np.array([np.nan if v is None else v for v in r["per_episode"][m]], dtype=float) for r in recs]
            pooled = np.concatenate(groups)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                mean = np.nanmean(pooled) if np.isfinite(pooled).any() else np.nan
            row[m] = {"mean": _f(mean), "ci95": _ci(M.stratified_bootstrap_ci(groups, _nanmean_last))}
        row["terminated"] = int(sum(r["terminated"] for r in recs))
        row["episodes"] = int(sum(r["episodes"] for r in recs))
        row["p_beats"] = {}
        for base in CLASSICAL:
            if base == name or base not in names:
                continue
            wins = []
            for r in recs:
                other = next(o for o in ev.records if o["policy"] == base and o["sea_state"] == r["sea_state"]
                             and o["trajectory"] == r["trajectory"])
                wins.append(M.win_indicator(np.array(r["per_episode"][headline], dtype=float),
                                            np.array(other["per_episode"][headline], dtype=float)))
            w = np.concatenate(wins)
            row["p_beats"][base] = {"p": _f(w.mean()), "ci95": _ci(M.stratified_bootstrap_ci(wins, _nanmean_last))}
        rows[name] = row
    best = {}
    for m in metrics:
        vals = {n: rows[n][m]["mean"] for n in names if rows[n][m]["mean"] is not None}
        if vals and m != "propulsive_energy_kj":
            pick = max if m in HIGHER_IS_BETTER else min
            best[m] = pick(vals, key=vals.get)
    out = {"headline_metric": headline, "metrics": metrics, "rows": rows, "best": best}
    if BOUND_POLICY in names and REFERENCE_POLICY in names:  # only then: runs without the oracle stay as they were
        out["bound"] = bound_and_scores(ev, names, headline, rows)
    return out


def bound_and_scores(ev: Evaluation, names: list[str], headline: str, rows: dict[str, Any]) -> dict[str, Any]:
    """The bound (the oracle's mean headline) and per policy the normalised score
    (lyapunov - x) / (lyapunov - oracle) of the mean headlines (``metrics.normalised_score``; 0 = the
    paper's Lyapunov law, 1 = the bound), written into ``rows[name]["normalised_score"]``. CI: paired
    stratified bootstrap (strata = the (sea, trajectory) combinations; one episode draw for all
    policies, so the three means of a resample come from the same episodes)."""
    combos = list(dict.fromkeys((r["sea_state"], r["trajectory"]) for r in ev.records))
    by = {(r["policy"], r["sea_state"], r["trajectory"]): r for r in ev.records}
    strata = [np.array([[np.nan if v is None else v for v in by[(n, *c)]["per_episode"][headline]] for n in names],
                       dtype=float) for c in combos]
    z, o = names.index(REFERENCE_POLICY), names.index(BOUND_POLICY)

    def scores(x: np.ndarray) -> np.ndarray:
        m = _nanmean_last(x)  # (..., P)
        return np.asarray(M.normalised_score(m, m[..., z:z + 1], m[..., o:o + 1]))

    value, lo, hi = M.paired_stratified_bootstrap(strata, scores)
    for k, n in enumerate(names):
        rows[n]["normalised_score"] = {"mean": _f(value[k]), "ci95": _ci((lo[k], hi[k]))}
    return {"policy": BOUND_POLICY, "metric": headline, "mean": rows[BOUND_POLICY][headline]["mean"],
            "ci95": rows[BOUND_POLICY][headline]["ci95"], "zero": REFERENCE_POLICY,
            "score": f"({REFERENCE_POLICY} - x) / ({REFERENCE_POLICY} - {BOUND_POLICY}) of the mean {headline}",
            "clairvoyant": True}


def _nanmean_last(x: np.ndarray, axis: int = -1) -> np.ndarray:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return np.nanmean(x, axis=axis)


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
           "REFERENCE_POLICY", "BOUND_POLICY", "CLASSICAL", "bound_and_scores", "HEADLINE_METRIC", "leaderboard",
           "LEADERBOARD_METRICS",
           "task_env_kwargs"]
