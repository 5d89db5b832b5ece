"""Helpers shared by the env tests (imported by name: pytest puts this folder on sys.path)."""

from __future__ import annotations

from typing import Any

import numpy as np

import asv_gym
from asv_gym.envs.layout import INFO_KEYS

# every per-step info key (the ones the single env returns from step and reset, minus the
# reset-only "sea" / "trajectory")
STEP_INFO_KEYS: tuple[str, ...] = INFO_KEYS

# domain-randomised, short, tight episodes: several autoresets (truncations every 20 steps,
# some terminations at 6 m) in a few dozen steps
DR_KWARGS: dict[str, Any] = {
    "sea_state": [0, 2, 3, 5, "paper", "paper_consistent"],
    "trajectory": list(asv_gym.TRAJECTORY_NAMES),
    "episode_s": 2.0,
    "max_distance_m": 6.0,
    "action_mode": "rudder_thrust",
}


def random_actions(n_steps: int, shape: tuple[int, ...], seed: int = 0, scale: float = 1.0) -> np.ndarray:
    """A fixed sequence of float32 actions in [-scale, scale]."""
    return np.random.default_rng(seed).uniform(-scale, scale, (n_steps, *shape)).astype(np.float32)


def single_rollout(env, seed: int, actions: np.ndarray, options: dict | None = None) -> dict[str, list]:
    """Reset with ``seed`` and step through ``actions`` (resetting, unseeded, when an episode ends,
    the way a NEXT_STEP vector env does: the step after the end returns the reset obs)."""
    obs, info = env.reset(seed=seed, options=options)
    out: dict[str, list] = {"obs": [obs], "reward": [], "terminated": [], "truncated": [], "info": [info]}
    done = False
    for a in actions:
        if done:
            obs, info = env.reset()
            r, te, tr = 0.0, False, False
        else:
            obs, r, te, tr, info = env.step(a)
        done = te or tr
        for k, v in (("obs", obs), ("reward", r), ("terminated", te), ("truncated", tr), ("info", info)):
            out[k].append(v)
    return out


def assert_step_info_equal(a: dict[str, Any], b: dict[str, Any], keys=STEP_INFO_KEYS) -> None:
    for k in keys:
        assert np.array_equal(np.asarray(a[k]), np.asarray(b[k])), (k, a[k], b[k])
