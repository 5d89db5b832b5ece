"""The draws of an episode: sea, reference, initial condition, current and wind, actuator faults.

``EpisodeSampler.draw`` takes every random number of a vehicle's reset from the generator, in a
fixed order (so the single and the vector env agree, and a feature that is off leaves every
earlier draw unchanged): sea-state choice, trajectory choice, sea realisation, reference,
initial condition, current and wind (four uniforms), actuator faults (three). The sensors draw
last of all, after it (``TrackingCore.reset_vehicle``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..physics.kinematics import wrap_angle_rad
from ..physics.sea.states import SeaRealisation, sample_sea
from ..physics.sea.wind import wind_of_the_sea
from ..trajectories import R_PSI, R_X, R_Y, SEEDED_TRAJECTORIES, check_trajectory_name, make_trajectory
from .config import ACTUATOR_FAULTS, TrackingConfig, canonical_sea_state, check_initial_state, check_wave_direction

SCENARIOS = ("paper",)
RESET_OPTIONS = ("sea_state", "trajectory", "initial_state", "scenario", "wave_direction_rad")


@dataclass(frozen=True)
class Episode:
    """One vehicle's drawn episode: ``environment`` holds current and wind (speeds, directions),
    ``faults`` the drawn ``ACTUATOR_FAULTS``; ``arc_m`` is the reference point's start."""

    sea: SeaRealisation
    trajectory: str
    table: np.ndarray
    speed_m_s: float
    state: np.ndarray
    arc_m: float
    environment: dict[str, float]
    faults: dict[str, float]


class EpisodeSampler:
    """Draws episodes of one config; deterministic reference paths are built once and kept."""

    def __init__(self, config: TrackingConfig, u_ref: float, horizon_s: float, ref_len: int) -> None:
        self.cfg = config
        self.u_ref = u_ref
        self.horizon_s = horizon_s
        self.ref_len = ref_len
        self._traj_cache: dict[str, Any] = {}

    def draw(self, rng: np.random.Generator, options: dict | None = None) -> Episode:
        """Episode from ``rng`` and the ``reset`` options (validated here)."""
        cfg = self.cfg
        if options is not None and not isinstance(options, dict):
            raise TypeError(f"reset options = {options!r} must be a dict with keys of {', '.join(RESET_OPTIONS)} "
                            f"or None, not {type(options).__name__}")
        options = dict(options or {})
        unknown = set(options) - set(RESET_OPTIONS)
        if unknown:
            raise ValueError(f"unknown reset option(s) {sorted(unknown)}; valid: "
                             f"{', '.join(map(repr, RESET_OPTIONS))}")
        sea_choice = (cfg.sea_state[int(rng.integers(len(cfg.sea_state)))]
                      if len(cfg.sea_state) > 1 else cfg.sea_state[0])
        traj_choice = (cfg.trajectory[int(rng.integers(len(cfg.trajectory)))]
                       if len(cfg.trajectory) > 1 else cfg.trajectory[0])
        scenario = options.get("scenario")
        if scenario is not None and scenario not in SCENARIOS:
            raise ValueError(f"unknown scenario {scenario!r}; valid: {', '.join(SCENARIOS)}")
        sea_name = canonical_sea_state(options["sea_state"]) if "sea_state" in options else sea_choice
        traj_name = check_trajectory_name(options.get("trajectory", "line" if scenario == "paper" else traj_choice))
        direction = (check_wave_direction(options["wave_direction_rad"], 'options["wave_direction_rad"]')
                     if "wave_direction_rad" in options else cfg.wave_direction_rad)
        sea = sample_sea(sea_name, rng, cfg.params, direction, cfg.wave_model, cfg.n_wave_components,
                         cfg.wave_spreading_s)
        traj = self._traj_cache.get(traj_name)
        if traj is None:
            traj = make_trajectory(traj_name, self.u_ref, self.horizon_s, rng, n_samples=self.ref_len)
            if traj_name not in SEEDED_TRAJECTORIES:  # deterministic paths are built once
                self._traj_cache[traj_name] = traj
        draws = rng.uniform(-1.0, 1.0, size=3)
        init = {"along_track_m": 2.0 * draws[0], "cross_track_m": 5.0 * draws[1],
                "heading_error_rad": math.pi / 6 * draws[2], "speed_m_s": self.u_ref}
        if scenario == "paper":
            # paper sec. V.A: zeta(0) = [0, 0, pi/18], chi_1(0) = [0, 10, 0] off the x-axis line
            init.update(along_track_m=0.0, cross_track_m=10.0, heading_error_rad=math.pi / 18)
        user = options.get("initial_state")
        init.update(check_initial_state(user if user is not None else {}, cfg.max_distance_m))
        rx, ry, rpsi = traj.table[0, R_X], traj.table[0, R_Y], traj.table[0, R_PSI]
        c, s = math.cos(rpsi), math.sin(rpsi)
        state = np.zeros(12)
        state[0] = rx + c * init["along_track_m"] - s * init["cross_track_m"]
        state[1] = ry + s * init["along_track_m"] + c * init["cross_track_m"]
        state[5] = wrap_angle_rad(rpsi + init["heading_error_rad"])
        state[6] = init["speed_m_s"]
        # hull timing: a start behind the origin is absorbed too (the reference point starts
        # at the hull's projection on the path's straight backward extension, see kernel._ref_at)
        arc = min(0.0, init["along_track_m"]) if cfg.reference_timing == "hull" else 0.0
        # current and wind: drawn after the episode's other draws, so they leave them (and so every
        # episode without them) unchanged; always four uniforms, whatever is configured
        u = rng.uniform(0.0, 1.0, 4)
        (c_lo, c_hi), (w_lo, w_hi) = cfg.current_m_s, cfg.wind_m_s
        environment = {"current_m_s": c_lo + (c_hi - c_lo) * u[0],
                       "current_direction_rad": (cfg.current_direction_rad if cfg.current_direction_rad is not None
                                                 else math.pi * (2.0 * u[1] - 1.0)),
                       "wind_m_s": w_lo + (w_hi - w_lo) * u[2],
                       "wind_direction_rad": (cfg.wind_direction_rad if cfg.wind_direction_rad is not None
                                              else math.pi * (2.0 * u[3] - 1.0))}
        if cfg.wind_from_sea:  # the wind that raised this sea, blowing the way the waves travel
            environment["wind_m_s"] = wind_of_the_sea(sea.hs_m)
            environment["wind_direction_rad"] = math.atan2(-math.sin(sea.direction_rad),
                                                           -math.cos(sea.direction_rad))
        # actuator faults: three more uniforms, last of the episode's draws
        uf = rng.uniform(0.0, 1.0, 3)
        ranges = dict(cfg.actuator_faults)
        faults = {k: (ranges[k][0] + (ranges[k][1] - ranges[k][0]) * uf[j]) if k in ranges else 0.0
                  for j, k in enumerate(ACTUATOR_FAULTS)}
        return Episode(sea=sea, trajectory=traj_name, table=traj.table, speed_m_s=traj.speed_m_s, state=state,
                       arc_m=arc, environment=environment, faults=faults)
