"""The Cummins memory fitted to the database (``hull/radiation.py``): the rational fits reproduce
B(w) and A(w), their impulse responses are the retardation kernel K(t), the poles are stable, and
the kernel's state-space realisation (``dynamics.radiation_memory``) answers a harmonic velocity
with K(jw)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from asv_gym.physics.columns import N_XSTATE
from asv_gym.physics.dynamics import radiation_memory
from asv_gym.physics.hull.database import default_database
from asv_gym.physics.hull.radiation import (
    RADIATION_PAIRS,
    evaluate,
    fit_radiation,
    fit_rational,
    impulse_response,
    retardation_kernel,
)
from asv_gym.physics.params import pack_params, params_for_env_version


@pytest.fixture(scope="module")
def db():
    return default_database()


@pytest.fixture(scope="module")
def fit(db):
    return fit_radiation(db)


def test_every_pair_fits_within_tolerance_with_stable_poles(fit):
    print("\\n" + "\\n".join(f"K{i + 1}{j + 1}: order {n}, rel. RMS error {e:.3f}"
                             for (i, j), n, e in zip(fit.pairs, fit.orders, fit.errors, strict=True)))
    assert fit.pairs == RADIATION_PAIRS
    assert max(fit.errors) <= 0.05
    for den in fit.denominators:
        assert np.all(np.roots(den).real < 0.0)
        assert np.max(np.abs(np.roots(den))) * 0.05 < 2.5  # inside RK4's stability region at h = 0.05 s


@pytest.mark.parametrize("omega", [1.0, 2.5, 4.0, 6.0, 10.0])
@pytest.mark.parametrize("pair", [(2, 2), (3, 3), (4, 4), (1, 1), (1, 3), (2, 4)])
def test_fit_reproduces_damping_and_added_mass(db, fit, omega, pair):
    """B_ij(w) and A_ij(w) of the fit at grid frequencies, within 10 % of the diagonal's peak B
    and of |A(w) - A(inf)|'s peak (the scales the hull feels)."""
    k = fit.pairs.index(pair)
    i, j = pair
    w = db.omega_rad_s
    n = int(np.argmin(np.abs(w - omega)))
    b_scale = np.max(np.abs(db.radiation_damping[:, i, j]))
    a_scale = np.max(np.abs(db.added_mass[:, i, j] - db.added_mass_inf[i, j]))
    assert fit.damping(w[n:n + 1], k)[0] == pytest.approx(db.radiation_damping[n, i, j], abs=0.1 * b_scale)
    assert fit.added_mass(db.added_mass_inf, w[n:n + 1], k)[0] == pytest.approx(
        db.added_mass[n, i, j], abs=0.1 * a_scale)


@pytest.mark.parametrize("pair", [(2, 2), (3, 3), (4, 4), (1, 3)])
def test_impulse_response_is_the_retardation_kernel(db, fit, pair):
    """c^T exp(A t) b against K(t) = (2/pi) int B(w) cos(w t) dw, the database's B to its last
    frequency and the fit's B beyond it (the grid stops at 15 rad/s, where B is not yet small)."""
    k = fit.pairs.index(pair)
    i, j = pair
    t = np.linspace(0.0, 4.0, 81)
    w_tail = np.linspace(db.omega_rad_s[-1], 300.0, 6000)
    w_all = np.concatenate([db.omega_rad_s, w_tail[1:]])
    b_all = np.concatenate([db.radiation_damping[:, i, j], fit.damping(w_tail[1:], k)])
    kt = retardation_kernel(w_all, b_all, t)
    ki = impulse_response(fit.numerators[k], fit.denominators[k], t)
    assert np.max(np.abs(ki - kt)) < 0.1 * np.max(np.abs(kt))


def test_retardation_kernel_of_a_known_damping():
    """K(s) = s / (s^2 + 2 s + 5): B(w) = Re K(jw) = 2 w^2 / ((5 - w^2)^2 + 4 w^2) and
    K(t) = e^-t (cos 2t - sin(2t) / 2) (Ogilvie's transform)."""
    w = np.linspace(0.01, 400.0, 40000)
    t = np.array([0.25, 0.5, 1.0, 2.0])
    kt = retardation_kernel(w, 2 * w**2 / ((5 - w**2) ** 2 + 4 * w**2), t)
    np.testing.assert_allclose(kt, np.exp(-t) * (np.cos(2 * t) - 0.5 * np.sin(2 * t)), atol=0.01)


def test_fit_recovers_a_known_rational_kernel():
    """K(s) = 2 s / (s^2 + 1.2 s + 9) is of the fitted form: the fit of order 2 returns it."""
    w = np.linspace(0.2, 15.0, 60)
    num, den = np.array([2.0, 0.0]), np.array([1.0, 1.2, 9.0])
    n2, d2 = fit_rational(w, evaluate(num, den, w), 2)
    np.testing.assert_allclose(d2, den, rtol=1e-6)
    np.testing.assert_allclose(n2, num, rtol=1e-6, atol=1e-9)


def test_memory_passes_no_steady_force_and_keeps_the_low_frequency_added_mass(db, fit):
    """K(0) = 0 (a zero at s = 0: a steady velocity radiates nothing, the manoeuvring limit) and, at
    the grid's lowest frequency, the manoeuvring inertia M_RB + A(inf) + Im K / w of surge, sway and
    yaw is the database's M_RB + A(w) within 2 % (the fit weighs every frequency alike; the low-frequency
    K is small), heave's added mass within 10 %."""
    for k in range(len(fit.pairs)):
        assert fit.numerators[k][-1] == 0.0
        assert abs(evaluate(fit.numerators[k], fit.denominators[k], np.array([1e-9]))[0]) < 1e-6
    w0 = db.omega_rad_s[:1]
    p = params_for_env_version(2)
    rigid = [p.mass_kg] * 3 + list(p.inertia_kg_m2)
    for i in (0, 1, 5):
        k = fit.pairs.index((i, i))
        assert rigid[i] + fit.added_mass(db.added_mass_inf, w0, k)[0] == pytest.approx(
            rigid[i] + db.added_mass[0, i, i], rel=0.02)
    k = fit.pairs.index((2, 2))
    assert fit.added_mass(db.added_mass_inf, w0, k)[0] == pytest.approx(db.added_mass[0, 2, 2], rel=0.1)


@pytest.mark.parametrize("omega", [1.5, 4.0, 8.0])
def test_kernel_realisation_answers_a_harmonic_heave_velocity_with_k_of_jw(omega):
    """Integrate the kernel's memory states (``radiation_memory``) under w(t) = cos(omega t): the
    steady heave memory force is Re(K33(j omega) e^(j omega t)) (the fit's, within 1 %)."""
    p = params_for_env_version(2)
    P = pack_params(p)
    fit = p.radiation_fit
    k33 = fit.pairs.index((2, 2))
    x = np.zeros(N_XSTATE)
    out = np.zeros(N_XSTATE)
    h = 0.001
    t_end = 30.0
    f_hist, t_hist = [], []
    for n in range(int(t_end / h)):
        t = n * h
        # RK4 on the memory states alone, the heave velocity prescribed
        def deriv(tt, xx):
            xx = xx.copy()
            xx[6:12] = 0.0
            xx[8] = math.cos(omega * tt)
            o = np.zeros(N_XSTATE)
            radiation_memory(xx, P, o)
            return o
        k1 = deriv(t, x)
        k2 = deriv(t + h / 2, x + h / 2 * k1)
        k3 = deriv(t + h / 2, x + h / 2 * k2)
        k4 = deriv(t + h, x + h * k3)
        x[12:] += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)[12:]
        if t > t_end - 2 * math.pi / omega * 3:
            xx = x.copy()
            xx[6:12] = 0.0
            xx[8] = math.cos(omega * (t + h))
            radiation_memory(xx, P, out)
            f_hist.append(out[8])
            t_hist.append(t + h)
    tt = np.array(t_hist)
    kjw = complex(evaluate(fit.numerators[k33], fit.denominators[k33], np.array([omega]))[0])
    expected = (kjw * np.exp(1j * omega * tt)).real
    # the heave memory holds K33 and K35 (driven by q = 0 here)
    np.testing.assert_allclose(np.array(f_hist), expected, atol=0.01 * abs(kjw))
