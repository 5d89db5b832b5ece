"""Residual policies: a learned correction on top of a classical controller.

``action = clip(base(obs) + scale * agent(obs), -1, 1)``: the agent (PPO/SAC) learns only what
the classical law (``baselines``: ``los_pid`` or ``lyapunov``) gets wrong, in units of the action
range, at most ``scale`` of it either way. It starts from the classical controller's
performance (a zero residual reproduces it exactly) instead of from a random policy: residual
policy learning (Silver et al. 2018, arXiv:1812.06298; Johannink et al. 2019, ICRA), a standard way
to put RL on top of a working controller. The base runs on the raw observation (before
``VecNormalize``) with its own state (LOS-PID's integrator), reset at every episode start.

Config: ``residual: {base: los_pid, scale: 0.5}`` (``python -m train -p 'residual={base: los_pid}'``).
The export records it (``policy.json``: ``residual``), and ``eval`` rebuilds the same composition,
so an exported residual agent is evaluated exactly as it was trained.

Why the base controller is an argument of ``ResidualPolicy``: the classical laws live in
``baselines``, which imports ``asv_gym``; this file format module is part of ``asv_gym`` and so
must not import ``baselines`` (the package graph is one-way). The caller, which may import
``baselines`` (``eval.policies.residual_policy``, ``train.vec_env``), builds the base with
``baselines.make(residual["base"], env)``; here are only the names, the check and the arithmetic.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

RESIDUAL_BASES = ("los_pid", "lyapunov")
DEFAULT_SCALE = 0.5


def check_residual(v: Any) -> dict[str, Any] | None:
    """None, or a ``{"base": name, "scale": s}`` mapping with a known base and 0 < s <= 2;
    ``ValueError`` naming the bad value otherwise."""
    if v is None:
        return None
    if not isinstance(v, dict):
        raise ValueError(f"residual = {v!r} must be null or a mapping {{base: NAME, scale: S}}")
    bad = set(v) - {"base", "scale"}
    if bad:
        raise ValueError(f"residual: unknown key(s) {sorted(bad)}; valid: base, scale")
    base = v.get("base")
    if base not in RESIDUAL_BASES:
        raise ValueError(f"residual.base = {base!r}; valid: {', '.join(RESIDUAL_BASES)}")
    scale = v.get("scale", DEFAULT_SCALE)
    if isinstance(scale, bool) or not isinstance(scale, (int, float)) or not (math.isfinite(scale) and 0 < scale <= 2):
        raise ValueError(f"residual.scale = {scale!r} must be a number in (0, 2] (fraction of the action range)")
    return {"base": base, "scale": float(scale)}


def compose(base_action: np.ndarray, residual_action: np.ndarray, scale: float) -> np.ndarray:
    """The env action: base + scale * residual, clipped to the action box [-1, 1]."""
    return np.clip(np.asarray(base_action, np.float32) + np.float32(scale) * np.asarray(residual_action, np.float32),
                   -1.0, 1.0)


class ResidualPolicy:
    """``agent`` (``predict(obs) -> (action, _)``, e.g. an ``ExportedPolicy``) on top of the classical
    controller ``base`` (built by the caller for the env, see the module docstring); SB3-style
    ``predict``. The recurrent state is the base's (LOS-PID's integrator); for a recurrent agent
    (``agent.recurrent``: RecurrentPPO's LSTM) it is the pair ``(base state, agent state)``."""

    def __init__(self, agent: Any, base: Any, scale: float) -> None:
        self.agent, self.base, self.scale = agent, base, float(scale)

    def predict(self, observation: np.ndarray, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        if getattr(self.agent, "recurrent", False):
            base_state, agent_state = (None, None) if state is None else state
            base_action, base_state = self.base.predict(observation, base_state, episode_start, deterministic=True)
            residual_action, agent_state = self.agent.predict(observation, agent_state, episode_start,
                                                              deterministic=deterministic)
            return compose(base_action, residual_action, self.scale), (base_state, agent_state)
        base_action, state = self.base.predict(observation, state, episode_start, deterministic=True)
        residual_action, _ = self.agent.predict(observation, deterministic=deterministic)
        return compose(base_action, residual_action, self.scale), state


__all__ = ["ResidualPolicy", "check_residual", "compose", "RESIDUAL_BASES", "DEFAULT_SCALE"]
