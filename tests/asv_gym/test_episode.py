"""``EpisodeSampler.draw``: the reset's draws, in their documented order, apart from the env."""

from __future__ import annotations

import numpy as np
import pytest

from asv_gym import ASVTrackingEnv
from asv_gym.envs.config import make_config
from asv_gym.envs.core import TrackingCore

FAULTS = {"steering_offset_rad": (-0.1, 0.1), "deadband_rad": 0.02, "thrust_loss": (0.0, 0.3)}


def _draw(seed: int, **kwargs):
    core = TrackingCore(1, make_config(sea_state=[2, 4], trajectory=["line", "random"], **kwargs))
    rng = np.random.default_rng(seed)
    return core.episodes.draw(rng), rng


@pytest.mark.parametrize("seed", [0, 5])
def test_current_wind_and_faults_are_drawn_last_and_always(seed):
    plain, rng0 = _draw(seed)
    full, rng1 = _draw(seed, current_m_s=(0.1, 0.5), wind_m_s=(2.0, 8.0), actuator_faults=FAULTS)
    # the same numbers taken: the generators end in the same state
    assert rng0.bit_generator.state == rng1.bit_generator.state
    # and every earlier draw is the same
    assert (plain.sea.info(), plain.trajectory, plain.arc_m) == (full.sea.info(), full.trajectory, full.arc_m)
    np.testing.assert_array_equal(plain.state, full.state)
    np.testing.assert_array_equal(plain.table, full.table)
    assert plain.environment["current_m_s"] == 0.0 and plain.faults == dict.fromkeys(FAULTS, 0.0)
    assert 0.1 <= full.environment["current_m_s"] <= 0.5 and 2.0 <= full.environment["wind_m_s"] <= 8.0
    assert full.faults["deadband_rad"] == 0.02 and -0.1 <= full.faults["steering_offset_rad"] <= 0.1
    # directions left None are drawn (the same uniforms in both)
    assert plain.environment["current_direction_rad"] == full.environment["current_direction_rad"]


def test_the_env_starts_the_drawn_episode():
    env = ASVTrackingEnv(sea_state=[2, 4], trajectory=["line", "random"], current_m_s=0.3)
    _, info = env.reset(seed=3)
    ep, _ = _draw(3, current_m_s=0.3)
    assert info["trajectory"] == ep.trajectory and info["sea"]["hs_m"] == ep.sea.hs_m
    assert info["sea"]["current_m_s"] == ep.environment["current_m_s"] == 0.3
    # the pose is the drawn one (the simulator settles heave, attitude and the velocity in the water)
    np.testing.assert_array_equal(env.core.sim.state[0, [0, 1, 5]], ep.state[[0, 1, 5]])
    np.testing.assert_array_equal(env.core.ref[0], ep.table)


def test_a_bad_option_changes_nothing():
    env = ASVTrackingEnv()
    env.reset(seed=0)
    before = env.core.sim.buf.copy()
    with pytest.raises(ValueError, match=r"unknown reset option\(s\) \['bogus'\]"):
        env.reset(options={"bogus": 1})
    with pytest.raises(ValueError, match="initial_state"):
        env.reset(options={"initial_state": {"cross_track_m": 99.0}})
    np.testing.assert_array_equal(env.core.sim.buf, before)
