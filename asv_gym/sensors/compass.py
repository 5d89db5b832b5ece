"""Magnetic compass (Honeywell HMC5883L class, ``config.py``) without tilt compensation.

Level-mounted magnetometer, declination 0 (the reference is true north). The Earth field in NED
is ``m_n = B [cos I, 0, sin I]`` (I > 0: field dipping down). The magnetometer measures
``m_b = R^T m_n`` (R = R_i^b of eq. 2, ZYX), and a compass without tilt compensation takes the
heading as if the body were level::

    psi_m = atan2(-m_b,y, m_b,x) + noise

Written out at pitch 0: m_b = B [cos I cos psi, -cos I sin psi cos phi + sin I sin phi, ...], so

    psi_m = atan2(cos I sin psi cos phi - sin I sin phi, cos I cos psi)

and the tilt error e = psi_m - psi is, at heading north (psi = 0),

    e = -atan(tan I sin phi)                                       (*)

(roll to starboard, phi > 0, reads a heading to port of the truth in the northern hemisphere),
vanishing at psi = +/- 90 deg to first order in phi. (*) is the "atan(tan(I) sin(phi))" figure of
docs/sources.md section 2 (9.5 deg at 10 deg roll, I = 44 deg); the model implements the full vector
expression above, pitch included, not (*) alone.
"""

from __future__ import annotations

import math

from numba import njit

from ..physics.kinematics import rotation_body_to_ned, wrap_angle_rad
from ..physics.rng import normal_pair
from .layout import Q_CI, Q_SC, Q_SI


@njit(cache=True, inline="always", error_model="numpy")
def compass_heading_uncompensated(phi: float, theta: float, psi: float, cos_i: float, sin_i: float) -> float:
    """Heading (rad) of a level-assumed magnetometer on a body at Euler angles (phi, theta, psi).

    m_b = R_i^b(phi, theta, psi)^T [cos I, 0, sin I] (eq. 2), psi_m = atan2(-m_b,y, m_b,x); see the
    module docstring for the derivation and its north-heading limit -atan(tan I sin phi).
    """
    R = rotation_body_to_ned(phi, theta, psi)
    mbx = R[0][0] * cos_i + R[2][0] * sin_i
    mby = R[0][1] * cos_i + R[2][1] * sin_i
    return math.atan2(-mby, mbx)


@njit(cache=True, inline="always", error_model="numpy")
def compass_sample(truth, rng, i, Q) -> float:
    """psi_m + white noise, wrapped to (-pi, pi], of the delayed 12-state ``truth`` (one normal drawn)."""
    c1, _ = normal_pair(rng, i)
    heading = compass_heading_uncompensated(truth[3], truth[4], truth[5], Q[Q_CI], Q[Q_SI])
    return wrap_angle_rad(heading + Q[Q_SC] * c1)


__all__ = ["compass_heading_uncompensated", "compass_sample"]
