"""Vectorised evaluation rollouts: N held-out episodes at once in the native vector env.

One ``ASVTrackingVectorEnv`` (``autoreset_mode=DISABLED``) holds all episodes of a
(sea state, trajectory, policy interface); it is reset with the test seeds, so sub-env i
replays the single-env episode of seed ``seeds[i]`` for every policy (paired comparison).
Each step makes one ``predict`` call for the whole batch. A sub-env whose episode ended is
reset (unrecorded) only to keep the batch steppable; its samples after the end are NaN.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from gymnasium.vector import AutoresetMode

from asv_gym.envs.vector import ASVTrackingVectorEnv

from .policies import Policy

# per-step traces taken from the step infos
CHANNELS = ("tracking_error", "cross_track_error", "along_track_error", "heading", "heading_error",
            "rudder_angle", "x", "y", "ref_x", "ref_y", "control_error", "control_cross_track_error", "reward",
            "thrust_fraction", "speed")


@dataclass
class Rollout:
    """Traces of N episodes, ``(T + 1, N)`` each: sample 0 is the reset state (t = 0), sample k
    the state after step k (t = k dt); NaN after an episode's end.

    ``tracking_error`` / ``cross_track_error`` are the *true* errors (truth against the
    reference: what the mission gets). ``control_error`` / ``control_cross_track_error`` use
    the navigation estimate instead of the truth (what a controller can act on); without
    sensors they equal the true ones. ``reward`` is the env's reward of the step that led to the
    sample (NaN at t = 0)."""

    seeds: list[int]
    time: np.ndarray  # (T + 1,) s
    traces: dict[str, np.ndarray]
    length: np.ndarray  # (N,) valid samples, reset sample included
    terminated: np.ndarray  # (N,) bool: ended by termination (distance or capsize), not the time limit
    status: np.ndarray  # (N,) final simulator status (0 = ok)
    sea: dict[str, list[Any]] = field(default_factory=dict)

    def __getitem__(self, key: str) -> np.ndarray:
        return self.traces[key]

    @property
    def num_episodes(self) -> int:
        return len(self.seeds)

    @property
    def initial_state(self) -> np.ndarray:
        """(N, 3): x, y (m) and heading (rad) at reset."""
        return np.stack([self.traces["x"][0], self.traces["y"][0], self.traces["heading"][0]], axis=1)


def make_env(num_envs: int, sea_state: Any, trajectory: str, episode_s: float = 120.0,
             **interface: Any) -> ASVTrackingVectorEnv:
    """The evaluation vector env: benchmark task (its env kwargs) and the policy's interface kwargs
    (action_mode, ...) together in ``interface``."""
    return ASVTrackingVectorEnv(num_envs, sea_state=sea_state, trajectory=trajectory, episode_s=episode_s,
                                autoreset_mode=AutoresetMode.DISABLED, **interface)


def control_errors(info: dict[str, Any]) -> tuple[np.ndarray, np.ndarray]:
    """(distance, cross-track offset) of the navigation estimate from the reference point, in the
    reference frame (the true position where the env has no sensors, or at reset)."""
    ref = info["reference_position"]
    est = info.get("estimated_position")
    if est is None:
        return info["tracking_error"], info["cross_track_error"]
    ref_heading = info["euler"][:, 2] - info["heading_error"]
    dx, dy = est[:, 0] - ref[:, 0], est[:, 1] - ref[:, 1]
    return np.hypot(dx, dy), -np.sin(ref_heading) * dx + np.cos(ref_heading) * dy


def _record(traces: dict[str, np.ndarray], k: int, info: dict[str, Any], alive: np.ndarray,
            reward: np.ndarray | None = None) -> None:
    pos, ref, euler = info["position"], info["reference_position"], info["euler"]
    ce, cc = control_errors(info)
    values = {"tracking_error": info["tracking_error"], "cross_track_error": info["cross_track_error"],
              "along_track_error": info["along_track_error"], "heading": euler[:, 2],
              "heading_error": info["heading_error"], "rudder_angle": info["rudder_angle"],
              "x": pos[:, 0], "y": pos[:, 1], "ref_x": ref[:, 0], "ref_y": ref[:, 1],
              "control_error": ce, "control_cross_track_error": cc,
              "reward": np.nan if reward is None else reward, "thrust_fraction": info["thrust_fraction"],
              "speed": info["speed"]}
    for name, v in values.items():
        traces[name][k] = np.where(alive, v, np.nan)


def run_episodes(env: ASVTrackingVectorEnv, policy: Policy, seeds: Sequence[int],
                 options: dict[str, Any] | None = None) -> Rollout:
    """Run one episode per sub-env from ``env.reset(seed=seeds, options=options)`` until every one
    has ended (``options``: a task's reset options, e.g. ``{"scenario": "paper"}``)."""
    n = env.num_envs
    seeds = [int(s) for s in seeds]
    if len(seeds) != n:
        raise ValueError(f"{len(seeds)} seeds for a vector env of {n} episodes")
    steps = int(env.config.episode_steps)
    dt = float(env.config.control_dt)
    act_dim = int(env.single_action_space.shape[0])
    traces = {c: np.full((steps + 1, n), np.nan) for c in CHANNELS}
    obs, info = env.reset(seed=seeds, options=dict(options) if options else None)
    sea = {k: np.asarray(v).tolist() for k, v in info["sea"].items() if not k.startswith("_")}
    alive = np.ones(n, dtype=bool)
    _record(traces, 0, info, alive)
    length = np.ones(n, dtype=np.int64)
    terminated = np.zeros(n, dtype=bool)
    status = np.zeros(n, dtype=np.int64)
    start = np.ones(n, dtype=bool)
    state = None
    for k in range(1, steps + 1):
        action, state = policy.predict(obs, state=state, episode_start=start, deterministic=True)
        action = np.asarray(action, dtype=np.float64).reshape(n, act_dim)
        obs, reward, term, trunc, info = env.step(action)
        start[:] = False
        _record(traces, k, info, alive, reward)
        length[alive] += 1
        status[alive] = info["status"][alive]
        terminated |= alive & term
        done = term | trunc
        alive &= ~done
        if not alive.any():
            break
        if done.any():  # DISABLED autoreset: restart finished sub-envs (not recorded) to keep stepping
            obs, _ = env.reset(options={"reset_mask": done})
            start |= done
    return Rollout(seeds, np.arange(steps + 1) * dt, traces, length, terminated, status, sea)


__all__ = ["Rollout", "run_episodes", "make_env", "CHANNELS", "control_errors"]
