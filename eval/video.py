"""Animated episodes for the report: every policy on the same seed, side by side, as a GIF and an mp4.

``python -m eval --video`` calls ``write_episode_video`` after the evaluation: the episode is
the report's Fig. 5 episode (sea state, trajectory and seed of ``Evaluation.showcase_key`` /
``showcase_episode``), replayed in the single env with ``render_mode="rgb_array"`` (same seed,
same trajectory as in the vector env, bit for bit). Frames are the env's own top view
(``asv_gym.rendering``), one every ``frame_every_s`` of simulated time, panels scaled to
``panel_px`` and labelled with the policy's name. The mp4 (H.264, ``MP4_FPS`` frames per second)
plays ``speedup`` times faster than the simulation (``python -m eval --video-speed``; 1 = real time,
a frame per control step); the GIF keeps one frame per simulated second at the same speed-up (a
real-time GIF of every step would be tens of MB). Needs ``imageio`` and ``imageio-ffmpeg`` (the
``video`` extra); without ffmpeg only the GIF is written.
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
MP4_FPS = 10  # the env's render_fps at control_dt 0.1: speed-up 1 shows every step


def check_video_support() -> str | None:
    """Why a video cannot be written here, or None."""
    try:
        import imageio.v3  # noqa: F401
    except ImportError:
        return "needs imageio: pip install 'asv-gym[video]' (or pip install imageio)"
    return None


def check_speedup(speedup: float) -> float:
    """``speedup`` if it is a finite number in [1, 100], else ``ValueError`` naming it and the range."""
    if not isinstance(speedup, (int, float)) or isinstance(speedup, bool) or not 1.0 <= float(speedup) <= 100.0:
        raise ValueError(f"video speed-up {speedup!r} must be a number in [1, 100] (1 = real time)")
    return float(speedup)


def has_mp4() -> bool:
    """imageio's ffmpeg plugin (imageio-ffmpeg ships an ffmpeg binary) is importable."""
    try:
        import imageio_ffmpeg  # noqa: F401
    except ImportError:
        return False
    return True


def write_mp4(path: Path, frames: Sequence[np.ndarray], fps: float) -> None:
    """H.264 / yuv420p (what browsers play) through imageio-ffmpeg's own ffmpeg; the panels have even
    sizes, so no rescaling. ``-f mp4``: the temporary name (``atomic_write``) does not end in .mp4."""
    import imageio_ffmpeg

    h, w = frames[0].shape[:2]
    writer = imageio_ffmpeg.write_frames(str(path), (w, h), fps=fps, codec="libx264", pix_fmt_out="yuv420p",
                                         macro_block_size=2, output_params=["-movflags", "+faststart", "-f", "mp4"])
    writer.send(None)  # start ffmpeg
    try:
        for f in frames:
            writer.send(np.ascontiguousarray(f))
    finally:
        writer.close()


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
                        speedup: float = PLAYBACK_SPEEDUP, panel_px: int = PANEL_PX,
                        mp4: bool | None = None) -> tuple[Path, Path | None]:
    """Write the side-by-side GIF (``path``) and mp4 (``path`` with ``.mp4``; ``mp4`` None: when
    imageio-ffmpeg is installed) of the report's Fig. 5 episode for every evaluated policy.

    Each file is written to a temporary name and renamed (atomic); records the seed in ``ev.config``.
    Returns (gif, mp4 or None).
    """
    import imageio.v3 as iio

    from .evaluate import task_env_kwargs

    path = Path(path)
    speedup = check_speedup(speedup)
    mp4 = has_mp4() if mp4 is None else mp4
    frame_every_s = speedup / MP4_FPS  # simulated seconds per mp4 frame (episode_frames rounds to whole steps)
    gif_every = max(1, int(round(FRAME_EVERY_S / frame_every_s)))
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
    # the GIF: one frame per simulated second (and the last frame, where the episode ends)
    gif = frames[::gif_every] + ([frames[-1]] if (len(frames) - 1) % gif_every else [])
    duration_ms = 1000.0 * gif_every * frame_every_s / speedup
    atomic_write(path, lambda tmp: iio.imwrite(tmp, np.stack(gif), extension=".gif", duration=duration_ms, loop=0),
                 suffix=".gif")
    mp4_path = None
    if mp4:
        mp4_path = path.with_suffix(".mp4")
        atomic_write(mp4_path, lambda tmp: write_mp4(Path(tmp), frames, speedup / frame_every_s), suffix=".mp4")
    ev.config["video_seed"] = seed
    ev.config["video"] = {"file": path.name, "mp4": mp4_path.name if mp4_path else None, "sea_state": sea,
                          "trajectory": traj, "seed": seed, "frame_every_s": frame_every_s,
                          "gif_frame_every_s": gif_every * frame_every_s, "playback_speedup": speedup}
    return path, mp4_path


__all__ = ["write_episode_video", "episode_frames", "side_by_side", "check_video_support", "check_speedup", "write_mp4"]
