"""Batched, compiled time stepping of N kayaks in N seas.

``advance_vehicle`` advances one vehicle by one control step. Once per control step it refreshes the wave excitation
at the current heading and the mean drift (``sea/loads.py``) and steps the drift modulation, the current and the
gusts; per physics sub-step it moves the steering servo (angle and slew-rate limits, faults) and the thrust lag
exactly (``thruster.py``), evaluates the sea (spectral components at the sub-step's mid-time, or one exact step of
eq. 10), its loads and the water velocity, the thrust and the wind loads, and integrates the 6-DOF model with RK4
(``dynamics.rk4_step``), loads held over the sub-step. The kernel ``_step_impl`` loops it over the batch. The same
Python function is compiled twice, serial (small N: no thread start-up) and ``parallel=True`` over vehicles (large
N), so N = 1 and N = 4096 run the same code; the env's fused step kernel (``asv_gym.envs.kernel``) calls
``advance_vehicle`` too.

RK4 at h = 0.05 s: the stiffest mode is heave/pitch at ~13 rad/s (h w = 0.65, inside RK4's stability region of
~2.8) and a 0.5 Hz wave gets 40 samples per period.

All per-vehicle float data lives in one (N, width) buffer, so a kernel call passes few arguments (numba's call
overhead grows with each one); ``state``, ``actuator``, ``wave``, ``sea``, ``faults``, ``environment`` and
``command`` are views into it (columns declared once in ``columns.py``).

A vehicle whose state leaves the valid domain gets a non-zero ``status`` and is frozen until reset (never
integrated into NaN): STATUS_NONFINITE, STATUS_CAPSIZE (|phi| above ``KayakParams.capsize_roll_rad``: by default
the GZ curve's angle of vanishing stability, 82 deg for the shipped hull), STATUS_PITCH (|theta| above
``max_pitch_rad``, near eq. 4's singularity).
The state is checked after every control step and also before it, so a vehicle reset into
an invalid state is flagged at its first step and left exactly as it was put.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .columns import (
    A_ALPHA,
    A_THRUST,
    C_ACT,
    C_CMD,
    C_ENV,
    C_FAULT,
    C_MEAN,
    C_SEA,
    C_STATE,
    C_WAVE,
    COLUMNS,
    FAULT_DEADBAND,
    FAULT_STEER_OFFSET,
    FAULT_THRUST_LOSS,
    M_X,
    M_Y,
    N_ACT,
    N_FAULT,
    N_MEAN,
    N_STATE,
    N_XSTATE,
    SIM_COLUMNS,
    load_state,
    store_state,
)
from .compile import compile_twice
from .dynamics import rk4_step
from .kinematics import rotation_body_to_ned, wrap_angle_rad
from .params import (
    GRAVITY_M_S2,
    P_AMAX,
    P_ARATE,
    P_G33,
    P_G35,
    P_G44,
    P_G55,
    P_MAXPITCH,
    P_MAXROLL,
    P_MEAN_POS,
    P_MEAN_POS_TC,
    P_MEMORY,
    P_TMAX,
    P_TTHR,
    P_U0,
    P_WATER_LMEAN,
    P_WC,
    P_XP,
    KayakParams,
    pack_params,
)
from .rng import normal_pair
from .sea.current import current_advance, current_ned
from .sea.drift import drift_advance, drift_coefficient_n_m
from .sea.filter import LOAD_LOWPASS_PEAK_FACTOR, encounter_frequency, wave_filter_advance, wave_filter_coefficients
from .sea.layout import (
    CP_A,
    CP_CMU,
    CP_DECAY,
    CP_DRIFT,
    CP_EPS,
    CP_FW,
    CP_J,
    CP_K,
    CP_MU,
    CP_SMU,
    CP_W,
    ENV_CUR_DA,
    ENV_CUR_DIR,
    ENV_CUR_DU,
    ENV_CUR_U,
    ENV_GUST,
    ENV_WIND_DIR,
    ENV_WIND_U,
    N_CP,
    N_ENV,
    N_SEA,
    N_WAVE,
    S_DIR,
    S_K,
    S_LAMBDA,
    S_M0,
    S_MODEL,
    S_NCOMP,
    S_W0,
    W_DELTA,
    W_DFX,
    W_DFY,
    W_KFK,
    W_LP1,
    W_LP2,
    W_PSI_X,
    W_TIME,
    W_UE,
    W_UN,
    W_UNL,
    W_Z1,
    W_Z2,
    WAVE_CALM,
    WAVE_FILTER,
    WAVE_SPECTRAL,
)
from .sea.loads import add_current, calm_sample, filter_sample, refresh_components, spectral_sample
from .sea.states import SeaRealisation
from .sea.wind import gust_advance, wind_loads, wind_to_direction
from .seakeeping_frame import mean_position_advance, mean_position_gain, mean_position_step, start_mean_position  # noqa: F401
from .thruster import (
    propeller_thrust_n,
    servo_slew_rad,
    servo_target_rad,
    thrust_after_loss_n,
    thrust_force_and_moment,
    thrust_lag_gain,
    thrust_lag_step,
)

STATUS_OK, STATUS_NONFINITE, STATUS_CAPSIZE, STATUS_PITCH = 0, 1, 2, 3
STATUS_NAMES = {STATUS_OK: "ok", STATUS_NONFINITE: "non-finite state",
                STATUS_CAPSIZE: "capsized (roll limit)", STATUS_PITCH: "pitch limit (Euler singularity)"}
N_WORK = 7  # scratch rows per vehicle: state (with the radiation memory), 5 RK4 rows, loads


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
def advance_vehicle(i, buf, comp, hx, rng, status, P, h, n_sub, work) -> None:
    """Advance vehicle i (row i of ``buf``, components ``comp[i]``) by one control step of
    ``n_sub`` steps of h s; ``hx`` is the database's excitation table (``sea/loads.py``)."""
    if status[i] != 0:
        return
    row = buf[i]
    # a state put outside the valid domain (reset or written into ``state``) is flagged and
    # frozen as it is, never integrated
    s0 = _domain_status(row[C_STATE:C_STATE + N_STATE], P)
    if s0 != STATUS_OK:
        status[i] = s0
        return
    act = row[C_ACT:C_ACT + N_ACT]
    wave = row[C_WAVE:C_WAVE + N_WAVE]
    wo = W_UNL if P[P_WATER_LMEAN] > 0.0 else W_UN  # the water at the CG, or its waterline mean (v3)
    water = wave[wo:wo + 4]  # water velocity (NED) and the Froude-Krylov roll moment
    sea = row[C_SEA:C_SEA + N_SEA]
    fault = row[C_FAULT:C_FAULT + N_FAULT]
    env = row[C_ENV:C_ENV + N_ENV]
    mean, mean_pos = row[C_MEAN:C_MEAN + N_MEAN], P[P_MEAN_POS] > 0.0  # the seakeeping frame (v2)
    cv = comp[i]
    w = work[i]
    nx = N_XSTATE if P[P_MEMORY] > 0.0 else N_STATE  # RK4 over the hull's states and the radiation memory's
    xi = w[0]
    load_state(row, xi, nx)  # the radiation memory's states too (nx > 12)
    tau = w[6]
    rk_work = w[1:6]
    dmax = P[P_ARATE] * h
    a_thr = thrust_lag_gain(h, P[P_TTHR])
    g_mean = mean_position_gain(h, P[P_MEAN_POS_TC]) if mean_pos else 0.0
    # the servo's target holds for the control step (actuator faults: zero by default)
    a_cmd = servo_target_rad(row[C_CMD], act[A_ALPHA], P[P_AMAX], fault[FAULT_STEER_OFFSET], fault[FAULT_DEADBAND])
    f_cmd = min(1.0, max(0.0, row[C_CMD + 1]))
    model = int(sea[S_MODEL])
    n_comp = int(sea[S_NCOMP])
    # current and wind: their slow variation once per control step
    current_advance(env, rng, i, h * n_sub, P)
    gust_advance(env, rng, i, h * n_sub, P)
    cur_n, cur_e = current_ned(env)
    coef = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    a_lp = 0.0
    dfx = 0.0
    dfy = 0.0
    r_lp = 0.0
    if model != WAVE_CALM:
        drift_advance(wave, rng, i, h * n_sub, P)
        refresh_components(cv, n_comp, wave, xi[5], hx, P)
        mod = 1.0 + wave[W_DELTA]
        dfx = wave[W_DFX] * mod
        dfy = wave[W_DFY] * mod
        if model == WAVE_FILTER:
            we = encounter_frequency(sea[S_W0], xi[6], sea[S_DIR] - xi[5])
            coef = wave_filter_coefficients(sea, we * h)
            wc = min(P[P_WC], LOAD_LOWPASS_PEAK_FACTOR * sea[S_W0])
            a_lp = 1.0 - math.exp(-wc * h)
            r_lp = we / wc
    for _ in range(n_sub):
        # actuators: slew-rate limited steering, first-order thrust lag (exact)
        act[A_ALPHA] = servo_slew_rad(act[A_ALPHA], a_cmd, dmax)
        act[A_THRUST] = thrust_lag_step(act[A_THRUST], f_cmd, a_thr)
        tau[0], tau[1], tau[2], tau[3], tau[4], tau[5] = dfx, dfy, 0.0, 0.0, 0.0, 0.0
        if model == WAVE_SPECTRAL:
            # the waves' phase at the hull's mean position (``seakeeping_frame.py``) or at the hull
            px, py = (mean[M_X], mean[M_Y]) if mean_pos else (xi[0], xi[1])
            spectral_sample(cv, n_comp, wave, wave[W_TIME] + 0.5 * h, px, py, tau)
        elif model == WAVE_FILTER:
            wave_filter_advance(wave, rng, i, coef)
            filter_sample(cv, wave, sea, a_lp, r_lp, tau)
        else:
            calm_sample(wave)
        add_current(wave, cur_n, cur_e)  # the water moves with the waves' orbital velocity plus the current
        # the propeller's advance speed is the surge speed through the water (heading rotation)
        cp, sp = math.cos(xi[5]), math.sin(xi[5])
        u_water = xi[6] - (cp * wave[W_UN] + sp * wave[W_UE])
        thrust = thrust_after_loss_n(propeller_thrust_n(act[A_THRUST], u_water, P[P_TMAX], P[P_U0]),
                                     fault[FAULT_THRUST_LOSS])
        fx, fy, mz = thrust_force_and_moment(thrust, act[A_ALPHA], P[P_XP])
        tau[0] += fx
        tau[1] += fy
        tau[5] += mz
        wind_loads(xi, env, P, tau)
        x0, y0 = xi[0], xi[1]
        rk4_step(xi, tau, water, P, h, rk_work, nx)
        if mean_pos:
            mean_position_advance(mean, x0, y0, xi[0], xi[1], h, g_mean)
        wave[W_TIME] += h
    s1 = _domain_status(xi, P)
    status[i] = s1
    if s1 == STATUS_NONFINITE:
        return
    xi[5] = wrap_angle_rad(xi[5])  # heading in (-pi, pi]
    store_state(row, xi, nx)


def _step_impl(buf, comp, hx, rng, status, P, h, n_sub, work):
    for i in prange(buf.shape[0]):
        advance_vehicle(i, buf, comp, hx, rng, status, P, h, n_sub, work)


_step_serial, _step_parallel = compile_twice(_step_impl)
PARALLEL_THRESHOLD = 256
MAX_COMPONENTS = 512


@njit(cache=True, error_model="numpy")
def _init_filter(wave, rng, i, std):
    """Eq. 10's state drawn from its stationary distribution N(0, m0 I)."""
    n1, n2 = normal_pair(rng, i)
    wave[W_Z1] = std * n1
    wave[W_Z2] = std * n2
    wave[W_LP1] = wave[W_Z1]
    wave[W_LP2] = wave[W_Z2]


@njit(cache=True, error_model="numpy")
def _sample_sea_at_rest(cv, hx, wave, sea, x, y, psi, P, tau):
    """The sea's first-order loads on a vehicle at (x, y, psi) at its current sea time, into tau."""
    model = int(sea[S_MODEL])
    n = int(sea[S_NCOMP])
    refresh_components(cv, n, wave, psi, hx, P)
    for j in range(6):
        tau[j] = 0.0
    if model == WAVE_SPECTRAL:
        spectral_sample(cv, n, wave, wave[W_TIME], x, y, tau)
    elif model == WAVE_FILTER:
        filter_sample(cv, wave, sea, 0.0, 0.0, tau)


class BatchSimulator:
    """N kayaks, their actuators and seas, advanced together by the compiled kernel.

    Views (float64): ``state`` (N, 12) = [x, y, z, phi, theta, psi, u, v, w, p, q, r] (NED,
    rad, body velocities), ``actuator`` (N, 2) = [steering angle rad, thrust fraction],
    ``wave`` (N, N_WAVE), ``sea`` (N, N_SEA) and ``environment`` (N, N_ENV) (layouts in
    ``sea/layout.py``), ``faults`` (N, N_FAULT) (``columns.py``), ``command`` (N, 2) =
    [steering rad, thrust fraction]; ``status`` (N,) int8; ``comp`` (N,
    n_components, N_CP) the harmonic components of each vehicle's sea.
    ``extra_columns`` reserves buffer columns for a caller (the env) after SIM_COLUMNS.
    """

    def __init__(self, num_vehicles: int, params: KayakParams | None = None,
                 physics_dt: float = 0.05, control_dt: float = 0.1, extra_columns: int = 0,
                 n_components: int = 32) -> None:
        if isinstance(num_vehicles, bool) or int(num_vehicles) < 1:
            raise ValueError(f"num_vehicles = {num_vehicles!r} must be >= 1")
        if not (0 < physics_dt <= 0.05):
            raise ValueError(f"physics_dt = {physics_dt!r} s must be in (0, 0.05]")
        n_sub = round(control_dt / physics_dt)
        if not (control_dt > 0 and n_sub >= 1 and abs(n_sub * physics_dt - control_dt) < 1e-9):
            raise ValueError(
                f"control_dt = {control_dt!r} s must be a positive whole multiple of physics_dt = {physics_dt!r} s")
        if isinstance(n_components, bool) or not isinstance(n_components, (int, np.integer)) or not (
                1 <= n_components <= MAX_COMPONENTS):
            raise ValueError(f"n_components = {n_components!r} must be an integer in [1, {MAX_COMPONENTS}]")
        self.n = int(num_vehicles)
        self.params = params if params is not None else KayakParams()
        if not isinstance(self.params, KayakParams):
            raise TypeError(f"params must be a KayakParams, got {type(self.params).__name__}")
        self.packed = pack_params(self.params)
        db = self.params.hydro
        x = db.excitation.copy()
        x[:, :, 3] -= db.froude_krylov[:, :, 3]  # roll: the Froude-Krylov part goes with the GZ curve
        fk4 = db.froude_krylov[:, :, 3:4]
        self.hx = np.ascontiguousarray(np.concatenate([x.real, x.imag, fk4.real, fk4.imag], axis=2))
        self._omega_grid = db.omega_rad_s
        self.physics_dt = float(physics_dt)
        self.control_dt = float(control_dt)
        self.n_sub = int(n_sub)
        self.n_components = int(n_components)
        self.buf = np.zeros((self.n, SIM_COLUMNS + int(extra_columns)))
        self.comp = np.zeros((self.n, N_CP, self.n_components))
        self._bind_views()
        self.rng = np.zeros(self.n, dtype=np.uint64)
        self.status = np.zeros(self.n, dtype=np.int8)
        self.work = np.zeros((self.n, N_WORK, N_XSTATE))
        self.parallel = self.n >= PARALLEL_THRESHOLD
        self._kernel = _step_parallel if self.parallel else _step_serial

    def _bind_views(self) -> None:
        sim = self.buf[:, :SIM_COLUMNS]
        self.state = COLUMNS.view(sim, "STATE")
        self.actuator = COLUMNS.view(sim, "ACT")
        self.wave = COLUMNS.view(sim, "WAVE")
        self.sea = COLUMNS.view(sim, "SEA")
        self.faults = COLUMNS.view(sim, "FAULT")
        self.environment = COLUMNS.view(sim, "ENV")
        self.command = COLUMNS.view(sim, "CMD")
        self.radiation_memory = COLUMNS.view(sim, "RAD")
        self.mean_position = COLUMNS.view(sim, "MEAN")

    def __setstate__(self, state: dict) -> None:
        # pickle and deepcopy turn the views into independent copies: rebind them to buf
        self.__dict__.update(state)
        self._bind_views()

    def _frequency_index(self, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Index and weight of frequencies ``w`` in the database grid, clamped to its ends."""
        grid = self._omega_grid
        j = np.clip(np.searchsorted(grid, w) - 1, 0, grid.size - 2)
        fw = np.clip((w - grid[j]) / (grid[j + 1] - grid[j]), 0.0, 1.0)
        return j.astype(float), fw

    def _set_components(self, i: int, sea: SeaRealisation) -> int:
        """Fill vehicle i's component table; returns the number of components in use."""
        p = self.params
        cv = self.comp[i]
        cv[:] = 0.0
        if sea.wave_model == "spectral":
            w = np.asarray(sea.frequencies_rad_s, dtype=float)
            mu = np.asarray(sea.directions_rad, dtype=float)
            amp = np.asarray(sea.amplitudes_m, dtype=float)
            eps = np.asarray(sea.phases_rad, dtype=float)
            if w.size != self.n_components:
                raise ValueError(f"sea has {w.size} components; this simulator holds n_components = "
                                 f"{self.n_components}")
        else:  # filter: row 0 carries the peak frequency, its drift uses a = sqrt(2 m0)
            w = np.array([sea.w0_rad_s])
            mu = np.array([sea.direction_rad])
            amp = np.array([math.sqrt(2.0 * sea.m0_m2)])
            eps = np.zeros(1)
        n = w.size
        k = w * w / GRAVITY_M_S2
        cv[CP_W, :n] = w
        cv[CP_K, :n] = k
        cv[CP_CMU, :n] = np.cos(mu)
        cv[CP_SMU, :n] = np.sin(mu)
        cv[CP_MU, :n] = mu
        cv[CP_A, :n] = amp
        cv[CP_EPS, :n] = eps
        cv[CP_J, :n], cv[CP_FW, :n] = self._frequency_index(w)
        cv[CP_DRIFT, :n] = [drift_coefficient_n_m(a, kk, p.draft_m, p.drift_reflection_coefficient)
                            for a, kk in zip(amp, k, strict=True)]
        cv[CP_DECAY, :n] = np.exp(-0.5 * k * p.draft_m)
        return n

    def reset_vehicle(self, i: int, sea: SeaRealisation, state: np.ndarray | None = None,
                      steering_rad: float = 0.0, thrust_fraction: float = 0.0) -> None:
        """Put vehicle i at ``state`` (default: at rest at the origin) in the sea ``sea``.

        The sea starts in its stationary state (eq. 10's filter drawn from its stationary
        distribution; the spectral components at t = 0), so there is no wave spin-up, and the
        hull starts riding that wave: heave, roll and pitch are taken about the quasi-static
        equilibrium under the first-order loads of that instant (C [z, phi, theta] = tau) and
        the water's orbital velocity is added to the hull's velocity. Dropped at rest onto a
        6 m sea the hull would start metres off the surface.
        """
        self.state[i] = 0.0 if state is None else state
        self.radiation_memory[i] = 0.0  # the hull starts with no past motion
        start_mean_position(self.state[i], self.mean_position[i])
        self.actuator[i] = (steering_rad, thrust_fraction)
        self.command[i] = (steering_rad, thrust_fraction)
        self.status[i] = STATUS_OK
        m0 = sea.m0_m2
        sv = self.sea[i]
        sv[:] = 0.0
        sv[S_W0] = sea.w0_rad_s
        sv[S_LAMBDA] = sea.damping_ratio
        sv[S_M0] = m0
        sv[S_DIR] = sea.direction_rad
        sv[S_K] = sea.wavenumber_rad_m
        self.rng[i] = np.uint64(sea.noise_seed)
        self.wave[i] = 0.0
        self.faults[i] = 0.0
        self.environment[i] = 0.0
        self.comp[i] = 0.0
        if m0 <= 0.0:
            sv[S_MODEL] = WAVE_CALM
            return
        self.wave[i, W_PSI_X] = math.nan  # forces the first excitation refresh
        sv[S_MODEL] = WAVE_SPECTRAL if sea.wave_model == "spectral" else WAVE_FILTER
        sv[S_NCOMP] = self._set_components(i, sea)
        if sea.wave_model == "filter":
            _init_filter(self.wave[i], self.rng, i, math.sqrt(m0))
        x = self.state[i]
        tau = np.zeros(6)
        _sample_sea_at_rest(self.comp[i], self.hx, self.wave[i], sv, float(x[0]), float(x[1]), float(x[5]),
                            self.packed, tau)
        P = self.packed
        det = P[P_G33] * P[P_G55] - P[P_G35] ** 2
        dz = (P[P_G55] * tau[2] - P[P_G35] * tau[4]) / det
        dtheta = (P[P_G33] * tau[4] - P[P_G35] * tau[2]) / det
        dphi = (tau[3] + self.wave[i, W_KFK]) / P[P_G44]
        x[2] += dz
        x[3] += max(-0.5, min(0.5, dphi))
        x[4] += max(-0.5, min(0.5, dtheta))
        # ride with the water: its orbital velocity in body axes, R^T v_water (eq. 2 transposed)
        R = np.array(rotation_body_to_ned(float(x[3]), float(x[4]), float(x[5])))
        wo = W_UNL if P[P_WATER_LMEAN] > 0.0 else W_UN  # the velocity the dynamics take as the water's
        x[6:9] += R.T @ self.wave[i, wo:wo + 3]
        start_mean_position(self.state[i], self.mean_position[i])

    def set_current_and_wind(self, i: int, current_m_s: float = 0.0, current_direction_rad: float = 0.0,
                             wind_m_s: float = 0.0, wind_from_rad: float = 0.0) -> None:
        """Vehicle i's mean current (speed, direction it flows toward) and wind (speed at the
        windage, meteorological direction it comes from), after ``reset_vehicle``; the hull
        starts moving with the current, and the slow variations start at zero."""
        ev = self.environment[i]
        ev[ENV_CUR_U], ev[ENV_CUR_DIR] = float(current_m_s), float(current_direction_rad)
        ev[ENV_WIND_U], ev[ENV_WIND_DIR] = float(wind_m_s), wind_to_direction(float(wind_from_rad))
        ev[ENV_CUR_DU] = ev[ENV_CUR_DA] = ev[ENV_GUST] = 0.0
        x = self.state[i]
        R = np.array(rotation_body_to_ned(float(x[3]), float(x[4]), float(x[5])))
        c = current_m_s * np.array([math.cos(current_direction_rad), math.sin(current_direction_rad), 0.0])
        x[6:9] += R.T @ c
        start_mean_position(self.state[i], self.mean_position[i])

    def set_actuator_faults(self, i: int, steering_offset_rad: float = 0.0, deadband_rad: float = 0.0,
                            thrust_loss: float = 0.0) -> None:
        """Vehicle i's actuator faults for the episode (after ``reset_vehicle``): a constant
        steering offset (rad; the servo's zero is off), a deadband (rad; command changes smaller
        than it do not move the servo) and a thrust-loss fraction in [0, 1)."""
        fv = self.faults[i]
        fv[FAULT_STEER_OFFSET], fv[FAULT_DEADBAND] = steering_offset_rad, deadband_rad
        fv[FAULT_THRUST_LOSS] = thrust_loss

    def step(self, command: np.ndarray | None = None) -> None:
        """Advance all vehicles one control step.

        ``command`` (N, 2) = [steering rad, thrust fraction] replaces the stored command;
        None keeps it.
        """
        if command is not None:
            self.command[:] = command
        self._kernel(self.buf, self.comp, self.hx, self.rng, self.status, self.packed, self.physics_dt,
                     self.n_sub, self.work)

    @property
    def wave_elevation_m(self) -> np.ndarray:
        return self.wave[:, W_Z2]
