"""``python -m train.study``: the multi-seed study of trained agents, from ``python -m eval`` reports.

Train several seeds per algorithm, evaluate them all in one run on the tasks' held-out test seeds,
run the bound (``oracle``) on the same tasks, then aggregate::

    python -m eval --tasks line curves realistic paper_platform --env-version 2 \\
        --policies lyapunov los_pid mpc runs/ppo_s1 ... runs/sac_s5 --out reports/study_v2
    python -m eval --tasks line curves realistic hover --env-version 2 \\
        --policies oracle mppi lyapunov los_pid mpc --episodes 5 --out reports/bound_v2   # or one run per task
    python -m train.study reports/study_v2 --bound reports/bound_v2 \\
        --algo 'ppo=runs/ppo_s*' --algo 'sac=runs/sac_s*' --out reports/study

``--algo NAME=PATTERN[,PATTERN...]`` groups the eval report's policies (their names as the report
shows them, shell-style patterns) into one algorithm's runs (seeds). Statistics, as rliable
recommends (Agarwal et al. 2021, ``train.aggregate``): the run (seed), not the episode, is the unit.

* Per task: the IQM of the headline metric (steady-state RMS, m; lower is better) over every episode
  of every run, with a bootstrap CI that resamples runs; each run's mean.
* Per task, with ``--bound``: each run's **normalised score** (lyapunov - x) / (lyapunov - oracle)
  of the task's mean headline (0 = the paper's Lyapunov law, 1 = the clairvoyant bound; eval's
  definition), from the bound report's Lyapunov and oracle on the same episodes. Over tasks: the
  IQM of the (task, run) scores with a CI resampling runs within each task, and the performance
  profile (share of runs with a score above tau, mean over tasks) with its pointwise CI.
* The probability of improvement of each algorithm over each classical baseline (P(a run's mean
  headline < the baseline's), mean over tasks; CI resampling runs).

The bound report must hold the same test seeds; its Lyapunov episodes must equal the study's to
1e-9 (both are deterministic), which checks that the two reports pair episode for episode.
Writes ``study.json``, ``study.md`` and ``profile.png`` into ``--out``; bad input: exit 2.
"""

from __future__ import annotations

import argparse
import fnmatch
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

from asv_gym.io import atomic_write_json, atomic_write_text

from . import aggregate as A
from .sweep_report import censored

CLASSICAL = ("lyapunov", "los_pid", "mpc")
ZERO, BOUND = "lyapunov", "oracle"
PROFILE_TAUS = np.linspace(-0.5, 1.0, 151)


class StudyError(ValueError):
    """Bad input: a missing report, an unknown policy pattern, reports that do not pair."""


def load_tasks(folder: Path) -> dict[str, dict[str, Any]]:
    """``{task: results.json}`` of an eval report folder (one sub-folder per task, or one task's report)."""
    index = folder / "results.json"
    if not index.is_file():
        raise StudyError(f"{folder}: no results.json (not a python -m eval report)")
    try:
        data = json.loads(index.read_text())
        if "results" in data and (data["config"].get("task") or {}).get("name"):  # a one-task report
            return {data["config"]["task"]["name"]: data}
        names = list(data["tasks"])
    except (ValueError, KeyError, TypeError, AttributeError):
        raise StudyError(f"{index}: not the report of python -m eval --tasks ...") from None
    out = {}
    for t in names:
        try:
            out[t] = json.loads((folder / t / "results.json").read_text())
        except (OSError, ValueError) as e:
            raise StudyError(f"{folder / t / 'results.json'}: {e}") from None
    return out


def merged_tasks(folders: list[Path]) -> dict[str, dict[str, Any]]:
    """``load_tasks`` of several reports (e.g. one bound run per task, run in parallel), merged."""
    out: dict[str, dict[str, Any]] = {}
    for f in folders:
        for t, res in load_tasks(f).items():
            if t in out:
                raise StudyError(f"task {t} is in two of the reports {', '.join(map(str, folders))}")
            out[t] = res
    return out


def episode_scores(res: dict[str, Any], policy: str) -> tuple[np.ndarray, list[int]] | None:
    """The headline score of every episode of ``policy`` (combinations in the report's order) and the
    seeds; None if the policy did not run there. An episode that left the track scores the cap."""
    cfg = res["config"]
    headline = cfg["headline_metric"]
    env = (cfg.get("task") or {}).get("env_kwargs") or {}
    recs = [r for r in res["results"] if r["policy"] == policy]
    if not recs:
        return None
    vals = [v for r in recs for v in censored(r["per_episode"][headline], env)]
    return np.array(vals, dtype=float), [s for r in recs for s in r["seeds"]]


def groups(policies: list[str], specs: list[str]) -> dict[str, list[str]]:
    """``--algo NAME=PATTERN[,PATTERN]`` -> {NAME: [policy, ...]} (report order)."""
    out: dict[str, list[str]] = {}
    for spec in specs:
        name, sep, pats = spec.partition("=")
        if not sep or not name or not pats:
            raise StudyError(f"--algo {spec!r} must be NAME=PATTERN[,PATTERN...]")
        if name in out:
            raise StudyError(f"--algo {name} given twice")
        hits = [p for p in policies if any(fnmatch.fnmatchcase(p, q) for q in pats.split(","))]
        if not hits:
            raise StudyError(f"--algo {spec!r} matches no policy of the report; it has: {', '.join(policies)}")
        out[name] = hits
    return out


def _ci(x: Any) -> list[float | None]:
    """Bounds (a pair, or a pointwise band) as JSON: NaN (no resampling possible) as null."""
    return [None if not np.isfinite(v) else float(v) for v in x]


def _norm(x: float, zero: float, bound: float) -> float:
    return float((zero - x) / (zero - bound))


def summarize(tasks: dict[str, dict[str, Any]], algos: dict[str, list[str]],
              bound: dict[str, dict[str, Any]] | None, n_resamples: int = A.N_RESAMPLES) -> dict[str, Any]:
    """Every statistic of the study (module docstring) as a JSON-ready mapping."""
    out: dict[str, Any] = {"tasks": {}, "algos": algos, "definition": {
        "headline": "steady-state RMS of the task's headline error (m), lower is better",
        "normalised_score": f"({ZERO} - x) / ({ZERO} - {BOUND}) of the task's mean headline; 0 = {ZERO}, "
                            f"1 = the clairvoyant bound"}}
    norm_runs: dict[str, list[np.ndarray]] = {}
    classical_norm: dict[str, list[np.ndarray]] = {}
    poi_x: dict[str, list[np.ndarray]] = {a: [] for a in algos}
    poi_y: dict[tuple[str, str], list[np.ndarray]] = {}
    for t, res in tasks.items():
        row: dict[str, Any] = {"headline_metric": res["config"]["headline_metric"], "algos": {}, "classical": {}}
        seeds = None
        zero_bound = None
        if bound is not None and t in bound:
            z, o = episode_scores(bound[t], ZERO), episode_scores(bound[t], BOUND)
            if z is not None and o is not None:
                zero_bound = (float(z[0].mean()), float(o[0].mean()))
                row["bound"] = {"oracle_mean": zero_bound[1], "lyapunov_mean": zero_bound[0],
                                "oracle_iqm": float(A.iqm(o[0]))}
                mine = episode_scores(res, ZERO)
                if mine is not None:
                    if mine[1] != z[1]:
                        raise StudyError(f"task {t}: the bound report ran seeds {z[1][:3]}..., the study "
                                         f"{mine[1][:3]}...: they do not pair")
                    if not np.allclose(mine[0], z[0], rtol=0.0, atol=1e-9):
                        raise StudyError(f"task {t}: lyapunov differs between the reports (another env "
                                         "version or task definition?): they do not pair")
        for b in CLASSICAL:
            sc = episode_scores(res, b)
            if sc is None:
                continue
            seeds = seeds or sc[1]
            c = {"mean": float(sc[0].mean()), "iqm": float(A.iqm(sc[0]))}
            if zero_bound is not None:
                c["normalised_score"] = _norm(c["mean"], *zero_bound)
                classical_norm.setdefault(b, []).append(np.array([c["normalised_score"]]))
            row["classical"][b] = c
        for a, members in algos.items():
            found = [(p, sc) for p in members if (sc := episode_scores(res, p)) is not None]
            runs = [sc for _, sc in found]
            if not runs:
                continue
            if seeds is not None and any(r[1] != seeds for r in runs):
                raise StudyError(f"task {t}: the runs of {a} were evaluated on other seeds than the baselines")
            mat = [r[0] for r in runs]
            means = np.array([m.mean() for m in mat])
            entry: dict[str, Any] = {
                "runs": [p for p, _ in found], "run_means": means.tolist(),
                "iqm": A.pooled([mat]), "iqm_ci95": _ci(A.stratified_run_ci([mat], n_resamples=n_resamples))}
            if zero_bound is not None:
                ns = np.array([_norm(m, *zero_bound) for m in means])
                entry["normalised_scores"] = ns.tolist()
                entry["normalised_iqm"] = float(A.iqm(ns))
                entry["normalised_iqm_ci95"] = _ci(A.stratified_run_ci([[np.array([v]) for v in ns]],
                                                                       n_resamples=n_resamples))
                norm_runs.setdefault(a, []).append(ns)
            entry["p_improvement"] = {}
            for b, c in row["classical"].items():
                y = [np.array([c["mean"]])]
                entry["p_improvement"][b] = {"p": A.probability_of_improvement([means], y),
                                             "ci95": _ci(A.probability_of_improvement_ci([means], y,
                                                                                          n_resamples=n_resamples))}
                poi_y.setdefault((a, b), []).append(y[0])
            poi_x[a].append(means)
            row["algos"][a] = entry
        out["tasks"][t] = row
    out["aggregate"] = _aggregate(out, norm_runs, classical_norm, n_resamples)
    return out


def _aggregate(out: dict[str, Any], norm_runs: dict[str, list[np.ndarray]],
               classical_norm: dict[str, list[np.ndarray]], n_resamples: int) -> dict[str, Any]:
    """Across tasks: normalised-score IQM with CIs, P(improvement) over each baseline, the profiles."""
    agg: dict[str, Any] = {"normalised": {}, "p_improvement": {}, "profile": None}
    for a, per_task in norm_runs.items():
        strata = [[np.array([v]) for v in ns] for ns in per_task]
        agg["normalised"][a] = {"tasks": len(per_task), "iqm": A.pooled(strata),
                                "iqm_ci95": _ci(A.stratified_run_ci(strata, n_resamples=n_resamples))}
    for b, per_task in classical_norm.items():
        agg["normalised"][b] = {"tasks": len(per_task), "iqm": A.pooled([[x] for x in per_task]),
                                "iqm_ci95": [None, None]}
    for a in out["algos"]:
        for b in CLASSICAL:
            xs = [out["tasks"][t]["algos"][a]["run_means"] for t in out["tasks"]
                  if a in out["tasks"][t]["algos"] and b in out["tasks"][t]["classical"]]
            ys = [[out["tasks"][t]["classical"][b]["mean"]] for t in out["tasks"]
                  if a in out["tasks"][t]["algos"] and b in out["tasks"][t]["classical"]]
            if xs:
                agg["p_improvement"][f"{a} < {b}"] = {
                    "tasks": len(xs), "p": A.probability_of_improvement(xs, ys),
                    "ci95": _ci(A.probability_of_improvement_ci(xs, ys, n_resamples=n_resamples))}
    runs = {**{a: v for a, v in norm_runs.items()}, **classical_norm}
    if runs:
        prof = {}
        for k, v in runs.items():
            lo, hi = A.performance_profile_ci(v, PROFILE_TAUS, n_resamples=min(n_resamples, 2000))
            prof[k] = {"profile": A.performance_profile(v, PROFILE_TAUS).tolist(), "ci95_low": _ci(lo),
                       "ci95_high": _ci(hi), "classical": k in classical_norm}
        agg["profile"] = {"taus": PROFILE_TAUS.tolist(), "profiles": prof,
                          "definition": "share of runs with a normalised score > tau, mean over the tasks with a bound"}
    return agg


def fig_profile(profile: dict[str, Any], path: Path) -> None:
    """The performance profile of the normalised score: algorithms with 95 % bands, baselines dashed."""
    from .sweep_report import fig_profile as draw

    draw(profile, path, xlabel="tau: normalised score (0 = Lyapunov law, 1 = clairvoyant bound)",
         ylabel="fraction of runs with score > tau", marks=(0.0, 1.0))


def _fmt(v: Any, ci: Any = None, d: int = 3) -> str:
    if v is None:
        return "-"
    s = f"{v:.{d}f}"
    if ci and ci[0] is not None:
        s += f" [{ci[0]:.{d}f}, {ci[1]:.{d}f}]"
    return s


def markdown(s: dict[str, Any], command: str) -> str:
    """The study as markdown tables (one per task, then the aggregate)."""
    lines = ["# Multi-seed study", "", f"Command: `{command}`", "",
             f"Headline: {s['definition']['headline']}. Normalised score: {s['definition']['normalised_score']}.",
             "IQM over runs and episodes; 95 % CIs resample runs (seeds).", ""]
    for t, row in s["tasks"].items():
        lines += [f"## {t}", "", "| policy | runs | IQM headline (m) [95 % CI] | run means | normalised score |"
                  + "".join(f" P(< {b}) |" for b in row["classical"]), "|---|--:|--:|---|--:|"
                  + "--:|" * len(row["classical"])]
        for a, e in row["algos"].items():
            ns = _fmt(e.get("normalised_iqm"), e.get("normalised_iqm_ci95"), 2)
            lines.append(f"| {a} | {len(e['runs'])} | {_fmt(e['iqm'], e['iqm_ci95'])} | "
                         + ", ".join(f"{m:.3f}" for m in e["run_means"]) + f" | {ns} |"
                         + "".join(f" {_fmt(e['p_improvement'][b]['p'], e['p_improvement'][b]['ci95'], 2)} |"
                                   for b in row["classical"]))
        for b, c in row["classical"].items():
            ns = _fmt(c.get("normalised_score"), None, 2)
            lines.append(f"| {b} | 1 | {_fmt(c['iqm'])} | {c['mean']:.3f} | {ns} |" + " |" * len(row["classical"]))
        if "bound" in row:
            lines.append(f"| oracle (bound) | 1 | {_fmt(row['bound']['oracle_iqm'])} | "
                         f"{row['bound']['oracle_mean']:.3f} | 1.00 |" + " |" * len(row["classical"]))
        lines.append("")
    agg = s["aggregate"]
    if agg["normalised"]:
        lines += ["## Across tasks", "", "| policy | tasks | IQM normalised score [95 % CI] |", "|---|--:|--:|"]
        lines += [f"| {k} | {v['tasks']} | {_fmt(v['iqm'], v['iqm_ci95'], 2)} |" for k, v in agg["normalised"].items()]
        lines.append("")
    if agg["p_improvement"]:
        lines += ["| comparison | tasks | P(improvement) [95 % CI] |", "|---|--:|--:|"]
        lines += [f"| {k} | {v['tasks']} | {_fmt(v['p'], v['ci95'], 2)} |" for k, v in agg["p_improvement"].items()]
        lines.append("")
    if agg["profile"]:
        lines += ["![performance profile](profile.png)", ""]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m train.study", description=__doc__.splitlines()[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("report", help="python -m eval --tasks ... report folder with every run and the baselines")
    p.add_argument("--bound", nargs="+", metavar="DIR",
                   help="eval reports with oracle and lyapunov on the same test seeds, one or several (their tasks "
                        "are merged; a task in two is refused) (default: none, no normalised scores)")
    p.add_argument("--algo", action="append", default=[], metavar="NAME=PATTERN[,PATTERN]", required=True,
                   help="an algorithm and the report's policies that are its runs (repeatable)")
    p.add_argument("--out", required=True, metavar="DIR", help="folder for study.json, study.md, profile.png")
    p.add_argument("--resamples", type=int, default=A.N_RESAMPLES, metavar="N",
                   help=f"bootstrap resamples, in [100, 100000] (default {A.N_RESAMPLES})")
    args = p.parse_args(argv)
    if not 100 <= args.resamples <= 100_000:
        p.error(f"--resamples {args.resamples} must be in [100, 100000]")
    from asv_gym.io import folder_problem

    problem = folder_problem(args.out)
    if problem:
        p.error(f"--out {args.out}: {problem}")
    try:
        tasks = load_tasks(Path(args.report))
        bound = merged_tasks([Path(d) for d in args.bound]) if args.bound else None
        policies = list(dict.fromkeys(r["policy"] for res in tasks.values() for r in res["results"]))
        study = summarize(tasks, groups(policies, args.algo), bound, args.resamples)
    except StudyError as e:
        p.error(str(e))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    command = "python -m train.study " + " ".join(sys.argv[1:] if argv is None else argv)
    if study["aggregate"]["profile"]:
        fig_profile(study["aggregate"]["profile"], out / "profile.png")
    atomic_write_json(out / "study.json", study)
    atomic_write_text(out / "study.md", markdown(study, command))
    print(f"study: {out / 'study.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
