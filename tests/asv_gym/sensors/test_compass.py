"""``sensors.compass``: the uncompensated compass's heading and tilt error, and its sample (one normal
from the vehicle's stream, the noise added and the heading wrapped)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from asv_gym.physics.rng import normal_pair
from asv_gym.sensors.compass import compass_heading_uncompensated, compass_sample
from asv_gym.sensors.layout import N_Q, Q_CI, Q_SC, Q_SI

I_RAD = math.radians(44.0)


def test_tilt_error_at_north_is_minus_atan_tan_i_sin_phi():
    """docs/sources.md sec. 2: 9.5 deg at 10 deg roll for I = 44 deg; none when level or heading east."""
    phi = math.radians(10.0)
    expected = -math.atan(math.tan(I_RAD) * math.sin(phi))
    assert math.degrees(expected) == pytest.approx(-9.52, abs=0.01)
    ci, si = math.cos(I_RAD), math.sin(I_RAD)
    assert compass_heading_uncompensated(phi, 0.0, 0.0, ci, si) == pytest.approx(expected, rel=1e-12)
    assert compass_heading_uncompensated(0.0, 0.0, 1.0, ci, si) == pytest.approx(1.0, abs=1e-12)
    assert compass_heading_uncompensated(phi, 0.0, math.pi / 2, ci, si) == pytest.approx(math.pi / 2, abs=1e-12)


def test_sample_adds_the_scaled_next_normal_and_wraps():
    Q = np.zeros(N_Q)
    Q[Q_CI], Q[Q_SI], Q[Q_SC] = math.cos(I_RAD), math.sin(I_RAD), 0.5
    truth = np.zeros(12)
    truth[5] = math.pi - 0.01  # near the wrap
    rng = np.array([12345], dtype=np.uint64)
    c1, _ = normal_pair(rng.copy(), 0)
    got = compass_sample(truth, rng, 0, Q)
    want = math.remainder(math.pi - 0.01 + 0.5 * c1, 2 * math.pi)
    assert got == pytest.approx(want, abs=1e-12) and -math.pi < got <= math.pi
    assert rng[0] != 12345  # the stream advanced
