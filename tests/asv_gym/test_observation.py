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


@pytest.mark.parametrize("shape", [(14,), (2, 3, 25), (), (3, 14)])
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


# ---------------------------------------------------------------------- observation_memory="integral"
def _memory_rollout(env, steps: int = 400):
    obs, _ = env.reset(seed=3)
    trace = [obs]
    for k in range(steps):
        obs, *_ = env.step(np.array([0.3 * math.sin(0.05 * k)], np.float32))
        trace.append(obs)
    return np.array(trace)


def test_integral_memory_is_the_documented_leaky_integral_of_the_cross_track_error():
    from asv_gym.observation import INTEGRAL_BOUND_M_S, INTEGRAL_TIME_CONSTANT_S

    env = ASVTrackingEnv(sea_state=3, observation_memory="integral", current_m_s=0.3)
    assert env.observation_space.shape == (26,)
    o = _memory_rollout(env)
    d = decode_observation(o)
    assert d["preview"].shape == (len(o), 5, 2) and "cross_track_integral" in d
    integ, cross = d["cross_track_integral"].astype(np.float64), d["cross_track_error"].astype(np.float64)
    assert integ[0] == 0.0
    decay = math.exp(-0.1 / INTEGRAL_TIME_CONSTANT_S)
    expected = np.zeros_like(integ)
    for k in range(1, len(o)):
        expected[k] = np.clip(decay * expected[k - 1] + 0.1 * cross[k], -INTEGRAL_BOUND_M_S, INTEGRAL_BOUND_M_S)
    np.testing.assert_allclose(integ, expected, rtol=2e-5, atol=1e-4)  # float32 storage
    assert np.abs(integ).max() > 5.0  # the episode really integrates something
    # the rest of the observation is the memory-free env's, value for value
    plain = _memory_rollout(ASVTrackingEnv(sea_state=3, current_m_s=0.3))
    np.testing.assert_array_equal(o[:, :-1], plain)


def test_integral_memory_is_clipped_and_restarts_with_the_episode():
    from asv_gym.observation import INTEGRAL_BOUND_M_S

    env = ASVTrackingEnv(sea_state=0, observation_memory="integral", max_distance_m=200.0, episode_s=400.0,
                         current_m_s=0.8, current_direction_rad=math.pi / 2)
    obs, _ = env.reset(seed=0, options={"initial_state": {"cross_track_m": 40.0, "heading_error_rad": 0.0}})
    for _ in range(3000):  # no steering: the offset stays > 10 m, the integral winds up to its bound
        obs, *_ = env.step(np.zeros(1, np.float32))
    assert obs[-1] == pytest.approx(INTEGRAL_BOUND_M_S)
    assert env.observation_space.contains(obs)
    obs, _ = env.reset(seed=1)
    assert obs[-1] == 0.0


def test_integral_memory_in_the_vector_env_equals_the_single_env():
    venv = ASVTrackingVectorEnv(3, sea_state=4, observation_memory="integral")
    obs, _ = venv.reset(seed=10)
    singles = [ASVTrackingEnv(sea_state=4, observation_memory="integral") for _ in range(3)]
    so = [e.reset(seed=10 + i)[0] for i, e in enumerate(singles)]
    for k in range(150):
        a = np.full((3, 1), 0.2 * math.cos(0.03 * k), np.float32)
        obs, *_ = venv.step(a)
        so = [e.step(a[i])[0] for i, e in enumerate(singles)]
    np.testing.assert_array_equal(obs, np.array(so))
    assert np.all(obs[:, -1] != 0.0)


def test_unknown_memory_is_refused():
    with pytest.raises(ValueError, match="observation_memory 'lstm'.*None, 'integral'"):
        ASVTrackingEnv(observation_memory="lstm")
