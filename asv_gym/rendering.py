"""Cheap ``rgb_array`` rendering: a top view drawn with Pillow (no matplotlib in the loop).

The frame is centred on the hull: reference path (grey, with the reference point), the
wake (past positions), the hull outline and the thrust vector; insets show the heading
(compass, reference heading in grey) and the last 20 s of wave elevation at the hull.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np
from PIL import Image, ImageDraw

from .envs.core import TrackingCore
from .trajectories import DS_M, R_PSI, R_X, R_Y

SIZE = 400
VIEW_M = 60.0  # width of the view


class TopViewRenderer:
    def __init__(self, size: int = SIZE, view_m: float = VIEW_M) -> None:
        self.size = size
        self.scale = size / view_m
        self.wake: deque[tuple[float, float]] = deque(maxlen=600)
        self.elev: deque[float] = deque(maxlen=200)

    def reset(self, core: TrackingCore, i: int) -> None:
        self.wake.clear()
        self.elev.clear()
        self.record(core, i)

    def record(self, core: TrackingCore, i: int) -> None:
        x, y, _ = core.info_field("position")[i]
        self.wake.append((x, y))
        self.elev.append(core.info_field("wave_elevation")[i])

    def draw(self, core: TrackingCore, i: int) -> np.ndarray:
        cx, cy, _ = core.info_field("position")[i]
        half = self.size / 2

        def px(north: float, east: float) -> tuple[float, float]:
            # screen: east to the right, north up
            return (half + (east - cy) * self.scale, half - (north - cx) * self.scale)

        img = Image.new("RGB", (self.size, self.size), (18, 60, 105))
        d = ImageDraw.Draw(img)
        # reference path near the hull
        s_now = core.arc[i]
        j0 = max(0, int((s_now - 80.0) / DS_M))
        j1 = min(core.ref_len, int((s_now + 80.0) / DS_M))
        pts = [px(core.ref[i, j, R_X], core.ref[i, j, R_Y]) for j in range(j0, j1, 4)]
        if len(pts) > 1:
            d.line(pts, fill=(170, 170, 170), width=2)
        rx, ry = px(*core.info_field("reference_position")[i])
        d.ellipse((rx - 4, ry - 4, rx + 4, ry + 4), outline=(255, 80, 80), width=2)
        if len(self.wake) > 1:
            d.line([px(a, b) for a, b in self.wake], fill=(235, 235, 255), width=1)
        # hull: 4.1 m x 0.71 m pointed outline
        psi = core.info_field("euler")[i, 2]
        c, s = math.cos(psi), math.sin(psi)
        outline = [(2.05, 0.0), (0.8, 0.36), (-2.0, 0.3), (-2.0, -0.3), (0.8, -0.36)]
        hull = [px(cx + c * a - s * b, cy + s * a + c * b) for a, b in outline]
        d.polygon(hull, fill=(230, 60, 40), outline=(255, 255, 255))
        # thrust vector at the stern
        alpha = core.sim.actuator[i, 0]
        sx, sy = cx - 2.0 * c, cy - 2.0 * s
        ln = 3.0 * core.sim.actuator[i, 1]
        d.line([px(sx, sy), px(sx - ln * math.cos(psi + alpha), sy - ln * math.sin(psi + alpha))],
               fill=(255, 220, 0), width=2)
        # heading inset (top left)
        r0, ox, oy = 28, 36, 36
        d.ellipse((ox - r0, oy - r0, ox + r0, oy + r0), outline=(255, 255, 255))
        rpsi = np.interp(s_now, np.arange(core.ref_len) * DS_M, core.ref[i, :, R_PSI])
        for ang, col in ((rpsi, (170, 170, 170)), (psi, (230, 60, 40))):
            d.line([(ox, oy), (ox + r0 * math.sin(ang), oy - r0 * math.cos(ang))], fill=col, width=2)
        # wave elevation inset (bottom)
        if len(self.elev) > 1:
            e = np.asarray(self.elev)
            amp = max(0.2, float(np.abs(e).max()))
            w, h0, y0 = self.size - 20, 40, self.size - 30
            xs = np.linspace(10, 10 + w, len(e))
            d.rectangle((10, y0 - h0 / 2 - 2, 10 + w, y0 + h0 / 2 + 2), outline=(120, 160, 200))
            d.line(list(zip(xs, y0 - e / amp * h0 / 2, strict=True)), fill=(120, 220, 255), width=1)
            d.text((14, y0 - h0 / 2), f"wave elevation +/-{amp:.2f} m", fill=(200, 230, 255))
        error = core.info_field("tracking_error")[i]
        d.text((70, 8), f"t = {core.t[i]:5.1f} s   error = {error:5.2f} m", fill=(255, 255, 255))
        return np.asarray(img)


def import_pygame():
    """pygame, or an ImportError saying which extra installs it."""
    try:
        import pygame
    except ImportError as e:
        raise ImportError("render_mode='human' needs pygame: pip install 'asv-gym[human]' "
                          "(or pip install pygame)") from e
    return pygame


class HumanWindow(TopViewRenderer):
    """The top view in a pygame window, refreshed at every reset and step and paced at ``fps``
    (gymnasium's classic-control convention: ``render_mode="human"`` draws from ``step``)."""

    def __init__(self, fps: int, size: int = SIZE, view_m: float = VIEW_M, caption: str = "asv-gym") -> None:
        super().__init__(size, view_m)
        self.pygame = import_pygame()
        self.fps = fps
        self.caption = caption
        self.window = None
        self.clock = None
        self.closed_by_user = False  # the window's close button: no window for the rest of this env

    def record(self, core: TrackingCore, i: int) -> None:  # reset() records too: both refresh the window
        super().record(core, i)
        self.show(core, i)

    def show(self, core: TrackingCore, i: int) -> None:
        pg = self.pygame
        if self.closed_by_user:
            return
        if self.window is None:
            pg.display.init()
            pg.display.set_caption(self.caption)
            self.window = pg.display.set_mode((self.size, self.size))
            self.clock = pg.time.Clock()
        frame = self.draw(core, i)
        # pygame surfaces are indexed (x, y): transpose the (rows, cols) image
        self.window.blit(pg.surfarray.make_surface(frame.transpose(1, 0, 2)), (0, 0))
        # reading the events keeps the window responsive (the OS marks it hung otherwise)
        if any(ev.type == pg.QUIT for ev in pg.event.get()):
            self.close()
            self.closed_by_user = True
            return
        pg.display.flip()
        self.clock.tick(self.fps)

    def screenshot(self) -> np.ndarray | None:
        """What the window shows now, read back from the display surface (rows, cols, 3)."""
        if self.window is None:
            return None
        return self.pygame.surfarray.array3d(self.pygame.display.get_surface()).transpose(1, 0, 2).copy()

    def close(self) -> None:
        if self.window is not None:
            self.pygame.display.quit()
            self.window = None
