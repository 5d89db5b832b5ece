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


def test_fine_mesh_and_lid_are_those_of_the_shipped_database():
    """The "fine" resolution gives the panel counts recorded in the shipped database's meta, and the
    internal lid covers the hull's horizontal section at half draft: its area equals the waterplane
    of an independent, twice as fine wetted mesh cut at that height (measured 1.2606 vs 1.2608 m^2;
    dropping one lid strip would lose ~1/80 of it)."""
    from asv_gym.physics.hull.build import LID_DEPTH_FRACTION, RESOLUTIONS, _lid_half
    from asv_gym.physics.hull.geometry import wetted_hull_mesh

    pytest.importorskip("capytaine")
    db = default_database()
    body = make_body(HullShape(), db.draft_m, db.meta["x_cg_hull_frame_m"], db.meta["kg_m"])  # default: fine
    assert db.meta["resolution"] == "fine"
    assert (body.mesh.nb_faces, body.lid_mesh.nb_faces) == (db.meta["panel_count"], db.meta["lid_panel_count"])
    z_lid = (1.0 - LID_DEPTH_FRACTION) * db.draft_m
    res = RESOLUTIONS["fine"]
    lv, lf = _lid_half(HullShape(), z_lid, res["n_lid_stations"], res["n_lid"])
    p = lv[lf]
    lid_area = np.abs(np.cross(p[:, 2] - p[:, 0], p[:, 3] - p[:, 1])[:, 2]).sum()  # 2 halves x 1/2
    v, _ = wetted_hull_mesh(HullShape(), z_lid, 201, 16, half=True)
    top = v[np.isclose(v[:, 2], z_lid)]
    xs = np.unique(top[:, 0])
    half_width = np.array([top[top[:, 0] == x, 1].max() for x in xs])
    assert lid_area == pytest.approx(2 * np.trapezoid(half_width, xs), rel=2e-3)


def test_excitation_headings_are_matched_modulo_a_full_turn_only():
    x = (np.arange(12) + 1j).reshape(1, 2, 6)
    cap = np.array([0.0, math.pi / 2])  # capytaine directions computed: 0 and 90 deg
    # ours 3 pi/2 -> capytaine -3 pi/2, which is pi/2 modulo 2 pi: found
    np.testing.assert_array_equal(to_body_excitation(x, np.array([3 * math.pi / 2]), cap)[0, 0],
                                  S_CAPYTAINE_TO_BODY * np.conj(x[0, 1]))
    # ours pi -> capytaine pi: half a turn from 0 is a different direction, not computed
    with pytest.raises(ValueError, match=r"^heading 3\.141592653589793 rad: capytaine direction "
                                         r"3\.141592653589793 rad was not computed$"):
        to_body_excitation(x, np.array([math.pi]), cap)


def test_build_database_validates_its_grids_before_running_capytaine():
    from asv_gym.physics.hull.build import build_database

    pytest.importorskip("capytaine")
    for omega in ([[1.0, 2.0]], [1.0], [2.0, 1.0], [0.0, 1.0]):
        with pytest.raises(ValueError, match=r"^omega_rad_s must be a strictly increasing positive 1-D grid"):
            build_database(omega_rad_s=omega)
    # a valid grid passes that check and reaches the next one
    with pytest.raises(ValueError, match=r"^n_jobs = 3 must be 1 or 2 \(the machine is shared\)$"):
        build_database(omega_rad_s=[1.0, 2.0], n_jobs=3)
    with pytest.raises(ValueError, match=r"^resolution = 'medium' must be one of \['coarse', 'fine'\]$"):
        build_database(resolution="medium")


def test_cli_messages_name_the_flag_and_the_bad_value(tmp_path, capsys):
    out = str(tmp_path / "x.npz")
    for argv, message in (
        (["--mass-kg", "abc"], "argument --mass-kg: --mass-kg must be a number, got 'abc'"),
        (["--kg-m", "-0.2"], "argument --kg-m: --kg-m must be a finite number > 0, got '-0.2'"),
        (["--heading-step-deg", "x"], "argument --heading-step-deg: --heading-step-deg must be a number, got 'x'"),
        # --kg-m and --mass-kg parse: the error is the heading step's
        (["--kg-m", "0.3", "--mass-kg", "60", "--heading-step-deg", "20"],
         "--heading-step-deg 20.0 must divide 360 and be <= 15"),
    ):
        with pytest.raises(SystemExit) as exc:
            main(["build", "--out", out, *argv])
        assert exc.value.code == 2
        assert message in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []
