"""The beam-sea yaw-walk measurement: at small amplitudes (where today's model is linear in yaw)
the steady yaw amplitude at w scales with a, and the table normalises by the smallest amplitude."""

from __future__ import annotations

import math

import numpy as np
import pytest

from asv_gym.physics.params import KayakParams
from asv_gym.physics.validate.rao import bem_rao
from asv_gym.physics.validate.yaw_walk import markdown_table, yaw_walk

P0 = KayakParams(drift_reflection_coefficient=0.0)


@pytest.fixture(scope="module")
def small_waves():
    return yaw_walk(P0, [0.01, 0.02], seconds=40.0)


def test_small_amplitude_yaw_is_linear_in_a(small_waves):
    """Measured today: yaw amplitude at 4.5 rad/s 0.0096 and 0.0191 deg at a = 0.01 and 0.02 m (per a
    within 1 %), roll 1.64 and 3.28 deg; asserted: both per a within 5 %, and the roll of the order of
    the BEM RAO's (within 25 %; docs/validation.md has 1.12 of it)."""
    w = small_waves
    assert np.all(w.status == 0)
    per_a = w.yaw_amplitude_deg / w.amplitudes_m
    assert per_a[1] == pytest.approx(per_a[0], rel=0.05)
    roll_per_a = w.roll_amplitude_deg / w.amplitudes_m
    assert roll_per_a[1] == pytest.approx(roll_per_a[0], rel=0.05)
    roll_bem = math.degrees(abs(bem_rao(P0, [4.5], math.pi / 2)[0, 3]))
    assert roll_per_a[0] == pytest.approx(roll_bem, rel=0.25)
    assert np.all(w.yaw_peak_to_peak_deg >= 2 * w.yaw_amplitude_deg * 0.99)  # the oscillation is in the range


def test_table_normalises_by_the_smallest_amplitude(small_waves):
    lines = markdown_table(small_waves).splitlines()
    rows = [ln for ln in lines if ln.startswith("| 0.0")]
    assert len(rows) == 2
    assert rows[0].split("|")[3].strip() == "1.00" and rows[0].split("|")[5].strip() == "1.00"
    rel = float(rows[1].split("|")[5])
    assert rel == pytest.approx((small_waves.yaw_amplitude_deg[1] / 0.02) / (small_waves.yaw_amplitude_deg[0] / 0.01),
                                abs=0.006)


def test_v2_yaw_amplitude_scales_with_a_up_to_five_centimetres():
    """v2 (C_RB on omega_LF = (0, 0, r)): at a = 0.01, 0.02 and 0.05 m in beam seas at 4.5 rad/s the
    steady yaw amplitude per a is the same within 20 % (measured: within 1 %), and the heading stays
    within 1 deg (v1 at 0.05 m: the hull yaws by 57 deg). One line back (omega = (p, q, r)) fails it."""
    from asv_gym.physics.params import params_for_env_version

    w = yaw_walk(params_for_env_version(2, drift_reflection_coefficient=0.0), [0.01, 0.02, 0.05], seconds=40.0)
    assert np.all(w.status == 0)
    per_a = w.yaw_amplitude_deg / w.amplitudes_m
    np.testing.assert_allclose(per_a, per_a[0], rtol=0.2)
    assert np.all(w.yaw_peak_to_peak_deg < 1.0)
