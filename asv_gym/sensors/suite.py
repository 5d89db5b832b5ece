"""``SensorSuite``: GPS (``gps.py``), compass (``compass.py``) and gyro (``gyro.py``) of N vehicles,
measured by one compiled kernel per control step.

The suite keeps, per vehicle, a ring buffer of past true states (latency), the fix and sample
clocks (update rates), the GPS Gauss-Markov error, the gyro bias and a SplitMix64 stream
(``asv_gym.physics.rng``) seeded at ``reset`` from the caller's numpy Generator. One compiled
call (``_measure_impl``, serial below 256 vehicles, parallel above, as the simulator) measures
the whole batch; each vehicle's draws come from its own stream, in the order GPS, compass, gyro,
so the result does not depend on the batch or the kernel. Buffer layouts: ``layout.py``.

Update rates and latency: a sensor of rate f samples at t0 + k / f (t0: the first ``measure`` after
``reset``); a control step at time t reads the samples with t0 + k / f <= t (tolerance 1e-9 s),
at most one per step (the newest), holding the last value in between. Latencies are whole
control steps ``round(L / control_dt)`` into the ring buffer of truths passed to ``measure``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from ..physics.simulator import PARALLEL_THRESHOLD, compile_twice
from .compass import compass_sample
from .config import MAX_LATENCY_S, SensorConfig, get_sensor_config
from .gps import gps_error_step, gps_position_sample, sog_cog_sample, true_sog_cog
from .gyro import gyro_sample
from .layout import (
    F_CMP,
    F_FIX,
    F_GYRO,
    F_VALID,
    M_COG,
    M_COMPASS,
    M_GPS,
    M_GYRO,
    M_SOG,
    N_F,
    N_M,
    N_V,
    Q_CMP_PER,
    Q_GPS_PER,
    Q_GYR_PER,
    Q_LC,
    Q_LG,
    Q_LY,
    Q_SG,
    Q_SGM,
    Q_SW,
    SUITE,
    V_BIAS,
    V_GM,
    V_NCMP,
    V_NGPS,
    V_NGYR,
    V_T0,
    V_TBIAS,
    V_TGPS,
)

_EPS_T = 1e-9  # s: a sample due at t counts at a step at t despite float sums of control_dt


@njit(cache=True, inline="always", error_model="numpy")
def _due(clk, i, k_count, period, t) -> bool:
    """True when the sample after ``clk[i, k_count]`` samples is due at t; advances the count past t."""
    nxt = clk[i, V_T0] + clk[i, k_count] * period
    if t + _EPS_T < nxt:
        return False
    # newest sample at or before t (a sensor slower than expected skips none; a faster one gives 1/step)
    k = math.floor((t + _EPS_T - clk[i, V_T0]) / period)
    clk[i, k_count] = k + 1.0
    return True


@njit(cache=True, inline="always", error_model="numpy")
def measure_inline(i, truth, t, hist, head, fresh, vs, rng, Q, out, flags) -> None:
    """Vehicle i's measurements of this control step (module docstring), written into its rows of
    ``out`` (layout M_*) and ``flags`` (F_*); ``vs`` holds its clocks, GPS error and gyro bias (V_*)."""
    H = hist.shape[1]
    clk = vs
    gm = vs[:, V_GM:V_GM + 2]
    bias = vs[:, V_BIAS:V_BIAS + 3]
    gps = out[:, M_GPS:M_GPS + 2]
    sog_cog = out[:, M_SOG:M_SOG + 2]
    gyro = out[:, M_GYRO:M_GYRO + 3]
    lg, lc, ly = int(Q[Q_LG]), int(Q[Q_LC]), int(Q[Q_LY])
    ok = True
    for j in range(12):
        if not math.isfinite(truth[i, j]):
            ok = False
    ti = t[i]
    if fresh[i]:
        for k in range(H):
            for j in range(12):
                hist[i, k, j] = truth[i, j] if ok else 0.0
        head[i] = 0
        fresh[i] = False
        clk[i, V_T0] = ti
        clk[i, V_NGPS] = 0.0
        clk[i, V_NCMP] = 0.0
        clk[i, V_NGYR] = 0.0
        clk[i, V_TGPS] = ti
        clk[i, V_TBIAS] = ti
    else:
        prev = head[i]
        h = (prev + 1) % H
        for j in range(12):  # a non-finite truth row is replaced by the previous one (held)
            hist[i, h, j] = truth[i, j] if ok else hist[i, prev, j]
        head[i] = h
    # --- GPS ---
    fix = _due(clk, i, V_NGPS, Q[Q_GPS_PER], ti)
    flags[i, F_FIX] = fix
    if fix:
        d = hist[i, (head[i] - lg) % H]
        gps_error_step(gm[i], rng, i, ti - clk[i, V_TGPS], Q)
        clk[i, V_TGPS] = ti
        gps_position_sample(d, gm[i], rng, i, Q, gps[i])
        sog_cog_sample(d, rng, i, Q, sog_cog[i])
        flags[i, F_VALID] = True
    # --- compass ---
    cmp_due = _due(clk, i, V_NCMP, Q[Q_CMP_PER], ti)
    flags[i, F_CMP] = cmp_due
    if cmp_due:
        out[i, M_COMPASS] = compass_sample(hist[i, (head[i] - lc) % H], rng, i, Q)
    # --- gyro ---
    gyr_due = _due(clk, i, V_NGYR, Q[Q_GYR_PER], ti)
    flags[i, F_GYRO] = gyr_due
    if gyr_due:
        dtb = max(0.0, ti - clk[i, V_TBIAS])
        clk[i, V_TBIAS] = ti
        gyro_sample(hist[i, (head[i] - ly) % H], bias[i], dtb, rng, i, Q, gyro[i])


# numba-inlined where the env's sensor pass calls it (~8 % off the N = 1024 pass); a prange loop calls the plain
# function (numba's parfor analysis rejects inlined ones)
@njit(cache=True, error_model="numpy")
def measure_vehicle(i, truth, t, hist, head, fresh, vs, rng, Q, out, flags) -> None:
    """``measure_inline`` as a function of its own."""
    measure_inline(i, truth, t, hist, head, fresh, vs, rng, Q, out, flags)


def _measure_impl(truth, t, hist, head, fresh, vs, rng, Q, out, flags):
    for i in prange(truth.shape[0]):
        measure_vehicle(i, truth, t, hist, head, fresh, vs, rng, Q, out, flags)


_measure_serial, _measure_parallel = compile_twice(_measure_impl)


class SensorSuite:
    """GPS, compass and gyro of N vehicles, measured once per control step.

    ``reset(i, rng)`` before a vehicle's first ``measure``; ``measure(true_state, time_s)`` with the
    simulator's state (N, 12) = [x, y, z, phi, theta, psi, u, v, w, p, q, r] (NED, body velocities)
    and each vehicle's time (s), called once per control step of ``control_dt``.
    """

    def __init__(self, num_vehicles: int, config: str | SensorConfig = "paper", control_dt: float = 0.1) -> None:
        if isinstance(num_vehicles, bool) or not isinstance(num_vehicles, (int, np.integer)) or num_vehicles < 1:
            raise ValueError(f"num_vehicles = {num_vehicles!r} must be an integer >= 1")
        if isinstance(control_dt, bool) or not isinstance(control_dt, (int, float)) or not (
                math.isfinite(control_dt) and control_dt > 0):
            raise ValueError(f"control_dt = {control_dt!r} s must be a finite number > 0")
        self.n = int(num_vehicles)
        self.config = c = get_sensor_config(config)
        self.control_dt = float(control_dt)
        lat = [c.gps_latency_s, c.compass_latency_s, c.gyro_latency_s]
        self.latency_steps = np.array([round(x / self.control_dt) for x in lat], dtype=np.int64)
        depth = int(math.ceil(MAX_LATENCY_S / self.control_dt)) + 1
        self.hist = np.zeros((self.n, max(2, min(depth, int(self.latency_steps.max()) + 1)), 12))
        self.head = np.zeros(self.n, dtype=np.int64)
        self.fresh = np.ones(self.n, dtype=np.bool_)
        self._kernel = _measure_parallel if self.n >= PARALLEL_THRESHOLD else _measure_serial
        self.vs = np.zeros((self.n, N_V))
        self.out = np.zeros((self.n, N_M))
        self.flags = np.zeros((self.n, N_F), dtype=np.bool_)
        self.rng = np.zeros(self.n, dtype=np.uint64)
        sigma = c.gps_sigma_m
        t_avg = max(1.0 / c.gyro_rate_hz, self.control_dt)
        lg, lc, ly = self.latency_steps.astype(float)
        self.packed = SUITE.pack(
            GPS_PER=1.0 / c.gps_rate_hz, CMP_PER=1.0 / c.compass_rate_hz, GYR_PER=1.0 / c.gyro_rate_hz,
            TAU=c.gps_correlation_time_s, SGM=sigma * math.sqrt(1.0 - c.gps_white_fraction),
            SW=sigma * math.sqrt(c.gps_white_fraction), SV=c.gps_velocity_noise_m_s, SC=c.compass_noise_rad,
            CI=math.cos(c.magnetic_inclination_rad), SI=math.sin(c.magnetic_inclination_rad),
            SG=c.gyro_noise_density_rad_s_sqrt_hz / math.sqrt(t_avg), QB=c.gyro_bias_random_walk_rad_s_sqrt_s,
            LG=lg, LC=lc, LY=ly)

    @property
    def gps_gm_sigma_m(self) -> float:
        return float(self.packed[Q_SGM])

    @property
    def gps_white_sigma_m(self) -> float:
        return float(self.packed[Q_SW])

    @property
    def gyro_white_sigma_rad_s(self) -> float:
        return float(self.packed[Q_SG])

    def reset(self, i: int, rng: np.random.Generator) -> None:
        """Start vehicle i afresh; every draw comes from ``rng`` (the env's ``np_random``).

        Draws, in this order: the stationary Gauss-Markov GPS error (2), the gyro bias (3) and the
        seed of the vehicle's SplitMix64 stream for the per-sample noise. The clocks start at the
        next ``measure`` (a GPS fix, a compass and a gyro sample at once).
        """
        if not isinstance(rng, np.random.Generator):
            raise TypeError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
        if not 0 <= i < self.n:
            raise ValueError(f"vehicle index {i!r} must be in [0, {self.n - 1}]")
        c = self.config
        self.vs[i] = 0.0
        self.vs[i, V_GM:V_GM + 2] = rng.normal(0.0, 1.0, 2) * self.packed[Q_SGM]
        self.vs[i, V_BIAS:V_BIAS + 3] = rng.normal(0.0, 1.0, 3) * c.gyro_bias_rad_s
        self.rng[i] = np.uint64(rng.integers(0, 2**63 - 1, dtype=np.int64))
        self.fresh[i] = True
        self.out[i] = 0.0
        self.flags[i] = False

    def measure(self, true_state: np.ndarray, time_s: np.ndarray) -> dict[str, np.ndarray]:
        """Measurements of this control step (copies; angles in rad, (-pi, pi]).

        Keys: ``gps_position`` (N, 2) [north, east] m, ``sog_cog`` (N, 2) [speed over ground m/s,
        course over ground rad], ``gps_valid`` (N,) (a fix has arrived since reset), ``new_fix``
        (N,) (a fix arrived this step), ``compass_heading`` (N,), ``new_compass`` (N,),
        ``gyro_rate`` (N, 3) [p, q, r] rad/s, ``new_gyro`` (N,), ``time`` (N,); the named arrays are views of
        ``packed`` (N, 8) and ``flags`` (N, 4) (``M_*`` / ``F_*`` columns), which the filter reads. With the perfect
        (``"ideal"``) config the values are the truth, every mask True, plus ``state`` (N, 12), a copy
        of the true state.
        """
        x = np.asarray(true_state, dtype=np.float64)
        if x.shape != (self.n, 12):
            raise ValueError(f"true_state has shape {x.shape}; expected ({self.n}, 12)")
        t = np.asarray(time_s, dtype=np.float64)
        if t.shape == ():
            t = np.full(self.n, float(t))
        if t.shape != (self.n,) or not math.isfinite(float(t.sum())):
            raise ValueError(f"time_s must be finite, a scalar or of shape ({self.n},); got {time_s!r}")
        if self.config.perfect:
            ones = np.ones(self.n, dtype=np.bool_)
            x = x.copy()
            return {"gps_position": x[:, 0:2].copy(), "sog_cog": true_sog_cog(x), "gps_valid": ones,
                    "new_fix": ones.copy(), "compass_heading": x[:, 5].copy(), "new_compass": ones.copy(),
                    "gyro_rate": x[:, 9:12].copy(), "new_gyro": ones.copy(), "time": t.copy(), "state": x}
        self._kernel(np.ascontiguousarray(x), np.ascontiguousarray(t), self.hist, self.head, self.fresh, self.vs,
                     self.rng, self.packed, self.out, self.flags)
        return measurement_dict(self.out.copy(), self.flags.copy(), t.copy())

    @property
    def bias(self) -> np.ndarray:
        """Current gyro biases (N, 3) rad/s (a view; the truth the filter tries to estimate)."""
        return self.vs[:, V_BIAS:V_BIAS + 3]

    @property
    def gps_error_gauss_markov(self) -> np.ndarray:
        """Current Gauss-Markov part of the GPS error (N, 2) m (a view)."""
        return self.vs[:, V_GM:V_GM + 2]


def measurement_dict(out: np.ndarray, flags: np.ndarray, t: np.ndarray) -> dict[str, np.ndarray]:
    """Named views of one measurement buffer (N, 8) and its flags (N, 4); ``packed`` / ``flags`` are the
    buffers themselves (what ``NavigationFilter.update`` reads when present)."""
    return {"gps_position": out[:, M_GPS:M_GPS + 2], "sog_cog": out[:, M_SOG:M_COG + 1],
            "gps_valid": flags[:, F_VALID], "new_fix": flags[:, F_FIX], "compass_heading": out[:, M_COMPASS],
            "new_compass": flags[:, F_CMP], "gyro_rate": out[:, M_GYRO:M_GYRO + 3], "new_gyro": flags[:, F_GYRO],
            "time": t, "packed": out, "flags": flags}



__all__ = ["SensorSuite", "measure_inline", "measure_vehicle", "measurement_dict"]
