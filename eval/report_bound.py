"""The report's bound section: the clairvoyant oracle's headline and every policy's normalised
score (``eval.evaluate.bound_and_scores``); ``eval.report.leaderboard_blocks`` adds it."""

from __future__ import annotations

from typing import Any

Block = tuple


def bound_blocks(lb: dict[str, Any], headline: str) -> list[Block]:
    """The bound (the clairvoyant oracle's headline) and every policy's normalised score."""
    from .report import LABELS, fmt_ci

    bd = lb["bound"]
    label = LABELS.get(headline, headline)
    b: list[Block] = [("h3", "The bound and the normalised score")]
    b.append(("p", f"Bound: {fmt_ci(bd, 'mean', 'ci95', 3)} ({label} of `{bd['policy']}`). `{bd['policy']}` is "
                   "clairvoyant: its planner runs the env's own simulator with the episode's exact future (sea "
                   "realisation, current, wind, faults, true state), so it is a reference for what tracking is "
                   "achievable on this task, not a deployable controller. Normalised score = "
                   f"{bd['score']}: 0 = the paper's Lyapunov law, 1 = the bound (as Atari's human-normalised "
                   "score; above 1 beats the planner, below 0 is worse than Lyapunov). 95 % CI: paired stratified "
                   "bootstrap over the same episodes (strata = the (sea state, trajectory) combinations)."))
    b.append(("table", ["policy", f"{label} [95 % CI]", "normalised score [95 % CI]"],
              [[n, fmt_ci(r[headline], "mean", "ci95", 3), fmt_ci(r["normalised_score"], "mean", "ci95", 2)]
               for n, r in lb["rows"].items()]))
    return b


__all__ = ["bound_blocks"]
