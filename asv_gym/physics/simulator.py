"""Batched, compiled time stepping of N kayaks in N seas.

``advance_vehicle`` advances one vehicle by one control step: per physics sub-step it
moves the steering actuator (angle and slew-rate limits) and the thrust lag exactly,
advances the wave filter exactly (``waves.wave_filter_advance``), evaluates the wave loads,
and integrates the 6-DOF model with RK4 (``dynamics.rk4_step``), loads held over the
sub-step. The kernel ``_step_impl`` loops it over the batch. The same Python function is
compiled twice, serial (small N: no thread start-up) and ``parallel=True`` over vehicles
(large N), so N = 1 and N = 4096 run the same code; the env's fused step kernel
(``asv_gym.envs.core``) calls ``advance_vehicle`` too.

RK4 at h = 0.05 s: the stiffest mode is heave/pitch at ~13 rad/s (h w = 0.65, inside RK4's
stability region of ~2.8) and a 0.5 Hz wave gets 40 samples per period.

All per-vehicle float data lives in one (N, width) buffer, so a kernel call passes few
arguments (numba's call overhead grows with each one); ``state``, ``actuator``, ``wave``,
``sea`` and ``command`` are views into it.

A vehicle whose state leaves the valid domain gets a non-zero ``status`` and is frozen
until reset (never integrated into NaN): STATUS_NONFINITE, STATUS_CAPSIZE (|phi| above
``max_roll_rad``), STATUS_PITCH (|theta| above ``max_pitch_rad``, near eq. 4's singularity).
The state is checked after every control step and also before it, so a vehicle reset into
an invalid state is flagged at its first step and left exactly as it was put.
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
    drift_advance,
    normal_pair,
    wave_equilibrium,
    wave_filter_advance,
    wave_filter_coefficients,
    wave_loads,
)

N_STATE = 12
STATUS_OK, STATUS_NONFINITE, STATUS_CAPSIZE, STATUS_PITCH = 0, 1, 2, 3
STATUS_NAMES = {STATUS_OK: "ok", STATUS_NONFINITE: "non-finite state",
                STATUS_CAPSIZE: "capsized (roll limit)", STATUS_PITCH: "pitch limit (Euler singularity)"}
# actuator state: steering angle (rad), thrust as a fraction of static thrust
A_ALPHA, A_THRUST = 0, 1
# columns of the per-vehicle buffer
C_STATE = 0
C_ACT = C_STATE + N_STATE
C_WAVE = C_ACT + 2
C_SEA = C_WAVE + N_WAVE
C_CMD = C_SEA + N_SEA
SIM_COLUMNS = C_CMD + 2
N_WORK = 7  # scratch rows per vehicle: state, 5 RK4 rows, loads


@njit(cache=True, inline="always", error_model="numpy")
def _domain_status(x, P) -> int:
    """STATUS_* of a 12-state: non-finite first, then the roll and pitch limits."""
    for j in range(N_STATE):
        if not math.isfinite(x[j]):
            return STATUS_NONFINITE
    if abs(x[3]) > P[P_MAXROLL]:
        return STATUS_CAPSIZE
    if abs(x[4]) > P[P_MAXPITCH]:
        return STATUS_PITCH
    return STATUS_OK


@njit(cache=True, error_model="numpy")
def advance_vehicle(i, buf, rng, status, P, h, n_sub, work) -> None:
    """Advance vehicle i (row i of ``buf``) by one control step of ``n_sub`` steps of h s."""
    if status[i] != 0:
        return
    row = buf[i]
    # a state put outside the valid domain (reset or written into ``state``) is flagged and
    # frozen as it is, never integrated
    s0 = _domain_status(row[C_STATE:C_STATE + N_STATE], P)
    if s0 != STATUS_OK:
        status[i] = s0
        return
    act = row[C_ACT:C_ACT + 2]
    wave = row[C_WAVE:C_WAVE + N_WAVE]
    sea = row[C_SEA:C_SEA + N_SEA]
    w = work[i]
    xi = w[0]
    xi[:] = row[C_STATE:C_STATE + N_STATE]
    tau = w[6]
    amax = P[P_AMAX]
    dmax = P[P_ARATE] * h
    a_thr = 1.0 - math.exp(-h / P[P_TTHR])
    a_cmd = min(amax, max(-amax, row[C_CMD]))
    f_cmd = min(1.0, max(0.0, row[C_CMD + 1]))
    waves_on = sea[S_M0] > 0.0
    coef = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    if waves_on:
        coef = wave_filter_coefficients(sea, xi[6], xi[5], h)
        drift_advance(wave, rng, i, h * n_sub, P)
    for _ in range(n_sub):
        # actuators: slew-rate limited steering, first-order thrust lag (exact)
        act[A_ALPHA] += min(dmax, max(-dmax, a_cmd - act[A_ALPHA]))
        act[A_THRUST] += a_thr * (f_cmd - act[A_THRUST])
        thrust = delivered_thrust(act[A_THRUST], xi[6], P)
        fx, fy, mz = thrust_force_and_moment(thrust, act[A_ALPHA], P[P_XP])
        tau[0], tau[1], tau[2], tau[3], tau[4], tau[5] = fx, fy, 0.0, 0.0, 0.0, mz
        if waves_on:
            wave_filter_advance(wave, rng, i, coef)
            wave_loads(wave, sea, xi[5], P, tau)
        rk4_step(xi, tau, P, h, w[1:6])
    s1 = _domain_status(xi, P)
    status[i] = s1
    if s1 == STATUS_NONFINITE:
        return
    xi[5] = math.atan2(math.sin(xi[5]), math.cos(xi[5]))  # heading in (-pi, pi]
    row[C_STATE:C_STATE + N_STATE] = xi


def compile_twice(py_func):
    """(serial, parallel) numba compilations of one Python function.

    Each gets its own ``__qualname__``: numba's on-disk cache is keyed by it, and two
    dispatchers of one function would otherwise load each other's machine code.
    """
    out = []
    for parallel in (False, True):
        f = type(py_func)(py_func.__code__, py_func.__globals__, py_func.__name__, py_func.__defaults__,
                          py_func.__closure__)
        f.__qualname__ = f"{py_func.__qualname__}_{'parallel' if parallel else 'serial'}"
        out.append(njit(cache=True, parallel=parallel, error_model="numpy")(f))
    return tuple(out)


def _step_impl(buf, rng, status, P, h, n_sub, work):
    for i in prange(buf.shape[0]):
        advance_vehicle(i, buf, rng, status, P, h, n_sub, work)


_step_serial, _step_parallel = compile_twice(_step_impl)
PARALLEL_THRESHOLD = 256


@njit(cache=True, error_model="numpy")
def _init_wave(wave, rng, i, std):
    n1, n2 = normal_pair(rng, i)
    wave[0] = std * n1
    wave[1] = std * n2


class BatchSimulator:
    """N kayaks, their actuators and seas, advanced together by the compiled kernel.

    Views (float64): ``state`` (N, 12) = [x, y, z, phi, theta, psi, u, v, w, p, q, r] (NED,
    rad, body velocities), ``actuator`` (N, 2) = [steering angle rad, thrust fraction],
    ``wave`` (N, 3) = [quadrature m, elevation m, drift modulation], ``sea`` (N, 6),
    ``command`` (N, 2) = [steering rad, thrust fraction]; ``status`` (N,) int8.
    ``extra_columns`` reserves buffer columns for a caller (the env) after SIM_COLUMNS.
    """

    def __init__(self, num_vehicles: int, params: KayakParams | None = None,
                 physics_dt: float = 0.05, control_dt: float = 0.1, extra_columns: int = 0) -> None:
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
        self.buf = np.zeros((self.n, SIM_COLUMNS + int(extra_columns)))
        self._bind_views()
        self.rng = np.zeros(self.n, dtype=np.uint64)
        self.status = np.zeros(self.n, dtype=np.int8)
        self.work = np.zeros((self.n, N_WORK, N_STATE))
        self.parallel = self.n >= PARALLEL_THRESHOLD
        self._kernel = _step_parallel if self.parallel else _step_serial

    def _bind_views(self) -> None:
        buf = self.buf
        self.state = buf[:, C_STATE:C_STATE + N_STATE]
        self.actuator = buf[:, C_ACT:C_ACT + 2]
        self.wave = buf[:, C_WAVE:C_WAVE + N_WAVE]
        self.sea = buf[:, C_SEA:C_SEA + N_SEA]
        self.command = buf[:, C_CMD:C_CMD + 2]

    def __setstate__(self, state: dict) -> None:
        # pickle and deepcopy turn the views into independent copies: rebind them to buf
        self.__dict__.update(state)
        self._bind_views()

    def reset_vehicle(self, i: int, sea: SeaRealisation, state: np.ndarray | None = None,
                      steering_rad: float = 0.0, thrust_fraction: float = 0.0) -> None:
        """Put vehicle i at ``state`` (default: at rest at the origin) in the sea ``sea``.

        The wave filter starts in its stationary distribution (drawn from the kernel's
        stream), so there is no wave spin-up transient, and the hull starts floating on that
        wave: the heave, roll and pitch of ``state`` are taken about the hull's hydrostatic
        equilibrium on the initial wave (``waves.wave_equilibrium``; zero in calm water).
        Dropped at z = 0 onto a 6 m sea the hull could sit 5 m off the surface, and the
        drop transient (heave speeds of ~60 m/s) made RK4 diverge at h = 0.05 s.
        """
        self.state[i] = 0.0 if state is None else state
        self.actuator[i] = (steering_rad, thrust_fraction)
        self.command[i] = (steering_rad, thrust_fraction)
        self.status[i] = STATUS_OK
        m0 = sea.hs_m**2 / 16.0
        sv = self.sea[i]
        sv[S_W0] = sea.w0_rad_s
        sv[S_LAMBDA] = sea.damping_ratio
        sv[S_M0] = m0
        sv[S_DIR] = sea.direction_rad
        sv[S_K] = sea.wavenumber_rad_m
        sv[S_DRIFT] = sea.drift_force_n
        self.rng[i] = np.uint64(sea.noise_seed)
        self.wave[i] = 0.0
        if m0 > 0:
            _init_wave(self.wave[i], self.rng, i, math.sqrt(m0))
            dz, dphi, dtheta = wave_equilibrium(self.wave[i], sv, float(self.state[i, 5]), self.packed)
            self.state[i, 2] += dz
            self.state[i, 3] += dphi
            self.state[i, 4] += dtheta

    def step(self, command: np.ndarray | None = None) -> None:
        """Advance all vehicles one control step.

        ``command`` (N, 2) = [steering rad, thrust fraction] replaces the stored command;
        None keeps it.
        """
        if command is not None:
            self.command[:] = command
        self._kernel(self.buf, self.rng, self.status, self.packed, self.physics_dt, self.n_sub, self.work)

    @property
    def wave_elevation_m(self) -> np.ndarray:
        return self.wave[:, W_Z2]
