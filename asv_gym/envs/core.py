"""Env logic shared by the single env and the native vector env (N vehicles at once).

``TrackingCore`` owns one ``BatchSimulator`` and the per-vehicle references, and turns
the simulator's state into observations, rewards, terminations and infos with one
compiled call (``_observe_kernel``), so the single env (N = 1) and the vector env share
every line of it and the hot path has no Python loop over vehicles.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numba import njit

from ..observation import (
    N_BASE_OBS,
    O_ALONG,
    O_ALPHA,
    O_CROSS,
    O_HEADING,
    O_P,
    O_PITCH,
    O_Q,
    O_R,
    O_REF_KAPPA,
    O_REF_SPEED,
    O_ROLL,
    O_THRUST,
    O_U,
    O_V,
    O_W,
    PREVIEW_BOUND_M,
    observation_bounds,
    observation_size,
)
from ..physics.kinematics import rotation_body_to_ned
from ..physics.params import KayakParams
from ..physics.sea_states import SeaRealisation, get_sea_state, sample_sea
from ..physics.simulator import BatchSimulator
from ..trajectories import DS_M, HOVER_SPEED_M_S, R_PSI, R_X, R_Y, check_trajectory_name, make_trajectory

ACTION_MODES = ("rudder", "rudder_thrust")
SCENARIOS = ("paper",)
INFO_KEYS: tuple[str, ...] = ("tracking_error", "cross_track_error", "along_track_error", "heading_error",
                              "rudder_angle", "wave_elevation", "speed", "thrust_fraction")
(I_TRACK, I_CROSS, I_ALONG, I_HEAD, I_ALPHA, I_ELEV, I_SPEED, I_THRUST,
 I_X, I_Y, I_Z, I_PHI, I_THETA, I_PSI, I_REFX, I_REFY, N_INFO) = range(17)
INITIAL_STATE_KEYS = ("along_track_m", "cross_track_m", "heading_error_rad", "speed_m_s")


@dataclass(frozen=True)
class RewardWeights:
    """r = exp(-(e / scale)^2) - distance * min(e, max_distance) / 10
    - effort * (alpha / alpha_max)^2 - rate * (d_alpha / (rate_max dt))^2, e = tracking error (m)."""

    scale_m: float = 2.0
    distance: float = 0.1
    effort: float = 0.02
    rate: float = 0.05


@dataclass(frozen=True)
class TrackingConfig:
    """Resolved constructor arguments of the env (see ``ASVTrackingEnv``)."""

    sea_state: tuple[int | str, ...] = (3,)
    trajectory: tuple[str, ...] = ("line",)
    action_mode: str = "rudder"
    control_dt: float = 0.1
    physics_dt: float = 0.05
    episode_s: float = 120.0
    cruise_thrust: float = 0.5
    max_distance_m: float = 50.0
    n_preview: int = 5
    preview_dt_s: float = 2.0
    wave_direction_rad: float | None = None
    params: KayakParams = field(default_factory=KayakParams)
    reward: RewardWeights = field(default_factory=RewardWeights)

    @property
    def episode_steps(self) -> int:
        return int(round(self.episode_s / self.control_dt))

    @property
    def reference_speed_m_s(self) -> float:
        """Calm-water straight-line speed of the hull at the cruise thrust."""
        return self.params.steady_speed_m_s(self.cruise_thrust)


def _as_tuple(x: Any) -> tuple:
    if isinstance(x, (list, tuple)):
        return tuple(x)
    return (x,)


def make_config(sea_state: Any = 3, trajectory: Any = "line", action_mode: str = "rudder",
                control_dt: float = 0.1, physics_dt: float = 0.05, episode_s: float = 120.0,
                cruise_thrust: float = 0.5, max_distance_m: float = 50.0, n_preview: int = 5,
                preview_dt_s: float = 2.0, wave_direction_rad: float | None = None,
                params: KayakParams | None = None, reward: RewardWeights | None = None) -> TrackingConfig:
    """Validate the env's keyword arguments; every bad value raises ValueError naming it."""
    seas = _as_tuple(sea_state)
    if not seas:
        raise ValueError("sea_state: empty list; give a WMO code 0-6, 'paper' or 'paper_consistent'")
    for s in seas:
        get_sea_state(s)
    trajs = _as_tuple(trajectory)
    if not trajs:
        raise ValueError("trajectory: empty list")
    for t in trajs:
        check_trajectory_name(t)
    if action_mode not in ACTION_MODES:
        raise ValueError(f"unknown action_mode {action_mode!r}; valid: {', '.join(ACTION_MODES)}")
    for name, v, lo, hi in (("control_dt", control_dt, 1e-3, 1.0), ("episode_s", episode_s, 1.0, 3600.0),
                            ("cruise_thrust", cruise_thrust, 0.05, 1.0), ("max_distance_m", max_distance_m, 1.0, 1e3),
                            ("preview_dt_s", preview_dt_s, 0.1, 30.0)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and lo <= v <= hi):
            raise ValueError(f"{name} = {v!r} must be in [{lo}, {hi}]")
    if not (isinstance(n_preview, (int, np.integer)) and 0 <= n_preview <= 20):
        raise ValueError(f"n_preview = {n_preview!r} must be an integer in [0, 20]")
    if wave_direction_rad is not None and not math.isfinite(wave_direction_rad):
        raise ValueError(f"wave_direction_rad = {wave_direction_rad!r} must be finite or None (random)")
    physics_dt = min(physics_dt, control_dt)
    return TrackingConfig(seas, trajs, action_mode, float(control_dt), float(physics_dt), float(episode_s),
                          float(cruise_thrust), float(max_distance_m), int(n_preview), float(preview_dt_s),
                          wave_direction_rad, params or KayakParams(), reward or RewardWeights())


@njit(cache=True)
def _wrap(a):
    return math.atan2(math.sin(a), math.cos(a))


@njit(cache=True)
def _ref_at(ref, i, s, ds):
    """Linear interpolation of vehicle i's reference table at arc length s."""
    n = ref.shape[1]
    f = s / ds
    j = int(f)
    if j >= n - 1:
        j = n - 2
        f = float(n - 1)
    if j < 0:
        j = 0
        f = 0.0
    a = f - j
    b = 1.0 - a
    return (b * ref[i, j, 0] + a * ref[i, j + 1, 0], b * ref[i, j, 1] + a * ref[i, j + 1, 1],
            b * ref[i, j, 2] + a * ref[i, j + 1, 2], b * ref[i, j, 3] + a * ref[i, j + 1, 3])


@njit(cache=True)
def _observe_kernel(state, act, wave_elev, status, ref, ref_speed, t, ds, n_preview, preview_dt, max_dist,
                    amax, rate_max_dt, prev_alpha, w_scale, w_dist, w_effort, w_rate, lo, hi,
                    obs, info, reward, terminated):
    """Observation, info columns, reward and termination of every vehicle (see core docstring)."""
    n = state.shape[0]
    for i in range(n):
        x, y = state[i, 0], state[i, 1]
        psi = state[i, 5]
        s = ref_speed[i] * t[i]
        rx, ry, rpsi, rk = _ref_at(ref, i, s, ds)
        dx, dy = x - rx, y - ry
        c, sn = math.cos(rpsi), math.sin(rpsi)
        along = c * dx + sn * dy
        cross = -sn * dx + c * dy
        track = math.sqrt(dx * dx + dy * dy)
        he = _wrap(psi - rpsi)
        o = obs[i]
        o[O_ALONG] = along
        o[O_CROSS] = cross
        o[O_HEADING] = he
        o[O_U], o[O_V], o[O_W] = state[i, 6], state[i, 7], state[i, 8]
        o[O_P], o[O_Q], o[O_R] = state[i, 9], state[i, 10], state[i, 11]
        o[O_ROLL], o[O_PITCH] = state[i, 3], state[i, 4]
        o[O_ALPHA] = act[i, 0]
        o[O_THRUST] = act[i, 1]
        o[O_REF_SPEED] = ref_speed[i]
        o[O_REF_KAPPA] = rk
        cp, sp = math.cos(psi), math.sin(psi)
        for j in range(n_preview):
            px, py, _, _ = _ref_at(ref, i, s + ref_speed[i] * preview_dt * (j + 1), ds)
            ex, ey = px - x, py - y
            o[N_BASE_OBS + 2 * j] = cp * ex + sp * ey
            o[N_BASE_OBS + 2 * j + 1] = -sp * ex + cp * ey
        for k in range(o.shape[0]):
            v = o[k]
            o[k] = min(hi[k], max(lo[k], v if math.isfinite(v) else 0.0))
        # velocity over ground: R_i^b v_b, horizontal part
        R = rotation_body_to_ned(state[i, 3], state[i, 4], psi)
        u, v, w = state[i, 6], state[i, 7], state[i, 8]
        vn = R[0][0] * u + R[0][1] * v + R[0][2] * w
        ve = R[1][0] * u + R[1][1] * v + R[1][2] * w
        f = info[i]
        f[I_TRACK], f[I_CROSS], f[I_ALONG], f[I_HEAD] = track, cross, along, he
        f[I_ALPHA], f[I_ELEV], f[I_THRUST] = act[i, 0], wave_elev[i], act[i, 1]
        f[I_SPEED] = math.sqrt(vn * vn + ve * ve)
        f[I_X], f[I_Y], f[I_Z] = x, y, state[i, 2]
        f[I_PHI], f[I_THETA], f[I_PSI] = state[i, 3], state[i, 4], psi
        f[I_REFX], f[I_REFY] = rx, ry
        da = (act[i, 0] - prev_alpha[i]) / rate_max_dt
        an = act[i, 0] / amax
        reward[i] = (math.exp(-(track / w_scale) ** 2) - w_dist * min(track, max_dist) / 10.0
                     - w_effort * an * an - w_rate * da * da)
        terminated[i] = (track > max_dist) or (status[i] != 0)


class TrackingCore:
    """N vehicles with their seas, references and episode clocks."""

    def __init__(self, num_vehicles: int, config: TrackingConfig) -> None:
        self.cfg = config
        self.n = int(num_vehicles)
        p = config.params
        self.sim = BatchSimulator(self.n, p, config.physics_dt, config.control_dt)
        self.obs_dim = observation_size(config.n_preview)
        self.obs_low, self.obs_high = observation_bounds(config.max_distance_m, p.max_steering_angle_rad,
                                                         config.n_preview)
        self.act_dim = 1 if config.action_mode == "rudder" else 2
        u_ref = config.reference_speed_m_s
        self.horizon_s = config.episode_s + config.n_preview * config.preview_dt_s + 10.0
        self.ref_len = int(math.ceil(max(u_ref, HOVER_SPEED_M_S) * self.horizon_s / DS_M)) + 2
        self.ref = np.zeros((self.n, self.ref_len, 4))
        self.ref_speed = np.zeros(self.n)
        self.steps = np.zeros(self.n, dtype=np.int64)
        self.t = np.zeros(self.n)
        self.command = np.zeros((self.n, 2))
        self.command[:, 1] = config.cruise_thrust
        self.prev_alpha = np.zeros(self.n)
        self.obs = np.zeros((self.n, self.obs_dim), dtype=np.float32)
        self.info = np.zeros((self.n, N_INFO))
        self.reward = np.zeros(self.n)
        self.terminated = np.zeros(self.n, dtype=np.bool_)
        self.seas: list[SeaRealisation | None] = [None] * self.n
        self.sea_arrays: dict[str, np.ndarray] = {
            "name": np.full(self.n, "", dtype=object), "code": np.zeros(self.n, dtype=np.int64),
            "spectrum": np.full(self.n, "", dtype=object), "hs_m": np.zeros(self.n), "tp_s": np.zeros(self.n),
            "w0_rad_s": np.zeros(self.n), "direction_rad": np.zeros(self.n), "drift_force_n": np.zeros(self.n)}
        self.trajectory_names: list[str] = [""] * self.n
        self._rate_max_dt = p.max_steering_rate_rad_s * config.control_dt

    # ------------------------------------------------------------------ reset
    def reset_vehicle(self, i: int, rng: np.random.Generator, options: dict | None = None) -> None:
        """Draw vehicle i's episode (sea, reference, initial condition) from ``rng``.

        Draw order (fixed, so the single and vector envs agree): sea-state choice,
        trajectory choice, sea realisation, reference, initial condition.
        """
        cfg = self.cfg
        options = dict(options or {})
        unknown = set(options) - {"sea_state", "trajectory", "initial_state", "scenario", "wave_direction_rad"}
        if unknown:
            raise ValueError(f"unknown reset option(s) {sorted(unknown)}; valid: 'sea_state', 'trajectory', "
                             "'initial_state', 'scenario', 'wave_direction_rad'")
        sea_choice = (cfg.sea_state[int(rng.integers(len(cfg.sea_state)))]
                      if len(cfg.sea_state) > 1 else cfg.sea_state[0])
        traj_choice = (cfg.trajectory[int(rng.integers(len(cfg.trajectory)))]
                       if len(cfg.trajectory) > 1 else cfg.trajectory[0])
        scenario = options.get("scenario")
        if scenario is not None and scenario not in SCENARIOS:
            raise ValueError(f"unknown scenario {scenario!r}; valid: {', '.join(SCENARIOS)}")
        sea_name = options.get("sea_state", sea_choice)
        traj_name = check_trajectory_name(options.get("trajectory", "line" if scenario == "paper" else traj_choice))
        direction = options.get("wave_direction_rad", cfg.wave_direction_rad)
        sea = sample_sea(sea_name, rng, cfg.params, direction)
        traj = make_trajectory(traj_name, cfg.reference_speed_m_s, self.horizon_s, rng, n_samples=self.ref_len)
        draws = rng.uniform(-1.0, 1.0, size=3)
        init = {"along_track_m": 2.0 * draws[0], "cross_track_m": 5.0 * draws[1],
                "heading_error_rad": math.pi / 6 * draws[2], "speed_m_s": cfg.reference_speed_m_s}
        if scenario == "paper":
            # paper sec. V.A: zeta(0) = [0, 0, pi/18], chi_1(0) = [0, 10, 0] off the x-axis line
            init.update(along_track_m=0.0, cross_track_m=10.0, heading_error_rad=math.pi / 18)
        user = options.get("initial_state") or {}
        bad = set(user) - set(INITIAL_STATE_KEYS)
        if bad:
            raise ValueError(f"unknown initial_state key(s) {sorted(bad)}; valid: {', '.join(INITIAL_STATE_KEYS)}")
        for k, v in user.items():
            if not math.isfinite(float(v)):
                raise ValueError(f"initial_state[{k!r}] = {v!r} must be finite")
            init[k] = float(v)
        if abs(init["cross_track_m"]) >= cfg.max_distance_m or abs(init["along_track_m"]) >= cfg.max_distance_m:
            raise ValueError(f"initial offset {init} must be within max_distance_m = {cfg.max_distance_m}")
        rx, ry, rpsi = traj.table[0, R_X], traj.table[0, R_Y], traj.table[0, R_PSI]
        c, s = math.cos(rpsi), math.sin(rpsi)
        state = np.zeros(12)
        state[0] = rx + c * init["along_track_m"] - s * init["cross_track_m"]
        state[1] = ry + s * init["along_track_m"] + c * init["cross_track_m"]
        state[5] = math.atan2(math.sin(rpsi + init["heading_error_rad"]), math.cos(rpsi + init["heading_error_rad"]))
        state[6] = init["speed_m_s"]
        self.sim.reset_vehicle(i, sea, state, 0.0, cfg.cruise_thrust)
        self.ref[i] = traj.table
        self.ref_speed[i] = traj.speed_m_s
        self.steps[i] = 0
        self.t[i] = 0.0
        self.command[i] = (0.0, cfg.cruise_thrust)
        self.prev_alpha[i] = 0.0
        self.seas[i] = sea
        for k, v in sea.info().items():
            self.sea_arrays[k][i] = v
        self.trajectory_names[i] = traj_name

    # ------------------------------------------------------------------ step
    def set_actions(self, actions: np.ndarray, rows: np.ndarray | slice = slice(None)) -> None:
        """Validated (M, act_dim) actions in [-1, 1] (clipped) -> actuator commands."""
        a = np.clip(actions, -1.0, 1.0)
        self.command[rows, 0] = a[:, 0] * self.cfg.params.max_steering_angle_rad
        if self.act_dim == 2:
            self.command[rows, 1] = 0.5 * (a[:, 1] + 1.0)

    def advance(self) -> None:
        self.prev_alpha[:] = self.sim.actuator[:, 0]
        self.sim.step(self.command)
        self.steps += 1
        self.t = self.steps * self.cfg.control_dt
        self.observe()

    def observe(self) -> None:
        cfg, w = self.cfg, self.cfg.reward
        _observe_kernel(self.sim.state, self.sim.actuator, self.sim.wave_elevation_m, self.sim.status, self.ref,
                        self.ref_speed, self.t, DS_M, cfg.n_preview, cfg.preview_dt_s, cfg.max_distance_m,
                        cfg.params.max_steering_angle_rad, self._rate_max_dt, self.prev_alpha, w.scale_m,
                        w.distance, w.effort, w.rate, self.obs_low, self.obs_high, self.obs, self.info,
                        self.reward, self.terminated)

    @property
    def truncated(self) -> np.ndarray:
        return self.steps >= self.cfg.episode_steps

    def sea_info(self, i: int) -> dict[str, Any]:
        sea = self.seas[i]
        return {} if sea is None else sea.info()

    def step_info(self, i: int) -> dict[str, Any]:
        f = self.info[i]
        return {"tracking_error": float(f[I_TRACK]), "cross_track_error": float(f[I_CROSS]),
                "along_track_error": float(f[I_ALONG]), "heading_error": float(f[I_HEAD]),
                "rudder_angle": float(f[I_ALPHA]), "wave_elevation": float(f[I_ELEV]),
                "speed": float(f[I_SPEED]), "thrust_fraction": float(f[I_THRUST]),
                "position": f[I_X:I_Z + 1].copy(), "euler": f[I_PHI:I_PSI + 1].copy(),
                "reference_position": f[I_REFX:I_REFY + 1].copy(), "time": float(self.t[i]),
                "status": int(self.sim.status[i])}

    def batch_info(self) -> dict[str, Any]:
        f = self.info
        out = {"tracking_error": f[:, I_TRACK].copy(), "cross_track_error": f[:, I_CROSS].copy(),
               "along_track_error": f[:, I_ALONG].copy(), "heading_error": f[:, I_HEAD].copy(),
               "rudder_angle": f[:, I_ALPHA].copy(), "wave_elevation": f[:, I_ELEV].copy(),
               "speed": f[:, I_SPEED].copy(), "thrust_fraction": f[:, I_THRUST].copy(),
               "position": f[:, I_X:I_Z + 1].copy(), "euler": f[:, I_PHI:I_PSI + 1].copy(),
               "reference_position": f[:, I_REFX:I_REFY + 1].copy(), "time": self.t.copy(),
               "status": self.sim.status.astype(np.int64)}
        return out


def validate_actions(actions: Any, shape: Sequence[int]) -> np.ndarray:
    """Actions as float64 of exactly ``shape``; NaN/inf or a wrong shape raise ValueError."""
    a = np.asarray(actions, dtype=np.float64)
    if a.shape != tuple(shape):
        raise ValueError(f"action of shape {a.shape} does not match the action space shape {tuple(shape)}")
    if not np.isfinite(a).all():
        raise ValueError(f"action {a.tolist()} contains NaN or inf; valid: finite values in [-1, 1] "
                         "(out-of-range values are clipped)")
    return a


__all__ = ["TrackingCore", "TrackingConfig", "RewardWeights", "make_config", "validate_actions", "ACTION_MODES",
           "INFO_KEYS", "PREVIEW_BOUND_M"]
