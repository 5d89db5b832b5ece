"""The v2 hull model (``params.ENV_VERSION_PARAMS[2]``) against v1: calm-water manoeuvres unchanged
within 5 % (the manoeuvring limit of the Cummins model: the memory passes no steady force and adds
A(0) - A(inf) at low frequency), and the v2 terms one by one on ``state_derivative``."""

from __future__ import annotations

import math

import numpy as np
import pytest

from asv_gym.physics import BatchSimulator, sample_sea
from asv_gym.physics.columns import N_XSTATE
from asv_gym.physics.dynamics import state_derivative
from asv_gym.physics.params import P_ZW, pack_params, params_for_env_version

MANOEUVRE_TOLERANCE = 0.05


def _manoeuvres(params) -> dict[str, float]:
    """Top speed (full thrust, 60 s), turning diameter (thrust 0.5, full steering, 200 s) and the
    first overshoot of a 20/20 zig-zag at thrust 0.5 (deg), from rest in calm water."""
    calm = sample_sea(0, np.random.default_rng(0), params)
    amax = params.max_steering_angle_rad
    zz = math.radians(20.0)
    sim = BatchSimulator(3, params)
    for i in range(3):
        sim.reset_vehicle(i, calm)
    cmd = np.array([[0.0, 1.0], [amax, 0.5], [zz, 0.5]])
    psi = np.empty(2000)
    xy = np.empty((2000, 2))
    for k in range(2000):
        # zig-zag: reverse the rudder when the heading change passes 20 deg
        h = -sim.state[2, 5]  # positive steering turns to port (psi decreases)
        if cmd[2, 0] > 0 and h > zz:
            cmd[2, 0] = -zz
        elif cmd[2, 0] < 0 and h < -zz:
            cmd[2, 0] = zz
        sim.step(cmd)
        psi[k] = -sim.state[2, 5]
        xy[k] = sim.state[1, 0:2]
    assert np.all(sim.status == 0)
    top = float(np.hypot(*sim.state[0, 6:8]))
    lap = xy[-1000:]
    centre = 0.5 * (lap.max(0) + lap.min(0))
    diameter = float(2 * np.hypot(*(lap - centre).T).mean())
    overshoot = math.degrees(float(psi.max()) - zz)
    return {"top_speed_m_s": top, "turning_diameter_m": diameter, "zigzag_overshoot_deg": overshoot}


@pytest.fixture(scope="module")
def manoeuvres():
    return {v: _manoeuvres(params_for_env_version(v)) for v in (1, 2, 3)}


@pytest.mark.parametrize("key", ["top_speed_m_s", "turning_diameter_m", "zigzag_overshoot_deg"])
def test_v2_keeps_the_calm_water_manoeuvres(manoeuvres, key):
    v1, v2 = manoeuvres[1][key], manoeuvres[2][key]
    print(f"\n{key}: v1 {v1:.4f}, v2 {v2:.4f} ({v2 / v1 - 1:+.2%})")
    assert v2 == pytest.approx(v1, rel=MANOEUVRE_TOLERANCE)
    # v3 changes what the surge and sway damping see in waves only: in calm water it is v2 to the bit
    assert manoeuvres[3][key] == v2


def _x(**kw) -> np.ndarray:
    x = np.zeros(N_XSTATE)
    for k, v in kw.items():
        x["x y z phi theta psi u v w p q r".split().index(k)] = v
    return x


def test_v2_coriolis_gives_no_yaw_moment_from_roll_and_pitch_rates():
    """v1: (Iyy - Ixx) p q drives yaw (the yaw walk); v2 (omega_LF = (0, 0, r)): no yaw
    acceleration from p and q alone."""
    out = np.zeros(N_XSTATE)
    x = _x(p=0.5, q=0.3)
    for v in (1, 2):
        p = params_for_env_version(v, added_mass_scale=0.0)
        state_derivative(x, np.zeros(6), np.zeros(4), pack_params(p), out)
        ixx, iyy, izz = p.inertia_kg_m2
        expected = 0.0 if v == 2 else -(iyy - ixx) * 0.5 * 0.3 / izz
        assert out[11] == pytest.approx(expected, abs=1e-12)


def test_v2_heave_viscous_damping_acts_on_the_hull_velocity():
    """A hull at rest in water rising at 1 m/s: v1's viscous heave force Z_w (w - w_water) pulls
    it up; v2's Z_w w does not (the excitation alone moves it)."""
    out = np.zeros(N_XSTATE)
    water = np.array([0.0, 0.0, -1.0, 0.0])
    for v in (1, 2):
        p = params_for_env_version(v)
        P = pack_params(p)
        state_derivative(_x(), np.zeros(6), water, P, out)
        M = np.linalg.inv(p.memory_mass_matrix) if v == 2 else np.diag(1.0 / p.mass_matrix_diag)
        expected = -M[2, 2] * P[P_ZW] * 1.0 if v == 1 else 0.0
        assert out[8] == pytest.approx(expected, abs=1e-12)


def test_v2_mass_matrix_holds_the_couplings_of_a_inf():
    """A unit sway force on v2's hull at rest also accelerates roll and yaw, through A24 and A26
    of A(inf) (v1: diagonal, no roll)."""
    out = np.zeros(N_XSTATE)
    p = params_for_env_version(2)
    state_derivative(_x(), np.array([0.0, 1.0, 0.0, 0.0, 0.0, 0.0]), np.zeros(4), pack_params(p), out)
    expected = np.linalg.solve(p.memory_mass_matrix, np.array([0.0, 1.0, 0.0, 0.0, 0.0, 0.0]))
    np.testing.assert_allclose(out[6:12], expected, rtol=1e-12, atol=1e-15)
    assert abs(out[9]) > 1e-3 * abs(out[7])


def test_mean_position_follows_the_manoeuvre_not_the_wave_frequency_excursion():
    """x(t) = U t + A sin(w t) (a hull at 2 m/s heaving its surge 0.1 m at 4 rad/s): the mean
    position catches up with U t (no lag left) and keeps under 15 % of the excursion at w."""
    from asv_gym.physics.columns import N_MEAN
    from asv_gym.physics.simulator import mean_position_step

    U, A, w, h, tc = 2.0, 0.1, 4.0, 0.05, 5.0
    mean = np.zeros(N_MEAN)
    err = []
    for n in range(2000):
        t0, t1 = n * h, (n + 1) * h
        x0, x1 = U * t0 + A * math.sin(w * t0), U * t1 + A * math.sin(w * t1)
        mean_position_step(mean, x0, 0.0, x1, 0.0, h, tc)
        err.append(mean[0] - U * t1)
    tail = np.array(err[-400:])
    assert abs(tail.mean()) < 0.01 * A
    assert np.max(np.abs(tail)) < 0.15 * A


def test_v2_wave_phase_is_taken_at_the_mean_position():
    """Beam sea at 4 rad/s, a = 0.05 m, hull at rest, 60 s: with the phase at the instantaneous
    position the hull's own sway excursion gives a mean yaw moment (v1's choice); v2's phase at the
    mean position leaves the mean yaw rate ten times smaller in oblique seas (135 deg)."""
    from asv_gym.physics.validate.rao import run_cases

    cases = [(4.0, math.radians(135.0), 0.05)]
    rates = {}
    for pos in ("hull", "mean"):
        p = params_for_env_version(2, wave_phase_position=pos, drift_reflection_coefficient=0.0)
        t, eta, status = run_cases(p, cases, 60.0)
        assert np.all(status == 0)
        half = t > 30.0
        rates[pos] = abs(np.polyfit(t[half], eta[half, 0, 5], 1)[0])
    assert rates["mean"] < 0.5 * rates["hull"]


def test_v2_coriolis_centripetal_forces_do_no_work(strip_loads):
    """v2's C_RB(omega_LF) and C_A stay skew-symmetric: with no damping, restoring, loads or memory
    the kinetic energy 1/2 nu^T (M_RB + A(inf)) nu is conserved, nu^T M nu_dot = 0."""
    p = params_for_env_version(2)
    P = strip_loads(p)
    M = p.memory_mass_matrix
    rng = np.random.default_rng(4)
    out = np.zeros(N_XSTATE)
    for _ in range(50):
        x = np.zeros(N_XSTATE)
        x[3:5] = rng.uniform(-0.5, 0.5, 2)
        x[6:12] = rng.normal(0.0, 0.8, 6)
        state_derivative(x, np.zeros(6), np.zeros(4), P, out)
        nu = x[6:12]
        assert abs(nu @ (M @ out[6:12])) < 1e-10 * (nu @ M @ nu)



def test_v3_water_velocity_is_the_waterline_mean_of_the_orbital_velocity():
    """``spectral_sample``'s waterline-mean water velocity (W_UNL, W_UEL, W_WDL) against the mean of its
    point velocity (W_UN, W_UE, W_WD) over 801 points of the waterline [-L/2, L/2] along the heading
    (trapezoid rule): within 1e-5 of the velocity scale, in a code-5 spectral sea of 32 components and at
    three headings. The factor is 1 in beam seas and ~0 where a wave is as short as the hull."""
    from asv_gym.physics.params import P_LWL
    from asv_gym.physics.sea.layout import W_PSI_X, W_UE, W_UEL, W_UN, W_UNL, W_WD, W_WDL
    from asv_gym.physics.sea.loads import refresh_components, spectral_sample, waterline_mean_factor

    p = params_for_env_version(3)
    P = pack_params(p)
    sim = BatchSimulator(1, p)
    sim.reset_vehicle(0, sample_sea(5, np.random.default_rng(2), p))
    cv, wave, hx = sim.comp[0], sim.wave[0].copy(), sim.hx
    n = 32
    length = P[P_LWL]
    for psi in (0.3, 1.9, -2.4):
        wave[:] = sim.wave[0]
        wave[W_PSI_X] = math.nan  # force the refresh at this heading
        refresh_components(cv, n, wave, psi, hx, P)
        tau = np.zeros(6)
        spectral_sample(cv, n, wave, 12.3, 4.0, -7.0, tau)
        mean = np.array([wave[W_UNL], wave[W_UEL], wave[W_WDL]])
        s = np.linspace(-0.5 * length, 0.5 * length, 801)
        pts = np.empty((s.size, 3))
        for m, d in enumerate(s):
            w2 = wave.copy()
            spectral_sample(cv, n, w2, 12.3, 4.0 + d * math.cos(psi), -7.0 + d * math.sin(psi), np.zeros(6))
            pts[m] = w2[W_UN], w2[W_UE], w2[W_WD]
        want = np.trapezoid(pts, s, axis=0) / length
        scale = np.abs(pts).max()
        np.testing.assert_allclose(mean, want, atol=1e-5 * scale)
        assert np.abs(mean - pts[400]).max() > 1e-3 * scale  # not the CG's own velocity
    assert waterline_mean_factor(3.0, 0.0, 4.0) == 1.0
    assert waterline_mean_factor(math.pi / 2.0, 1.0, 4.0) == pytest.approx(0.0, abs=1e-15)  # k L / 2 = pi
    assert waterline_mean_factor(1e-9, 1.0, 4.0) == pytest.approx(1.0, abs=1e-15)

def test_v3_is_v2_in_calm_water_with_a_current():
    """In calm water the water moves with the current alone, so v3's waterline-mean water velocity is
    v2's at the CG: 60 s of a steered hull in a varying current toward the north-east are the same to the
    bit in both versions (a kernel that left the current out of the waterline mean, or swapped its
    components, would differ). In a sea they differ (the orbital velocity)."""
    traj = {}
    for sea_code in (0, 4):
        for v in (2, 3):
            p = params_for_env_version(v)
            sim = BatchSimulator(2, p)
            for i in range(2):
                sim.reset_vehicle(i, sample_sea(sea_code, np.random.default_rng(3), p))
                sim.set_current_and_wind(i, 0.4, math.pi / 3)
                sim.rng[i] = np.uint64(50 + i)
            cmd = np.array([[0.3, 0.6], [-0.2, 0.0]])
            for _ in range(600):
                sim.step(cmd)
            assert np.all(sim.status == 0)
            traj[sea_code, v] = sim.state.copy()
    assert np.array_equal(traj[0, 2], traj[0, 3])
    assert not np.allclose(traj[4, 2][:, 6:12], traj[4, 3][:, 6:12], rtol=0, atol=1e-6)



def test_v3_kernel_takes_the_waterline_mean_water_velocity():
    """v3 against the same model with the water at the CG (``water_velocity_at="cg"``, v3's database):
    the hull starts riding the waterline-mean water velocity R^T [W_UNL, W_UEL, W_WDL] (not the CG's),
    its motion in a sea differs, and the eq. 10 filter sea's waterline mean is its peak component's factor
    times the CG velocity."""
    from asv_gym.physics.kinematics import rotation_body_to_ned
    from asv_gym.physics.sea.layout import CP_LMEAN, W_UE, W_UEL, W_UN, W_UNL, W_WD, W_WDL

    p3 = params_for_env_version(3)
    cg = params_for_env_version(3, water_velocity_at="cg")
    out = {}
    for name, p in (("mean", p3), ("cg", cg)):
        sim = BatchSimulator(1, p)
        sim.reset_vehicle(0, sample_sea(4, np.random.default_rng(5), p))
        x, wave = sim.state[0], sim.wave[0]
        R = np.array(rotation_body_to_ned(float(x[3]), float(x[4]), float(x[5])))
        wo = [W_UNL, W_UEL, W_WDL] if name == "mean" else [W_UN, W_UE, W_WD]
        np.testing.assert_allclose(x[6:9], R.T @ wave[wo], rtol=1e-12, atol=1e-15)
        assert not np.allclose(wave[[W_UNL, W_UEL, W_WDL]], wave[[W_UN, W_UE, W_WD]], rtol=0.05)
        for _ in range(300):
            sim.step(np.array([[0.2, 0.5]]))
        out[name] = sim.state[0, :12].copy()
    assert not np.allclose(out["mean"], out["cg"], rtol=0, atol=1e-4)
    sim = BatchSimulator(1, p3)
    sim.reset_vehicle(0, sample_sea(4, np.random.default_rng(6), p3, wave_model="filter"))
    for _ in range(20):
        sim.step(np.array([[0.0, 0.5]]))
    f = sim.comp[0, CP_LMEAN, 0]
    assert 0.0 < abs(f) < 1.0
    wave = sim.wave[0]
    np.testing.assert_allclose(wave[[W_UNL, W_UEL, W_WDL]], f * wave[[W_UN, W_UE, W_WD]], rtol=1e-12, atol=1e-15)
