"""Helpers for the train tests: tiny configs (seconds per run) and the subprocess environment."""

from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[2]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

# tiny nets, short episodes (10 s = 100 steps, so autoresets happen), frequent eval/checkpoints
TINY: dict[str, dict[str, Any]] = {
    "ppo": {"n_timesteps": 512, "n_envs": 2, "n_steps": 64, "batch_size": 64, "n_epochs": 1,
            "policy_kwargs": {"net_arch": {"pi": [8, 8], "vf": [8, 8]}}, "eval_freq": 256, "eval_episodes": 2,
            "eval_envs": 2, "save_freq": 256},
    "sac": {"n_timesteps": 300, "n_envs": 2, "learning_starts": 64, "batch_size": 32, "buffer_size": 2000,
            "policy_kwargs": {"net_arch": [8, 8]}, "eval_freq": 150, "eval_episodes": 2, "eval_envs": 2,
            "save_freq": 100, "save_replay_buffer": True},
    "ppo_lstm": {"n_timesteps": 256, "n_envs": 2, "n_steps": 32, "batch_size": 32, "n_epochs": 1,
                 "policy_kwargs": {"lstm_hidden_size": 8, "net_arch": {"pi": [8], "vf": [8]}}, "eval_freq": 128,
                 "eval_episodes": 2, "eval_envs": 2, "save_freq": 128},
    "tqc": {"n_timesteps": 200, "n_envs": 2, "learning_starts": 64, "batch_size": 32, "buffer_size": 2000,
            "policy_kwargs": {"net_arch": [8, 8], "n_quantiles": 5}, "eval_freq": 100, "eval_episodes": 2,
            "eval_envs": 2, "save_freq": 100},
}
TINY_ENV = {"episode_s": 10.0}

PPO_STEPS, SAC_STEPS = 4096, 400  # n_timesteps of the tiny sweep's trials


def tiny_sweep() -> dict[str, Any]:
    """A sweep of 2 algos x 2 seeds x 1 short task (tests/train/test_sweep.py runs it on Ray)."""
    ppo = {**TINY["ppo"], "eval_freq": 1024, "save_freq": 512}  # long enough to be caught between checkpoints
    sac = {**TINY["sac"], "eval_freq": 200, "save_freq": 200}
    for p in (ppo, sac):
        p.pop("n_timesteps", None)
    return {"name": "tiny", "algos": {"ppo": {"params": ppo}, "sac": {"params": sac}}, "seeds": 2,
            "tasks": [{"name": "line3", "env_kwargs": {"sea_state": 3, "trajectory": "line", "episode_s": 10.0}}],
            "timesteps": {"ppo": PPO_STEPS, "sac": SAC_STEPS}, "eval": {"episodes": 4}}


def tiny_config(algo: str, **extra: Any) -> dict[str, Any]:
    from train import config as C

    over = {**TINY[algo], **extra}
    over["env_kwargs"] = {**TINY_ENV, **over.get("env_kwargs", {})}
    return C.resolve(algo, None, over)


def subprocess_env() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(REPO) + os.pathsep + env.get("PYTHONPATH", "")
    env["OMP_NUM_THREADS"] = "1"
    return env


