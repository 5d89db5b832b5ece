"""Convergence of the oracle's bound in its sample count K and horizon H:
``python -m eval.oracle_study``.

The bound is only a bound if more planning would not lower it much. For every (K, H) of the grid
the clairvoyant planner (``baselines/oracle.py``) runs the same held-out episodes of one task
condition (one sea state and trajectory: ``asv_gym.seeds.test_seeds``), and the table gives the
RMS tracking error after ``--after-s`` (mean over the episodes) and the relative change when K or
H is doubled. Criterion: the smallest K H (cheapest plan) where both doublings change the RMS by
less than ``--tol`` (3 %); "not met" when no point of the grid satisfies it.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np


def bound_rms(task: str, sea: Any, trajectory: str, samples: int, horizon: int, episodes: int, episode_s: float,
              after_s: float, seed: int = 0) -> tuple[float, float]:
    """(mean over episodes of the RMS tracking error at t >= after_s, wall s) of the oracle (K, H)."""
    import baselines
    from asv_gym.seeds import test_seeds
    from asv_gym.tasks import get_task

    from . import metrics as M
    from .rollout import make_env, run_episodes

    t = get_task(task)
    env = make_env(episodes, sea, trajectory, episode_s, **t.kwargs())
    pol = baselines.make("oracle", env, samples=samples, horizon=horizon, seed=seed)
    t0 = time.perf_counter()
    ro = run_episodes(env, pol, test_seeds(episodes), dict(t.reset_options) if t.reset_options else None)
    wall = time.perf_counter() - t0
    env.close()
    return float(np.mean(M.rms(M.after(ro["tracking_error"], ro.time, after_s)))), wall


def study(rms: dict[tuple[int, int], float], tol: float = 0.03) -> dict[str, Any]:
    """Per grid point the relative changes when K and when H double (None off the grid), and the
    chosen point: the smallest K H with both changes < tol (None: not met on this grid)."""
    rows = []
    for (k, h), v in sorted(rms.items()):
        dk = abs(rms[(2 * k, h)] - v) / v if (2 * k, h) in rms else None
        dh = abs(rms[(k, 2 * h)] - v) / v if (k, 2 * h) in rms else None
        rows.append({"samples": k, "horizon": h, "rms_m": v, "change_double_k": dk, "change_double_h": dh,
                     "converged": dk is not None and dh is not None and dk < tol and dh < tol})
    ok = [r for r in rows if r["converged"]]
    pick = min(ok, key=lambda r: (r["samples"] * r["horizon"], r["horizon"])) if ok else None
    return {"tol": tol, "rows": rows, "chosen": None if pick is None else [pick["samples"], pick["horizon"]]}


def markdown(res: dict[str, Any]) -> str:
    pct = lambda x: "-" if x is None else f"{100 * x:.1f} %"  # noqa: E731
    lines = ["| K | H | RMS (m) | change, 2K | change, 2H | wall (s) | < 3 % both |", "|--:|--:|--:|--:|--:|--:|:-:|"]
    for r in res["rows"]:
        lines.append(f"| {r['samples']} | {r['horizon']} | {r['rms_m']:.3f} | {pct(r['change_double_k'])} | "
                     f"{pct(r['change_double_h'])} | {r['wall_s']:.0f} | {'yes' if r['converged'] else 'no'} |")
    c = res["chosen"]
    lines.append("")
    lines.append(f"Chosen: K = {c[0]}, H = {c[1]}." if c else
                 f"Criterion (< {100 * res['tol']:g} % on doubling K and H) not met on this grid.")
    return "\n".join(lines) + "\n"


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m eval.oracle_study", description=__doc__.splitlines()[0])
    p.add_argument("--task", default="line", help="asv_gym.tasks name (default line)")
    p.add_argument("--sea-state", default="3", help="one sea state of the task (default 3)")
    p.add_argument("--trajectory", default=None, help="one trajectory of the task (default: its first)")
    p.add_argument("--samples", type=int, nargs="+", default=[32, 64], help="K values (default 32 64)")
    p.add_argument("--horizons", type=int, nargs="+", default=[20, 40, 80], help="H values (default 20 40 80)")
    p.add_argument("--episodes", type=int, default=2, help="held-out episodes per point (default 2)")
    p.add_argument("--episode-s", type=float, default=30.0, help="episode length, s (default 30)")
    p.add_argument("--after-s", type=float, default=15.0, help="RMS over t >= this, s (default 15)")
    p.add_argument("--tol", type=float, default=0.03, help="convergence tolerance (default 0.03)")
    p.add_argument("--json", default=None, help="also write the results here")
    a = p.parse_args(argv)
    from asv_gym.tasks import get_task

    try:
        task = get_task(a.task)
    except ValueError as e:
        p.error(str(e))
    sea: Any = int(a.sea_state) if a.sea_state.isdigit() else a.sea_state
    traj = a.trajectory or task.trajectories[0]
    if sea not in task.sea_states or traj not in task.trajectories:
        p.error(f"task {task.name} has sea states {list(task.sea_states)} and trajectories {list(task.trajectories)}")
    if not 0 <= a.after_s < a.episode_s:
        p.error("--after-s must lie in [0, --episode-s)")
    if not all(2 <= k <= 4096 for k in a.samples) or not all(1 <= h <= 400 for h in a.horizons):
        p.error(f"--samples {a.samples} must be in [2, 4096] and --horizons {a.horizons} in [1, 400]")
    if not 1 <= a.episodes <= 1000 or not 1.0 <= a.episode_s <= 3600.0 or not 0.0 < a.tol < 1.0:
        p.error(f"--episodes {a.episodes} must be in [1, 1000], --episode-s {a.episode_s} in [1, 3600], "
                f"--tol {a.tol} in (0, 1)")
    if a.json:  # before hours of planning, not after
        from asv_gym.io import folder_problem

        problem = folder_problem(Path(a.json).parent)
        if problem or Path(a.json).is_dir():
            p.error(f"--json {a.json!r}: {problem or 'is a folder'}")
    rms, wall = {}, {}
    for k in sorted(set(a.samples)):
        for h in sorted(set(a.horizons)):
            rms[(k, h)], wall[(k, h)] = bound_rms(task.name, sea, traj, k, h, a.episodes, a.episode_s, a.after_s)
            print(f"K={k} H={h}: RMS {rms[(k, h)]:.4f} m ({wall[(k, h)]:.0f} s)", file=sys.stderr)
    res = study(rms, a.tol)
    for r in res["rows"]:
        r["wall_s"] = wall[(r["samples"], r["horizon"])]
    res.update({"task": task.name, "sea_state": sea, "trajectory": traj, "episodes": a.episodes,
                "episode_s": a.episode_s, "after_s": a.after_s})
    print(markdown(res), end="")
    if a.json:
        from asv_gym.io import atomic_write_json

        atomic_write_json(a.json, res)
    return 0


if __name__ == "__main__":
    sys.exit(main())
