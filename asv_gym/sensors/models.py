"""Batched sensor models: GPS (position + SOG/COG), uncompensated magnetic compass, gyro.

``SensorSuite`` keeps, per vehicle, a ring buffer of past true states (latency), the fix and
sample clocks (update rates), the GPS Gauss-Markov error, the gyro bias and a SplitMix64 stream
(``asv_gym.physics.rng``) seeded at ``reset`` from the caller's numpy Generator. One compiled
call (``_measure_impl``, serial below 256 vehicles, parallel above, as the simulator) measures
the whole batch; each vehicle's draws come from its own stream, so the result does not depend on
the batch or the kernel.

GPS error per axis (north, east), stepped exactly between fixes t_{k-1} -> t_k (dt = t_k - t_{k-1};
first-order Gauss-Markov = Ornstein-Uhlenbeck, exact discretisation, as in Brown & Hwang,
"Introduction to Random Signals and Applied Kalman Filtering")::

    b_k = exp(-dt / T) b_{k-1} + sigma_gm sqrt(1 - exp(-2 dt / T)) n_k,   n_k ~ N(0, 1)
    p_k = p_true(t_k - L) + b_k + sigma_w w_k

drawn from the stationary N(0, sigma_gm^2) at reset. SOG/COG: the true horizontal velocity over
ground (eq. 2, v_ned = R_i^b v_b) plus white per-axis noise, as speed and course atan2(v_e, v_n).

Compass (uncompensated, level-mounted magnetometer; declination 0, so the reference is true
north). The Earth field in NED is ``m_n = B [cos I, 0, sin I]`` (I > 0: field dipping down). The
magnetometer measures ``m_b = R^T m_n`` (R = R_i^b of eq. 2, ZYX), and a compass without tilt
compensation takes the heading as if the body were level::

    psi_m = atan2(-m_b,y, m_b,x) + noise

Written out at pitch 0: m_b = B [cos I cos psi, -cos I sin psi cos phi + sin I sin phi, ...], so

    psi_m = atan2(cos I sin psi cos phi - sin I sin phi, cos I cos psi)

and the tilt error e = psi_m - psi is, at heading north (psi = 0),

    e = -atan(tan I sin phi)                                       (*)

(roll to starboard, phi > 0, reads a heading to port of the truth in the northern hemisphere),
vanishing at psi = +/- 90 deg to first order in phi. (*) is the "atan(tan(I) sin(phi))" figure of
docs/sources.md section 2 (9.5 deg at 10 deg roll, I = 44 deg); the model implements the full vector
expression above, pitch included, not (*) alone.

Gyro: body rates [p, q, r] of the delayed truth + bias + white noise. The bias is a per-episode
constant drawn N(0, sigma_b^2) at reset plus a random walk of density q_b (b += q_b sqrt(dt) n per
sample). The white noise is that of the average of the samples over the reading interval
T_avg = max(1 / rate, control_dt): sigma = ND / sqrt(T_avg) (ND the rate noise density).

Update rates and latency: a sensor of rate f samples at t0 + k / f (t0: the first ``measure`` after
``reset``); a control step at time t reads the samples with t0 + k / f <= t (tolerance 1e-9 s),
at most one per step (the newest), holding the last value in between. Latencies are whole
control steps ``round(L / control_dt)`` into the ring buffer of truths passed to ``measure``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from ..physics.kinematics import rotation_body_to_ned, wrap_angle_rad
from ..physics.rng import normal_pair
from ..physics.simulator import PARALLEL_THRESHOLD, compile_twice
from .config import MAX_LATENCY_S, SensorConfig, get_sensor_config

_EPS_T = 1e-9  # s: a sample due at t counts at a step at t despite float sums of control_dt

# per-vehicle float clock/state columns of SensorSuite._clk
(K_T0, K_NGPS, K_NCMP, K_NGYR, K_TGPS, K_TBIAS, V_GM, V_BIAS, N_V) = (0, 1, 2, 3, 4, 5, 6, 8, 11)
# measurement buffer columns (SensorSuite.out) and flags (SensorSuite.flags)
M_GPS, M_SOG, M_COG, M_COMPASS, M_GYRO, N_M = 0, 2, 3, 4, 5, 8
F_VALID, F_FIX, F_CMP, F_GYRO, N_F = range(5)
# packed constants of the kernel
(Q_GPS_PER, Q_CMP_PER, Q_GYR_PER, Q_TAU, Q_SGM, Q_SW, Q_SV, Q_SC, Q_CI, Q_SI, Q_SG, Q_QB, Q_LG, Q_LC, Q_LY,
 N_Q) = range(16)


@njit(cache=True, inline="always", error_model="numpy")
def compass_heading_uncompensated(phi: float, theta: float, psi: float, cos_i: float, sin_i: float) -> float:
    """Heading (rad) of a level-assumed magnetometer on a body at Euler angles (phi, theta, psi).

    m_b = R_i^b(phi, theta, psi)^T [cos I, 0, sin I] (eq. 2), psi_m = atan2(-m_b,y, m_b,x); see the
    module docstring for the derivation and its north-heading limit -atan(tan I sin phi).
    """
    R = rotation_body_to_ned(phi, theta, psi)
    mbx = R[0][0] * cos_i + R[2][0] * sin_i
    mby = R[0][1] * cos_i + R[2][1] * sin_i
    return math.atan2(-mby, mbx)


@njit(cache=True, inline="always", error_model="numpy")
def _due(clk, i, k_count, period, t) -> bool:
    """True when the sample after ``clk[i, k_count]`` samples is due at t; advances the count past t."""
    nxt = clk[i, K_T0] + clk[i, k_count] * period
    if t + _EPS_T < nxt:
        return False
    # newest sample at or before t (a sensor slower than expected skips none; a faster one gives 1/step)
    k = math.floor((t + _EPS_T - clk[i, K_T0]) / period)
    clk[i, k_count] = k + 1.0
    return True


@njit(cache=True, error_model="numpy")
def measure_vehicle(i, truth, t, hist, head, fresh, vs, rng, Q, out, flags) -> None:
    """Vehicle i's measurements of this control step (module docstring), written into its rows of
    ``out`` (layout M_*) and ``flags`` (F_*); ``vs`` holds its clocks (K_*), GPS error and gyro bias."""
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
        clk[i, K_T0] = ti
        clk[i, K_NGPS] = 0.0
        clk[i, K_NCMP] = 0.0
        clk[i, K_NGYR] = 0.0
        clk[i, K_TGPS] = ti
        clk[i, K_TBIAS] = ti
    else:
        prev = head[i]
        h = (prev + 1) % H
        for j in range(12):  # a non-finite truth row is replaced by the previous one (held)
            hist[i, h, j] = truth[i, j] if ok else hist[i, prev, j]
        head[i] = h
    # --- GPS ---
    fix = _due(clk, i, K_NGPS, Q[Q_GPS_PER], ti)
    flags[i, F_FIX] = fix
    if fix:
        d = hist[i, (head[i] - lg) % H]
        dt = ti - clk[i, K_TGPS]
        a = math.exp(-dt / Q[Q_TAU])
        s = Q[Q_SGM] * math.sqrt(max(0.0, 1.0 - a * a))
        n1, n2 = normal_pair(rng, i)
        gm[i, 0] = a * gm[i, 0] + s * n1
        gm[i, 1] = a * gm[i, 1] + s * n2
        clk[i, K_TGPS] = ti
        w1, w2 = normal_pair(rng, i)
        gps[i, 0] = d[0] + gm[i, 0] + Q[Q_SW] * w1
        gps[i, 1] = d[1] + gm[i, 1] + Q[Q_SW] * w2
        R = rotation_body_to_ned(d[3], d[4], d[5])
        vn = R[0][0] * d[6] + R[0][1] * d[7] + R[0][2] * d[8]
        ve = R[1][0] * d[6] + R[1][1] * d[7] + R[1][2] * d[8]
        v1, v2 = normal_pair(rng, i)
        vn += Q[Q_SV] * v1
        ve += Q[Q_SV] * v2
        sog_cog[i, 0] = math.sqrt(vn * vn + ve * ve)
        sog_cog[i, 1] = math.atan2(ve, vn)
        flags[i, F_VALID] = True
    # --- compass ---
    cmp_due = _due(clk, i, K_NCMP, Q[Q_CMP_PER], ti)
    flags[i, F_CMP] = cmp_due
    if cmp_due:
        d = hist[i, (head[i] - lc) % H]
        c1, _ = normal_pair(rng, i)
        heading = compass_heading_uncompensated(d[3], d[4], d[5], Q[Q_CI], Q[Q_SI])
        out[i, M_COMPASS] = wrap_angle_rad(heading + Q[Q_SC] * c1)
    # --- gyro ---
    gyr_due = _due(clk, i, K_NGYR, Q[Q_GYR_PER], ti)
    flags[i, F_GYRO] = gyr_due
    if gyr_due:
        d = hist[i, (head[i] - ly) % H]
        dtb = max(0.0, ti - clk[i, K_TBIAS])
        clk[i, K_TBIAS] = ti
        qb = Q[Q_QB] * math.sqrt(dtb)
        b1, b2 = normal_pair(rng, i)
        b3, g1 = normal_pair(rng, i)
        g2, g3 = normal_pair(rng, i)
        bias[i, 0] += qb * b1
        bias[i, 1] += qb * b2
        bias[i, 2] += qb * b3
        gyro[i, 0] = d[9] + bias[i, 0] + Q[Q_SG] * g1
        gyro[i, 1] = d[10] + bias[i, 1] + Q[Q_SG] * g2
        gyro[i, 2] = d[11] + bias[i, 2] + Q[Q_SG] * g3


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
        self.packed = np.array([
            1.0 / c.gps_rate_hz, 1.0 / c.compass_rate_hz, 1.0 / c.gyro_rate_hz, c.gps_correlation_time_s,
            sigma * math.sqrt(1.0 - c.gps_white_fraction), sigma * math.sqrt(c.gps_white_fraction),
            c.gps_velocity_noise_m_s, c.compass_noise_rad, math.cos(c.magnetic_inclination_rad),
            math.sin(c.magnetic_inclination_rad), c.gyro_noise_density_rad_s_sqrt_hz / math.sqrt(t_avg),
            c.gyro_bias_random_walk_rad_s_sqrt_s, *self.latency_steps.astype(float)])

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
            return {"gps_position": x[:, 0:2].copy(), "sog_cog": _sog_cog(x), "gps_valid": ones,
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


def _sog_cog(x: np.ndarray) -> np.ndarray:
    """True [speed, course] over ground of states (N, 12): horizontal part of R_i^b v_b (eq. 2)."""
    phi, th, psi = x[:, 3], x[:, 4], x[:, 5]
    u, v, w = x[:, 6], x[:, 7], x[:, 8]
    cf, sf, ct, st, cp, sp = np.cos(phi), np.sin(phi), np.cos(th), np.sin(th), np.cos(psi), np.sin(psi)
    vn = ct * cp * u + (cp * st * sf - cf * sp) * v + (cp * st * cf + sf * sp) * w
    ve = ct * sp * u + (sp * st * sf + cf * cp) * v + (sp * st * cf - sf * cp) * w
    return np.stack([np.hypot(vn, ve), np.arctan2(ve, vn)], axis=1)
