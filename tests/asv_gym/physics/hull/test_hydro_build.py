"""A coarse capytaine rebuild reproduces the shipped table; the build CLI rejects bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest

from asv_gym.physics.hull.__main__ import main
from asv_gym.physics.hull.build import make_body, solve, to_body_excitation, to_body_matrix
from asv_gym.physics.hull.database import S_CAPYTAINE_TO_BODY, default_database
from asv_gym.physics.hull.geometry import HullShape
from asv_gym.physics.params import GRAVITY_M_S2, RHO_WATER_KG_M3


def test_frame_conversion():
    s = S_CAPYTAINE_TO_BODY
    m = np.arange(36.0).reshape(6, 6)
    np.testing.assert_array_equal(to_body_matrix(m), np.diag(s) @ m @ np.diag(s))
    # ours beta -> capytaine -beta, complex conjugate (exp(-i w t) -> cos(w t + arg))
    cap_heading = np.array([0.0, math.pi / 2, math.pi, 3 * math.pi / 2])
    x = (np.arange(24) + 1j * np.arange(24)).reshape(1, 4, 6)
    ours = to_body_excitation(x, np.array([math.pi / 2]), cap_heading)
    np.testing.assert_array_equal(ours[0, 0], s * np.conj(x[0, 3]))
    with pytest.raises(ValueError, match="not computed"):
        to_body_excitation(x, np.array([0.1]), cap_heading)


def test_coarse_rebuild_matches_the_shipped_table():
    cpt = pytest.importorskip("capytaine")
    cpt.set_logging("ERROR")
    db = default_database()
    args = (HullShape(), db.draft_m, db.meta["x_cg_hull_frame_m"], db.meta["kg_m"], "coarse")
    body, body_inf = make_body(*args), make_body(*args, lid=False)
    omega = np.array([1.0, 3.0])
    iw = [int(np.argmin(np.abs(db.omega_rad_s - w))) for w in omega]
    assert np.allclose(db.omega_rad_s[iw], omega)
    ours = np.array([math.pi / 2, math.pi])  # beam (toward starboard) and head seas
    ib = [int(np.argmin(np.abs(db.heading_rad - b))) for b in ours]
    cap = np.array([math.pi, 3 * math.pi / 2])
    out = solve(body, omega, cap, RHO_WATER_KG_M3, GRAVITY_M_S2, body_inf=body_inf)
    a = to_body_matrix(out["added_mass"])
    b = to_body_matrix(out["radiation_damping"])
    x = to_body_excitation(out["diffraction"] + out["froude_krylov"], ours, cap)
    # The coarse mesh (180 panels, 3 per half girth) holds ~6 % less volume than the fine one and
    # resolves 3 rad/s waves (6.8 m) well: the dominant coefficients agree within 12 % (measured <= 6 %).
    tol = 0.12
    for k, j in enumerate(iw):
        for i in (1, 2, 4):  # sway, heave, pitch added mass
            assert a[k, i, i] == pytest.approx(db.added_mass[j, i, i], rel=tol), (omega[k], i)
        assert a[k, 3, 3] == pytest.approx(db.added_mass[j, 3, 3], rel=tol)
        assert b[k, 2, 2] == pytest.approx(db.radiation_damping[j, 2, 2], rel=tol)
        for m, i in ((0, 1), (0, 2), (0, 3), (1, 2), (1, 4)):  # beam: sway, heave, roll; head: heave, pitch
            ref = db.excitation[j, ib[m], i]
            assert abs(x[k, m, i] - ref) < tol * abs(ref), (omega[k], ours[m], i)
    assert to_body_matrix(out["added_mass_inf"])[2, 2] == pytest.approx(db.added_mass_inf[2, 2], rel=tol)


@pytest.mark.parametrize("argv", [
    ["build", "--out", "{tmp}/x.npz", "--mass-kg", "-1"],
    ["build", "--out", "{tmp}/x.npz", "--mass-kg", "nan"],
    ["build", "--out", "{tmp}/x.npz", "--heading-step-deg", "20"],
    ["build", "--out", "{tmp}/x.npz", "--heading-step-deg", "7"],
    ["build", "--out", "{tmp}/x.txt"],
    ["build", "--out", "{tmp}/x.npz", "--n-jobs", "4"],
])
def test_cli_bad_input_exits_2_and_writes_nothing(tmp_path, argv):
    argv = [a.format(tmp=tmp_path) for a in argv]
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    assert list(tmp_path.iterdir()) == []


def test_cli_mass_that_sinks_the_hull(tmp_path):
    pytest.importorskip("capytaine")
    with pytest.raises(SystemExit) as exc:
        main(["build", "--out", str(tmp_path / "x.npz"), "--mass-kg", "2000"])
    assert exc.value.code == 2
    assert list(tmp_path.iterdir()) == []


def test_cli_summary(tmp_path, capsys):
    assert main(["summary"]) == 0
    assert "GM_T" in capsys.readouterr().out
    with pytest.raises(SystemExit) as exc:
        main(["summary", str(tmp_path / "missing.npz")])
    assert exc.value.code == 2
