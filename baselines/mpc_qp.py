"""The MPC baseline's QP solver: OSQP's ADMM (Stellato et al. 2020, Algorithm 1) per vehicle, dense and
compiled (``mpc_model.py`` condenses the QPs; ``mpc.py`` calls both)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from asv_gym.physics.simulator import compile_twice

# --- the QP solver: OSQP's ADMM (Stellato et al. 2020, Algorithm 1) per vehicle, dense ---------------
# The condensed QP of one vehicle is small (nw = H (+ nf) variables) and its constraint matrix is fixed:
# A = [I; D] on the steering deviations (D: alpha_k+1 - alpha_k, alpha_0 fixed) and I on the thrust
# deviations. Each vehicle's ADMM runs on its own (its own step size and stopping test), so a row of a
# batch gives the same bits as the row alone, and a batch takes as many iterations as its slowest row
# needs, not as one stacked problem's residual needs.
QP_SIGMA = 1e-6  # OSQP's defaults: regularisation, relaxation, adaptive step size bounds and tolerance
QP_ALPHA = 1.6
QP_RHO_MIN, QP_RHO_MAX, QP_RHO_TOL = 1e-6, 1e6, 5.0
QP_CHECK = 5  # iterations between stopping tests
QP_ADAPT = 25  # iterations between step-size updates (the OSQP setup's adaptive_rho_interval)


@njit(cache=True, error_model="numpy")
def _a_mul(x, H, z) -> None:
    """z = A x (rows: alpha deviations, their increments, then the thrust deviations)."""
    nw = x.shape[0]
    for k in range(H):
        z[k] = x[k]
        z[H + k] = x[k] - x[k - 1] if k >= 1 else x[0]
    for b in range(nw - H):
        z[2 * H + b] = x[H + b]


@njit(cache=True, error_model="numpy")
def _at_mul(y, H, nw, out) -> None:
    """out = A' y."""
    for k in range(H):
        v = y[k] + y[H + k]
        if k + 1 < H:
            v -= y[H + k + 1]
        out[k] = v
    for b in range(nw - H):
        out[H + b] = y[2 * H + b]


@njit(cache=True, error_model="numpy")
def _factor(P, rho, H, L, LT) -> None:
    """Cholesky factor L (lower; LT its transpose) of P + sigma I + rho A'A, P symmetric."""
    nw = P.shape[0]
    for a in range(nw):
        for b in range(a + 1):
            v = P[a, b]
            if a == b:
                v += QP_SIGMA + rho * ((2.0 if a < H - 1 else 1.0) + 1.0 if a < H else 1.0)
            elif a < H and b == a - 1:
                v -= rho
            for j in range(b):
                v -= L[a, j] * L[b, j]
            L[a, b] = math.sqrt(v) if a == b else v / L[b, b]
            LT[b, a] = L[a, b]


@njit(cache=True, error_model="numpy")
def _solve_factored(L, LT, r) -> None:
    """r <- (L L')^-1 r, column by column (contiguous rows of LT, then of L)."""
    n = L.shape[0]
    for j in range(n):
        rj = r[j] / LT[j, j]
        r[j] = rj
        row = LT[j]
        for a in range(j + 1, n):
            r[a] -= row[a] * rj
    for j in range(n - 1, -1, -1):
        rj = r[j] / L[j, j]
        r[j] = rj
        row = L[j]
        for a in range(j):
            r[a] -= row[a] * rj


@njit(cache=True, error_model="numpy")
def _inf_norm(v) -> float:
    m = 0.0
    for x in v:
        m = max(m, abs(x))
    return m


@njit(cache=True, error_model="numpy")
def _qp_vehicle(i, hess, grad, lo, hi, H, rho0, eps, max_iter, first_adapt, out, iters, solved) -> None:
    """Vehicle i's QP min 1/2 w'Pw + q'w, lo <= A w <= hi, by ADMM from w = 0, y = 0 (OSQP's warm start)."""
    Pu, q, l, u = hess[i], grad[i], lo[i], hi[i]
    nw, m = q.shape[0], l.shape[0]
    P = np.empty((nw, nw))  # symmetric, from the upper triangle
    for a in range(nw):
        for b in range(a, nw):
            P[a, b] = Pu[a, b]
            P[b, a] = Pu[a, b]
    L, LT = np.zeros((nw, nw)), np.zeros((nw, nw))
    x, rhs, atv, px = np.zeros(nw), np.empty(nw), np.empty(nw), np.empty(nw)
    z, zt, y, ax = np.zeros(m), np.empty(m), np.zeros(m), np.empty(m)
    rho = rho0
    _factor(P, rho, H, L, LT)
    done = False
    it = 0
    while it < max_iter:
        it += 1
        for j in range(m):
            zt[j] = rho * z[j] - y[j]
        _at_mul(zt, H, nw, atv)
        for j in range(nw):
            rhs[j] = QP_SIGMA * x[j] - q[j] + atv[j]
        _solve_factored(L, LT, rhs)
        _a_mul(rhs, H, zt)
        for j in range(nw):
            x[j] = QP_ALPHA * rhs[j] + (1.0 - QP_ALPHA) * x[j]
        for j in range(m):
            zr = QP_ALPHA * zt[j] + (1.0 - QP_ALPHA) * z[j]
            zn = min(u[j], max(l[j], zr + y[j] / rho))
            y[j] += rho * (zr - zn)
            z[j] = zn
        check = it % QP_CHECK == 0
        adapt = it == first_adapt or it % QP_ADAPT == 0
        if not (check or adapt or it == max_iter):
            continue
        # residuals (OSQP's stopping test on the unscaled problem)
        _a_mul(x, H, ax)
        px[:] = 0.0
        for b in range(nw):
            xb = x[b]
            row = P[b]
            for a in range(nw):
                px[a] += row[a] * xb
        _at_mul(y, H, nw, atv)
        r_prim = 0.0
        for j in range(m):
            r_prim = max(r_prim, abs(ax[j] - z[j]))
        r_dual = 0.0
        for j in range(nw):
            r_dual = max(r_dual, abs(px[j] + q[j] + atv[j]))
        n_prim = max(_inf_norm(ax), _inf_norm(z))
        n_dual = max(_inf_norm(px), _inf_norm(atv), _inf_norm(q))
        if r_prim <= eps + eps * n_prim and r_dual <= eps + eps * n_dual:
            done = True
            break
        if adapt:
            ratio = (r_prim / (n_prim + 1e-30)) / (r_dual / (n_dual + 1e-30) + 1e-30)
            rho_new = min(QP_RHO_MAX, max(QP_RHO_MIN, rho * math.sqrt(ratio)))
            if rho_new > QP_RHO_TOL * rho or rho_new < rho / QP_RHO_TOL:
                rho = rho_new
                _factor(P, rho, H, L, LT)
    out[i] = x
    iters[i] = it
    solved[i] = done


def _solve_qps_impl(hess, grad, lo, hi, H, rho0, eps, max_iter, first_adapt, out, iters, solved):
    """Every vehicle's condensed QP (``_qp_vehicle``) into ``out`` (N, nw); ``iters`` and ``solved`` per vehicle."""
    for i in prange(hess.shape[0]):
        _qp_vehicle(i, hess, grad, lo, hi, H, rho0, eps, max_iter, first_adapt, out, iters, solved)


solve_qps, solve_qps_parallel = compile_twice(_solve_qps_impl)
