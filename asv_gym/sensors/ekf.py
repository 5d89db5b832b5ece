"""Navigation filter: an extended Kalman filter over a planar kinematic model, vectorised over vehicles.

State per vehicle (7): X = [x, y, psi, u, v, r, b_r] (NED position m, heading rad, body surge and
sway m/s, yaw rate rad/s, gyro yaw-rate bias rad/s). Process model (constant body velocity and
yaw rate, random-walk accelerations: the kinematic "constant-velocity" model of marine navigation
filters, Fossen 2021, "Handbook of Marine Craft Hydrodynamics and Motion Control", 2nd ed.)::

    x' = u cos psi - v sin psi,  y' = u sin psi + v cos psi,  psi' = r,  u' = v' = r' = b_r' = 0 (+ noise)

propagated by one explicit Euler step per control step (F = I + dt J, Q = diag(q) dt). Measurements,
fused as sequential scalar updates (exact for uncorrelated measurement noises; D. Simon,
"Optimal State Estimation", 2006, sequential Kalman filtering):

* gyro (each new sample): z = r + b_r,
* compass (each new sample): z = psi(t - L_c) ~ psi - L_c r, innovation wrapped to (-pi, pi],
* GPS position (each new fix): z = p(t - L_g) ~ p - L_g v_ned (latency compensated to first order),
* GPS velocity (each new fix): [SOG cos COG, SOG sin COG] = v_ned.

The Gauss-Markov part of the GPS error is not observable from the GPS alone (only its sum with the
position is measured), so the filter cannot remove it; it averages out the white part and the
stale-fix lag. The GPS noise is entered with its full variance (CEP / 1.1774)^2 per axis.
Compass tilt error and roll/pitch: the suite has no accelerometer, so the filter has no attitude
estimate: ``roll_pitch`` is zero and the compass noise is inflated by the tilt error of a
``FilterTuning.roll_std_rad`` roll (``tan I * sigma_phi``). p and q are the raw gyro rates.

One compiled call (``_ekf_impl``, serial below 256 vehicles, parallel above, as the simulator) loops
over the vehicles (7x7 algebra written out; a numpy
version batched over vehicles cost ~0.4 ms per call at N = 1, 60 times an env step).

Every vehicle's estimate is kept finite: a vehicle whose state or covariance goes non-finite is
re-initialised from its latest measurements.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from ..physics.kinematics import wrap_angle_rad
from ..physics.simulator import PARALLEL_THRESHOLD, compile_twice
from .config import SensorConfig, get_sensor_config
from .layout import (
    C_DT,
    C_LCMP,
    C_LGPS,
    C_P0,
    C_Q,
    C_RCMP,
    C_RGPS,
    C_RGYR,
    C_RVEL,
    E_BIAS,
    E_PSTD,
    EKF_CONSTANTS,
    F_CMP,
    F_FIX,
    F_GYRO,
    F_VALID,
    M_COG,
    M_COMPASS,
    M_GPS,
    M_GYRO,
    M_SOG,
    N_E,
    N_F,
    N_M,
    NX,
    X_B,
    X_PSI,
    X_R,
    X_U,
    X_V,
    X_X,
    X_Y,
)


@njit(cache=True, inline="always", error_model="numpy")
def _scalar_update(x, P, cols, hv, innov, r, ph) -> None:
    """Kalman update with one scalar measurement z (innovation z - h(x), variance r) whose Jacobian row h is
    zero but at the ascending columns ``cols`` (values ``hv``): K = P h / (h P h + r), x += K innov,
    P -= K (P h)^T (P symmetric).

    P h and h P h sum only the terms of h's nonzero columns, in the dense sums' order: a zero h entry's term
    is +-0 and changes no sum (which starts at +0 or r, and so is never -0); a non-finite P entry that such a
    term would spread stays non-finite in P through the update, and the filter re-initialises the vehicle
    either way (``ekf_inline``), so every stored value has the dense update's bits."""
    for a in range(NX):
        acc = 0.0
        for j in range(len(cols)):
            acc += P[a, cols[j]] * hv[j]
        ph[a] = acc
    S = r
    for j in range(len(cols)):
        S += hv[j] * ph[cols[j]]
    for a in range(NX):
        k = ph[a] / S
        x[a] += k * innov
        for b in range(NX):
            P[a, b] -= k * ph[b]


@njit(cache=True, inline="always", error_model="numpy")
def _predict(x, P, q, dt) -> None:
    """X <- f(X) by one Euler step of the kinematic model; P <- F P F^T + Q dt, F = I + dt df/dX.

    F differs from I only in rows x, y (columns psi, u, v) and psi (column r), so F P changes only rows 0-2
    and (F P) F^T only columns 0-2: both products are written out in place (1/4 of the dense 7x7 products),
    each new entry from the old values it needs, read first."""
    c, s = math.cos(x[X_PSI]), math.sin(x[X_PSI])
    u, v = x[X_U], x[X_V]
    f02, f03, f04 = (-u * s - v * c) * dt, c * dt, -s * dt
    f12, f13, f14 = (u * c - v * s) * dt, s * dt, c * dt
    x[X_X] += (u * c - v * s) * dt
    x[X_Y] += (u * s + v * c) * dt
    x[X_PSI] += x[X_R] * dt
    for b in range(NX):  # P <- F P: rows 0-2
        p2, p3, p4 = P[2, b], P[3, b], P[4, b]
        n0 = P[0, b] + f02 * p2 + f03 * p3 + f04 * p4
        n1 = P[1, b] + f12 * p2 + f13 * p3 + f14 * p4
        P[2, b] = p2 + dt * P[5, b]
        P[0, b], P[1, b] = n0, n1
    for a in range(NX):  # P <- P F^T: columns 0-2
        t2, t3, t4 = P[a, 2], P[a, 3], P[a, 4]
        P[a, 0] = P[a, 0] + f02 * t2 + f03 * t3 + f04 * t4
        P[a, 1] = P[a, 1] + f12 * t2 + f13 * t3 + f14 * t4
        P[a, 2] = t2 + dt * P[a, 5]
    for a in range(NX):
        P[a, a] += q[a]


@njit(cache=True, inline="always", error_model="numpy")
def ekf_inline(i, X, PP, work, C, meas, flags, est) -> None:
    """One EKF step of vehicle i: predict, then the gyro, compass, GPS position and velocity updates;
    writes its estimate row (E_* layout: the simulator's 12 state columns, gyro bias, position std)."""
    gps = meas[:, M_GPS:M_GPS + 2]
    sog_cog = meas[:, M_SOG:M_COG + 1]
    compass = meas[:, M_COMPASS]
    gyro = meas[:, M_GYRO:M_GYRO + 3]
    valid, new_fix, new_cmp, new_gyr = flags[:, F_VALID], flags[:, F_FIX], flags[:, F_CMP], flags[:, F_GYRO]
    p0 = C[C_P0:C_P0 + NX]
    ph = work[i, 0]
    q = C[C_Q:C_Q + NX]
    L, Lc = C[C_LGPS], C[C_LCMP]
    x, P = X[i], PP[i]
    _predict(x, P, q, C[C_DT])
    if new_gyr[i] and math.isfinite(gyro[i, 0]) and math.isfinite(gyro[i, 1]) and math.isfinite(gyro[i, 2]):
        est[i, 9], est[i, 10] = gyro[i, 0], gyro[i, 1]  # p, q: raw gyro
        _scalar_update(x, P, (X_R, X_B), (1.0, 1.0), gyro[i, 2] - x[X_R] - x[X_B], C[C_RGYR], ph)
    if new_cmp[i] and math.isfinite(compass[i]):
        _scalar_update(x, P, (X_PSI, X_R), (1.0, -Lc), wrap_angle_rad(compass[i] - (x[X_PSI] - Lc * x[X_R])),
                       C[C_RCMP], ph)
    if (new_fix[i] and math.isfinite(gps[i, 0]) and math.isfinite(gps[i, 1]) and math.isfinite(sog_cog[i, 0])
            and math.isfinite(sog_cog[i, 1])):
        # position, latency compensated: z = p - L v_ned
        c, s = math.cos(x[X_PSI]), math.sin(x[X_PSI])
        u, v = x[X_U], x[X_V]
        _scalar_update(x, P, (X_X, X_PSI, X_U, X_V), (1.0, L * (u * s + v * c), -L * c, L * s),
                       gps[i, 0] - (x[X_X] - L * (u * c - v * s)), C[C_RGPS], ph)
        c, s = math.cos(x[X_PSI]), math.sin(x[X_PSI])
        u, v = x[X_U], x[X_V]
        _scalar_update(x, P, (X_Y, X_PSI, X_U, X_V), (1.0, -L * (u * c - v * s), -L * s, -L * c),
                       gps[i, 1] - (x[X_Y] - L * (u * s + v * c)), C[C_RGPS], ph)
        vn = sog_cog[i, 0] * math.cos(sog_cog[i, 1])
        ve = sog_cog[i, 0] * math.sin(sog_cog[i, 1])
        # velocity over ground: z = v_ned = R(psi) [u, v]
        c, s = math.cos(x[X_PSI]), math.sin(x[X_PSI])
        u, v = x[X_U], x[X_V]
        _scalar_update(x, P, (X_PSI, X_U, X_V), (-u * s - v * c, c, -s), vn - (u * c - v * s), C[C_RVEL], ph)
        c, s = math.cos(x[X_PSI]), math.sin(x[X_PSI])
        u, v = x[X_U], x[X_V]
        _scalar_update(x, P, (X_PSI, X_U, X_V), (u * c - v * s, s, c), ve - (u * s + v * c), C[C_RVEL], ph)
    x[X_PSI] = wrap_angle_rad(x[X_PSI])
    ok = True
    for a in range(NX):
        if not math.isfinite(x[a]):
            ok = False
        for b in range(a + 1, NX):
            m = 0.5 * (P[a, b] + P[b, a])
            P[a, b] = m
            P[b, a] = m
        for b in range(NX):
            if not math.isfinite(P[a, b]):
                ok = False
        if not P[a, a] > 0.0:
            ok = False
    if abs(x[X_U]) > 50.0 or abs(x[X_V]) > 50.0 or abs(x[X_R]) > 50.0:
        ok = False
    if not ok:  # re-initialise from the latest measurements (rare: erratic truth)
        fin = valid[i] and math.isfinite(gps[i, 0]) and math.isfinite(gps[i, 1])
        x[X_X] = gps[i, 0] if fin else 0.0
        x[X_Y] = gps[i, 1] if fin else 0.0
        x[X_PSI] = compass[i] if math.isfinite(compass[i]) else 0.0
        for a in range(X_U, NX):
            x[a] = 0.0
        for a in range(NX):
            for b in range(NX):
                P[a, b] = p0[a] if a == b else 0.0
    e = est[i]
    e[0], e[1], e[2], e[3], e[4], e[5] = x[X_X], x[X_Y], 0.0, 0.0, 0.0, x[X_PSI]
    e[6], e[7], e[8], e[11] = x[X_U], x[X_V], 0.0, x[X_R]
    e[E_BIAS] = x[X_B]
    e[E_PSTD] = math.sqrt(max(0.0, 0.5 * (P[X_X, X_X] + P[X_Y, X_Y])))


@dataclass(frozen=True)
class FilterTuning:
    """Process-noise densities and initial uncertainties of the EKF (tuning, not physics: estimates)."""

    surge_accel_psd: float = 0.2
    """(m/s^2)^2 s: surge velocity random walk; wave orbital surge of the small hull, estimate."""
    sway_accel_psd: float = 0.2
    """(m/s^2)^2 s: sway velocity random walk (wave drift, turning), estimate."""
    yaw_accel_psd: float = 0.5
    """(rad/s^2)^2 s: yaw rate random walk; the gyro measures r every step, so this may be generous."""
    position_psd: float = 1e-4
    """m^2/s: a floor on the position random walk (unmodelled heave/roll coupling), estimate."""
    roll_std_rad: float = math.radians(3.0)
    """Roll spread assumed for the compass tilt-error inflation (code 3-4 sea), estimate."""
    initial_velocity_std_m_s: float = 0.5
    initial_rate_std_rad_s: float = 0.1


# inlined where the env's sensor pass calls it; a prange loop calls the plain function (as suite.measure_vehicle)
@njit(cache=True, error_model="numpy")
def ekf_vehicle(i, X, PP, work, C, meas, flags, est) -> None:
    """``ekf_inline`` as a function of its own."""
    ekf_inline(i, X, PP, work, C, meas, flags, est)


def _ekf_impl(X, PP, work, C, meas, flags, est):
    for i in prange(X.shape[0]):
        ekf_vehicle(i, X, PP, work, C, meas, flags, est)


_ekf_serial, _ekf_parallel = compile_twice(_ekf_impl)


class NavigationFilter:
    """EKF of N vehicles over ``SensorSuite.measure`` output; ``update`` once per control step."""

    def __init__(self, num_vehicles: int, config: str | SensorConfig = "paper", control_dt: float = 0.1,
                 tuning: FilterTuning | None = None) -> None:
        if isinstance(num_vehicles, bool) or not isinstance(num_vehicles, (int, np.integer)) or num_vehicles < 1:
            raise ValueError(f"num_vehicles = {num_vehicles!r} must be an integer >= 1")
        if isinstance(control_dt, bool) or not isinstance(control_dt, (int, float)) or not (
                math.isfinite(control_dt) and control_dt > 0):
            raise ValueError(f"control_dt = {control_dt!r} s must be a finite number > 0")
        self.n = int(num_vehicles)
        self.config = c = get_sensor_config(config)
        self.tuning = t = tuning if tuning is not None else FilterTuning()
        self.dt = float(control_dt)
        self.x = np.zeros((self.n, NX))
        self.P = np.zeros((self.n, NX, NX))
        self.est = np.zeros((self.n, N_E))
        self.fresh = np.ones(self.n, dtype=np.bool_)
        self.work = np.zeros((self.n, 1, NX))  # P h of a scalar update
        self._kernel = _ekf_parallel if self.n >= PARALLEL_THRESHOLD else _ekf_serial
        gps_var = c.gps_sigma_m ** 2
        self.r_gps = gps_var
        self.r_vel = max(c.gps_velocity_noise_m_s, 1e-3) ** 2
        self.r_cmp = c.compass_noise_rad ** 2 + (math.tan(c.magnetic_inclination_rad) * t.roll_std_rad) ** 2
        self.r_cmp = max(self.r_cmp, 1e-8)
        t_avg = max(1.0 / c.gyro_rate_hz, self.dt)
        self.r_gyr = max((c.gyro_noise_density_rad_s_sqrt_hz / math.sqrt(t_avg)) ** 2, 1e-10)
        self.lat_gps = round(c.gps_latency_s / self.dt) * self.dt
        self.lat_cmp = round(c.compass_latency_s / self.dt) * self.dt
        self.q = np.array([t.position_psd, t.position_psd, 1e-6, t.surge_accel_psd, t.sway_accel_psd,
                           t.yaw_accel_psd, c.gyro_bias_random_walk_rad_s_sqrt_s ** 2 + 1e-12]) * self.dt
        self.p0 = np.array([gps_var, gps_var, self.r_cmp, t.initial_velocity_std_m_s ** 2,
                            t.initial_velocity_std_m_s ** 2, t.initial_rate_std_rad_s ** 2,
                            max(c.gyro_bias_rad_s, 1e-4) ** 2])
        self.consts = EKF_CONSTANTS.pack(DT=self.dt, RGPS=self.r_gps, RVEL=self.r_vel, RCMP=self.r_cmp,
                                         RGYR=self.r_gyr, LGPS=self.lat_gps, LCMP=self.lat_cmp, Q=self.q, P0=self.p0)

    def reset(self, i: int, initial_estimate: np.ndarray) -> None:
        """Initialise vehicle i from a state (12,) in the simulator's layout (e.g. the known start pose,
        or one built from the first measurements); the covariance starts at the sensors' accuracy."""
        s = np.asarray(initial_estimate, dtype=np.float64)
        if s.shape != (12,) or not np.all(np.isfinite(s)):
            raise ValueError(f"initial_estimate must be a finite (12,) state [x, y, z, phi, theta, psi, u, v, w, p, q, "
                             f"r]; got shape {s.shape}")
        if not 0 <= i < self.n:
            raise ValueError(f"vehicle index {i!r} must be in [0, {self.n - 1}]")
        self.x[i] = (s[0], s[1], wrap_angle_rad(s[5]), s[6], s[7], s[11], 0.0)
        self.P[i] = np.diag(self.p0)
        self.est[i] = 0.0
        self.est[i, :12] = s
        self.fresh[i] = False

    def update(self, measurements: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        """One control step: predict, fuse this step's new samples, return the estimate.

        Returns ``position`` (N, 2) [x, y] m, ``heading`` (N,) rad in (-pi, pi], ``velocity_body`` (N, 3)
        [u, v, 0] m/s, ``rates`` (N, 3) [p, q, r] rad/s (p, q raw gyro; r bias-corrected), ``roll_pitch``
        (N, 2) (zero: no attitude sensor), ``z`` (N,) (zero), ``gyro_bias`` (N,) rad/s and
        ``position_std`` (N,) m (sqrt of the mean position variance). With the perfect config the
        fields are the true state's (``measurements["state"]``), exactly.
        """
        if self.config.perfect:
            s = np.asarray(measurements["state"], dtype=np.float64)
            return {"position": s[:, 0:2].copy(), "heading": s[:, 5].copy(), "velocity_body": s[:, 6:9].copy(),
                    "rates": s[:, 9:12].copy(), "roll_pitch": s[:, 3:5].copy(), "z": s[:, 2].copy(),
                    "gyro_bias": np.zeros(self.n), "position_std": np.zeros(self.n)}
        if self.fresh.any():
            raise RuntimeError(f"NavigationFilter.reset was not called for vehicles {np.flatnonzero(self.fresh)}")
        meas, flags = measurements.get("packed"), measurements.get("flags")
        if not (isinstance(meas, np.ndarray) and meas.shape == (self.n, N_M) and meas.dtype == np.float64
                and isinstance(flags, np.ndarray) and flags.shape == (self.n, N_F) and flags.dtype == np.bool_):
            meas, flags = pack_measurements(measurements, self.n)
        self._kernel(self.x, self.P, self.work, self.consts, np.ascontiguousarray(meas), np.ascontiguousarray(flags),
                     self.est)
        return self.estimate()

    def estimate(self) -> dict[str, np.ndarray]:
        """The current estimate (keys as ``update``'s; arrays are views of one fresh copy)."""
        e = self.est.copy()
        return {"position": e[:, 0:2], "heading": e[:, 5], "velocity_body": e[:, 6:9], "rates": e[:, 9:12],
                "roll_pitch": e[:, 3:5], "z": e[:, 2], "gyro_bias": e[:, E_BIAS], "position_std": e[:, E_PSTD]}


def pack_measurements(m: dict[str, np.ndarray], n: int) -> tuple[np.ndarray, np.ndarray]:
    """(N, 8) float and (N, 4) bool buffers (``models.M_*`` / ``F_*`` layout) from named measurement arrays."""
    meas = np.empty((n, N_M))
    meas[:, M_GPS:M_GPS + 2] = m["gps_position"]
    meas[:, M_SOG:M_COG + 1] = m["sog_cog"]
    meas[:, M_COMPASS] = m["compass_heading"]
    meas[:, M_GYRO:M_GYRO + 3] = m["gyro_rate"]
    flags = np.empty((n, N_F), dtype=np.bool_)
    flags[:, F_VALID] = m["gps_valid"]
    flags[:, F_FIX] = m["new_fix"]
    flags[:, F_CMP] = m["new_compass"]
    flags[:, F_GYRO] = m["new_gyro"]
    return meas, flags


def estimated_state(estimate: dict[str, np.ndarray]) -> np.ndarray:
    """The estimate as an (N, 12) state [x, y, z, phi, theta, psi, u, v, w, p, q, r] in the simulator's layout,
    to feed the env's observe kernel in place of the true state (with ``"ideal"``: the truth, exactly)."""
    pos = np.asarray(estimate["position"], dtype=np.float64)
    n = pos.shape[0]
    out = np.empty((n, 12))
    out[:, 0:2] = pos
    out[:, 2] = estimate.get("z", np.zeros(n))
    out[:, 3:5] = estimate["roll_pitch"]
    out[:, 5] = estimate["heading"]
    out[:, 6:9] = estimate["velocity_body"]
    out[:, 9:12] = estimate["rates"]
    return out
