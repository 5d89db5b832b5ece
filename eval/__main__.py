"""``python -m eval`` / ``asv-eval``: evaluate policies on held-out seeds and write a report.

Examples::

    python -m eval                                   # lyapunov, los_pid, mpc, ppo, ppo_direct, sac; 8 seas
    python -m eval --policies lyapunov los_pid       # the baselines only
    python -m eval --policies lyapunov runs/ppo_s0/export_best --sea-states 3 paper --episodes 50
    python -m eval --trajectories line circle --out reports/circle
    python -m eval --tasks line realistic --policies lyapunov los_pid mpc ppo --video   # named tasks

``--tasks`` runs named benchmark tasks (``asv_gym.tasks``): each fixes its sea states,
trajectories, env kwargs, episodes and episode length (``--episodes`` / ``--episode-s`` may
shorten a run; the report then says it is not the task's protocol). One task: its report at
``--out``; several: ``--out/<task>/`` each, and an index report with every leaderboard at ``--out``.

Every policy runs the same episodes (``asv_gym.seeds.test_seeds(episodes, seed)``). The
report (report.md, report.html, results.json, PNG figures) is written to a temporary folder
next to ``--out`` and swapped into place only when complete (an atomic exchange of the two
folders on Linux: an interruption at any moment leaves the old or the new report at ``--out``).
An existing ``--out`` is replaced only if it is a report this command wrote and holds nothing
else (its manifest ``.asv-gym-report.json`` lists every file, ``eval.report_folder``); any other
non-empty folder, the working directory and its parents are refused before any evaluation.
Bad arguments (unknown policy, sea state or trajectory; missing or corrupt policy files; an
``--out`` that cannot be written; a ``--workers`` that is not ``auto`` or an integer >= 1) exit
with status 2 and write nothing.

``--workers N`` runs the rollouts, one job per (policy, sea state, trajectory), in N worker
processes (``eval.jobs``; default ``auto`` = min(CPU count, jobs, 8)); ``--workers 1`` runs them in
this process. ``results.json`` is the same byte for byte for every N.
"""

from __future__ import annotations

import argparse
import ctypes
import errno
import os
import re
import shlex
import shutil
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

DEFAULT_POLICIES = ("lyapunov", "los_pid", "mpc", "ppo", "ppo_direct", "sac")
DEFAULT_SEA_STATES = ("0", "1", "2", "3", "4", "5", "paper", "paper_consistent")
DEFAULT_TRAJECTORIES = ("line",)
DEFAULT_OUT = "reports/latest"
MAX_EPISODES = 10_000  # per (policy, sea state, trajectory): the traces of one vector env stay in memory


class UsageError(ValueError):
    """A bad command-line value (exit status 2)."""


class HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """'(default: X)' appended unless the help already names its default."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        if "default" in text or action.default in (None, False, argparse.SUPPRESS) or not action.option_strings:
            return text
        return super()._get_help_string(action) or text


def prog_name() -> str:
    """``asv-eval`` when run through the console script, else ``python -m eval``."""
    base = os.path.basename(sys.argv[0]) if sys.argv and sys.argv[0] else ""
    if base in ("", "-c", "-m") or base.endswith(".py"):
        return "python -m eval"
    return base


def build_parser() -> argparse.ArgumentParser:
    from asv_gym.versions import ENV_VERSIONS

    p = argparse.ArgumentParser(prog=prog_name(), description=__doc__.splitlines()[0], formatter_class=HelpFormatter,
                                epilog="Report: report.md / report.html / results.json in --out.")
    p.add_argument("--out", default=DEFAULT_OUT, metavar="DIR", help=f"report folder (default {DEFAULT_OUT})")
    p.add_argument("--policies", nargs="+", default=list(DEFAULT_POLICIES), metavar="NAME_OR_PATH",
                   help="lyapunov, los_pid, mpc, ppo, ppo_direct, sac, ppo_hover (train/pretrained/<name>), "
                        "oracle (clairvoyant MPPI: the bound; slow) and mppi (its realisable variant), "
                        "exported policy folders or "
                        "training run folders (their export_best/ or export/); names win over same-named "
                        f"folders, write ./NAME (default: {' '.join(DEFAULT_POLICIES)})")
    p.add_argument("--tasks", nargs="+", default=None, metavar="TASK",
                   help="named benchmark tasks (asv_gym.tasks: paper, line, curves, realistic, paper_platform, "
                        "hover); they fix sea states, trajectories and env kwargs (default: none, use --sea-states "
                        "and --trajectories)")
    p.add_argument("--sea-states", nargs="+", default=None, metavar="SEA",
                   help=f"WMO codes 0-6, paper, paper_consistent (default: {' '.join(DEFAULT_SEA_STATES)})")
    p.add_argument("--trajectories", nargs="+", default=None, metavar="TRAJ",
                   help="line, circle, lawnmower, figure8, random, hover (default: line)")
    p.add_argument("--episodes", type=int, default=None, metavar="N",
                   help="episodes per (policy, sea, trajectory) (default: 20, or the task's)")
    p.add_argument("--seed", type=int, default=None, metavar="OFFSET",
                   help="offset into the test seeds (default 0, or the task's)")
    p.add_argument("--episode-s", type=float, default=None, metavar="S",
                   help="episode length in s (default 120, or the task's)")
    p.add_argument("--validation", action="store_true",
                   help="run the validation seeds instead of the held-out test seeds, to choose between trained "
                        "agents without looking at the test episodes (default: test seeds)")
    p.add_argument("--env-version", type=int, default=1, choices=ENV_VERSIONS, metavar="N",
                   help="hull model: ASVTracking-v<N> (asv_gym.versions; 2 = the BEM-consistent one); agents "
                        "trained on another version are left out with a note (default: 1)")
    p.add_argument("--video", action="store_true",
                   help="also render one episode per policy, side by side on the same seed, as episode.mp4 "
                        "(embedded in report.html; needs imageio-ffmpeg) and episode.gif (in report.md) "
                        "(default: no video)")
    p.add_argument("--video-speed", type=float, default=10.0, metavar="X",
                   help="playback speed-up of the video, in [1, 100]; 1 = real time, every control step a frame "
                        "(default 10)")
    p.add_argument("--workers", default="auto", metavar="N",
                   help="processes for the rollouts: an integer >= 1 or auto = min(CPU count, jobs, 8); 1 runs "
                        "every job in this process; the results are the same for any N (default: auto)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar (default: shown)")
    p.add_argument("--log-hist", action="store_true",
                   help="logarithmic count axis on the error histograms, so the tail is visible (default: linear)")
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
    from asv_gym.physics.sea.states import get_sea_state

    return _parse_unique(values, get_sea_state, "sea state", lambda v: int(v) if v.isdigit() else v)


def parse_trajectories(values: list[str]) -> list[str]:
    from asv_gym.trajectories import check_trajectory_name

    return _parse_unique(values, check_trajectory_name, "trajectory")


def check_target(out: Path) -> None:
    """Refuse a file, the working directory or a parent of it, and any non-empty folder that is
    not a report this command wrote (``eval.report_folder``): nothing of the user's is replaced."""
    from .report_folder import ReportFolderError
    from .report_folder import check_target as _check

    try:
        _check(out)
    except ReportFolderError as e:
        raise UsageError(str(e)) from None


def folder_problem(path: Path) -> str | None:
    """Why ``path`` cannot become a writable folder (a file on the way, ``/proc``...), or None;
    writes nothing. An existing non-folder is left to ``check_target``, which names it."""
    if path.exists() and not path.is_dir():
        return None
    from asv_gym.io import folder_problem as _folder_problem

    return _folder_problem(path)


# test hook: called with "before_swap", "between_renames" (two-rename fallback only) and "after_swap"
_PUBLISH_HOOK: Callable[[str], None] | None = None


def _hook(stage: str) -> None:
    if _PUBLISH_HOOK is not None:
        _PUBLISH_HOOK(stage)


def _rename_exchange(a: Path, b: Path) -> bool:
    """Atomically exchange ``a`` and ``b`` (Linux ``renameat2(RENAME_EXCHANGE)``); False where unsupported."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        fn = ctypes.CDLL(None, use_errno=True).renameat2
    except (AttributeError, OSError):
        return False
    at_fdcwd, rename_exchange = -100, 2
    if fn(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange) == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.ENOSYS, errno.EINVAL, errno.ENOTSUP, errno.EOPNOTSUPP):
        return False  # an old kernel or a file system without the flag: the two-rename fallback
    raise OSError(err, os.strerror(err), str(b))


def _old_name(out: Path, pid: int) -> Path:
    return out.with_name(f".{out.name}.old-{pid}")


def publish(tmp: Path, out: Path, exchange: bool = True) -> None:
    """Move the finished report ``tmp`` to ``out``, replacing an existing report.

    With an existing report the two folders are exchanged atomically, then the old one (now at
    ``tmp``) is deleted: whatever interrupts this, ``out`` holds the old or the new report. Where
    the exchange is unsupported, ``out`` is renamed to ``.NAME.old-PID`` first; an exception
    (KeyboardInterrupt included) puts it back at once, and after a SIGKILL between the renames
    ``recover_interrupted(out)`` (run by the next ``python -m eval``) moves it back.
    """
    if not out.exists():
        _hook("before_swap")
        os.replace(tmp, out)
        _hook("after_swap")
        return
    _hook("before_swap")
    if exchange and _rename_exchange(tmp, out):
        _hook("after_swap")
        shutil.rmtree(tmp, ignore_errors=True)
        return
    old = _old_name(out, os.getpid())
    os.replace(out, old)
    try:
        _hook("between_renames")
        os.replace(tmp, out)
    except BaseException:
        if not out.exists():
            os.replace(old, out)
        raise
    _hook("after_swap")
    shutil.rmtree(old, ignore_errors=True)


def recover_interrupted(out: Path) -> list[str]:
    """Undo what a killed ``python -m eval`` left next to ``out``; returns what was done.

    ``.NAME.old-PID`` of a dead PID is the previous report: moved back when ``out`` is missing,
    else deleted; ``.NAME.tmp-PID-*`` of a dead PID is an unfinished report: deleted. Folders
    of live processes (another evaluation now running) are left alone.
    """
    from asv_gym.io import pid_alive

    done: list[str] = []
    parent = out.parent
    if not parent.is_dir():
        return done
    pat = re.compile(rf"^\.{re.escape(out.name)}\.(old|tmp)-(\d+)(-.*)?$")
    for p in sorted(parent.iterdir()):
        m = pat.match(p.name)
        if not m or not p.is_dir() or p.is_symlink() or pid_alive(int(m.group(2))):
            continue
        if m.group(1) == "old" and not out.exists() and not out.is_symlink():
            os.replace(p, out)
            done.append(f"restored the report {out} from {p.name} (an evaluation was killed while publishing)")
        else:
            shutil.rmtree(p, ignore_errors=True)
            done.append(f"removed {p.name} left by a killed evaluation")
    return done


def print_summary(ev: Any, width: int | None = None) -> None:
    """The RMS tables on stdout, at most ``width`` columns (the terminal's; 80 when piped).

    Sea states that do not fit beside each other go into further tables with the policy
    column repeated, so no cell or policy name is ever cut.
    """
    from rich.console import Console
    from rich.table import Table

    from .report import fmt_ci, sea_label

    cfg = ev.config
    by = {(r["policy"], r["sea_state"], r["trajectory"]): r for r in ev.records}
    console = Console(width=width) if width is not None else Console()
    width = console.width
    names = [p["name"] for p in cfg["policies"]]
    name_w = max(len("policy"), *map(len, names))
    for traj in cfg["trajectories"]:
        for title, key, ci_key in (("RMS tracking error (m)", "rms_error_m", "rms_error_ci95"),
                                   ("RMS cross-track error (m)", "rms_cross_track_m", "rms_cross_track_ci95")):
            cells = {(n, s): fmt_ci(by[(n, s, traj)], key, ci_key) for n in names for s in cfg["sea_states"]}
            col_w = {s: max(len(sea_label(s)), *(len(cells[(n, s)]) for n in names)) for s in cfg["sea_states"]}
            # a rich table with box borders takes 3 columns per cell plus 1
            chunks: list[list[Any]] = [[]]
            used = name_w + 4
            for s in cfg["sea_states"]:
                if chunks[-1] and used + col_w[s] + 3 > width:
                    chunks.append([])
                    used = name_w + 4
                chunks[-1].append(s)
                used += col_w[s] + 3
            for k, seas in enumerate(chunks):
                part = f" ({k + 1}/{len(chunks)})" if len(chunks) > 1 else ""
                # the title on its own line: as a table title it would wrap to the table's width
                console.print(f"{title}, trajectory '{traj}': mean [95 % CI] over {cfg['episodes']} episodes{part}",
                              style="italic", highlight=False)
                table = Table()
                table.add_column("policy", no_wrap=True, min_width=name_w)
                for s in seas:
                    table.add_column(sea_label(s), justify="right", no_wrap=True, min_width=col_w[s])
                for n in names:
                    table.add_row(n, *[cells[(n, s)] for s in seas])
                console.print(table)


def plan_runs(args: argparse.Namespace) -> list[dict[str, Any]]:
    """The evaluations to run: one per task, or one from --sea-states / --trajectories."""
    from .evaluate import seeds_of

    if args.seed is not None and args.seed < 0:
        split = "validation" if args.validation else "test"
        raise UsageError(f"--seed {args.seed} must be >= 0 (an offset into the {split} seeds; a negative one "
                         "would reach the seeds training used)")
    for flag, v in (("--episodes", args.episodes), ("--episode-s", args.episode_s)):
        if v is not None and flag == "--episodes" and not 1 <= v <= MAX_EPISODES:
            raise UsageError(f"--episodes {v} must be in [1, {MAX_EPISODES}]")
        if v is not None and flag == "--episode-s" and not (1.0 <= v <= 3600.0):
            raise UsageError(f"--episode-s {v} must be in [1, 3600]")
    runs = []
    if args.tasks is not None:
        from asv_gym.tasks import get_task

        if args.sea_states is not None or args.trajectories is not None:
            raise UsageError("--tasks fix their sea states and trajectories; drop --sea-states / --trajectories "
                             "(or drop --tasks)")
        if len(set(args.tasks)) != len(args.tasks):
            raise UsageError(f"a task is given twice in --tasks {' '.join(args.tasks)}")
        for name in args.tasks:
            try:
                task = get_task(name)
            except ValueError as e:
                raise UsageError(str(e)) from None
            runs.append({"task": task, "seas": list(task.sea_states), "trajs": list(task.trajectories),
                         "episodes": args.episodes or task.episodes,
                         "seed": task.seed_offset if args.seed is None else args.seed,
                         "episode_s": args.episode_s or task.episode_s})
    else:
        runs.append({"task": None, "seas": parse_sea_states(args.sea_states or list(DEFAULT_SEA_STATES)),
                     "trajs": parse_trajectories(args.trajectories or list(DEFAULT_TRAJECTORIES)),
                     "episodes": args.episodes or 20, "seed": args.seed or 0, "episode_s": args.episode_s or 120.0})
    for r in runs:
        try:
            seeds_of("validation" if args.validation else "test", r["episodes"], r["seed"])
        except ValueError as e:
            raise UsageError(f"--seed {r['seed']} / --episodes {r['episodes']}: {e}") from None
    return runs


def write_index(results: list[tuple[str, Any]], folder: Path, command: str) -> None:
    """The index of a multi-task run: every task's leaderboard, results.json with all of them."""
    import json

    from .report import leaderboard_blocks, render_html, render_markdown

    env_id = results[0][1].config.get("env_id", "ASVTracking-v1") if results else "ASVTracking-v1"
    blocks: list[Any] = [("h1", f"{env_id} benchmark: " + ", ".join(n for n, _ in results)),
                         ("p", f"Command: `{command}`"),
                         ("p", "One report per task in its folder ("
                          + ", ".join(f"`{n}/report.html`" for n, _ in results)
                          + "); the leaderboards are repeated here.")]
    for _, ev in results:
        blocks += leaderboard_blocks(ev)
    (folder / "report.md").write_text(render_markdown(blocks), encoding="utf-8")
    (folder / "report.html").write_text(render_html(blocks, folder), encoding="utf-8")
    data = {"tasks": {n: {"config": ev.config, "leaderboard": ev.leaderboard} for n, ev in results}}
    (folder / "results.json").write_text(json.dumps(data, indent=1, allow_nan=False) + "\n", encoding="utf-8")


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    args = build_parser().parse_args(argv)
    out = Path(args.out)
    try:
        from .policies import PolicyError, resolve_policy

        runs = plan_runs(args)
        from .jobs import parse_workers

        try:
            workers = parse_workers(args.workers, "--workers")
        except ValueError as e:
            raise UsageError(str(e)) from None
        if len(set(args.policies)) != len(args.policies):
            raise UsageError(f"a policy is given twice in --policies {' '.join(args.policies)}")
        problem = folder_problem(out)
        if problem:
            raise UsageError(f"--out {str(out)!r}: {problem}")
        for msg in recover_interrupted(out):
            print(f"python -m eval: {msg}", file=sys.stderr)
        check_target(out)
        try:
            specs = [resolve_policy(p) for p in args.policies]
        except PolicyError as e:
            raise UsageError(str(e)) from None
        from .evaluate import task_env_kwargs

        for r in runs:  # every task needs a policy that can run it, before any evaluation starts
            if r["task"] is not None and all(task_env_kwargs(sp, r["task"]) is None for sp in specs):
                raise UsageError(f"no policy of {[sp.name for sp in specs]} can run task {r['task'].name!r} "
                                 f"(it sets {r['task'].kwargs()})")
        if args.video:
            from .video import check_video_support

            problem = check_video_support()
            if problem:
                raise UsageError(f"--video: {problem}")
        if args.video_speed != 10.0:
            from .video import check_speedup

            if not args.video:
                raise UsageError("--video-speed needs --video")
            try:
                check_speedup(args.video_speed)
            except ValueError as e:
                raise UsageError(f"--video-speed: {e}") from None
    except UsageError as e:
        print(f"python -m eval: error: {e}", file=sys.stderr)
        return 2

    from .evaluate import evaluate
    from .report import write_report

    command = "python -m eval" + ("" if not argv else " " + shlex.join(argv))
    evaluations = []
    from .jobs import resolve_workers, worker_pool

    # the most jobs a run can have (its runnable policies may be fewer); one pool for every run
    workers = resolve_workers(workers, max(len(specs) * len(r["seas"]) * len(r["trajs"]) for r in runs))
    with worker_pool(workers) as pool:
        for r in runs:
            ev = evaluate(specs, r["seas"], r["trajs"], r["episodes"], r["seed"], r["episode_s"],
                          progress=not args.no_progress, task=r["task"],
                          split="validation" if args.validation else "test", env_version=args.env_version,
                          workers=workers, pool=pool)
            evaluations.append((r["task"].name if r["task"] is not None else "", ev))
    created_parent = not out.parent.exists()
    out.parent.mkdir(parents=True, exist_ok=True)
    # the pid in the name lets a later run tell a dead process's leftover from a running evaluation
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.tmp-{os.getpid()}-", dir=out.parent))
    try:
        from asv_gym.io import current_umask

        os.chmod(tmp, 0o777 & ~current_umask())  # mkdtemp makes it 0700
        multi = len(evaluations) > 1
        for (name, ev), r in zip(evaluations, runs, strict=True):
            folder = tmp / name if multi else tmp
            folder.mkdir(exist_ok=True)
            video = video_mp4 = None
            if args.video:
                from .video import write_episode_video

                video, video_mp4 = write_episode_video(ev, specs, folder / "episode.gif", r["task"],
                                                       speedup=args.video_speed)
            write_report(ev, folder, command, log_hist=args.log_hist, video=video, video_mp4=video_mp4)
        if multi:
            write_index(evaluations, tmp, command)
        from asv_gym import __version__

        from .report_folder import write_manifest

        write_manifest(tmp, __version__)  # last: it lists every file written above
        try:  # again: the evaluation may have run for hours, and a user may have saved a file there meanwhile
            check_target(out)
        except UsageError as e:
            print(f"python -m eval: error: {e}; the new report is left at {tmp}", file=sys.stderr)
            return 2
        publish(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        if created_parent:
            try:
                out.parent.rmdir()
            except OSError:
                pass
        raise
    for _, ev in evaluations:
        print_summary(ev)
    wall = sum(ev.wall_time_s for _, ev in evaluations)
    print(f"report: {out / 'report.md'} (and report.html, results.json); wall time {wall:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
