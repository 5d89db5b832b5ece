"""``sensors.layout``: every buffer's offsets contiguous and non-overlapping, the generated constants
its offsets, and the named views of a measurement the suite's buffer itself."""

from __future__ import annotations

import numpy as np
import pytest

from asv_gym.sensors import SensorSuite
from asv_gym.sensors import layout as L

LAYOUTS = ("VEHICLE", "MEASUREMENT", "FLAGS", "SUITE", "EKF_STATE", "EKF_CONSTANTS", "ESTIMATE")


@pytest.mark.parametrize("name", LAYOUTS)
def test_offsets_contiguous_and_exported(name):
    lay = getattr(L, name)
    cols = [c for f, w in lay.fields for c in range(lay.offset[f], lay.offset[f] + w)]
    assert cols == list(range(lay.size))
    for const, value in lay.constants().items():
        assert getattr(L, const) == value and type(getattr(L, const)) is int


def test_estimate_carries_the_simulators_state_first():
    assert (L.E_STATE, L.E_BIAS, L.E_PSTD, L.N_E) == (0, 12, 13, 14)


def test_measurement_dict_views_alias_the_suites_buffers():
    s = SensorSuite(2, "paper", 0.1)
    for i in range(2):
        s.reset(i, np.random.default_rng(i))
    m = s.measure(np.zeros((2, 12)), np.zeros(2))
    packed = m["packed"]
    assert packed.shape == (2, L.N_M) and m["flags"].shape == (2, L.N_F)
    for key, field in (("gps_position", "GPS"), ("gyro_rate", "GYRO"), ("compass_heading", "COMPASS")):
        assert np.shares_memory(m[key], packed)
        np.testing.assert_array_equal(m[key], L.MEASUREMENT.view(packed, field))
    np.testing.assert_array_equal(m["sog_cog"], packed[:, L.M_SOG:L.M_COG + 1])
