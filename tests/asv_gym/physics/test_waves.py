"""Waves: the paper's eq. 10 filter as simulated by BatchSimulator, its spectra, and the
wave loads (``waves.py``).

The elevation statistics are measured on hulls at rest (thrust 0), many vehicles per batch.
Those runs use KayakParams(drift_reflection_coefficient=0): with the default drift force a
resting kayak drifts at up to ~1 m/s in the rougher seas, which moves the encounter
frequency off w0 by up to ~10 % for the short waves of code 2; the elevation filter itself
does not depend on the drift. The tests check that the encounter offset stays small.

Measured (32 vehicles x 240 longest peak periods per case, x 4 for the JONSWAP presets; see
the printed lines, ``-s``): 4 std(elevation) / Hs pooled 0.99-1.01 (per vehicle 0.94-1.07)
for codes 2-6 and both presets at physics_dt 0.05 and 0.025 s; the batch-averaged spectrum
peaks within 5 % of w0 for codes 2-6.
"""

from __future__ import annotations

import math
from functools import cache

import numpy as np
import pytest
from scipy.signal import welch
from scipy.stats import kurtosis

from asv_gym.physics import BatchSimulator, KayakParams, get_sea_state, sample_sea
from asv_gym.physics.dynamics import state_derivative
from asv_gym.physics.params import GRAVITY_M_S2, P_G33, P_M33, pack_params
from asv_gym.physics.waves import (
    N_SEA,
    N_WAVE,
    S_DIR,
    S_DRIFT,
    S_K,
    S_M0,
    W_Z1,
    W_Z2,
    encounter_frequency,
    filter_psd,
    fit_damping_ratio,
    jonswap_spectrum,
    pm_spectrum,
    wave_loads,
)

DRIFT_FREE = KayakParams(drift_reflection_coefficient=0.0)
N_VEHICLES = 32
PERIODS = 240  # run length in peak periods of the longest sea of the code (x 4 for JONSWAP)


def _tp_range(code) -> tuple[float, float]:
    ss = get_sea_state(code)
    lo, hi = ss.hs_range_m
    if ss.w0_rad_s is not None:
        tp = 2 * math.pi / ss.w0_rad_s
        return tp, tp
    return 5.0265 * math.sqrt(lo), 5.0265 * math.sqrt(hi)  # 2 pi / 1.25 = 5.0265


@cache
def _elevation_run(code, physics_dt: float):
    """Hulls at rest in N_VEHICLES seas of ``code`` (seeds s..s+N-1); the elevation sampled
    ~16 times per shortest peak period for PERIODS longest peak periods."""
    tp_min, tp_max = _tp_range(code)
    control_dt = max(physics_dt, round(tp_min / 16 / physics_dt) * physics_dt)
    narrow = get_sea_state(code).spectrum == "jonswap"  # lambda 0.10: longer memory, longer runs
    steps = int(PERIODS * (4 if narrow else 1) * tp_max / control_dt)
    sim = BatchSimulator(N_VEHICLES, DRIFT_FREE, physics_dt=physics_dt, control_dt=control_dt)
    s0 = 7000 + 100 * (code if isinstance(code, int) else 50) + int(round(1000 * physics_dt))
    seas = [sample_sea(code, np.random.default_rng(s0 + i), DRIFT_FREE) for i in range(N_VEHICLES)]
    for i, sea in enumerate(seas):
        sim.reset_vehicle(i, sea)
    cmd = np.zeros((N_VEHICLES, 2))
    elev = np.empty((steps, N_VEHICLES))
    offset = np.zeros(N_VEHICLES)  # mean |w_e - w0| / w0 from the recorded surge and heading
    w0 = np.array([s.w0_rad_s for s in seas])
    direction = np.array([s.direction_rad for s in seas])
    for k in range(steps):
        sim.step(cmd)
        elev[k] = sim.wave_elevation_m
        offset += np.abs(w0 * sim.state[:, 6] * np.cos(direction - sim.state[:, 5]) / GRAVITY_M_S2)
    assert np.all(sim.status == 0)
    return seas, control_dt, elev, offset / steps


CODES = [2, 3, 4, 5, 6]
DTS = [0.05, 0.025]


@pytest.mark.parametrize("physics_dt", DTS)
@pytest.mark.parametrize("code", CODES + ["paper", "paper_consistent"])
def test_significant_height_is_hs(code, physics_dt):
    """4 std(elevation) over a long run equals each realisation's Hs (the intensity choice in
    waves.py), at the default physics step and at half of it; the elevation is Gaussian."""
    seas, _, elev, _ = _elevation_run(code, physics_dt)
    hs = np.array([s.hs_m for s in seas])
    ratio_each = 4 * elev.std(axis=0) / hs
    ratio = 4 * math.sqrt(float(np.mean(elev.var(axis=0) / hs**2)))
    print(f"\n{code} dt={physics_dt}: 4 std / Hs pooled {ratio:.4f}, per vehicle "
          f"{ratio_each.min():.3f}-{ratio_each.max():.3f}")
    assert ratio == pytest.approx(1.0, abs=0.03)
    assert np.all(np.abs(ratio_each - 1) < 0.10)
    assert abs(float(kurtosis((elev / hs).ravel()))) < 0.15  # excess kurtosis of a Gaussian: 0


@pytest.mark.parametrize("physics_dt", DTS)
@pytest.mark.parametrize("code", CODES)
def test_elevation_spectrum_peaks_at_w0(code, physics_dt):
    """The Welch spectrum, averaged over the batch in normalised frequency w / w0, peaks at
    w0 and follows eq. 10's |h(jw)|^2 (unit area: |h|^2 / (pi lambda) for w0 = sigma = 1)."""
    seas, control_dt, elev, offset = _elevation_run(code, physics_dt)
    assert offset.max() < 0.02  # the resting hull's encounter frequency is w0 to within 2 %
    tp_max = _tp_range(code)[1]
    x = np.linspace(0.3, 3.0, 271)
    acc = np.zeros_like(x)
    for i, sea in enumerate(seas):
        f, s_f = welch(elev[:, i], fs=1.0 / control_dt, nperseg=int(24 * tp_max / control_dt))
        w, s_w = 2 * math.pi * f, s_f / (2 * math.pi)
        acc += np.interp(x * sea.w0_rad_s, w, s_w) * sea.w0_rad_s / (sea.hs_m**2 / 16)
    acc /= len(seas)
    lam = seas[0].damping_ratio
    model = filter_psd(x, 1.0, lam, 1.0) / (math.pi * lam)
    peak = float(x[np.argmax(acc)])
    band = (x > 0.6) & (x < 1.6)
    shape_err = float(np.abs(acc[band] / model[band] - 1).max())
    print(f"\n{code} dt={physics_dt}: spectral peak at {peak:.3f} w0, max shape error {shape_err:.3f} "
          f"in 0.6-1.6 w0, encounter offset {offset.max():.4f}")
    assert peak == pytest.approx(1.0, abs=0.15)
    assert shape_err < 0.20


def test_damping_ratio_fits():
    """Eq. 10's lambda fitted to the spectra: ~0.26 (modified PM), ~0.10 (JONSWAP 3.3)."""
    assert fit_damping_ratio("mpm") == pytest.approx(0.26, abs=0.01)
    assert fit_damping_ratio("jonswap") == pytest.approx(0.10, abs=0.01)
    with pytest.raises(ValueError, match="mpm"):
        fit_damping_ratio("bretschneider")


@pytest.mark.parametrize("spectrum", [pm_spectrum, jonswap_spectrum])
def test_spectra_have_area_hs2_over_16_and_peak_at_w0(spectrum):
    hs, w0 = 1.7, 0.9
    w = np.linspace(1e-3, 40.0, 400001)
    s = spectrum(w, hs, w0)
    m0 = float(np.trapezoid(s, w))
    tol = 1e-3 if spectrum is pm_spectrum else 0.03  # JONSWAP's (1 - 0.287 ln gamma) is approximate
    assert m0 == pytest.approx(hs**2 / 16, rel=tol)
    assert w[np.argmax(s)] == pytest.approx(w0, abs=1e-3)
    # eq. 10 with K_w = 2 lambda w0 sigma peaks at the spectrum's peak value sigma^2
    sig2 = float(s.max())
    assert filter_psd(np.array([w0]), w0, 0.2, math.sqrt(sig2))[0] == pytest.approx(sig2)


def test_encounter_frequency():
    """w_e = |w0 - w0^2 U cos(beta) / g| (beta = 0 following sea), floored at 0.1 w0."""
    w0, u = 1.2, 2.0
    assert encounter_frequency(w0, u, math.pi) == pytest.approx(w0 + w0**2 * u / GRAVITY_M_S2)
    assert encounter_frequency(w0, u, 0.0) == pytest.approx(w0 - w0**2 * u / GRAVITY_M_S2)
    assert encounter_frequency(w0, u, math.pi / 2) == pytest.approx(w0)
    assert encounter_frequency(w0, 0.0, 0.3) == w0
    assert encounter_frequency(w0, GRAVITY_M_S2 / w0, 0.0) == pytest.approx(0.1 * w0)


def test_encounter_frequency_seen_on_board():
    """Heading into (out of) the paper_consistent sea at thrust 0.5 the elevation seen on
    board peaks at w0 + (-) w0^2 U / g, not at w0 (sea_states.py: ~0.6 Hz head-on)."""
    p = KayakParams()
    n = 16
    sim = BatchSimulator(n, p)
    for i in range(n):
        direction = math.pi if i < n // 2 else 0.0  # waves toward south (head) / north (following)
        sim.reset_vehicle(i, sample_sea("paper_consistent", np.random.default_rng(300 + i), p, direction),
                          thrust_fraction=0.5)
    cmd = np.tile([0.0, 0.5], (n, 1))
    for _ in range(300):  # spin-up
        sim.step(cmd)
    elev, u = np.empty((6000, n)), np.empty((6000, n))
    for k in range(6000):
        sim.step(cmd)
        elev[k], u[k] = sim.wave_elevation_m, sim.state[:, 6]
    assert np.abs(sim.state[:, 5]).max() < 1e-9  # heading held straight
    w0 = sim.sea[0, 0]
    for group, sign in ((slice(0, n // 2), 1.0), (slice(n // 2, n), -1.0)):
        f, s = welch(elev[:, group], fs=10.0, nperseg=2048, axis=0)
        peak = 2 * math.pi * f[np.argmax(s.mean(axis=1))]
        we = w0 + sign * w0**2 * float(u[:, group].mean()) / GRAVITY_M_S2
        print(f"\n{'head' if sign > 0 else 'following'} sea at u = {u[:, group].mean():.2f} m/s: "
              f"peak {peak:.3f} rad/s ({peak / 2 / math.pi:.3f} Hz), predicted {we:.3f}, w0 {w0:.3f}")
        assert peak == pytest.approx(we, rel=0.05)
        assert abs(peak / w0 - 1) > 0.3


@pytest.mark.parametrize("code", [4, "paper"])
def test_significant_height_holds_for_moving_hulls(code):
    """The exact discretisation keeps the variance at Hs^2 / 16 for any encounter frequency:
    with the default drift and random steering/thrust the ratio is still 1."""
    p = KayakParams()
    n = 32
    sim = BatchSimulator(n, p)
    seas = [sample_sea(code, np.random.default_rng(900 + i), p) for i in range(n)]
    for i, sea in enumerate(seas):
        sim.reset_vehicle(i, sea)
    rng = np.random.default_rng(1)
    steps = int(200 * _tp_range(code)[1] / 0.1)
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
    print(f"\n{code}, moving hulls: 4 std / Hs pooled {ratio:.4f}")
    assert ratio == pytest.approx(1.0, abs=0.03)
    assert np.all(sim.status == 0)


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
        assert np.array_equal(sim.wave, np.zeros((n, N_WAVE)))
        assert np.array_equal(sim.state[:, 2:5], np.zeros((n, 3)))  # no heave, roll, pitch
    assert np.all(np.hypot(sim.state[:, 0], sim.state[:, 1]) > 10)  # while it did move


def test_hull_follows_long_waves(params):
    """Code 6 waves (Tp ~ 11 s) are much longer than the hull and slower than its heave, roll
    and pitch modes: the kayak is a wave follower, z ~ -f zeta, theta ~ f slope cos(beta),
    phi ~ -f slope sin(beta) (signs of the wave loads, waves.py)."""
    n = 8
    sim = BatchSimulator(n, params)
    seas = [sample_sea(6, np.random.default_rng(40 + i), params) for i in range(n)]
    for i, sea in enumerate(seas):
        sim.reset_vehicle(i, sea)
    steps = 3000
    rec = np.empty((steps, n, 12))
    wav = np.empty((steps, n, N_WAVE))
    for k in range(steps):
        sim.step(np.zeros((n, 2)))
        rec[k], wav[k] = sim.state, sim.wave
    L, B = params.waterline_length_m, params.waterline_beam_m
    for i, sea in enumerate(seas):
        beta = sea.direction_rad - rec[:, i, 5]
        k = sea.wavenumber_rad_m
        f = np.sinc(0.5 * k * (L * np.abs(np.cos(beta)) + B * np.abs(np.sin(beta))) / math.pi)
        zeta, slope = wav[:, i, W_Z2], k * wav[:, i, W_Z1]
        c_heave = np.corrcoef(rec[:, i, 2], -f * zeta)[0, 1]
        c_pitch = np.corrcoef(rec[:, i, 4], f * slope * np.cos(beta))[0, 1]
        c_roll = np.corrcoef(rec[:, i, 3], -f * slope * np.sin(beta))[0, 1]
        print(f"\nvehicle {i}: mean |cos beta| {np.abs(np.cos(beta)).mean():.2f}, correlation heave {c_heave:.3f} "
              f"pitch {c_pitch:.3f} roll {c_roll:.3f}")
        assert c_heave > 0.95
        assert c_pitch > 0.9
        assert c_roll > 0.8


def test_wave_loads_signs_and_drift():
    """One vehicle, wave state set by hand: a crest lifts the hull (Z < 0, z down); a surface
    rising toward the bow pitches it bow-up (M > 0), rising to starboard rolls it to port
    (K < 0); the drift force acts along the wave direction and is largest in beam seas
    (facing length L) and B / L of that head-on."""
    p = KayakParams()
    P = pack_params(p)
    L, B = p.waterline_length_m, p.waterline_beam_m
    sea = np.zeros(N_SEA)
    sea[S_M0], sea[S_K], sea[S_DRIFT] = 0.1, 0.2, 10.0
    wave = np.zeros(N_WAVE)

    def loads(beta, zeta=0.0, z1=0.0, psi=0.3):
        sea[S_DIR] = psi + beta
        wave[W_Z1], wave[W_Z2] = z1, zeta
        tau = np.zeros(6)
        wave_loads(wave, sea, psi, P, tau)
        return tau

    t = loads(0.0, zeta=0.2)
    assert t[2] < 0 and t[3] == 0 and t[4] == 0
    assert loads(0.0, z1=0.1)[4] > 0  # following sea, slope up toward the bow
    assert loads(math.pi, z1=0.1)[4] < 0  # head sea: the same slope now rises toward the stern
    assert loads(math.pi / 2, z1=0.1)[3] < 0  # waves toward starboard, surface up to starboard
    for beta, facing in ((math.pi / 2, L), (-math.pi / 2, L), (0.0, B), (math.pi, B), (0.7, None)):
        t = loads(beta)
        fx, fy = t[0], t[1]
        assert fx * math.sin(beta) == pytest.approx(fy * math.cos(beta), abs=1e-12)  # along the waves
        assert fx * math.cos(beta) + fy * math.sin(beta) > 0  # pushes downwave
        if facing is not None:
            assert math.hypot(fx, fy) == pytest.approx(10.0 * facing / L, rel=1e-12)
    beam, head = math.hypot(*loads(math.pi / 2)[:2]), math.hypot(*loads(0.0)[:2])
    assert beam > 5 * head


def test_reset_floats_the_hull_on_the_initial_wave(params):
    """reset_vehicle starts the hull in hydrostatic equilibrium on the (stationary) initial
    wave, so there is no drop transient: the heave, roll and pitch accelerations at reset
    vanish, and in the 6 m seas of code 6 the hull neither capsizes nor reaches heave speeds
    of a drop (a hull put at z = 0 under a 5.1 m crest used to capsize within 0.2 s)."""
    n = 2000
    seas = [sample_sea(6, np.random.default_rng(20_000 + i), params) for i in range(n)]
    seas.append(sample_sea(6, np.random.default_rng(7657), KayakParams(drift_reflection_coefficient=0.0)))
    n = len(seas)
    sim = BatchSimulator(n, params)
    for i, sea in enumerate(seas):
        x = np.zeros(12)
        x[5] = 0.1 * i
        sim.reset_vehicle(i, sea, x)
    assert abs(sim.wave_elevation_m[-1]) > 5.0  # the crest that used to capsize the hull
    P = pack_params(params)
    out, tau = np.empty(12), np.empty(6)
    for i in range(0, n, 50):
        tau[:] = 0.0
        wave_loads(sim.wave[i], sim.sea[i], sim.state[i, 5], P, tau)
        state_derivative(sim.state[i], tau, P, out)
        scale = P[P_G33] * abs(sim.wave_elevation_m[i]) / P[P_M33] + 1e-9
        assert np.abs(out[8:11]).max() < 1e-9 * max(scale, 1.0)
        assert sim.state[i, 2] == pytest.approx(-sim.wave_elevation_m[i], rel=0.01)  # f ~ 1: long waves
    w_rms = np.empty(200)
    for k in range(200):  # 20 s
        sim.step(np.zeros((n, 2)))
        w_rms[k] = math.sqrt(float(np.mean(sim.state[:, 8] ** 2)))
    start, later = float(w_rms[:10].mean()), float(w_rms[100:].mean())
    print(f"\ncode 6, {n} hulls: rms heave speed {start:.2f} m/s in the first second, {later:.2f} m/s "
          f"after 10 s; a drop from z = 0 would give ~{13 * np.abs(sim.wave_elevation_m).mean():.0f} m/s")
    assert np.all(sim.status == 0)
    assert start < 1.2 * later  # no reset transient on top of the wave-driven motion
