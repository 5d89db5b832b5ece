"""``baselines.common``: the designer's hull model against the simulator's own equations, the
reference-frame kinematics against scipy's rotation, and the policy plumbing."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from asv_gym.physics import dynamics, thruster
from asv_gym.physics.params import P_M11, P_M66, P_TMAX, P_U0, KayakParams, pack_params
from baselines.common import HullModel, ground_velocity, preview_curvature, reference_frame_velocity

PARAMS = KayakParams()
HULL = HullModel(PARAMS)
P = pack_params(PARAMS)


def _plant_derivative(u: float, v: float, r: float) -> np.ndarray:
    """The simulator's 6-DOF right-hand side at (u, v, r), upright, calm still water, no load."""
    x = np.zeros(12)
    x[6], x[7], x[11] = u, v, r
    out = np.zeros(12)
    dynamics.state_derivative(x, np.zeros(6), np.zeros(4), P, out)
    return out


@pytest.mark.parametrize("u,v,r", [(1.5, 0.2, 0.1), (0.8, -0.3, -0.4), (2.0, 0.0, 0.0), (0.0, 0.5, 0.6)])
def test_hull_model_yaw_and_surge_loads_are_the_simulators(u, v, r):
    """HullModel re-derives the yaw moment (damping, cross-flow, Munk) and the surge drag from the
    public parameters; the simulator's state derivative times the total mass is the same load."""
    d = _plant_derivative(u, v, r)
    yaw = HULL.yaw_damping(np.array([u]), np.array([v]), np.array([r]))[0]
    assert yaw == pytest.approx(d[11] * P[P_M66], rel=1e-9, abs=1e-9)
    if v == 0.0 and r == 0.0:  # pure surge: the only surge load is the drag
        assert HULL.surge_drag(np.array([u]))[0] == pytest.approx(-d[6] * P[P_M11], rel=1e-12)


def test_thrust_model_and_its_inverse():
    f, u = np.array([0.0, 0.4, 1.0, 0.7]), np.array([0.5, 1.2, 2.0, 3.5])
    # the simulator's law, called per vehicle with its packed parameters: the same numbers
    expected = [thruster.propeller_thrust_n(fi, ui, P[P_TMAX], P[P_U0]) for fi, ui in zip(f, u, strict=True)]
    np.testing.assert_array_equal(HULL.thrust_n(f, u), expected)
    assert HULL.thrust_n(np.array([1.0]), np.array([0.0]))[0] == pytest.approx(150.0)  # static thrust (datasheet)
    back = HULL.thrust_fraction_for(HULL.thrust_n(f[:3], u[:3]), u[:3])
    np.testing.assert_allclose(back, f[:3], rtol=1e-12)
    # above 0.95 u0 the available thrust is floored at 5 % of static: no division by ~0
    u0 = PARAMS.zero_thrust_speed_m_s
    assert HULL.thrust_fraction_for(np.array([3.75]), np.array([u0]))[0] == pytest.approx(3.75 / (0.05 * 150.0))
    np.testing.assert_array_equal(HULL.thrust_fraction_for(np.array([-5.0, 1e4]), np.array([1.0, 1.0])), [0.0, 1.0])


def test_steering_for_a_moment_inverts_eq_9_and_saturates():
    thrust = np.array([80.0, 80.0, 0.0])
    alpha = np.array([0.3, -0.2, 0.0])
    moment = np.array([thruster.thrust_force_and_moment(t, a, PARAMS.thruster_x_m)[2]
                       for t, a in zip(thrust, alpha, strict=True)])
    np.testing.assert_allclose(HULL.steering_for_moment(moment[:2], thrust[:2]), alpha[:2], rtol=1e-12)
    # beyond the servo's reach: the largest angle, sign kept; zero thrust divides by the 1 N floor
    big = HULL.steering_for_moment(np.array([1e4, -1e4]), np.array([50.0, 50.0]))
    np.testing.assert_allclose(big, [-PARAMS.max_steering_angle_rad, PARAMS.max_steering_angle_rad], rtol=1e-12)
    s = HULL.steering_for_moment(np.array([0.1]), np.array([0.0]))[0]
    assert s == pytest.approx(math.asin(0.1 / PARAMS.thruster_x_m))


def _decoded(**kw) -> dict[str, np.ndarray]:
    d = {"roll": 0.0, "pitch": 0.0, "heading_error": 0.0, "u": 0.0, "v": 0.0, "w": 0.0,
         "reference_speed": 0.0, "reference_curvature": 0.0, "along_track_error": 0.0, "cross_track_error": 0.0}
    d.update(kw)
    return {k: np.atleast_1d(np.asarray(v, dtype=float)) for k, v in d.items()}


def test_ground_velocity_is_eq_2_in_the_reference_frame():
    """R(phi, theta, psi_e) v_b, independently from scipy's intrinsic z-y'-x'' rotation."""
    phi, theta, psi = 0.3, -0.2, 1.1
    nu = np.array([1.4, -0.3, 0.25])
    d = _decoded(roll=phi, pitch=theta, heading_error=psi, u=nu[0], v=nu[1], w=nu[2])
    vx, vy = ground_velocity(d)
    ref = Rotation.from_euler("ZYX", [psi, theta, phi]).as_matrix() @ nu
    np.testing.assert_allclose([vx[0], vy[0]], ref[:2], rtol=1e-12)


def test_reference_frame_rates_include_the_turning_frame():
    # heading error 0: ground velocity (u, v). Reference at 1.5 m/s on a 1/20 m^-1 circle (frame
    # turning at 0.075 rad/s). Along rate = u - U + w_ref c, cross rate = v - w_ref a.
    d = _decoded(u=1.6, v=0.1, reference_speed=1.5, reference_curvature=0.05, along_track_error=2.0,
                 cross_track_error=-1.0)
    along, cross = reference_frame_velocity(d)
    assert along[0] == pytest.approx(1.6 - 1.5 + 0.075 * -1.0)
    assert cross[0] == pytest.approx(0.1 - 0.075 * 2.0)


def test_preview_curvature_is_the_circle_through_three_points():
    """Points on a circle of radius 10 m turning to starboard (hull frame x forward, y starboard):
    curvature +0.1; mirrored to port: -0.1; collinear: 0; fewer than two preview points: fallback."""
    R = 10.0
    phi = np.array([0.3, 0.6])
    pv = np.stack([R * np.sin(phi), R * (1.0 - np.cos(phi))], axis=-1)[None]  # reference point at the hull
    d = _decoded()
    d["preview"] = pv
    assert preview_curvature(d, np.array([9.9]))[0] == pytest.approx(0.1, rel=1e-12)
    d["preview"] = pv * np.array([1.0, -1.0])
    assert preview_curvature(d, np.array([9.9]))[0] == pytest.approx(-0.1, rel=1e-12)
    d["preview"] = np.array([[[1.0, 0.0], [2.0, 0.0]]])
    assert preview_curvature(d, np.array([9.9]))[0] == 0.0
    d["preview"] = np.array([[[1.0, 0.0], [1.0, 0.0]]])  # coincident: degenerate, the fallback
    assert preview_curvature(d, np.array([9.9]))[0] == 9.9
    d["preview"] = pv[:, :1]
    np.testing.assert_array_equal(preview_curvature(d, np.array([0.25])), [0.25])
    # the reference point itself enters through the errors and heading error: hull 2 m behind it,
    # rotated by 0.4 rad, the same three ground points give the same circle
    he = 0.4
    pts = np.concatenate([[[0.0, 0.0]], pv[0]]) - np.array([-2.0, 0.0])  # hull at along = -2 from the reference
    rot = np.array([[math.cos(he), math.sin(he)], [-math.sin(he), math.cos(he)]])
    d = _decoded(heading_error=he, along_track_error=-2.0)
    d["preview"] = (pts[1:] @ rot.T)[None]
    assert preview_curvature(d, np.array([9.9]))[0] == pytest.approx(0.1, rel=1e-9)


def test_rollout_records_any_keys_on_the_control_clock():
    import asv_gym
    from baselines import make
    from baselines.common import rollout

    env = asv_gym.ASVTrackingVectorEnv(num_envs=2, sea_state=0, episode_s=1.0)
    out = rollout(env, make("los_pid", env), seed=0, keys=("speed",))
    assert set(out) == {"speed", "position", "reference_position", "time", "terminated", "done_step"}
    np.testing.assert_allclose(out["time"], np.arange(1, 11) * 0.1)
    assert out["speed"].shape == (10, 2) and out["position"].shape == (10, 2, 3)
    np.testing.assert_array_equal(out["done_step"], [9, 9])
    assert not out["terminated"].any()
