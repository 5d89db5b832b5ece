"""``render_mode="human"``: a real pygame window on a real X server (Xvfb), read back from the
X server itself (``xwd -root``), shows the hull and the reference path."""

from __future__ import annotations

import os
import shutil
import subprocess
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import asv_gym  # noqa: F401  (registers the env ids)

pytest.importorskip("pygame")

HULL_RGB = np.array([230, 60, 40])
PATH_RGB = np.array([170, 170, 170])
SEA_RGB = np.array([18, 60, 105])


def _count(img: np.ndarray, rgb: np.ndarray, tol: int = 10) -> int:
    return int((np.abs(img[..., :3].astype(int) - rgb).sum(axis=2) < tol).sum())


def read_xwd(data: bytes) -> np.ndarray:
    """A 24/32 bits-per-pixel TrueColor XWD dump (``xwd -root``) as (rows, cols, 3) uint8."""
    h = np.frombuffer(data[:100], ">u4")
    header_size, width, height, byte_order, bpp, bpl, ncolors = h[0], h[4], h[5], h[7], h[11], h[12], h[19]
    assert bpp in (24, 32), f"expected a TrueColor dump, got {bpp} bits per pixel"
    n = int(bpp) // 8
    start = int(header_size + 12 * ncolors)
    px = np.frombuffer(data[start:start + int(height * bpl)], np.uint8).reshape(int(height), int(bpl))
    px = px[:, :n * int(width)].reshape(int(height), int(width), n)
    return px[..., [2, 1, 0]] if byte_order == 0 else px[..., [n - 3, n - 2, n - 1]]  # LSB first: B G R (X)


@pytest.fixture
def xvfb(monkeypatch):
    if shutil.which("Xvfb") is None or shutil.which("xwd") is None:
        pytest.skip("needs Xvfb and xwd (apt-get install xvfb x11-apps)")
    r, w = os.pipe()
    proc = subprocess.Popen(["Xvfb", "-displayfd", str(w), "-screen", "0", "640x480x24", "-nolisten", "tcp",
                             "-noreset"],  # no server reset when the window (the last client) closes
                            pass_fds=(w,), stderr=subprocess.DEVNULL)
    os.close(w)
    with os.fdopen(r) as f:
        display = ":" + f.readline().strip()
    monkeypatch.setenv("DISPLAY", display)
    monkeypatch.setenv("SDL_VIDEODRIVER", "x11")  # no silent fall-back to the offscreen driver
    yield display
    import pygame
    pygame.display.quit()  # before the server goes: Xlib exits the process on a lost connection
    proc.terminate()
    proc.wait(10)


def test_human_window_shows_hull_and_path_on_the_x_server(xvfb, tmp_path):
    env = gym.make("ASVTracking-v1", render_mode="human", trajectory="line", sea_state=3, episode_s=10.0)
    window = env.unwrapped._renderer
    env.reset(seed=0)
    assert env.render() is None  # human mode draws from step, as classic control does
    t0 = time.perf_counter()
    for _ in range(10):
        env.step(np.zeros(1, np.float32))
    elapsed = time.perf_counter() - t0
    # paced at render_fps (10 frames per simulated second): 10 steps take about 1 s of wall time
    assert env.metadata["render_fps"] == 10 and elapsed > 0.8
    assert window.pygame.display.get_driver() == "x11"
    surface = window.screenshot()
    dump = subprocess.run(["xwd", "-root", "-silent", "-display", xvfb], check=True, capture_output=True).stdout
    screen = read_xwd(dump)
    from PIL import Image
    Image.fromarray(screen).save(Path(os.environ.get("ASV_SCREENSHOT_DIR", tmp_path)) / "human_window.png")
    # the window (400 x 400) is on the root window and shows what the env drew
    assert _count(screen, SEA_RGB) > 100_000
    assert _count(screen, HULL_RGB) > 30 and _count(screen, PATH_RGB) > 100
    assert _count(surface, HULL_RGB) > 30 and _count(surface, PATH_RGB) > 100
    env.close()
    assert window.window is None
    # closed: the window is gone from the X server
    screen = read_xwd(subprocess.run(["xwd", "-root", "-silent", "-display", xvfb], check=True,
                                     capture_output=True).stdout)
    assert _count(screen, HULL_RGB) == 0


def test_human_mode_without_pygame_names_the_extra(monkeypatch):
    import sys
    monkeypatch.setitem(sys.modules, "pygame", None)  # import pygame raises ImportError
    with pytest.raises(ImportError, match=r"asv-gym\[human\]"):
        gym.make("ASVTracking-v1", render_mode="human")


def test_task_env_accepts_human_mode(xvfb):
    env = gym.make("asv_gym/Line-v1", render_mode="human")
    assert env.unwrapped.render_mode == "human"
    env.reset(seed=1)
    env.step(np.zeros(1, np.float32))
    assert _count(env.unwrapped._renderer.screenshot(), HULL_RGB) > 30
    env.close()
