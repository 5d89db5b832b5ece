"""Sensor mode and named conditions in the env: the observation comes
from the navigation filter's estimate, info keeps the truth and adds the measurements."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import asv_gym
from asv_gym import ASVTrackingEnv, ASVTrackingVectorEnv
from asv_gym.physics.sea.wind import wind_of_the_sea


def _run(env, n=60, a=0.1):
    out = []
    for _ in range(n):
        obs, _, _, _, info = env.step(np.array([a], np.float32))
        out.append((obs, info))
    return out


def test_ideal_sensors_are_the_default_exactly():
    a, b = ASVTrackingEnv(sea_state=3), ASVTrackingEnv(sea_state=3, sensors="ideal", conditions="ideal")
    a.reset(seed=4)
    b.reset(seed=4)
    for (oa, ia), (ob, ib) in zip(_run(a), _run(b), strict=True):
        assert np.array_equal(oa, ob) and "gps_position" not in ia and "gps_position" not in ib


def test_paper_platform_observes_the_estimate_and_reports_the_truth():
    env = gym.make("ASVTracking-v1", conditions="paper_platform", sea_state=3)
    _, info = env.reset(seed=1)
    assert 0.1 <= info["sea"]["current_m_s"] <= 0.3
    assert info["sea"]["wind_m_s"] == pytest.approx(wind_of_the_sea(info["sea"]["hs_m"]))
    # the wind blows the way the waves travel (from the opposite direction)
    wave_to, wind_from = info["sea"]["direction_rad"], info["sea"]["wind_direction_rad"]
    assert math.cos(wave_to - wind_from) == pytest.approx(-1.0)
    est_err, gps_err, obs_vs_truth = [], [], []
    for obs, info in _run(env, 600, 0.0):
        d = asv_gym.decode_observation(obs)
        obs_vs_truth.append(abs(float(d["cross_track_error"]) - info["cross_track_error"]))
        est_err.append(np.hypot(*(info["estimated_position"] - info["position"][:2])))
        gps_err.append(np.hypot(*(info["gps_position"] - info["position"][:2])))
    assert max(obs_vs_truth) > 0.1  # the observation is not the truth
    assert np.all(np.isfinite(est_err))
    assert np.sqrt(np.mean(np.square(est_err))) < np.sqrt(np.mean(np.square(gps_err)))


def test_sensor_mode_vector_equals_single():
    kw = dict(sea_state=3, sensors="paper", current_m_s=0.2)
    singles = []
    for i in range(2):
        env = ASVTrackingEnv(**kw)
        env.reset(seed=70 + i)
        singles.append([o for o, _ in _run(env, 40)])
    venv = ASVTrackingVectorEnv(2, **kw)
    venv.reset(seed=70)
    vec = [venv.step(np.full((2, 1), 0.1, np.float32))[0] for _ in range(40)]
    for i in range(2):
        assert np.array_equal(np.array(singles[i]), np.array(vec)[:, i])


def test_wind_of_a_fully_developed_sea():
    """Hs = 0.21 U19.5^2 / g, brought to 0.5 m with the 1/7 power law: Hs = 1 m -> U19.5 = 6.83 m/s,
    4.05 m/s at the windage (x (0.5 / 19.5)^(1/7) = 0.593)."""
    assert wind_of_the_sea(1.0) == pytest.approx(math.sqrt(9.81 / 0.21) * (0.5 / 19.5) ** (1 / 7))
    assert wind_of_the_sea(1.0) == pytest.approx(4.05, abs=0.01)
    assert wind_of_the_sea(0.0) == 0.0


@pytest.mark.parametrize(("kwargs", "pattern"), [
    ({"conditions": "stormy"}, r"unknown conditions 'stormy'; valid: 'ideal', 'paper_platform'"),
    ({"sensors": "gps"}, r"sensors = 'gps' is not a preset"),
    ({"wind_m_s": "storm"}, r"wind_m_s = 'storm'"),
])
def test_bad_conditions_and_sensors(kwargs, pattern):
    with pytest.raises(ValueError, match=pattern):
        ASVTrackingEnv(**kwargs)


def test_a_million_steps_in_code_6_with_every_disturbance_on_stay_finite():
    """10^6 vehicle-steps (1000 x 1000) of random steering in sea state 6 with the paper's sensors,
    current, wind and actuator faults: the observation, the estimate and the state stay finite."""
    n = 1000
    venv = ASVTrackingVectorEnv(n, sea_state=6, conditions="paper_platform", wind_m_s=(5.0, 15.0),
                                actuator_faults={"steering_offset_rad": (-0.05, 0.05), "deadband_rad": 0.01,
                                                 "thrust_loss": (0.0, 0.3)})
    venv.reset(seed=0)
    rng = np.random.default_rng(0)
    for k in range(1000):
        a = rng.uniform(-1, 1, (n, 1)).astype(np.float32) if k % 10 == 0 else a  # noqa: F821
        obs, _, _, _, info = venv.step(a)
        assert np.isfinite(obs).all()
    assert np.isfinite(info["estimated_position"]).all() and np.isfinite(venv.core.sim.state).all()
