"""Kinetics of the kayak: the paper's eqs. 1, 5-9 extended to the standard marine form.

    M nu_dot + C(nu) nu + D(nu) nu + g(eta) = tau_thrust + tau_waves     (Fossen 2021)

with M = M_RB + M_A (diagonal: the CG is the body origin, as in eq. 1, and the hull is
treated as port-starboard and fore-aft symmetric), C = C_RB + C_A (Kirchhoff form, with
the Munk yaw moment kept), D linear plus quadratic surge drag, quadratic yaw damping and
strip-theory cross-flow drag, and g linear hydrostatic restoring in heave, roll
(GM_T sin phi) and pitch (GM_L sin theta). Setting M_A = 0, D = 0 and g = 0 gives back
the paper's eq. 1 exactly: m v_dot + omega x m v = F, J omega_dot + omega x J omega = M.

State of one vehicle, ``x`` (12,): eta = [x, y, z (m, NED), phi, theta, psi (rad)] then
nu = [u, v, w (m/s), p, q, r (rad/s)] in body axes.
"""

from __future__ import annotations

import math

from numba import njit

from .kinematics import euler_rate_from_trig, rotation_from_trig
from .params import (
    P_CDT,
    P_G33,
    P_G44,
    P_G55,
    P_KP,
    P_LWL,
    P_M11,
    P_M22,
    P_M33,
    P_M44,
    P_M55,
    P_M66,
    P_MQ,
    P_NR,
    P_NRR,
    P_TMAX,
    P_U0,
    P_XU,
    P_XUU,
    P_YV,
    P_ZW,
)

N_STRIPS = 8  # strips for the cross-flow drag integral


@njit(cache=True, inline="always", error_model="numpy")
def thrust_force_and_moment(thrust_n: float, alpha_rad: float, x_p_m: float):
    """Eqs. 8-9: vectored thrust F at steering angle alpha.

    F_thrust = [F cos a, F sin a, 0] (N, body); M_thrust = [x_p, 0, 0] x F_thrust =
    [0, 0, x_p F sin a] (N m). With the thruster aft (x_p < 0) a positive angle gives a
    negative (port) yaw moment. Returns (X, Y, N).
    """
    fy = thrust_n * math.sin(alpha_rad)
    return thrust_n * math.cos(alpha_rad), fy, x_p_m * fy


@njit(cache=True, inline="always", error_model="numpy")
def delivered_thrust(thrust_fraction: float, u_m_s: float, P) -> float:
    """Thrust of the propeller at surge speed u: T = f T_max (1 - u / u_0), never negative.

    The linear fall-off with advance speed fits physics.md's two points (150 N static,
    ~80 N at the 2.19 m/s top speed).
    """
    return thrust_fraction * P[P_TMAX] * max(0.0, 1.0 - u_m_s / P[P_U0])


@njit(cache=True, inline="always", error_model="numpy")
def crossflow_drag(v: float, r: float, P):
    """Strip-theory cross-flow drag (Fossen 2021, sec. 6.7; PVS ``crossFlowDrag``).

    Y = -int 0.5 rho T C_d |v + x r| (v + x r) dx, N = -int x (...) dx over the waterline
    length. Returns (Y [N], N [N m]).
    """
    L = P[P_LWL]
    dx = L / N_STRIPS
    ycf = 0.0
    ncf = 0.0
    for i in range(N_STRIPS):
        xi = -0.5 * L + (i + 0.5) * dx
        vr = v + xi * r
        f = -P[P_CDT] * dx * abs(vr) * vr
        ycf += f
        ncf += xi * f
    return ycf, ncf


@njit(cache=True, error_model="numpy")
def state_derivative(x, tau, P, out) -> None:
    """Right-hand side of the 6-DOF model: eq. 7's kinematics and the kinetics above.

    ``x`` (12,) state, ``tau`` (6,) external body loads (thrust + waves, N and N m),
    ``P`` the packed parameters; writes ``out`` (12,) = [eta_dot, nu_dot].
    """
    phi, theta, psi = x[3], x[4], x[5]
    u, v, w, p, q, r = x[6], x[7], x[8], x[9], x[10], x[11]

    # eq. 2 / eq. 3-4: eta_dot = [R_i^b v_b, L_ib omega_b]; each sine and cosine computed once
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    R = rotation_from_trig(cf, sf, ct, st, math.cos(psi), math.sin(psi))
    T = euler_rate_from_trig(cf, sf, ct, st)
    for i in range(3):
        out[i] = R[i][0] * u + R[i][1] * v + R[i][2] * w
        out[3 + i] = T[i][0] * p + T[i][1] * q + T[i][2] * r

    m1, m2, m3 = P[P_M11], P[P_M22], P[P_M33]
    m4, m5, m6 = P[P_M44], P[P_M55], P[P_M66]
    # Coriolis-centripetal C(nu) nu (rigid body + added mass, eq. 1's omega x terms):
    # [omega x (M_lin v); omega x (M_ang omega) + v x (M_lin v)]
    px, py, pz = m1 * u, m2 * v, m3 * w
    hx, hy, hz = m4 * p, m5 * q, m6 * r
    c0 = q * pz - r * py
    c1 = r * px - p * pz
    c2 = p * py - q * px
    c3 = q * hz - r * hy + v * pz - w * py
    c4 = r * hx - p * hz + w * px - u * pz
    c5 = p * hy - q * hx + u * py - v * px

    # damping D(nu) nu
    ycf, ncf = crossflow_drag(v, r, P)
    d0 = P[P_XU] * u + P[P_XUU] * abs(u) * u
    d1 = P[P_YV] * v - ycf
    d2 = P[P_ZW] * w
    d3 = P[P_KP] * p
    d4 = P[P_MQ] * q
    d5 = P[P_NR] * (1.0 + P[P_NRR] * abs(r)) * r - ncf

    # hydrostatic restoring g(eta): heave on the NED z of the CG, roll/pitch righting arms
    g2 = P[P_G33] * x[2]
    g3 = P[P_G44] * sf * ct
    g4 = P[P_G55] * st

    out[6] = (tau[0] - c0 - d0) / m1
    out[7] = (tau[1] - c1 - d1) / m2
    out[8] = (tau[2] - c2 - d2 - g2) / m3
    out[9] = (tau[3] - c3 - d3 - g3) / m4
    out[10] = (tau[4] - c4 - d4 - g4) / m5
    out[11] = (tau[5] - c5 - d5) / m6


@njit(cache=True, error_model="numpy")
def rk4_step(x, tau, P, h, work) -> None:
    """Classical fixed-step RK4 over ``h`` seconds, loads held constant (zero-order hold).

    ``work`` (5, 12) is scratch space (stage derivatives and the stage state).
    """
    n = x.shape[0]
    k1, k2, k3, k4, xt = work[0], work[1], work[2], work[3], work[4]
    state_derivative(x, tau, P, k1)
    for i in range(n):
        xt[i] = x[i] + 0.5 * h * k1[i]
    state_derivative(xt, tau, P, k2)
    for i in range(n):
        xt[i] = x[i] + 0.5 * h * k2[i]
    state_derivative(xt, tau, P, k3)
    for i in range(n):
        xt[i] = x[i] + h * k3[i]
    state_derivative(xt, tau, P, k4)
    for i in range(n):
        x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


__all__ = ["thrust_force_and_moment", "delivered_thrust", "crossflow_drag",
           "state_derivative", "rk4_step"]
