"""The internal lids (build.LIDS): the surface lid agrees with the lid-free solution, the half-draft one does not;
the v3 database (kayak_hydro_v3.npz) takes its excitation from the surface-lid build. docs/lid.md has the
measurements."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from asv_gym.physics.hull.__main__ import main
from asv_gym.physics.hull.build import (
    DEFAULT_LID,
    LIDS,
    RESOLUTIONS,
    build_database,
    lid_check,
    lid_check_table,
    lid_grid,
    make_body,
)
from asv_gym.physics.hull.database import DEFAULT_DATABASE_PATH, default_database, load_database
from asv_gym.physics.hull.geometry import HullShape

V3_PATH = DEFAULT_DATABASE_PATH.with_name("kayak_hydro_v3.npz")


def _ratios(check: dict) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    lid, free = check["lid"], check["free"]
    x = np.abs(lid["excitation"][..., [2, 4]]) / np.abs(free["excitation"][..., [2, 4]])  # (nw, nb, 2)
    ab = {f"{c}{i + 1}{i + 1}": lid[key][:, i, i] / free[key][:, i, i]
          for c, key in (("A", "added_mass"), ("B", "radiation_damping")) for i in (1, 2, 3, 4)}
    return x, ab


def test_lid_grids():
    assert DEFAULT_LID == "half-draft"  # the default build reproduces kayak_hydro.npz
    assert LIDS["half-draft"]["depth_fraction"] == 0.5
    assert lid_grid("fine", "half-draft") == (0.5, RESOLUTIONS["fine"]["n_lid_stations"], RESOLUTIONS["fine"]["n_lid"])
    assert lid_grid("fine", "surface") == (0.0, 161, 14)
    assert lid_grid("coarse", "surface") == (0.0, 21, 2)
    with pytest.raises(ValueError, match=r"^lid = 'deep' must be one of \['half-draft', 'surface'\]$"):
        lid_grid("fine", "deep")


def test_surface_lid_lies_on_the_free_surface_and_covers_the_waterplane():
    """capytaine frame: z = 0 is the free surface. The lid's area equals the waterplane area of the
    hydrostatics (strip integration, independent of the mesh) within 0.2 % (measured 1.5281 vs 1.5277 m^2
    fine, 1.5267 coarse); its normals point down, into the water below it."""
    pytest.importorskip("capytaine")
    db = default_database()
    for resolution, n_faces in (("coarse", 2 * 20 * 2), ("fine", 2 * 160 * 14)):
        body = make_body(HullShape(), db.draft_m, db.meta["x_cg_hull_frame_m"], db.meta["kg_m"], resolution,
                         lid="surface")
        lid = body.lid_mesh.merged()
        assert lid.nb_faces == n_faces
        np.testing.assert_array_equal(lid.vertices[:, 2], 0.0)
        assert lid.faces_areas.sum() == pytest.approx(db.waterplane_area_m2, rel=2e-3)
        assert np.all(lid.faces_normals[:, 2] < -0.999)
    assert make_body(HullShape(), db.draft_m, db.meta["x_cg_hull_frame_m"], db.meta["kg_m"], "coarse",
                     lid=False).lid_mesh is None


def test_surface_lid_agrees_with_the_lid_free_solution_and_half_draft_lid_does_not():
    """Coarse mesh, 4 rad/s (far below the first irregular frequency, ~15 rad/s): the surface lid changes
    |X3|, |X5| in head and beam seas and the diagonal A, B of sway, heave, roll and pitch by < 3 % (measured
    <= 0.8 %); the half-draft lid of kayak_hydro.npz puts head-sea |X3| 8 % and B33 9.5 % off on this mesh
    (on the fine one, 20 % off in head-sea |X3| at 8 rad/s: docs/lid.md)."""
    cpt = pytest.importorskip("capytaine")
    cpt.set_logging("ERROR")
    x, ab = _ratios(lid_check("coarse", "surface", [4.0], [180.0, 90.0]))
    assert np.all(np.abs(x - 1) < 0.03), x
    for name, r in ab.items():
        assert abs(r[0] - 1) < 0.03, (name, r)
    x, ab = _ratios(lid_check("coarse", "half-draft", [4.0], [180.0, 90.0]))
    assert abs(x[0, 0, 0] - 1) > 0.05, x  # head-sea |X3|
    assert abs(ab["B33"][0] - 1) > 0.05, ab["B33"]


def test_lid_check_table_puts_each_ratio_in_its_cell():
    nw, nb = 2, 3
    free = {"added_mass": np.ones((nw, 6, 6)), "radiation_damping": np.ones((nw, 6, 6)),
            "excitation": np.ones((nw, nb, 6), dtype=complex)}
    lid = {k: v.copy() for k, v in free.items()}
    lid["excitation"][1, 2, 2] = 1.25j  # |X3| ratio 1.25 at the second omega, third heading
    lid["excitation"][0, 1, 4] = -0.5  # |X5| ratio 0.5 at the first omega, second heading
    lid["radiation_damping"][1, 3, 3] = 0.75  # B44
    lid["added_mass"][0, 4, 4] = 1.5  # A55
    check = {"omega": np.array([2.0, 8.0]), "heading": np.radians([180.0, 90.0, 0.0]), "resolution": "coarse",
             "lid_name": "surface", "lid": lid, "free": free}
    lines = lid_check_table(check).splitlines()
    assert lines[2] == ("| omega [rad/s] | \\|X3\\| 180 | \\|X3\\| 90 | \\|X3\\| 0 | \\|X5\\| 180 | \\|X5\\| 90 "
                        "| \\|X5\\| 0 |")
    assert lines[4] == "| 2 | 1.000 | 1.000 | 1.000 | 1.000 | 0.500 | 1.000 |"
    assert lines[5] == "| 8 | 1.000 | 1.000 | 1.250 | 1.000 | 1.000 | 1.000 |"
    assert lines[7] == "| omega [rad/s] | A33 | B33 | A55 | B55 | A22 | B22 | A44 | B44 |"
    assert lines[9] == "| 2 | 1.000 | 1.000 | 1.500 | 1.000 | 1.000 | 1.000 | 1.000 | 1.000 |"
    assert lines[10] == "| 8 | 1.000 | 1.000 | 1.000 | 1.000 | 1.000 | 1.000 | 1.000 | 0.750 |"
    assert lines[-1].endswith(": 0.500")


def test_cli_lid_check_prints_the_ratio_table(capsys):
    cpt = pytest.importorskip("capytaine")
    cpt.set_logging("ERROR")
    assert main(["lid-check", "--resolution", "coarse", "--omegas", "4", "--headings", "180"]) == 0
    out = capsys.readouterr().out
    row = next(line for line in out.splitlines() if line.startswith("| 4 |"))
    x3_head = float(row.split("|")[2])
    assert x3_head == pytest.approx(1.008, abs=0.02)  # measured 1.0080 (surface lid, coarse, head seas)


@pytest.mark.parametrize("argv", [
    ["lid-check", "--lid", "deep"],
    ["lid-check", "--resolution", "medium"],
    ["lid-check", "--omegas", "-1"],
    ["lid-check", "--headings", "nan"],
    ["build", "--out", "{tmp}/x.npz", "--lid", "deep"],
])
def test_cli_lid_bad_input_exits_2(tmp_path, argv):
    argv = [a.format(tmp=tmp_path) for a in argv]
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    assert list(tmp_path.iterdir()) == []


def test_build_database_rejects_an_unknown_lid_before_running_capytaine():
    pytest.importorskip("capytaine")
    with pytest.raises(ValueError, match=r"^lid = 'deep' must be one of"):
        build_database(omega_rad_s=[1.0, 2.0], lid="deep")


# Lid-free fine-mesh solution (same hull mesh, no lid), measured: head-sea (180 deg) |X3| and |X5| at
# 8 rad/s [N/m, N m/m]. kayak_hydro.npz (half-draft lid) is 19.7 % and -10.4 % off them.
LID_FREE_HEAD_8 = {2: 230.29, 4: 358.45}


def test_v3_database_is_the_surface_lid_excitation_with_the_shipped_radiation():
    """v3's database: the diffraction problems of the surface-lid build of the shipped setup, the
    radiation problems of the shipped (half-draft lid) one (``combine_databases``)."""
    v1, v3 = default_database(), load_database(V3_PATH)  # load_database validates (shapes, physics)
    exc = v3.meta["combined"]["excitation_from"]
    assert exc["lid_name"] == "surface" and exc["lid_depth_fraction"] == 0.0
    assert exc["lid_panel_count"] == 2 * 160 * 14
    assert "--lid surface" in exc["build_command"] and "combine" in v3.meta["build_command"]
    assert v3.meta["combined"]["radiation_from"] == v1.meta
    for key in ("mass_kg", "kg_m", "rho_kg_m3", "g_m_s2", "resolution", "panel_count", "capytaine_version",
                "hull_shape", "omega_rad_s", "heading_deg"):
        assert exc[key] == v1.meta[key], key
    for name in ("added_mass", "added_mass_inf", "radiation_damping"):
        np.testing.assert_array_equal(getattr(v3, name), getattr(v1, name))
    assert not np.array_equal(v3.excitation, v1.excitation)
    np.testing.assert_array_equal(v3.omega_rad_s, v1.omega_rad_s)
    np.testing.assert_array_equal(v3.heading_rad, v1.heading_rad)
    for name in ("restoring", "gz_m", "immersed_volume_m3", "displacement_m3", "draft_m"):
        np.testing.assert_array_equal(getattr(v3, name), getattr(v1, name))
    k = int(np.argmin(np.abs(v3.omega_rad_s - 8.0)))
    m = int(np.argmin(np.abs(v3.heading_rad - math.pi)))
    assert v3.omega_rad_s[k] == 8.0 and v3.heading_rad[m] == pytest.approx(math.pi)
    for i, ref in LID_FREE_HEAD_8.items():
        assert abs(v3.excitation[k, m, i]) == pytest.approx(ref, rel=0.03), i
        assert abs(abs(v1.excitation[k, m, i]) / ref - 1) > 0.08, i  # the defect v3 fixes
    assert Path(V3_PATH).stat().st_size < 1 << 20


def test_cli_build_passes_the_lid_to_build_database(tmp_path, monkeypatch):
    import asv_gym.physics.hull.build as build

    seen = []

    def fake(**kwargs):
        seen.append(kwargs["lid"])
        raise ValueError("stop here")

    monkeypatch.setattr(build, "build_database", fake)
    for argv, lid in ((["--lid", "surface"], "surface"), ([], "half-draft")):
        with pytest.raises(SystemExit) as exc:
            main(["build", "--out", str(tmp_path / "x.npz"), *argv])
        assert exc.value.code == 2 and seen[-1] == lid
    assert list(tmp_path.iterdir()) == []


def test_combine_takes_radiation_from_one_and_excitation_from_the_other(tmp_path):
    """``combine_databases`` / ``python -m asv_gym.physics.hull combine``: A, A(inf), B of the first, X and
    its Froude-Krylov part of the second; two hulls (any grid or hydrostatic field different) are refused
    with exit 2 and nothing written."""
    import dataclasses

    from asv_gym.physics.hull.__main__ import main
    from asv_gym.physics.hull.database import combine_databases, save_database

    v1, v3 = default_database(), load_database(V3_PATH)
    rad = dataclasses.replace(v1, added_mass=v1.added_mass * 1.01, added_mass_inf=v1.added_mass_inf * 1.01,
                              radiation_damping=v1.radiation_damping * 1.02)  # radiation of its own
    both = combine_databases(rad, v3)
    for name in ("added_mass", "added_mass_inf", "radiation_damping"):
        np.testing.assert_array_equal(getattr(both, name), getattr(rad, name))
    np.testing.assert_array_equal(both.excitation, v3.excitation)
    np.testing.assert_array_equal(both.froude_krylov, v3.froude_krylov)
    assert not np.array_equal(both.excitation, rad.excitation)
    assert both.meta["combined"]["excitation_from"] == v3.meta and both.meta["mass_kg"] == v1.meta["mass_kg"]
    other = dataclasses.replace(v1, draft_m=v1.draft_m * 1.01)
    with pytest.raises(ValueError, match="draft_m differs"):
        combine_databases(v1, other)
    a, b, out = tmp_path / "a.npz", tmp_path / "b.npz", tmp_path / "out.npz"
    save_database(v1, a)
    save_database(other, b)
    with pytest.raises(SystemExit) as e:
        main(["combine", "--radiation", str(a), "--excitation", str(b), "--out", str(out)])
    assert e.value.code == 2 and not out.exists()
    save_database(rad, a)
    assert main(["combine", "--radiation", str(a), "--excitation", str(V3_PATH), "--out", str(out)]) == 0
    np.testing.assert_array_equal(load_database(out).excitation, v3.excitation)
    np.testing.assert_array_equal(load_database(out).radiation_damping, rad.radiation_damping)
