"""Ocean current: a slowly varying, irrotational current in the horizontal plane.

The current enters the kinetics through the velocity relative to the water, nu_r = nu - nu_c
(Fossen 2021, sec. 10.3; PythonVehicleSimulator ``otter.py``): damping and added-mass Coriolis
act on nu_r (``dynamics.py``), so a hull without thrust in calm water drifts with the current.
The kernel adds the current to the waves' orbital velocity in the water-velocity vector.

Slow variation (Fossen 2021, eq. 10.94's first-order Gauss-Markov model, bounded): the speed is
V_c (1 + d_u) and the direction mu_c + d_a, with d_u and d_a first-order Gauss-Markov processes
of time constant ``KayakParams.current_time_constant_s`` and standard deviations
``current_speed_relative_std`` and ``current_direction_std_rad``, clipped to +/-2 standard
deviations, stepped exactly once per control step from the vehicle's kernel stream (only when
the current is non-zero, so a current-free sea draws nothing).
"""

from __future__ import annotations

import math

from numba import njit

from ..params import P_CUR_ASTD, P_CUR_TC, P_CUR_USTD
from ..rng import normal_pair
from .layout import ENV_CUR_DA, ENV_CUR_DIR, ENV_CUR_DU, ENV_CUR_U


@njit(cache=True, inline="always", error_model="numpy")
def current_advance(env, rng, i, dt, P) -> None:
    """One exact Gauss-Markov step (dt s) of the current's speed and direction deviations in the
    vehicle's ``environment`` block ``env`` (``layout.py``)."""
    if env[ENV_CUR_U] <= 0.0:
        return
    a = math.exp(-dt / P[P_CUR_TC])
    b = math.sqrt(1.0 - a * a)
    n1, n2 = normal_pair(rng, i)
    su, sa = P[P_CUR_USTD], P[P_CUR_ASTD]
    env[ENV_CUR_DU] = min(2.0 * su, max(-2.0 * su, a * env[ENV_CUR_DU] + su * b * n1))
    env[ENV_CUR_DA] = min(2.0 * sa, max(-2.0 * sa, a * env[ENV_CUR_DA] + sa * b * n2))


@njit(cache=True, inline="always", error_model="numpy")
def current_ned(env):
    """(north, east) current velocity (m/s) with its slow variation."""
    u = env[ENV_CUR_U] * (1.0 + env[ENV_CUR_DU])
    d = env[ENV_CUR_DIR] + env[ENV_CUR_DA]
    return u * math.cos(d), u * math.sin(d)


__all__ = ["current_advance", "current_ned"]
