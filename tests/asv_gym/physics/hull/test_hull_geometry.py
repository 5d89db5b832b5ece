"""The parametric hull: the spec dimensions, watertightness and orientation of the meshes."""

from __future__ import annotations

import math

import numpy as np
import pytest

from asv_gym.physics.hull.geometry import (
    HullShape,
    closed_hull_mesh,
    face_centres,
    face_normals,
    waterline_ends_m,
    wetted_hull_mesh,
)


def _area_vector(v, f):
    p = v[f]
    return 0.5 * np.cross(p[:, 2] - p[:, 0], p[:, 3] - p[:, 1])


def test_dimensions_match_the_spec():
    s = HullShape()
    v, f = closed_hull_mesh(s)
    ext = v.max(axis=0) - v.min(axis=0)
    assert ext[0] == pytest.approx(4.1, abs=1e-9)  # Prowler 13: 4.1 m overall
    assert ext[1] == pytest.approx(0.71, abs=1e-9)  # 0.71 m max beam
    assert v[:, 2].min() == pytest.approx(0.0, abs=1e-12)  # baseline at the keel


def test_closed_hull_is_watertight_and_outward():
    v, f = closed_hull_mesh(HullShape())
    # Closed surface: the vector area sums to zero (divergence theorem), and every edge is shared by two faces.
    assert np.linalg.norm(_area_vector(v, f).sum(axis=0)) < 1e-10
    edges = {}
    for face in f:
        u = list(dict.fromkeys(face.tolist()))
        for a, b in zip(u, u[1:] + u[:1], strict=True):
            edges[(min(a, b), max(a, b))] = edges.get((min(a, b), max(a, b)), 0) + 1
    assert set(edges.values()) == {2}
    # outward normals: the divergence-theorem volume is positive
    vol = np.sum(face_centres(v, f)[:, 2] * _area_vector(v, f)[:, 2])
    assert vol > 0.4


def test_wetted_mesh_open_at_waterline_and_outward():
    s = HullShape()
    draft = 0.045
    v, f = wetted_hull_mesh(s, draft, 41, 6)
    assert v[:, 2].max() == pytest.approx(draft, abs=1e-12)  # nothing above the waterline
    c, n = face_centres(v, f), face_normals(v, f)
    assert np.all(c[:, 2] < draft)  # no lid panel on z = draft
    # outward: bottom panels point down, side panels away from the centre line
    bottom = c[:, 2] < 0.2 * draft
    assert np.all(n[bottom, 2] < 0)
    side = ~bottom & (np.abs(c[:, 1]) > 0.1)
    assert np.all(n[side, 1] * c[side, 1] > 0)
    half_v, half_f = wetted_hull_mesh(s, draft, 41, 6, half=True)
    assert half_v[:, 1].min() >= -1e-12 and len(half_f) * 2 == len(f)
    # Gauss: the wetted surface and the waterplane close the volume, so the wetted panels' area
    # vectors sum to minus the waterplane's (0, 0, A_wp); A_wp from the waterline vertices alone
    top = v[np.isclose(v[:, 2], draft)]
    xs = np.unique(top[:, 0])
    a_wp = np.trapezoid([2 * top[top[:, 0] == x, 1].max() for x in xs], xs)
    np.testing.assert_allclose(_area_vector(v, f).sum(axis=0), [0.0, 0.0, -a_wp], atol=1e-9)
    assert np.all(np.linalg.norm(_area_vector(v, f), axis=1) > 1e-8)  # no degenerate panel
    # the port half: outward too, and half of the waterplane's area vector (its x and z parts)
    hc, hn = face_centres(half_v, half_f), face_normals(half_v, half_f)
    hb = hc[:, 2] < 0.2 * draft
    assert np.all(hn[hb, 2] < 0) and np.all(hn[~hb & (hc[:, 1] > 0.1), 1] > 0)
    hsum = _area_vector(half_v, half_f).sum(axis=0)
    assert hsum[0] == pytest.approx(0.0, abs=1e-9) and hsum[2] == pytest.approx(-a_wp / 2, rel=1e-9)
    x_aft, x_fwd = waterline_ends_m(s, draft)
    assert v[:, 0].min() == pytest.approx(x_aft) and v[:, 0].max() == pytest.approx(x_fwd)


# ------------------------------------------------------------------ parameter validation, at each boundary
HALF = 2.05  # half the default 4.1 m length


@pytest.mark.parametrize("field,value,message", [
    ("beam_max_m", float("nan"), r"^HullShape\.beam_max_m = nan must be a finite number$"),
    ("depth_m", "0.3", r"^HullShape\.depth_m = '0\.3' must be a finite number$"),
    ("length_overall_m", 0.0, r"^HullShape\.length_overall_m = 0\.0 must be > 0$"),
    ("chine_radius_m", -0.01, r"^HullShape\.chine_radius_m = -0\.01 must be > 0$"),
    ("end_chine_radius_m", 0.0, r"^HullShape\.end_chine_radius_m = 0\.0 must be > 0$"),
    ("stern_planform_exponent", 0.0, r"^HullShape\.stern_planform_exponent = 0\.0 must be > 0$"),
    ("bow_rocker_m", -0.01, r"^HullShape\.bow_rocker_m = -0\.01 must be in \[0, tip deck height\)$"),
    ("stern_rocker_m", 0.32, r"^HullShape\.stern_rocker_m = 0\.32 must be in \[0, tip deck height\)$"),
    ("x_max_beam_m", -HALF, r"^HullShape\.x_max_beam_m = -2\.05 must be in \(-2\.05, 2\.05\)$"),
    ("x_max_beam_m", HALF, r"^HullShape\.x_max_beam_m = 2\.05 must be in \(-2\.05, 2\.05\)$"),
    ("bow_rocker_start_m", -0.2, r"^HullShape\.bow_rocker_start_m = -0\.2 must be in \[x_max_beam_m, 2\.05\)$"),
    ("bow_rocker_start_m", HALF, r"^HullShape\.bow_rocker_start_m = 2\.05 must be in \[x_max_beam_m, 2\.05\)$"),
    ("stern_rocker_start_m", -HALF, r"^HullShape\.stern_rocker_start_m = -2\.05 must be in \(-2\.05, x_max_beam_m\]$"),
    ("stern_rocker_start_m", -0.1, r"^HullShape\.stern_rocker_start_m = -0\.1 must be in \(-2\.05, x_max_beam_m\]$"),
    ("deadrise_rad", -0.01, r"^HullShape\.deadrise_rad = -0\.01 must be in \[0, pi/4\)$"),
    ("end_flare_rad", math.pi / 4, r"^HullShape\.end_flare_rad = 0\.785\d+ must be in \[0, pi/4\)$"),
    ("bow_v_fraction", 1.01, r"^HullShape\.bow_v_fraction = 1\.01 must be in \[0, 1\]$"),
    ("stern_v_fraction", -0.01, r"^HullShape\.stern_v_fraction = -0\.01 must be in \[0, 1\]$"),
])
def test_hull_shape_rejects_each_bad_parameter_by_name_and_range(field, value, message) -> None:
    with pytest.raises(ValueError, match=message):
        HullShape(**{field: value})


@pytest.mark.parametrize("kwargs", [
    {"bow_rocker_m": 0.0, "stern_rocker_m": 0.0},  # closed ends of the ranges
    {"stern_rocker_m": 0.3199},
    {"bow_rocker_start_m": -0.15, "stern_rocker_start_m": -0.15},  # both at x_max_beam_m
    {"deadrise_rad": 0.0, "end_flare_rad": 0.0},
    {"bow_v_fraction": 0.0, "stern_v_fraction": 1.0},
    {"x_max_beam_m": -1.4, "stern_rocker_start_m": -1.5},
])
def test_hull_shape_accepts_the_closed_ends_of_each_range(kwargs) -> None:
    s = HullShape(**kwargs)
    assert all(getattr(s, k) == v for k, v in kwargs.items())
