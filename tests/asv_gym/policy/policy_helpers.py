"""Helpers of the policy-format tests (a module of its own: ``from conftest import`` would pick
whichever ``conftest`` is first on ``sys.path`` when several test folders run together)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np

import asv_gym  # noqa: F401  (registers ASVTracking-v1)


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
    from sb3_contrib import TQC, RecurrentPPO
    from stable_baselines3 import PPO, SAC

    if algo == "ppo_lstm":  # ortho_init off: random (not orthogonal-unit) weights make the memory visible
        return RecurrentPPO("MlpLstmPolicy", venv, seed=0, device="cpu", n_steps=16, batch_size=16,
                            policy_kwargs={"lstm_hidden_size": 8, "net_arch": {"pi": [8], "vf": [8]},
                                           "ortho_init": False})
    if algo == "tqc":
        return TQC("MlpPolicy", venv, seed=0, device="cpu", policy_kwargs={"net_arch": [8, 8], "n_quantiles": 5})
    if algo == "ppo":
        return PPO("MlpPolicy", venv, seed=0, device="cpu", policy_kwargs={"net_arch": {"pi": [8, 8], "vf": [8, 8]}})
    return SAC("MlpPolicy", venv, seed=0, device="cpu", policy_kwargs={"net_arch": [8, 8]})
