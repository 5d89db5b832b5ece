"""The RAO validation: the frequency-domain RAO against hand-solved cases and the long-wave limits,
the harmonic fit against known signals, and today's measured agreement where it is good (long
waves), plus the command line."""

from __future__ import annotations

import json
import math
from types import SimpleNamespace

import numpy as np
import pytest

from asv_gym.physics.params import GRAVITY_M_S2, KayakParams, params_for_env_version
from asv_gym.physics.validate.__main__ import main
from asv_gym.physics.validate.rao import (
    ViscousTerms,
    bem_rao,
    compare_rao,
    drift_phase_rad,
    fit_harmonic,
    interpolate_in_frequency,
    interpolate_in_heading,
    linear_reference_rao,
    markdown_table,
    response_amplitude_operator,
    rigid_body_mass_matrix,
    roll_viscous_damping_n_m_s,
    viscous_reference_terms,
    whole_period_window,
)

P0 = KayakParams(drift_reflection_coefficient=0.0)
P2 = params_for_env_version(2, drift_reflection_coefficient=0.0)


def test_one_dof_heave_is_the_hand_solved_oscillator():
    """Diagonal 6x6 with heave excitation only: RAO_3 = X3 / (C33 - w^2 (m + A33) + i w B33), complex
    (the sign of i w B sets the phase: a lag behind the load below resonance)."""
    w, m, a33, b33, c33, x3 = 3.0, 52.0, 250.0, 400.0, 15361.0, -12000.0 + 3000.0j
    mass = np.diag([m, m, m, 3.2, 54.6, 54.6])
    added = np.diag([1.0, 10.0, a33, 2.0, 200.0, 8.0])
    damping = np.diag([0.0, 0.0, b33, 0.0, 0.0, 0.0])
    restoring = np.diag([0.0, 0.0, c33, 222.0, 11068.0, 0.0])
    x = np.zeros(6, dtype=complex)
    x[2] = x3
    rao = response_amplitude_operator(w, mass, added, damping, restoring, x)
    expected = x3 / (c33 - w * w * (m + a33) + 1j * w * b33)
    assert rao[2] == pytest.approx(expected, rel=1e-12)
    assert np.all(rao[[0, 1, 3, 4, 5]] == 0)
    # below resonance the response lags the load: arg(RAO / X) in (-90, 0) deg
    assert -90.0 < math.degrees(np.angle(rao[2] / x3)) < 0.0


def test_coupled_two_dof_is_cramers_rule_of_the_unsymmetric_impedance():
    """Heave-pitch with unsymmetric couplings (A35 != A53, B35 != B53): the solve is of Z xi = X with
    Z = -w^2 (M + A) + i w B + C as written, not its transpose (Cramer's rule by hand)."""
    w = 2.0
    mass = np.diag([1.0, 1.0, 50.0, 1.0, 60.0, 1.0])
    added = np.zeros((6, 6))
    added[2, 2], added[4, 4], added[2, 4], added[4, 2] = 300.0, 150.0, 20.0, -35.0
    damping = np.zeros((6, 6))
    damping[2, 2], damping[4, 4], damping[2, 4], damping[4, 2] = 100.0, 30.0, 15.0, -5.0
    restoring = np.eye(6)
    restoring[2, 2], restoring[4, 4], restoring[2, 4], restoring[4, 2] = 15000.0, 11000.0, -300.0, -320.0
    x = np.zeros(6, dtype=complex)
    x[2], x[4] = 9000.0 - 1000.0j, 2000.0j

    def z(i, j):
        return -w * w * (mass[i, j] + added[i, j]) + 1j * w * damping[i, j] + restoring[i, j]

    det = z(2, 2) * z(4, 4) - z(2, 4) * z(4, 2)
    rao = response_amplitude_operator(w, mass, added, damping, restoring, x)
    assert rao[2] == pytest.approx((x[2] * z(4, 4) - z(2, 4) * x[4]) / det, rel=1e-12)
    assert rao[4] == pytest.approx((z(2, 2) * x[4] - z(4, 2) * x[2]) / det, rel=1e-12)


@pytest.mark.parametrize("beta_deg,pitch_sign", [(180.0, 1.0), (0.0, -1.0)])
def test_long_waves_the_hull_follows_the_surface(beta_deg, pitch_sign):
    """w -> 0 (the database's lowest frequency, 0.2 rad/s, wavelength 1540 m): heave RAO -> -1 (z
    down: the hull rises with the crest) and pitch -> +i k in head seas, -i k in following seas (the
    wave slope: zeta = a cos(w t + k x) in head seas, bow up where the surface rises ahead)."""
    w = float(P0.hydro.omega_rad_s[0])
    k = w * w / GRAVITY_M_S2
    rao = bem_rao(P0, [w], math.radians(beta_deg))[0]
    assert rao[2] == pytest.approx(-1.0, abs=0.01)
    assert rao[4] / k == pytest.approx(pitch_sign * 1j, abs=0.02)


def test_beam_sea_long_waves_sway_with_the_water_and_roll_with_the_slope():
    """Beam seas toward starboard, 0.5 rad/s: sway -> -i (the orbital excursion a sin w t) and roll -> +i k."""
    w = 0.5
    rao = bem_rao(P0, [w], math.pi / 2)[0]
    assert rao[1] == pytest.approx(-1j, abs=0.02)
    assert rao[3] / (w * w / GRAVITY_M_S2) == pytest.approx(1j, abs=0.03)


def test_bem_rao_at_a_grid_frequency_uses_that_row_of_the_database():
    """At a grid frequency the RAO is the 6x6 solve with that row's A, B, X and M_RB + the roll
    viscous damping, all couplings kept; without ``roll_viscous`` B44 is the BEM's alone (heave and pitch
    viscous damping left out here: ``test_bem_rao_adds_the_models_heave_and_pitch_damping``)."""
    db = P0.hydro
    j = int(np.argmin(np.abs(db.omega_rad_s - 4.5)))
    w = float(db.omega_rad_s[j])
    ib = int(np.argmin(np.abs(db.heading_rad - math.radians(135.0))))
    b = db.radiation_damping[j].copy()
    b[3, 3] += roll_viscous_damping_n_m_s(P0)
    z = -w * w * (rigid_body_mass_matrix(P0) + db.added_mass[j]) + 1j * w * b + db.restoring
    expected = np.linalg.solve(z, db.excitation[j, ib])
    np.testing.assert_allclose(bem_rao(P0, [w], math.radians(135.0), heave_pitch_viscous=False)[0], expected,
                               rtol=1e-10)
    z0 = z - 1j * w * roll_viscous_damping_n_m_s(P0) * np.diag([0, 0, 0, 1.0, 0, 0])
    np.testing.assert_allclose(bem_rao(P0, [w], math.radians(135.0), roll_viscous=False,
                                       heave_pitch_viscous=False)[0],
                               np.linalg.solve(z0, db.excitation[j, ib]), rtol=1e-10)
    # between grid points: linear interpolation of each coefficient
    mid = 0.5 * (db.omega_rad_s[j] + db.omega_rad_s[j + 1])
    np.testing.assert_allclose(interpolate_in_frequency(db.omega_rad_s, db.added_mass, mid),
                               0.5 * (db.added_mass[j] + db.added_mass[j + 1]), rtol=1e-12)


def _one_dof_heave_database(m33: float, a33: float, b33: float, c33: float, x3: complex) -> SimpleNamespace:
    """A database with constant coefficients, every DOF decoupled and only heave excited."""
    grid = np.array([0.5, 10.0])
    added = np.repeat(np.diag([1.0, 1.0, a33, 1.0, 1.0, 1.0])[None], 2, axis=0)
    damping = np.repeat(np.diag([0.0, 0.0, b33, 0.0, 0.0, 0.0])[None], 2, axis=0)
    excitation = np.zeros((2, 4, 6), dtype=complex)
    excitation[:, :, 2] = x3
    return SimpleNamespace(omega_rad_s=grid, heading_rad=np.radians([0.0, 90.0, 180.0, 270.0]), added_mass=added,
                           radiation_damping=damping, excitation=excitation,
                           restoring=np.diag([0.0, 0.0, c33, 1.0, 1.0, 0.0]))


@pytest.mark.parametrize("relative", [False, True])
def test_one_dof_heave_with_viscous_damping_is_the_analytic_oscillator(relative):
    """m xi'' + (B33 + Z_w) xi' + C33 xi = X3 (+ Z_w w_water on the relative velocity, w_water = -i w e^{-k T/2}
    per metre, down): RAO_3 = (X3 + Z_w w_water) / (C33 - w^2 (m + A33) + i w (B33 + Z_w)). At the undamped
    natural frequency the added term divides the body-velocity response by (B33 + Z_w) / B33 exactly."""
    m, a33, b33, c33, x3, zw, draft = 52.0, 60.0, 30.0, 15361.0, -15000.0 + 800.0j, 130.0, 0.16
    db = _one_dof_heave_database(m, a33, b33, c33, x3)
    mass = np.diag([m, m, m, 3.2, 54.6, 54.6])
    terms = ViscousTerms(xu=0.0, yv=0.0, zw=zw, kp=0.0, mq=0.0, heave_relative=relative)
    omegas = np.array([2.0, math.sqrt(c33 / (m + a33)), 9.0])
    with_term = linear_reference_rao(omegas, math.pi, mass, db, 1.0, terms, draft)
    bem_alone = linear_reference_rao(omegas, math.pi, mass, db, 1.0, None, draft)
    for n, w in enumerate(omegas):
        load = x3 + (zw * (-1j) * w * math.exp(-0.5 * w * w / GRAVITY_M_S2 * draft) if relative else 0.0)
        expected = load / (c33 - w * w * (m + a33) + 1j * w * (b33 + zw))
        assert with_term[n, 2] == pytest.approx(expected, rel=1e-12)
        assert bem_alone[n, 2] == pytest.approx(x3 / (c33 - w * w * (m + a33) + 1j * w * b33), rel=1e-12)
    if not relative:
        assert abs(with_term[1, 2] / bem_alone[1, 2]) == pytest.approx(b33 / (b33 + zw), rel=1e-12)
    assert np.all(with_term[:, [0, 1, 3, 4, 5]] == 0)


def test_bem_rao_adds_the_models_heave_and_pitch_damping():
    """v2 at 6 rad/s in head seas (the heave and pitch resonances): the reference is the 6x6 solve with
    B33 + Z_w and B55 + M_q, Z_w = 2 zeta_33 sqrt(C33 M33), M_q = 2 zeta_55 sqrt(C55 M55) computed here from
    ``KayakParams``, not from the packed vector; dropping the term or flipping its sign breaks the
    equality, and the damping lowers the resonant heave and pitch by more than 5 %."""
    p, w, beta = P2, 6.0, math.pi
    db = p.hydro
    mdiag = p.mass_matrix_diag
    c33, c44, c55 = p.restoring_n
    zw = 2.0 * p.heave_viscous_damping_ratio * math.sqrt(c33 * mdiag[2])
    kp = 2.0 * p.roll_viscous_damping_ratio * math.sqrt(c44 * mdiag[3])
    mq = 2.0 * p.pitch_viscous_damping_ratio * math.sqrt(c55 * mdiag[4])
    assert zw > 50.0 and mq > 50.0  # N s/m, N m s: comparable with the radiation damping there
    a = interpolate_in_frequency(db.omega_rad_s, db.added_mass, w)
    b = interpolate_in_frequency(db.omega_rad_s, db.radiation_damping, w)
    x = interpolate_in_frequency(db.omega_rad_s, interpolate_in_heading(db.heading_rad, db.excitation, beta), w)

    def solve(extra: np.ndarray) -> np.ndarray:
        return response_amplitude_operator(w, rigid_body_mass_matrix(p), a, b + np.diag(extra), db.restoring, x)

    ref = bem_rao(p, [w], beta)[0]
    np.testing.assert_allclose(ref, solve(np.array([0, 0, zw, kp, mq, 0])), rtol=1e-9)
    for wrong in (np.array([0, 0, 0, kp, 0, 0]), np.array([0, 0, -zw, kp, -mq, 0])):
        assert np.max(np.abs(ref - solve(wrong)) / np.abs(ref).max()) > 0.02
    without = bem_rao(p, [w], beta, heave_pitch_viscous=False)[0]
    np.testing.assert_allclose(without, solve(np.array([0, 0, 0, kp, 0, 0])), rtol=1e-9)
    assert abs(ref[2]) < 0.95 * abs(without[2]) and abs(ref[4]) < 0.95 * abs(without[4])


def test_the_relative_velocity_load_vanishes_where_the_hull_follows_the_water():
    """Beam seas at 0.5 rad/s: the hull sways with the water, so Y_v (v - v_water) ~ 0 and adding it to the
    reference (damping and its orbital load together) leaves the sway RAO within 1 %; the damping alone,
    without the load, halves it (0.45): the load's sign and phase are the kernel's. The same for v1's heave
    Z_w (w - w_water) in head seas at 2 rad/s (within 2e-4; the damping alone 0.996)."""
    def ratio(p, w, beta, dof, **switches):
        args = (rigid_body_mass_matrix(p), p.hydro, 1.0, ViscousTerms.of(p), p.draft_m)
        base = linear_reference_rao([w], beta, *args, heave_pitch=False)[0, dof]
        return abs(linear_reference_rao([w], beta, *args, **switches)[0, dof]) / abs(base)

    assert ratio(P2, 0.5, math.pi / 2, 1, heave_pitch=False, surge_sway=True) == pytest.approx(1.0, abs=0.01)
    assert ratio(P2, 0.5, math.pi / 2, 1, heave_pitch=False, surge_sway=True, orbital_load=False) < 0.6
    assert ratio(P0, 2.0, math.pi, 2) == pytest.approx(1.0, abs=2e-4)
    assert ratio(P0, 2.0, math.pi, 2, orbital_load=False) < 0.997
    d, xv = viscous_reference_terms(ViscousTerms.of(P2), 0.5, math.pi / 2, P2.draft_m, surge_sway=True)
    assert d[1, 1] == pytest.approx(P2.mass_matrix_diag[1] / P2.sway_time_constant_s, rel=1e-12)
    assert xv[1] == pytest.approx(d[1, 1] * 0.5 * math.exp(-0.5 * 0.25 / GRAVITY_M_S2 * P2.draft_m), rel=1e-12)
    assert not ViscousTerms.of(P2).heave_relative and ViscousTerms.of(P0).heave_relative


def test_fit_recovers_a_known_sinusoid_exactly():
    """y = c0 + c1 t + Re(c e^{i w t}) (a trend, as a drifting hull's position has) is recovered to
    rounding, also over a window that is not whole periods, and with a phase reference."""
    w = 2.7
    c = 0.31 * np.exp(1j * math.radians(-57.0))
    t = np.arange(0.0, 40.0, 0.05)
    y = 0.4 - 0.02 * t + (c * np.exp(1j * w * t)).real
    assert fit_harmonic(t, y, w) == pytest.approx(c, abs=1e-12)
    assert fit_harmonic(t[:333], y[:333], w) == pytest.approx(c, abs=1e-12)
    ph = 0.3 - 0.01 * t
    y2 = 0.4 + (c * np.exp(1j * (w * t + ph))).real
    assert fit_harmonic(t, y2, w, ph) == pytest.approx(c, abs=1e-12)


def test_whole_period_window_spans_whole_periods_at_the_end():
    t = 0.05 * np.arange(1, 2401)
    for w in (0.5, 1.0, 4.5, 10.0):
        s = whole_period_window(t, w)
        assert s.stop == t.size
        span = (s.stop - s.start) * 0.05
        n = span / (2 * math.pi / w)
        assert abs(n - round(n)) * 2 * math.pi / w <= 0.025 + 1e-12  # within half a sample
        assert span <= 0.5 * (t[-1] - t[0]) + 1e-9


def test_drift_phase_refers_the_fit_to_the_origin():
    """A hull drifting along the wave at 0.01 m/s: its response is in phase with the elevation at its
    own position; referred back, the fit gives the amplitude at the origin's phase."""
    w, mu = 3.0, math.radians(30.0)
    k = w * w / GRAVITY_M_S2
    t = np.arange(0.0, 60.0, 0.05)
    x, y = 0.01 * t * math.cos(mu), 0.01 * t * math.sin(mu)
    c = 0.8 - 0.2j
    z = (c * np.exp(1j * (w * t - k * (x * math.cos(mu) + y * math.sin(mu))))).real
    ph = drift_phase_rad(t, x, y, k, mu)
    assert fit_harmonic(t, z, w, ph) == pytest.approx(c, abs=1e-10)


@pytest.fixture(scope="module")
def long_waves():
    """Today's model at 1 rad/s (61.6 m waves) in head and beam seas, a = 0.05 m, 60 s."""
    return compare_rao(P0, [1.0], [90.0, 180.0], 0.05, 60.0)


def test_long_wave_time_domain_agrees_with_the_bem_rao(long_waves):
    """Measured today (docs/validation.md): heave 0.96, pitch 1.02 (head), sway 1.00 (beam), phases
    within 6 deg: within 10 % and 10 deg."""
    r, d = long_waves.ratio, long_waves.phase_difference_deg
    heave_h, pitch_h, heave_b, sway_b = r[0, 1, 2], r[0, 1, 4], r[0, 0, 2], r[0, 0, 1]
    print(f"\n1 rad/s: heave head {heave_h:.3f}, pitch head {pitch_h:.3f}, heave beam {heave_b:.3f}, sway beam "
          f"{sway_b:.3f}; phases {d[0, 1, 2]:+.1f} {d[0, 1, 4]:+.1f} {d[0, 0, 2]:+.1f} {d[0, 0, 1]:+.1f} deg")
    assert np.all(long_waves.status == 0)
    for ratio in (heave_h, pitch_h, heave_b, sway_b):
        assert ratio == pytest.approx(1.0, abs=0.10)
    for phase in (d[0, 1, 2], d[0, 1, 4], d[0, 0, 2], d[0, 0, 1]):
        assert abs(phase) < 10.0
    # the symmetry zeros are not compared: head-sea sway and roll, beam-sea surge and pitch
    assert np.isnan(r[0, 1, 1]) and np.isnan(r[0, 1, 3]) and np.isnan(r[0, 0, 0]) and np.isnan(r[0, 0, 4])
    table = markdown_table(long_waves)
    assert "| 1 | - | 1.00 (" in table  # beam seas, surge a symmetry zero, sway 1.00


def test_command_line_rejects_bad_values_with_exit_2(capsys):
    for argv, text in ((["rao", "--omegas", "0.2"], "--omegas = '0.2' out of range: must be in [0.5, 10]"),
                       (["rao", "--headings-deg", "90,400"], "--headings-deg = '400' out of range"),
                       (["rao", "--amplitude-m", "nan"], "--amplitude-m = 'nan' out of range"),
                       (["rao", "--seconds", "5"], "--seconds = '5' out of range: must be in [20, 1200]"),
                       (["rao", "--omegas", "1,1"], "repeats a value"),
                       (["rao", "--json", "out.txt"], "must end in .json"),
                       (["yaw-walk", "--amplitudes-m", "x"], "--amplitudes-m must be a number, got 'x'")):
        with pytest.raises(SystemExit) as exc:
            main(argv)
        assert exc.value.code == 2
        assert text in capsys.readouterr().err


def test_command_line_writes_table_json_and_figure(tmp_path, capsys):
    out, fig = tmp_path / "rao.json", tmp_path / "rao.png"
    assert main(["rao", "--omegas", "1", "--headings-deg", "180", "--seconds", "20", "--json", str(out),
                 "--figure", str(fig)]) == 0
    text = capsys.readouterr().out
    assert "**heading 180 deg**" in text and "| w (rad/s) | surge | sway | heave | roll | pitch | yaw | note |" in text
    data = json.loads(out.read_text())
    assert data["omegas_rad_s"] == [1.0] and data["headings_deg"] == [180.0]
    assert len(data["ratio"][0][0]) == 6 and data["ratio"][0][0][1] is None  # head-sea sway: a symmetry zero
    assert fig.stat().st_size > 1000 and fig.read_bytes()[:4] == b"\x89PNG"
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []  # no temporary left behind
    assert main(["yaw-walk", "--amplitudes-m", "0.01", "--seconds", "20"]) == 0
    assert "| 0.01 |" in capsys.readouterr().out
    # the reference's switches reach the reference and are stated in the table and the JSON
    assert main(["rao", "--omegas", "1", "--headings-deg", "180", "--seconds", "20", "--no-heave-pitch-viscous",
                 "--surge-sway-viscous", "--json", str(out)]) == 0
    assert ("reference: BEM + the model's linear viscous damping K_p, X_u and Y_v (relative to the water at the CG)."
            in capsys.readouterr().out)
    data = json.loads(out.read_text())
    assert not data["heave_pitch_viscous_damping_in_reference"] and data["surge_sway_viscous_damping_in_reference"]
    # v3's default reference has its manoeuvring damping (the whole linear model); --no-yaw-viscous leaves N_r out
    assert main(["--env-version", "3", "rao", "--omegas", "1", "--headings-deg", "180", "--seconds", "20",
                 "--no-yaw-viscous", "--json", str(out)]) == 0
    assert ("reference: BEM + the model's linear viscous damping K_p, Z_w and M_q, X_u and Y_v (relative to the "
            "water averaged over the waterline)." in capsys.readouterr().out)
    data = json.loads(out.read_text())
    assert data["surge_sway_viscous_damping_in_reference"] and not data["yaw_viscous_damping_in_reference"]
    assert main(["rao", "--omegas", "1", "--headings-deg", "180", "--seconds", "20", "--no-heave-pitch-viscous",
                 "--no-roll-viscous"]) == 0
    assert "reference: BEM alone." in capsys.readouterr().out


def test_v2_answers_head_and_beam_seas_as_the_bem_says():
    """v2 at a = 0.01 m, 60 s: head-sea heave and pitch at 3 and 4.5 rad/s and beam-sea sway and roll at
    2 and 4.5 rad/s within 10 % of the BEM RAO (docs/validation.md: 0.94-1.01); v1 has heave 0.80 and
    1.61, pitch 0.79 and 0.73, roll 1.17 and 1.12, sway 0.86 at 4.5 rad/s there (constant A and B at
    the natural frequencies)."""
    from asv_gym.physics.params import params_for_env_version
    from asv_gym.physics.validate.rao import compare_rao

    p = params_for_env_version(2, drift_reflection_coefficient=0.0)
    cmp = compare_rao(p, [2.0, 3.0, 4.5, 6.0], [90.0, 180.0], 0.01, 60.0)
    assert np.all(cmp.status == 0)
    r = cmp.ratio
    np.testing.assert_allclose(r[1:, 1, 2], 1.0, atol=0.1)  # heave, head seas, 3-6 rad/s
    np.testing.assert_allclose(r[1:, 1, 4], 1.0, atol=0.1)  # pitch
    np.testing.assert_allclose(r[[0, 2], 0, 1], 1.0, atol=0.1)  # sway, beam seas
    np.testing.assert_allclose(r[[0, 2], 0, 3], 1.0, atol=0.1)  # roll


def test_v2_quartering_sway_excess_is_the_sway_damping_on_the_relative_velocity():
    """docs/validation.md, "Diagnosis": v2 at 45 deg, 5 rad/s, a = 0.01 m: the sway is 1.2-1.3 times the
    reference's (BEM + K_p, Z_w, M_q); with the model's Y_v (v - v_water) added to the reference, damping and
    orbital-velocity load, it is 1.00 (measured 1.28 and 1.00 over 120 s)."""
    cmp = compare_rao(P2, [5.0], [45.0], 0.01, 60.0)
    assert np.all(cmp.status == 0)
    assert cmp.ratio[0, 0, 1] > 1.15
    with_yv = bem_rao(P2, [5.0], math.radians(45.0), surge_sway_viscous=True)[0, 1]
    assert abs(cmp.time_domain[0, 0, 1]) / abs(with_yv) == pytest.approx(1.0, abs=0.05)


def test_v3_reference_adds_the_manoeuvring_damping_with_the_waterline_mean_load():
    """v3's X_u, Y_v act on the velocity relative to the waterline mean of the water's, so its default
    reference adds X_u, Y_v and N_r to B and X_u, Y_v's load through that mean: the CG's orbital velocity
    times sin(z) / z, z = k L cos(beta) / 2 (here from the integral, numerically). In long beam waves the
    hull sways with the water either way (within 1 %); v2's default reference adds none of the three."""
    p3 = params_for_env_version(3, drift_reflection_coefficient=0.0)
    t3, t2 = ViscousTerms.of(p3), ViscousTerms.of(P2)
    assert t3.waterline_mean_length_m == pytest.approx(p3.waterline_length_m) and t2.waterline_mean_length_m is None
    assert t3.nr == pytest.approx(p3.mass_matrix_diag[5] / p3.yaw_time_constant_s, rel=1e-12)
    w, beta = 5.0, math.radians(150.0)
    d, xv = viscous_reference_terms(t3, w, beta, p3.draft_m, surge_sway=True, yaw=True)
    np.testing.assert_allclose(np.diag(d), [t3.xu, t3.yv, t3.zw, t3.kp, t3.mq, t3.nr], rtol=1e-12)
    k = w * w / GRAVITY_M_S2
    xs = np.linspace(-0.5, 0.5, 20001) * p3.waterline_length_m
    mean = np.trapezoid(np.exp(-1j * k * xs * math.cos(beta)), xs) / p3.waterline_length_m
    point = w * math.exp(-0.5 * k * p3.draft_m)
    assert abs(mean.imag) < 1e-9 and abs(mean.real) < 0.3  # a wave shorter than the hull
    assert xv[0] == pytest.approx(t3.xu * point * math.cos(beta) * mean.real, rel=1e-6)
    assert xv[1] == pytest.approx(t3.yv * point * math.sin(beta) * mean.real, rel=1e-6)
    explicit = bem_rao(p3, [2.0], math.pi / 4, surge_sway_viscous=True, yaw_viscous=True)
    np.testing.assert_array_equal(bem_rao(p3, [2.0], math.pi / 4), explicit)
    assert not np.allclose(bem_rao(p3, [2.0], math.pi / 4, yaw_viscous=False)[0, 5], explicit[0, 5], rtol=0.05)
    long_beam = bem_rao(p3, [0.5], math.pi / 2)[0, 1] / bem_rao(p3, [0.5], math.pi / 2, surge_sway_viscous=False)[0, 1]
    assert abs(long_beam) == pytest.approx(1.0, abs=0.01)
    np.testing.assert_array_equal(bem_rao(P2, [2.0], math.pi / 4),
                                  bem_rao(P2, [2.0], math.pi / 4, surge_sway_viscous=False, yaw_viscous=False))


def test_v3_meets_the_bem_where_v2_did_not():
    """v3 at a = 0.01 m, 60 s (docs/validation.md, v3: 120 s): quartering-sea sway at 4.5 and 5 rad/s
    (v2 1.11-1.36), head-sea surge at 5 rad/s (v2 0.87-0.91) and quartering-sea yaw at 1 rad/s (v2's
    reference lacked the manoeuvring yaw damping: 0.71) within 10 % of the reference, and quartering-sea
    sway at 6 rad/s (v2 3.3-8.4) within 10 %."""
    p3 = params_for_env_version(3, drift_reflection_coefficient=0.0)
    cmp = compare_rao(p3, [1.0, 4.5, 5.0, 6.0], [45.0, 135.0, 180.0], 0.01, 60.0)
    assert np.all(cmp.status == 0)
    r = cmp.ratio
    np.testing.assert_allclose(r[1:, :2, 1], 1.0, atol=0.1)  # sway, 45 and 135 deg
    np.testing.assert_allclose(r[2, 2, 0], 1.0, atol=0.1)  # surge, head seas, 5 rad/s
    np.testing.assert_allclose(r[0, :2, 5], 1.0, atol=0.1)  # yaw, quartering, 1 rad/s
    assert "X_u and Y_v (relative to the water averaged over the waterline), N_r" in cmp.reference
