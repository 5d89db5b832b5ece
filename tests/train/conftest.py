"""Tiny training runs shared by the train tests (seconds each)."""

from __future__ import annotations

from pathlib import Path

import pytest
from train_helpers import tiny_config


@pytest.fixture(scope="session")
def trained_runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """One tiny finished run per algorithm (trained in-process)."""
    from train.trainer import train

    runs: dict[str, Path] = {}
    for algo in ("ppo", "sac"):
        out = tmp_path_factory.mktemp(f"run_{algo}")
        train(tiny_config(algo), out, progress=False, argv=["--algo", algo], args={"algo": algo})
        runs[algo] = out
    return runs
