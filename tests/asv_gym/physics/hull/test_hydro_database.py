"""The shipped hydrodynamic database: grids, physical limits and symmetries of the BEM coefficients."""

from __future__ import annotations

import math

import numpy as np
import pytest

from asv_gym.physics.hull.database import DEFAULT_DATABASE_PATH, default_database
from asv_gym.physics.hull.geometry import HullShape
from asv_gym.physics.hull.hydrostatics import compute_hydrostatics, hull_sections
from asv_gym.physics.params import GRAVITY_M_S2, RHO_WATER_KG_M3

RG = RHO_WATER_KG_M3 * GRAVITY_M_S2
# capytaine's round-off floor on the moments: a heading-independent 0.015 N m yaw moment at 0.2 rad/s
# (1e-6 of the heave force) where symmetry demands zero; absolute tolerances below sit above it.
ABS_FLOOR = 0.05


@pytest.fixture(scope="module")
def db():
    return default_database()


def _wave_displacement(beta: np.ndarray, k: float) -> np.ndarray:
    """Per unit amplitude, the hull attitude that follows a long wave: heave -1 (z down), roll and pitch the slope.

    zeta = a cos(w t - k (x cos b + y sin b)); roll follows -d zeta/dy -> +i k sin b, pitch +d zeta/dx -> -i k cos b
    (phase convention of database.py: cos(w t + arg X)).
    """
    eta = np.zeros((beta.size, 6), dtype=complex)
    eta[:, 2] = -1.0
    eta[:, 3] = 1j * k * np.sin(beta)
    eta[:, 4] = -1j * k * np.cos(beta)
    return eta


def test_grids_and_provenance(db):
    assert DEFAULT_DATABASE_PATH.stat().st_size < 1_000_000
    w = db.omega_rad_s
    assert w[0] <= 0.2 + 1e-9 and w[-1] >= 15.0 - 1e-9 and w.size >= 30
    assert np.sum((w >= 1.0) & (w <= 8.0)) >= 20  # denser over the seas' peaks
    assert db.heading_rad[0] == 0.0 and np.degrees(db.heading_rad[1]) <= 15.0 + 1e-9
    for key in ("capytaine_version", "hull_shape", "mass_kg", "kg_m", "panel_count", "omega_rad_s", "date_utc",
                "build_command"):
        assert key in db.meta
    assert HullShape(**db.meta["hull_shape"]) == HullShape()  # the shipped file is the default hull


def test_hydrostatics_fields_match_the_strip_integration(db):
    hs = compute_hydrostatics(hull_sections(HullShape(), 401, 64), db.meta["mass_kg"], db.meta["kg_m"])
    # the build uses the same 401 x 64 strips: equal to round-off
    assert db.draft_m == pytest.approx(hs.draft_m, rel=1e-9)
    assert db.gm_transverse_m == pytest.approx(hs.gm_t_m, rel=1e-9)
    np.testing.assert_allclose(db.restoring, hs.restoring, rtol=1e-9, atol=1e-9)
    assert db.displacement_m3 == pytest.approx(db.meta["mass_kg"] / RHO_WATER_KG_M3, rel=1e-12)


def test_long_wave_heave_excitation(db):
    # w = 0.2 rad/s: wavelength 1.5 km; corrections are k T ~ 2e-4 and the diffraction A33 w^2 ~ 0.2 %: 1 %
    x3 = db.excitation[0, :, 2]
    np.testing.assert_allclose(x3, -RG * db.waterplane_area_m2, rtol=0.01)


def test_long_wave_sway_in_beam_sea(db):
    w = db.omega_rad_s[0]
    k90 = int(np.argmin(np.abs(db.heading_rad - math.pi / 2)))
    fk = db.froude_krylov[0, k90, 1]
    # FK: the displaced mass times the water's acceleration, leading the elevation by 90 deg. The panels
    # (chords of the sections) hold 0.7 % less volume than the strips: 1.5 %.
    assert fk / (1j * RHO_WATER_KG_M3 * db.displacement_m3 * w**2) == pytest.approx(1.0, abs=0.015)
    total = db.excitation[0, k90, 1]
    a22 = db.added_mass[0, 1, 1]
    assert total / (1j * (RHO_WATER_KG_M3 * db.displacement_m3 + a22) * w**2) == pytest.approx(1.0, abs=0.015)


def test_long_wave_froude_krylov_is_the_restoring_of_the_wave_attitude(db):
    # For long waves the FK load is the restoring of a hull displaced to follow the surface:
    # X_FK ~ C eta_wave in heave, roll and pitch (heave-pitch coupling included), for every heading.
    w = db.omega_rad_s[0]
    eta = _wave_displacement(db.heading_rad, w**2 / GRAVITY_M_S2)
    pred = eta @ db.restoring.T
    for i in (2, 3, 4):
        err = np.max(np.abs(db.froude_krylov[0, :, i] - pred[:, i])) / np.max(np.abs(pred[:, i]))
        assert err < 0.01, (i, err)  # measured 0.2 %: mesh volume vs strips
    # total pitch: the diffraction part is O(A55 w^2 k) and negligible (measured 0.15 %)
    err = np.max(np.abs(db.excitation[0, :, 4] - pred[:, 4])) / np.max(np.abs(pred[:, 4]))
    assert err < 0.01
    # total roll in beam sea adds the sway-roll added-mass coupling to the water acceleration: i (k C44 + w^2 A42)
    k90 = int(np.argmin(np.abs(db.heading_rad - math.pi / 2)))
    roll = db.excitation[0, k90, 3]
    expected = 1j * (w**2 / GRAVITY_M_S2 * db.restoring[3, 3] + w**2 * db.added_mass[0, 3, 1])
    assert roll / expected == pytest.approx(1.0, abs=0.03)


def test_head_and_following_seas_excite_no_sway_roll_yaw(db):
    k90 = int(np.argmin(np.abs(db.heading_rad - math.pi / 2)))
    k180 = int(np.argmin(np.abs(db.heading_rad - math.pi)))
    for i in (1, 3, 5):
        scale = np.max(np.abs(db.excitation[:, :, i]), axis=1)  # per frequency
        for k in (0, k180):
            assert np.all(np.abs(db.excitation[:, k, i]) < 1e-3 * scale + ABS_FLOOR), (i, k)
        assert np.all(np.abs(db.excitation[1:, k90, i]) > 0)  # and beam seas do excite them


def test_port_starboard_mirror(db):
    # X_i(-beta) = s_i X_i(beta): surge, heave, pitch even; sway, roll, yaw odd. The mesh is exactly
    # symmetric, so the error is the solver's round-off (measured < 2.3e-3 of the per-frequency maximum).
    s = np.array([1, -1, 1, -1, 1, -1])
    nb = db.n_heading
    mirror = [(-k) % nb for k in range(nb)]
    for i in range(6):
        scale = np.max(np.abs(db.excitation[:, :, i]), axis=1, keepdims=True)
        err = np.abs(db.excitation[:, mirror, i] - s[i] * db.excitation[:, :, i])
        assert np.all(err < 5e-3 * scale + ABS_FLOOR), i


def test_added_mass_symmetric_positive_definite_and_damping_positive(db):
    for a in (*db.added_mass, db.added_mass_inf):
        d = np.sqrt(np.abs(np.outer(np.diag(a), np.diag(a))))
        # a constant-panel BEM is not exactly symmetric off the diagonal; measured <= 3.5 % of sqrt(A_ii A_jj)
        assert np.all(np.abs(a - a.T) <= 0.06 * d + 1e-6)
        assert np.linalg.eigvalsh(0.5 * (a + a.T)).min() > 0
    diag_b = np.diagonal(db.radiation_damping, axis1=1, axis2=2)
    assert np.all(diag_b >= -1e-9 * np.max(diag_b))
    # heave damping vanishes at both ends of the spectrum and peaks in between (a wave-making hull)
    b33 = diag_b[:, 2]
    assert b33[0] < 0.01 * b33.max() and 1.0 < db.omega_rad_s[np.argmax(b33)] < 10.0


def test_short_waves_excite_heave_much_less(db):
    # Wavelength 2 pi g / w^2 < 4.1 m (the hull length) for w > 3.9 rad/s. At 8 rad/s (0.96 m) the
    # pressure averages out along the hull in head/following and oblique seas (measured <= 0.08 of the
    # long-wave force within 45 deg of them), but not in beam sea, where the crest runs along a 0.62 m
    # waterline beam: that needs waves shorter than the beam, 15 rad/s (0.27 m: measured <= 0.12).
    long = np.abs(db.excitation[0, :, 2])
    k8 = int(np.argmin(np.abs(db.omega_rad_s - 8.0)))
    near_axis = np.abs(np.cos(db.heading_rad)) >= math.cos(math.radians(45.0)) - 1e-9
    assert np.all(np.abs(db.excitation[k8, near_axis, 2]) < 0.1 * long[near_axis])
    assert np.all(np.abs(db.excitation[-1, :, 2]) < 0.2 * long)
    # and in head sea heave excitation falls monotonically up to the first cancellation (wavelength ~ L_wl, 4.1 rad/s)
    k180 = int(np.argmin(np.abs(db.heading_rad - math.pi)))
    assert np.all(np.diff(np.abs(db.excitation[:, k180, 2])[: int(np.argmin(np.abs(db.omega_rad_s - 4.0)))]) < 0)
