"""``physics.thruster``: the thrust law against the datasheet's two points, its fall-off and floor,
eqs. 8-9's loads, the servo (angle limit, slew, faults) and the exact thrust lag; and that the
simulator, ``KayakParams``, the baselines' hull model and the MPC model all use this one law."""

from __future__ import annotations

import math

import numpy as np
import pytest

from asv_gym.physics import BatchSimulator, KayakParams, sample_sea
from asv_gym.physics.params import P_TMAX, P_U0, pack_params
from asv_gym.physics.thruster import (
    propeller_thrust_n,
    servo_slew_rad,
    servo_target_rad,
    thrust_after_loss_n,
    thrust_force_and_moment,
    thrust_lag_gain,
    thrust_lag_rate,
    thrust_lag_step,
)

PARAMS = KayakParams()
T0, U0 = PARAMS.max_thrust_n, PARAMS.zero_thrust_speed_m_s
GRID_F = np.linspace(0.0, 1.0, 11)
GRID_U = np.linspace(-0.5, 6.0, 27)  # astern, through u0 = 4.69 m/s, beyond it


def test_thrust_law_gives_the_datasheet_static_thrust_and_top_speed_point():
    """150 N at rest and ~80 N at the 2.19 m/s top speed (docs/sources.md sec. 2)."""
    assert propeller_thrust_n(1.0, 0.0, T0, U0) == 150.0
    assert propeller_thrust_n(1.0, 2.19, T0, U0) == pytest.approx(80.0, rel=0.03)
    assert propeller_thrust_n(0.4, 0.0, T0, U0) == pytest.approx(60.0, rel=1e-15)  # linear in the fraction


def test_thrust_falls_off_linearly_with_advance_speed_and_never_goes_negative():
    u = np.array([0.0, 1.0, 2.0, 3.0])
    t = propeller_thrust_n(1.0, u, T0, U0)
    np.testing.assert_allclose(np.diff(t), -T0 / U0, rtol=1e-12)  # slope -T0 / u0
    assert propeller_thrust_n(1.0, U0, T0, U0) == 0.0
    assert propeller_thrust_n(1.0, 1.5 * U0, T0, U0) == 0.0  # faster than u0: no drag from the propeller
    assert propeller_thrust_n(1.0, -1.0, T0, U0) == pytest.approx(T0 * (1.0 + 1.0 / U0), rel=1e-15)


def test_one_law_for_simulator_params_baselines_and_mpc():
    """Every user of the thrust law gives the same numbers, bit for bit, over a grid."""
    from baselines.common import HullModel
    from baselines.mpc_model import M_TMAX, M_U0, pack_model

    P, c, hull = pack_params(PARAMS), pack_model(PARAMS), HullModel(PARAMS)
    f, u = np.meshgrid(GRID_F, GRID_U)
    law = propeller_thrust_n(f, u, T0, U0)
    np.testing.assert_array_equal(hull.thrust_n(f, u), law)
    np.testing.assert_array_equal(propeller_thrust_n(f, u, P[P_TMAX], P[P_U0]), law)
    np.testing.assert_array_equal(propeller_thrust_n(f, u, c[M_TMAX], c[M_U0]), law)
    np.testing.assert_array_equal([[PARAMS.thrust_n(a, b) for a, b in zip(fr, ur, strict=True)]
                                   for fr, ur in zip(f, u, strict=True)], law)


def test_simulator_surge_acceleration_from_rest_is_the_laws_thrust():
    """A hull at rest in calm water with the thrust lag settled: its surge acceleration over the
    first sub-step is T(f, 0) / M11 (no drag yet), so the simulator uses this law."""
    sim = BatchSimulator(1, PARAMS, physics_dt=0.001, control_dt=0.001)
    sim.reset_vehicle(0, sample_sea(0, np.random.default_rng(0)), thrust_fraction=0.6)
    sim.step()
    m11 = PARAMS.mass_matrix_diag[0]
    assert sim.state[0, 6] / 0.001 == pytest.approx(propeller_thrust_n(0.6, 0.0, T0, U0) / m11, rel=1e-3)


def test_thrust_is_eqs_8_and_9():
    """F_thrust = [F cos a, F sin a, 0], M_thrust = [x_p, 0, 0] x F_thrust; with the thruster
    aft (x_p < 0) a positive angle gives a negative (port) yaw moment."""
    xp = PARAMS.thruster_x_m
    assert xp < 0
    for a in np.linspace(-PARAMS.max_steering_angle_rad, PARAMS.max_steering_angle_rad, 15):
        F = 123.0
        X, Y, N = thrust_force_and_moment(F, a, xp)
        f = np.array([F * math.cos(a), F * math.sin(a), 0.0])
        m = np.cross([xp, 0.0, 0.0], f)
        np.testing.assert_allclose([X, Y, 0.0], f, atol=1e-12)
        np.testing.assert_allclose([0.0, 0.0, N], m, atol=1e-12)
        if a > 0:
            assert N < 0
        elif a < 0:
            assert N > 0


def test_servo_target_clips_adds_the_offset_and_holds_inside_the_deadband():
    amax = 0.6
    assert servo_target_rad(1.0, 0.0, amax, 0.0, 0.0) == amax
    assert servo_target_rad(-1.0, 0.0, amax, 0.0, 0.0) == -amax
    assert servo_target_rad(0.2, 0.0, amax, 0.05, 0.0) == pytest.approx(0.25, rel=1e-15)  # offset
    assert servo_target_rad(0.58, 0.0, amax, 0.05, 0.0) == amax  # offset then the limit
    assert servo_target_rad(0.21, 0.2, amax, 0.0, 0.02) == 0.2  # inside the deadband: not moved
    assert servo_target_rad(0.23, 0.2, amax, 0.0, 0.02) == 0.23  # outside it: moved


def test_servo_slews_at_most_the_rate_limit_per_step():
    assert servo_slew_rad(0.0, 1.0, 0.1) == 0.1
    assert servo_slew_rad(0.0, -1.0, 0.1) == -0.1
    assert servo_slew_rad(0.0, 0.05, 0.1) == 0.05  # reaches a near target exactly


def test_thrust_lag_step_is_the_exact_solution_of_its_ode():
    """n steps of h from f = 0 under a held command: f = f_cmd (1 - exp(-n h / T))."""
    tc, h = PARAMS.thrust_time_constant_s, 0.05
    g = thrust_lag_gain(h, tc)
    f = 0.0
    for _ in range(20):
        f = thrust_lag_step(f, 0.8, g)
    assert f == pytest.approx(0.8 * (1.0 - math.exp(-20 * h / tc)), rel=1e-12)
    assert thrust_lag_rate(0.2, 0.8, tc) == pytest.approx(0.6 / tc, rel=1e-15)


def test_thrust_loss_removes_its_fraction():
    assert thrust_after_loss_n(100.0, 0.3) == pytest.approx(70.0, rel=1e-15)
    assert thrust_after_loss_n(100.0, 0.0) == 100.0
