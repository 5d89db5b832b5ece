"""The hull in waves: response to regular and irregular seas from the hydrodynamic database
(``sea/loads.py``, ``dynamics.py``), checked against the long-wave and short-wave limits of
linear seakeeping (Newman 1977 ch. 6; Faltinsen 1990 ch. 3): a small hull in waves much longer
than itself moves with the water (heave RAO -> 1, horizontal excursion -> the orbital radius a,
roll -> the wave slope), waves shorter than the hull average out along it.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from asv_gym.physics import BatchSimulator, KayakParams, SeaRealisation, sample_sea
from asv_gym.physics.params import GRAVITY_M_S2, RHO_WATER_KG_M3, pack_params
from asv_gym.physics.sea.drift import drift_coefficient_n_m
from asv_gym.physics.sea.layout import CP_DRIFT, W_DFX, W_DFY, W_KFK, W_PSI_X
from asv_gym.physics.sea.loads import fast_sincos, refresh_components

P0 = KayakParams(drift_reflection_coefficient=0.0)


def regular_sea(w: float, a: float, direction: float, phase: float = 0.0) -> SeaRealisation:
    """A single harmonic component: a regular, long-crested wave."""
    return SeaRealisation("regular", 3, "mpm", hs_m=4 * a / math.sqrt(2), w0_rad_s=w, damping_ratio=0.257,
                          direction_rad=direction, noise_seed=1, wave_model="spectral", spreading_s=math.inf,
                          frequencies_rad_s=np.array([w]), directions_rad=np.array([direction]),
                          amplitudes_m=np.array([a]), phases_rad=np.array([phase]))


def _free_response(seas, params=P0, seconds=120.0, heading=0.0):
    """Free-floating hulls (thrust 0) in ``seas``: amplitude of z, x, y (half the peak-to-peak
    over the last half of the run) and the recorded states."""
    n = len(seas)
    sim = BatchSimulator(n, params, n_components=1)
    for i, sea in enumerate(seas):
        x = np.zeros(12)
        x[5] = heading
        sim.reset_vehicle(i, sea, x)
    steps = int(seconds / 0.1)
    rec = np.empty((steps, n, 12))
    for k in range(steps):
        sim.step(np.zeros((n, 2)))
        rec[k] = sim.state
    assert np.all(sim.status == 0)
    tail = rec[steps // 2:]
    xy = tail[:, :, :2] - tail[:, :, :2].mean(axis=0)  # remove the slow drift's mean ...
    t = np.arange(tail.shape[0])
    for i in range(n):  # ... and its trend, so the oscillation is measured
        for j in range(2):
            xy[:, i, j] -= np.polyval(np.polyfit(t, xy[:, i, j], 1), t)
    amp = lambda v: 0.5 * (v.max(axis=0) - v.min(axis=0))  # noqa: E731
    return amp(tail[:, :, 2]), amp(xy[:, :, 0]), amp(xy[:, :, 1]), amp(tail[:, :, 3]), rec


@pytest.mark.parametrize("direction,name", [(math.pi, "head"), (math.pi / 2, "beam")])
def test_free_hull_follows_long_waves(direction, name):
    """Wavelength 61.6 m (w = 1 rad/s, 16 hull lengths): heave RAO within 5 % of 1 and a
    horizontal excursion within 15 % of the orbital radius a, along the wave direction only.
    (Tolerances: the long-wave limit is approached as O(kL) = 0.06 in heave; the horizontal
    motion also carries the viscous drag on the relative velocity and the roll coupling.)"""
    a = 0.3
    z, x, y, roll, _ = _free_response([regular_sea(1.0, a, direction)])
    along = x[0] if name == "head" else y[0]
    across = y[0] if name == "head" else x[0]
    print(f"\n{name}: heave RAO {z[0] / a:.3f}, excursion along {along / a:.3f} a, across {across / a:.3f} a")
    assert z[0] / a == pytest.approx(1.0, abs=0.05)
    assert along / a == pytest.approx(1.0, abs=0.15)
    assert across / a < 0.05


def test_short_waves_excite_much_less():
    """Waves shorter than the hull (w = 5 rad/s: 2.5 m against 3.8 m) average out along it in a
    head sea: heave RAO below 0.25, against ~1 for long waves."""
    a = 0.05
    z, *_ = _free_response([regular_sea(5.0, a, math.pi)], seconds=40.0)
    print(f"\nshort head waves: heave RAO {z[0] / a:.3f}")
    assert z[0] / a < 0.25


def test_roll_in_beam_seas_follows_the_slope_and_grows_with_steepness():
    """Long beam waves (w = 1.5 rad/s, 27 m, well below the 6.5 rad/s roll resonance): the hull
    rolls with the wave slope k a (quasi-static), so the roll amplitude grows in proportion to
    the steepness; within 25 % of k a (the roll also feels the sway coupling and the GZ curve's
    curvature)."""
    w = 1.5
    k = w * w / GRAVITY_M_S2
    amps = [0.05, 0.1, 0.2]
    _, _, _, roll, _ = _free_response([regular_sea(w, a, math.pi / 2) for a in amps], seconds=60.0)
    print(f"\nbeam-sea roll / (k a): {np.round(roll / (k * np.array(amps)), 3)}")
    assert np.all(np.diff(roll) > 0)
    assert np.allclose(roll / (k * np.array(amps)), 1.0, atol=0.25)


def test_the_hull_rides_irregular_seas_and_statistics_do_not_depend_on_the_step():
    """Free-floating hulls in long-crested beam seas of code 4: the heave-velocity spread is the
    water's orbital one (within 15 %; the old model's was 2.2x), relative heave |z + zeta| stays a
    small fraction of the elevation, and halving the physics step changes the heave and roll
    spreads by < 3 %."""
    out = {}
    for dt in (0.05, 0.025):
        n = 16
        sim = BatchSimulator(n, P0, physics_dt=dt)
        for i in range(n):
            sim.reset_vehicle(i, sample_sea(4, np.random.default_rng(60 + i), None, math.pi / 2, "spectral", 32,
                                            math.inf))
        w, wd, rel, roll = [], [], [], []
        for _ in range(1500):
            sim.step(np.zeros((n, 2)))
            w.append(sim.state[:, 8].copy())
            wd.append(sim.wave[:, 6].copy())
            rel.append(sim.state[:, 2] + sim.wave_elevation_m)
            roll.append(sim.state[:, 3].copy())
        assert np.all(sim.status == 0)
        out[dt] = [np.std(w), np.std(wd), np.std(rel), np.std(roll), np.std(sim.wave_elevation_m)]
    a, b = out[0.05], out[0.025]
    print(f"\ncode 4 beam: heave-velocity spread {a[0]:.3f} m/s vs orbital {a[1]:.3f}; relative heave {a[2]:.3f} m; "
          f"roll {math.degrees(a[3]):.2f} deg; at dt 0.025: {b[0]:.3f}, roll {math.degrees(b[3]):.2f}")
    assert a[0] == pytest.approx(a[1], rel=0.15)
    assert a[2] < 0.2 * 0.25 * 1.9  # < 20 % of the elevation's std (Hs ~ 1.9 m in code 4)
    assert a[0] == pytest.approx(b[0], rel=0.03)
    assert a[3] == pytest.approx(b[3], rel=0.03)


def test_mean_drift_sums_the_components_with_the_irregular_sea_convention():
    """refresh_components sums 1/2 rho g a_k^2 R L_f (1 - e^{-2 k T}) over the components: for
    components of one wavenumber the total is rho g R L_f (1 - e^{-2kT}) m0 (sum a_k^2 / 2 = m0),
    half of what a regular wave of amplitude Hs / 2 would give; in a beam sea L_f = L along +y."""
    p = KayakParams()
    P = pack_params(p)
    sim = BatchSimulator(1, p, n_components=8)
    k = 0.5
    w = math.sqrt(k * GRAVITY_M_S2)
    hs = 1.2
    amps = np.full(8, math.sqrt(2 * hs**2 / 16 / 8))
    sea = SeaRealisation("t", 3, "mpm", hs, w, 0.257, math.pi / 2, 1, "spectral", math.inf, np.full(8, w),
                         np.full(8, math.pi / 2), amps, np.zeros(8))
    sim.reset_vehicle(0, sea)
    cv, wave = sim.comp[0], sim.wave[0]
    wave[W_PSI_X] = math.nan
    refresh_components(cv, 8, wave, 0.0, sim.hx, P)
    m0 = hs**2 / 16
    expected = (RHO_WATER_KG_M3 * GRAVITY_M_S2 * p.drift_reflection_coefficient * p.waterline_length_m
                * (1 - math.exp(-2 * k * p.draft_m)) * m0)
    assert wave[W_DFX] == pytest.approx(0.0, abs=1e-9 * expected)
    assert wave[W_DFY] == pytest.approx(expected, rel=1e-12)
    assert cv[CP_DRIFT, 0] == pytest.approx(drift_coefficient_n_m(amps[0], k, p.draft_m, 0.1))
    # heading east with the waves (following sea): the facing length is the beam, force along +x
    wave[W_PSI_X] = math.nan
    refresh_components(cv, 8, wave, math.pi / 2, sim.hx, P)
    assert wave[W_DFX] == pytest.approx(expected * p.waterline_beam_m / p.waterline_length_m, rel=1e-9)


def test_heading_tolerance_of_the_excitation_refresh():
    """The excitation is re-interpolated only when the heading moved by more than 1 deg."""
    p = KayakParams()
    P = pack_params(p)
    sim = BatchSimulator(1, p)
    sim.reset_vehicle(0, sample_sea(3, np.random.default_rng(0)))
    cv, wave = sim.comp[0], sim.wave[0]
    refresh_components(cv, 32, wave, 0.2, sim.hx, P)
    before = cv.copy()
    refresh_components(cv, 32, wave, 0.2 + math.radians(0.9), sim.hx, P)
    assert np.array_equal(cv, before) and wave[W_PSI_X] == 0.2
    refresh_components(cv, 32, wave, 0.2 + math.radians(1.1), sim.hx, P)
    assert not np.array_equal(cv, before)


def test_fast_sincos_matches_libm():
    x = np.concatenate([np.linspace(-50, 50, 20001), np.linspace(1e4, 1e5, 5001)])
    s = np.array([fast_sincos(v) for v in x])
    assert np.abs(s[:, 0] - np.sin(x)).max() < 1e-11
    assert np.abs(s[:, 1] - np.cos(x)).max() < 1e-11


def test_reset_starts_on_the_wave_without_a_drop_transient():
    """In code 6 the hull starts floating on the instantaneous wave: its heave speed in the first
    second is no larger than later (no drop), and it neither capsizes nor diverges."""
    n = 256
    sim = BatchSimulator(n, KayakParams())
    for i in range(n):
        x = np.zeros(12)
        x[5] = 0.1 * i
        sim.reset_vehicle(i, sample_sea(6, np.random.default_rng(20_000 + i)), x)
    assert np.abs(sim.state[:, 2] + sim.wave_elevation_m).max() < 0.25 * np.abs(sim.wave_elevation_m).max()
    w_rms = np.empty(200)
    for k in range(200):
        sim.step(np.zeros((n, 2)))
        w_rms[k] = math.sqrt(float(np.mean(sim.state[:, 8] ** 2)))
    assert np.all(sim.status == 0)
    assert w_rms[:10].mean() < 1.2 * w_rms[100:].mean()


def test_froude_krylov_roll_is_kept_apart_for_the_gz_curve():
    """The roll excitation the kernel applies excludes the Froude-Krylov part, which goes into
    W_KFK and the righting moment about the wave slope: their sum is the database's total."""
    p = KayakParams()
    sim = BatchSimulator(1, p, n_components=1)
    sim.reset_vehicle(0, regular_sea(1.2, 0.2, math.pi / 2, phase=0.4))
    db = p.hydro
    ib = int(np.argmin(np.abs(db.heading_rad - math.pi / 2)))
    assert sim.hx[:, ib, 3] + sim.hx[:, ib, 12] == pytest.approx(db.excitation[:, ib, 3].real, rel=1e-12, abs=1e-12)
    assert sim.wave[0, W_KFK] != 0.0


def test_wave_load_signs_at_a_crest():
    """A regular wave with its crest at the CG: the heave load lifts the hull (Z < 0, z down);
    a quarter period later the surface rises toward the bow in a following sea (slope up ahead)
    and the pitch load is bow-up, M = C55 k a in the long-wave limit; in a beam sea toward
    starboard the horizontal water
    acceleration at the crest's zero crossing pushes the hull along the wave (Y > 0)."""
    from asv_gym.physics.sea.loads import spectral_sample

    p = KayakParams()
    for direction, check in ((0.0, "heave"), (0.0, "pitch"), (math.pi / 2, "sway")):
        sim = BatchSimulator(1, p, n_components=1)
        w = 1.0
        sim.reset_vehicle(0, regular_sea(w, 0.2, direction))
        tau = np.zeros(6)
        cv, wave = sim.comp[0], sim.wave[0]
        if check == "heave":
            spectral_sample(cv, 1, wave, 0.0, 0.0, 0.0, tau)  # theta = 0: crest at the CG
            assert tau[2] < 0 and wave[1] == pytest.approx(0.2)
        elif check == "pitch":
            # theta = +pi/2 at the CG (t = T/4): zeta = a cos(pi/2 - k x) = a sin(k x) rises toward
            # +x (the bow); long-wave limit M = C55 k a (the slope times the pitch stiffness)
            spectral_sample(cv, 1, wave, 0.5 * math.pi / w, 0.0, 0.0, tau)
            assert tau[4] == pytest.approx(p.restoring_n[2] * w * w / GRAVITY_M_S2 * 0.2, rel=0.05)
        else:
            # theta = -pi/2: the crest is a quarter period away, the water accelerates along +y
            spectral_sample(cv, 1, wave, -0.5 * math.pi / w, 0.0, 0.0, tau)
            assert tau[1] > 0


def test_drift_modulation_is_an_exact_gauss_markov_step_clipped_to_plus_minus_one():
    """delta' = a delta + sigma sqrt(1 - a^2) n with a = exp(-dt / tau) and n the stream's next
    normal (recomputed from a copy of the stream); a huge sigma pins delta to the bounds."""
    from asv_gym.physics.params import P_DRIFT_STD, P_DRIFT_TC
    from asv_gym.physics.rng import normal_pair
    from asv_gym.physics.sea.drift import drift_advance
    from asv_gym.physics.sea.layout import N_WAVE, W_DELTA

    P = pack_params(KayakParams()).copy()
    wave = np.zeros(N_WAVE)
    rng = np.array([99], dtype=np.uint64)
    a = math.exp(-0.1 / P[P_DRIFT_TC])
    for _ in range(20):
        before, ref = wave[W_DELTA], rng.copy()
        n, _ = normal_pair(ref, 0)
        drift_advance(wave, rng, 0, 0.1, P)
        assert wave[W_DELTA] == pytest.approx(a * before + P[P_DRIFT_STD] * math.sqrt(1 - a * a) * n, rel=1e-12)
    P[P_DRIFT_STD] = 1e3
    seen = set()
    for _ in range(40):
        drift_advance(wave, rng, 0, 0.1, P)
        assert -1.0 <= wave[W_DELTA] <= 1.0
        seen.add(wave[W_DELTA])
    assert seen == {-1.0, 1.0}


@pytest.mark.parametrize("model", ["spectral", "filter"])
def test_first_order_loads_are_added_to_the_loads_already_there(model):
    """Both wave models add their loads to ``tau`` (which holds the thrust by then): starting from
    a non-zero ``tau`` shifts the result by exactly that much, and nothing else they write changes."""
    from asv_gym.physics.sea.layout import N_CP, N_SEA, N_WAVE, S_W0
    from asv_gym.physics.sea.loads import filter_sample, spectral_sample

    rng = np.random.default_rng(8)
    n = 12
    cv = rng.normal(size=(N_CP, n))
    base = np.arange(1.0, 7.0) * 10.0
    out = {}
    for start in (np.zeros(6), base):
        tau, wave = start.copy(), np.full(N_WAVE, 0.3)
        if model == "spectral":
            spectral_sample(cv, n, wave, 1.7, 2.0, -3.0, tau)
        else:
            sea = np.zeros(N_SEA)
            sea[S_W0] = 1.2
            filter_sample(cv, wave, sea, 0.4, 0.8, tau)
        out[tuple(start)] = (tau, wave)
    (t0, w0), (t1, w1) = out[tuple(np.zeros(6))], out[tuple(base)]
    assert np.all(np.abs(t0) > 1e-6)  # every DOF gets a load
    np.testing.assert_allclose(t1 - t0, base, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(w0, w1)


def test_spectral_loads_are_the_real_part_of_the_complex_excitation_sum():
    """tau_j = sum_k Re(X_jk a_k e^{i theta_k}), theta_k = w_k t - k_k (x cos mu_k + y sin mu_k) + eps_k,
    elevation = sum a_k cos theta_k and K_FK the same sum with the Froude-Krylov roll column, all
    against numpy's complex arithmetic (fast_sincos is accurate to ~1e-15)."""
    from asv_gym.physics.sea.layout import (
        CP_A,
        CP_CMU,
        CP_EPS,
        CP_K,
        CP_SMU,
        CP_W,
        CP_X,
        N_CP,
        N_WAVE,
        W_KFK,
        W_Z1,
        W_Z2,
    )
    from asv_gym.physics.sea.loads import spectral_sample

    rng = np.random.default_rng(12)
    n = 9
    cv = rng.normal(size=(N_CP, n))
    mu = rng.uniform(-np.pi, np.pi, n)
    cv[CP_CMU], cv[CP_SMU], cv[CP_W], cv[CP_K] = np.cos(mu), np.sin(mu), rng.uniform(0.5, 3, n), rng.uniform(0.1, 1, n)
    t, x, y = 3.3, 1.2, -0.7
    tau, wave = np.zeros(6), np.zeros(N_WAVE)
    spectral_sample(cv, n, wave, t, x, y, tau)
    theta = cv[CP_W] * t - cv[CP_K] * (x * cv[CP_CMU] + y * cv[CP_SMU]) + cv[CP_EPS]
    za = cv[CP_A] * np.exp(1j * theta)
    X = cv[CP_X:CP_X + 6] + 1j * cv[CP_X + 6:CP_X + 12]
    np.testing.assert_allclose(tau, (X * za).real.sum(axis=1), rtol=1e-12, atol=1e-12)
    assert wave[W_Z2] == pytest.approx(za.real.sum(), abs=1e-12)
    assert wave[W_Z1] == pytest.approx(za.imag.sum(), abs=1e-12)
    fk = cv[CP_X + 12] + 1j * cv[CP_X + 13]
    assert wave[W_KFK] == pytest.approx((fk * za).real.sum(), abs=1e-12)
