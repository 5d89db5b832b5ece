"""Navigation filter: an extended Kalman filter over a planar kinematic model, vectorised over vehicles.

State per vehicle (7): X = [x, y, psi, u, v, r, b_r] (NED position m, heading rad, body surge and
sway m/s, yaw rate rad/s, gyro yaw-rate bias rad/s). Process model (constant body velocity and
yaw rate, random-walk accelerations; Fossen 2021, "Handbook of Marine Craft Hydrodynamics and
Motion Control", 2nd ed., sec. 13.2-13.3, the kinematic/"constant-velocity" observer models)::

    x' = u cos psi - v sin psi,  y' = u sin psi + v cos psi,  psi' = r,  u' = v' = r' = b_r' = 0 (+ noise)

propagated by one explicit Euler step per control step (F = I + dt J, Q = diag(q) dt). Measurements,
fused as sequential scalar updates (uncorrelated noises; Brown & Hwang, sec. 7.x "sequential processing"):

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

Every vehicle's estimate is kept finite: a vehicle whose state or covariance goes non-finite is
re-initialised from its latest measurements.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .config import SensorConfig, get_sensor_config

NX = 7
X_X, X_Y, X_PSI, X_U, X_V, X_R, X_B = range(NX)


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
        self.pq = np.zeros((self.n, 2))  # latest raw gyro p, q
        self.fresh = np.ones(self.n, dtype=np.bool_)
        self._perfect_state = np.zeros((self.n, 12))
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

    def reset(self, i: int, initial_estimate: np.ndarray) -> None:
        """Initialise vehicle i from a state (12,) in the simulator's layout (e.g. the known start pose,
        or one built from the first measurements); the covariance starts at the sensors' accuracy."""
        s = np.asarray(initial_estimate, dtype=np.float64)
        if s.shape != (12,) or not np.all(np.isfinite(s)):
            raise ValueError(f"initial_estimate must be a finite (12,) state [x, y, z, phi, theta, psi, u, v, w, p, q, "
                             f"r]; got shape {s.shape}")
        if not 0 <= i < self.n:
            raise ValueError(f"vehicle index {i!r} must be in [0, {self.n - 1}]")
        self._perfect_state[i] = s
        self.x[i] = (s[0], s[1], math.atan2(math.sin(s[5]), math.cos(s[5])), s[6], s[7], s[11], 0.0)
        self.P[i] = np.diag(self.p0)
        self.pq[i] = s[9:11]
        self.fresh[i] = False

    # --- EKF blocks ---
    def _predict(self) -> None:
        """X <- f(X) (one Euler step), P <- F P F^T + Q."""
        x, dt = self.x, self.dt
        c, s = np.cos(x[:, X_PSI]), np.sin(x[:, X_PSI])
        u, v = x[:, X_U], x[:, X_V]
        F = np.broadcast_to(np.eye(NX), (self.n, NX, NX)).copy()
        F[:, X_X, X_PSI] = (-u * s - v * c) * dt
        F[:, X_X, X_U] = c * dt
        F[:, X_X, X_V] = -s * dt
        F[:, X_Y, X_PSI] = (u * c - v * s) * dt
        F[:, X_Y, X_U] = s * dt
        F[:, X_Y, X_V] = c * dt
        F[:, X_PSI, X_R] = dt
        x[:, X_X] += (u * c - v * s) * dt
        x[:, X_Y] += (u * s + v * c) * dt
        x[:, X_PSI] += x[:, X_R] * dt
        self.P = F @ self.P @ F.transpose(0, 2, 1)
        self.P[:, range(NX), range(NX)] += self.q

    def _scalar_update(self, mask: np.ndarray, innov: np.ndarray, h: np.ndarray, r: float) -> None:
        """Kalman update with one scalar measurement per vehicle where ``mask``: innovation (N,), H row (N, 7)."""
        if not mask.any():
            return
        Ph = np.einsum("nij,nj->ni", self.P, h)
        S = np.einsum("ni,ni->n", h, Ph) + r
        K = Ph / S[:, None]
        m = mask.astype(np.float64)
        self.x += (m * innov)[:, None] * K
        self.P -= m[:, None, None] * (K[:, :, None] * Ph[:, None, :])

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
        self._predict()
        x = self.x
        n = self.n
        gyro = np.asarray(measurements["gyro_rate"], dtype=np.float64)
        new_gyr = np.asarray(measurements["new_gyro"], dtype=np.bool_) & np.all(np.isfinite(gyro), axis=1)
        self.pq[new_gyr] = gyro[new_gyr, 0:2]
        h = np.zeros((n, NX))
        h[:, X_R] = 1.0
        h[:, X_B] = 1.0
        self._scalar_update(new_gyr, np.nan_to_num(gyro[:, 2]) - x[:, X_R] - x[:, X_B], h, self.r_gyr)
        cmp_ = np.asarray(measurements["compass_heading"], dtype=np.float64)
        new_cmp = np.asarray(measurements["new_compass"], dtype=np.bool_) & np.isfinite(cmp_)
        h = np.zeros((n, NX))
        h[:, X_PSI] = 1.0
        h[:, X_R] = -self.lat_cmp
        inn = np.nan_to_num(cmp_) - (x[:, X_PSI] - self.lat_cmp * x[:, X_R])
        self._scalar_update(new_cmp, np.arctan2(np.sin(inn), np.cos(inn)), h, self.r_cmp)
        gps = np.asarray(measurements["gps_position"], dtype=np.float64)
        sc = np.asarray(measurements["sog_cog"], dtype=np.float64)
        fix = (np.asarray(measurements["new_fix"], dtype=np.bool_) & np.all(np.isfinite(gps), axis=1)
               & np.all(np.isfinite(sc), axis=1))
        if fix.any():
            L = self.lat_gps
            for axis in (0, 1):
                c, s = np.cos(x[:, X_PSI]), np.sin(x[:, X_PSI])
                u, v = x[:, X_U], x[:, X_V]
                h = np.zeros((n, NX))
                if axis == 0:
                    vel = u * c - v * s
                    h[:, X_X], h[:, X_PSI], h[:, X_U], h[:, X_V] = 1.0, L * (u * s + v * c), -L * c, L * s
                else:
                    vel = u * s + v * c
                    h[:, X_Y], h[:, X_PSI], h[:, X_U], h[:, X_V] = 1.0, -L * (u * c - v * s), -L * s, -L * c
                self._scalar_update(fix, np.nan_to_num(gps[:, axis]) - (x[:, axis] - L * vel), h, self.r_gps)
            vm = np.nan_to_num(np.stack([sc[:, 0] * np.cos(sc[:, 1]), sc[:, 0] * np.sin(sc[:, 1])], axis=1))
            for axis in (0, 1):
                c, s = np.cos(x[:, X_PSI]), np.sin(x[:, X_PSI])
                u, v = x[:, X_U], x[:, X_V]
                h = np.zeros((n, NX))
                if axis == 0:
                    pred = u * c - v * s
                    h[:, X_PSI], h[:, X_U], h[:, X_V] = -u * s - v * c, c, -s
                else:
                    pred = u * s + v * c
                    h[:, X_PSI], h[:, X_U], h[:, X_V] = u * c - v * s, s, c
                self._scalar_update(fix, vm[:, axis] - pred, h, self.r_vel)
        x[:, X_PSI] = np.arctan2(np.sin(x[:, X_PSI]), np.cos(x[:, X_PSI]))
        self.P = 0.5 * (self.P + self.P.transpose(0, 2, 1))
        self._guard(gps, cmp_, measurements)
        return self.estimate()

    def _guard(self, gps: np.ndarray, cmp_: np.ndarray, measurements: dict[str, np.ndarray]) -> None:
        """Re-initialise any vehicle whose state or covariance is non-finite or lost positive variance."""
        diag = self.P[:, range(NX), range(NX)]
        bad = ~(np.all(np.isfinite(self.x), axis=1) & np.all(np.isfinite(self.P), axis=(1, 2))
                & np.all(diag > 0, axis=1) & np.all(np.abs(self.x[:, X_U:X_V + 1]) < 50.0, axis=1))
        if not bad.any():
            return
        valid = np.asarray(measurements.get("gps_valid", np.zeros(self.n, bool)), dtype=np.bool_)
        for i in np.flatnonzero(bad):  # rare: only vehicles that failed
            px = gps[i] if valid[i] and np.all(np.isfinite(gps[i])) else np.zeros(2)
            hd = cmp_[i] if math.isfinite(cmp_[i]) else 0.0
            self.x[i] = (px[0], px[1], hd, 0.0, 0.0, 0.0, 0.0)
            self.P[i] = np.diag(self.p0)

    def estimate(self) -> dict[str, np.ndarray]:
        x = self.x
        zeros = np.zeros(self.n)
        return {"position": x[:, 0:2].copy(), "heading": x[:, X_PSI].copy(),
                "velocity_body": np.stack([x[:, X_U], x[:, X_V], zeros], axis=1),
                "rates": np.stack([self.pq[:, 0], self.pq[:, 1], x[:, X_R]], axis=1),
                "roll_pitch": np.zeros((self.n, 2)), "z": zeros.copy(), "gyro_bias": x[:, X_B].copy(),
                "position_std": np.sqrt(0.5 * (self.P[:, X_X, X_X] + self.P[:, X_Y, X_Y]))}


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
