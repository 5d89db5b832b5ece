"""The kernel's fast forms against their plain reference forms, bit for bit: ``mod_two_pi`` against
Python's ``%``, ``radiation_memory``'s straight-line branches against the plain loops over every
order 1-4, ``rk4_step`` (stages in registers) against the textbook array RK4 on ``state_derivative``,
and the hoisted mean-position gain against ``mean_position_step``."""

from __future__ import annotations

import math

import numpy as np
import pytest

from asv_gym.physics.columns import N_XSTATE
from asv_gym.physics.dynamics import radiation_memory, rk4_step, state_derivative
from asv_gym.physics.params import (
    N_RADIATION_PAIRS,
    P_RAD_A,
    P_RAD_C,
    P_RAD_I,
    P_RAD_J,
    P_RAD_N,
    RADIATION_MAX_ORDER,
    pack_params,
    params_for_env_version,
)
from asv_gym.physics.sea.loads import TWO_PI, mod_two_pi
from asv_gym.physics.seakeeping_frame import mean_position_advance, mean_position_gain, mean_position_step


def _same_bits(a: float, b: float) -> bool:
    return (a != a and b != b) or (a == b and math.copysign(1.0, a) == math.copysign(1.0, b))


def test_mod_two_pi_is_python_modulo():
    rng = np.random.default_rng(3)
    edges = [0.0, -0.0, TWO_PI, -TWO_PI, 2 * TWO_PI, -2 * TWO_PI, math.pi, -math.pi, 5e-324, -5e-324,
             math.inf, -math.inf, math.nan, 1e6, -1e6, 3 * TWO_PI + 0.1, -3 * TWO_PI - 0.1]
    for e in (TWO_PI, 2 * TWO_PI):
        edges += [math.nextafter(e, 0.0), math.nextafter(e, math.inf), -math.nextafter(e, 0.0),
                  -math.nextafter(e, math.inf)]
    xs = np.concatenate([rng.uniform(-15.0, 15.0, 20000), np.linspace(-13.0, 13.0, 20001), edges])
    bad = [float(x) for x in xs if not _same_bits(mod_two_pi(float(x)), float(x) % TWO_PI)]
    assert bad == [], bad[:5]


def _radiation_reference(x: np.ndarray, P: np.ndarray, out: np.ndarray) -> None:
    """The Cummins state-space models as plain loops (the form ``radiation_memory`` unrolls)."""
    out[6:12] = 0.0
    for k in range(N_RADIATION_PAIRS):
        n = int(P[P_RAD_N + k])
        o = 12 + k * RADIATION_MAX_ORDER
        a = P_RAD_A + k * RADIATION_MAX_ORDER
        c = P_RAD_C + k * RADIATION_MAX_ORDER
        y = 0.0
        top = float(x[6 + int(P[P_RAD_J + k])])
        for m in range(n):
            y += float(P[c + m]) * float(x[o + m])
            top -= float(P[a + m]) * float(x[o + m])
        for m in range(n - 1):
            out[o + m] = x[o + m + 1]
        out[o + n - 1] = top
        out[o + n:o + RADIATION_MAX_ORDER] = 0.0
        out[6 + int(P[P_RAD_I + k])] += y


def _v2_packed(orders_from_data: bool, rng) -> np.ndarray:
    P = pack_params(params_for_env_version(2)).copy()
    if not orders_from_data:  # every branch: orders 1-4, random coefficients and pair indices
        P[P_RAD_N:P_RAD_N + N_RADIATION_PAIRS] = np.arange(N_RADIATION_PAIRS) % RADIATION_MAX_ORDER + 1
        P[P_RAD_I:P_RAD_I + N_RADIATION_PAIRS] = rng.integers(0, 6, N_RADIATION_PAIRS)
        P[P_RAD_J:P_RAD_J + N_RADIATION_PAIRS] = rng.integers(0, 6, N_RADIATION_PAIRS)
        m = N_RADIATION_PAIRS * RADIATION_MAX_ORDER
        P[P_RAD_A:P_RAD_A + m] = rng.normal(0.0, 3.0, m)
        P[P_RAD_C:P_RAD_C + m] = rng.normal(0.0, 300.0, m)
    return P


@pytest.mark.parametrize("orders_from_data", [True, False])
def test_radiation_memory_matches_plain_loops(orders_from_data):
    rng = np.random.default_rng(5)
    P = _v2_packed(orders_from_data, rng)
    for _ in range(50):
        x = rng.normal(0.0, 1.0, N_XSTATE)
        for k in range(N_RADIATION_PAIRS):  # the unused slots of order n < 4 hold zeros, as in the kernel
            n = int(P[P_RAD_N + k])
            x[12 + k * RADIATION_MAX_ORDER + n:12 + (k + 1) * RADIATION_MAX_ORDER] = 0.0
        got = np.full(N_XSTATE, np.nan)
        want = np.full(N_XSTATE, np.nan)
        radiation_memory(x, P, got)
        _radiation_reference(x, P, want)
        assert np.array_equal(got[6:], want[6:])


def _rk4_reference(x: np.ndarray, tau, water, P, h: float, n: int) -> np.ndarray:
    """The textbook array RK4 on ``state_derivative`` (what ``rk4_step`` computes in registers)."""
    def f(s: np.ndarray) -> np.ndarray:
        out = np.zeros(N_XSTATE)
        state_derivative(s, tau, water, P, out)
        return out
    x = x.copy()
    k1 = f(x)
    xt = x.copy()
    xt[:n] = x[:n] + 0.5 * h * k1[:n]
    k2 = f(xt)
    xt[:n] = x[:n] + 0.5 * h * k2[:n]
    k3 = f(xt)
    xt[:n] = x[:n] + h * k3[:n]
    k4 = f(xt)
    x[:n] = x[:n] + h / 6.0 * (k1[:n] + 2.0 * k2[:n] + 2.0 * k3[:n] + k4[:n])
    return x


@pytest.mark.parametrize("version", [1, 2, 3])
def test_rk4_step_matches_array_form(version):
    rng = np.random.default_rng(7 + version)
    P = pack_params(params_for_env_version(version))
    n = N_XSTATE if version >= 2 else 12
    work = np.zeros((5, N_XSTATE))
    for _ in range(30):
        x = np.zeros(N_XSTATE)
        x[:12] = rng.normal(0.0, [5, 5, 0.1, 0.2, 0.1, 2, 1.5, 0.3, 0.2, 0.5, 0.3, 0.3])
        if version >= 2:
            x[12:] = rng.normal(0.0, 0.05, N_XSTATE - 12)
        tau = rng.normal(0.0, 40.0, 6)
        water = np.array([*rng.normal(0.0, 0.3, 3), rng.normal(0.0, 20.0)])
        want = _rk4_reference(x, tau, water, P, 0.05, n)
        got = x.copy()
        rk4_step(got, tau, water, P, 0.05, work, n)
        assert np.array_equal(got, want)


def test_mean_position_advance_matches_step():
    a, b = np.array([1.0, -2.0, 0.3, 0.1]), np.array([1.0, -2.0, 0.3, 0.1])
    h, tc = 0.05, 7.5
    for j in range(200):
        x0, y0, x1, y1 = 0.01 * j, -0.02 * j, 0.01 * (j + 1) + 0.003 * math.sin(j), -0.02 * (j + 1)
        mean_position_step(a, x0, y0, x1, y1, h, tc)
        mean_position_advance(b, x0, y0, x1, y1, h, mean_position_gain(h, tc))
    assert np.array_equal(a, b)
