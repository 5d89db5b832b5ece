"""Animated episodes for the report: every policy on the same seed, side by side, as one GIF.

``python -m eval --video`` calls ``write_episode_video`` after the evaluation: the episode is
the report's Fig. 5 episode (sea state, trajectory and seed of ``Evaluation.showcase_key`` /
``showcase_episode``), replayed in the single env with ``render_mode="rgb_array"`` (same seed,
same trajectory as in the vector env, bit for bit). Frames are the env's own top view
(``asv_gym.rendering``), one every ``frame_every_s`` of simulated time, panels scaled to
``panel_px`` and labelled with the policy's name. Needs ``imageio`` (the ``video`` extra).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from asv_gym.io import atomic_write

PANEL_PX = 260
FRAME_EVERY_S = 1.0
PLAYBACK_SPEEDUP = 10.0  # 120 s of simulated time play in 12 s


def check_video_support() -> str | None:
    """Why a video cannot be written here, or None."""
    try:
        import imageio.v3  # noqa: F401
    except ImportError:
        return "needs imageio: pip install 'asv-gym[video]' (or pip install imageio)"
    return None


def episode_frames(spec: Any, kwargs: dict[str, Any], sea: Any, trajectory: str, seed: int, episode_s: float,
                   options: dict[str, Any] | None = None, frame_every_s: float = FRAME_EVERY_S,
                   panel_px: int = PANEL_PX) -> list[np.ndarray]:
    """The frames of one episode of ``spec``'s policy (``(panel_px, panel_px, 3)`` uint8 each)."""
    from PIL import Image, ImageDraw

    from asv_gym import ASVTrackingEnv

    env = ASVTrackingEnv(sea_state=sea, trajectory=trajectory, episode_s=episode_s, render_mode="rgb_array",
                         **kwargs)
    policy = spec.build(env)
    obs, _ = env.reset(seed=int(seed), options=dict(options) if options else None)
    every = max(1, int(round(frame_every_s / env.config.control_dt)))
    frames, state, start, k = [], None, True, 0

    def grab() -> None:
        img = Image.fromarray(env.render()).resize((panel_px, panel_px), Image.Resampling.LANCZOS)
        d = ImageDraw.Draw(img)
        d.rectangle((0, panel_px - 16, panel_px, panel_px), fill=(0, 0, 0))
        d.text((4, panel_px - 14), spec.name, fill=(255, 255, 255))
        frames.append(np.asarray(img))

    grab()
    while True:
        action, state = policy.predict(obs[None], state=state, episode_start=np.array([start]), deterministic=True)
        start = False
        obs, _, terminated, truncated, _ = env.step(np.asarray(action, dtype=np.float32).reshape(-1))
        k += 1
        if k % every == 0 or terminated or truncated:
            grab()
        if terminated or truncated:
            break
    env.close()
    return frames


def side_by_side(panels: Sequence[list[np.ndarray]]) -> list[np.ndarray]:
    """One frame per time step with the policies' panels left to right; a policy whose episode
    ended early keeps its last frame."""
    n = max(len(p) for p in panels)
    return [np.concatenate([p[min(i, len(p) - 1)] for p in panels], axis=1) for i in range(n)]


def write_episode_video(ev: Any, specs: Sequence[Any], path: str | Path, task: Any = None,
                        frame_every_s: float = FRAME_EVERY_S, panel_px: int = PANEL_PX) -> Path:
    """Write the side-by-side GIF of the report's Fig. 5 episode for every evaluated policy.

    Written to a temporary name and renamed (atomic); records the seed in ``ev.config``.
    """
    import imageio.v3 as iio

    from .evaluate import task_env_kwargs

    path = Path(path)
    sea, traj = ev.showcase_key
    seed = int(ev.config["seeds"][ev.showcase_episode])
    evaluated = {p["name"] for p in ev.config["policies"]}
    options = dict(task.reset_options) if task is not None and task.reset_options else None
    panels = []
    for spec in specs:
        if spec.name not in evaluated:
            continue
        kw = task_env_kwargs(spec, task)
        panels.append(episode_frames(spec, kw, sea, traj, seed, ev.config["episode_s"], options, frame_every_s,
                                     panel_px))
    frames = side_by_side(panels)
    duration_ms = 1000.0 * frame_every_s / PLAYBACK_SPEEDUP
    atomic_write(path, lambda tmp: iio.imwrite(tmp, np.stack(frames), extension=".gif", duration=duration_ms, loop=0),
                 suffix=".gif")
    ev.config["video_seed"] = seed
    ev.config["video"] = {"file": path.name, "sea_state": sea, "trajectory": traj, "seed": seed,
                          "frame_every_s": frame_every_s, "playback_speedup": PLAYBACK_SPEEDUP}
    return path


__all__ = ["write_episode_video", "episode_frames", "side_by_side", "check_video_support"]
