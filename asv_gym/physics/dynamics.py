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

v2 (``ASVTracking-v2``; the ``KayakParams`` switches of ``params.ENV_VERSION_PARAMS``, each a
branch below, v1's arithmetic untouched by them):

* ``coriolis_rotation="yaw"``: C_RB(nu) nu with omega_LF = (0, 0, r) as its rotation.
* ``radiation_model="memory"``: the Cummins equation (Fossen 2021 eq. 5.43),
  (M_RB + A(inf)) nu_dot + mu + ... = tau, mu = int K(t - s) nu(s) ds, the full 6x6 A(inf) and
  mu from the state-space fits of ``hull/radiation.py`` (``radiation_memory``); B_rad = 0.
* ``heave_viscous_velocity="body"``: the linear viscous heave damping on w (D_V nu,
  Fossen 2021 eq. 5.63), not on w - w_water.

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
    N_RADIATION_PAIRS,
    P_A11,
    P_A22,
    P_A66,
    P_B33,
    P_B44,
    P_B55,
    P_CDT,
    P_CORIOLIS_LF,
    P_G33,
    P_G35,
    P_G44,
    P_G55,
    P_GZ,
    P_HEAVE_BODY,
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
    P_MEMORY,
    P_MINV,
    P_MQ,
    P_MRB,
    P_NR,
    P_NRR,
    P_RAD_A,
    P_RAD_C,
    P_RAD_I,
    P_RAD_J,
    P_RAD_N,
    P_RHOGV,
    P_XU,
    P_XUU,
    P_YV,
    P_ZW,
    RADIATION_MAX_ORDER,
)

N_STRIPS = 8  # strips for the cross-flow drag integral
N_BODY_STATE = 12  # eta, nu; the radiation memory follows in x[12:]
if RADIATION_MAX_ORDER != 4:  # radiation_memory's branches are written out for orders 1-4
    raise ImportError(f"radiation_memory handles orders <= 4, RADIATION_MAX_ORDER = {RADIATION_MAX_ORDER}")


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


@njit(cache=True, inline="always", error_model="numpy")
def radiation_memory(x, P, out) -> None:
    """The Cummins convolution mu = int_0^t K(t - s) nu(s) ds (Fossen 2021 eq. 5.43) as the fitted
    state-space models of ``hull/radiation.py`` (Perez & Fossen 2009): for each pair (i, j), in
    controllable canonical form, x_m' = x_{m+1} (m < n - 1), x_{n-1}' = nu_j - sum_m a_m x_m and
    mu_i += sum_m c_m x_m. Writes the memory states' derivatives into ``out[12:]`` and
    accumulates mu (N, N m) into ``out[6:12]``.

    Each order n <= RADIATION_MAX_ORDER = 4 has its own straight-line branch (the sums in the
    order m = 0 .. n - 1 and the pairs in the order k, so the bits are those of the plain loops);
    the pairs' mu go to six scalars, stored once."""
    mu0 = mu1 = mu2 = mu3 = mu4 = mu5 = 0.0
    for k in range(N_RADIATION_PAIRS):
        n = int(P[P_RAD_N + k])
        o = N_BODY_STATE + k * RADIATION_MAX_ORDER
        a = P_RAD_A + k * RADIATION_MAX_ORDER
        c = P_RAD_C + k * RADIATION_MAX_ORDER
        x0 = x[o]
        top = x[6 + int(P[P_RAD_J + k])]
        y = 0.0 + P[c] * x0
        top -= P[a] * x0
        if n == 3:
            x1, x2 = x[o + 1], x[o + 2]
            y += P[c + 1] * x1
            top -= P[a + 1] * x1
            y += P[c + 2] * x2
            top -= P[a + 2] * x2
            out[o], out[o + 1], out[o + 2], out[o + 3] = x1, x2, top, 0.0
        elif n == 4:
            x1, x2, x3 = x[o + 1], x[o + 2], x[o + 3]
            y += P[c + 1] * x1
            top -= P[a + 1] * x1
            y += P[c + 2] * x2
            top -= P[a + 2] * x2
            y += P[c + 3] * x3
            top -= P[a + 3] * x3
            out[o], out[o + 1], out[o + 2], out[o + 3] = x1, x2, x3, top
        elif n == 2:
            x1 = x[o + 1]
            y += P[c + 1] * x1
            top -= P[a + 1] * x1
            out[o], out[o + 1], out[o + 2], out[o + 3] = x1, top, 0.0, 0.0
        else:
            out[o], out[o + 1], out[o + 2], out[o + 3] = top, 0.0, 0.0, 0.0
        i = int(P[P_RAD_I + k])
        if i == 0:
            mu0 += y
        elif i == 1:
            mu1 += y
        elif i == 2:
            mu2 += y
        elif i == 3:
            mu3 += y
        elif i == 4:
            mu4 += y
        else:
            mu5 += y
    out[6], out[7], out[8], out[9], out[10], out[11] = mu0, mu1, mu2, mu3, mu4, mu5


@njit(cache=True, inline="always", error_model="numpy")
def hull_rates(x, tau, water, P, mu):
    """Right-hand side of the 6-DOF model: eq. 7's kinematics and the kinetics above, on the hull's
    state as a 12-tuple ``x`` (kept in registers by ``rk4_step``); returns [eta_dot, nu_dot] as a 12-tuple.

    ``tau`` (6,) external body loads (thrust + waves, N and N m), ``water`` (4,): the water particle
    velocity at the hull, NED (m/s), and the waves' Froude-Krylov roll moment K_FK (N m; the roll
    righting moment acts about phi_w = K_FK / C44, ``sea/loads.py``), ``P`` the packed parameters,
    ``mu`` (6-tuple) the radiation memory's forces (``radiation_memory``; read only with
    ``radiation_model="memory"``).
    """
    phi, theta, psi = x[3], x[4], x[5]
    u, v, w, p, q, r = x[6], x[7], x[8], x[9], x[10], x[11]

    # eq. 2 / eq. 3-4: eta_dot = [R_i^b v_b, L_ib omega_b]; each sine and cosine computed once
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    R = rotation_from_trig(cf, sf, ct, st, math.cos(psi), math.sin(psi))
    T = euler_rate_from_trig(cf, sf, ct, st)
    e0 = R[0][0] * u + R[0][1] * v + R[0][2] * w
    e1 = R[1][0] * u + R[1][1] * v + R[1][2] * w
    e2 = R[2][0] * u + R[2][1] * v + R[2][2] * w
    e3 = T[0][0] * p + T[0][1] * q + T[0][2] * r
    e4 = T[1][0] * p + T[1][1] * q + T[1][2] * r
    e5 = T[2][0] * p + T[2][1] * q + T[2][2] * r
    # velocity relative to the water: nu_r = nu - R^T v_water (eq. 2 transposed)
    ur = u - (R[0][0] * water[0] + R[1][0] * water[1] + R[2][0] * water[2])
    vr = v - (R[0][1] * water[0] + R[1][1] * water[1] + R[2][1] * water[2])
    wr = w - (R[0][2] * water[0] + R[1][2] * water[1] + R[2][2] * water[2])

    # Coriolis-centripetal, Kirchhoff form [omega x (M_lin v); omega x (M_ang omega) + v x (M_lin v)]:
    # rigid body on nu (eq. 1's omega x terms); added mass on nu_r with the manoeuvring added
    # masses A11, A22, A66 only (module docstring)
    m = P[P_MRB]
    ax, ay = P[P_A11] * ur, P[P_A22] * vr
    bz = P[P_A66] * r
    if P[P_CORIOLIS_LF] > 0.0:
        # C_RB(nu) nu with omega_LF = (0, 0, r), the manoeuvring yaw rate, as its rotation: the
        # linear-velocity-independent form [m S(omega_LF), 0; 0, -S(I omega_LF)] (Fossen 2021
        # sec. 3.3, r_g = 0). Left out against the full C_RB(nu) nu: m q w (surge), -m p w (sway),
        # m (p v - q u) (heave), -Iyy q r (roll), Ixx r p (pitch), (Iyy - Ixx) p q (yaw). The products
        # of two wave-frequency rates (p q, q w, p w) are second-order wave loads the linear
        # seakeeping model does not carry (Fossen 2021 sec. 6.5: wave-frequency motion superposed
        # on the manoeuvring model); alone, (Iyy - Ixx) <p q> is a mean yaw moment without the rest
        # of its order (Faltinsen 1990 ch. 5), the beam-sea yaw walk. The others are first order in
        # a wave-frequency rate times a manoeuvring velocity: -m U q, the forward-speed heave-pitch
        # coupling, is an approximation of this form at speed (its seakeeping counterpart is
        # C_RB* = M_RB U L, Fossen 2021 sec. 5.3), kept out for the form's passivity.
        hz = P[P_IZZ] * r + bz
        c0 = -r * (m * v + ay)
        c1 = r * (m * u + ax)
        c2 = p * ay - q * ax
        c3 = q * hz - wr * ay
        c4 = -p * hz + wr * ax
        c5 = ur * ay - vr * ax
    else:
        px, py, pz = m * u, m * v, m * w
        hx, hy, hz = P[P_IXX] * p, P[P_IYY] * q, P[P_IZZ] * r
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
    # heave viscous damping on the hull's own w (seakeeping D_V nu, Fossen 2021 eq. 5.63): on w - w_water
    # at the CG it forces the hull with the orbital velocity where the hull no longer follows it
    d2 = P[P_ZW] * (w if P[P_HEAVE_BODY] > 0.0 else wr) + P[P_B33] * w
    d3 = (P[P_KP] + P[P_B44]) * p
    d4 = (P[P_MQ] + P[P_B55]) * q
    d5 = P[P_NR] * (1.0 + P[P_NRR] * abs(r)) * r - ncf

    # hydrostatic restoring g(eta): heave on the NED z of the CG, roll from the GZ curve
    g2 = P[P_G33] * x[2] + P[P_G35] * theta
    phi_w = water[3] / P[P_G44] if P[P_G44] > 0.0 else 0.0  # the wave's effective roll slope
    g3 = righting_moment(phi - phi_w, P) * ct
    g4 = P[P_G55] * st + P[P_G35] * x[2]

    if P[P_MEMORY] > 0.0:
        f0 = tau[0] - c0 - d0 - mu[0]
        f1 = tau[1] - c1 - d1 - mu[1]
        f2 = tau[2] - c2 - d2 - g2 - mu[2]
        f3 = tau[3] - c3 - d3 - g3 - mu[3]
        f4 = tau[4] - c4 - d4 - g4 - mu[4]
        f5 = tau[5] - c5 - d5 - mu[5]
        o = P_MINV  # (M_RB + A(inf)) nu_dot = f, the inverse packed row-major
        return (e0, e1, e2, e3, e4, e5,
                P[o] * f0 + P[o + 1] * f1 + P[o + 2] * f2 + P[o + 3] * f3 + P[o + 4] * f4 + P[o + 5] * f5,
                P[o + 6] * f0 + P[o + 7] * f1 + P[o + 8] * f2 + P[o + 9] * f3 + P[o + 10] * f4 + P[o + 11] * f5,
                P[o + 12] * f0 + P[o + 13] * f1 + P[o + 14] * f2 + P[o + 15] * f3 + P[o + 16] * f4 + P[o + 17] * f5,
                P[o + 18] * f0 + P[o + 19] * f1 + P[o + 20] * f2 + P[o + 21] * f3 + P[o + 22] * f4 + P[o + 23] * f5,
                P[o + 24] * f0 + P[o + 25] * f1 + P[o + 26] * f2 + P[o + 27] * f3 + P[o + 28] * f4 + P[o + 29] * f5,
                P[o + 30] * f0 + P[o + 31] * f1 + P[o + 32] * f2 + P[o + 33] * f3 + P[o + 34] * f4 + P[o + 35] * f5)
    return (e0, e1, e2, e3, e4, e5,
            (tau[0] - c0 - d0) / P[P_M11],
            (tau[1] - c1 - d1) / P[P_M22],
            (tau[2] - c2 - d2 - g2) / P[P_M33],
            (tau[3] - c3 - d3 - g3) / P[P_M44],
            (tau[4] - c4 - d4 - g4) / P[P_M55],
            (tau[5] - c5 - d5) / P[P_M66])


@njit(cache=True, inline="always", error_model="numpy")
def hull_state(x):
    """The hull's 12 states of a state array as a tuple."""
    return (x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], x[8], x[9], x[10], x[11])


@njit(cache=True, inline="always", error_model="numpy")
def stage_state(x, a: float, k):
    """x + a k over 12-tuples (an RK4 stage's state), x[i] + a * k[i] as the array loops wrote it."""
    return (x[0] + a * k[0], x[1] + a * k[1], x[2] + a * k[2], x[3] + a * k[3], x[4] + a * k[4],
            x[5] + a * k[5], x[6] + a * k[6], x[7] + a * k[7], x[8] + a * k[8], x[9] + a * k[9],
            x[10] + a * k[10], x[11] + a * k[11])


@njit(cache=True, inline="always", error_model="numpy")
def memory_forces(x, P, out):
    """``radiation_memory`` into ``out`` and its mu as a 6-tuple; zeros without the memory."""
    if P[P_MEMORY] > 0.0:
        radiation_memory(x, P, out)
        return (out[6], out[7], out[8], out[9], out[10], out[11])
    return (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


@njit(cache=True, inline="always", error_model="numpy")
def memory_stage(xt, x, a: float, k, t, memory: bool, n: int) -> None:
    """An RK4 stage's array part: ``xt[12:n] = x + a k`` (the memory's states) and, with the memory,
    the stage's body velocities ``t[6:12]`` as its input nu."""
    for i in range(N_BODY_STATE, n):
        xt[i] = x[i] + a * k[i]
    if memory:
        for i in range(6, N_BODY_STATE):
            xt[i] = t[i]


@njit(cache=True, inline="always", error_model="numpy")
def state_derivative(x, tau, water, P, out) -> None:
    """``hull_rates`` on a state array: ``x`` (12 + memory,) state; writes ``out`` (12,) =
    [eta_dot, nu_dot] and, with ``radiation_model="memory"``, the memory's derivatives into
    ``out[12:]`` (``radiation_memory``)."""
    d = hull_rates(hull_state(x), tau, water, P, memory_forces(x, P, out))
    for i in range(N_BODY_STATE):
        out[i] = d[i]


@njit(cache=True, inline="always", error_model="numpy")
def rk4_step(x, tau, water, P, h, work, n=N_BODY_STATE) -> None:
    """Classical fixed-step RK4 over ``h`` seconds of the first ``n`` states of ``x``, loads and water
    velocity held constant (zero-order hold): n = 12, the hull; 12 + the radiation memory's states
    with ``radiation_model="memory"`` (their derivatives are written only then).

    The hull's 12 states and stage derivatives stay in registers (tuples, ``hull_rates``); the
    memory's go through ``work`` (5, >= n: stage derivatives and the stage state). The same
    arithmetic, in the same order, as the textbook array form:
    x_t = x + h/2 k1, x + h/2 k2, x + h k3; x += h/6 (k1 + 2 k2 + 2 k3 + k4).
    """
    k1, k2, k3, k4, xt = work[0], work[1], work[2], work[3], work[4]
    s = hull_state(x)
    hh = 0.5 * h
    memory = P[P_MEMORY] > 0.0
    a1 = hull_rates(s, tau, water, P, memory_forces(x, P, k1))
    t = stage_state(s, hh, a1)
    memory_stage(xt, x, hh, k1, t, memory, n)
    a2 = hull_rates(t, tau, water, P, memory_forces(xt, P, k2))
    t = stage_state(s, hh, a2)
    memory_stage(xt, x, hh, k2, t, memory, n)
    a3 = hull_rates(t, tau, water, P, memory_forces(xt, P, k3))
    t = stage_state(s, h, a3)
    memory_stage(xt, x, h, k3, t, memory, n)
    a4 = hull_rates(t, tau, water, P, memory_forces(xt, P, k4))
    h6 = h / 6.0
    for i in range(N_BODY_STATE):
        x[i] = s[i] + h6 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i])
    for i in range(N_BODY_STATE, n):
        x[i] += h6 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


__all__ = ["strip_crossflow_drag", "crossflow_drag", "righting_moment", "radiation_memory", "hull_rates",
           "hull_state", "stage_state", "memory_forces", "state_derivative", "rk4_step"]
