"""SensorConfig validation, presets and the constructors' bad-input errors."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from asv_gym.sensors import SENSOR_PRESETS, NavigationFilter, SensorConfig, SensorSuite, get_sensor_config
from asv_gym.sensors.config import CEP_PER_SIGMA


def test_presets_and_datasheet_values():
    assert set(SENSOR_PRESETS) == {"ideal", "paper", "rtk"}
    assert get_sensor_config("ideal").perfect
    p = get_sensor_config("paper")
    assert not p.perfect and p.gps_cep_m == 2.5 and p.gps_correlation_time_s == 100.0
    assert p.gyro_noise_density_rad_s_sqrt_hz == pytest.approx(math.radians(0.005))
    # per-axis sigma of a circular Gaussian with CEP 2.5 m: 2.5 / sqrt(2 ln 2) = 2.123 m (docs/sources.md: ~2.1 m)
    assert p.gps_sigma_m == pytest.approx(2.5 / 1.1774, rel=1e-4)
    assert CEP_PER_SIGMA == pytest.approx(1.17741, rel=1e-5)
    assert 0.01 <= get_sensor_config("rtk").gps_cep_m <= 0.03
    cfg = SensorConfig(gps_cep_m=1.0)
    assert get_sensor_config(cfg) is cfg


@pytest.mark.parametrize("field, value, match", [
    ("gps_cep_m", -1.0, r"gps_cep_m = -1.0 must be in \[0, 1000\]"),
    ("compass_noise_rad", -0.1, r"compass_noise_rad .* must be in \[0, 3.14"),
    ("gyro_noise_density_rad_s_sqrt_hz", -1e-5, r"gyro_noise_density_rad_s_sqrt_hz .* must be in \[0, 1\]"),
    ("gyro_bias_rad_s", math.nan, r"gyro_bias_rad_s = nan must be finite"),
    ("gps_velocity_noise_m_s", math.inf, r"gps_velocity_noise_m_s = inf must be finite"),
    ("gps_rate_hz", 0.0, r"gps_rate_hz = 0.0 Hz must be in \(0, 10000\]"),
    ("compass_rate_hz", -5.0, r"compass_rate_hz .* must be in \(0, 10000\]"),
    ("gyro_rate_hz", math.inf, r"gyro_rate_hz = inf must be finite"),
    ("gps_correlation_time_s", 0.0, r"gps_correlation_time_s .* must be in \(0, 100000\]"),
    ("gps_latency_s", 2.5, r"gps_latency_s = 2.5 s must be in \[0, 2.0\]"),
    ("compass_latency_s", -0.1, r"compass_latency_s .* \[0, 2.0\]"),
    ("gps_white_fraction", 1.5, r"gps_white_fraction = 1.5 must be in \[0, 1\]"),
    ("magnetic_inclination_rad", 1.6, r"magnetic_inclination_rad = 1.6 must be in"),
])
def test_bad_values_raise_naming_parameter_and_range(field, value, match):
    with pytest.raises(ValueError, match=match):
        SensorConfig(**{field: value})


def test_bad_types_and_names():
    with pytest.raises(TypeError, match="gps_cep_m"):
        SensorConfig(gps_cep_m="2.5")
    with pytest.raises(TypeError, match="gps_rate_hz"):
        SensorConfig(gps_rate_hz=True)
    with pytest.raises(ValueError, match=r"'gopro' is not a preset; valid: \['ideal', 'paper', 'rtk'\]"):
        get_sensor_config("gopro")
    with pytest.raises(TypeError, match="preset name"):
        get_sensor_config(3)
    with pytest.raises(ValueError, match="num_vehicles"):
        SensorSuite(0, "paper")
    with pytest.raises(ValueError, match="control_dt"):
        SensorSuite(2, "paper", control_dt=math.nan)
    with pytest.raises(ValueError, match="control_dt"):
        NavigationFilter(2, "paper", control_dt=0.0)
    with pytest.raises(ValueError, match="not a preset"):
        NavigationFilter(2, "nope")
    s = SensorSuite(2, "paper")
    with pytest.raises(TypeError, match="Generator"):
        s.reset(0, 42)
    with pytest.raises(ValueError, match=r"vehicle index 2 must be in \[0, 1\]"):
        s.reset(2, np.random.default_rng(0))
    with pytest.raises(ValueError, match=r"expected \(2, 12\)"):
        s.measure(np.zeros((3, 12)), np.zeros(3))
    f = NavigationFilter(2, "paper")
    with pytest.raises(ValueError, match="finite"):
        f.reset(0, np.full(12, np.nan))
    with pytest.raises(ValueError, match=r"\(12,\)"):
        f.reset(0, np.zeros(6))


@pytest.mark.parametrize("name", [f.name for f in dataclasses.fields(SensorConfig) if f.name != "perfect"])
def test_every_field_has_a_finite_upper_bound_named_in_the_error(name):
    """Before: SensorConfig(gps_cep_m=1e200) and the other noise fields overflowed in the models."""
    with pytest.raises(ValueError, match=rf"SensorConfig.{name} = 1e\+200 .*must be in [\[(].*, [0-9.]+[\])]"):
        SensorConfig(**{name: 1e200})


@pytest.mark.parametrize("value", [np.float32(2.5), np.float64(2.5), np.int64(2)])
def test_numpy_scalars_are_accepted_and_stored_as_floats(value):
    cfg = SensorConfig(gps_cep_m=value)
    assert type(cfg.gps_cep_m) is float and cfg.gps_cep_m == float(value)


def test_numpy_arrays_and_bools_are_refused():
    with pytest.raises(TypeError, match="gps_cep_m .* must be a real number, not ndarray"):
        SensorConfig(gps_cep_m=np.array([2.5]))
    with pytest.raises(TypeError, match="must be a real number, not bool"):
        SensorConfig(gps_cep_m=np.bool_(True))
