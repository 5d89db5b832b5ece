"""Reference trajectories: continuity, speed, heading and curvature consistency, the documented
shapes, seeding, and the env's use of them."""

from __future__ import annotations

import math

import numpy as np
import pytest

import asv_gym
from asv_gym import ASVTrackingEnv
from asv_gym.trajectories import (
    DS_M,
    HOVER_SPEED_M_S,
    R_KAPPA,
    TRAJECTORY_NAMES,
    check_trajectory_name,
    make_trajectory,
)

U = 1.68  # the env's cruise speed (m/s)
DT = 0.1  # the default control step (s)
DURATION = 200.0
DETERMINISTIC = ("line", "circle", "lawnmower", "figure8")
# heading read by linear interpolation at a curvature jump (a kink of psi) is off by up to
# kappa * ds / 2 (ds = the table cell); away from the jumps it is exact to ~1e-6
KINK_TOL_LM, KINK_TOL_F8 = 0.5 / 15 * DS_M + 1e-6, 0.5 / 25 * DS_M + 1e-6


def _traj(name: str, seed: int = 0, speed: float = U):
    return make_trajectory(name, speed, DURATION, np.random.default_rng(seed))


def _wrap(a):
    return np.arctan2(np.sin(a), np.cos(a))


def test_names_are_the_documented_ones():
    assert TRAJECTORY_NAMES == asv_gym.TRAJECTORY_NAMES == ("line", "circle", "lawnmower", "figure8", "random",
                                                             "hover")


@pytest.mark.parametrize("name", TRAJECTORY_NAMES)
def test_reference_is_continuous_and_moves_at_its_documented_speed(name):
    tr = _traj(name)
    speed = HOVER_SPEED_M_S if name == "hover" else U
    assert tr.speed_m_s == speed
    t = np.arange(0.0, DURATION, DT)
    ref = tr.at(t)
    assert ref["position"].shape == (len(t), 2) and ref["speed"] == pytest.approx(speed)
    assert ref["position"][0] == pytest.approx([0.0, 0.0]) and ref["heading"][0] == 0.0  # origin, heading north
    step = np.hypot(*np.diff(ref["position"], axis=0).T)
    # chord <= arc = U dt, and a chord of a curve with |kappa| <= 1/15 m^-1 is nearly the arc
    assert step.max() <= speed * DT * (1 + 1e-9)
    assert step.min() >= speed * DT * (1 - 1e-4)


@pytest.mark.parametrize("name", TRAJECTORY_NAMES)
def test_heading_points_along_the_motion_and_curvature_is_its_rate(name):
    tr = _traj(name, seed=3)
    t = np.arange(0.0, DURATION, DT)
    ref = tr.at(t)
    d = np.diff(ref["position"], axis=0)
    kmax = np.abs(ref["curvature"]).max()
    # the chord of an arc points along the tangent at its middle, within kappa * ds / 2 (ds: the
    # longer of the control step and the table cell the reference is interpolated over)
    chord_dir = np.arctan2(d[:, 1], d[:, 0])
    mid_heading = tr.at(t[:-1] + DT / 2)["heading"]
    ds = max(tr.speed_m_s * DT, DS_M)
    assert np.abs(_wrap(chord_dir - mid_heading)).max() <= 0.5 * kmax * ds + 1e-9
    assert np.abs(ref["heading"]).max() <= math.pi  # wrapped
    # heading change per metre lies between the curvatures at the two ends, away from the
    # table cells where a piecewise-constant curvature jumps
    rate = np.diff(np.unwrap(ref["heading"])) / (tr.speed_m_s * DT)
    k0, k1 = ref["curvature"][:-1], ref["curvature"][1:]
    jumps = np.flatnonzero(np.abs(np.diff(tr.table[:, R_KAPPA])) > 0.1 * max(kmax, 1e-9)) * DS_M
    s = tr.speed_m_s * t
    near_jump = np.zeros(len(rate), bool)
    for sj in jumps:
        near_jump |= (s[1:] >= sj - DS_M) & (s[:-1] <= sj + 2 * DS_M)
    ok = ~near_jump
    assert ok.mean() > 0.9
    assert (rate[ok] >= np.minimum(k0, k1)[ok] - 1e-4).all() and (rate[ok] <= np.maximum(k0, k1)[ok] + 1e-4).all()
    if name != "line":
        assert kmax > 0
    if name in ("lawnmower", "figure8"):
        assert len(jumps) >= 2
    if name in ("lawnmower", "figure8"):
        return  # jumps: the geometry is checked in test_documented_shapes
    # over whole windows the heading change is the integral of the curvature
    fine = np.arange(0.0, DURATION, DT / 50)
    kf = tr.at(fine)["curvature"]
    turned = np.concatenate([[0.0], np.cumsum(0.5 * (kf[1:] + kf[:-1]))]) * tr.speed_m_s * DT / 50
    psi = np.unwrap(tr.at(fine)["heading"])
    assert np.abs(psi - turned).max() <= 1e-4


def test_documented_shapes():
    t = np.arange(0.0, DURATION, DT)
    line = _traj("line").at(t)
    assert line["position"][:, 1] == pytest.approx(0.0, abs=1e-12)
    assert line["position"][:, 0] == pytest.approx(U * t)
    assert line["curvature"] == pytest.approx(0.0)
    # circle of radius 30 m to starboard: centre 30 m east of the start
    circ = _traj("circle").at(t)
    assert np.hypot(circ["position"][:, 0], circ["position"][:, 1] - 30.0) == pytest.approx(30.0, abs=1e-3)
    assert circ["curvature"] == pytest.approx(1 / 30)
    assert circ["position"][:, 1].min() >= -1e-9  # turns to starboard (east), not port
    # figure eight: two tangent 25 m circles, back at the start heading north after both
    f8 = make_trajectory("figure8", U, 250.0, np.random.default_rng(0))
    period = 2 * 2 * math.pi * 25.0 / U
    end = f8.at(period)
    assert end["position"] == pytest.approx([0.0, 0.0], abs=2e-3) and abs(_wrap(end["heading"])) < KINK_TOL_F8
    half = f8.at(period / 2)  # after the starboard loop
    assert half["position"] == pytest.approx([0.0, 0.0], abs=2e-3)
    assert f8.at(period / 4)["position"][1] == pytest.approx(50.0, abs=1e-3)  # far side of the starboard loop
    assert f8.at(3 * period / 4)["position"][1] == pytest.approx(-50.0, abs=1e-3)  # port loop
    # lawnmower: 80 m legs, 15 m U-turns starboard then port: one period shifts the track 60 m east
    lm = make_trajectory("lawnmower", U, 250.0, np.random.default_rng(0))
    leg_end = lm.at(80.0 / U)
    assert leg_end["position"] == pytest.approx([80.0, 0.0], abs=1e-6) and leg_end["heading"] == pytest.approx(0.0)
    after_turn = lm.at((80.0 + 15 * math.pi) / U)
    assert after_turn["position"] == pytest.approx([80.0, 30.0], abs=2e-3)
    assert abs(_wrap(after_turn["heading"] - math.pi)) < KINK_TOL_LM
    period = 2 * (80.0 + 15 * math.pi) / U
    one_period = lm.at(period)
    assert one_period["position"] == pytest.approx([0.0, 60.0], abs=5e-3) and abs(one_period["heading"]) < KINK_TOL_LM
    # the pattern does not drift or rotate over many periods (legs stay parallel, 60 m apart)
    long_lm = make_trajectory("lawnmower", U, 8 * period, np.random.default_rng(0))
    for k in range(2, 8):
        p = long_lm.at(k * period)
        assert p["position"] == pytest.approx([0.0, 60.0 * k], abs=1e-2) and abs(p["heading"]) < KINK_TOL_LM
        assert long_lm.at(k * period + 40.0 / U)["position"] == pytest.approx([40.0, 60.0 * k], abs=1e-2)
    long_f8 = make_trajectory("figure8", U, 8 * 4 * math.pi * 25 / U, np.random.default_rng(0))
    for k in range(2, 8):
        assert long_f8.at(k * 4 * math.pi * 25 / U)["position"] == pytest.approx([0.0, 0.0], abs=1e-2)


@pytest.mark.parametrize(("name", "kmax"), [("random", 1 / 30), ("hover", 1 / 50)])
def test_seeded_paths_are_bounded_reproducible_and_seed_dependent(name, kmax):
    a, b, c = _traj(name, seed=1), _traj(name, seed=1), _traj(name, seed=2)
    assert np.array_equal(a.table, b.table) and not np.array_equal(a.table, c.table)
    for tr in (a, c):
        k = tr.at(np.arange(0.0, DURATION, DT))["curvature"]
        assert np.abs(k).max() <= kmax + 1e-12 and np.abs(k).max() > 0.3 * kmax


@pytest.mark.parametrize("name", DETERMINISTIC)
def test_deterministic_paths_ignore_the_generator(name):
    assert np.array_equal(_traj(name, seed=1).table, _traj(name, seed=2).table)


def test_unknown_name_and_bad_speed_raise_value_error():
    listing = "valid: line, circle, lawnmower, figure8, random, hover"
    with pytest.raises(ValueError, match=f"unknown trajectory 'spiral'; {listing}"):
        make_trajectory("spiral", U, 10.0, np.random.default_rng(0))
    with pytest.raises(ValueError, match="unknown trajectory 'Line'"):
        check_trajectory_name("Line")
    for bad in (0.0, -1.0, math.nan):
        with pytest.raises(ValueError, match=f"trajectory speed {bad!r}"):
            make_trajectory("line", bad, 10.0, np.random.default_rng(0))


def test_times_past_the_table_hold_the_last_point():
    tr = make_trajectory("line", U, 10.0, np.random.default_rng(0))
    last = tr.at(10_000.0)["position"]
    assert last == pytest.approx([(len(tr.table) - 1) * tr.ds_m, 0.0])
    assert tr.at(-5.0)["position"] == pytest.approx([0.0, 0.0])


@pytest.mark.parametrize("name", DETERMINISTIC)
def test_env_reference_matches_the_trajectory_module(name):
    env = ASVTrackingEnv(trajectory=name, sea_state=2, episode_s=60.0, reference_timing="clock")
    _, info = env.reset(seed=0)
    tr = make_trajectory(name, env.reference_speed_m_s, 60.0, np.random.default_rng(0))
    for _ in range(300):
        obs, _, te, tr_, info = env.step(np.zeros(1, np.float32))
        ref = tr.at(info["time"])
        assert info["reference_position"] == pytest.approx(ref["position"], abs=1e-9)
        assert obs[14] == np.float32(ref["curvature"])
        assert obs[13] == np.float32(tr.speed_m_s)
        if te or tr_:
            break
