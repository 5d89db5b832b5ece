"""The seakeeping frame: the hull's mean position, where the waves' phase is taken in v2
(``KayakParams.wave_phase_position = "mean"``; columns ``MEAN`` of ``columns.py``).

Linear seakeeping refers the first-order wave loads to an equilibrium frame that moves with the
hull's average velocity (Fossen 2021 sec. 5.1; Faltinsen 1990 ch. 3): the BEM's excitation and RAO
are at that mean position. Taking the phase at the hull's instantaneous position adds its own
wave-frequency excursion to the phase, a second-order product (a mean yaw moment in oblique
seas) kept without the rest of its order.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .columns import M_VX, M_VY, M_X, M_Y
from .kinematics import rotation_body_to_ned


@njit(cache=True, inline="always", error_model="numpy")
def mean_position_gain(h: float, tc: float) -> float:
    """g = 1 - exp(-h / tc): the exact first-order step's gain over h s with time constant ``tc`` (s)."""
    return 1.0 - math.exp(-h / tc)


@njit(cache=True, inline="always", error_model="numpy")
def mean_position_advance(mean, x0: float, y0: float, x1: float, y1: float, h: float, g: float) -> None:
    """``mean_position_step`` with its gain g = ``mean_position_gain(h, tc)`` computed once by the caller
    (the kernel: once per control step, the same bits)."""
    mean[M_VX] += g * ((x1 - x0) / h - mean[M_VX])
    mean[M_VY] += g * ((y1 - y0) / h - mean[M_VY])
    mean[M_X] += h * mean[M_VX]
    mean[M_Y] += h * mean[M_VY]
    mean[M_X] += g * (x1 - mean[M_X])
    mean[M_Y] += g * (y1 - mean[M_Y])


@njit(cache=True, inline="always", error_model="numpy")
def mean_position_step(mean, x0: float, y0: float, x1: float, y1: float, h: float, tc: float) -> None:
    """Advance the hull's mean position by one sub-step of h s, the hull having moved (x0, y0) -> (x1, y1).

    The seakeeping frame moves with the hull's average velocity (Fossen 2021 sec. 5.1): its velocity
    is the hull's NED velocity low-passed with time constant ``tc`` (exact first-order step), then a
    pull-back of (x - x_mean) with the same time constant keeps it on the hull over a manoeuvre; the wave-frequency
    excursion at w is left attenuated by about 1 / (w tc)."""
    mean_position_advance(mean, x0, y0, x1, y1, h, mean_position_gain(h, tc))


def start_mean_position(state: np.ndarray, mean: np.ndarray) -> None:
    """The mean position at the hull (``state`` (12,)), moving with its horizontal NED velocity (the
    wave orbital part included: the low-pass takes it out within a few time constants)."""
    R = np.array(rotation_body_to_ned(float(state[3]), float(state[4]), float(state[5])))
    v = R @ state[6:9]
    mean[:] = (state[0], state[1], v[0], v[1])


__all__ = ["mean_position_gain", "mean_position_advance", "mean_position_step", "start_mean_position"]
