"""``sensors.gyro``: one sample is truth + bias (after its random-walk step) + white noise, with the
draws in the documented order (three bias steps, then three white noises)."""

from __future__ import annotations

import math

import numpy as np

from asv_gym.physics.rng import normal_pair
from asv_gym.sensors.gyro import gyro_sample
from asv_gym.sensors.layout import N_Q, Q_QB, Q_SG


def test_sample_steps_the_bias_then_adds_white_noise():
    Q = np.zeros(N_Q)
    Q[Q_QB], Q[Q_SG] = 0.01, 0.02
    rng = np.array([31337], dtype=np.uint64)
    c = rng.copy()
    (b1, b2), (b3, g1), (g2, g3) = normal_pair(c, 0), normal_pair(c, 0), normal_pair(c, 0)
    truth = np.zeros(12)
    truth[9:12] = 0.1, -0.2, 0.3
    bias, out = np.array([0.001, 0.002, -0.003]), np.zeros(3)
    gyro_sample(truth, bias, 0.25, rng, 0, Q, out)
    qb = 0.01 * math.sqrt(0.25)
    want_bias = np.array([0.001 + qb * b1, 0.002 + qb * b2, -0.003 + qb * b3])
    np.testing.assert_allclose(bias, want_bias, rtol=1e-14)
    np.testing.assert_allclose(out, truth[9:12] + want_bias + 0.02 * np.array([g1, g2, g3]), rtol=1e-14)
    assert rng[0] == c[0]  # exactly six normals drawn
