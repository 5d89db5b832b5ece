"""Compiled pieces of the ``mpc`` baseline: its 3-DOF prediction model in path coordinates,
the one-step disturbance observer, and the linearisation + condensing of the tracking QP.

Prediction model (per vehicle), state ``X`` = [e, psi_p, u, v, r, f, l]:

* e (m): offset from the path's closest point (> 0 to starboard), psi_p (rad): heading
  relative to the path tangent there, l (m): arc length from the reference point to the
  hull's closest point (> 0: hull ahead; only ``reference_timing="clock"`` moves it);
* u, v (m/s), r (rad/s): body surge, sway and yaw rate; f: delivered thrust fraction.

Kinetics: the 6-DOF plant's surge, sway and yaw rows with roll, pitch and heave removed
(Fossen 2021, ch. 6, with the Kirchhoff Coriolis terms; ``asv_gym.physics.dynamics``), from ``KayakParams``::

    M11 u_dot = T cos(alpha) - X_u u - X_|u|u |u| u + M22 v r
    M22 v_dot = T sin(alpha) - M11 u r - Y_v v + Y_cf(v, r) + d_Y
    M66 r_dot = x_p T sin(alpha) - (M22 - M11) u v - N_r (1 + c |r|) r + N_cf(v, r) + d_N

T = f T_max (1 - u / u_0) (eqs. 8-9) and the thrust lag f_dot = (f_cmd - f) / T_thr are the
simulator's (``asv_gym.physics.thruster``), Y_cf / N_cf the strip-theory cross-flow drag, and
d_Y (N), d_N (N m) the estimated constant disturbances.
Kinematics on a path of curvature kappa(s) (the Serret-Frenet path frame of path following, e.g. Fossen 2021, ch. 12)::

    s_dot = (u cos psi_p - v sin psi_p) / (1 - kappa e)
    e_dot = u sin psi_p + v cos psi_p + d_e
    psi_p_dot = r - kappa s_dot,      l_dot = s_dot - U_ref

d_e (m/s) is the third estimated disturbance: a constant cross-track velocity bias (a current,
or the plant's roll/pitch projection of the velocity that the 3-DOF model does not have).

The steering angle is the servo's: it ramps linearly from alpha_k to alpha_k+1 over a step
of h s, with |alpha| <= alpha_max and |alpha_k+1 - alpha_k| <= rate_max h as hard QP
constraints, so the model integrates it exactly as the rate-limited servo moves.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from asv_gym.physics.dynamics import N_STRIPS, strip_crossflow_drag
from asv_gym.physics.simulator import compile_twice
from asv_gym.physics.thruster import propeller_thrust_n, thrust_lag_rate

# packed model constants (``pack_model``)
(M_M11, M_M22, M_M66, M_XU, M_XUU, M_YV, M_NR, M_NRR, M_TMAX, M_U0, M_XP, M_TTHR, M_CDT, M_LWL,
 N_MODEL) = range(15)
NX = 7  # e, psi_p, u, v, r, f, l
NG = 5  # cost outputs: e, e_dot, psi_p_dot, l, l_dot


def pack_model(params) -> np.ndarray:
    """The model constants of ``KayakParams`` as the float64 vector the kernels read."""
    from asv_gym.physics.params import RHO_WATER_KG_M3

    M = params.mass_matrix_diag
    v = np.zeros(N_MODEL)
    v[M_M11], v[M_M22], v[M_M66] = M[0], M[1], M[5]
    v[M_XU] = M[0] / params.surge_time_constant_s
    v[M_XUU] = params.surge_quadratic_drag_ns2_m2
    v[M_YV] = M[1] / params.sway_time_constant_s
    v[M_NR] = M[5] / params.yaw_time_constant_s
    v[M_NRR] = params.yaw_quadratic_factor
    v[M_TMAX], v[M_U0] = params.max_thrust_n, params.zero_thrust_speed_m_s
    v[M_XP], v[M_TTHR] = params.thruster_x_m, params.thrust_time_constant_s
    v[M_CDT] = 0.5 * RHO_WATER_KG_M3 * params.draft_m * params.crossflow_drag_coefficient
    v[M_LWL] = params.waterline_length_m
    return v


@njit(cache=True, error_model="numpy")
def derivative(x, alpha, fcmd, kappa, uref, d, c, out) -> None:
    """Right-hand side of the prediction model (module docstring) into ``out`` (NX,)."""
    derivative_trig(x, math.cos(alpha), math.sin(alpha), fcmd, kappa, uref, d, c, out)


@njit(cache=True, error_model="numpy")
def derivative_trig(x, ca, sa, fcmd, kappa, uref, d, c, out) -> None:
    """``derivative`` with cos and sin of the steering angle given (the condensing reuses them)."""
    e, psi, u, v, r, f = x[0], x[1], x[2], x[3], x[4], x[5]
    thrust = propeller_thrust_n(f, u, c[M_TMAX], c[M_U0])
    # strip-theory cross-flow drag (Fossen 2021 sec. 6.7): the plant's formula
    ycf, ncf = strip_crossflow_drag(v, r, c[M_LWL], c[M_CDT])
    m11, m22, m66 = c[M_M11], c[M_M22], c[M_M66]
    cp, sp = math.cos(psi), math.sin(psi)
    sdot = (u * cp - v * sp) / max(1.0 - kappa * e, 0.2)
    out[0] = u * sp + v * cp + d[2]
    out[1] = r - kappa * sdot
    out[2] = (thrust * ca - c[M_XU] * u - c[M_XUU] * abs(u) * u + m22 * v * r) / m11
    out[3] = (thrust * sa - m11 * u * r - c[M_YV] * v + ycf + d[0]) / m22
    out[4] = (c[M_XP] * thrust * sa - (m22 - m11) * u * v - c[M_NR] * (1.0 + c[M_NRR] * abs(r)) * r + ncf
              + d[1]) / m66
    out[5] = thrust_lag_rate(f, fcmd, c[M_TTHR])
    out[6] = sdot - uref


@njit(cache=True, error_model="numpy")
def step(x, a0, a1, fcmd, kappa, uref, d, c, h, out, work) -> None:
    """RK4 over h s with the steering angle ramping a0 -> a1 (the servo), thrust command held."""
    am = 0.5 * (a0 + a1)
    step_trig(x, math.cos(a0), math.sin(a0), math.cos(am), math.sin(am), math.cos(a1), math.sin(a1), fcmd, kappa,
              uref, d, c, h, out, work)


@njit(cache=True, error_model="numpy")
def step_trig(x, c0, s0, cm, sm, c1, s1, fcmd, kappa, uref, d, c, h, out, work) -> None:
    """``step`` with cos and sin of the three steering angles (a0, their mean, a1) given."""
    k1, k2, k3, k4, xt = work[0], work[1], work[2], work[3], work[4]
    derivative_trig(x, c0, s0, fcmd, kappa, uref, d, c, k1)
    for i in range(NX):
        xt[i] = x[i] + 0.5 * h * k1[i]
    derivative_trig(xt, cm, sm, fcmd, kappa, uref, d, c, k2)
    for i in range(NX):
        xt[i] = x[i] + 0.5 * h * k2[i]
    derivative_trig(xt, cm, sm, fcmd, kappa, uref, d, c, k3)
    for i in range(NX):
        xt[i] = x[i] + h * k3[i]
    derivative_trig(xt, c1, s1, fcmd, kappa, uref, d, c, k4)
    for i in range(NX):
        out[i] = x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


NS = NX - 1  # state columns the model reads (not l)
NP = NS + 3  # sensitivity columns of one step: e, psi_p, u, v, r, f, then alpha_k, alpha_k+1, f_cmd


@njit(cache=True, error_model="numpy")
def derivative_jac(x, ca, sa, fcmd, kappa, uref, d, c, out, jx) -> float:
    """``derivative_trig`` into ``out`` and its exact Jacobian in x[0:NS] into ``jx`` (NX, NS) (the
    model does not read l); returns the delivered thrust T (N), whose d/d alpha rows are
    -T sin / m11, T cos / m22, x_p T cos / m66; d/d f_cmd is 1 / T_thr on row 5 alone."""
    e, psi, u, v, r, f = x[0], x[1], x[2], x[3], x[4], x[5]
    tmax, u0 = c[M_TMAX], c[M_U0]
    thrust = propeller_thrust_n(f, u, tmax, u0)
    slip = 1.0 - u / u0
    dt_df = tmax * slip if slip > 0.0 else 0.0
    dt_du = -f * tmax / u0 if slip > 0.0 else 0.0
    # the strip-theory cross-flow drag and its slopes: d(-k |w| w) = -2 k |w| dw, w = v + x r
    length, kc = c[M_LWL], c[M_CDT]
    dx = length / N_STRIPS
    ycf, ncf, dy_dv, dy_dr, dn_dr = 0.0, 0.0, 0.0, 0.0, 0.0
    for k in range(N_STRIPS):
        xi = -0.5 * length + (k + 0.5) * dx
        vr = v + xi * r
        g = -kc * dx * abs(vr)
        fk = g * vr
        ycf += fk
        ncf += xi * fk
        dy_dv += 2.0 * g
        dy_dr += 2.0 * g * xi
        dn_dr += 2.0 * g * xi * xi
    dn_dv = dy_dr
    m11, m22, m66 = c[M_M11], c[M_M22], c[M_M66]
    cp, sp = math.cos(psi), math.sin(psi)
    den_raw = 1.0 - kappa * e
    den = max(den_raw, 0.2)
    num = u * cp - v * sp
    sdot = num / den
    out[0] = u * sp + v * cp + d[2]
    out[1] = r - kappa * sdot
    out[2] = (thrust * ca - c[M_XU] * u - c[M_XUU] * abs(u) * u + m22 * v * r) / m11
    out[3] = (thrust * sa - m11 * u * r - c[M_YV] * v + ycf + d[0]) / m22
    out[4] = (c[M_XP] * thrust * sa - (m22 - m11) * u * v - c[M_NR] * (1.0 + c[M_NRR] * abs(r)) * r + ncf
              + d[1]) / m66
    out[5] = thrust_lag_rate(f, fcmd, c[M_TTHR])
    out[6] = sdot - uref
    for a in range(NX):
        for b in range(NS):
            jx[a, b] = 0.0
    jx[0, 1], jx[0, 2], jx[0, 3] = num, sp, cp
    # s_dot's row (l_dot); psi_p_dot = r - kappa s_dot
    jx[6, 0] = sdot * kappa / den if den_raw > 0.2 else 0.0
    jx[6, 1] = -(u * sp + v * cp) / den
    jx[6, 2] = cp / den
    jx[6, 3] = -sp / den
    for b in range(4):
        jx[1, b] = -kappa * jx[6, b]
    jx[1, 4] = 1.0
    jx[2, 2] = (dt_du * ca - c[M_XU] - 2.0 * c[M_XUU] * abs(u)) / m11
    jx[2, 3] = m22 * r / m11
    jx[2, 4] = m22 * v / m11
    jx[2, 5] = dt_df * ca / m11
    jx[3, 2] = (dt_du * sa - m11 * r) / m22
    jx[3, 3] = (dy_dv - c[M_YV]) / m22
    jx[3, 4] = (dy_dr - m11 * u) / m22
    jx[3, 5] = dt_df * sa / m22
    xp = c[M_XP]
    jx[4, 2] = (xp * dt_du * sa - (m22 - m11) * v) / m66
    jx[4, 3] = (dn_dv - (m22 - m11) * u) / m66
    jx[4, 4] = (dn_dr - c[M_NR] * (1.0 + 2.0 * c[M_NRR] * abs(r))) / m66
    jx[4, 5] = xp * dt_df * sa / m66
    jx[5, 5] = -1.0 / c[M_TTHR]
    return thrust


@njit(cache=True, inline="always", error_model="numpy")
def _stage_sensitivity(jx, thrust, ca, sa, wa0, wa1, S, kappa, c, dk) -> None:
    """dk (NX, NP) = d k / d [x, alpha_k, alpha_k+1, f_cmd] of one RK4 stage: jx S over the state rows of
    the stage point's sensitivity S (NX, NP), plus the stage's steering (weights wa0, wa1 on the two
    angles) and the thrust command. Only ``derivative_jac``'s non-zero entries are read (row 1 is
    r - kappa times row 6)."""
    t_a2, t_a3 = -thrust * sa / c[M_M11], thrust * ca / c[M_M22]
    t_a4 = c[M_XP] * thrust * ca / c[M_M66]
    r0, r2, r3, r4, r6 = jx[0], jx[2], jx[3], jx[4], jx[6]
    j55 = jx[5, 5]
    for q in range(NP):
        s0, s1, s2, s3, s4, s5 = S[0, q], S[1, q], S[2, q], S[3, q], S[4, q], S[5, q]
        dk[0, q] = r0[1] * s1 + r0[2] * s2 + r0[3] * s3
        v6 = r6[0] * s0 + r6[1] * s1 + r6[2] * s2 + r6[3] * s3
        dk[6, q] = v6
        dk[1, q] = s4 - kappa * v6
        dk[2, q] = r2[2] * s2 + r2[3] * s3 + r2[4] * s4 + r2[5] * s5
        dk[3, q] = r3[2] * s2 + r3[3] * s3 + r3[4] * s4 + r3[5] * s5
        dk[4, q] = r4[2] * s2 + r4[3] * s3 + r4[4] * s4 + r4[5] * s5
        dk[5, q] = j55 * s5
    dk[2, NS] += wa0 * t_a2
    dk[3, NS] += wa0 * t_a3
    dk[4, NS] += wa0 * t_a4
    dk[2, NS + 1] += wa1 * t_a2
    dk[3, NS + 1] += wa1 * t_a3
    dk[4, NS + 1] += wa1 * t_a4
    dk[5, NS + 2] += 1.0 / c[M_TTHR]


@njit(cache=True, inline="always", error_model="numpy")
def _next_stage(xt, x, k, S, dk, hk: float) -> None:
    """An RK4 stage's input: the state x + hk k and its sensitivity S = I + hk dk (the state columns)."""
    for i in range(NX):
        xt[i] = x[i] + hk * k[i]
    for a in range(NX):
        for q in range(NP):
            S[a, q] = hk * dk[a, q]
    for a in range(NS):
        S[a, a] += 1.0


@njit(cache=True, error_model="numpy")
def step_jac(x, c0, s0, cm, sm, c1, s1, fcmd, kappa, uref, d, c, h, out, A, B, work, jw) -> None:
    """``step_trig`` into ``out`` and its exact Jacobians: A (NX, NX) in the state, B (NX, 3) in
    (alpha_k, alpha_k+1, f_cmd), by the chain rule through the four RK4 stages (forward mode).
    ``work`` (6, NX) as ``step_trig``'s (k1..k4 land in work[0:4]); ``jw`` (6, NX, NP) scratch."""
    k1, k2, k3, k4, xt = work[0], work[1], work[2], work[3], work[4]
    jx = jw[0]
    d1, d2, d3, d4, S = jw[1], jw[2], jw[3], jw[4], jw[5]
    for a in range(NX):
        for q in range(NP):
            S[a, q] = 0.0
    for a in range(NS):
        S[a, a] = 1.0
    t = derivative_jac(x, c0, s0, fcmd, kappa, uref, d, c, k1, jx)
    _stage_sensitivity(jx, t, c0, s0, 1.0, 0.0, S, kappa, c, d1)
    _next_stage(xt, x, k1, S, d1, 0.5 * h)
    t = derivative_jac(xt, cm, sm, fcmd, kappa, uref, d, c, k2, jx)
    _stage_sensitivity(jx, t, cm, sm, 0.5, 0.5, S, kappa, c, d2)
    _next_stage(xt, x, k2, S, d2, 0.5 * h)
    t = derivative_jac(xt, cm, sm, fcmd, kappa, uref, d, c, k3, jx)
    _stage_sensitivity(jx, t, cm, sm, 0.5, 0.5, S, kappa, c, d3)
    _next_stage(xt, x, k3, S, d3, h)
    t = derivative_jac(xt, c1, s1, fcmd, kappa, uref, d, c, k4, jx)
    _stage_sensitivity(jx, t, c1, s1, 0.0, 1.0, S, kappa, c, d4)
    for i in range(NX):
        out[i] = x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
    for a in range(NX):
        for q in range(NP):
            v = h / 6.0 * (d1[a, q] + 2.0 * d2[a, q] + 2.0 * d3[a, q] + d4[a, q])
            if q < NS:
                A[a, q] = v + (1.0 if a == q else 0.0)
            else:
                B[a, q - NS] = v
        A[a, NS] = 1.0 if a == NS else 0.0  # l moves only itself


@njit(cache=True, error_model="numpy")
def output_jac(x, kappa, uref, d, c, g, Cg, work, jx) -> None:
    """``outputs`` into ``g`` and its exact Jacobian (NG, NX) into ``Cg``: rows e, e_dot, psi_p_dot, l,
    l_dot of the identity and of the model's Jacobian at alpha = 0 (none of the three reads f or f_cmd)."""
    der = work[5]
    derivative_jac(x, 1.0, 0.0, x[5], kappa, uref, d, c, der, jx)
    g[0] = x[0]
    g[1] = der[0]
    g[2] = der[1]
    g[3] = x[6]
    g[4] = der[6]
    for b in range(NX):
        Cg[0, b] = 1.0 if b == 0 else 0.0
        Cg[3, b] = 1.0 if b == NS else 0.0
        if b < NS:
            Cg[1, b], Cg[2, b], Cg[4, b] = jx[0, b], jx[1, b], jx[6, b]
        else:
            Cg[1, b], Cg[2, b], Cg[4, b] = 0.0, 0.0, 0.0


@njit(cache=True, error_model="numpy")
def outputs(x, kappa, uref, d, c, out, work) -> None:
    """Cost outputs [e, e_dot, psi_p_dot, l, l_dot]: zero in steady tracking, crab angle or not."""
    der = work[5]
    derivative_trig(x, 1.0, 0.0, x[5], kappa, uref, d, c, der)  # alpha = 0: cos 1, sin 0 exactly
    out[0] = x[0]
    out[1] = der[0]
    out[2] = der[1]
    out[3] = x[6]
    out[4] = der[6]


@njit(cache=True, error_model="numpy")
def interp_kappa(s, nodes_s, nodes_k) -> float:
    """Curvature at arc s (m) from the reference point, linear between the preview nodes."""
    n = nodes_s.shape[0]
    if s <= nodes_s[0]:
        return nodes_k[0]
    for j in range(1, n):
        if s <= nodes_s[j]:
            w = (s - nodes_s[j - 1]) / max(nodes_s[j] - nodes_s[j - 1], 1e-9)
            return nodes_k[j - 1] + w * (nodes_k[j] - nodes_k[j - 1])
    return nodes_k[n - 1]


@njit(cache=True, error_model="numpy")
def observer_predict(xprev, a0, a1, fcmd, kappa, uref, d, c, dt, out) -> None:
    """One control step of the model from the previous measured state (observer prediction)."""
    work = np.empty((6, NX))
    n_sub = 2
    xa = xprev.copy()
    for k in range(n_sub):
        b0 = a0 + (a1 - a0) * k / n_sub
        b1 = a0 + (a1 - a0) * (k + 1) / n_sub
        step(xa, b0, b1, fcmd, kappa, uref, d, c, dt / n_sub, out, work)
        xa[:] = out


@njit(cache=True, error_model="numpy")
def observer_update(started, xprev, a_prev, alpha0, fprev, k_prev, uref, X, c, dt, gains, lim, dist) -> None:
    """The disturbance observer's step for every started vehicle, in place on ``dist`` (N, 3): the model's
    one-step prediction from the previous measured state (``observer_predict``), its errors in v, r and e
    over dt times ``gains``, clipped to +-``lim`` (``MPCController._act``, step 2)."""
    xhat = np.empty(NX)
    for i in range(started.shape[0]):
        if not started[i]:
            continue
        observer_predict(np.ascontiguousarray(xprev[i]), a_prev[i], alpha0[i], fprev[i], k_prev[i], uref[i], dist[i],
                         c, dt, xhat)
        innov0, innov1, innov2 = (X[i, 3] - xhat[3]) / dt, (X[i, 4] - xhat[4]) / dt, (X[i, 0] - xhat[0]) / dt
        dist[i, 0] = min(max(dist[i, 0] + gains[0] * innov0, -lim[0]), lim[0])
        dist[i, 1] = min(max(dist[i, 1] + gains[1] * innov1, -lim[1]), lim[1])
        dist[i, 2] = min(max(dist[i, 2] + gains[2] * innov2, -lim[2]), lim[2])


@njit(cache=True, inline="always", error_model="numpy")
def _active_row_product(out, row, G, n1, lo2, hi2) -> None:
    """``out[q] = sum_j row[j] G[j, q]`` over the active columns ``q < n1`` and ``lo2 <= q < hi2`` (the
    others stay as they are), column-contiguous, each entry summed in the order j = 0.. as a dot product."""
    for q in range(n1):
        out[q] = 0.0
    for q in range(lo2, hi2):
        out[q] = 0.0
    for j in range(row.shape[0]):
        rj, gj = row[j], G[j]
        for q in range(n1):
            out[q] += rj * gj[q]
        for q in range(lo2, hi2):
            out[q] += rj * gj[q]


@njit(cache=True, error_model="numpy")
def _condense_vehicle(i, X0, abar, fbar, fprev, nodes_s, nodes_k, uref, dist, c, h, wg, wterm, r_da, r_df,
                      thrust_mode, blk, hess, grad, xnom) -> None:
    """Vehicle i's condensed QP (``linearise_condense``), with scratch of its own (threads run vehicles apart)."""
    H = fbar.shape[1]
    nw = hess.shape[1]
    work = np.empty((6, NX))
    G = np.zeros((NX, nw))
    Gn = np.zeros((NX, nw))
    A = np.zeros((NX, NX))
    B = np.zeros((NX, 3))
    Cg = np.zeros((NG, NX))
    g0 = np.zeros(NG)
    xn = np.zeros(NX)
    jw = np.zeros((6, NX, NP))
    J = np.zeros((NG, nw))
    d = dist[i]
    hs = hess[i]
    gr = grad[i]
    hs[:, :] = 0.0
    gr[:] = 0.0
    G[:, :] = 0.0
    x = X0[i].copy()
    xnom[i, 0] = x
    s = x[6]  # arc of the closest point, from the reference point
    for k in range(H):
        kap = interp_kappa(s, nodes_s[i], nodes_k[i])
        a0, a1, fc = abar[i, k], abar[i, k + 1], fbar[i, k]
        am = 0.5 * (a0 + a1)  # the nominal angles' cos and sin, shared by the state columns' steps
        c0, s0, cm, sm, c1, s1 = math.cos(a0), math.sin(a0), math.cos(am), math.sin(am), math.cos(a1), math.sin(a1)
        # the step and its exact Jacobians A (in the state) and B (in alpha_k, alpha_k+1, f_k)
        step_jac(x, c0, s0, cm, sm, c1, s1, fc, kap, uref[i], d, c, h, xn, A, B, work, jw)
        # G_k+1 = A G_k + B [e_alpha_k, e_alpha_k+1, e_f_k]; causality: only the inputs up to
        # step k (columns act[:na]) are non-zero
        # the active columns: steering 0..k (n1 of them), thrust blocks lo2..hi2-1 (causality); the products
        # below run column-contiguous, each entry's sum in the same order (j = 0..NX-1) as a dot product would
        n1 = k + 1
        lo2, hi2 = H, (H + k // blk + 1 if thrust_mode else H)
        for m in range(NX):
            gm = Gn[m]
            _active_row_product(gm, A[m], G, n1, lo2, hi2)
            if k >= 1:
                gm[k - 1] += B[m, 0]
            gm[k] += B[m, 1]
            if thrust_mode:
                gm[H + k // blk] += B[m, 2]
        for m in range(NX):
            for q in range(n1):
                G[m, q] = Gn[m, q]
            for q in range(lo2, hi2):
                G[m, q] = Gn[m, q]
        # advance the nominal arc (for the curvature lookup) by the mean s_dot
        sd = (x[2] * math.cos(x[1]) - x[3] * math.sin(x[1])) / max(1.0 - kap * x[0], 0.2)
        sdn = (xn[2] * math.cos(xn[1]) - xn[3] * math.sin(xn[1])) / max(1.0 - kap * xn[0], 0.2)
        s += 0.5 * h * (sd + sdn)
        x[:] = xn
        xnom[i, k + 1] = x
        # output cost at X_k+1
        kap1 = interp_kappa(s, nodes_s[i], nodes_k[i])
        output_jac(x, kap1, uref[i], d, c, g0, Cg, work, jw[0])
        scale = wterm if k == H - 1 else 1.0
        for m in range(NG):
            wm = wg[m] * scale
            if wm == 0.0:
                continue
            jm = J[m]
            _active_row_product(jm, Cg[m], G, n1, lo2, hi2)
            # hess[q, q2] += w J_q J_q2 over the active q <= q2 (the upper triangle)
            for q in range(n1):
                jq = wm * jm[q]
                gr[q] += jq * g0[m]
                hq = hs[q]
                for q2 in range(q, n1):
                    hq[q2] += jq * jm[q2]
                for q2 in range(lo2, hi2):
                    hq[q2] += jq * jm[q2]
            for q in range(lo2, hi2):
                jq = wm * jm[q]
                gr[q] += jq * g0[m]
                hq = hs[q]
                for q2 in range(q, hi2):
                    hq[q2] += jq * jm[q2]
    # steering-increment cost: r_da sum_k (alpha_k+1 - alpha_k)^2, alpha_0 fixed
    for k in range(H):
        da = abar[i, k + 1] - abar[i, k]
        hs[k, k] += r_da
        gr[k] += r_da * da
        if k >= 1:
            hs[k - 1, k - 1] += r_da
            hs[k - 1, k] -= r_da
            gr[k - 1] -= r_da * da
    if thrust_mode:
        for k in range(H):
            prev = fprev[i] if k == 0 else fbar[i, k - 1]
            df = fbar[i, k] - prev
            ck, cp = H + k // blk, H + (k - 1) // blk
            if k >= 1 and ck == cp:
                continue  # inside a block the deviation cancels: f_k - f_k-1 is the nominal's
            hs[ck, ck] += r_df
            gr[ck] += r_df * df
            if k >= 1:
                hs[cp, cp] += r_df
                hs[cp, ck] -= r_df
                gr[cp] -= r_df * df
    # symmetric fill of the lower triangle is not needed: OSQP reads the upper one


def _linearise_condense_impl(X0, abar, fbar, fprev, nodes_s, nodes_k, uref, dist, c, h, wg, wterm, r_da, r_df,
                       thrust_mode, blk, hess, grad, xnom):
    """Linear time-varying condensed QP of every vehicle about its nominal plan.

    ``X0`` (N, NX) measured states, ``abar`` (N, H+1) nominal steering angles (abar[:, 0] the
    measured one), ``fbar`` (N, H) nominal thrust commands, ``fprev`` (N,) the last command.
    Decision per vehicle: w = [d_alpha_1..d_alpha_H, (d_f_0..d_f_B-1)], deviations from the
    nominal plan; a thrust deviation d_f_b holds over the ``blk`` steps b blk .. (b + 1) blk - 1
    (move blocking: the thrust acts through the slow surge dynamics). Cost: sum_k ||W (g(X_k))||^2
    (k = 1..H, terminal weight ``wterm``) + r_da sum (alpha_k+1 - alpha_k)^2 + r_df sum (f_k -
    f_k-1)^2, with the step and g linearised exactly (``step_jac``,
    ``output_jac``) along the nominal rollout. Writes ``hess`` (N, nw, nw), ``grad`` (N, nw) and
    the nominal states ``xnom`` (N, H+1, NX).
    """
    for i in prange(abar.shape[0]):
        _condense_vehicle(i, X0, abar, fbar, fprev, nodes_s, nodes_k, uref, dist, c, h, wg, wterm, r_da, r_df,
                          thrust_mode, blk, hess, grad, xnom)


# serial (one vehicle: no thread start-up) and parallel over vehicles; the same bits either way
linearise_condense, linearise_condense_parallel = compile_twice(_linearise_condense_impl)
from .mpc_qp import solve_qps, solve_qps_parallel  # noqa: E402, F401  (the QP solver, re-exported for mpc.py)
