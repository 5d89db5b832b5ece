"""The fused fast paths (``asv_gym/envs/fused.py``) give the general paths' bits."""

from __future__ import annotations

import copy
import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest
from fused_helpers import same_bits as _same
from gymnasium.vector import AutoresetMode

from asv_gym.envs import ASVTrackingEnv, ASVTrackingVectorEnv

CONFIGS = [{}, {"wave_model": "filter"}, {"action_mode": "rudder_thrust"}, {"observation_memory": "integral"},
           {"current_m_s": (0.1, 0.3), "wind_m_s": "sea", "actuator_faults": {"thrust_loss": (0.0, 0.5)}},
           {"max_distance_m": 5.0, "sea_state": 5}]


def _general_step(env: ASVTrackingEnv, action: np.ndarray) -> tuple:
    """The single env's step without the fused call (``core.set_action_row``, ``core.advance``)."""
    env._fused = False
    try:
        return env.step(action)
    finally:
        env._fused = True


@pytest.mark.parametrize("kw", CONFIGS)
def test_single_env_fused_step_is_the_general_step(kw):
    fast, slow = ASVTrackingEnv(episode_s=10.0, **kw), ASVTrackingEnv(episode_s=10.0, **kw)
    assert fast.core.c_step is not None  # the C entry point is in use
    _same(fast.reset(seed=3), slow.reset(seed=3))
    rng = np.random.default_rng(0)
    for _ in range(250):
        a = rng.uniform(-1.5, 1.5, fast.action_space.shape).astype(np.float32)
        out = fast.step(a)
        _same(out, _general_step(slow, a))
        if out[2] or out[3]:
            _same(fast.reset(), slow.reset())


def test_single_env_fused_step_after_pickle_and_deepcopy():
    env = ASVTrackingEnv()
    env.reset(seed=1)
    a = np.full(1, 0.3, np.float32)
    for _ in range(5):
        env.step(a)
    for other in (pickle.loads(pickle.dumps(env)), copy.deepcopy(env)):
        assert other.core.c_step is not None and other.core.c_table != env.core.c_table
        ref = copy.deepcopy(env)
        for _ in range(20):
            _same(other.step(a), _general_step(ref, a))


def test_single_env_non_finite_action_raises_and_changes_nothing():
    env = ASVTrackingEnv()
    env.reset(seed=2)
    before = env.core.sim.buf.copy()
    with pytest.raises(ValueError, match="NaN or inf"):
        env.step(np.array([np.nan], np.float32))
    assert env.core.sim.buf.tobytes() == before.tobytes()


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
@pytest.mark.parametrize("kw", CONFIGS[:3] + CONFIGS[-1:])
def test_vector_env_fused_step_is_the_general_step(kw, mode):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        fast = gym.make_vec("asv_gym:ASVTracking-v1", num_envs=3, vectorization_mode="vector_entry_point",
                            episode_s=5.0, autoreset_mode=mode, **kw)
        slow = ASVTrackingVectorEnv(3, episode_s=5.0, autoreset_mode=mode, **kw)
    slow._fused = False  # core.advance, then the arrays
    _same(fast.reset(seed=4), slow.reset(seed=4))
    rng = np.random.default_rng(1)
    for _ in range(120):
        a = rng.uniform(-1.5, 1.5, fast.action_space.shape)
        out = fast.step(a.astype(np.float32))
        ref = slow.step(a.astype(np.float32))
        _same(out, ref)
        # the generated info is what _masked(batch_info() + sea) gives
        if "final_info" not in out[4]:
            info = slow.core.batch_info()
            info["sea"] = slow._sea_info()
            _same(out[4], slow._masked(info))
