"""Kinetics of the kayak: the paper's eqs. 1 and 5-7 extended to the standard marine form (the thrust
of eqs. 8-9 is ``thruster.py``'s).

    M nu_dot + C_RB(nu) nu + C_A(nu_r) nu_r + D_v(nu_r) nu_r + B_rad nu + g(eta)
        = tau_thrust + tau_waves                                          (Fossen 2021, eq. 10.1)

* M = M_RB + M_A, diagonal (the CG is the body origin, as in eq. 1); M_A from the hull's
  hydrodynamic database (``hull/``) at the frequencies ``KayakParams`` documents; the BEM's
  off-diagonal couplings are left out.
* nu_r = nu - nu_w, the velocity relative to the water: nu_w is the water particle velocity at
  the hull (the waves' orbital velocity; ``sea/loads.py``), rotated into body axes (linear part;
  the water's rotation is neglected). C_A (Kirchhoff form, Munk moment kept) and the viscous
  damping D_v act on nu_r (Fossen 2021 sec. 10.3; PythonVehicleSimulator ``otter.py``), C_RB on
  nu. C_A uses the manoeuvring added masses A11, A22, A66 only: the Kirchhoff terms are the
  ideal-fluid, deeply submerged body's, and a surface hull's heave, roll and pitch added masses
  are wave-frequency (seakeeping) quantities that belong in M alone (Fossen 2021 ch. 5-6: the
  seakeeping model is linear in them). **Root cause fixed:** with the heave added mass in C_A,
  the wave-frequency heave and pitch velocities gave a mean surge force A33 q w against the
  waves (-0.18 m/s mean surge in the literal paper sea with the old estimates), and with the
  BEM's heave added mass at the heave natural frequency (4.7 m here) a Munk roll moment
  (A33 - A22) v w that exceeded the roll stiffness in code 6 and rolled the hull over.
* D_v: linear + quadratic surge drag, linear sway and yaw damping, quadratic yaw damping,
  strip-theory cross-flow drag, linear viscous heave, roll and pitch damping. B_rad: linear
  radiation damping of heave, roll and pitch at their natural frequencies (database), on the
  absolute velocity (waves radiate from the hull's motion).
* g(eta): heave C33 z + C35 theta, pitch C55 sin(theta) + C35 z (the database's hydrostatic
  restoring matrix), roll rho g V GZ(phi - phi_w) cos(theta) from the hull's righting-arm curve
  about the wave's effective slope phi_w (``sea/loads.py``), which falls to zero past the deck
  edge, so a capsize is the hull's, not a limit's.

Setting M_A = 0 (``added_mass_scale=0``), D = 0 and g = 0 gives back the paper's eq. 1
exactly: m v_dot + omega x m v = F, J omega_dot + omega x J omega = M.

State of one vehicle, ``x`` (12,): eta = [x, y, z (m, NED), phi, theta, psi (rad)] then
nu = [u, v, w (m/s), p, q, r (rad/s)] in body axes.
"""

from __future__ import annotations

import math

from numba import njit

from .kinematics import euler_rate_from_trig, rotation_from_trig
from .params import (
    N_GZ,
    P_A11,
    P_A22,
    P_A66,
    P_B33,
    P_B44,
    P_B55,
    P_CDT,
    P_G33,
    P_G35,
    P_G44,
    P_G55,
    P_GZ,
    P_IXX,
    P_IYY,
    P_IZZ,
    P_KP,
    P_LWL,
    P_M11,
    P_M22,
    P_M33,
    P_M44,
    P_M55,
    P_M66,
    P_MQ,
    P_MRB,
    P_NR,
    P_NRR,
    P_RHOGV,
    P_XU,
    P_XUU,
    P_YV,
    P_ZW,
)

N_STRIPS = 8  # strips for the cross-flow drag integral


@njit(cache=True, inline="always", error_model="numpy")
def strip_crossflow_drag(v: float, r: float, length_m: float, half_rho_t_cd: float):
    """Strip-theory cross-flow drag (Fossen 2021, sec. 6.7; PVS ``crossFlowDrag``) over N_STRIPS
    strips of a waterline of ``length_m``, ``half_rho_t_cd`` = 1/2 rho T C_d (kg/m^2):

    Y = -int 0.5 rho T C_d |v + x r| (v + x r) dx, N = -int x (...) dx. Returns (Y [N], N [N m]).
    """
    dx = length_m / N_STRIPS
    ycf = 0.0
    ncf = 0.0
    for i in range(N_STRIPS):
        xi = -0.5 * length_m + (i + 0.5) * dx
        vr = v + xi * r
        f = -half_rho_t_cd * dx * abs(vr) * vr
        ycf += f
        ncf += xi * f
    return ycf, ncf


@njit(cache=True, inline="always", error_model="numpy")
def crossflow_drag(v: float, r: float, P):
    """``strip_crossflow_drag`` with the hull's packed parameters. Returns (Y [N], N [N m])."""
    return strip_crossflow_drag(v, r, P[P_LWL], P[P_CDT])


@njit(cache=True, inline="always", error_model="numpy")
def righting_moment(phi: float, P) -> float:
    """rho g V GZ(phi) (N m): the hull's roll righting moment, GZ odd in phi, interpolated on the
    kernel's table of N_GZ heel angles over [0, pi] (``KayakParams.gz_table_m``)."""
    a = abs(phi)
    if a >= math.pi:
        return 0.0
    f = a * ((N_GZ - 1) / math.pi)
    j = int(f)
    if j >= N_GZ - 1:
        j = N_GZ - 2
    t = f - j
    gz = (1.0 - t) * P[P_GZ + j] + t * P[P_GZ + j + 1]
    return P[P_RHOGV] * (gz if phi >= 0.0 else -gz)


@njit(cache=True, error_model="numpy")
def state_derivative(x, tau, water, P, out) -> None:
    """Right-hand side of the 6-DOF model: eq. 7's kinematics and the kinetics above.

    ``x`` (12,) state, ``tau`` (6,) external body loads (thrust + waves, N and N m),
    ``water`` (4,): the water particle velocity at the hull, NED (m/s), and the waves'
    Froude-Krylov roll moment K_FK (N m; the roll righting moment acts about phi_w = K_FK / C44,
    ``sea/loads.py``), ``P`` the packed parameters; writes ``out`` (12,) = [eta_dot, nu_dot].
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
    # velocity relative to the water: nu_r = nu - R^T v_water (eq. 2 transposed)
    ur = u - (R[0][0] * water[0] + R[1][0] * water[1] + R[2][0] * water[2])
    vr = v - (R[0][1] * water[0] + R[1][1] * water[1] + R[2][1] * water[2])
    wr = w - (R[0][2] * water[0] + R[1][2] * water[1] + R[2][2] * water[2])

    # Coriolis-centripetal, Kirchhoff form [omega x (M_lin v); omega x (M_ang omega) + v x (M_lin v)]:
    # rigid body on nu (eq. 1's omega x terms); added mass on nu_r with the manoeuvring added
    # masses A11, A22, A66 only (module docstring)
    m = P[P_MRB]
    px, py, pz = m * u, m * v, m * w
    hx, hy, hz = P[P_IXX] * p, P[P_IYY] * q, P[P_IZZ] * r
    ax, ay = P[P_A11] * ur, P[P_A22] * vr
    bz = P[P_A66] * r
    c0 = q * pz - r * (py + ay)
    c1 = r * (px + ax) - p * pz
    c2 = p * (py + ay) - q * (px + ax)
    c3 = q * (hz + bz) - r * hy - wr * ay
    c4 = r * hx - p * (hz + bz) + wr * ax
    c5 = p * hy - q * hx + ur * ay - vr * ax

    # damping: viscous on nu_r, radiation on nu
    ycf, ncf = crossflow_drag(vr, r, P)
    d0 = P[P_XU] * ur + P[P_XUU] * abs(ur) * ur
    d1 = P[P_YV] * vr - ycf
    d2 = P[P_ZW] * wr + P[P_B33] * w
    d3 = (P[P_KP] + P[P_B44]) * p
    d4 = (P[P_MQ] + P[P_B55]) * q
    d5 = P[P_NR] * (1.0 + P[P_NRR] * abs(r)) * r - ncf

    # hydrostatic restoring g(eta): heave on the NED z of the CG, roll from the GZ curve
    g2 = P[P_G33] * x[2] + P[P_G35] * theta
    phi_w = water[3] / P[P_G44] if P[P_G44] > 0.0 else 0.0  # the wave's effective roll slope
    g3 = righting_moment(phi - phi_w, P) * ct
    g4 = P[P_G55] * st + P[P_G35] * x[2]

    out[6] = (tau[0] - c0 - d0) / P[P_M11]
    out[7] = (tau[1] - c1 - d1) / P[P_M22]
    out[8] = (tau[2] - c2 - d2 - g2) / P[P_M33]
    out[9] = (tau[3] - c3 - d3 - g3) / P[P_M44]
    out[10] = (tau[4] - c4 - d4 - g4) / P[P_M55]
    out[11] = (tau[5] - c5 - d5) / P[P_M66]


@njit(cache=True, error_model="numpy")
def rk4_step(x, tau, water, P, h, work) -> None:
    """Classical fixed-step RK4 over ``h`` seconds, loads and water velocity held constant
    (zero-order hold).

    ``work`` (5, 12) is scratch space (stage derivatives and the stage state).
    """
    n = x.shape[0]
    k1, k2, k3, k4, xt = work[0], work[1], work[2], work[3], work[4]
    state_derivative(x, tau, water, P, k1)
    for i in range(n):
        xt[i] = x[i] + 0.5 * h * k1[i]
    state_derivative(xt, tau, water, P, k2)
    for i in range(n):
        xt[i] = x[i] + 0.5 * h * k2[i]
    state_derivative(xt, tau, water, P, k3)
    for i in range(n):
        xt[i] = x[i] + h * k3[i]
    state_derivative(xt, tau, water, P, k4)
    for i in range(n):
        x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


__all__ = ["strip_crossflow_drag", "crossflow_drag", "righting_moment",
           "state_derivative", "rk4_step"]
