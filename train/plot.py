"""Learning curve PNG from ``eval/evaluations.npz`` (validation) or, failing that, the monitor logs."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def read_monitor(folder: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Episode returns and lengths from ``*.monitor.csv`` files (in start order; no pandas needed)."""
    import csv

    rets: list[float] = []
    lens: list[int] = []
    for f in sorted(Path(folder).glob("*.monitor.csv")):
        with open(f, newline="") as fh:
            fh.readline()  # the '#{...}' JSON header line
            for row in csv.DictReader(fh):
                rets.append(float(row["r"]))
                lens.append(int(row["l"]))
    if not rets:
        raise FileNotFoundError(f"no episodes in {folder}/*.monitor.csv")
    return np.asarray(rets), np.asarray(lens)


def plot_learning_curve(run_dir: str | Path, out_png: str | Path, title: str | None = None) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    run = Path(run_dir)
    fig, ax = plt.subplots(figsize=(7, 4), dpi=110)
    npz = run / "eval" / "evaluations.npz"
    if npz.exists():
        with np.load(npz, allow_pickle=False) as z:
            t, res = z["timesteps"], z["results"]
            rms = z["rms_tracking_error"] if "rms_tracking_error" in z else None
        mean, std = np.nanmean(res, axis=1), np.nanstd(res, axis=1)
        ax.plot(t, mean, "C0-o", ms=3, label="validation return (mean)")
        ax.fill_between(t, mean - std, mean + std, color="C0", alpha=0.2)
        ax.set_ylabel("episode return")
        if rms is not None and rms.size:
            ax2 = ax.twinx()
            ax2.plot(t, np.nanmean(rms, axis=1), "C3-s", ms=3, label="validation RMS tracking error")
            ax2.set_ylabel("RMS tracking error (m)", color="C3")
            h1, l1 = ax.get_legend_handles_labels()
            h2, l2 = ax2.get_legend_handles_labels()
            ax.legend(h1 + h2, l1 + l2, loc="center right", fontsize=8)
    else:
        r, lengths = read_monitor(run / "monitor")
        steps = np.cumsum(lengths)
        k = max(len(r) // 50, 1)
        smooth = np.convolve(r, np.ones(k) / k, mode="valid")
        ax.plot(steps[k - 1:], smooth, "C0-", label="training return (smoothed)")
        ax.set_ylabel("episode return")
        ax.legend(fontsize=8)
    ax.set_xlabel("timesteps")
    ax.set_title(title or f"learning curve: {run.name}")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out_png)
    plt.close(fig)
    return Path(out_png)
