"""Pieces shared by the classical baselines: config lookup, the hull model they compensate
with, observation kinematics, thrust allocation, and the SB3-style ``predict`` plumbing.

Everything here works on batches: arrays of shape (N,), no Python loop over vehicles.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from gymnasium.vector import AutoresetMode

from asv_gym import decode_observation
from asv_gym.physics.kinematics import rotation_from_trig
from asv_gym.physics.params import RHO_WATER_KG_M3, KayakParams
from asv_gym.physics.thruster import propeller_thrust_n

N_STRIPS = 8  # strip-theory cross-flow integral, as in the simulator's dynamics


def resolve_config(env: Any) -> Any:
    """The ``TrackingConfig`` of a single env (wrapped or not) or of the vector env."""
    for candidate in (env, getattr(env, "unwrapped", None)):
        cfg = getattr(candidate, "config", None)
        if cfg is not None and hasattr(cfg, "params") and hasattr(cfg, "action_mode"):
            return cfg
    getter = getattr(env, "get_wrapper_attr", None)
    if getter is not None:
        try:
            return getter("config")
        except AttributeError:
            pass
    raise TypeError(f"{type(env).__name__} is not an ASVTracking env (no .config with params/action_mode)")


class HullModel:
    """The parts of the kayak model (``KayakParams``) that the controllers compensate.

    These re-derive the simulator's hull loads from the public parameters (eqs. 8-9 for the
    thruster; Fossen-style damping, cross-flow drag and the Munk moment for the hull), so the
    baselines use the model a designer would have, not the simulator's internals.
    """

    def __init__(self, params: KayakParams) -> None:
        p = params
        self.params = p
        M = p.mass_matrix_diag
        self.m11, self.m22, self.m44, self.m55, self.m66 = (float(M[i]) for i in (0, 1, 3, 4, 5))
        self.mass = p.mass_kg
        self.inertia = np.array(p.inertia_kg_m2)  # rigid-body J of eq. 13
        self.x_p = p.thruster_x_m
        self.lever = abs(p.thruster_x_m)
        self.alpha_max = p.max_steering_angle_rad
        self.t_max, self.u0 = p.max_thrust_n, p.zero_thrust_speed_m_s
        self.xu = self.m11 / p.surge_time_constant_s
        self.xuu = p.surge_quadratic_drag_ns2_m2
        self.nr = self.m66 / p.yaw_time_constant_s
        self.nrr = p.yaw_quadratic_factor
        L = p.waterline_length_m
        dx = L / N_STRIPS
        self.strip_x = -0.5 * L + (np.arange(N_STRIPS) + 0.5) * dx
        self.strip_c = 0.5 * RHO_WATER_KG_M3 * p.draft_m * p.crossflow_drag_coefficient * dx

    def thrust_n(self, fraction: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Delivered thrust (N) at surge speed u: the simulator's thrust law (eq. 8's F)."""
        return propeller_thrust_n(fraction, u, self.t_max, self.u0)

    def yaw_coriolis(self, p: np.ndarray, q: np.ndarray) -> np.ndarray:
        """Yaw row of -(omega x M omega): -(M55 - M44) p q (N m).

        The paper's V-dot argument drops omega^T S(J omega) omega = 0, which needs all three
        rows actuated; with only yaw actuated this row stays. In an oblique sea roll and
        pitch are driven by the same wave slope, so p q has a non-zero mean: a steady yaw
        moment of tens of N m in the paper's sea.
        """
        return -(self.m55 - self.m44) * p * q

    def yaw_damping(self, u: np.ndarray, v: np.ndarray, r: np.ndarray) -> np.ndarray:
        """Hydrodynamic yaw moment the hull feels (N m): -(N_r (1 + c|r|) r) + cross-flow - Munk.

        The Munk term (added-mass Coriolis, (M22 - M11) u v) turns a drifting hull broadside:
        holding a crab angle against wave drift needs it cancelled.
        """
        vr = v[:, None] + self.strip_x * r[:, None]
        n_cf = -(self.strip_c * np.abs(vr) * vr * self.strip_x).sum(axis=1)
        return -self.nr * (1.0 + self.nrr * np.abs(r)) * r + n_cf - (self.m22 - self.m11) * u * v

    def surge_drag(self, u: np.ndarray) -> np.ndarray:
        """Surge resistance X_u u + X_|u|u |u| u (N, positive resists forward motion)."""
        return self.xu * u + self.xuu * np.abs(u) * u

    def thrust_fraction_for(self, force: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Inverse of ``thrust_n``: the fraction of static thrust that delivers ``force`` at u."""
        avail = self.t_max * np.maximum(0.05, 1.0 - u / self.u0)
        return np.clip(force / avail, 0.0, 1.0)

    def steering_for_moment(self, moment: np.ndarray, thrust: np.ndarray) -> np.ndarray:
        """Steering angle (rad) whose eq. 9 yaw moment x_p F sin(alpha) equals ``moment``, saturated."""
        s = moment / (self.x_p * np.maximum(thrust, 1.0))
        lim = math.sin(self.alpha_max)
        return np.arcsin(np.clip(s, -lim, lim))


def decode(obs: Any) -> tuple[dict[str, np.ndarray], bool]:
    """Observation (d,) or (N, d) -> float64 fields of shape (N,), and whether it was single."""
    o = np.asarray(obs, dtype=np.float64)
    single = o.ndim == 1
    d = decode_observation(o[None] if single else o)
    return d, single


def ground_velocity(d: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Horizontal velocity over ground (m/s) in the reference frame (along, cross axes).

    Velocity over ground R(phi, theta, psi) v_b (eq. 2) expressed in the frame of the
    reference heading is R(phi, theta, psi_e) v_b: only the heading error enters.
    """
    phi, theta, psi_e = d["roll"], d["pitch"], d["heading_error"]
    u, v, w = d["u"], d["v"], d["w"]
    # the simulator's own eq. 2, evaluated elementwise on the batch
    R = rotation_from_trig(np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta), np.cos(psi_e), np.sin(psi_e))
    vx = R[0][0] * u + R[0][1] * v + R[0][2] * w
    vy = R[1][0] * u + R[1][1] * v + R[1][2] * w
    return vx, vy


def reference_frame_velocity(d: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """(along-track rate, cross-track rate) in m/s: ground velocity minus the reference
    point's motion, plus the terms from the frame turning at U_ref kappa."""
    vx, vy = ground_velocity(d)
    omega_ref = d["reference_speed"] * d["reference_curvature"]
    along_dot = vx - d["reference_speed"] + omega_ref * d["cross_track_error"]
    cross_dot = vy - omega_ref * d["along_track_error"]
    return along_dot, cross_dot


def sat(x: np.ndarray) -> np.ndarray:
    """Unit saturation: the boundary-layer replacement of sign() (no chattering)."""
    return np.clip(x, -1.0, 1.0)


def _as_rows(x: Any, n: int, width: int) -> np.ndarray:
    a = np.asarray(x, dtype=np.float64)
    if a.ndim == 1 and n == 1 and a.shape[0] == width:
        a = a[None]
    if a.shape != (n, width):
        raise ValueError(f"policy state of shape {a.shape} does not match ({n}, {width})")
    return a.copy()


class BasePolicy:
    """SB3-style ``predict(obs, state, episode_start, deterministic) -> (action, state)``.

    Subclasses implement ``_act(d, state) -> (steer_rad, thrust_fraction | None, state)`` on
    decoded batches. Internal memory (integrators) lives only in ``state``: an (N, k) array
    (k = ``state_size``; (k,) for a single observation), zeroed where ``episode_start`` is
    True, so one policy object can drive any number of envs.
    """

    state_size = 0

    def __init__(self, env: Any) -> None:
        self.config = resolve_config(env)
        self.hull = HullModel(self.config.params)
        self.dt = float(self.config.control_dt)
        self.act_dim = 1 if self.config.action_mode == "rudder" else 2

    def initial_state(self, n: int = 1) -> np.ndarray | None:
        return np.zeros((n, self.state_size)) if self.state_size else None

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, np.ndarray | None]:
        """Action(s) for an observation (d,) -> (act_dim,) or a batch (N, d) -> (N, act_dim)."""
        d, single = decode(observation)
        n = d["u"].shape[0]
        if self.state_size:
            st = np.zeros((n, self.state_size)) if state is None else _as_rows(state, n, self.state_size)
            if episode_start is not None:
                st[np.broadcast_to(np.asarray(episode_start, dtype=bool).reshape(-1), (n,))] = 0.0
        else:
            st = None
        steer, thrust, st = self._act(d, st)
        act = np.empty((n, self.act_dim), dtype=np.float32)
        act[:, 0] = np.clip(steer / self.hull.alpha_max, -1.0, 1.0)
        if self.act_dim == 2:
            f = np.full(n, self.config.cruise_thrust) if thrust is None else thrust
            act[:, 1] = np.clip(2.0 * f - 1.0, -1.0, 1.0)
        if single:
            return act[0], (None if st is None else st[0])
        return act, st

    def __call__(self, observation: Any, state: Any = None, episode_start: Any = None) -> tuple[
            np.ndarray, np.ndarray | None]:
        return self.predict(observation, state, episode_start)

    def _act(self, d: dict[str, np.ndarray], state: np.ndarray | None) -> tuple[
            np.ndarray, np.ndarray | None, np.ndarray | None]:
        raise NotImplementedError


def rollout(env: Any, policy: BasePolicy, seed: int | None = None, options: dict | None = None,
            keys: tuple[str, ...] = ("cross_track_error", "heading_error", "rudder_angle")) -> dict[str, np.ndarray]:
    """Run one episode on every sub-env of an ``ASVTrackingVectorEnv`` (any autoreset mode).

    Returns ``keys`` of the step infos as (T, N) arrays plus ``position`` (T, N, 3),
    ``reference_position`` (T, N, 2), ``time`` (T,), ``terminated`` (N,) and ``done_step``
    (N,): samples after a sub-env's episode ended are NaN (its autoreset is not recorded).
    """
    n = env.num_envs
    obs, _ = env.reset(seed=seed, options=options)
    state = policy.initial_state(n)
    start = np.ones(n, dtype=bool)
    alive = np.ones(n, dtype=bool)
    terminated = np.zeros(n, dtype=bool)
    done_step = np.full(n, -1)
    rec: dict[str, list[np.ndarray]] = {k: [] for k in (*keys, "position", "reference_position")}
    for t in range(int(env.config.episode_steps)):
        act, state = policy.predict(obs, state, start)
        start[:] = False
        obs, _, term, trunc, info = env.step(act)
        for k in rec:
            v = np.array(info[k], dtype=np.float64)
            v[~alive] = np.nan
            rec[k].append(v)
        ended = alive & (term | trunc)
        terminated |= alive & term
        done_step[ended] = t
        alive &= ~ended
        if not alive.any():
            break
        if ended.any() and getattr(env, "autoreset_mode", None) == AutoresetMode.DISABLED:
            # keep a DISABLED-autoreset env steppable; the restarted episodes are not recorded
            obs, _ = env.reset(options={**(options or {}), "reset_mask": ended})
    out = {k: np.stack(v) for k, v in rec.items()}
    out["time"] = (np.arange(len(out[keys[0]])) + 1) * float(env.config.control_dt)
    out["terminated"] = terminated
    out["done_step"] = done_step
    return out


def along_track_thrust(d: dict[str, np.ndarray], hull: HullModel, a_p: float, a_d: float) -> np.ndarray:
    """Thrust fraction of the along-track position law (``rudder_thrust`` mode).

    Surge-drag feed-forward (the hull's resistance at its current speed, from
    ``KayakParams``) plus a PD law on the along-track error and its rate, projected on the
    hull axis: F_x = D(u) - m (a_p e_x + a_d e_x_dot) / cos(psi_e), converted to a fraction of
    static thrust at the current surge speed.
    """
    along_dot, _ = reference_frame_velocity(d)
    u = d["u"]
    f_ref = -hull.mass * (a_p * d["along_track_error"] + a_d * along_dot)
    f = hull.surge_drag(np.maximum(u, 0.0)) + f_ref / np.maximum(np.cos(d["heading_error"]), 0.3)
    return hull.thrust_fraction_for(f, u)


def preview_curvature(d: dict[str, np.ndarray], fallback: np.ndarray) -> np.ndarray:
    """Curvature (1/m, > 0 to starboard) of the circle through the reference point now and the
    first two preview points (t + preview_dt, t + 2 preview_dt), i.e. the path just ahead.

    Falls back to ``fallback`` (the reference's own curvature) with fewer than two preview
    points or degenerate (coincident) points.
    """
    pv = d["preview"]
    if pv.shape[1] < 2:
        return fallback
    ce, se = np.cos(d["heading_error"]), np.sin(d["heading_error"])
    a, c = -d["along_track_error"], -d["cross_track_error"]
    p0 = np.stack([ce * a + se * c, -se * a + ce * c], axis=-1)  # reference point in the hull frame
    p1, p2 = pv[:, 0], pv[:, 1]
    u, w = p1 - p0, p2 - p1
    cross = u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0]
    den = np.linalg.norm(u, axis=1) * np.linalg.norm(w, axis=1) * np.linalg.norm(p2 - p0, axis=1)
    ok = den > 1e-6
    return np.where(ok, 2.0 * cross / np.where(ok, den, 1.0), fallback)
