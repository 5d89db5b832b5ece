"""Aggregate report of a sweep folder: ``report/summary.json``, ``report/report.md``, ``report/report.html``.

Reads ``trials/*/result.json`` (written by ``train.sweep.run_trial``) and computes, with
``train.aggregate``:

* per task and algo: learning curve of the validation RMS tracking error (median across
  seeds, 95 % bootstrap band of the median);
* per algo: held-out RMS tracking error (per episode; for a ``{task: NAME}`` task its headline metric,
  ``scores``) over every task, seed and episode:
  IQM and mean, 95 % stratified-bootstrap CIs across runs (strata = tasks);
* probability of improvement between every ordered pair of algos (lower RMS is better);
* per task: a leaderboard ordered by IQM;
* the classical baselines (``CLASSICAL_BASELINES``, deterministic: one run each) on each task's
  held-out seeds, under the agents' evaluation conditions: the probability that an algo's run beats
  each of them, and a performance profile (share of runs with a held-out RMS below tau, averaged
  over tasks; figure ``profile.png``), baselines included (Agarwal et al. 2021).

Every file is written atomically (``asv_gym.io``); the Markdown/HTML rendering is eval's
(``eval.report.render_markdown`` / ``render_html``). ``python -m train.sweep_report DIR``
rebuilds the report of a sweep folder.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

from asv_gym.io import atomic_write, atomic_write_text

from . import aggregate as A

METRIC = "rms_error_m"
CLASSICAL_BASELINES = ("lyapunov", "los_pid")  # mpc left out by default: slow (write_sweep_report(classical=...))
PROFILE_POINTS = 41


def _f(x: Any) -> float | None:
    x = float(x)
    return x if np.isfinite(x) else None


def load_results(sweep_dir: Path, trial_ids: list[str] | None = None) -> tuple[list[dict[str, Any]], list[str]]:
    """Finished trials' results (in ``trial_ids`` order when given) and the ids without a result."""
    trials_dir = sweep_dir / "trials"
    ids = trial_ids if trial_ids is not None else sorted(p.name for p in trials_dir.iterdir() if p.is_dir()) \
        if trials_dir.exists() else []
    results, missing = [], []
    for tid in ids:
        p = trials_dir / tid / "result.json"
        if p.exists():
            results.append(json.loads(p.read_text()))
        else:
            missing.append(tid)
    return results, missing


def censored(values: list[float | None], env_kwargs: dict[str, Any]) -> list[float]:
    """Per-episode headline scores with an episode that ended before the steady-state window (None:
    it left the track, ``max_distance_m``) scored at that distance, a lower bound of its error: a
    failure must count against a policy (the IQM and the profiles need finite scores), not drop out."""
    from asv_gym.envs.config import ARGUMENTS

    cap = float(env_kwargs.get("max_distance_m", next(a.default for a in ARGUMENTS if a.name == "max_distance_m")))
    return [cap if v is None or not np.isfinite(v) else float(v) for v in values]


def scores(r: dict[str, Any]) -> list[float]:
    """A trial's per-episode held-out scores: the task's headline metric for a ``{task: NAME}`` trial
    (steady-state RMS of its headline error, ``censored``), else the whole-episode RMS tracking error."""
    h = r["heldout"]
    return censored(h["headline"], h["env_kwargs"]) if "headline" in h else h[METRIC]


def classical_heldout(results: list[dict[str, Any]], names: tuple[str, ...] = CLASSICAL_BASELINES) -> dict[str, Any]:
    """Per task and classical baseline: the per-episode held-out scores (``scores``) on the seeds and
    conditions the task's agents were evaluated on (``train.sweep.heldout_evaluation``: the sea states,
    trajectories, episode length and seeds of its ``heldout``; a benchmark task's whole protocol), in
    the same episode order."""
    from asv_gym.tasks import get_task
    from eval.evaluate import evaluate
    from eval.policies import baseline_spec

    out: dict[str, Any] = {}
    for r in results:
        t = r["task"]
        if t in out or not names:
            continue
        h = r["heldout"]
        bench = get_task(h["task"]["name"]) if h.get("task") else None
        episode_s = h.get("episode_s", float(r["env_kwargs"].get("episode_s", 120.0)))
        ev = evaluate([baseline_spec(n) for n in names], h["sea_states"], h["trajectories"], h["episodes"],
                      h["seed_offset"], float(episode_s), progress=False, task=bench,
                      env_version=h.get("env_version", 1))
        if ev.config["seeds"] != h["seeds"]:
            raise RuntimeError(f"task {t}: baseline seeds {ev.config['seeds']} differ from the agents' {h['seeds']}")
        metric = h.get("headline_metric", METRIC)
        out[t] = {n: [v for rec in ev.records if rec["policy"] == n for v in rec["per_episode"][metric]]
                  for n in names}
        if "headline" in h:
            out[t] = {n: censored(v, h["env_kwargs"]) for n, v in out[t].items()}
    return out


def _classical_stats(agents: list[str], tasks: list[str], strata: Any, classical: dict[str, Any],
                     n_resamples: int) -> dict[str, Any]:
    """P(algo run beats baseline) per (algo, baseline) and the performance profiles of algos and baselines."""
    bases = list(dict.fromkeys(b for t in classical.values() for b in t))
    poi = []
    for x in agents:
        for b in bases:
            common = [t for t in tasks if t in classical and b in classical[t] and strata(x, [t])]
            if not common:
                continue
            sx = A.run_scores(strata(x, common))
            sy = [np.array([np.mean(classical[t][b])]) for t in common]  # one deterministic run per task
            poi.append({"x": x, "y": b, "tasks": common, "p": _f(A.probability_of_improvement(sx, sy)),
                        "ci95": [_f(v) for v in A.probability_of_improvement_ci(sx, sy, n_resamples=n_resamples)]})
    runs = {a: A.run_scores(strata(a, tasks)) for a in agents}
    runs.update({b: [np.array([np.mean(classical[t][b])]) for t in tasks if t in classical and b in classical[t]]
                 for b in bases})
    runs = {k: v for k, v in runs.items() if v}
    every = np.concatenate([np.concatenate(v) for v in runs.values()])
    lo, hi = float(every.min()), float(every.max())
    taus = np.linspace(0.9 * lo, 1.1 * hi, PROFILE_POINTS)
    profiles = {}
    for k, v in runs.items():
        prof = A.performance_profile(v, taus, lower_is_better=True)
        plo, phi = A.performance_profile_ci(v, taus, lower_is_better=True, n_resamples=min(n_resamples, 2000))
        profiles[k] = {"profile": [_f(x) for x in prof], "ci95_low": [_f(x) for x in plo],
                       "ci95_high": [_f(x) for x in phi], "classical": k in bases}
    return {"classical": classical, "probability_of_improvement_over_classical": poi,
            "performance_profile": {"taus_m": [_f(x) for x in taus], "profiles": profiles,
                                    "definition": "share of runs with mean held-out RMS < tau, mean over tasks"}}


def summarize(results: list[dict[str, Any]], n_resamples: int = A.N_RESAMPLES,
              classical: dict[str, Any] | None = None) -> dict[str, Any]:
    """All numbers of the report (JSON-ready); ``classical``: ``classical_heldout``'s scores (optional)."""
    agents = list(dict.fromkeys(r["agent"] for r in results))
    tasks = list(dict.fromkeys(r["task"] for r in results))
    by: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for r in results:
        by.setdefault((r["agent"], r["task"]), []).append(r)
    for v in by.values():
        v.sort(key=lambda r: r["seed"])

    def strata(agent: str, only: list[str]) -> list[list[list[float]]]:
        return [[scores(r) for r in by[(agent, t)]] for t in only if (agent, t) in by]

    aggregate: dict[str, Any] = {}
    for a in agents:
        s = strata(a, tasks)
        aggregate[a] = {
            "tasks": [t for t in tasks if (a, t) in by], "runs": sum(len(x) for x in s),
            "episodes": sum(len(run) for x in s for run in x),
            "iqm": _f(A.pooled(s, "iqm")), "iqm_ci95": [_f(v) for v in A.stratified_run_ci(s, "iqm",
                                                                                             n_resamples=n_resamples)],
            "mean": _f(A.pooled(s, "mean")), "mean_ci95": [_f(v) for v in A.stratified_run_ci(s, "mean",
                                                                                               n_resamples=n_resamples)],
        }
    poi = []
    for x in agents:
        for y in agents:
            if x == y:
                continue
            common = [t for t in tasks if (x, t) in by and (y, t) in by]
            if not common:
                continue
            sx, sy = A.run_scores(strata(x, common)), A.run_scores(strata(y, common))
            poi.append({"x": x, "y": y, "tasks": common, "p": _f(A.probability_of_improvement(sx, sy)),
                        "ci95": [_f(v) for v in A.probability_of_improvement_ci(sx, sy, n_resamples=n_resamples)]})
    leaderboard: dict[str, list[dict[str, Any]]] = {}
    curves: dict[str, dict[str, Any]] = {}
    for t in tasks:
        rows = []
        curves[t] = {}
        for a in agents:
            if (a, t) not in by:
                continue
            s = strata(a, [t])
            runs = by[(a, t)]
            rows.append({"agent": a, "algo": runs[0]["algo"], "seeds": [r["seed"] for r in runs],
                         "iqm": _f(A.pooled(s, "iqm")),
                         "iqm_ci95": [_f(v) for v in A.stratified_run_ci(s, "iqm", n_resamples=n_resamples)],
                         "mean": _f(A.pooled(s, "mean")),
                         "mean_ci95": [_f(v) for v in A.stratified_run_ci(s, "mean", n_resamples=n_resamples)],
                         "per_seed_mean": [_f(np.mean(scores(r))) for r in runs],
                         "num_timesteps": [r["num_timesteps"] for r in runs],
                         "train_s": [_f(r["train_s"]) for r in runs]})
            vc = [(r["validation"]["timesteps"], r["validation"][METRIC]) for r in runs
                  if r["validation"]["timesteps"] and np.isfinite(r["validation"][METRIC]).all()]
            if vc:
                grid, vals = A.align_curves(vc)
                med, lo, hi = A.curve_band(vals)
                curves[t][a] = {"timesteps": [int(x) for x in grid], "median": [_f(v) for v in med],
                                "ci95_low": [_f(v) for v in lo], "ci95_high": [_f(v) for v in hi], "runs": len(vc)}
        rows.sort(key=lambda r: (r["iqm"] is None, r["iqm"]))
        for k, r in enumerate(rows, 1):
            r["rank"] = k
        leaderboard[t] = rows
    trials = [{"id": r["id"], "agent": r["agent"], "algo": r["algo"], "task": r["task"], "seed": r["seed"],
               "num_timesteps": r["num_timesteps"], "generation": r["generation"], "resumed": r["resumed"],
               "host": r["host"], "train_s": _f(r["train_s"]), "eval_s": _f(r["eval_s"]),
               "heldout_mean": _f(np.mean(scores(r))), "heldout_iqm": _f(A.iqm(scores(r))),
               "heldout_episodes": len(scores(r)),
               "heldout_seeds": [r["heldout"]["seeds"][0], r["heldout"]["seeds"][-1]]} for r in results]
    headlines = sorted({r["heldout"]["headline_metric"] for r in results if "headline_metric" in r["heldout"]})
    metric = "held-out RMS tracking error per episode (m), lower is better"
    if headlines:
        metric = (f"held-out score per episode (m), lower is better: a benchmark task's headline metric "
                  f"({', '.join(headlines)}: steady-state RMS of its headline error), else the RMS tracking error")
    out = {"metric": metric,
           "bootstrap": {"method": "percentile, runs resampled within each task", "confidence": A.CONFIDENCE,
                         "n_resamples": n_resamples, "seed": 0},
           "agents": agents, "tasks": tasks, "aggregate": aggregate, "probability_of_improvement": poi,
           "leaderboard": leaderboard, "learning_curves": curves, "trials": trials}
    if classical:
        out.update(_classical_stats(agents, tasks, lambda a, only: strata(a, [t for t in only if (a, t) in by]),
                                    classical, n_resamples))
    return out


def _ci(v: float | None, ci: list[float | None], d: int = 3) -> str:
    if v is None:
        return "n/a"
    if not ci or ci[0] is None:
        return f"{v:.{d}f}"
    return f"{v:.{d}f} [{ci[0]:.{d}f}, {ci[1]:.{d}f}]"


def fig_curves(curves: dict[str, Any], task: str, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4), dpi=110)
    for k, (agent, c) in enumerate(curves.items()):
        t = np.array(c["timesteps"], dtype=float)
        med = np.array([np.nan if v is None else v for v in c["median"]], dtype=float)
        lo = np.array([np.nan if v is None else v for v in c["ci95_low"]], dtype=float)
        hi = np.array([np.nan if v is None else v for v in c["ci95_high"]], dtype=float)
        ax.plot(t, med, f"C{k}-o", ms=3, label=f"{agent} (median of {c['runs']} seeds)")
        if np.isfinite(lo).any():
            ax.fill_between(t, lo, hi, color=f"C{k}", alpha=0.2)
    ax.set_xlabel("timesteps")
    ax.set_ylabel("validation RMS tracking error (m)")
    ax.set_title(f"learning curves, task {task}")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    atomic_write(path, lambda p: fig.savefig(p, format="png"), suffix=".png")
    plt.close(fig)


def fig_profile(pp: dict[str, Any], path: Path, xlabel: str = "tau: held-out RMS tracking error (m)",
                ylabel: str = "fraction of runs with RMS < tau", marks: tuple[float, ...] = ()) -> None:
    """Performance profiles: algos with their 95 % band, classical baselines dashed; ``marks``: vertical
    reference lines (the normalised score's 0 and 1)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    taus = np.array(pp["taus_m"] if "taus_m" in pp else pp["taus"], dtype=float)
    fig, ax = plt.subplots(figsize=(7, 4), dpi=110)
    for k, (name, p) in enumerate(pp["profiles"].items()):
        y = np.array(p["profile"], dtype=float)
        ax.step(taus, y, f"C{k}" + ("--" if p["classical"] else "-"), where="post", label=name)
        lo = np.array([np.nan if v is None else v for v in p["ci95_low"]], dtype=float)
        hi = np.array([np.nan if v is None else v for v in p["ci95_high"]], dtype=float)
        if np.isfinite(lo).any():
            ax.fill_between(taus, lo, hi, step="post", color=f"C{k}", alpha=0.2)
    for x in marks:
        ax.axvline(x, color="0.6", lw=0.8)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_ylim(-0.02, 1.02)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    atomic_write(path, lambda p: fig.savefig(p, format="png"), suffix=".png")
    plt.close(fig)


def build_blocks(s: dict[str, Any], figures: dict[str, str], command: str, missing: list[str],
                 timing: dict[str, Any] | None) -> list[tuple]:
    b: list[tuple] = [("h1", "asv-gym sweep report")]
    b.append(("p", f"Command: `{command}`"))
    n_runs = len(s["trials"])
    b.append(("p", f"{n_runs} finished trials: algos {', '.join(s['agents'])}; tasks {', '.join(s['tasks'])}. "
                   f"Metric: {s['metric']}, on the held-out test seeds (`asv_gym.seeds.test_seeds`), of each "
                   "run's best validation model."))
    if missing:
        b.append(("p", f"Not finished (left out): {', '.join(missing)}. Continue with `--resume`."))
    if timing:
        b.append(("p", f"Ray start {timing.get('ray_start_s', float('nan')):.1f} s, sweep wall time "
                       f"{timing.get('wall_s', float('nan')):.1f} s, resources {timing.get('resources')}."))
    b.append(("h2", "Method"))
    b.append(("p", "IQM (`scipy.stats.trim_mean(x, 0.25)`) and mean of the per-episode RMS of every episode of every "
                   "seed pooled; 95 % percentile-bootstrap CIs resample runs (seeds) with replacement within each "
                   "task, with all of a drawn run's episodes (rliable's stratified bootstrap; the seed is the unit, "
                   f"{s['bootstrap']['n_resamples']} resamples). Probability of improvement P(X < Y): per task, the "
                   "share of (X run, Y run) pairs where X's mean held-out RMS is lower (ties half), averaged over "
                   "tasks. Learning curves: validation RMS (fixed validation seeds) at each evaluation, median "
                   "across seeds with a 95 % bootstrap band of the median."))
    b.append(("h2", "Aggregate over all tasks"))
    b.append(("table", ["algo", "tasks", "runs", "episodes", "IQM RMS (m) [95 % CI]", "mean RMS (m) [95 % CI]"],
              [[a, str(len(v["tasks"])), str(v["runs"]), str(v["episodes"]), _ci(v["iqm"], v["iqm_ci95"]),
                _ci(v["mean"], v["mean_ci95"])] for a, v in s["aggregate"].items()]))
    if s["probability_of_improvement"]:
        b.append(("h2", "Probability of improvement"))
        b.append(("table", ["X", "Y", "tasks", "P(X better than Y) [95 % CI]"],
                  [[p["x"], p["y"], str(len(p["tasks"])), _ci(p["p"], p["ci95"], 2)]
                   for p in s["probability_of_improvement"]]))
    if s.get("probability_of_improvement_over_classical"):
        b.append(("h2", "Against the classical baselines"))
        b.append(("p", "The classical baselines are deterministic: one run each, on every task's held-out seeds "
                       "and conditions. P(X better than baseline): per task, the share of X's runs with a lower mean "
                       "held-out score (the metric above), averaged over tasks; CI by resampling X's runs within "
                       "each task."))
        b.append(("table", ["X", "baseline", "tasks", "P(X better than baseline) [95 % CI]"],
                  [[p["x"], p["y"], str(len(p["tasks"])), _ci(p["p"], p["ci95"], 2)]
                   for p in s["probability_of_improvement_over_classical"]]))
    if "profile" in figures:
        b.append(("img", figures["profile"], "Performance profiles: " + s["performance_profile"]["definition"]
                  + " (algos solid, 95 % band resampling runs within each task; classical baselines dashed)."))
    for t in s["tasks"]:
        b.append(("h2", f"Task {t}"))
        b.append(("table", ["rank", "algo", "seeds", "IQM RMS (m) [95 % CI]", "mean RMS (m) [95 % CI]",
                            "per-seed mean RMS (m)", "steps"],
                  [[str(r["rank"]), r["agent"], str(len(r["seeds"])), _ci(r["iqm"], r["iqm_ci95"]),
                    _ci(r["mean"], r["mean_ci95"]), ", ".join(f"{v:.3f}" for v in r["per_seed_mean"] if v is not None),
                    ", ".join(str(n) for n in r["num_timesteps"])] for r in s["leaderboard"][t]]))
        if t in figures:
            b.append(("img", figures[t], f"Validation RMS tracking error against timesteps, task {t}: median across "
                                         "seeds, shaded 95 % bootstrap band of the median."))
    b.append(("h2", "Trials"))
    b.append(("table", ["trial", "seed", "steps", "resumed", "host", "train (s)", "eval (s)", "held-out mean RMS (m)"],
              [[r["id"], str(r["seed"]), str(r["num_timesteps"]), "yes" if r["resumed"] else "no", r["host"],
                f"{r['train_s']:.1f}", f"{r['eval_s']:.1f}", f"{r['heldout_mean']:.3f}"] for r in s["trials"]],
              "left"))
    return b


def write_sweep_report(sweep_dir: str | Path, trial_ids: list[str] | None = None, command: str = "",
                       timing: dict[str, Any] | None = None, n_resamples: int = A.N_RESAMPLES,
                       classical: tuple[str, ...] = CLASSICAL_BASELINES) -> dict[str, Path]:
    """Write ``report/`` of a sweep folder (figures, summary.json, report.md, report.html; each atomically);
    ``classical``: the baselines evaluated on the tasks' held-out seeds (() for none)."""
    from eval.report import render_html, render_markdown

    sweep_dir = Path(sweep_dir)
    results, missing = load_results(sweep_dir, trial_ids)
    folder = sweep_dir / "report"
    folder.mkdir(parents=True, exist_ok=True)
    s = summarize(results, n_resamples, classical_heldout(results, classical)) if results else {
        "agents": [], "tasks": [], "aggregate": {}, "probability_of_improvement": [], "leaderboard": {},
        "learning_curves": {}, "trials": [], "metric": "", "bootstrap": {"n_resamples": n_resamples}}
    s["missing"] = missing
    s["timing"] = timing
    figures: dict[str, str] = {}
    for k, (t, c) in enumerate(s["learning_curves"].items()):
        if c:
            figures[t] = f"curves_{k}.png"
            fig_curves(c, t, folder / figures[t])
    if s.get("performance_profile"):
        figures["profile"] = "profile.png"
        fig_profile(s["performance_profile"], folder / figures["profile"])
    blocks = build_blocks(s, figures, command, missing, timing)
    paths = {"summary": folder / "summary.json", "markdown": folder / "report.md", "html": folder / "report.html"}
    atomic_write_text(paths["summary"], json.dumps(s, indent=1, allow_nan=False) + "\n")
    atomic_write_text(paths["markdown"], render_markdown(blocks))
    atomic_write_text(paths["html"], render_html(blocks, folder))
    return paths


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m train.sweep_report", description=__doc__.split("\n")[0])
    p.add_argument("sweep_dir", help="sweep folder (holds trials/)")
    args = p.parse_args(argv)
    if not (Path(args.sweep_dir) / "trials").is_dir():
        p.error(f"{args.sweep_dir} is not a sweep folder (no trials/)")
    paths = write_sweep_report(args.sweep_dir, command="python -m train.sweep_report " + args.sweep_dir)
    print(f"report: {paths['markdown']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
