"""Classical path-following baseline: integral line-of-sight guidance (ILOS, Borhaug et al.
2008) + PID heading autopilot + allocation to the vectored thruster (docs/sources.md §4).

Guidance. The path near the reference point is taken as its osculating circle (curvature
kappa from the observation; a straight line when kappa = 0). The hull's closest point on it
is at arc angle theta = atan2(kappa a, 1 - kappa c) from the reference point (a, c the
along/cross-track errors) and the hull's offset from it is
y_e = (2c - kappa (a^2 + c^2)) / (1 + rho), rho = sqrt((kappa a)^2 + (1 - kappa c)^2)
(= c on a line). Using the closest point, not the reference point, matters with
``reference_timing="clock"``: at fixed speed the hull falls behind the time-parameterised
reference in turns and waves (measured with fixed thrust, after 120 s in sea 3 on the circle
and figure-eight: 6-8 m on average, up to 12-13 m), and steering onto the reference point's
tangent line instead adds a heading lag ~ lag / R (20-30 deg on the 25 m figure-eight loops)
that feeds the lag. With the default hull timing of ``rudder`` mode the reference point is
already the closest point and both coincide.

    psi_d = pi_p - atan((y_e + sigma y_int) / Delta),  y_int_dot = Delta y_e / (Delta^2 + (y_e + sigma y_int)^2)

with pi_p = psi_ref + theta the path angle at the closest point. The integral state removes
the crab angle under wave drift. Delta = 8 m, sigma = 0.5 (tuned below).

Autopilot. N_d = -K_p psi~ - K_d (r - r_d) - K_i int psi~ + N_ff with psi~ = psi - psi_d
wrapped, K_p = M66 w_n^2, K_d = M66 (2 zeta w_n - 1 / T_yaw), K_i = K_p w_n / 10 (docs/sources.md
§4 form; w_n = 1 rad/s, zeta = 1; M66 and T_yaw from ``KayakParams``). The yaw-rate
reference r_d = kappa_p U_p / (1 - kappa y_e) + d(chi_LOS)/dt uses the curvature of the
circle through the reference point and the first two preview points (the path 2-4 s ahead:
a turn starts before the reference point reaches it) and N_ff is the hull's yaw damping at
r_d (``HullModel.yaw_damping``). The heading integrator stops while the allocation is
saturated in the direction it would grow (anti-windup) and is clamped to 30 % of the yaw
authority.

Allocation. alpha = asin(N_d / (x_p F)), F the delivered thrust from the observed thrust
fraction and surge speed, saturated at +/-35 deg (x_p < 0: positive alpha turns to port).
``rudder_thrust`` mode adds the along-track speed controller of ``common.along_track_thrust``
(surge-drag feed-forward + PD on the along-track error, (s + 0.3)^2), which also lets the hull
hold station over the slow ``hover`` reference.

State. ``state[:, 0]`` = y_int (m s), ``state[:, 1]`` = the heading integral (rad s), one row
per env, zeroed where ``episode_start`` is True; the controller object itself keeps none.

Tuning: sea state 3, 16 envs per trajectory (seed 2000 + i, default random initial state),
mean over envs of the RMS cross-track error after 30 s, averaged over the six trajectories
(hover in ``rudder_thrust``): Delta 6 / 8 / 10 m with sigma 0.5 gave 0.48 / 0.51 / 0.56 m and
sigma = 2 0.61-0.77 m; w_n 0.7 / 1.0 / 1.5 changed it by < 0.01 m. Delta = 6 m matched 8 m on
the curved paths (within 0.04 m) and was better on the line and hover, at ~25 % more rudder
activity (std of the per-step steering change); 8 m was kept, nearer docs/sources.md's 10-20 m.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .common import BasePolicy, along_track_thrust, ground_velocity, preview_curvature


@dataclass(frozen=True)
class LOSPIDGains:
    """Gains of ``LOSPIDController`` (see the module docstring)."""

    lookahead_m: float = 8.0  # Delta
    ilos_gain: float = 0.5  # sigma
    wn_rad_s: float = 1.0  # autopilot natural frequency
    zeta: float = 1.0  # autopilot damping ratio
    ti_factor: float = 10.0  # T_i = ti_factor / w_n
    integral_limit_frac: float = 0.3  # |K_i z| <= this fraction of the yaw authority
    preview_feedforward: bool = True  # curvature for r_d from the preview points
    a_p_along: float = 0.09  # along-track PD (rudder_thrust mode)
    a_d_along: float = 0.6


class LOSPIDController(BasePolicy):
    """ILOS guidance + PID heading autopilot + vectored-thruster allocation (module docstring)."""

    state_size = 2

    def __init__(self, env: Any, gains: LOSPIDGains | None = None) -> None:
        super().__init__(env)
        self.gains = g = gains or LOSPIDGains()
        m66, t_yaw = self.hull.m66, self.config.params.yaw_time_constant_s
        self.kp = m66 * g.wn_rad_s**2
        self.kd = max(0.0, m66 * (2.0 * g.zeta * g.wn_rad_s - 1.0 / t_yaw))
        self.ki = self.kp * g.wn_rad_s / g.ti_factor

    def _act(self, d: dict[str, np.ndarray], state: np.ndarray | None) -> tuple[
            np.ndarray, np.ndarray | None, np.ndarray]:
        g, hull, dt = self.gains, self.hull, self.dt
        assert state is not None
        state = state.copy()
        kappa = d["reference_curvature"]
        a, c = d["along_track_error"], d["cross_track_error"]
        # closest point on the osculating circle: arc angle theta, offset e (= c on a line)
        theta = np.arctan2(kappa * a, 1.0 - kappa * c)
        rho = np.sqrt((kappa * a) ** 2 + (1.0 - kappa * c) ** 2)
        e = (2.0 * c - kappa * (a * a + c * c)) / (1.0 + rho)
        vx, vy = ground_velocity(d)
        ct, st = np.cos(theta), np.sin(theta)
        speed, e_dot = ct * vx + st * vy, -st * vx + ct * vy  # along / across the path tangent

        delta, sigma = g.lookahead_m, g.ilos_gain
        y_int = state[:, 0]
        y_int_dot = delta * e / (delta**2 + (e + sigma * y_int) ** 2)
        y_int = y_int + dt * y_int_dot
        ye = e + sigma * y_int
        den = delta**2 + ye**2
        chi = -np.arctan(ye / delta)
        psi_tilde = d["heading_error"] - theta - chi
        psi_tilde = np.arctan2(np.sin(psi_tilde), np.cos(psi_tilde))
        chi_dot = -delta * (e_dot + sigma * y_int_dot) / den
        k_ff = preview_curvature(d, kappa) if g.preview_feedforward else kappa
        r_d = k_ff * speed / np.maximum(1.0 - kappa * e, 0.5) + chi_dot

        r, z = d["r"], state[:, 1]
        thrust = hull.thrust_n(d["thrust_fraction"], d["u"])
        n_avail = hull.lever * np.maximum(thrust, 1.0) * math.sin(hull.alpha_max)
        n = -self.kp * psi_tilde - self.kd * (r - r_d) - self.ki * z - hull.yaw_damping(d["u"], np.zeros_like(r), r_d)
        # anti-windup: hold the integral while saturated in the direction it would grow
        grow = (np.abs(n) >= n_avail) & (np.sign(n) == -np.sign(psi_tilde))
        z = np.where(grow, z, z + dt * psi_tilde)
        z_max = g.integral_limit_frac * n_avail / max(self.ki, 1e-9)
        state[:, 0], state[:, 1] = y_int, np.clip(z, -z_max, z_max)

        alpha = hull.steering_for_moment(n, thrust)
        f = along_track_thrust(d, hull, g.a_p_along, g.a_d_along) if self.act_dim == 2 else None
        return alpha, f, state
