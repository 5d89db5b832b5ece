"""The paper's controller: Lyapunov attitude regulation (eqs. 12-15) plus position
regulation (eqs. 16-18), each turned into a steering angle and summed into the rudder.

Attitude (eq. 12). With zeta = [roll, pitch, heading_error] and omega = [p, q, r]:

    M_thrust = -(L_ib(zeta)^T K zeta + B omega + M_bodydr + M_EST)

The paper prints L_ib K zeta; eq. 15 needs zeta^T K L_ib omega = omega^T (L_ib^T K zeta)
to cancel, so the transpose is used (the two agree at zero roll and pitch). Only the yaw
row is actuated (eq. 9: M_thrust = [0, 0, x_p F sin alpha]), so the yaw row of the law is
realised as alpha_att = asin(M_z / (x_p F)), saturated at +/-35 deg. K = diag(k_phi,
k_theta, k_psi), B = diag(b_phi, b_theta, b_psi); the roll and pitch gains only enter the
yaw row through the Euler-rate coupling (L_13, L_23) and are kept small (K > 0 but the
servo does not chase the wave-driven roll and pitch, which the hull's hydrostatics damp).

* ``M_bodydr`` (model-based, from ``KayakParams``): minus the hull's hydrodynamic yaw
  moment at the observed (u, v, r): linear + quadratic yaw damping N_r (1 + c|r|) r,
  strip-theory cross-flow drag, and the Munk moment (M22 - M11) u v, plus the yaw row of
  the Coriolis term, (M55 - M44) p q. The paper drops omega^T S(J omega) omega = 0, true
  only with all three rows actuated; with yaw alone its yaw row remains, and in oblique
  seas roll and pitch move with the same wave slope, so p q has a non-zero mean (10-s mean
  up to ~40 N m in the literal paper sea, ~6 N m in ``paper_consistent``, < 1 N m in sea 3,
  against the thruster's ~52 N m yaw authority at cruise). Cancelling it is what keeps
  the heading in waves.
* ``M_EST`` (robust, bounded): M_max sat(r / eps_r), the boundary-layer form of the
  paper's "M_EST > max M_waves" term acting along omega (eq. 15 needs omega^T M_EST >=
  omega^T M_waves). The sea's first-order yaw moment (the database's X_6, up to ~400 N m per
  metre of wave amplitude in quartering seas at 5 rad/s) is not observed, so this bounded term
  and the feedback are all the controller has against it.
  M_max = 5 N m (~10 % of the authority), eps_r = 0.1 rad/s. It cannot exceed the largest
  wave-group moment of the literal paper sea (that exceeds the actuator), and larger or
  thinner layers (15 N m, 0.02 rad/s) cost accuracy in the measurements below.

Lyapunov function (eq. 13): V = 1/2 (zeta^T K zeta + omega^T J omega), J the rigid-body
inertia (``KayakParams.inertia_kg_m2``). With the hull's own damping cancelled and
M66 the yaw inertia with added mass, the heading loop is M66 r_dot = -k_psi psi_e - b_psi r
(unsaturated) and dV/dt = k psi r (1 - Izz/M66) - (Izz/M66) b r^2 - ..., negative along
the overdamped heading response (poles -0.27 and -2.1 rad/s with the default gains).

Position (eq. 17). As printed, F = -F_bodydr - F_EST - R^-1(chi_1 m + chi_2) is not
dimensionally consistent and V_2 (eq. 18) mixes chi_1 and chi_2; it is read as the PD law
the derivation implies, on the position error expressed in the reference frame,

    F_ref = -m (A_p e + A_d e_dot) - F_EST,   F_b = R(zeta)^T F_ref    (A_p, A_d > 0)

with V_2 = 1/2 (e^T A_p e + e_dot^T e_dot), dV_2/dt = -e_dot^T A_d e_dot - e_dot^T (F_EST -
F_waves) / m for the idealised double integrator e_ddot = F / m. Realisation:

* Lateral (cross-track) row -> steering. The thruster's own lateral force F sin(alpha)
  cannot hold a lateral force: it comes with the yaw moment x_p F sin(alpha) (x_p < 0) that
  turns the bow away, and in steady state yaw balance forces alpha -> 0. A kayak makes
  lateral force by turning, so the body-frame lateral demand F_y,b is realised as the yaw
  moment |x_p| F_y,b that turns the bow toward it: alpha_pos = asin(|x_p| F_y,b / (x_p F))
  (= -asin(F_y,b / F), the mirror of the direct thrust angle). The Lyapunov argument is
  then only that of the idealised subsystem; the closed loop is designed on the linearised
  chain alpha -> r -> psi_e -> e_dot = U sin(psi_e) (below).
* ``F_bodydr`` lateral: not cancelled. The hull's sway drag is what resists wave drift
  while the hull crabs; cancelling it through the turning realisation would demand a
  standing yaw moment and so a standing offset.
* ``F_EST`` (robust, bounded): F_max sat(e_dot / eps_v), along chi_2 as in the V_2
  derivation; F_max = 3 N, eps_v = 0.5 m/s. The drift force of the literal paper sea
  (28 N mean, up to 56 N) exceeds what a lateral demand can get from a 48 N thrust at
  +/-35 deg; the drift is met by the crab angle instead, and larger F_max or thinner
  layers (10 N, 0.1 m/s) make the position loop limit-cycle.
* Along-track row (``rudder_thrust`` mode only): F_x = D(u) - m (a_px e_x + a_dx e_x_dot) /
  cos(psi_e), ``F_bodydr`` being the surge resistance D(u), converted to a thrust fraction
  (``common.along_track_thrust``). In ``rudder`` mode the cruise thrust is held.

The two steering angles are summed (the paper's introduction) and clipped to +/-35 deg.

Gains (``LyapunovGains.design``). Linearising with the drag, Munk and Coriolis moments
cancelled, e_dot = U psi_e and M66 r_dot = M_z, the summed law gives
M66 e''' + b_psi e'' + (k_psi + |x_p| m a_d U) e' + |x_p| m a_p U e = 0. A triple pole at
-w (w = 0.8 rad/s) fixes b_psi = 3 M66 w, the e' coefficient 3 M66 w^2 (of which a share
0.3 is k_psi, the rest A_d) and A_p = M66 w^3 / (|x_p| m U). With the default KayakParams:
k_psi = 35.8 N m/rad, b_psi = 149 N m s/rad, A_p = 0.191 s^-2, A_d = 0.502 s^-1 (M66 = 62.1 kg m^2
with the BEM database's yaw added mass).

Tuned on the paper scenario (10 m off the line, heading +10 deg, 120 s) over 20-30 wave
seeds (0 + i and 1000 + i, training range; tests and reports use the held-out test seeds)
in calm water, ``paper`` and ``paper_consistent``: w in 0.3..1.0 and the share in 0.1..0.5.
In calm water w = 0.6-0.9 with share 0.3 all get below 1 m for good in 13-14 s (w = 1.0:
15 s; share <= 0.15: 19 s with an overshoot); in the literal paper sea w = 0.8 gave the
largest fraction within 0.5 m (0.795 against 0.786 at 0.7 and 0.791 at 0.9). The decisive
term was the Coriolis compensation: without it the literal paper sea gave 0.34 within
0.5 m (10 seeds, w = 0.6), with it 0.76.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from asv_gym.physics.params import KayakParams

from .common import BasePolicy, HullModel, along_track_thrust, decode, reference_frame_velocity, sat


@dataclass(frozen=True)
class LyapunovGains:
    """Gains of ``LyapunovController`` (SI units; see the module docstring)."""

    k: tuple[float, float, float] = (1.0, 1.0, 35.8)  # K = diag, N m/rad (roll, pitch, heading)
    b: tuple[float, float, float] = (1.0, 1.0, 149.0)  # B = diag, N m s/rad (only b_psi acts)
    a_p: float = 0.191  # A_p, 1/s^2: lateral position gain
    a_d: float = 0.502  # A_d, 1/s: lateral velocity gain
    m_max: float = 5.0  # M_EST bound, N m
    eps_r: float = 0.1  # M_EST boundary layer, rad/s
    f_max: float = 3.0  # F_EST bound, N
    eps_v: float = 0.5  # F_EST boundary layer, m/s
    a_p_along: float = 0.09  # along-track PD (rudder_thrust mode): (s + 0.3)^2
    a_d_along: float = 0.6
    bodydrag_compensation: bool = True  # M_bodydr: damping, cross-flow and Munk moments
    coriolis_compensation: bool = True  # yaw row of omega x M omega

    @classmethod
    def design(cls, params: KayakParams, speed_m_s: float, bandwidth_rad_s: float = 0.8,
               heading_share: float = 0.3, **overrides: Any) -> LyapunovGains:
        """Triple-pole placement of the linearised summed loop (module docstring)."""
        hull = HullModel(params)
        w, u = bandwidth_rad_s, max(speed_m_s, 0.1)
        lm = hull.lever * hull.mass
        k_total = 3.0 * hull.m66 * w * w
        k_psi = heading_share * k_total
        gains = cls(k=(1.0, 1.0, float(k_psi)), b=(1.0, 1.0, float(3.0 * hull.m66 * w)),
                    a_p=float(hull.m66 * w**3 / (lm * u)), a_d=float((k_total - k_psi) / (lm * u)))
        return replace(gains, **overrides)


class LyapunovController(BasePolicy):
    """The paper's summed attitude + position controller as a policy on the env observation.

    ``LyapunovController(env, gains=None, position=True)``: ``gains`` default to
    ``LyapunovGains.design`` for the env's ``KayakParams`` and cruise speed;
    ``position=False`` keeps only the attitude (heading-regulation) controller.
    Stateless: ``predict`` returns ``state`` = None.
    """

    state_size = 0

    def __init__(self, env: Any, gains: LyapunovGains | None = None, position: bool = True) -> None:
        super().__init__(env)
        self.gains = gains or LyapunovGains.design(self.config.params, self.config.reference_speed_m_s)
        self.position = bool(position)

    def attitude_moment(self, d: dict[str, np.ndarray]) -> np.ndarray:
        """Yaw row of eq. 12 (N m) for decoded observations."""
        g, hull = self.gains, self.hull
        phi, theta, psi = d["roll"], d["pitch"], d["heading_error"]
        kf, kt, kp = g.k
        # yaw row of L_ib(zeta)^T K zeta: column 3 of eq. 4 dotted with K zeta
        lkz = (np.cos(phi) * np.tan(theta) * kf * phi - np.sin(phi) * kt * theta
               + np.cos(phi) / np.cos(theta) * kp * psi)
        r = d["r"]
        m = -(lkz + g.b[2] * r + g.m_max * sat(r / g.eps_r))
        if g.bodydrag_compensation:
            m = m - hull.yaw_damping(d["u"], d["v"], r)
        if g.coriolis_compensation:
            m = m - hull.yaw_coriolis(d["p"], d["q"])
        return m

    def lateral_force(self, d: dict[str, np.ndarray]) -> np.ndarray:
        """Body-frame lateral component of eq. 17's force (N): R^T [0, F_y,ref, 0]."""
        g = self.gains
        _, e_dot = reference_frame_velocity(d)
        e = d["cross_track_error"]
        f_ref = -self.hull.mass * (g.a_p * e + g.a_d * e_dot) - g.f_max * sat(e_dot / g.eps_v)
        phi, theta, psi = d["roll"], d["pitch"], d["heading_error"]
        r22 = np.cos(phi) * np.cos(psi) + np.sin(theta) * np.sin(phi) * np.sin(psi)
        return r22 * f_ref

    def lyapunov_function(self, observation: Any) -> np.ndarray:
        """Eq. 13, V = 1/2 (zeta^T K zeta + omega^T J omega), for an observation or a batch."""
        d, single = decode(observation)
        k, J = np.asarray(self.gains.k), self.hull.inertia
        zeta = np.stack([d["roll"], d["pitch"], d["heading_error"]], axis=-1)
        omega = np.stack([d["p"], d["q"], d["r"]], axis=-1)
        v = 0.5 * ((k * zeta**2).sum(-1) + (J * omega**2).sum(-1))
        return v[0] if single else v

    def _act(self, d: dict[str, np.ndarray], state: np.ndarray | None) -> tuple[
            np.ndarray, np.ndarray | None, None]:
        hull = self.hull
        thrust = hull.thrust_n(d["thrust_fraction"], d["u"])
        alpha = hull.steering_for_moment(self.attitude_moment(d), thrust)
        if self.position:
            # turn the bow toward the lateral demand (see the module docstring)
            alpha = alpha + hull.steering_for_moment(hull.lever * self.lateral_force(d), thrust)
        f = None
        if self.act_dim == 2:
            f = along_track_thrust(d, hull, self.gains.a_p_along, self.gains.a_d_along)
        return alpha, f, None
