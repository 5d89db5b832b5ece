"""Learning curve PNG: episode return and RMS tracking error against timesteps.

Two panels (return; RMS tracking error) with the training episodes of the monitor logs (raw
and a moving average) and, when ``eval/evaluations.npz`` exists, the validation evaluations.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np


def read_monitor(folder: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Episode returns and lengths from ``*.monitor.csv`` files (in start order; no pandas needed)."""
    cols = read_monitor_columns(folder)
    return cols["r"], cols["l"].astype(int)


def read_monitor_columns(folder: str | Path) -> dict[str, np.ndarray]:
    """Every numeric column of the ``*.monitor.csv`` files: ``r``, ``l``, ``t`` and ``rms_tracking_error``
    (NaN where a row lacks it)."""
    import csv

    rows: list[dict[str, str]] = []
    for f in sorted(Path(folder).glob("*.monitor.csv")):
        with open(f, newline="") as fh:
            fh.readline()  # the '#{...}' JSON header line
            rows.extend(csv.DictReader(fh))
    if not rows:
        raise FileNotFoundError(f"no episodes in {folder}/*.monitor.csv")

    def col(name: str) -> np.ndarray:
        out = np.full(len(rows), np.nan)
        for i, row in enumerate(rows):
            try:
                out[i] = float(row.get(name) or "nan")
            except ValueError:
                pass
        return out

    return {k: col(k) for k in ("r", "l", "t", "rms_tracking_error")}


def smooth(y: np.ndarray, window: int | None = None) -> tuple[np.ndarray, int]:
    """Trailing moving average (NaNs skipped) and its window: ``n // 10`` episodes, at least 5, at most n.

    Entry i averages episodes ``max(0, i - w + 1) .. i`` so the curve covers every episode.
    """
    y = np.asarray(y, dtype=np.float64)
    n = len(y)
    w = window if window is not None else min(n, max(5, n // 10))
    w = max(1, min(w, n))
    ok = np.isfinite(y)
    cs = np.concatenate([[0.0], np.cumsum(np.where(ok, y, 0.0))])
    cn = np.concatenate([[0], np.cumsum(ok)])
    hi = np.arange(1, n + 1)
    lo = np.maximum(hi - w, 0)
    cnt = cn[hi] - cn[lo]
    with np.errstate(invalid="ignore", divide="ignore"):
        out = np.where(cnt > 0, (cs[hi] - cs[lo]) / np.maximum(cnt, 1), np.nan)
    return out, w


def learning_curve_data(run_dir: str | Path) -> dict[str, Any]:
    """The series the plot draws (``train``: monitor episodes; ``validation``: evaluations.npz), for tests too."""
    run = Path(run_dir)
    data: dict[str, Any] = {}
    try:
        m = read_monitor_columns(run / "monitor")
    except FileNotFoundError:
        m = None
    if m is not None:
        steps = np.cumsum(np.nan_to_num(m["l"]))
        r_s, w = smooth(m["r"])
        rms_s, _ = smooth(m["rms_tracking_error"], w)
        data["train"] = {"steps": steps, "return": m["r"], "return_smooth": r_s, "rms": m["rms_tracking_error"],
                         "rms_smooth": rms_s, "window": w}
    npz = run / "eval" / "evaluations.npz"
    if npz.exists():
        with np.load(npz, allow_pickle=False) as z:
            t, res = z["timesteps"], z["results"]
            rms = z["rms_tracking_error"] if "rms_tracking_error" in z else None
        if len(t):
            with np.errstate(all="ignore"):
                import warnings

                with warnings.catch_warnings():  # all-NaN rows: mean of nothing
                    warnings.simplefilter("ignore", RuntimeWarning)
                    data["validation"] = {
                        "steps": t, "return": np.nanmean(res, axis=1), "return_std": np.nanstd(res, axis=1),
                        "rms": np.nanmean(rms, axis=1) if rms is not None and rms.size else None}
    if not data:
        raise FileNotFoundError(f"{run}: no monitor logs and no eval/evaluations.npz to plot")
    return data


def plot_learning_curve(run_dir: str | Path, out_png: str | Path, title: str | None = None) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    run = Path(run_dir)
    data = learning_curve_data(run)
    fig, (ax_r, ax_e) = plt.subplots(2, 1, figsize=(7, 6), dpi=110, sharex=True)
    tr = data.get("train")
    if tr is not None:
        ax_r.plot(tr["steps"], tr["return"], "-", color="C0", alpha=0.25, lw=0.8, label="training episodes")
        ax_r.plot(tr["steps"], tr["return_smooth"], "C0-", lw=1.6,
                  label=f"training, moving average of {tr['window']} episodes")
        if np.isfinite(tr["rms"]).any():
            ax_e.plot(tr["steps"], tr["rms"], "-", color="C3", alpha=0.25, lw=0.8, label="training episodes")
            ax_e.plot(tr["steps"], tr["rms_smooth"], "C3-", lw=1.6,
                      label=f"training, moving average of {tr['window']} episodes")
    va = data.get("validation")
    if va is not None:
        ax_r.errorbar(va["steps"], va["return"], yerr=va["return_std"], fmt="ko-", ms=3, capsize=2, lw=1,
                      label="validation (mean +/- std)")
        if va["rms"] is not None:
            ax_e.plot(va["steps"], va["rms"], "ks-", ms=3, lw=1, label="validation (mean)")
    ax_r.set_ylabel("episode return")
    ax_e.set_ylabel("RMS tracking error (m)")
    ax_e.set_xlabel("timesteps")
    for ax in (ax_r, ax_e):
        ax.grid(alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
    ax_r.set_title(title or f"learning curve: {run.name}")
    fig.tight_layout()
    fig.savefig(out_png)
    plt.close(fig)
    return Path(out_png)
