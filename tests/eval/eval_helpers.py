"""Helpers for the eval tests: tiny policies with SB3's ``predict`` signature and a small evaluation setup."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import numpy as np

REPO = Path(__file__).resolve().parents[2]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))


class TinyPolicy:
    """Proportional steering on the cross-track and heading errors (obs 1 and 2).

    Its ``state`` counts steps per episode; it checks that the caller passes back the
    state it returned and resets it where ``episode_start`` is True.
    """

    def __init__(self, gain: float = 0.3) -> None:
        self.gain = gain
        self.last: np.ndarray | None = None
        self.calls = 0
        self.state_errors = 0
        self.max_batch = 0

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, np.ndarray]:
        obs = np.asarray(observation, dtype=np.float64)
        n = obs.shape[0]
        self.calls += 1
        self.max_batch = max(self.max_batch, n)
        if state is None:
            if self.last is not None:
                self.state_errors += 1
            state = np.zeros(n)
        else:
            if self.last is None or not np.array_equal(state, self.last):
                self.state_errors += 1
            state = np.array(state, dtype=np.float64)
        if episode_start is not None:
            state[np.asarray(episode_start, dtype=bool)] = 0.0
        state = state + 1.0
        self.last = state
        a = np.clip(self.gain * obs[:, 1] + 1.0 * obs[:, 2], -1.0, 1.0)
        return a[:, None].astype(np.float32), state


class ConstantPolicy:
    """A fixed action (any action_mode: its width decides)."""

    def __init__(self, action: tuple[float, ...]) -> None:
        self.action = np.asarray(action, dtype=np.float32)

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, None]:
        n = np.asarray(observation).shape[0]
        return np.tile(self.action, (n, 1)), None


def tiny_specs() -> list:
    from eval.policies import PolicySpec

    return [PolicySpec("lyapunov", lambda env: TinyPolicy(0.3), {"action_mode": "rudder"}, source="test"),
            PolicySpec("tiny_soft", lambda env: TinyPolicy(0.05), {"action_mode": "rudder"}, source="test"),
            PolicySpec("straight_thrust", lambda env: ConstantPolicy((0.0, 0.0)), {"action_mode": "rudder_thrust"},
                       source="test")]


SMALL = {"sea_states": [3], "trajectories": ["line"], "episodes": 3, "seed_offset": 5, "episode_s": 10.0}


def failing_factory(env: Any) -> Any:
    """A policy factory that fails (module level: it pickles into ``eval.jobs``'s worker processes)."""
    raise RuntimeError("sentinel: this policy cannot be built")


def echo_after(job: tuple) -> tuple[int, int]:
    """``(index, worker pid)`` of ``job = (index, seconds[, wait_for, touch])`` (a job for ``eval.jobs.run_jobs``):
    sleeps ``seconds``, waits (at most 60 s) until the file ``wait_for`` exists, then creates ``touch``."""
    import os
    import time
    from pathlib import Path

    index, seconds, wait_for, touch = (*job, None, None)[:4]
    time.sleep(seconds)
    deadline = time.monotonic() + 60.0
    while wait_for is not None and not Path(wait_for).exists() and time.monotonic() < deadline:
        time.sleep(0.02)
    if touch is not None:
        Path(touch).touch()
    return index, os.getpid()
