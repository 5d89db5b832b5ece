"""Hydrostatics by strip integration: exact closed forms on a box, capytaine's hydrostatics on the kayak
mesh (an independent solver: surface integrals over panels), and the properties of GZ and V(s)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from asv_gym.physics.hull.geometry import HullShape, closed_hull_mesh, wetted_hull_mesh
from asv_gym.physics.hull.hydrostatics import (
    box_sections,
    chine_emergence_angle_rad,
    compute_hydrostatics,
    gz_curve,
    hull_sections,
    immersed_volume,
    immersion_curve,
    righting_arm,
    vanishing_angle_rad,
    waterline_for_volume,
)
from asv_gym.physics.params import GRAVITY_M_S2, RHO_WATER_KG_M3

RG = RHO_WATER_KG_M3 * GRAVITY_M_S2


@pytest.fixture(scope="module")
def shape() -> HullShape:
    return HullShape()


@pytest.fixture(scope="module")
def sections(shape):
    # 201 stations x 48 girth points: draft, A_wp and GM_T within 0.03 % of a 401 x 64 grid (measured),
    # fast enough for the tests.
    return hull_sections(shape, 201, 48)


@pytest.fixture(scope="module")
def hs(sections):
    return compute_hydrostatics(sections)


# --- box hull: every quantity has a closed form and the polygon/trapezoid integration is exact ---
L, B, D, T, KG = 4.0, 0.6, 0.3, 0.05, 0.2


@pytest.fixture(scope="module")
def box():
    sec = box_sections(L, B, D)
    return sec, compute_hydrostatics(sec, mass_kg=RHO_WATER_KG_M3 * L * B * T, kg_m=KG)


def test_box_closed_forms(box):
    _, h = box
    # exact to rounding: straight edges and constant sections are integrated exactly
    assert h.draft_m == pytest.approx(T, rel=1e-9)
    assert h.waterplane_area_m2 == pytest.approx(L * B, rel=1e-12)
    assert h.kb_m == pytest.approx(T / 2, rel=1e-9)
    assert h.bm_t_m == pytest.approx(B**2 / (12 * T), rel=1e-9)
    assert h.bm_l_m == pytest.approx(L**2 / (12 * T), rel=1e-9)
    assert h.gm_t_m == pytest.approx(T / 2 + B**2 / (12 * T) - KG, rel=1e-9)
    V = L * B * T
    C = h.restoring
    assert C[2, 2] == pytest.approx(RG * L * B, rel=1e-12)
    assert C[3, 3] == pytest.approx(RG * V * (T / 2 + B**2 / (12 * T) - KG), rel=1e-9)
    assert C[4, 4] == pytest.approx(RG * V * (T / 2 + L**2 / (12 * T) - KG), rel=1e-9)
    assert abs(C[2, 4]) < 1e-9 * C[2, 2]  # symmetric fore-aft: centre of flotation at the CG
    np.testing.assert_allclose(h.centre_of_buoyancy_m, [0.0, 0.0, KG - T / 2], atol=1e-12)


@pytest.mark.parametrize("phi_deg", [2.0, 5.0, 9.0])
def test_box_wall_sided_gz(box, phi_deg):
    # Wall-sided formula GZ = sin(phi) (GM + BM tan^2(phi) / 2) is exact for a box until the bottom
    # emerges (tan phi = 2T/B, 9.46 deg here); the polygon clipping is exact, so 1e-9.
    sec, h = box
    phi = math.radians(phi_deg)
    exact = math.sin(phi) * (h.gm_t_m + 0.5 * h.bm_t_m * math.tan(phi) ** 2)
    assert righting_arm(sec, h, phi) == pytest.approx(exact, rel=1e-9)


# --- the kayak ---
def test_displacement_at_draft(sections, hs):
    assert hs.displacement_m3 == pytest.approx(52.0 / RHO_WATER_KG_M3, rel=1e-12)
    vol, _ = immersed_volume(sections, 0.0, hs.draft_m)
    assert vol == pytest.approx(52.0 / RHO_WATER_KG_M3, rel=1e-9)  # root-finder tolerance 1e-12
    assert 0.03 < hs.draft_m < 0.07  # a few cm, docs/sources.md s2 estimated 4.8 cm
    assert 3.5 < hs.waterline_length_m < 4.1


def test_kayak_against_capytaine_hydrostatics(shape, hs):
    cpt = pytest.importorskip("capytaine")
    v, f = wetted_hull_mesh(shape, hs.draft_m, 101, 8)  # the shipped database's resolution
    v = v - np.array([hs.x_cg_hull_m, 0.0, hs.draft_m])
    mesh = cpt.Mesh(v, [list(map(int, x)) for x in f], auto_check=False)
    cog = (0.0, 0.0, hs.kg_m - hs.draft_m)
    body = cpt.FloatingBody(mesh=mesh, dofs=cpt.rigid_body_dofs(rotation_center=cog), center_of_mass=cog,
                            mass=hs.mass_kg)
    cap = body.compute_hydrostatics(rho=RHO_WATER_KG_M3, g=GRAVITY_M_S2)
    # The panels are chords of the curved sections (8 per half girth): they cut ~0.7 % off the volume
    # and BM_T (measured); the waterline vertices lie on the exact curve, so A_wp agrees within 0.1 %.
    assert cap["disp_volume"] == pytest.approx(hs.displacement_m3, rel=0.015)
    assert cap["waterplane_area"] == pytest.approx(hs.waterplane_area_m2, rel=0.002)
    assert cap["transversal_metacentric_radius"] == pytest.approx(hs.bm_t_m, rel=0.015)
    assert cap["longitudinal_metacentric_radius"] == pytest.approx(hs.bm_l_m, rel=0.015)
    assert cap["transversal_metacentric_height"] == pytest.approx(hs.gm_t_m, rel=0.02)
    k = np.asarray(cap["hydrostatic_stiffness"].values)
    s = np.array([1, -1, -1, 1, -1, -1])  # capytaine's frame (y port, z up) -> ours (y starboard, z down)
    k = k * s[:, None] * s[None, :]
    for i, j, rel in ((2, 2, 0.002), (3, 3, 0.02), (4, 4, 0.015), (2, 4, 0.03)):
        assert k[i, j] == pytest.approx(hs.restoring[i, j], rel=rel), (i, j)
    # B below G by KG - KB (our z down: positive); capytaine's z up
    assert -cap["center_of_buoyancy"][2] + cog[2] == pytest.approx(hs.centre_of_buoyancy_m[2], rel=0.01)
    assert cap["center_of_buoyancy"][0] == pytest.approx(0.0, abs=2e-3)  # LCB at the CG by construction
    # ours, relative to G in the body frame: B straight below G, though G is not at mid-length
    assert abs(hs.x_cg_hull_m) > 0.01
    np.testing.assert_allclose(hs.centre_of_buoyancy_m[:2], [0.0, 0.0], atol=1e-12)


def test_large_angle_gz_against_capytaine_closed_mesh(shape, sections, hs):
    # Heel the closed hull mesh by 40 deg, put the waterline where the strips say, clip with capytaine:
    # the immersed volume must be the displacement and the lever of B about G must be GZ.
    cpt = pytest.importorskip("capytaine")
    phi = math.radians(40.0)
    d = waterline_for_volume(sections, phi, hs.displacement_m3)
    v, f = closed_hull_mesh(shape)
    mesh = cpt.Mesh(v, [list(map(int, x)) for x in f], auto_check=False)
    rot = np.array([[1, 0, 0], [0, math.cos(phi), -math.sin(phi)], [0, math.sin(phi), math.cos(phi)]])
    imm = mesh.rotated_with_matrix(rot).translated([0.0, 0.0, -d]).immersed_part()
    g_earth = rot @ np.array([hs.x_cg_hull_m, 0.0, hs.kg_m]) - np.array([0.0, 0.0, d])
    # 61 x 24 facets: volume within ~0.5 % (measured 0.4 %), the lever within 1 %
    assert imm.volume == pytest.approx(hs.displacement_m3, rel=0.01)
    gz_cap = g_earth[1] - imm.center_of_buoyancy[1]  # B to starboard (-y) of G rights the hull
    assert gz_cap == pytest.approx(righting_arm(sections, hs, phi), rel=0.01)


def test_gz_small_angle_slope_and_symmetry(sections, hs):
    phi = math.radians(0.5)
    # wall-sided correction BM tan^2/2 / GM ~ 5e-5 at 0.5 deg; flare/chine changes are smaller still: 0.5 %
    assert righting_arm(sections, hs, phi) / phi == pytest.approx(hs.gm_t_m, rel=0.005)
    assert righting_arm(sections, hs, 0.0) == pytest.approx(0.0, abs=1e-9)
    for deg in (5.0, 30.0, 100.0):
        p = math.radians(deg)
        assert righting_arm(sections, hs, -p) == pytest.approx(-righting_arm(sections, hs, p), abs=1e-9)
    assert abs(righting_arm(sections, hs, math.pi)) < 1e-6  # upside down and symmetric: no lever


def test_gz_curve_shape_and_vanishing_angle(shape, sections, hs):
    heel, gz = gz_curve(sections, hs, np.radians(np.arange(0.0, 181.0, 5.0)))
    assert gz[0] == 0.0
    assert np.all(gz[1:12] > 0)  # positive stability up to 55 deg at least
    k = int(np.argmax(gz))
    assert 10.0 < math.degrees(heel[k]) < 50.0
    vanish = math.degrees(vanishing_angle_rad(heel, gz))
    assert 60.0 < vanish < 110.0
    # the knee of the curve: the chine leaves the water near 9 deg, here 8-12 deg
    chine = math.degrees(chine_emergence_angle_rad(shape, sections, hs))
    assert 8.0 < chine < 12.0


def test_immersion_curve(sections, hs):
    s, v = immersion_curve(sections, hs)
    assert s[0] == pytest.approx(-hs.draft_m) and v[0] == 0.0
    assert np.all(np.diff(v) > 0)
    assert np.interp(0.0, s, v) == pytest.approx(hs.displacement_m3, rel=0.01)  # linear interpolation on 61 pts
    # dV/ds at the waterline = A_wp (a central difference of +-1 mm: curvature error < 1 %)
    ds = 1e-3
    v_up = immersed_volume(sections, 0.0, hs.draft_m + ds)[0]
    v_down = immersed_volume(sections, 0.0, hs.draft_m - ds)[0]
    slope = (v_up - v_down) / (2 * ds)
    assert slope == pytest.approx(hs.waterplane_area_m2, rel=0.01)
    assert s[-1] > 0.2  # deck awash at the lowest deck point, about 0.25 m above the waterline


def test_bad_inputs(sections):
    with pytest.raises(ValueError, match="mass_kg"):
        compute_hydrostatics(sections, mass_kg=-1.0)
    with pytest.raises(ValueError, match="volume"):
        compute_hydrostatics(sections, mass_kg=2000.0)  # more than the closed hull displaces
    with pytest.raises(ValueError, match="deadrise_rad"):
        HullShape(deadrise_rad=1.0)
    with pytest.raises(ValueError, match="beam_max_m"):
        HullShape(beam_max_m=0.0)
