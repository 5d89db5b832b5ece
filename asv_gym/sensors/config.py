"""Sensor parameters (``SensorConfig``) and the named presets.

Every value carries its source; "estimate" marks a value chosen by us within the datasheet's
range or from common practice. Datasheet figures: ``docs/sources.md`` section 2
(u-blox NEO-7 UBX-13003830, Honeywell HMC5883L, InvenSense MPU-6000/6050 rev 3.4).

GPS horizontal error: per axis (north, east) the sum of a first-order Gauss-Markov process
(variance ``(1 - f) sigma^2``, time constant ``gps_correlation_time_s``) and white noise
(variance ``f sigma^2``), f = ``gps_white_fraction``. Both parts are Gaussian and independent per
axis, so the horizontal error is circular Gaussian with per-axis sigma and its CEP (the median
radial error) is ``CEP = sigma sqrt(2 ln 2) = 1.1774 sigma``: sigma = CEP / 1.1774 (2.12 m for
2.5 m CEP, docs/sources.md section 2).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

CEP_PER_SIGMA = math.sqrt(2.0 * math.log(2.0))  # median of a Rayleigh(sigma) radius / sigma
MAX_LATENCY_S = 2.0  # ring-buffer depth bound: latencies up to 2 s
# upper bounds of the other fields: far beyond any real device, below where the noise models
# overflow or a sample rate no longer fits a control step's bookkeeping
MAX_RATE_HZ = 10_000.0
MAX_FIELD: dict[str, float] = {
    "gps_cep_m": 1000.0,  # 400x a NEO-7's 2.5 m: a receiver without a fix
    "gps_correlation_time_s": 1e5,  # longer than any episode: a constant offset
    "gps_velocity_noise_m_s": 10.0,
    "compass_noise_rad": math.pi,
    "gyro_noise_density_rad_s_sqrt_hz": 1.0,
    "gyro_bias_rad_s": 1.0,  # 57 deg/s, beyond the MPU-6050's uncalibrated +/-20 deg/s
    "gyro_bias_random_walk_rad_s_sqrt_s": 1.0,
}


@dataclass(frozen=True)
class SensorConfig:
    """GPS, compass and gyro parameters of the navigation sensors (SI units, rad, s, Hz).

    ``perfect=True`` is the ideal sensor: the suite reports the true state and the filter
    returns it unchanged (the env's behaviour without sensors); the other fields are then unused.
    Rates above the control rate give one sample per control step (the autopilot reads the
    newest sample once per cycle). Latencies are realised in whole control steps,
    ``round(latency / control_dt)``.
    """

    perfect: bool = False
    # --- GPS (u-blox NEO-7) ---
    gps_rate_hz: float = 5.0
    """NEO-7: navigation update rate up to 10 Hz, 1 Hz default (UBX-13003830); 5 Hz: estimate of a
    configured autopilot GPS (ArduPilot sets u-blox receivers to 5 Hz)."""
    gps_cep_m: float = 2.5
    """NEO-7 horizontal position accuracy 2.5 m CEP (UBX-13003830; docs/sources.md section 2)."""
    gps_white_fraction: float = 0.2
    """Share of the per-axis error variance that is white (uncorrelated from fix to fix); the rest
    is Gauss-Markov. Estimate: GNSS position error is dominated by slowly varying
    ionosphere/multipath terms (docs/sources.md section 2), receiver noise is the smaller part."""
    gps_correlation_time_s: float = 100.0
    """Time constant of the Gauss-Markov part: "of order 100 s is typical" (docs/sources.md section 2)."""
    gps_latency_s: float = 0.2
    """Estimate: u-blox solutions are output ~0.1-0.2 s after their epoch (position + UART transfer)."""
    gps_velocity_noise_m_s: float = 0.1
    """Per-axis (north, east) white noise of the Doppler velocity behind SOG/COG: NEO-7 velocity
    accuracy 0.1 m/s (UBX-13003830, 50 % at 30 m/s)."""
    # --- compass (Honeywell HMC5883L, no tilt compensation) ---
    compass_rate_hz: float = 15.0
    """HMC5883L output rate 0.75-75 Hz, 15 Hz default (datasheet, register A)."""
    compass_noise_rad: float = math.radians(1.5)
    """White heading noise: "1 to 2 deg heading accuracy" (HMC5883L datasheet); 1.5 deg taken."""
    magnetic_inclination_rad: float = math.radians(44.0)
    """Dip angle of the Earth's field (positive down). 44 deg: the Israeli Mediterranean coast of the
    paper's experiment (World Magnetic Model, ~44-45 deg at 32 N 35 E; docs/sources.md section 2 example)."""
    compass_latency_s: float = 0.0
    """Estimate: one read per 15 Hz conversion (67 ms) is below one 0.1 s control step."""
    # --- gyro (MPU-6050 class) ---
    gyro_rate_hz: float = 100.0
    """MPU-6050 gyro output up to 8 kHz (1 kHz with the DLPF); the autopilot averages the samples
    of each control interval (estimate of the usage), so the noise below is per averaged sample."""
    gyro_noise_density_rad_s_sqrt_hz: float = math.radians(0.005)
    """MPU-6050 rate noise spectral density 0.005 deg/s/sqrt(Hz) (datasheet rev 3.4, table 6.1)."""
    gyro_bias_rad_s: float = math.radians(0.5)
    """Std of the constant per-episode bias left after the boot-time calibration. The datasheet's
    uncalibrated zero-rate output is +/-20 deg/s; 0.5 deg/s residual is an estimate (temperature drift
    after a still-start calibration)."""
    gyro_bias_random_walk_rad_s_sqrt_s: float = math.radians(0.002)
    """Bias random walk (rate random walk) density; estimate for a consumer MEMS gyro
    (Allan-variance studies of the MPU-6050 report ~1e-3 to 1e-2 deg/s/sqrt(s))."""
    gyro_latency_s: float = 0.0
    """Estimate: the DLPF delay at 188 Hz bandwidth is 1.9 ms (datasheet register 26), far below a step."""

    def __post_init__(self) -> None:
        if not isinstance(self.perfect, bool):
            raise TypeError(f"perfect must be a bool, got {type(self.perfect).__name__}")
        for f in dataclasses.fields(self):
            if f.name == "perfect":
                continue
            v = getattr(self, f.name)
            if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, float, np.integer, np.floating)):
                raise TypeError(f"SensorConfig.{f.name} = {v!r} must be a real number, not {type(v).__name__}")
            v = float(v)
            object.__setattr__(self, f.name, v)  # numpy scalars are stored as Python floats
            if not math.isfinite(v):
                raise ValueError(f"SensorConfig.{f.name} = {v!r} must be finite")
            if f.name.endswith("_rate_hz"):
                if not 0 < v <= MAX_RATE_HZ:
                    raise ValueError(f"SensorConfig.{f.name} = {v!r} Hz must be in (0, {MAX_RATE_HZ:g}]")
            elif f.name.endswith("_latency_s"):
                if not 0 <= v <= MAX_LATENCY_S:
                    raise ValueError(f"SensorConfig.{f.name} = {v!r} s must be in [0, {MAX_LATENCY_S}]")
            elif f.name == "gps_white_fraction":
                if not 0 <= v <= 1:
                    raise ValueError(f"SensorConfig.gps_white_fraction = {v!r} must be in [0, 1]")
            elif f.name == "magnetic_inclination_rad":
                if not abs(v) < math.radians(89.0):
                    raise ValueError(f"SensorConfig.magnetic_inclination_rad = {v!r} must be in "
                                     f"(-{math.radians(89.0):.4f}, {math.radians(89.0):.4f}) rad (|I| < 89 deg)")
            elif f.name == "gps_correlation_time_s":
                if not 0 < v <= MAX_FIELD[f.name]:
                    raise ValueError(f"SensorConfig.{f.name} = {v!r} must be in (0, {MAX_FIELD[f.name]:g}]")
            elif not 0 <= v <= MAX_FIELD[f.name]:
                raise ValueError(f"SensorConfig.{f.name} = {v!r} must be in [0, {MAX_FIELD[f.name]:g}]")

    @property
    def gps_sigma_m(self) -> float:
        """Per-axis std of the total GPS error, CEP / sqrt(2 ln 2)."""
        return self.gps_cep_m / CEP_PER_SIGMA


SENSOR_PRESETS: dict[str, SensorConfig] = {
    "ideal": SensorConfig(perfect=True),
    "paper": SensorConfig(),
    # RTK GNSS: ~1-2 cm horizontal (u-blox ZED-F9P datasheet: 0.01 m + 1 ppm CEP); faster and with a
    # short correlation (carrier-phase fixed solution), 10 Hz; otherwise the paper's compass and IMU.
    "rtk": SensorConfig(gps_rate_hz=10.0, gps_cep_m=0.02, gps_white_fraction=0.5, gps_correlation_time_s=10.0,
                        gps_latency_s=0.1, gps_velocity_noise_m_s=0.05),
}


def get_sensor_config(name_or_config: str | SensorConfig) -> SensorConfig:
    """The preset of that name, or the given ``SensorConfig`` itself."""
    if isinstance(name_or_config, SensorConfig):
        return name_or_config
    if isinstance(name_or_config, str):
        if name_or_config in SENSOR_PRESETS:
            return SENSOR_PRESETS[name_or_config]
        raise ValueError(f"sensors = {name_or_config!r} is not a preset; valid: {sorted(SENSOR_PRESETS)} "
                         f"or a SensorConfig")
    raise TypeError(f"sensors must be a preset name {sorted(SENSOR_PRESETS)} or a SensorConfig, "
                    f"got {type(name_or_config).__name__}")
