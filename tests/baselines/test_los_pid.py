"""LOS-PID tracks every trajectory type in sea state 3 with bounded cross-track error.

10 envs per trajectory (test seeds, default random initial state: along +/-2 m, cross
+/-5 m, heading +/-30 deg), 120 s. ``rudder`` mode for every trajectory except ``hover``,
whose reference point (1 m/s) is slower than the hull at cruise thrust: it runs in
``rudder_thrust`` mode with the along-track speed controller. In ``rudder`` mode the hull
falls behind the time-parameterised reference in turns and waves, and the env's
cross-track error (measured from the reference point's tangent) grows with that lag on
curved paths. Measured RMS after 30 s on the v1 physics (mean / worst env; `python -m pytest
-s` prints them): line 0.283 / 0.430, circle 0.473 / 0.644, lawnmower 0.640 / 0.878,
figure8 0.667 / 0.890, random 0.398 / 0.537, hover 0.304 / 0.441 m. The rollouts are seeded
and deterministic, so the bounds are the measured values + 10 % (rounded up to 0.01 m): room
for floating-point differences between machines, not for a weaker controller or model.
"""

from __future__ import annotations

import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import asv_gym
from asv_gym import seeds
from baselines import LOSPIDController, rollout

# (mean over envs, worst env) bounds on the RMS cross-track error after 30 s, metres
BOUNDS = {"line": (0.32, 0.48), "circle": (0.53, 0.71), "lawnmower": (0.71, 0.97), "figure8": (0.74, 0.98),
          "random": (0.44, 0.60), "hover": (0.34, 0.49)}


def test_bounds_cover_every_trajectory():
    assert set(BOUNDS) == set(asv_gym.TRAJECTORY_NAMES)


@pytest.mark.parametrize("trajectory", list(BOUNDS))
def test_los_pid_tracks_in_sea_state_3(trajectory):
    mode = "rudder_thrust" if trajectory == "hover" else "rudder"
    n = 10
    env = asv_gym.ASVTrackingVectorEnv(num_envs=n, sea_state=3, trajectory=trajectory, action_mode=mode,
                                       autoreset_mode=AutoresetMode.DISABLED)
    res = rollout(env, LOSPIDController(env), seed=seeds.test_seed(0, n))
    assert not res["terminated"].any()
    assert res["time"][-1] == pytest.approx(120.0)
    late = res["cross_track_error"][res["time"] > 30.0]
    rms = np.sqrt((late**2).mean(axis=0))
    print(f"\n{trajectory}: RMS cross-track after 30 s, mean {rms.mean():.3f} m, worst {rms.max():.3f} m")
    mean_bound, worst_bound = BOUNDS[trajectory]
    assert rms.mean() < mean_bound, rms
    assert rms.max() < worst_bound, rms


def _los_pid_by_hand(ctl, row: dict, y0: float, z0: float) -> tuple[float, float, float]:
    """One step of the module docstring's law for one vehicle, in scalar math:
    (steering angle rad, y_int, heading integral)."""
    import math

    from scipy.spatial.transform import Rotation

    g, hull, dt = ctl.gains, ctl.hull, ctl.dt
    k, a, c = row["reference_curvature"], row["along_track_error"], row["cross_track_error"]
    theta = math.atan2(k * a, 1 - k * c)
    rho = math.hypot(k * a, 1 - k * c)
    e = (2 * c - k * (a * a + c * c)) / (1 + rho)
    vel = Rotation.from_euler("ZYX", [row["heading_error"], row["pitch"], row["roll"]]).as_matrix() @ [
        row["u"], row["v"], row["w"]]
    speed = math.cos(theta) * vel[0] + math.sin(theta) * vel[1]
    e_dot = -math.sin(theta) * vel[0] + math.cos(theta) * vel[1]
    D, s = g.lookahead_m, g.ilos_gain
    y_dot = D * e / (D**2 + (e + s * y0) ** 2)
    y1 = y0 + dt * y_dot
    ye = e + s * y1
    chi = -math.atan(ye / D)
    psi_t = math.remainder(row["heading_error"] - theta - chi, 2 * math.pi)
    chi_dot = -D * (e_dot + s * y_dot) / (D**2 + ye**2)
    r_d = k * speed / max(1 - k * e, 0.5) + chi_dot
    p = ctl.config.params
    m66 = float(p.mass_matrix_diag[5])
    kp, kd = m66 * g.wn_rad_s**2, m66 * (2 * g.zeta * g.wn_rad_s - 1 / p.yaw_time_constant_s)
    ki = kp * g.wn_rad_s / g.ti_factor
    F = row["thrust_fraction"] * p.max_thrust_n * max(0.0, 1 - row["u"] / p.zero_thrust_speed_m_s)
    n_avail = abs(p.thruster_x_m) * max(F, 1.0) * math.sin(p.max_steering_angle_rad)
    ff = float(hull.yaw_damping(np.array([row["u"]]), np.zeros(1), np.array([r_d]))[0])  # checked in test_common
    N = -kp * psi_t - kd * (row["r"] - r_d) - ki * z0 - ff
    saturated_growing = abs(N) >= n_avail and math.copysign(1, N) == -math.copysign(1, psi_t)
    z1 = z0 if saturated_growing else z0 + dt * psi_t
    z_max = g.integral_limit_frac * n_avail / ki
    z1 = min(max(z1, -z_max), z_max)
    lim = math.sin(p.max_steering_angle_rad)
    alpha = math.asin(min(max(N / (p.thruster_x_m * max(F, 1.0)), -lim), lim))
    return alpha, y1, z1


def test_one_step_is_the_documented_law():
    """ILOS + PID + allocation against a scalar transcription of the module docstring, on rows
    from small errors to a saturated turn (both anti-windup branches and the integral clamp)."""
    from baselines.los_pid import LOSPIDGains

    env = asv_gym.ASVTrackingVectorEnv(num_envs=1, sea_state=0, autoreset_mode=AutoresetMode.DISABLED)
    ctl = LOSPIDController(env, LOSPIDGains(preview_feedforward=False))
    rng = np.random.default_rng(3)
    rows = []
    for j in range(12):
        rows.append({"reference_curvature": [0.0, 0.04, -0.1][j % 3], "along_track_error": rng.normal(0, 2),
                     "cross_track_error": rng.normal(0, 3 if j < 8 else 30), "heading_error": rng.normal(0, 0.6),
                     "roll": rng.normal(0, 0.1), "pitch": rng.normal(0, 0.05), "u": rng.uniform(0.5, 2.0),
                     "v": rng.normal(0, 0.2), "w": rng.normal(0, 0.1), "r": rng.normal(0, 0.2),
                     "thrust_fraction": rng.uniform(0.2, 1.0), "reference_speed": 1.5})
    rows[-1]["thrust_fraction"] = 0.0  # no thrust: the 1 N floor of the allocation
    d = {k: np.array([r[k] for r in rows], dtype=float) for k in rows[0]}
    d["preview"] = np.zeros((len(rows), 0, 2))
    state = np.stack([rng.normal(0, 1, len(rows)), rng.normal(0, 0.5, len(rows))], axis=1)
    state[-2, 1] = 1e3  # beyond the clamp
    alpha, _, new = ctl._act(d, state.copy())
    branches = set()
    for j, row in enumerate(rows):
        a_ref, y_ref, z_ref = _los_pid_by_hand(ctl, row, state[j, 0], state[j, 1])
        assert alpha[j] == pytest.approx(a_ref, rel=1e-9, abs=1e-12), j
        assert new[j, 0] == pytest.approx(y_ref, rel=1e-12, abs=1e-15), j
        assert new[j, 1] == pytest.approx(z_ref, rel=1e-9, abs=1e-15), j
        branches.add("held" if new[j, 1] == state[j, 1] else "clamped" if abs(z_ref) < abs(state[j, 1]) - 1 else "ran")
    assert branches == {"held", "clamped", "ran"}, branches
    # the documented defaults (module docstring: Delta 8 m, sigma 0.5, w_n 1 rad/s, zeta 1, T_i = 10 / w_n,
    # 30 % integral limit, preview feed-forward on, along-track PD (s + 0.3)^2)
    assert LOSPIDGains() == LOSPIDGains(8.0, 0.5, 1.0, 1.0, 10.0, 0.3, True, 0.09, 0.6)
    assert LOSPIDController(env).gains.preview_feedforward is True
    # the documented gains: K_p = M66 w_n^2, K_d = M66 (2 zeta w_n - 1 / T_yaw), K_i = K_p w_n / 10
    m66, t = ctl.hull.m66, env.config.params.yaw_time_constant_s
    assert (ctl.kp, ctl.kd, ctl.ki) == pytest.approx((m66, m66 * (2.0 - 1.0 / t), m66 / 10.0), rel=1e-12)
