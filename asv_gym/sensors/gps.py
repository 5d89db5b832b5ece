"""GPS receiver (u-blox NEO-7 class, ``config.py``): position with a Gauss-Markov error, and
speed and course over ground.

Error per axis (north, east), stepped exactly between fixes t_{k-1} -> t_k (dt = t_k - t_{k-1};
first-order Gauss-Markov = Ornstein-Uhlenbeck, exact discretisation, as in Brown & Hwang,
"Introduction to Random Signals and Applied Kalman Filtering")::

    b_k = exp(-dt / T) b_{k-1} + sigma_gm sqrt(1 - exp(-2 dt / T)) n_k,   n_k ~ N(0, 1)
    p_k = p_true(t_k - L) + b_k + sigma_w w_k

drawn from the stationary N(0, sigma_gm^2) at reset (``SensorSuite.reset``). SOG/COG: the true
horizontal velocity over ground (eq. 2, v_ned = R_i^b v_b) plus white per-axis noise, as speed
and course atan2(v_e, v_n). The per-sample draws come from the vehicle's stream
(``asv_gym.physics.rng``) in the order: the error's two normals, the position's, the velocity's.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..physics.kinematics import rotation_body_to_ned
from ..physics.rng import normal_pair
from .layout import Q_SGM, Q_SV, Q_SW, Q_TAU


@njit(cache=True, inline="always", error_model="numpy")
def gps_error_step(gm, rng, i, dt, Q) -> None:
    """b_k = a b_{k-1} + sigma_gm sqrt(1 - a^2) n_k, a = exp(-dt / T): the Gauss-Markov error
    ``gm`` [north, east] (m) stepped exactly over dt s."""
    a = math.exp(-dt / Q[Q_TAU])
    s = Q[Q_SGM] * math.sqrt(max(0.0, 1.0 - a * a))
    n1, n2 = normal_pair(rng, i)
    gm[0] = a * gm[0] + s * n1
    gm[1] = a * gm[1] + s * n2


@njit(cache=True, inline="always", error_model="numpy")
def gps_position_sample(truth, gm, rng, i, Q, out) -> None:
    """p_k = p_true + b_k + sigma_w w_k into ``out`` [north, east] (m); ``truth`` the delayed 12-state."""
    w1, w2 = normal_pair(rng, i)
    out[0] = truth[0] + gm[0] + Q[Q_SW] * w1
    out[1] = truth[1] + gm[1] + Q[Q_SW] * w2


@njit(cache=True, inline="always", error_model="numpy")
def sog_cog_sample(truth, rng, i, Q, out) -> None:
    """[speed (m/s), course (rad)] over ground of v_ned = R_i^b v_b (eq. 2) plus white per-axis noise."""
    R = rotation_body_to_ned(truth[3], truth[4], truth[5])
    vn = R[0][0] * truth[6] + R[0][1] * truth[7] + R[0][2] * truth[8]
    ve = R[1][0] * truth[6] + R[1][1] * truth[7] + R[1][2] * truth[8]
    v1, v2 = normal_pair(rng, i)
    vn += Q[Q_SV] * v1
    ve += Q[Q_SV] * v2
    out[0] = math.sqrt(vn * vn + ve * ve)
    out[1] = math.atan2(ve, vn)


def true_sog_cog(x: np.ndarray) -> np.ndarray:
    """True [speed, course] over ground of states (N, 12): horizontal part of R_i^b v_b (eq. 2)."""
    phi, th, psi = x[:, 3], x[:, 4], x[:, 5]
    u, v, w = x[:, 6], x[:, 7], x[:, 8]
    cf, sf, ct, st, cp, sp = np.cos(phi), np.sin(phi), np.cos(th), np.sin(th), np.cos(psi), np.sin(psi)
    vn = ct * cp * u + (cp * st * sf - cf * sp) * v + (cp * st * cf + sf * sp) * w
    ve = ct * sp * u + (sp * st * sf + cf * cp) * v + (sp * st * cf - sf * cp) * w
    return np.stack([np.hypot(vn, ve), np.arctan2(ve, vn)], axis=1)


__all__ = ["gps_error_step", "gps_position_sample", "sog_cog_sample", "true_sog_cog"]
