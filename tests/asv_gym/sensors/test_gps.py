"""``sensors.gps``: the Gauss-Markov error's exact step, the position and SOG/COG samples, each
against its equation with the normals recomputed from a copy of the vehicle's stream."""

from __future__ import annotations

import math

import numpy as np
import pytest

from asv_gym.physics.kinematics import rotation_body_to_ned
from asv_gym.physics.rng import normal_pair
from asv_gym.sensors.gps import gps_error_step, gps_position_sample, sog_cog_sample, true_sog_cog
from asv_gym.sensors.layout import N_Q, Q_SGM, Q_SV, Q_SW, Q_TAU


def _q(**kw):
    Q = np.zeros(N_Q)
    Q[Q_TAU], Q[Q_SGM], Q[Q_SW], Q[Q_SV] = kw.get("tau", 100.0), kw.get("sgm", 2.0), kw.get("sw", 0.5), 0.1
    return Q


def test_gauss_markov_step_is_exact():
    """b' = a b + sigma sqrt(1 - a^2) n, a = exp(-dt / T)."""
    Q, gm, rng = _q(), np.array([1.0, -2.0]), np.array([7], dtype=np.uint64)
    n1, n2 = normal_pair(rng.copy(), 0)
    gps_error_step(gm, rng, 0, 0.2, Q)
    a = math.exp(-0.2 / 100.0)
    np.testing.assert_allclose(gm, [a * 1.0 + 2.0 * math.sqrt(1 - a * a) * n1,
                                    a * -2.0 + 2.0 * math.sqrt(1 - a * a) * n2], rtol=1e-14)


def test_gauss_markov_stationary_std_and_decorrelation():
    """Stepped from its stationary law, b keeps std sigma_gm and its lag-T correlation is 1/e."""
    n = 20000
    Q = _q(tau=10.0, sgm=2.0)
    rng = np.arange(1, n + 1, dtype=np.uint64) * np.uint64(7919)
    b0 = np.random.default_rng(0).normal(0.0, 2.0, (n, 2))
    b = b0.copy()
    for i in range(n):
        for _ in range(10):
            gps_error_step(b[i], rng, i, 1.0, Q)
    assert b.std() == pytest.approx(2.0, rel=0.03)
    assert np.mean(b * b0) / 4.0 == pytest.approx(math.exp(-1.0), abs=0.02)


def test_position_is_truth_plus_error_plus_white_noise():
    Q, rng = _q(), np.array([99], dtype=np.uint64)
    truth, gm, out = np.arange(12.0), np.array([0.3, -0.4]), np.zeros(2)
    w1, w2 = normal_pair(rng.copy(), 0)
    gps_position_sample(truth, gm, rng, 0, Q, out)
    np.testing.assert_allclose(out, [0.0 + 0.3 + 0.5 * w1, 1.0 - 0.4 + 0.5 * w2], rtol=1e-14)


def test_sog_cog_is_the_noisy_ground_velocity_of_eq_2():
    Q, rng = _q(), np.array([5], dtype=np.uint64)
    truth = np.zeros(12)
    truth[3:6] = 0.1, -0.05, 0.7
    truth[6:9] = 1.5, 0.2, 0.05
    v1, v2 = normal_pair(rng.copy(), 0)
    out = np.zeros(2)
    sog_cog_sample(truth, rng, 0, Q, out)
    R = np.array(rotation_body_to_ned(0.1, -0.05, 0.7))
    vn, ve = (R @ truth[6:9])[:2] + 0.1 * np.array([v1, v2])
    np.testing.assert_allclose(out, [math.hypot(vn, ve), math.atan2(ve, vn)], rtol=1e-12)
    # without the noise: the same ground velocity as the vectorised truth
    np.testing.assert_allclose(true_sog_cog(truth[None])[0], [math.hypot(*(R @ truth[6:9])[:2]),
                                                              math.atan2((R @ truth[6:9])[1], (R @ truth[6:9])[0])])
