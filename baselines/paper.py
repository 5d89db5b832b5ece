"""Reproduce the paper's simulation (sec. V.A, Figs. 5-6) with the Lyapunov controller.

``python -m baselines.paper [--out DIR] [--seeds N] [--controller NAME]`` runs the paper
scenario (``reset(options={"scenario": "paper"})``: 10 m to starboard of the straight
x-axis line, heading +10 deg, 120 s) over N wave seeds (the held-out evaluation seeds of
``asv_gym.seeds``) in calm water (sea 0), the literal paper sea (``"paper"``: Hs 0.8 m,
0.5 Hz) and its consistent reading (``"paper_consistent"``), writes per sea

* ``fig5_<sea>.png``: trajectory y vs x with the reference on top (first seed bold, the
  others faint), heading (deg) below, desired 0;
* ``fig6_<sea>.png``: histogram of |cross-track error| over all seeds and samples,

plus ``summary.json``, and prints the measured numbers. The paper's error is the lateral
deviation from the line, i.e. ``info["cross_track_error"]``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
from collections.abc import Sequence
from typing import Any

import numpy as np

import asv_gym
from asv_gym.io import atomic_write, atomic_write_text
from asv_gym.seeds import test_seed

from . import BASELINE_NAMES, make
from .common import rollout

SEAS: tuple[int | str, ...] = (0, "paper", "paper_consistent")
SCENARIO = {"scenario": "paper"}


def run_paper_scenario(sea: int | str, n_seeds: int = 10, seed: int | None = None,
                       controller: str = "lyapunov", action_mode: str = "rudder") -> dict[str, Any]:
    """Roll the controller out from the paper's initial condition on ``n_seeds`` wave seeds at once.

    Returns ``rollout``'s arrays (cross_track_error, heading_error, position, ... as (T, N))
    plus ``metrics`` (see ``paper_metrics``).
    """
    from gymnasium.vector import AutoresetMode

    env = asv_gym.ASVTrackingVectorEnv(num_envs=n_seeds, sea_state=sea, trajectory="line", action_mode=action_mode,
                                       autoreset_mode=AutoresetMode.DISABLED)
    policy = make(controller, env)
    seed = test_seed(0, n_seeds) if seed is None else seed
    res = rollout(env, policy, seed=seed, options=SCENARIO,
                  keys=("cross_track_error", "heading_error", "rudder_angle", "along_track_error"))
    env.close()
    res["metrics"] = paper_metrics(res["cross_track_error"], res["time"])
    res["sea"], res["seed"], res["controller"] = sea, seed, controller
    return res


def paper_metrics(cross: np.ndarray, time: np.ndarray) -> dict[str, Any]:
    """Numbers of the paper's claims from a (T, N) cross-track record (NaN after an episode end).

    * ``first_below_1m_s``: first time |e| < 1 m, per seed (inf if never);
    * ``settle_1m_s``: time from which |e| < 1 m for the rest of the episode, per seed
      (inf if the last sample is still >= 1 m);
    * ``frac_within_0p5``: fraction of samples with |e| < 0.5 m, per seed, transient included;
    * ``pooled_frac_within_0p5``: the same over all seeds' samples (the histogram of Fig. 6).
    """
    e = np.abs(cross)
    valid = np.isfinite(e)
    below = (e < 1.0) & valid
    above = (e >= 1.0) & valid
    n = e.shape[1]
    first = np.array([time[np.argmax(below[:, j])] if below[:, j].any() else math.inf for j in range(n)])
    settle = np.empty(n)
    for j in range(n):
        idx = np.flatnonzero(above[:, j])
        last_valid = np.flatnonzero(valid[:, j])
        if not len(idx):
            settle[j] = 0.0
        elif idx[-1] == last_valid[-1]:
            settle[j] = math.inf
        else:
            settle[j] = time[idx[-1] + 1]
    within = (e < 0.5) & valid
    frac = within.sum(0) / np.maximum(valid.sum(0), 1)
    return {"first_below_1m_s": first, "settle_1m_s": settle, "frac_within_0p5": frac,
            "pooled_frac_within_0p5": float(within.sum() / max(valid.sum(), 1))}


def _savefig(fig: Any, path: str) -> None:
    atomic_write(path, lambda p: fig.savefig(p, format="png", dpi=120), suffix=".png")


def plot_fig5(res: dict[str, Any], path: str) -> None:
    """Fig. 5 analogue: y vs x with the reference, heading (deg) vs time."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    pos, ref, t = res["position"], res["reference_position"], res["time"]
    head = np.degrees(res["heading_error"])
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 6.5))
    for j in range(1, pos.shape[1]):
        ax1.plot(pos[:, j, 0], pos[:, j, 1], color="tab:blue", lw=0.6, alpha=0.25)
        ax2.plot(t, head[:, j], color="tab:blue", lw=0.6, alpha=0.25)
    ax1.plot(pos[:, 0, 0], pos[:, 0, 1], color="tab:blue", lw=1.5, label="ASV")
    ax1.plot(ref[:, 0, 0], ref[:, 0, 1], color="red", lw=1.5, label="target trajectory")
    ax1.set_xlabel("x (north) [m]")
    ax1.set_ylabel("y (east) [m]")
    ax1.legend(loc="upper right")
    ax2.plot(t, head[:, 0], color="tab:blue", lw=1.5, label="heading")
    ax2.axhline(0.0, color="red", lw=1.0, label="desired")
    ax2.set_xlabel("time [s]")
    ax2.set_ylabel("heading [deg]")
    ax2.legend(loc="upper right")
    n = pos.shape[1]
    fig.suptitle(f"Paper scenario, sea {res['sea']!r}, {res['controller']} ({n} wave seeds; first bold)")
    fig.tight_layout()
    _savefig(fig, path)
    plt.close(fig)


def plot_fig6(res: dict[str, Any], path: str) -> None:
    """Fig. 6 analogue: histogram of |cross-track error| over all seeds, transient included."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    e = np.abs(res["cross_track_error"])
    e = e[np.isfinite(e)]
    m = res["metrics"]
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.hist(e, bins=np.linspace(0.0, max(10.5, float(e.max()) + 0.25), 85), color="tab:blue")
    ax.axvline(0.5, color="red", lw=1.0, ls="--", label=f"0.5 m: {100 * m['pooled_frac_within_0p5']:.0f} % of samples")
    ax.set_xlabel("|cross-track error| [m]")
    ax.set_ylabel("samples")
    ax.set_title(f"Histogram of error, sea {res['sea']!r}, {res['controller']}")
    ax.legend()
    fig.tight_layout()
    _savefig(fig, path)
    plt.close(fig)


def _fmt(x: np.ndarray) -> str:
    """Mean and max over the seeds that got there, and "(n)" for the n that never did (19 chars)."""
    finite = x[np.isfinite(x)]
    never = int((~np.isfinite(x)).sum())
    s = f"{finite.mean():6.1f}{finite.max():7.1f}" if len(finite) else f"{'never':>13}"
    return f"{s}{f'({never})' if never else '':>6}"


def summary_lines(results: Sequence[dict[str, Any]]) -> list[str]:
    """The terminal table, at most 80 columns wide."""
    t = f"{'mean':>6}{'max':>7}{'(nev)':>6}"
    lines = [f"{'':16} {'first |e| < 1 m, s':>19} {'|e| < 1 m from, s':>19} {'within 0.5 m (frac.)':>22}",
             f"{'sea':16} {t} {t} {'mean':>7}{'min':>7}{'pooled':>8}"]
    for res in results:
        m = res["metrics"]
        f = m["frac_within_0p5"]
        lines.append(f"{str(res['sea']):16} {_fmt(m['first_below_1m_s'])} {_fmt(m['settle_1m_s'])} "
                     f"{f.mean():7.3f}{f.min():7.3f}{m['pooled_frac_within_0p5']:8.3f}")
    lines.append("(nev): seeds that never got there; mean and max over the others")
    return lines


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m baselines.paper", description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument("--out", default="reports/paper", metavar="DIR",
                        help="output directory (created): fig5_<sea>.png, fig6_<sea>.png, summary.json")
    parser.add_argument("--seeds", type=int, default=10, metavar="N",
                        help="number of wave seeds per sea (the held-out test seeds of asv_gym.seeds)")
    parser.add_argument("--controller", default="lyapunov", choices=BASELINE_NAMES,
                        help="baseline controller to run")
    args = parser.parse_args(argv)
    if args.seeds < 1:
        parser.error("--seeds must be >= 1")
    os.makedirs(args.out, exist_ok=True)
    results, summary = [], {}
    for sea in SEAS:
        res = run_paper_scenario(sea, args.seeds, controller=args.controller)
        results.append(res)
        plot_fig5(res, os.path.join(args.out, f"fig5_{sea}.png"))
        plot_fig6(res, os.path.join(args.out, f"fig6_{sea}.png"))
        m = res["metrics"]
        summary[str(sea)] = {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in m.items()}
        summary[str(sea)]["seed"] = res["seed"]
    summary["controller"] = args.controller
    atomic_write_text(os.path.join(args.out, "summary.json"), json.dumps(summary, indent=1, default=str))
    print(f"paper scenario (sec. V.A), {args.controller}, {args.seeds} wave seeds, 120 s, figures in {args.out}")
    print("\n".join(summary_lines(results)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
