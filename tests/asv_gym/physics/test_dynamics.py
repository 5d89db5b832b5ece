"""Kinetics (``dynamics.py``): the paper's eqs. 1, 5 and the marine-form extensions
(added mass, Coriolis, damping, restoring), checked term by term on ``state_derivative``."""

from __future__ import annotations

import math

import numpy as np
import pytest

from asv_gym.physics import KayakParams
from asv_gym.physics.dynamics import (
    N_STRIPS,
    crossflow_drag,
    state_derivative,
)
from asv_gym.physics.params import GRAVITY_M_S2, P_CDT, RHO_WATER_KG_M3, pack_params

STILL_WATER = np.zeros(4)  # water velocity (NED) and Froude-Krylov roll moment: none


def _random_states(n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    x = np.zeros((n, 12))
    x[:, 0:2] = rng.normal(0, 20, (n, 2))
    x[:, 3] = rng.uniform(-0.8, 0.8, n)
    x[:, 4] = rng.uniform(-0.6, 0.6, n)
    x[:, 5] = rng.uniform(-math.pi, math.pi, n)
    x[:, 6:9] = rng.normal(0, 1.0, (n, 3))
    x[:, 9:12] = rng.normal(0, 0.7, (n, 3))
    return x


def test_rigid_body_limit_is_paper_eqs_1_and_5(strip_loads):
    """With M_A = 0, D = 0 and g = 0 the kinetics are the paper's eq. 5:
    v_dot = -omega x v + F / m,  omega_dot = J^-1 (M - omega x J omega)."""
    p = KayakParams(added_mass_scale=0.0)
    P = strip_loads(p)
    m = p.mass_kg
    J = np.diag(p.inertia_kg_m2)
    rng = np.random.default_rng(5)
    out = np.empty(12)
    for x in _random_states(50, 1):
        tau = rng.normal(0, 40, 6)
        state_derivative(x, tau, STILL_WATER, P, out)
        v, w = x[6:9], x[9:12]
        v_dot = -np.cross(w, v) + tau[0:3] / m
        w_dot = np.linalg.solve(J, tau[3:6] - np.cross(w, J @ w))
        np.testing.assert_allclose(out[6:9], v_dot, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(out[9:12], w_dot, rtol=1e-12, atol=1e-12)


def test_coriolis_centripetal_forces_do_no_work(params, strip_loads):
    """C(nu) (rigid body + added mass, Kirchhoff form) is skew-symmetric: with no damping,
    restoring or loads the kinetic energy 1/2 nu^T M nu is conserved, d/dt = nu^T M nu_dot = 0."""
    P = strip_loads(params)
    M = params.mass_matrix_diag
    out = np.empty(12)
    for x in _random_states(100, 2):
        state_derivative(x, np.zeros(6), STILL_WATER, P, out)
        nu = x[6:12]
        power = float(nu @ (M * out[6:12]))
        scale = float(np.abs(nu * M * out[6:12]).sum()) + 1e-12
        assert abs(power) < 1e-12 * scale + 1e-12
        assert scale > 1e-3  # the Coriolis terms are not trivially zero


def test_damping_dissipates_energy(params):
    """With restoring and loads off, the kinetic energy strictly decreases for any motion."""
    P = pack_params(params)
    out = np.empty(12)
    for x in _random_states(100, 3):
        x[2:5] = 0.0  # no restoring (heave, roll, pitch at equilibrium)
        state_derivative(x, np.zeros(6), STILL_WATER, P, out)
        nu = x[6:12]
        assert float(nu @ (params.mass_matrix_diag * out[6:12])) < 0


def test_hull_at_rest_in_calm_water_is_in_equilibrium(params):
    out = np.empty(12)
    for psi in (0.0, 1.0, -2.5):
        x = np.zeros(12)
        x[0:2] = 5.0, -3.0
        x[5] = psi
        state_derivative(x, np.zeros(6), STILL_WATER, pack_params(params), out)
        assert np.array_equal(out, np.zeros(12))


def test_hydrostatic_restoring(params):
    """Heave C33 = rho g A_wp (with the heave-pitch coupling C35), pitch C55 (+ C35 z), roll
    rho g V GZ(phi) (the hull's righting-arm curve; GZ'(0) = GM_T): each pushes back toward the
    calm waterline. Expected values from the database's restoring matrix, waterplane area and GZ
    table, independently of ``pack_params``."""
    p = params
    db = p.hydro
    rg = RHO_WATER_KG_M3 * GRAVITY_M_S2
    assert db.restoring[2, 2] == pytest.approx(rg * db.waterplane_area_m2, rel=1e-6)
    assert db.restoring[3, 3] == pytest.approx(rg * db.displacement_m3 * db.gm_transverse_m, rel=1e-6)
    c35 = db.restoring[2, 4]
    M = p.mass_matrix_diag
    P = pack_params(p)
    out = np.empty(12)
    x = np.zeros(12)
    x[2] = 0.03  # 3 cm deeper than the calm waterline (z down)
    state_derivative(x, np.zeros(6), STILL_WATER, P, out)
    assert out[8] == pytest.approx(-db.restoring[2, 2] * 0.03 / M[2], rel=1e-12)
    assert out[10] == pytest.approx(-c35 * 0.03 / M[4], rel=1e-12)
    for phi in (0.05, 0.4, 1.0):
        x = np.zeros(12)
        x[3] = phi
        state_derivative(x, np.zeros(6), STILL_WATER, P, out)
        gz = float(np.interp(phi, db.gz_heel_rad, db.gz_m))
        # 5e-3: linear interpolation on the kernel's 2-deg table
        assert out[9] == pytest.approx(-rg * db.displacement_m3 * gz / M[3], rel=5e-3)
        x[3] = -phi
        state_derivative(x, np.zeros(6), STILL_WATER, P, out)
        assert out[9] == pytest.approx(rg * db.displacement_m3 * gz / M[3], rel=5e-3)
    # small angles: the GZ curve's slope is GM_T
    x = np.zeros(12)
    x[3] = 0.01
    state_derivative(x, np.zeros(6), STILL_WATER, P, out)
    assert out[9] == pytest.approx(-db.restoring[3, 3] * 0.01 / M[3], rel=0.02)
    x = np.zeros(12)
    x[4] = -0.1
    state_derivative(x, np.zeros(6), STILL_WATER, P, out)
    assert out[10] == pytest.approx(-db.restoring[4, 4] * math.sin(-0.1) / M[4], rel=1e-12)


def test_roll_restoring_acts_about_the_wave_slope(params):
    """With a Froude-Krylov roll moment K_FK in the water vector, the hull is in roll equilibrium
    at phi_w = K_FK / C44, and the restoring about that angle follows the GZ curve."""
    P = pack_params(params)
    c44 = params.hydro.restoring[3, 3]
    out = np.empty(12)
    x = np.zeros(12)
    x[3] = 0.2
    water = np.array([0.0, 0.0, 0.0, 0.2 * c44])
    state_derivative(x, np.zeros(6), water, P, out)
    assert out[9] == pytest.approx(0.0, abs=1e-12)
    x[3] = 0.0
    state_derivative(x, np.zeros(6), water, P, out)
    gz = float(np.interp(0.2, params.hydro.gz_heel_rad, params.hydro.gz_m))
    rg = RHO_WATER_KG_M3 * GRAVITY_M_S2
    assert out[9] == pytest.approx(rg * params.displacement_m3 * gz / params.mass_matrix_diag[3], rel=5e-3)


def test_crossflow_drag_opposes_sway_and_yaw(params):
    """Strip-theory cross-flow drag: pure sway v gives Y = -1/2 rho T C_d L |v| v and no yaw
    moment (fore-aft symmetry); pure yaw r gives no sway force and N ~ -1/2 rho T C_d |r| r L^4/32."""
    P = pack_params(params)
    L = params.waterline_length_m
    cdt = 0.5 * RHO_WATER_KG_M3 * params.draft_m * params.crossflow_drag_coefficient
    assert P[P_CDT] == pytest.approx(cdt)
    for v in (-1.0, -0.2, 0.3, 1.5):
        Y, N = crossflow_drag(v, 0.0, P)
        assert Y == pytest.approx(-cdt * L * abs(v) * v, rel=1e-12)
        assert abs(N) < 1e-9
    for r in (-0.5, 0.2, 1.0):
        Y, N = crossflow_drag(0.0, r, P)
        assert abs(Y) < 1e-9
        assert N * r < 0
        assert N == pytest.approx(-cdt * abs(r) * r * L**4 / 32, rel=0.05)  # the integral
        xs = -L / 2 + (np.arange(N_STRIPS) + 0.5) * L / N_STRIPS
        assert N == pytest.approx(-cdt * abs(r) * r * np.sum(np.abs(xs) ** 3) * L / N_STRIPS, rel=1e-12)


def test_munk_moment_is_destabilising(params, strip_loads):
    """A slender hull with A22 > A11 moving forward with a sway component yaws further away
    from its velocity (Munk moment, C_A): u > 0, v > 0 (drifting to starboard) -> r_dot < 0."""
    P = strip_loads(params)
    x = np.zeros(12)
    x[6], x[7] = 1.5, 0.2
    out = np.empty(12)
    state_derivative(x, np.zeros(6), STILL_WATER, P, out)
    M = params.mass_matrix_diag
    assert out[11] == pytest.approx(-(M[1] - M[0]) * 1.5 * 0.2 / M[5], rel=1e-12)
    assert out[11] < 0
