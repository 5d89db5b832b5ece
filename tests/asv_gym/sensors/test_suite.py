"""Statistics, clocks, latency, tilt error and determinism of SensorSuite.

Tolerances: CEP 10 %, correlation time 20 %, tilt 10 %; each sample size below is
chosen so that the statistical spread is several times smaller than the tolerance (stated per test).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from asv_gym.sensors import (
    NavigationFilter,
    SensorConfig,
    SensorSuite,
    estimated_state,
)

QUIET = dict(gps_cep_m=0.0, gps_velocity_noise_m_s=0.0, compass_noise_rad=0.0, gyro_noise_density_rad_s_sqrt_hz=0.0,
             gyro_bias_rad_s=0.0, gyro_bias_random_walk_rad_s_sqrt_s=0.0, gps_latency_s=0.0)


def _suite(n, cfg, dt, seed0=0):
    s = SensorSuite(n, cfg, dt)
    for i in range(n):
        s.reset(i, np.random.default_rng(seed0 + i))
    return s


def test_gps_cep_matches_config():
    # 2000 vehicles x 2 fixes 300 s apart (3 time constants: correlation 0.05) = ~4000 independent
    # radii; the sample median's std is ~1.2 % of the CEP, so 10 % is ~8 sigma. Using sigma = CEP
    # (a one-line slip) would give +18 %.
    n = 2000
    s = _suite(n, "paper", 300.0)
    truth = np.zeros((n, 12))
    r = [np.hypot(*s.measure(truth, np.full(n, k * 300.0))["gps_position"].T) for k in range(2)]
    cep = float(np.median(np.concatenate(r)))
    print(f"\nmeasured CEP {cep:.3f} m (configured 2.5 m)")
    assert cep == pytest.approx(2.5, rel=0.10)


def test_gps_gauss_markov_correlation_time():
    # white part off, T = 20 s, fixes every 1 s: 400 vehicles x 800 s; the lag-T autocorrelation
    # (exp(-1)) has a spread of ~0.01-0.02, i.e. ~4 % on T; the tolerance is 20 %.
    T, n, steps = 20.0, 400, 800
    cfg = SensorConfig(gps_white_fraction=0.0, gps_correlation_time_s=T, gps_rate_hz=1.0, gps_latency_s=0.0)
    s = _suite(n, cfg, 1.0)
    truth = np.zeros((n, 12))
    e = np.stack([s.measure(truth, np.full(n, float(k)))["gps_position"][:, 0] for k in range(steps)])
    e = e - e.mean()
    lag = int(T)
    rho = np.sum(e[lag:] * e[:-lag]) / math.sqrt(np.sum(e[lag:] ** 2) * np.sum(e[:-lag] ** 2))
    t_est = -lag / math.log(rho)
    print(f"\nmeasured correlation time {t_est:.2f} s (configured {T} s), std {e.std():.3f} m "
          f"(configured {cfg.gps_sigma_m:.3f} m)")
    assert t_est == pytest.approx(T, rel=0.20)
    assert e.std() == pytest.approx(cfg.gps_sigma_m, rel=0.10)


def test_update_rates_fix_changes_only_at_fix_times():
    cfg = SensorConfig(gps_rate_hz=1.0, compass_rate_hz=2.5, gyro_rate_hz=5.0, gps_latency_s=0.0)
    n, dt = 3, 0.1
    s = _suite(n, cfg, dt)
    truth = np.zeros((n, 12))
    prev = None
    for k in range(60):
        truth[:, 0] = 1.5 * k * dt  # moving, so every fix differs
        truth[:, 5] = 0.01 * k
        truth[:, 11] = 0.01 * k
        m = s.measure(truth, np.full(n, k * dt))
        assert np.all(m["new_fix"] == (k % 10 == 0)), k
        assert np.all(m["new_compass"] == (k % 4 == 0)), k
        assert np.all(m["new_gyro"] == (k % 2 == 0)), k
        assert np.all(m["gps_valid"])
        if prev is not None:
            changed = np.any(m["gps_position"] != prev["gps_position"], axis=1)
            assert np.all(changed == m["new_fix"]), k
            assert np.all((m["compass_heading"] != prev["compass_heading"]) == m["new_compass"]), k
            assert np.all(np.any(m["gyro_rate"] != prev["gyro_rate"], axis=1) == m["new_gyro"]), k
        prev = m


def test_latency_in_control_steps():
    cfg = SensorConfig(**{**QUIET, "gps_latency_s": 0.3, "compass_latency_s": 0.2, "gyro_latency_s": 0.1,
                          "gps_rate_hz": 10.0, "compass_rate_hz": 10.0, "gyro_rate_hz": 10.0})
    n, dt = 2, 0.1
    s = _suite(n, cfg, dt)
    truths = []
    for k in range(30):
        x = np.zeros((n, 12))
        x[:, 0] = k + 0.0
        x[:, 1] = 2.0 * k
        x[:, 5] = 0.02 * k
        x[:, 11] = 0.1 * k
        truths.append(x)
        m = s.measure(x, np.full(n, k * dt))
        d_gps, d_cmp, d_gyr = truths[max(0, k - 3)], truths[max(0, k - 2)], truths[max(0, k - 1)]
        np.testing.assert_allclose(m["gps_position"], d_gps[:, 0:2], atol=1e-12)
        np.testing.assert_allclose(m["compass_heading"], d_cmp[:, 5], atol=1e-12)
        np.testing.assert_allclose(m["gyro_rate"][:, 2], d_gyr[:, 11], atol=1e-12)


def test_compass_tilt_error_through_the_suite():
    """The suite's compass reads the tilt error of ``compass.py`` (-9.5 deg at 10 deg roll)."""
    I, phi = math.radians(44.0), math.radians(10.0)
    expected = -math.atan(math.tan(I) * math.sin(phi))
    # through the suite with the paper's 1.5 deg noise: mean error of 4000 samples (std of the mean
    # 0.024 deg, 0.25 % of 9.5 deg) within 10 % of the formula
    n = 4000
    s = _suite(n, SensorConfig(), 0.1)
    truth = np.zeros((n, 12))
    truth[:, 3] = phi
    err = s.measure(truth, np.zeros(n))["compass_heading"]
    print(f"\nmean compass error at 10 deg roll: {math.degrees(err.mean()):.3f} deg "
          f"(formula {math.degrees(expected):.3f} deg)")
    assert err.mean() == pytest.approx(expected, rel=0.10)
    assert err.std() == pytest.approx(math.radians(1.5), rel=0.10)


def test_gyro_bias_and_noise_statistics():
    # per-episode bias std over 2000 vehicles (spread ~1.6 %), white noise per averaged sample
    n = 2000
    cfg = SensorConfig(gyro_bias_random_walk_rad_s_sqrt_s=0.0, gyro_noise_density_rad_s_sqrt_hz=math.radians(0.5))
    s = _suite(n, cfg, 0.1)
    truth = np.zeros((n, 12))
    K = 20
    g = np.stack([s.measure(truth, np.full(n, k * 0.1))["gyro_rate"] for k in range(K)])
    sigma_w = math.radians(0.5) / math.sqrt(0.1)  # ND / sqrt(control_dt): the 100 Hz samples averaged per step
    # episode mean = bias + mean of K white samples
    assert g.mean(axis=0).std() == pytest.approx(math.hypot(cfg.gyro_bias_rad_s, sigma_w / math.sqrt(K)), rel=0.06)
    white = (g - g.mean(axis=0)).std() * math.sqrt(K / (K - 1))
    assert white == pytest.approx(sigma_w, rel=0.05)


def _run(n, seeds, truths):
    s = SensorSuite(n, "paper", 0.1)
    for i, sd in enumerate(seeds):
        s.reset(i, np.random.default_rng(sd))
    out = []
    for k, x in enumerate(truths):
        m = s.measure(x, np.full(n, k * 0.1))
        out.append(np.concatenate([m["gps_position"].ravel(), m["sog_cog"].ravel(), m["compass_heading"],
                                   m["gyro_rate"].ravel()]))
    return np.stack(out)


def test_determinism_and_batch_equals_single():
    rng = np.random.default_rng(7)
    truths = [rng.normal(size=(3, 12)) for _ in range(60)]
    a = _run(3, [11, 12, 13], truths)
    b = _run(3, [11, 12, 13], truths)
    assert np.array_equal(a, b)
    c = _run(3, [11, 12, 14], truths)
    assert not np.array_equal(a, c)
    batch = a.reshape(60, -1)
    for i, sd in enumerate([11, 12, 13]):
        single = _run(1, [sd], [x[i:i + 1] for x in truths])
        # columns of vehicle i in the batch rows: gps (2 per vehicle), sog_cog (2), compass (1), gyro (3)
        cols = np.concatenate([np.arange(2 * i, 2 * i + 2), 6 + np.arange(2 * i, 2 * i + 2), [12 + i],
                               15 + np.arange(3 * i, 3 * i + 3)])
        assert np.array_equal(batch[:, cols], single), i


def test_ideal_preset_is_the_truth_exactly():
    rng = np.random.default_rng(3)
    n = 5
    s = SensorSuite(n, "ideal", 0.1)
    f = NavigationFilter(n, "ideal", 0.1)
    for i in range(n):
        s.reset(i, np.random.default_rng(i))
    for k in range(10):
        x = rng.normal(size=(n, 12)) * 3.0
        if k == 0:
            for i in range(n):
                f.reset(i, x[i])
        est = f.update(s.measure(x, np.full(n, 0.1 * k)))
        assert np.array_equal(estimated_state(est), x)
        assert np.array_equal(est["position"], x[:, :2]) and np.array_equal(est["heading"], x[:, 5])
