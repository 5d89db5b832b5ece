"""Rigid-body kinematics of the paper's section III.A (eqs. 2-4), ZYX Euler angles, NED.

The compiled functions work on scalars and return tuples so that the batched kernel
allocates nothing; the ``*_matrix`` wrappers return numpy arrays for users and tests.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True, inline="always", error_model="numpy")
def wrap_angle_rad(a: float) -> float:
    """An angle wrapped to (-pi, pi] (rad), the one wrapping of the package (kernels and sensors)."""
    return math.atan2(math.sin(a), math.cos(a))


@njit(cache=True, inline="always", error_model="numpy")
def rotation_from_trig(cf: float, sf: float, ct: float, st: float, cp: float, sp: float):
    """Eq. 2 from the cosines and sines of (phi, theta, psi); the kernel reuses them."""
    return ((ct * cp, cp * st * sf - cf * sp, cp * st * cf + sf * sp),
            (ct * sp, cf * cp + st * sf * sp, -sf * cp + st * cf * sp),
            (-st, ct * sf, ct * cf))


@njit(cache=True, inline="always", error_model="numpy")
def euler_rate_from_trig(cf: float, sf: float, ct: float, st: float):
    """Eq. 4 from the cosines and sines of (phi, theta)."""
    tt = st / ct
    return ((1.0, sf * tt, cf * tt),
            (0.0, cf, -sf),
            (0.0, sf / ct, cf / ct))


@njit(cache=True, inline="always", error_model="numpy")
def rotation_body_to_ned(phi: float, theta: float, psi: float):
    """R_i^b of eq. 2: maps a body-frame vector to the inertial (NED) frame.

    Rotation order from the inertial frame: yaw psi about z, pitch theta about y, roll phi
    about x (angles in rad). Returns the 3x3 matrix as a tuple of rows.
    """
    return rotation_from_trig(math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta),
                              math.cos(psi), math.sin(psi))


@njit(cache=True, inline="always", error_model="numpy")
def euler_rate_matrix(phi: float, theta: float):
    """L_ib of eq. 4: Euler-angle rates [phi, theta, psi]_dot = L_ib omega_b (eq. 3).

    Singular at theta = +/- pi/2 (det L_ib = 1 / cos theta); callers keep |theta| below
    ``KayakParams.max_pitch_rad`` and flag the vehicle otherwise.
    """
    return euler_rate_from_trig(math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta))


def rotation_matrix(phi: float, theta: float, psi: float) -> np.ndarray:
    """Eq. 2 as a numpy (3, 3) array (body -> NED)."""
    return np.array(rotation_body_to_ned(phi, theta, psi))


def euler_rate_matrix_array(phi: float, theta: float) -> np.ndarray:
    """Eq. 4 as a numpy (3, 3) array."""
    return np.array(euler_rate_matrix(phi, theta))
