"""Observation layout, bounds, decoder, and what the fields mean geometrically."""

from __future__ import annotations

import math

import numpy as np
import pytest

from asv_gym import OBS_NAMES, ASVTrackingEnv, ASVTrackingVectorEnv, decode_observation
from asv_gym.observation import PREVIEW_BOUND_M, observation_bounds, observation_size


def test_layout_names_and_size():
    assert OBS_NAMES == ("along_track_error", "cross_track_error", "heading_error", "u", "v", "w", "p", "q", "r",
                         "roll", "pitch", "steering_angle", "thrust_fraction", "reference_speed",
                         "reference_curvature")
    for n_preview in (0, 3, 5, 20):
        assert observation_size(n_preview) == 15 + 2 * n_preview
        env = ASVTrackingEnv(n_preview=n_preview)
        assert env.observation_space.shape == (15 + 2 * n_preview,)
        assert env.reset(seed=0)[0].shape == (15 + 2 * n_preview,)


def test_bounds_follow_the_documented_table():
    amax = math.radians(35)
    lo, hi = observation_bounds(50.0, amax, 2)
    assert lo.dtype == hi.dtype == np.float32
    expected_hi = [50, 50, math.pi, 6, 6, 6, 10, 10, 10, math.pi / 2, math.pi / 2, amax, 1, 6, 1] + [200.0] * 4
    expected_lo = [-v for v in expected_hi]
    expected_lo[12] = expected_lo[13] = 0.0  # thrust fraction and reference speed are non-negative
    assert hi == pytest.approx(np.float32(expected_hi)) and lo == pytest.approx(np.float32(expected_lo))
    env = ASVTrackingEnv(max_distance_m=30.0)
    assert env.observation_space.high[0] == 30.0 and env.observation_space.low[1] == -30.0
    assert env.observation_space.high[11] == pytest.approx(env.config.params.max_steering_angle_rad)
    assert env.observation_space.high[11] == pytest.approx(amax, rel=1e-6)
    assert PREVIEW_BOUND_M == 200.0


def test_decode_single_and_batched():
    venv = ASVTrackingVectorEnv(4, n_preview=3, sea_state=3, trajectory="circle")
    obs, _ = venv.reset(seed=0)
    one = decode_observation(obs[2])
    many = decode_observation(obs)
    assert set(one) == {*OBS_NAMES, "preview"}
    for i, name in enumerate(OBS_NAMES):
        assert one[name].shape == () and one[name] == obs[2, i]
        assert many[name].shape == (4,) and np.array_equal(many[name], obs[:, i])
    assert one["preview"].shape == (3, 2) and many["preview"].shape == (4, 3, 2)
    assert np.array_equal(one["preview"].reshape(-1), obs[2, 15:])
    assert np.array_equal(many["preview"][:, 1], obs[:, 17:19])
    empty = decode_observation(np.zeros(15, np.float32))
    assert empty["preview"].shape == (0, 2)


@pytest.mark.parametrize("shape", [(14,), (16,), (24,), (2, 3, 25), (), (3, 16)])
def test_decode_rejects_bad_shapes(shape):
    with pytest.raises(ValueError, match=f"observation of shape {shape!r}".replace("(", r"\(").replace(")", r"\)")):
        decode_observation(np.zeros(shape, np.float32))


@pytest.mark.parametrize(("along", "cross"), [(0.0, 0.0), (2.0, 0.0), (0.0, 3.0), (-1.5, -4.0)])
def test_errors_and_preview_mean_what_the_docs_say(along, cross):
    """Hull on the north-going line, aligned with it, ``along`` ahead and ``cross`` to starboard:
    the preview points are the reference ahead at U * preview_dt * j, in the hull frame (x
    forward, y starboard)."""
    env = ASVTrackingEnv(sea_state=0, trajectory="line", n_preview=4, preview_dt_s=1.5, reference_timing="clock")
    obs, info = env.reset(seed=0, options={"initial_state": {"along_track_m": along, "cross_track_m": cross,
                                                             "heading_error_rad": 0.0}})
    d = decode_observation(obs)
    assert d["along_track_error"] == pytest.approx(along) and d["cross_track_error"] == pytest.approx(cross)
    assert info["position"][:2] == pytest.approx([along, cross])  # NED: starboard of north = east = +y
    u = env.reference_speed_m_s
    expected = np.array([[u * 1.5 * j - along, -cross] for j in range(1, 5)])
    assert d["preview"] == pytest.approx(expected, abs=1e-5)
    assert d["reference_speed"] == pytest.approx(u) and d["reference_curvature"] == 0.0
    assert d["thrust_fraction"] == pytest.approx(env.config.cruise_thrust)
    assert d["steering_angle"] == 0.0 and d["roll"] == 0.0 and d["pitch"] == 0.0


def test_preview_rotates_with_the_hull_and_heading_error_sign():
    env = ASVTrackingEnv(sea_state=0, trajectory="line", n_preview=2, preview_dt_s=2.0)
    obs, info = env.reset(seed=0, options={"initial_state": {"along_track_m": 0.0, "cross_track_m": 0.0,
                                                             "heading_error_rad": math.pi / 2}})
    d = decode_observation(obs)
    # hull heading east (psi = +pi/2): the line's points ahead (north) lie to its port (-y)
    assert d["heading_error"] == pytest.approx(math.pi / 2)
    u = env.reference_speed_m_s
    assert d["preview"] == pytest.approx(np.array([[0.0, -2 * u], [0.0, -4 * u]]), abs=1e-5)


def test_circle_curvature_is_positive_to_starboard():
    env = ASVTrackingEnv(sea_state=0, trajectory="circle")
    obs, _ = env.reset(seed=0, options={"initial_state": {"along_track_m": 0.5}})
    assert decode_observation(obs)["reference_curvature"] == pytest.approx(1 / 30)
    # behind the origin the reference is the path's straight backward extension (hull timing)
    obs, _ = env.reset(seed=0, options={"initial_state": {"along_track_m": -0.5}})
    assert decode_observation(obs)["reference_curvature"] == 0.0


def test_positive_steering_turns_the_hull_to_port():
    env = ASVTrackingEnv(sea_state=0, trajectory="line")
    env.reset(seed=0, options={"initial_state": {"along_track_m": 0.0, "cross_track_m": 0.0,
                                                 "heading_error_rad": 0.0}})
    for _ in range(30):
        obs, *_ = env.step(np.array([1.0], np.float32))
    d = decode_observation(obs)
    assert d["steering_angle"] == pytest.approx(math.radians(35), rel=1e-6)
    assert d["heading_error"] < -0.1 and d["r"] < 0 and d["cross_track_error"] < 0  # turned to port
