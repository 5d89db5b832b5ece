"""Shared fixtures of the baseline tests: one vectorised rollout per setting, reused."""

from __future__ import annotations

import os
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
if ROOT not in sys.path:  # `pytest` without an installed package or `python -m`
    sys.path.insert(0, ROOT)

from baselines.paper import run_paper_scenario  # noqa: E402

N_SEEDS = 10  # wave seeds per sea, run as one vector env


@pytest.fixture(scope="session")
def paper_runs() -> dict:
    """The paper scenario with the Lyapunov controller in the three seas (held-out test seeds)."""
    return {sea: run_paper_scenario(sea, N_SEEDS) for sea in (0, "paper", "paper_consistent")}
