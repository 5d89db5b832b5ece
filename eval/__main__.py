"""``python -m eval`` / ``asv-eval``: evaluate policies on held-out seeds and write a report.

Examples::

    python -m eval                                   # lyapunov, los_pid, ppo, sac; 8 sea states -> reports/latest
    python -m eval --policies lyapunov los_pid       # the baselines only
    python -m eval --policies lyapunov runs/ppo_s0/export_best --sea-states 3 paper --episodes 50
    python -m eval --trajectories line circle --out reports/circle

Every policy runs the same episodes (``asv_gym.seeds.test_seeds(episodes, seed)``). The
report (report.md, report.html, results.json, PNG figures) is written to a temporary folder
next to ``--out`` and moved into place only when complete. Bad arguments (unknown policy,
sea state or trajectory; missing or corrupt policy files) exit with status 2 and write nothing.
"""

from __future__ import annotations

import argparse
import os
import shlex
import shutil
import sys
import tempfile
from pathlib import Path
from typing import Any

DEFAULT_POLICIES = ("lyapunov", "los_pid", "ppo", "sac")
DEFAULT_SEA_STATES = ("0", "1", "2", "3", "4", "5", "paper", "paper_consistent")
DEFAULT_TRAJECTORIES = ("line",)
DEFAULT_OUT = "reports/latest"
REPORT_MARKERS = ("results.json", "report.md")


class UsageError(ValueError):
    """A bad command-line value (exit status 2)."""


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m eval", description=__doc__.splitlines()[0],
                                epilog="Report: report.md / report.html / results.json in --out.")
    p.add_argument("--out", default=DEFAULT_OUT, metavar="DIR", help=f"report folder (default {DEFAULT_OUT})")
    p.add_argument("--policies", nargs="+", default=list(DEFAULT_POLICIES), metavar="NAME_OR_PATH",
                   help="lyapunov, los_pid, mpc, ppo, sac (train/pretrained/<name>) or exported policy folders; "
                        f"names win over same-named folders, write ./NAME (default: {' '.join(DEFAULT_POLICIES)})")
    p.add_argument("--sea-states", nargs="+", default=list(DEFAULT_SEA_STATES), metavar="SEA",
                   help=f"WMO codes 0-6, paper, paper_consistent (default: {' '.join(DEFAULT_SEA_STATES)})")
    p.add_argument("--trajectories", nargs="+", default=list(DEFAULT_TRAJECTORIES), metavar="TRAJ",
                   help="line, circle, lawnmower, figure8, random, hover (default: line)")
    p.add_argument("--episodes", type=int, default=20, metavar="N", help="episodes per (policy, sea, trajectory)")
    p.add_argument("--seed", type=int, default=0, metavar="OFFSET", help="offset into the test seeds (default 0)")
    p.add_argument("--episode-s", type=float, default=120.0, metavar="S", help="episode length in s (default 120)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    return p


def _parse_unique(values: list[str], check: Any, what: str, convert: Any = str) -> list[Any]:
    """Each value converted and checked (its ValueError becomes a UsageError), no repeats."""
    out: list[Any] = []
    for v in values:
        x = convert(v)
        try:
            check(x)
        except ValueError as e:
            raise UsageError(str(e)) from None
        if x in out:
            raise UsageError(f"{what} {v!r} given twice")
        out.append(x)
    return out


def parse_sea_states(values: list[str]) -> list[Any]:
    from asv_gym.physics.sea_states import get_sea_state

    return _parse_unique(values, get_sea_state, "sea state", lambda v: int(v) if v.isdigit() else v)


def parse_trajectories(values: list[str]) -> list[str]:
    from asv_gym.trajectories import check_trajectory_name

    return _parse_unique(values, check_trajectory_name, "trajectory")


def check_target(out: Path) -> None:
    """Refuse to replace a file or a non-empty folder that is not a report."""
    if out.exists() or out.is_symlink():
        if not out.is_dir() or out.is_symlink():
            raise UsageError(f"--out {str(out)!r} exists and is not a folder")
        if any(out.iterdir()) and not any((out / m).exists() for m in REPORT_MARKERS):
            raise UsageError(f"--out {str(out)!r} is a non-empty folder that holds no report "
                             f"({', '.join(REPORT_MARKERS)}); refusing to replace it")


def publish(tmp: Path, out: Path) -> None:
    """Move the finished report ``tmp`` to ``out``; an existing report is swapped out, then deleted."""
    if not out.exists():
        os.replace(tmp, out)
        return
    old = out.with_name(f".{out.name}.old-{os.getpid()}")
    os.replace(out, old)
    try:
        os.replace(tmp, out)
    except OSError:
        os.replace(old, out)
        raise
    shutil.rmtree(old, ignore_errors=True)


def print_summary(ev: Any) -> None:
    from rich.console import Console
    from rich.table import Table

    from .report import fmt_ci, sea_label

    cfg = ev.config
    by = {(r["policy"], r["sea_state"], r["trajectory"]): r for r in ev.records}
    console = Console()
    if not console.is_terminal:  # piped: no wrapping of the CI cells at 80 columns
        console = Console(width=max(80, 12 + 22 * len(cfg["sea_states"])))
    for traj in cfg["trajectories"]:
        for title, key, ci_key in (("RMS tracking error (m)", "rms_error_m", "rms_error_ci95"),
                                   ("RMS cross-track error (m)", "rms_cross_track_m", "rms_cross_track_ci95")):
            table = Table(title=f"{title}, trajectory '{traj}': mean [95 % CI] over {cfg['episodes']} episodes")
            table.add_column("policy")
            for s in cfg["sea_states"]:
                table.add_column(sea_label(s), justify="right")
            for p in cfg["policies"]:
                table.add_row(p["name"], *[fmt_ci(by[(p["name"], s, traj)], key, ci_key) for s in cfg["sea_states"]])
            console.print(table)


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    args = build_parser().parse_args(argv)
    out = Path(args.out)
    try:
        from asv_gym.seeds import test_seeds

        from .policies import PolicyError, resolve_policy

        if args.episodes < 1:
            raise UsageError(f"--episodes {args.episodes} must be >= 1")
        if not (1.0 <= args.episode_s <= 3600.0):
            raise UsageError(f"--episode-s {args.episode_s} must be in [1, 3600]")
        try:
            test_seeds(args.episodes, args.seed)
        except ValueError as e:
            raise UsageError(f"--seed {args.seed} / --episodes {args.episodes}: {e}") from None
        seas = parse_sea_states(args.sea_states)
        trajs = parse_trajectories(args.trajectories)
        if len(set(args.policies)) != len(args.policies):
            raise UsageError(f"a policy is given twice in --policies {' '.join(args.policies)}")
        check_target(out)
        try:
            specs = [resolve_policy(p) for p in args.policies]
        except PolicyError as e:
            raise UsageError(str(e)) from None
    except UsageError as e:
        print(f"python -m eval: error: {e}", file=sys.stderr)
        return 2

    from .evaluate import evaluate
    from .report import write_report

    ev = evaluate(specs, seas, trajs, args.episodes, args.seed, args.episode_s, progress=not args.no_progress)
    created_parent = not out.parent.exists()
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.tmp-", dir=out.parent))
    try:
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o777 & ~umask)  # mkdtemp makes it 0700
        write_report(ev, tmp, "python -m eval" + ("" if not argv else " " + shlex.join(argv)))
        publish(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        if created_parent:
            try:
                out.parent.rmdir()
            except OSError:
                pass
        raise
    print_summary(ev)
    print(f"report: {out / 'report.md'} (and report.html, results.json); wall time {ev.wall_time_s:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
