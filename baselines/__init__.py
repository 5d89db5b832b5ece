"""Classical baselines for ``ASVTracking-v1``: the paper's Lyapunov controller, LOS-PID and an
offset-free linear time-varying MPC (``mpc``: OSQP's ADMM, compiled; ``solver="osqp"`` needs the ``mpc``
extra); and two sampling
planners on the env's own simulator (``oracle``: clairvoyant, a bound on what tracking can reach;
``mppi``: its realisable variant), which read the state of the env they are made with.

The baselines of ``BASELINE_NAMES`` are policies on the env observation alone, with SB3's
``predict(obs, state=None, episode_start=None, deterministic=True) -> (action, state)``,
for a single observation (d,) or a batch (N, d). Build one with ``make(name, env)``.
"""

from __future__ import annotations

from typing import Any

from .common import BasePolicy, rollout
from .los_pid import LOSPIDController, LOSPIDGains
from .lyapunov import LyapunovController, LyapunovGains
from .mpc import MPCConfig, MPCController
from .oracle import MPPIPlanner, OracleConfig, OraclePlanner

_REGISTRY = {"lyapunov": LyapunovController, "los_pid": LOSPIDController, "mpc": MPCController}
BASELINE_NAMES: tuple[str, ...] = tuple(_REGISTRY)
# planners that need the env itself, not only its observation (``baselines/oracle.py``)
_REGISTRY.update({"oracle": OraclePlanner, "mppi": MPPIPlanner})
PLANNER_NAMES: tuple[str, ...] = ("oracle", "mppi")


def make(name: str, env: Any, **kwargs: Any) -> BasePolicy:
    """The baseline ``name`` for ``env`` (a single env, wrapped or not, or the vector env).

    Constants (``KayakParams``, ``control_dt``, action mode) come from the env's config;
    ``kwargs`` go to the controller (e.g. ``gains=``).
    """
    if name not in _REGISTRY:
        raise ValueError(f"unknown baseline {name!r}; valid: {', '.join(BASELINE_NAMES + PLANNER_NAMES)}")
    return _REGISTRY[name](env, **kwargs)


__all__ = ["BASELINE_NAMES", "PLANNER_NAMES", "make", "OraclePlanner", "MPPIPlanner", "OracleConfig",
           "LyapunovController", "LyapunovGains", "LOSPIDController", "LOSPIDGains",
           "MPCController", "MPCConfig", "BasePolicy", "rollout"]
