"""Batched, compiled time stepping of N kayaks in N seas.

One numba kernel, ``_step_kernel``, advances every vehicle by one control step: per physics
sub-step it moves the steering actuator (angle and slew-rate limits) and the thrust lag
exactly, advances the wave filter exactly (``waves.wave_filter_step``), evaluates the wave
loads, and integrates the 6-DOF model with RK4 (``dynamics.rk4_step``), loads held over the
sub-step. The same Python function is compiled twice, serial (small N: no thread start-up)
and ``parallel=True`` over vehicles (large N), so N = 1 and N = 4096 run the same code.

RK4 at h = 0.05 s: the stiffest mode is pitch/heave at ~13 rad/s (h w = 0.65, inside RK4's
stability region of ~2.8) and a 0.5 Hz wave gets 40 samples per period.

A vehicle whose state leaves the valid domain gets a non-zero ``status`` and is frozen
until reset (never integrated into NaN): STATUS_NONFINITE, STATUS_CAPSIZE (|phi| above
``max_roll_rad``), STATUS_PITCH (|theta| above ``max_pitch_rad``, near eq. 4's singularity).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .dynamics import delivered_thrust, rk4_step, thrust_force_and_moment
from .params import P_AMAX, P_ARATE, P_MAXPITCH, P_MAXROLL, P_TTHR, P_XP, KayakParams, pack_params
from .sea_states import SeaRealisation
from .waves import (
    N_SEA,
    N_WAVE,
    S_DIR,
    S_DRIFT,
    S_K,
    S_LAMBDA,
    S_M0,
    S_W0,
    W_Z2,
    standard_normal,
    wave_filter_step,
    wave_loads,
)

N_STATE = 12
STATUS_OK, STATUS_NONFINITE, STATUS_CAPSIZE, STATUS_PITCH = 0, 1, 2, 3
STATUS_NAMES = {STATUS_OK: "ok", STATUS_NONFINITE: "non-finite state",
                STATUS_CAPSIZE: "capsized (roll limit)", STATUS_PITCH: "pitch limit (Euler singularity)"}
# actuator state: steering angle (rad), thrust as a fraction of static thrust
A_ALPHA, A_THRUST = 0, 1


def _step_impl(x, act, wave, sea, rng, cmd, P, h, n_sub, status):
    n = x.shape[0]
    a_thr = 1.0 - math.exp(-h / P[P_TTHR])
    dmax = P[P_ARATE] * h
    amax = P[P_AMAX]
    for i in prange(n):
        if status[i] != 0:
            continue
        xi = x[i].copy()
        k1 = np.empty(N_STATE)
        k2 = np.empty(N_STATE)
        k3 = np.empty(N_STATE)
        k4 = np.empty(N_STATE)
        xt = np.empty(N_STATE)
        tau = np.empty(6)
        a_cmd = min(amax, max(-amax, cmd[i, 0]))
        f_cmd = min(1.0, max(0.0, cmd[i, 1]))
        for _ in range(n_sub):
            # actuators: slew-rate limited steering, first-order thrust lag (exact)
            act[i, A_ALPHA] += min(dmax, max(-dmax, a_cmd - act[i, A_ALPHA]))
            act[i, A_THRUST] += a_thr * (f_cmd - act[i, A_THRUST])
            wave_filter_step(wave, sea, rng, i, xi[6], xi[5], h, P)
            thrust = delivered_thrust(act[i, A_THRUST], xi[6], P)
            fx, fy, mz = thrust_force_and_moment(thrust, act[i, A_ALPHA], P[P_XP])
            tau[0], tau[1], tau[2], tau[3], tau[4], tau[5] = fx, fy, 0.0, 0.0, 0.0, mz
            wave_loads(wave, sea, i, xi[5], P, tau)
            rk4_step(xi, tau, P, h, k1, k2, k3, k4, xt)
        ok = True
        for j in range(N_STATE):
            if not math.isfinite(xi[j]):
                ok = False
        if not ok:
            status[i] = STATUS_NONFINITE
            continue
        if abs(xi[3]) > P[P_MAXROLL]:
            status[i] = STATUS_CAPSIZE
        elif abs(xi[4]) > P[P_MAXPITCH]:
            status[i] = STATUS_PITCH
        # keep heading continuous but bounded
        xi[5] = math.atan2(math.sin(xi[5]), math.cos(xi[5]))
        x[i] = xi


_step_serial = njit(cache=True)(_step_impl)
_step_parallel = njit(cache=True, parallel=True)(_step_impl)
PARALLEL_THRESHOLD = 256


class BatchSimulator:
    """N kayaks, their actuators and seas, advanced together by the compiled kernel.

    Arrays (views, float64): ``state`` (N, 12) = [x, y, z, phi, theta, psi, u, v, w, p, q, r]
    (NED, rad, body velocities), ``actuator`` (N, 2) = [steering angle rad, thrust fraction],
    ``wave`` (N, 3) = [quadrature m, elevation m, drift modulation], ``status`` (N,) int8.
    """

    def __init__(self, num_vehicles: int, params: KayakParams | None = None,
                 physics_dt: float = 0.05, control_dt: float = 0.1) -> None:
        if int(num_vehicles) < 1:
            raise ValueError(f"num_vehicles = {num_vehicles!r} must be >= 1")
        if not (0 < physics_dt <= 0.05):
            raise ValueError(f"physics_dt = {physics_dt!r} s must be in (0, 0.05]")
        n_sub = round(control_dt / physics_dt)
        if not (control_dt > 0 and n_sub >= 1 and abs(n_sub * physics_dt - control_dt) < 1e-9):
            raise ValueError(
                f"control_dt = {control_dt!r} s must be a positive whole multiple of physics_dt = {physics_dt!r} s")
        self.n = int(num_vehicles)
        self.params = params if params is not None else KayakParams()
        if not isinstance(self.params, KayakParams):
            raise TypeError(f"params must be a KayakParams, got {type(self.params).__name__}")
        self.packed = pack_params(self.params)
        self.physics_dt = float(physics_dt)
        self.control_dt = float(control_dt)
        self.n_sub = int(n_sub)
        self.state = np.zeros((self.n, N_STATE))
        self.actuator = np.zeros((self.n, 2))
        self.wave = np.zeros((self.n, N_WAVE))
        self.sea = np.zeros((self.n, N_SEA))
        self.rng = np.zeros(self.n, dtype=np.uint64)
        self.status = np.zeros(self.n, dtype=np.int8)
        self._kernel = _step_parallel if self.n >= PARALLEL_THRESHOLD else _step_serial

    def reset_vehicle(self, i: int, sea: SeaRealisation, state: np.ndarray | None = None,
                      steering_rad: float = 0.0, thrust_fraction: float = 0.0) -> None:
        """Put vehicle i at ``state`` (default: at rest at the origin) in the sea ``sea``.

        The wave filter starts in its stationary distribution (drawn from the kernel's
        stream), so there is no wave spin-up transient.
        """
        self.state[i] = 0.0 if state is None else state
        self.actuator[i] = (steering_rad, thrust_fraction)
        self.status[i] = STATUS_OK
        m0 = sea.hs_m**2 / 16.0
        self.sea[i, S_W0] = sea.w0_rad_s
        self.sea[i, S_LAMBDA] = sea.damping_ratio
        self.sea[i, S_M0] = m0
        self.sea[i, S_DIR] = sea.direction_rad
        self.sea[i, S_K] = sea.wavenumber_rad_m
        self.sea[i, S_DRIFT] = sea.drift_force_n
        self.rng[i] = np.uint64(sea.noise_seed)
        self.wave[i] = 0.0
        if m0 > 0:
            _init_wave(self.wave, self.rng, i, math.sqrt(m0))

    def step(self, command: np.ndarray) -> None:
        """Advance all vehicles one control step. ``command`` (N, 2): [steering rad, thrust fraction]."""
        self._kernel(self.state, self.actuator, self.wave, self.sea, self.rng,
                     np.ascontiguousarray(command, dtype=np.float64), self.packed,
                     self.physics_dt, self.n_sub, self.status)

    @property
    def wave_elevation_m(self) -> np.ndarray:
        return self.wave[:, W_Z2]


@njit(cache=True)
def _init_wave(wave, rng, i, std):
    wave[i, 0] = std * standard_normal(rng, i)
    wave[i, 1] = std * standard_normal(rng, i)
