"""``python -m eval.sea_response``: how much the sea disturbs a controller, by sea state and
wave direction.

For each (sea state, wave direction) the policy runs the same held-out test episodes
(``asv_gym.seeds.test_seeds``) on the straight line in the native vector env, the mean wave
direction fixed relative to the line (the line runs north, so the direction the waves travel
toward, relative to the path: 0 deg following, 45 stern-quartering, 90 beam, 135
bow-quartering, 180 head). The metric is the steady-state cross-track error: its RMS over
each episode after ``--settle-s`` seconds (30 s by default: the convergence from the random start
is over by then for every baseline), mean over episodes with a 95 % bootstrap CI.

Writes nothing but the table (stdout, markdown) and, with ``--json FILE``, the numbers
(atomically).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Sequence
from typing import Any

import numpy as np

from asv_gym.io import atomic_write_text
from asv_gym.seeds import test_seeds

from .metrics import bootstrap_ci
from .policies import PolicyError, resolve_policy
from .rollout import make_env, run_episodes

DIRECTIONS_DEG = {"following": 0.0, "stern_quartering": 45.0, "beam": 90.0, "bow_quartering": 135.0, "head": 180.0}


def steady_state_rms(cross: np.ndarray, time: np.ndarray, settle_s: float) -> np.ndarray:
    """(N,) RMS of each episode's cross-track error over t >= settle_s (NaN samples ignored)."""
    late = cross[time >= settle_s]
    return np.sqrt(np.nanmean(late**2, axis=0))


def sea_response(policy: str, sea_states: Sequence[Any], directions: Sequence[str], episodes: int,
                 settle_s: float = 30.0, episode_s: float = 120.0, wave_model: str = "spectral",
                 conditions: str = "ideal") -> dict[str, Any]:
    """{'rows': [{sea, direction, mean, ci, terminated}], ...} for one policy."""
    spec = resolve_policy(policy)
    seeds = test_seeds(episodes)
    rows = []
    for sea in sea_states:
        for d in directions:
            kwargs = dict(spec.env_kwargs, wave_model=wave_model, wave_direction_rad=math.radians(DIRECTIONS_DEG[d]),
                          conditions=conditions)
            env = make_env(episodes, sea, "line", episode_s, **kwargs)
            ro = run_episodes(env, spec.build(env), seeds)
            env.close()
            r = steady_state_rms(ro["cross_track_error"], ro.time, settle_s)
            lo, hi = bootstrap_ci(r)
            rows.append({"sea": sea, "direction": d, "mean": float(np.nanmean(r)), "ci": [lo, hi],
                         "terminated": int(ro.terminated.sum())})
    return {"policy": policy, "episodes": episodes, "settle_s": settle_s, "episode_s": episode_s,
            "wave_model": wave_model, "conditions": conditions, "seeds": seeds, "rows": rows}


def markdown_table(res: dict[str, Any]) -> str:
    dirs = list(dict.fromkeys(r["direction"] for r in res["rows"]))
    seas = list(dict.fromkeys(r["sea"] for r in res["rows"]))
    cell = {(r["sea"], r["direction"]): r for r in res["rows"]}
    lines = ["| sea state | " + " | ".join(dirs) + " |", "|---|" + "---|" * len(dirs)]
    for s in seas:
        parts = []
        for d in dirs:
            r = cell[(s, d)]
            t = f", {r['terminated']} ended" if r["terminated"] else ""
            parts.append(f"{r['mean']:.3f} [{r['ci'][0]:.3f}, {r['ci'][1]:.3f}]{t}")
        lines.append(f"| {s} | " + " | ".join(parts) + " |")
    return "\n".join(lines)


def _sea(v: str) -> Any:
    return int(v) if v.isdigit() else v


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m eval.sea_response", description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("--policy", default="lyapunov", help="baseline name or exported policy folder")
    p.add_argument("--sea-states", nargs="+", type=_sea, default=[0, 1, 2, 3, 4, 5, 6, "paper", "paper_consistent"])
    p.add_argument("--directions", nargs="+", choices=list(DIRECTIONS_DEG), default=list(DIRECTIONS_DEG))
    p.add_argument("--episodes", type=int, default=10, help="held-out test episodes per cell")
    p.add_argument("--settle-s", type=float, default=30.0, help="steady state starts after this time (s)")
    p.add_argument("--wave-model", choices=("spectral", "filter"), default="spectral")
    p.add_argument("--conditions", choices=("ideal", "paper_platform"), default="ideal",
                   help="named conditions (paper_platform: the paper's sensors, current and wind; the metric stays "
                        "the true cross-track error)")
    p.add_argument("--json", metavar="FILE", help="also write the numbers to FILE (atomically)")
    a = p.parse_args(argv)
    if a.episodes < 2:
        p.error(f"--episodes {a.episodes}: need at least 2 for a confidence interval")
    if not 0.0 <= a.settle_s < 120.0:
        p.error(f"--settle-s {a.settle_s}: must be in [0, 120)")
    try:
        from asv_gym.physics.sea.states import get_sea_state
        for s in a.sea_states:
            get_sea_state(s)
        res = sea_response(a.policy, a.sea_states, a.directions, a.episodes, a.settle_s, wave_model=a.wave_model,
                           conditions=a.conditions)
    except (ValueError, PolicyError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(f"{a.policy}: steady-state cross-track RMS (m) after {a.settle_s:g} s on the line, "
          f"{a.episodes} test episodes per cell, mean [95 % CI], {a.wave_model} sea, conditions {a.conditions}")
    print(markdown_table(res))
    if a.json:
        atomic_write_text(a.json, json.dumps(res, indent=1, default=str))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
