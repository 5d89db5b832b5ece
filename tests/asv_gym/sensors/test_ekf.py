"""NavigationFilter: better than the raw GPS on a straight run, always finite, deterministic."""

from __future__ import annotations

import math

import numpy as np
import pytest

from asv_gym.physics import BatchSimulator, KayakParams, sample_sea
from asv_gym.sensors import NavigationFilter, SensorSuite, estimated_state


@pytest.fixture(scope="module")
def straight_run():
    """Truth of 16 kayaks at 50 % thrust, straight ahead in calm water, 150 s at 10 Hz, headings spread."""
    n, steps, dt = 16, 1500, 0.1
    params = KayakParams()
    sim = BatchSimulator(n, params, control_dt=dt)
    calm = sample_sea(0, np.random.default_rng(0), params)
    for i in range(n):
        st = np.zeros(12)
        st[5] = 2 * math.pi * i / n - math.pi
        st[6] = 1.68
        sim.reset_vehicle(i, calm, st, 0.0, 0.5)
    truth = [sim.state.copy()]
    for _ in range(steps - 1):
        sim.step()
        truth.append(sim.state.copy())
    return np.stack(truth), dt


def _filter_run(truth, dt, preset, seed=0):
    steps, n, _ = truth.shape
    s, f = SensorSuite(n, preset, dt), NavigationFilter(n, preset, dt)
    for i in range(n):
        s.reset(i, np.random.default_rng(seed + i))
        f.reset(i, truth[0, i])
    meas, est = [], []
    for k in range(steps):
        m = s.measure(truth[k], np.full(n, k * dt))
        meas.append(m)
        est.append(f.update(m))
    return meas, est


def test_filter_beats_raw_gps_on_a_straight_run(straight_run):
    truth, dt = straight_run
    meas, est = _filter_run(truth, dt, "paper")
    skip = 100  # 10 s of filter convergence
    fix = np.stack([m["new_fix"] for m in meas])[skip:]
    raw = np.stack([m["gps_position"] for m in meas])[skip:] - truth[skip:, :, 0:2]
    fil = np.stack([e["position"] for e in est])[skip:] - truth[skip:, :, 0:2]
    rms = lambda e: float(np.sqrt(np.mean(np.sum(e ** 2, axis=-1))))  # noqa: E731
    raw_all, fil_all = rms(raw), rms(fil)
    raw_fix, fil_fix = rms(raw[fix]), rms(fil[fix])
    head = np.stack([e["heading"] for e in est])[skip:] - truth[skip:, :, 5]
    head_rms = math.degrees(float(np.sqrt(np.mean(np.arctan2(np.sin(head), np.cos(head)) ** 2))))
    u_err = np.stack([e["velocity_body"][:, 0] for e in est])[skip:] - truth[skip:, :, 6]
    print(f"\nposition RMS (m): raw GPS held {raw_all:.3f}, at fixes {raw_fix:.3f}; filter {fil_all:.3f}, at fixes "
          f"{fil_fix:.3f}; heading RMS {head_rms:.2f} deg; surge RMS {np.sqrt(np.mean(u_err ** 2)):.3f} m/s")
    # paired comparison (same GPS errors): the filter removes the white part and the stale-fix lag; the
    # Gauss-Markov part (80 % of the variance) it cannot see, so the margin is bounded by sqrt(0.8) = 0.89
    assert fil_fix < 0.97 * raw_fix
    assert fil_all < 0.97 * raw_all
    assert head_rms < 3.0  # the compass alone: 1.5 deg noise + tilt (calm: none)
    assert float(np.sqrt(np.mean(u_err ** 2))) < 0.1


def test_ideal_filter_is_the_truth_on_the_run(straight_run):
    truth, dt = straight_run
    _, est = _filter_run(truth[:50], dt, "ideal")
    for k, e in enumerate(est):
        assert np.array_equal(estimated_state(e), truth[k])


def test_never_non_finite_under_random_truth():
    # 200 vehicles x 600 steps = 1.2e5 vehicle-steps of erratic truth: jumps of tens of metres, headings
    # anywhere, speeds up to 6 m/s, rates up to 5 rad/s, and now and then a non-finite truth row
    n, steps, dt = 200, 600, 0.1
    rng = np.random.default_rng(5)
    s, f = SensorSuite(n, "paper", dt), NavigationFilter(n, "paper", dt)
    x = np.zeros((n, 12))
    for i in range(n):
        s.reset(i, np.random.default_rng(100 + i))
        f.reset(i, x[i])
    for k in range(steps):
        x[:, 0:2] += rng.normal(0, 1, (n, 2)) * np.where(rng.random((n, 1)) < 0.01, 50.0, 0.3)
        x[:, 3:5] = rng.uniform(-1.2, 1.2, (n, 2))
        x[:, 5] = rng.uniform(-20, 20, n)
        x[:, 6:9] = rng.uniform(-6, 6, (n, 3))
        x[:, 9:12] = rng.uniform(-5, 5, (n, 3))
        xt = x.copy()
        bad = rng.random(n) < 0.005
        xt[bad, rng.integers(0, 12)] = rng.choice([np.nan, np.inf, -np.inf])
        est = f.update(s.measure(xt, np.full(n, k * dt)))
        for key, v in est.items():
            assert np.all(np.isfinite(v)), (k, key)
        assert np.all(np.abs(est["heading"]) <= math.pi)


def test_filter_is_deterministic_and_batch_equals_single(straight_run):
    truth, dt = straight_run
    tr = truth[:200, :4]
    _, a = _filter_run(tr, dt, "paper", seed=3)
    _, b = _filter_run(tr, dt, "paper", seed=3)
    sa = np.stack([estimated_state(e) for e in a])
    assert np.array_equal(sa, np.stack([estimated_state(e) for e in b]))
    for i in range(4):
        _, single = _filter_run(tr[:, i:i + 1], dt, "paper", seed=3 + i)
        assert np.array_equal(sa[:, i], np.stack([estimated_state(e) for e in single])[:, 0]), i


def test_filter_estimates_the_gyro_bias(straight_run):
    truth, dt = straight_run
    n = truth.shape[1]
    s, f = SensorSuite(n, "paper", dt), NavigationFilter(n, "paper", dt)
    for i in range(n):
        s.reset(i, np.random.default_rng(i))
        f.reset(i, truth[0, i])
    for k in range(truth.shape[0]):
        e = f.update(s.measure(truth[k], np.full(n, k * dt)))
    # the yaw-rate bias (drawn with std 0.5 deg/s) is observed through the compass; after 150 s it is
    # known to better than 0.1 deg/s (a wrong sign in the gyro model would double it instead)
    assert np.max(np.abs(e["gyro_bias"] - s.bias[:, 2])) < math.radians(0.1)
    assert np.sqrt(np.mean((e["rates"][:, 2] - truth[-1, :, 11]) ** 2)) < math.radians(0.1)


def test_sparse_covariance_prediction_equals_dense():
    # _predict writes F P F^T out for the sparse F; check it against the dense product of the Jacobian
    from asv_gym.sensors.ekf import NX, _predict
    rng = np.random.default_rng(2)
    A = rng.normal(size=(NX, NX))
    P = A @ A.T
    x = np.array([1.0, 2.0, 0.7, 1.6, -0.2, 0.05, 0.01])
    q = rng.random(NX)
    dt = 0.1
    c, s, u, v = math.cos(x[2]), math.sin(x[2]), x[3], x[4]
    F = np.eye(NX)
    F[0, 2:5] = [(-u * s - v * c) * dt, c * dt, -s * dt]
    F[1, 2:5] = [(u * c - v * s) * dt, s * dt, c * dt]
    F[2, 5] = dt
    expected = F @ P @ F.T + np.diag(q)
    xp, Pp = x.copy(), P.copy()
    _predict(xp, Pp, q, dt)
    np.testing.assert_allclose(Pp, expected, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(xp[:3], x[:3] + dt * np.array([u * c - v * s, u * s + v * c, x[5]]), rtol=1e-14)


def test_sparse_scalar_update_has_the_dense_bits():
    # _scalar_update sums P h and h P h over h's nonzero columns only: the dense update's bits, written out
    # here in plain Python (a zero h entry's +-0 term changes no sum)
    from asv_gym.sensors.ekf import NX, _scalar_update
    rng = np.random.default_rng(4)
    for cols in ((5, 6), (2, 5), (0, 2, 3, 4), (1, 2, 3, 4), (2, 3, 4)):
        A = rng.normal(size=(NX, NX))
        P = A @ A.T
        x = rng.normal(size=NX)
        hv = tuple(float(v) for v in rng.normal(size=len(cols)))
        h = np.zeros(NX)
        h[list(cols)] = hv
        innov, r = float(rng.normal()), 0.3
        xd, Pd = x.copy(), P.copy()
        ph = [0.0] * NX
        for a in range(NX):  # a plain loop (Python 3.12's sum() of floats is compensated)
            for b in range(NX):
                ph[a] += Pd[a, b] * h[b]
        S = r
        for a in range(NX):
            S += h[a] * ph[a]
        for a in range(NX):
            k = ph[a] / S
            xd[a] += k * innov
            for b in range(NX):
                Pd[a, b] -= k * ph[b]
        xs, Ps = x.copy(), P.copy()
        _scalar_update(xs, Ps, cols, hv, innov, r, np.zeros(NX))
        assert xs.tobytes() == xd.tobytes() and Ps.tobytes() == Pd.tobytes()


def test_rough_sea_truth_code_6():
    # 100 kayaks x 1000 steps (1e5 vehicle-steps) of the simulator's own truth in sea state 6 (Hs 5 m),
    # steering back and forth: the estimate stays finite; the filter still beats the held raw GPS
    n, steps, dt = 100, 1000, 0.1
    params = KayakParams()
    sim = BatchSimulator(n, params, control_dt=dt)
    rng = np.random.default_rng(6)
    s, f = SensorSuite(n, "paper", dt), NavigationFilter(n, "paper", dt)
    for i in range(n):
        st = np.zeros(12)
        st[5] = rng.uniform(-math.pi, math.pi)
        st[6] = 1.5
        sim.reset_vehicle(i, sample_sea(6, rng, params), st, 0.0, 0.5)
        s.reset(i, rng)
        f.reset(i, sim.state[i].copy())
    raw, fil = [], []
    cmd = np.zeros((n, 2))
    cmd[:, 1] = 0.5
    for k in range(steps):
        cmd[:, 0] = 0.3 * math.sin(0.05 * k)
        sim.step(cmd)
        m = s.measure(sim.state, np.full(n, (k + 1) * dt))
        e = f.update(m)
        for key, v in e.items():
            assert np.all(np.isfinite(v)), (k, key)
        if k >= 100:
            ok = sim.status == 0
            raw.append(np.sum((m["gps_position"] - sim.state[:, :2])[ok] ** 2, axis=1))
            fil.append(np.sum((e["position"] - sim.state[:, :2])[ok] ** 2, axis=1))
    raw_rms, fil_rms = math.sqrt(np.mean(np.concatenate(raw))), math.sqrt(np.mean(np.concatenate(fil)))
    print(f"\ncode 6: position RMS raw GPS held {raw_rms:.3f} m, filter {fil_rms:.3f} m, "
          f"{int(np.sum(sim.status != 0))} vehicles flagged by the simulator")
    assert fil_rms < raw_rms


def test_filter_compensates_gps_latency(straight_run):
    # nearly noise-free GPS 0.5 s late: the raw fix lags 0.84 m behind a hull at 1.68 m/s; the filter's
    # first-order compensation (z = p - L v_ned) removes the lag (a sign slip in it would double it)
    from asv_gym.sensors import SensorConfig
    truth, dt = straight_run
    cfg = SensorConfig(gps_cep_m=0.05, gps_white_fraction=1.0, gps_latency_s=0.5, gps_rate_hz=5.0)
    truth = truth[:400]
    meas, est = _filter_run(truth, dt, cfg)
    raw = np.stack([m["gps_position"] for m in meas])[100:] - truth[100:, :, 0:2]
    fil = np.stack([e["position"] for e in est])[100:] - truth[100:, :, 0:2]
    raw_rms, fil_rms = np.sqrt(np.mean(np.sum(raw ** 2, -1))), np.sqrt(np.mean(np.sum(fil ** 2, -1)))
    print(f"\nlatency 0.5 s: raw RMS {raw_rms:.3f} m, filter RMS {fil_rms:.3f} m")
    assert raw_rms > 0.7
    assert fil_rms < 0.1
