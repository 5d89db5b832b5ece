"""Kinematics of the paper's section III.A: R_i^b (eq. 2), L_ib (eqs. 3-4), ZYX Euler
angles in NED, and the kinematic half of ``dynamics.state_derivative`` (eq. 7)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import expm
from scipy.spatial.transform import Rotation

from asv_gym.physics import euler_rate_matrix_array, rotation_matrix
from asv_gym.physics.dynamics import rk4_step, state_derivative
from asv_gym.physics.params import P_A11, P_A22, P_M11, P_M22, P_M33, P_MRB, pack_params

S, C, T = math.sin, math.cos, math.tan

STILL_WATER = np.zeros(4)  # water velocity (NED) and Froude-Krylov roll moment: none


def eq2(phi: float, theta: float, psi: float) -> np.ndarray:
    """The paper's eq. 2, typed in from the paper (body -> inertial)."""
    cf, sf, ct, st, cp, sp = C(phi), S(phi), C(theta), S(theta), C(psi), S(psi)
    return np.array([
        [ct * cp, cp * st * sf - cf * sp, cp * st * cf + sf * sp],
        [ct * sp, cf * cp + st * sf * sp, -sf * cp + st * cf * sp],
        [-st, ct * sf, ct * cf],
    ])


def eq4(phi: float, theta: float) -> np.ndarray:
    """The paper's eq. 4, typed in from the paper."""
    return np.array([
        [1.0, S(phi) * T(theta), C(phi) * T(theta)],
        [0.0, C(phi), -S(phi)],
        [0.0, S(phi) / C(theta), C(phi) / C(theta)],
    ])


def skew(w: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def _angles() -> list[tuple[float, float, float]]:
    rng = np.random.default_rng(20240601)
    special = [(0.0, 0.0, 0.0), (0.0, 0.0, math.pi / 2), (0.0, 0.0, -math.pi), (0.3, 0.0, 0.0),
               (0.0, 0.3, 0.0), (1.1, -1.1, 2.9), (-0.7, 1.4, -2.2)]
    rand = [(float(rng.uniform(-1.5, 1.5)), float(rng.uniform(-1.4, 1.4)), float(rng.uniform(-math.pi, math.pi)))
            for _ in range(40)]
    return special + rand


ANGLES = _angles()


def test_rotation_matrix_is_orthonormal_with_det_one():
    for phi, theta, psi in ANGLES:
        R = rotation_matrix(phi, theta, psi)
        assert R.shape == (3, 3)
        np.testing.assert_allclose(R @ R.T, np.eye(3), rtol=0, atol=1e-14)
        np.testing.assert_allclose(R.T @ R, np.eye(3), rtol=0, atol=1e-14)
        assert abs(np.linalg.det(R) - 1.0) < 1e-14


def test_rotation_matrix_is_paper_eq2_entry_by_entry():
    for phi, theta, psi in ANGLES:
        np.testing.assert_allclose(rotation_matrix(phi, theta, psi), eq2(phi, theta, psi), rtol=0, atol=1e-15)


def test_rotation_matrix_is_scipy_intrinsic_zyx():
    """Yaw about z, then pitch about the new y, then roll about the new x (paper's order)."""
    for phi, theta, psi in ANGLES:
        ref = Rotation.from_euler("ZYX", [psi, theta, phi]).as_matrix()
        np.testing.assert_allclose(rotation_matrix(phi, theta, psi), ref, rtol=0, atol=1e-14)


def test_rotation_matrix_ned_conventions():
    """NED: heading pi/2 points the bow east; bow-up pitch points it up (-z); positive roll
    puts the starboard side (+y body) down (+z)."""
    np.testing.assert_allclose(rotation_matrix(0, 0, math.pi / 2) @ [1, 0, 0], [0, 1, 0], atol=1e-15)
    bow = rotation_matrix(0, 0.2, 0) @ [1, 0, 0]
    assert bow[2] < 0 and bow[0] > 0
    stbd = rotation_matrix(0.2, 0, 0) @ [0, 1, 0]
    assert stbd[2] > 0


def test_euler_rate_matrix_is_paper_eq4():
    for phi, theta, _ in ANGLES:
        L = euler_rate_matrix_array(phi, theta)
        np.testing.assert_allclose(L, eq4(phi, theta), rtol=1e-15, atol=1e-15)
        # det L_ib = 1 / cos(theta) (the paper's text below eq. 3)
        assert np.linalg.det(L) == pytest.approx(1.0 / math.cos(theta), rel=1e-12)


def _euler_zyx(R: np.ndarray) -> np.ndarray:
    psi, theta, phi = Rotation.from_matrix(R).as_euler("ZYX")
    return np.array([phi, theta, psi])


def _wrap(a):
    return (np.asarray(a) + math.pi) % (2 * math.pi) - math.pi


def test_euler_rate_matrix_maps_body_rates_to_euler_rates():
    """Under a constant body rate omega the attitude evolves as R(t) = R0 expm(S(omega) t);
    the numerical derivative of its ZYX Euler angles is L_ib(phi, theta) omega (eq. 3)."""
    rng = np.random.default_rng(7)
    h = 1e-5
    for phi, theta, psi in ANGLES:
        if abs(theta) > 1.3:  # keep away from the singularity for a clean finite difference
            continue
        w = rng.normal(0.0, 1.0, 3)
        R0 = rotation_matrix(phi, theta, psi)
        zp = _euler_zyx(R0 @ expm(skew(w) * h))
        zm = _euler_zyx(R0 @ expm(-skew(w) * h))
        rate = _wrap(zp - zm) / (2 * h)
        expected = euler_rate_matrix_array(phi, theta) @ w
        np.testing.assert_allclose(rate, expected, rtol=1e-6, atol=1e-6)


def test_integrated_euler_rates_reproduce_the_attitude():
    """Integrating eq. 3 (zeta_dot = L_ib omega) with RK4 for 1 s under a constant body rate
    gives the same attitude as the exact rotation R0 expm(S(omega) t)."""
    rng = np.random.default_rng(11)
    for k in range(6):
        zeta = np.array([rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), rng.uniform(-math.pi, math.pi)])
        w = rng.normal(0.0, 0.4, 3)
        R_exact = rotation_matrix(*zeta) @ expm(skew(w) * 1.0)
        h, z = 1e-3, zeta.copy()

        def f(z, w=w):
            return euler_rate_matrix_array(z[0], z[1]) @ w

        for _ in range(1000):
            k1 = f(z)
            k2 = f(z + 0.5 * h * k1)
            k3 = f(z + 0.5 * h * k2)
            k4 = f(z + h * k3)
            z = z + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        np.testing.assert_allclose(rotation_matrix(*z), R_exact, atol=1e-9, err_msg=f"case {k}")


def test_state_derivative_kinematics_is_eq7(params):
    """eta_dot = [R_i^b v_b, L_ib omega_b] for any attitude, whatever the kinetics."""
    P = pack_params(params)
    rng = np.random.default_rng(3)
    out = np.empty(12)
    for phi, theta, psi in ANGLES:
        x = np.zeros(12)
        x[0:3] = rng.normal(0, 10, 3)
        x[2] = rng.uniform(-0.1, 0.1)
        x[3:6] = phi, theta, psi
        x[6:12] = rng.normal(0, 1, 6)
        state_derivative(x, rng.normal(0, 50, 6), STILL_WATER, P, out)
        np.testing.assert_allclose(out[0:3], eq2(phi, theta, psi) @ x[6:9], rtol=1e-13, atol=1e-13)
        np.testing.assert_allclose(out[3:6], eq4(phi, theta) @ x[9:12], rtol=1e-13, atol=1e-13)


@pytest.mark.parametrize("psi", [-math.pi, -2.0, -0.5, 0.0, 0.7, math.pi / 2, 2.5])
def test_constant_body_velocity_integrates_to_inertial_displacement(psi, params, strip_loads):
    """With damping and restoring removed and equal surge/sway/heave masses (no Munk moments),
    a constant body velocity at a fixed attitude stays constant and the RK4-integrated
    position after t seconds is R_i^b v_b t, at any heading."""
    P = strip_loads(params)
    P[P_A11] = P[P_A22] = 0.0  # no added mass in the Coriolis terms ...
    P[P_M11] = P[P_M22] = P[P_M33] = P[P_MRB]  # ... and isotropic translational inertia
    phi, theta = 0.1, -0.05
    vb = np.array([1.7, -0.4, 0.05])
    x = np.zeros(12)
    x[3:6] = phi, theta, psi
    x[6:9] = vb
    tau = np.zeros(6)
    work = np.empty((5, 12))
    h, n = 0.05, 400
    for _ in range(n):
        rk4_step(x, tau, STILL_WATER, P, h, work)
    np.testing.assert_allclose(x[0:3], eq2(phi, theta, psi) @ vb * (h * n), rtol=0, atol=1e-9)
    np.testing.assert_allclose(x[6:9], vb, rtol=0, atol=1e-12)
    np.testing.assert_allclose(x[3:6], [phi, theta, psi], rtol=0, atol=1e-12)
