"""Eq. 13's Lyapunov function decreases along closed-loop heading regulation in calm water.

V = 1/2 (zeta^T K zeta + omega^T J omega), zeta = [roll, pitch, heading_error], J the
rigid-body inertia diagonal (``KayakParams.inertia_kg_m2``), K the controller's gain, V
evaluated on the observations. Setting: attitude controller alone (``position=False``),
sea state 0, heading errors of -40..40 deg, on the line. Note the paper's V-dot argument
assumes J is the true inertia; the hull has added mass (M66 = 1.8 Izz), so V decreases
only because the designed heading response is overdamped. The last test shows that the
check can fail: an underdamped heading loop (b_psi = 5 N m s/rad) makes V rise at times.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import asv_gym
from baselines import LyapunovController

HEADINGS = np.radians([-40.0, -25.0, -15.0, -8.0, -3.0, 3.0, 8.0, 15.0, 25.0, 40.0])


def _lyapunov_trace(gains=None, seconds: float = 40.0) -> np.ndarray:
    n = len(HEADINGS)
    env = asv_gym.ASVTrackingVectorEnv(num_envs=n, sea_state=0, episode_s=seconds,
                                       autoreset_mode=AutoresetMode.DISABLED)
    pol = LyapunovController(env, gains=gains, position=False)
    obs, _ = env.reset(seed=0)
    for i, h in enumerate(HEADINGS):
        mask = np.arange(n) == i
        init = {"along_track_m": 0.0, "cross_track_m": 0.0, "heading_error_rad": float(h)}
        obs, _ = env.reset(options={"reset_mask": mask, "initial_state": init})
    values = [pol.lyapunov_function(obs)]
    for _ in range(env.config.episode_steps):
        act, _ = pol.predict(obs)
        obs, _, term, trunc, _ = env.step(act)
        assert not term.any()
        values.append(pol.lyapunov_function(obs))
        if trunc.all():
            break
    return np.array(values)  # (T + 1, n)


def test_lyapunov_function_decreases_in_calm_water():
    v = _lyapunov_trace()
    v0 = v[0]
    assert np.all(v0 > 0)
    dv = np.diff(v, axis=0)
    after = dv[10:]  # from 1 s on (the first step includes the servo slewing from 0)
    # no step increases V beyond float32-observation noise
    assert np.all(after <= 1e-6 * v0), (after / v0).max()
    # window means (5 s) strictly decreasing, and V essentially gone by the end
    w = v[1:401].reshape(8, 50, -1).mean(axis=1)
    assert np.all(np.diff(w, axis=0) < 0)
    assert np.all(v[-1] < 1e-4 * v0)


def test_check_detects_an_underdamped_loop():
    ctrl = LyapunovController(asv_gym.ASVTrackingVectorEnv(num_envs=1, sea_state=0))
    weak = replace(ctrl.gains, b=(1.0, 1.0, 5.0), m_max=0.0, bodydrag_compensation=False)
    v = _lyapunov_trace(weak, seconds=30.0)
    dv = np.diff(v, axis=0)[10:]
    assert (dv > 1e-6 * v[0]).any(axis=0).all()  # V rises somewhere for every heading


def test_design_gives_the_documented_gains_and_a_triple_pole():
    """LyapunovGains.design: b_psi = 3 M66 w, k_psi + |x_p| m A_d U = 3 M66 w^2 (30 % k_psi) and
    |x_p| m A_p U = M66 w^3 (w = 0.8 rad/s), so the linearised loop M66 s^3 + b s^2 + (k + |x_p| m
    A_d U) s + |x_p| m A_p U has a triple root at -w (checked with numpy's roots); the values are
    the ones the docstring and README quote (to their printed precision)."""
    from asv_gym.physics import KayakParams
    from baselines.lyapunov import LyapunovGains

    p = KayakParams()
    u = p.steady_speed_m_s(0.5)
    g = LyapunovGains.design(p, u)
    m66, lever, m = p.mass_matrix_diag[5], abs(p.thruster_x_m), p.mass_kg
    roots = np.roots([m66, g.b[2], g.k[2] + lever * m * g.a_d * u, lever * m * g.a_p * u])
    assert np.allclose(roots, -0.8, atol=2e-3)  # a triple root is ill-conditioned: ~1e-3 spread
    assert g.k[2] == pytest.approx(0.3 * 3 * m66 * 0.64, rel=1e-12)
    assert (g.k[2], g.b[2], g.a_p, g.a_d) == pytest.approx((35.8, 149.0, 0.191, 0.502), abs=5e-3, rel=2e-3)
    d = LyapunovGains()
    assert (d.k[2], d.b[2], d.a_p, d.a_d) == pytest.approx((g.k[2], g.b[2], g.a_p, g.a_d), rel=3e-3)


def test_coriolis_compensation_cancels_the_yaw_row_of_omega_x_M_omega():
    """The hull's yaw equation M66 r_dot + (omega x M omega)_z = N has (omega x M omega)_z =
    p M55 q - q M44 p = (M55 - M44) p q (Euler's rotation equations for a diagonal M; rigid body and
    added mass together). The controller adds it to its moment. By hand, with the default
    M44 = 5.27967, M55 = 193.36760 kg m^2 (KayakParams.mass_matrix_diag) and p = 0.2,
    q = -0.1 rad/s: (193.36760 - 5.27967) * 0.2 * (-0.1) = -3.761759 N m."""
    from asv_gym.physics import KayakParams

    env = asv_gym.ASVTrackingVectorEnv(num_envs=1, sea_state=0)
    m44, m55 = KayakParams().mass_matrix_diag[[3, 4]]
    assert (m44, m55) == pytest.approx((5.27967, 193.36760), abs=1e-5)  # the inputs of the hand value
    zero = np.zeros(2)
    d = {k: zero.copy() for k in ("roll", "pitch", "heading_error", "u", "v", "r")}
    d["p"], d["q"] = np.array([0.2, -0.3]), np.array([-0.1, -0.4])
    on = LyapunovController(env, position=False)
    off = LyapunovController(env, gains=replace(on.gains, coriolis_compensation=False), position=False)
    np.testing.assert_allclose(off.attitude_moment(d), 0.0, atol=1e-12)  # nothing else acts at rest
    np.testing.assert_allclose(on.attitude_moment(d), [-3.761759, 188.08793 * 0.12], rtol=1e-6)


def test_attitude_moment_is_the_yaw_row_of_eq_12_with_eq_4s_matrix():
    """-(L_ib^T K zeta)_yaw - b_r r - M sat(r / eps), compensations off; L_ib is eq. 4's matrix
    from ``asv_gym.physics.kinematics`` (the simulator's), so the test is independent of the
    controller's inlined column."""
    import dataclasses

    from asv_gym.physics.kinematics import euler_rate_from_trig
    from baselines.common import decode
    from baselines.lyapunov import LyapunovController

    env = asv_gym.ASVTrackingVectorEnv(num_envs=4, sea_state=0)
    ctl = LyapunovController(env)
    g = dataclasses.replace(ctl.gains, bodydrag_compensation=False, coriolis_compensation=False)
    ctl.gains = g
    obs, _ = env.reset(seed=1)
    d, _ = decode(obs)
    rng = np.random.default_rng(2)
    d = {**d, "roll": rng.normal(0, 0.3, 4), "pitch": rng.normal(0, 0.2, 4), "heading_error": rng.normal(0, 1, 4),
         "r": np.array([0.01, -0.3, 0.5, 0.0])}
    m = ctl.attitude_moment(d)
    for i in range(4):
        phi, theta, psi, r = d["roll"][i], d["pitch"][i], d["heading_error"][i], d["r"][i]
        L = np.array(euler_rate_from_trig(np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta)))
        lkz = (L.T @ (np.array(g.k) * np.array([phi, theta, psi])))[2]
        expected = -(lkz + g.b[2] * r + g.m_max * np.clip(r / g.eps_r, -1, 1))
        assert m[i] == pytest.approx(expected, rel=1e-12, abs=1e-12), i
