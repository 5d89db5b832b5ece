"""Wind loads on the kayak's above-water windage, with gusts.

Loads (Fossen 2021, sec. 10.1, eqs. 10.5-10.8 in the drag form of Isherwood 1972 / Blendermann
1994): with the apparent wind (air velocity relative to the hull) u_a, v_a in body axes
(horizontal; roll and pitch ignored), V_a^2 = u_a^2 + v_a^2 and q = 1/2 rho_air V_a^2,

    X = 1/2 rho_air C_X A_F V_a u_a      (= q C_X A_F cos(gamma), gamma = atan2(v_a, u_a))
    Y = 1/2 rho_air C_Y A_L V_a v_a      (= q C_Y A_L sin(gamma))
    N = x_w Y                            (the lateral force at the windage centre x_w)

A_F, A_L the frontal and lateral projected windage areas and C_X, C_Y the coefficients of
``KayakParams`` (estimates for a low hull with a thruster head and an electronics box; C_X and
C_Y at the low end of Fossen's ranges 0.5-0.9 / 0.7-0.95). The windage centre sits aft of the
CG (the thruster head and the box are aft), so a drifting kayak weathervanes bow into the wind.

Gusts: the wind speed is V_w (1 + g), g a first-order Gauss-Markov process of time constant
``gust_time_constant_s`` and standard deviation ``gust_relative_std`` (the turbulence intensity;
NORSOK N-003 gives ~0.1 near the sea surface), clipped to +/-3 std: a documented approximation
of a gust spectrum (Harris / NORSOK), stepped once per control step and only when there is wind.
"""

from __future__ import annotations

import math

from numba import njit

from ..kinematics import wrap_angle_rad
from ..params import P_GUST_STD, P_GUST_TC, P_WIND_AF, P_WIND_AL, P_WIND_CX, P_WIND_CY, P_WIND_XW, RHO_AIR_KG_M3
from ..rng import normal_pair
from .layout import ENV_GUST, ENV_WIND_DIR, ENV_WIND_U


@njit(cache=True, inline="always", error_model="numpy")
def gust_advance(env, rng, i, dt, P) -> None:
    """One exact Gauss-Markov step (dt s) of the relative gust deviation in the vehicle's
    ``environment`` block ``env`` (``layout.py``)."""
    if env[ENV_WIND_U] <= 0.0:
        return
    a = math.exp(-dt / P[P_GUST_TC])
    n, _ = normal_pair(rng, i)
    s = P[P_GUST_STD]
    env[ENV_GUST] = min(3.0 * s, max(-3.0 * s, a * env[ENV_GUST] + s * math.sqrt(1.0 - a * a) * n))


@njit(cache=True, inline="always", error_model="numpy")
def wind_loads(x, env, P, tau) -> None:
    """Add the wind's (X, Y, N) on a hull with state ``x`` (12,) to ``tau`` (module docstring)."""
    vw = env[ENV_WIND_U] * (1.0 + env[ENV_GUST])
    if vw <= 0.0:
        return
    d = env[ENV_WIND_DIR] - x[5]  # the direction the wind blows toward, relative to the bow
    ua = vw * math.cos(d) - x[6]
    va = vw * math.sin(d) - x[7]
    speed = math.sqrt(ua * ua + va * va)
    h = 0.5 * RHO_AIR_KG_M3 * speed
    fy = h * P[P_WIND_CY] * P[P_WIND_AL] * va
    tau[0] += h * P[P_WIND_CX] * P[P_WIND_AF] * ua
    tau[1] += fy
    tau[5] += P[P_WIND_XW] * fy


def wind_to_direction(from_rad: float) -> float:
    """The direction a wind blows toward from the meteorological 'from' direction (rad)."""
    return wrap_angle_rad(from_rad + math.pi)


WINDAGE_HEIGHT_M = 0.5  # height of the kayak's windage centre above the water, estimate


def wind_of_the_sea(hs_m: float) -> float:
    """Mean wind at the windage height of a fully developed Pierson-Moskowitz sea of significant
    height Hs: U19.5 = sqrt(g Hs / 0.21) (Hs = 0.21 U19.5^2 / g, docs/sources.md sec. 3c), brought down to
    WINDAGE_HEIGHT_M with the 1/7 power law of the marine surface layer (m/s)."""
    if hs_m <= 0.0:
        return 0.0
    return math.sqrt(9.81 * hs_m / 0.21) * (WINDAGE_HEIGHT_M / 19.5) ** (1.0 / 7.0)


__all__ = ["gust_advance", "wind_loads", "wind_to_direction", "wind_of_the_sea", "WINDAGE_HEIGHT_M"]
