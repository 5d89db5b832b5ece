"""Time-parameterised reference trajectories in the horizontal plane (NED, metres).

Every reference starts at the origin heading north (psi = 0) and moves at a constant
speed U along a path defined by its curvature kappa(s) over arc length s (positive =
turning to starboard), so position, heading, speed and curvature at time t follow from
s = U t. Each path is tabulated once per episode at ``DS_M`` and read by linear
interpolation (exact for lines and arcs to ~ds^2 / 8R, 0.3 mm for R = 25 m).

Names:

* ``"line"``: straight line along the x (north) axis, the paper's Fig. 5 case.
* ``"circle"``: circle of radius 30 m to starboard.
* ``"lawnmower"``: survey pattern: 80 m legs joined by alternating 15 m-radius U-turns.
* ``"figure8"``: figure-eight of two tangent 25 m circles (starboard, then port).
* ``"random"``: seeded smooth path: curvature a sum of three random sinusoids (wavelengths
  40-200 m), |kappa| <= 1/30 m^-1.
* ``"hover"``: station keeping above a moving point, the paper's motivating mission (the
  ASV "hovers" above an AUV): the point moves at ``HOVER_SPEED_M_S`` (1.0 m/s, a slow AUV
  survey speed) along a seeded meandering path, |kappa| <= 1/50 m^-1. It is slower than
  the hull's cruise speed, so in the env's fixed-thrust ``"rudder"`` mode the hull cannot
  hold station in time; use ``"rudder_thrust"``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

TRAJECTORY_NAMES: tuple[str, ...] = ("line", "circle", "lawnmower", "figure8", "random", "hover")
SEEDED_TRAJECTORIES: tuple[str, ...] = ("random", "hover")  # drawn from the episode's generator
DS_M = 0.25
HOVER_SPEED_M_S = 1.0
# columns of a reference table
R_X, R_Y, R_PSI, R_KAPPA = range(4)
LAWNMOWER_LEG_M, LAWNMOWER_RADIUS_M, FIGURE8_RADIUS_M = 80.0, 15.0, 25.0


def check_trajectory_name(name: str) -> str:
    if name not in TRAJECTORY_NAMES:
        raise ValueError(f"unknown trajectory {name!r}; valid: {', '.join(TRAJECTORY_NAMES)}")
    return name


def _curvature(name: str, s: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    if name == "line":
        return np.zeros_like(s)
    if name == "circle":
        return np.full_like(s, 1.0 / 30.0)
    if name == "lawnmower":
        leg, radius = LAWNMOWER_LEG_M, LAWNMOWER_RADIUS_M
        turn = math.pi * radius
        period = 2 * (leg + turn)
        ph = np.mod(s, period)
        k = np.zeros_like(s)
        k[(ph >= leg) & (ph < leg + turn)] = 1.0 / radius
        k[ph >= 2 * leg + turn] = -1.0 / radius
        return k
    if name == "figure8":
        radius = FIGURE8_RADIUS_M
        loop = 2 * math.pi * radius
        return np.where(np.mod(s, 2 * loop) < loop, 1.0 / radius, -1.0 / radius)
    # random and hover: a seeded sum of sinusoids, normalised to the curvature bound
    kmax = 1.0 / 30.0 if name == "random" else 1.0 / 50.0
    wavelengths = rng.uniform(40.0, 200.0, size=3)
    phases = rng.uniform(0.0, 2 * math.pi, size=3)
    amps = rng.uniform(0.3, 1.0, size=3)
    k = sum(a * np.sin(2 * math.pi * s / lam + p) for a, lam, p in zip(amps, wavelengths, phases, strict=True))
    return kmax * k / amps.sum()


def _piecewise_heading(name: str, s: np.ndarray) -> np.ndarray | None:
    """Exact heading (integral of kappa, continuous) of the piecewise-constant paths, None for the others.

    The trapezoid rule over the table smears each curvature jump over one cell, which leaves
    a heading error at every jump (0.017 rad per lawnmower period, accumulating, so the
    legs drift apart from the documented pattern); lines, circles and the smooth seeded
    paths integrate accurately by the trapezoid rule.
    """
    if name == "lawnmower":
        leg, radius = LAWNMOWER_LEG_M, LAWNMOWER_RADIUS_M
        turn = math.pi * radius
        ph = np.mod(s, 2 * (leg + turn))
        return np.select([ph < leg, ph < leg + turn, ph < 2 * leg + turn],
                         [np.zeros_like(ph), (ph - leg) / radius, np.full_like(ph, math.pi)],
                         math.pi - (ph - 2 * leg - turn) / radius)
    if name == "figure8":
        loop = 2 * math.pi * FIGURE8_RADIUS_M
        ph = np.mod(s, 2 * loop)
        return np.where(ph < loop, ph, 2 * loop - ph) / FIGURE8_RADIUS_M
    return None


@dataclass(frozen=True)
class Trajectory:
    """A tabulated reference: ``table`` (L, 4) = [x, y, psi, kappa] at arc lengths i * ds."""

    name: str
    speed_m_s: float
    table: np.ndarray
    ds_m: float = DS_M

    def at(self, t_s: np.ndarray | float) -> dict[str, np.ndarray]:
        """Reference at time(s) t: position (..., 2) m, heading rad, speed m/s, curvature 1/m."""
        t = np.asarray(t_s, dtype=float)
        s = np.clip(self.speed_m_s * t, 0.0, (len(self.table) - 1) * self.ds_m)
        grid = np.arange(len(self.table)) * self.ds_m
        x = np.interp(s, grid, self.table[:, R_X])
        y = np.interp(s, grid, self.table[:, R_Y])
        psi = np.interp(s, grid, self.table[:, R_PSI])
        kappa = np.interp(s, grid, self.table[:, R_KAPPA])
        return {"position": np.stack([x, y], axis=-1), "heading": np.arctan2(np.sin(psi), np.cos(psi)),
                "speed": np.full_like(x, self.speed_m_s), "curvature": kappa}


def make_trajectory(name: str, speed_m_s: float, duration_s: float, rng: np.random.Generator,
                    n_samples: int | None = None) -> Trajectory:
    """Build the named trajectory for ``duration_s`` seconds at ``speed_m_s``.

    ``rng`` is used only by the seeded paths (``random``, ``hover``); ``n_samples`` pads
    the table to a fixed length (the vector env stacks tables). Heading is kept unwrapped
    (continuous) in the table so interpolation never crosses a +/- pi jump.
    """
    check_trajectory_name(name)
    speed = HOVER_SPEED_M_S if name == "hover" else float(speed_m_s)
    if not (speed > 0 and math.isfinite(speed)):
        raise ValueError(f"trajectory speed {speed_m_s!r} m/s must be positive and finite")
    n = int(math.ceil(speed * duration_s / DS_M)) + 2 if n_samples is None else int(n_samples)
    s = np.arange(n) * DS_M
    kappa = _curvature(name, s, rng)
    # heading: integrate kappa (exactly where it jumps, else trapezoid); position: integrate
    # (cos, sin) psi (trapezoid)
    psi = _piecewise_heading(name, s)
    if psi is None:
        psi = np.concatenate([[0.0], np.cumsum(0.5 * (kappa[1:] + kappa[:-1]) * DS_M)])
    c, sn = np.cos(psi), np.sin(psi)
    x = np.concatenate([[0.0], np.cumsum(0.5 * (c[1:] + c[:-1]) * DS_M)])
    y = np.concatenate([[0.0], np.cumsum(0.5 * (sn[1:] + sn[:-1]) * DS_M)])
    table = np.stack([x, y, psi, kappa], axis=1)
    table.setflags(write=False)
    return Trajectory(name, speed, table)
