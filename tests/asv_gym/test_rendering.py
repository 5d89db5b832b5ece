"""``render_mode="rgb_array"``: a uint8 top view centred on the hull that follows it."""

from __future__ import annotations

import math
import pickle

import gymnasium as gym
import numpy as np
import pytest

from asv_gym import ASVTrackingEnv, ASVTrackingVectorEnv

HULL_RGB = np.array([230, 60, 40])


def _hull_pixels(frame: np.ndarray, window: int = 80) -> np.ndarray:
    """(row, col) of the hull's fill colour in the central window (the compass inset uses it too)."""
    c = frame.shape[0] // 2
    hits = np.argwhere(np.abs(frame[c - window:c + window, c - window:c + window].astype(int) - HULL_RGB).sum(axis=2)
                       < 10)
    return hits + (c - window)


def _start(env, heading_error):
    return env.reset(seed=0, options={"initial_state": {"along_track_m": 0.0, "cross_track_m": 0.0,
                                                        "heading_error_rad": heading_error}})


def test_rgb_array_frame_is_uint8_hwc_and_changes_as_the_hull_moves():
    env = gym.make("asv_gym:ASVTracking-v1", render_mode="rgb_array", trajectory="circle", sea_state=3)
    env.reset(seed=0)
    f0 = env.render()
    assert isinstance(f0, np.ndarray) and f0.dtype == np.uint8 and f0.ndim == 3 and f0.shape[2] == 3
    h, w, _ = f0.shape
    assert (h, w) == (400, 400)
    frames = [f0]
    for _ in range(3):
        for _ in range(20):
            env.step(np.array([0.5], np.float32))
        frames.append(env.render())
    for a, b in zip(frames, frames[1:], strict=False):
        assert a.shape == b.shape and not np.array_equal(a, b)
    # the view is centred on the hull: its pixels stay around the middle
    for f in frames:
        rows, cols = _hull_pixels(f).T
        assert len(rows) > 20
        assert abs(rows.mean() - h / 2) < 15 and abs(cols.mean() - w / 2) < 15


@pytest.mark.parametrize(("heading_error", "long_axis"), [(0.0, "vertical"), (math.pi / 2, "horizontal")])
def test_hull_is_drawn_along_its_heading(heading_error, long_axis):
    # north is up and east is right: heading north -> a vertical hull, heading east -> horizontal
    env = ASVTrackingEnv(render_mode="rgb_array", sea_state=0)
    _start(env, heading_error)
    rows, cols = _hull_pixels(env.render()).T
    extent_v, extent_h = np.ptp(rows), np.ptp(cols)
    assert (extent_v > 2 * extent_h) if long_axis == "vertical" else (extent_h > 2 * extent_v)


def test_render_without_render_mode_returns_none():
    env = ASVTrackingEnv()
    env.reset(seed=0)
    with pytest.warns(UserWarning, match="render_mode"):
        assert env.render() is None
    venv = ASVTrackingVectorEnv(2)
    venv.reset(seed=0)
    assert venv.render() is None


def test_vector_env_renders_one_frame_per_sub_env():
    """gymnasium's VectorEnv convention: a tuple of per-env frames (failed before: one frame, sub-env 0).

    Sub-env i reset with seed s + i is the single env reset with seed s + i, so its frame
    must be that env's frame pixel for pixel, wake included.
    """
    venv = ASVTrackingVectorEnv(3, render_mode="rgb_array", sea_state=0)
    singles = [ASVTrackingEnv(render_mode="rgb_array", sea_state=0) for _ in range(3)]
    venv.reset(seed=4)
    for i, env in enumerate(singles):
        env.reset(seed=4 + i)
    venv.render()
    for env in singles:
        env.render()
    for _ in range(10):
        venv.step(np.full((3, 1), 0.3, np.float32))
        for env in singles:
            env.step(np.full(1, 0.3, np.float32))
    frames = venv.render()
    assert isinstance(frames, tuple) and len(frames) == 3
    for frame, env in zip(frames, singles, strict=True):
        assert frame.dtype == np.uint8 and frame.shape == (400, 400, 3)
        assert np.array_equal(frame, env.render())
    assert not np.array_equal(frames[0], frames[1])  # different seeds, different starts


def test_rendering_env_pickles_and_renders_after():
    env = ASVTrackingEnv(render_mode="rgb_array")
    env.reset(seed=0)
    env.render()
    clone = pickle.loads(pickle.dumps(env))
    clone.step(np.zeros(1, np.float32))
    frame = clone.render()
    assert frame.dtype == np.uint8 and frame.shape == (400, 400, 3)
