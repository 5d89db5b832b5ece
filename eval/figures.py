"""The report's Fig. 6 analogue: error distributions a reader can compare.

Overlaid filled histograms of several policies merge into one mass, so each policy gets its own
panel (small multiples on shared axes) with the paper's Lyapunov law as a thin black reference
outline and the 0.5 m line, and one ECDF panel (or, with ``log_count``, a log-scale CCDF showing
the tail) draws every policy as a line. Colours are the Okabe-Ito palette (colour-blind safe),
black for the reference.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .evaluate import REFERENCE_POLICY  # noqa: E402

# Okabe & Ito (2008), "Color Universal Design"; yellow last (weak on white), black kept for the reference
OKABE_ITO = ("#e69f00", "#56b4e9", "#009e73", "#d55e00", "#0072b2", "#cc79a7", "#f0e442")
REFERENCE_COLOUR = "#000000"
LINESTYLES = ("-", "--", "-.", ":")  # after the 7 colours, so an 8th policy still differs from the 1st
CLOSE_M = 0.5  # the paper's Fig. 6 threshold
PANEL_COLUMNS = 3


def policy_styles(names: Sequence[str], reference: str | None = REFERENCE_POLICY) -> dict[str, tuple[str, str]]:
    """(colour, linestyle) per policy: black for ``reference``, Okabe-Ito in order for the others."""
    out, k = {}, 0
    for n in names:
        if n == reference:
            out[n] = (REFERENCE_COLOUR, "-")
        else:
            out[n] = (OKABE_ITO[k % len(OKABE_ITO)], LINESTYLES[(k // len(OKABE_ITO)) % len(LINESTYLES)])
            k += 1
    return out


def sea_label(sea: Any) -> str:
    return f"WMO {sea}" if isinstance(sea, int) else str(sea)


def fig_histogram(ev: Any, sea: Any, traj: str, path: Path | None, log_count: bool = False) -> Any:
    """Per-step tracking error (top) and |cross-track error| (bottom) of every policy in sea state
    ``sea`` on ``traj``: one histogram panel per policy (fraction of samples per bin, shared axes;
    the last bin holds every sample above the 99th percentile) and an ECDF panel of all policies.
    ``log_count``: logarithmic fraction axis and a CCDF, P(error >= x), instead of the ECDF.

    Axes carry a gid (``hist:<quantity>:<policy>``, ``cdf:<quantity>``) for tests. ``path`` None
    returns the open figure.
    """
    names = [p["name"] for p in ev.config["policies"]]
    reference = REFERENCE_POLICY if REFERENCE_POLICY in names else None
    style = policy_styles(names, reference)
    ncols = min(PANEL_COLUMNS, len(names))
    nrows = math.ceil(len(names) / ncols)
    width, half = 3.0 * ncols + 4.8, 2.1 * nrows + 0.5
    fig = plt.figure(figsize=(width, 2 * half))
    # a fixed layout (inches, as fractions of each half): constrained layout's solver took most of the
    # report's figure time (issue 23); margins for the tick and axis labels, titles and the half's title
    gap = 0.6  # between panels, for the tick labels, x label and title between them
    cell_w = (width - 0.7 - ncols * gap) / (ncols + 1)
    cell_h = (half - 1.0 - (nrows - 1) * gap) / nrows
    margins = {"left": 0.55 / width, "right": 1.0 - 0.15 / width, "bottom": 0.45 / half, "top": 1.0 - 0.55 / half,
               "wspace": gap / cell_w, "hspace": gap / cell_h}
    for sub, source, key, what in zip(fig.subfigures(2, 1), (ev.errors, ev.cross_errors), ("tracking", "cross"),
                                      ("tracking error |e|", "cross-track error |e_y|"), strict=True):
        data = {n: np.abs(np.asarray(source[(n, sea, traj)], dtype=float)) for n in names}
        allv = np.concatenate(list(data.values()))
        upper = max(float(np.percentile(allv, 99)) if allv.size else 1.0, 1.0)
        bins = np.linspace(0.0, upper, 41)
        gs = sub.add_gridspec(nrows, ncols + 1, width_ratios=[1.0] * ncols + [1.7], **margins)
        first = None
        for i, n in enumerate(names):
            ax = sub.add_subplot(gs[i // ncols, i % ncols], sharex=first, sharey=first)
            first = first or ax
            ax.set_gid(f"hist:{key}:{n}")
            d = np.clip(data[n], 0.0, upper)
            if d.size:
                ax.hist(d, bins=bins, weights=np.full(d.size, 1.0 / d.size), histtype="stepfilled",
                        color=style[n][0], alpha=0.55 if n != reference else 0.25, lw=0)
                ax.text(0.97, 0.93, f"{100 * np.mean(data[n] < CLOSE_M):.0f} % < {CLOSE_M:g} m", ha="right",
                        va="top", transform=ax.transAxes, fontsize=8)
            if reference is not None and data[reference].size:
                r = np.clip(data[reference], 0.0, upper)
                ax.hist(r, bins=bins, weights=np.full(r.size, 1.0 / r.size), histtype="step", color=REFERENCE_COLOUR,
                        lw=0.8, label=f"{reference} (paper's law)")
            ax.axvline(CLOSE_M, color="0.3", ls=":", lw=1)
            ax.set_title(n, fontsize=9, color=style[n][0] if n != reference else REFERENCE_COLOUR)
            if log_count:
                ax.set_yscale("log")
            if i % ncols == 0:
                ax.set_ylabel("fraction" + (" (log)" if log_count else ""), fontsize=8)
            if i // ncols == nrows - 1 or i + ncols >= len(names):
                ax.set_xlabel(f"{what.split(' |')[0]} (m)", fontsize=8)
            ax.tick_params(labelsize=7)
            ax.grid(alpha=0.3)
        cdf = sub.add_subplot(gs[:, ncols])
        cdf.set_gid(f"cdf:{key}")
        for n in names:
            x = np.sort(data[n])
            if not x.size:
                continue
            k = np.arange(x.size)
            y = 1.0 - k / x.size if log_count else (k + 1) / x.size  # P(E >= x) never reaches 0 on a log axis
            cdf.step(x, y, where="post", color=style[n][0], ls=style[n][1], lw=1.6 if n != reference else 1.2,
                     label=n)
        cdf.axvline(CLOSE_M, color="0.3", ls=":", lw=1)
        cdf.set_xlim(0.0, upper)
        if log_count:
            cdf.set_yscale("log")
        cdf.set_xlabel(f"{what} (m)", fontsize=8)
        cdf.set_ylabel("P(error >= x) (log)" if log_count else "P(error <= x)", fontsize=8)
        cdf.set_title("CCDF, all policies" if log_count else "ECDF, all policies", fontsize=9)
        cdf.tick_params(labelsize=7)
        cdf.grid(alpha=0.3)
        cdf.legend(fontsize=7, loc="upper right" if log_count else "lower right")
        sub.suptitle(f"{what}, sea state {sea_label(sea)}, trajectory {traj!r}; last bin: >= {upper:.1f} m"
                     + (f"; black outline: {reference}" if reference else ""), fontsize=10)
    if path is None:
        return fig
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return None


__all__ = ["fig_histogram", "policy_styles", "OKABE_ITO", "REFERENCE_COLOUR"]
