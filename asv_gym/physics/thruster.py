"""The vectored thruster: thrust law, steering servo, thrust lag and actuator faults.

A Torqeedo Ultralight 403 class electric outboard on a steering servo (the paper, "Trajectory
Controller for Autonomous Surface Vehicle Under Sea Waves", section II; docs/sources.md sec. 2).
Each function is one block of the actuator chain, in the order the simulator applies them per
physics sub-step of h s::

    command -> faults (offset, deadband) -> servo slew -> steering angle alpha
    command -> thrust lag -> fraction f -> thrust law T(f, u) -> thrust loss -> eqs. 8-9 loads

All are ``njit`` functions on floats, callable from the compiled kernels and from Python;
``propeller_thrust_n`` also takes numpy arrays (the baselines' batched hull model).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True, inline="always", error_model="numpy")
def propeller_thrust_n(thrust_fraction, advance_speed_m_s, max_thrust_n, zero_thrust_speed_m_s):
    """Delivered thrust T = f T_0 (1 - u / u_0) (N), never negative (docs/sources.md sec. 2).

    f the thrust fraction of static thrust T_0 (``KayakParams.max_thrust_n``), u the propeller's
    advance speed (the simulator passes the surge speed through the water) and u_0 the speed at
    which thrust vanishes (``KayakParams.zero_thrust_speed_m_s``): the straight line through the
    datasheet's 150 N static and ~80 N at the 2.19 m/s top speed. Scalars or arrays.
    """
    return thrust_fraction * max_thrust_n * np.maximum(0.0, 1.0 - advance_speed_m_s / zero_thrust_speed_m_s)


@njit(cache=True, inline="always", error_model="numpy")
def thrust_force_and_moment(thrust_n: float, alpha_rad: float, x_p_m: float):
    """The paper's eqs. 8-9: vectored thrust F at steering angle alpha.

    F_thrust = [F cos a, F sin a, 0] (N, body); M_thrust = [x_p, 0, 0] x F_thrust =
    [0, 0, x_p F sin a] (N m). With the thruster aft (x_p < 0) a positive angle gives a
    negative (port) yaw moment. Returns (X, Y, N).
    """
    fy = thrust_n * math.sin(alpha_rad)
    return thrust_n * math.cos(alpha_rad), fy, x_p_m * fy


@njit(cache=True, inline="always", error_model="numpy")
def servo_target_rad(command_rad: float, alpha_rad: float, max_angle_rad: float, offset_rad: float,
                     deadband_rad: float) -> float:
    """The angle the servo drives to: the command plus the fault's offset, within +/- the angle
    limit; a change inside the servo's deadband leaves it where it is (``alpha_rad``).

    Offset and deadband are the episode's actuator faults (zero by default); the angle limit is
    ``KayakParams.max_steering_angle_rad`` (docs/sources.md sec. 2, +/-30..45 deg).
    """
    target = min(max_angle_rad, max(-max_angle_rad, command_rad + offset_rad))
    if abs(target - alpha_rad) <= deadband_rad:
        return alpha_rad
    return target


@njit(cache=True, inline="always", error_model="numpy")
def servo_slew_rad(alpha_rad: float, target_rad: float, max_step_rad: float) -> float:
    """One step of the rate-limited servo: alpha moves toward the target by at most
    max_step = rate limit x h (``KayakParams.max_steering_rate_rad_s``, a hobby servo's slow end,
    docs/sources.md sec. 2)."""
    return alpha_rad + min(max_step_rad, max(-max_step_rad, target_rad - alpha_rad))


@njit(cache=True, inline="always", error_model="numpy")
def thrust_lag_gain(h_s: float, time_constant_s: float) -> float:
    """a = 1 - exp(-h / T_thr): the exact step of the first-order motor/propeller lag
    f' = (f_cmd - f) / T_thr over h s with the command held (``thrust_time_constant_s``)."""
    return 1.0 - math.exp(-h_s / time_constant_s)


@njit(cache=True, inline="always", error_model="numpy")
def thrust_lag_step(fraction: float, command: float, gain: float) -> float:
    """f <- f + a (f_cmd - f), a from ``thrust_lag_gain``: the lag stepped exactly."""
    return fraction + gain * (command - fraction)


@njit(cache=True, inline="always", error_model="numpy")
def thrust_lag_rate(fraction: float, command: float, time_constant_s: float) -> float:
    """f' = (f_cmd - f) / T_thr: the lag as a differential equation (prediction models)."""
    return (command - fraction) / time_constant_s


@njit(cache=True, inline="always", error_model="numpy")
def thrust_after_loss_n(thrust_n: float, thrust_loss: float) -> float:
    """The fault's thrust loss: a fraction ``thrust_loss`` in [0, 1) of the delivered thrust is lost
    (a fouled or damaged propeller)."""
    return (1.0 - thrust_loss) * thrust_n


__all__ = ["propeller_thrust_n", "thrust_force_and_moment", "servo_target_rad", "servo_slew_rad", "thrust_lag_gain",
           "thrust_lag_step", "thrust_lag_rate", "thrust_after_loss_n"]
