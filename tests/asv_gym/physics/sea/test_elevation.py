"""The sea as simulated by BatchSimulator: elevation statistics of both wave models.

Hulls at rest (thrust 0), many vehicles per batch, drift force off (a resting kayak drifts, which
would Doppler-shift the short waves it samples; the elevation model does not depend on it).
Tolerances: 4 std / Hs pooled over 32 vehicles within 5 % (the target; measured
0.97-1.02), the spectrum's peak within 5 % of w0, its tail up to 4 w0 within a factor 1.5 of
the target (measured: printed with ``-s``).
"""

from __future__ import annotations

import math
from functools import cache

import numpy as np
import pytest
from scipy.signal import welch

from asv_gym.physics import BatchSimulator, KayakParams, get_sea_state, sample_sea
from asv_gym.physics.sea.filter import encounter_frequency, filter_psd, fit_damping_ratio
from asv_gym.physics.sea.spectra import spectrum

DRIFT_FREE = KayakParams(drift_reflection_coefficient=0.0)
N_VEHICLES = 32
PERIODS = 150


def _tp_range(code) -> tuple[float, float]:
    ss = get_sea_state(code)
    lo, hi = ss.hs_range_m
    if ss.w0_rad_s is not None:
        tp = 2 * math.pi / ss.w0_rad_s
        return tp, tp
    lo = max(lo, 0.02)
    return 5.0265 * math.sqrt(lo), 5.0265 * math.sqrt(hi)  # 2 pi / 1.25 = 5.0265


@cache
def _elevation_run(code, wave_model: str, physics_dt: float, n_vehicles: int = N_VEHICLES):
    """N_VEHICLES hulls at rest in seas of ``code``; the elevation sampled ~20 times per
    shortest peak period for PERIODS longest peak periods (x 3 for the narrow JONSWAP seas)."""
    tp_min, tp_max = _tp_range(code)
    control_dt = max(physics_dt, round(tp_min / 20 / physics_dt) * physics_dt)
    narrow = get_sea_state(code).spectrum == "jonswap"
    steps = int(PERIODS * (3 if narrow else 1) * tp_max / control_dt)
    sim = BatchSimulator(n_vehicles, DRIFT_FREE, physics_dt=physics_dt, control_dt=control_dt)
    s0 = 7000 + 100 * (code if isinstance(code, int) else 50) + int(round(1000 * physics_dt))
    seas = [sample_sea(code, np.random.default_rng(s0 + i), None, None, wave_model) for i in range(n_vehicles)]
    for i, sea in enumerate(seas):
        sim.reset_vehicle(i, sea)
    cmd = np.zeros((n_vehicles, 2))
    elev = np.empty((steps, n_vehicles))
    for k in range(steps):
        sim.step(cmd)
        elev[k] = sim.wave_elevation_m
    # a hull at rest lies beam-on; in codes 5-6 an unmanned kayak can capsize (the GZ curve's
    # vanishing angle is real now), which freezes its sea: keep the vehicles that stayed upright
    ok = sim.status == 0
    assert ok.mean() >= 0.75 and np.all(sim.status[~ok] == 2)  # capsize, never non-finite
    return [s for s, k in zip(seas, ok, strict=True) if k], control_dt, elev[:, ok]


SEAS = [1, 2, 3, 4, 5, 6, "paper", "paper_consistent"]


@pytest.mark.parametrize("wave_model", ["spectral", "filter"])
@pytest.mark.parametrize("code", SEAS)
def test_significant_height_is_hs(code, wave_model):
    """4 std(elevation) over a long run equals each realisation's Hs (pooled over vehicles)."""
    seas, _, elev = _elevation_run(code, wave_model, 0.05)
    hs = np.array([s.hs_m for s in seas])
    ok = hs > 0.005  # code 1 draws Hs from 0-0.1 m: ignore the (rare) glassy draws
    ratio = 4 * math.sqrt(float(np.mean(elev[:, ok].var(axis=0) / hs[ok] ** 2)))
    print(f"\n{code} {wave_model}: 4 std / Hs pooled {ratio:.4f}")
    assert ratio == pytest.approx(1.0, abs=0.05)


@pytest.mark.parametrize("wave_model", ["spectral", "filter"])
@pytest.mark.parametrize("code", [3, "paper"])
def test_statistics_do_not_depend_on_the_physics_step(code, wave_model):
    """Both models are exact in time (closed-form harmonics; eq. 10's exact discretisation):
    the same realisations at physics_dt 0.05 and 0.025 s give the same 4 std / Hs within 3 %."""
    r = []
    for dt in (0.05, 0.025):
        seas, _, elev = _elevation_run(code, wave_model, dt)
        hs = np.array([s.hs_m for s in seas])
        r.append(4 * math.sqrt(float(np.mean(elev.var(axis=0) / hs**2))))
    assert r[0] == pytest.approx(r[1], abs=0.03)


def _normalised_spectrum(seas, control_dt, elev, tp_max, x):
    acc = np.zeros_like(x)
    for i, sea in enumerate(seas):
        f, s_f = welch(elev[:, i], fs=1.0 / control_dt, nperseg=int(16 * tp_max / control_dt))
        w, s_w = 2 * math.pi * f, s_f / (2 * math.pi)
        acc += np.interp(x * sea.w0_rad_s, w, s_w) * sea.w0_rad_s / (sea.hs_m**2 / 16)
    return acc / len(seas)


BANDS = [(0.8, 1.0), (1.0, 1.2), (1.2, 1.5), (1.5, 2.0), (2.0, 2.7), (2.7, 4.0)]  # in units of w0


@pytest.mark.parametrize("code", [2, 4, "paper_consistent"])
def test_spectral_model_follows_the_target_spectrum(code):
    """The batch-averaged Welch spectrum of the spectral model, in normalised frequency w / w0,
    peaks within 5 % of w0, and its energy in bands from 0.8 w0 to 4 w0 follows the target
    spectrum's within a factor 1.5. (The expected spectrum of stratified inverse-CDF sampling is
    S itself; a pointwise comparison would see the individual lines, so energies are compared in
    bands. 96 vehicles put >= 20 components in the widest tail band: ~22 % sampling error.)"""
    seas, control_dt, elev = _elevation_run(code, "spectral", 0.05, 96)
    tp_max = _tp_range(code)[1]
    x = np.linspace(0.6, 4.0, 681)
    acc = _normalised_spectrum(seas, control_dt, elev, tp_max, x)
    target = spectrum(seas[0].spectrum, x, 4.0, 1.0)  # m0 = 1 at Hs = 4 m, w0 = 1
    peak = float(x[np.argmax(acc)])
    ratios = []
    for lo, hi in BANDS:
        band = (x >= lo) & (x <= hi)
        ratios.append(float(np.trapezoid(acc[band], x[band]) / np.trapezoid(target[band], x[band])))
    print(f"\n{code}: peak at {peak:.3f} w0, band energy ratios {np.round(ratios, 2)}")
    assert peak == pytest.approx(1.0, abs=0.05)
    assert all(1 / 1.5 < r < 1.5 for r in ratios)


@pytest.mark.parametrize("code", [3, 5])
def test_filter_model_follows_eq_10(code):
    """The filter model's elevation spectrum is eq. 10's |h(jw)|^2 (unit area: |h|^2 / (pi
    lambda) for w0 = sigma = 1) and peaks at w0."""
    seas, control_dt, elev = _elevation_run(code, "filter", 0.05)
    tp_max = _tp_range(code)[1]
    x = np.linspace(0.3, 3.0, 271)
    acc = _normalised_spectrum(seas, control_dt, elev, tp_max, x)
    lam = seas[0].damping_ratio
    model = filter_psd(x, 1.0, lam, 1.0) / (math.pi * lam)
    band = (x > 0.6) & (x < 1.6)
    assert float(x[np.argmax(acc)]) == pytest.approx(1.0, abs=0.1)
    assert float(np.abs(acc[band] / model[band] - 1).max()) < 0.2


def test_same_seed_same_sea():
    """Two simulators given the same realisation produce the same elevation, bit for bit."""
    out = []
    for _ in range(2):
        sim = BatchSimulator(2, DRIFT_FREE)
        for i in range(2):
            sim.reset_vehicle(i, sample_sea(4, np.random.default_rng(11 + i)), thrust_fraction=0.5)
        rec = []
        for _ in range(200):
            sim.step(np.array([[0.1, 0.5], [-0.1, 0.5]]))
            rec.append(sim.buf.copy())
        out.append(np.array(rec))
    assert np.array_equal(out[0], out[1])


def test_damping_ratio_fits():
    """Eq. 10's lambda fitted to the spectra: ~0.26 (modified PM), ~0.10 (JONSWAP 3.3)."""
    # measured 0.25710 / 0.10172; the fit is deterministic (xatol 1e-6): 5e-4 leaves room for
    # optimiser round-off only, a 10 % change of lambda or of the spectrum's shape exceeds it
    assert fit_damping_ratio("mpm") == pytest.approx(0.2571, abs=5e-4)
    assert fit_damping_ratio("jonswap") == pytest.approx(0.1017, abs=5e-4)
    with pytest.raises(ValueError, match="mpm"):
        fit_damping_ratio("bretschneider")


def test_encounter_frequency():
    """w_e = |w0 - w0^2 U cos(beta) / g| (beta = 0 following sea), floored at 0.1 w0."""
    g = 9.81
    w0, u = 1.2, 2.0
    assert encounter_frequency(w0, u, math.pi) == pytest.approx(w0 + w0**2 * u / g)
    assert encounter_frequency(w0, u, 0.0) == pytest.approx(w0 - w0**2 * u / g)
    assert encounter_frequency(w0, u, math.pi / 2) == pytest.approx(w0)
    assert encounter_frequency(w0, g / w0, 0.0) == pytest.approx(0.1 * w0)


@pytest.mark.parametrize("wave_model", ["spectral", "filter"])
def test_encounter_frequency_seen_on_board(wave_model):
    """Heading into (away from) the paper_consistent sea at thrust 0.5 the elevation seen on
    board peaks near w0 + (-) w0^2 U / g, not at w0 (the spectral model gets this from the phase
    taken at the hull's position, the filter model from its encounter frequency)."""
    n = 16
    sim = BatchSimulator(n, DRIFT_FREE)
    for i in range(n):
        direction = math.pi if i < n // 2 else 0.0  # waves toward south (head) / north (following)
        sea = sample_sea("paper_consistent", np.random.default_rng(300 + i), None, direction, wave_model, 32, math.inf)
        sim.reset_vehicle(i, sea, thrust_fraction=0.5)
    cmd = np.tile([0.0, 0.5], (n, 1))
    for _ in range(300):
        sim.step(cmd)
    elev, u = np.empty((6000, n)), np.empty((6000, n))
    for k in range(6000):
        sim.step(cmd)
        elev[k], u[k] = sim.wave_elevation_m, sim.state[:, 6]
    w0 = 1.75 / math.sqrt(0.43)
    for group, sign in ((slice(0, n // 2), 1.0), (slice(n // 2, n), -1.0)):
        f, s = welch(elev[:, group], fs=10.0, nperseg=2048, axis=0)
        peak = 2 * math.pi * f[np.argmax(s.mean(axis=1))]
        we = w0 + sign * w0**2 * float(u[:, group].mean()) / 9.81
        print(f"\n{wave_model} {'head' if sign > 0 else 'following'}: peak {peak:.3f} rad/s, predicted {we:.3f}")
        assert peak == pytest.approx(we, rel=0.08)
        assert abs(peak / w0 - 1) > 0.25


def test_sea_state_0_is_flat(params):
    """Code 0: the elevation is exactly zero and the hull feels no wave load, even manoeuvring."""
    n = 4
    sim = BatchSimulator(n, params)
    for i in range(n):
        sim.reset_vehicle(i, sample_sea(0, np.random.default_rng(i), params))
    rng = np.random.default_rng(2)
    for _ in range(500):
        sim.step(np.column_stack([rng.uniform(-0.6, 0.6, n), rng.uniform(0, 1, n)]))
        assert np.array_equal(sim.wave_elevation_m, np.zeros(n))
        assert np.array_equal(sim.state[:, 2:5], np.zeros((n, 3)))  # no heave, roll, pitch
    assert np.all(np.hypot(sim.state[:, 0], sim.state[:, 1]) > 10)  # while it did move


@pytest.mark.parametrize("wave_model", ["spectral", "filter"])
def test_significant_height_holds_for_moving_hulls(wave_model):
    """Hulls under random steering and thrust (speed 0-2.2 m/s, every heading) with the
    default drift: 4 std / Hs pooled is still 1 within 5 % (the spectral model's phase at the
    moving hull; the filter's exact discretisation at any encounter frequency)."""
    n = 32
    sim = BatchSimulator(n, KayakParams())
    seas = [sample_sea(4, np.random.default_rng(900 + i), None, None, wave_model) for i in range(n)]
    for i, sea in enumerate(seas):
        sim.reset_vehicle(i, sea)
    rng = np.random.default_rng(1)
    steps = 3000
    elev = np.empty((steps, n))
    cmd = np.zeros((n, 2))
    for k in range(steps):
        if k % 50 == 0:
            cmd[:, 0] = rng.uniform(-0.6, 0.6, n)
            cmd[:, 1] = rng.uniform(0.0, 1.0, n)
        sim.step(cmd)
        elev[k] = sim.wave_elevation_m
    hs = np.array([s.hs_m for s in seas])
    ratio = 4 * math.sqrt(float(np.mean(elev.var(axis=0) / hs**2)))
    assert ratio == pytest.approx(1.0, abs=0.05)
    assert np.all(sim.status == 0)


@pytest.mark.parametrize("lam,wh", [(0.257, 0.05), (0.102, 0.3), (0.6, 1.7)])
def test_filter_transition_is_the_matrix_exponential_of_eq_10(lam, wh):
    """The closed-form step equals scipy's expm of the normalised eq.-10 system
    z_dot = w [[0, 1], [-1, -2 lambda]] z over one step (w h folded into ``wh``), and its noise
    keeps the variance m0 stationary: Phi m0 I Phi^T + L L^T = m0 I. Independent of any
    sampling noise, so a 10 % change of lambda in the step (Phi changes by ~1e-3 or more) fails it."""
    from scipy.linalg import expm

    from asv_gym.physics.sea.filter import wave_filter_coefficients
    from asv_gym.physics.sea.layout import N_SEA, S_LAMBDA, S_M0

    m0 = 0.09
    sea = np.zeros(N_SEA)
    sea[S_LAMBDA], sea[S_M0] = lam, m0
    f11, f12, f21, f22, l11, l21, l22 = wave_filter_coefficients(sea, wh)
    phi = np.array([[f11, f12], [f21, f22]])
    np.testing.assert_allclose(phi, expm(wh * np.array([[0.0, 1.0], [-1.0, -2.0 * lam]])), rtol=0, atol=1e-13)
    chol = np.array([[l11, 0.0], [l21, l22]])
    np.testing.assert_allclose(phi @ phi.T * m0 + chol @ chol.T, m0 * np.eye(2), rtol=0, atol=1e-15)


def test_encounter_of_a_vehicle_uses_the_wave_direction_relative_to_its_heading():
    from asv_gym.physics.sea.filter import encounter_of
    from asv_gym.physics.sea.layout import N_SEA, S_DIR, S_W0

    g, w0, u = 9.81, 1.5, 2.0
    sea = np.zeros(N_SEA)
    sea[S_W0], sea[S_DIR] = w0, 1.0
    # waves travelling the way the hull heads (following): w0 - w0^2 U / g; from ahead: + w0^2 U / g
    assert encounter_of(sea, u, 1.0) == pytest.approx(w0 - w0**2 * u / g)
    assert encounter_of(sea, u, 1.0 + math.pi) == pytest.approx(w0 + w0**2 * u / g)
    assert encounter_of(sea, u, 1.0 - math.pi / 3) == pytest.approx(w0 - w0**2 * u * 0.5 / g)  # beta = +60 deg
    assert encounter_of(sea, u, 2.0) == pytest.approx(encounter_frequency(w0, u, -1.0))
