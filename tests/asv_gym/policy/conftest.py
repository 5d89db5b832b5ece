"""Fixtures of the policy-format tests: real exports of untrained SB3 agents (no training, about a second)."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
from policy_helpers import untrained, vecnormalize_with_statistics

import asv_gym  # noqa: F401  (registers ASVTracking-v1)
from asv_gym.policy.export import export_policy


@pytest.fixture(scope="session")
def exported(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """``{algo: folder}`` for ppo, sac, tqc and ppo_lstm: ``export_policy`` of untrained agents with VecNormalize
    statistics."""
    venv = vecnormalize_with_statistics()
    out = {}
    for algo in ("ppo", "sac", "tqc", "ppo_lstm"):
        out[algo] = export_policy(untrained(algo, venv), venv, tmp_path_factory.mktemp(f"export_{algo}"),
                                  {"env_kwargs": {"sea_state": 3}})
    venv.close()
    return out


@pytest.fixture
def export_copy(exported: dict[str, Path], tmp_path: Path) -> Path:
    dst = tmp_path / "export"
    shutil.copytree(exported["ppo"], dst)
    return dst
