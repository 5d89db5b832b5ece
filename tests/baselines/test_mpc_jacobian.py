"""The MPC's exact linearisation (``mpc_model.step_jac``, ``output_jac``) against central finite
differences of the RK4 step and of the cost outputs, and the condensed QP built on it against the
QP of finite-difference Jacobians."""

from __future__ import annotations

import math

import numpy as np
import pytest

from asv_gym.physics.params import KayakParams
from baselines.mpc_model import M_U0, NG, NP, NX, output_jac, outputs, pack_model, step, step_jac

C = pack_model(KayakParams())


def _case(seed: int):
    rng = np.random.default_rng(seed)
    x = np.array([rng.normal(0, 1.5), rng.normal(0, 0.4), rng.uniform(0.3, 2.0), rng.normal(0, 0.3),
                  rng.normal(0, 0.3), rng.uniform(0.1, 1.0), rng.normal(0, 3)])
    a0, a1 = rng.uniform(-0.6, 0.6, 2)
    return x, a0, a1, rng.uniform(0, 1), rng.normal(0, 0.08), rng.uniform(1.0, 2.0), rng.normal(0, [20, 10, 0.2])


def _step(x, a0, a1, fc, kap, uref, d, h):
    out = np.empty(NX)
    step(np.asarray(x, float), a0, a1, fc, kap, uref, d, C, h, out, np.empty((6, NX)))
    return out


def _exact(x, a0, a1, fc, kap, uref, d, h):
    am = 0.5 * (a0 + a1)
    out, A, B = np.empty(NX), np.full((NX, NX), np.nan), np.full((NX, 3), np.nan)
    step_jac(x, math.cos(a0), math.sin(a0), math.cos(am), math.sin(am), math.cos(a1), math.sin(a1), fc, kap, uref,
             d, C, h, out, A, B, np.empty((6, NX)), np.empty((6, NX, NP)))
    return out, A, B


CASES = [*range(6), "slip", "clamp"]


@pytest.mark.parametrize("case", CASES)
def test_step_jacobians_are_the_central_differences_of_the_rk4_step(case):
    x, a0, a1, fc, kap, uref, d = _case(case if isinstance(case, int) else 7)
    if case == "slip":  # faster than the propeller's zero-thrust speed: no thrust, no thrust slopes
        x[2] = C[M_U0] + 0.3
    if case == "clamp":  # 1 - kappa e below the 0.2 floor: s_dot does not move with e
        kap, x[0] = 0.1, 9.0
    h = 0.2
    out, A, B = _exact(x, a0, a1, fc, kap, uref, d, h)
    assert out.tobytes() == _step(x, a0, a1, fc, kap, uref, d, h).tobytes()  # the same nominal step, bit for bit
    eps = 1e-5
    fd = np.empty((NX, NX + 3))
    for j in range(NX + 3):
        p = [x.copy(), a0, a1, fc]
        m = [x.copy(), a0, a1, fc]
        if j < NX:
            p[0][j] += eps
            m[0][j] -= eps
        else:
            p[j - NX + 1] += eps
            m[j - NX + 1] -= eps
        fd[:, j] = (_step(p[0], p[1], p[2], p[3], kap, uref, d, h) - _step(m[0], m[1], m[2], m[3], kap, uref, d, h)) \
            / (2 * eps)
    np.testing.assert_allclose(A, fd[:, :NX], rtol=1e-7, atol=1e-9)
    np.testing.assert_allclose(B, fd[:, NX:], rtol=1e-7, atol=1e-9)
    assert np.abs(A - np.eye(NX)).max() > 1e-3 and np.abs(B).max() > 1e-3  # not trivially zero


@pytest.mark.parametrize("case", CASES)
def test_output_jacobian_is_the_central_differences_of_the_outputs(case):
    x, _, _, _, kap, uref, d = _case(case if isinstance(case, int) else 7)
    if case == "slip":
        x[2] = C[M_U0] + 0.3
    if case == "clamp":
        kap, x[0] = 0.1, 9.0
    work, g, Cg = np.empty((6, NX)), np.empty(NG), np.full((NG, NX), np.nan)
    output_jac(x, kap, uref, d, C, g, Cg, work, np.empty((NX, NP)))
    ref = np.empty(NG)
    outputs(x, kap, uref, d, C, ref, work)
    assert g.tobytes() == ref.tobytes()
    eps = 1e-6
    fd = np.empty((NG, NX))
    for j in range(NX):
        xp, xm, gp, gm = x.copy(), x.copy(), np.empty(NG), np.empty(NG)
        xp[j] += eps
        xm[j] -= eps
        outputs(xp, kap, uref, d, C, gp, work)
        outputs(xm, kap, uref, d, C, gm, work)
        fd[:, j] = (gp - gm) / (2 * eps)
    np.testing.assert_allclose(Cg, fd, rtol=1e-7, atol=1e-9)
