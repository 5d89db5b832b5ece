"""Video: gymnasium's ``RecordVideo`` on the env and on a task env writes a real mp4 whose frame
count is read back with imageio's ffmpeg plugin."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.wrappers import RecordVideo

import asv_gym  # noqa: F401  (registers the env ids)

pytest.importorskip("moviepy")
pytest.importorskip("imageio_ffmpeg")
iio = pytest.importorskip("imageio.v3")


def _mp4_frames(path) -> list[np.ndarray]:
    return list(iio.imiter(path, plugin="FFMPEG"))


@pytest.mark.parametrize("env_id", ["ASVTracking-v1", "asv_gym/Line-v1"])
def test_record_video_writes_one_frame_per_step_and_the_reset(env_id, tmp_path):
    env = RecordVideo(gym.make(env_id, render_mode="rgb_array", episode_s=2.0), str(tmp_path / "videos"),
                      episode_trigger=lambda _: True, name_prefix="asv", disable_logger=True)
    env.reset(seed=3)
    steps, done = 0, False
    while not done:
        _, _, terminated, truncated, _ = env.step(np.zeros(env.action_space.shape, np.float32))
        steps += 1
        done = terminated or truncated
    env.close()
    assert steps == 20  # 2 s at control_dt 0.1
    files = sorted((tmp_path / "videos").glob("*.mp4"))
    assert [f.name for f in files] == ["asv-episode-0.mp4"]
    frames = _mp4_frames(files[0])
    assert len(frames) == steps + 1
    assert frames[0].shape == (400, 400, 3)
    assert iio.immeta(files[0], plugin="FFMPEG")["fps"] == 10  # the env's render_fps: real time
    # the frames are the env's top view (sea blue), not black
    assert np.abs(frames[-1].reshape(-1, 3).mean(axis=0) - [18, 60, 105]).max() < 25
