"""Fixtures of the policy-format tests: real exports of untrained SB3 agents (no training, about a second)."""

from __future__ import annotations

import shutil
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import asv_gym  # noqa: F401  (registers ASVTracking-v1)
from asv_gym.policy.export import export_policy


def vecnormalize_with_statistics(steps: int = 40):
    """SB3 ``VecNormalize`` over the scalar env whose running statistics have seen ``steps`` random steps."""
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    venv = VecNormalize(DummyVecEnv([lambda: gym.make("ASVTracking-v1", sea_state=3)]), norm_obs=True,
                        norm_reward=False)
    venv.seed(7)
    venv.reset()
    rng = np.random.default_rng(0)
    for _ in range(steps):
        venv.step(rng.uniform(-1, 1, (1, 1)).astype(np.float32))
    venv.training = False
    return venv


def untrained(algo: str, venv):
    from stable_baselines3 import PPO, SAC

    if algo == "ppo":
        return PPO("MlpPolicy", venv, seed=0, device="cpu", policy_kwargs={"net_arch": {"pi": [8, 8], "vf": [8, 8]}})
    return SAC("MlpPolicy", venv, seed=0, device="cpu", policy_kwargs={"net_arch": [8, 8]})


@pytest.fixture(scope="session")
def exported(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """``{"ppo": folder, "sac": folder}``: ``export_policy`` of untrained agents with VecNormalize statistics."""
    venv = vecnormalize_with_statistics()
    out = {}
    for algo in ("ppo", "sac"):
        out[algo] = export_policy(untrained(algo, venv), venv, tmp_path_factory.mktemp(f"export_{algo}"),
                                  {"env_kwargs": {"sea_state": 3}})
    venv.close()
    return out


@pytest.fixture
def export_copy(exported: dict[str, Path], tmp_path: Path) -> Path:
    dst = tmp_path / "export"
    shutil.copytree(exported["ppo"], dst)
    return dst
