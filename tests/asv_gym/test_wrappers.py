"""The env under gymnasium's standard wrappers, single and vector."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from asv_env_helpers import DR_KWARGS, random_actions
from gymnasium.vector import AutoresetMode, SyncVectorEnv
from gymnasium.wrappers import ClipAction, NormalizeObservation, RecordEpisodeStatistics
from gymnasium.wrappers import vector as vwrappers

from asv_gym import ASVTrackingEnv, ASVTrackingVectorEnv

KW = {"episode_s": 2.0, "sea_state": [2, 3], "trajectory": ["line", "circle", "random"]}


def test_normalize_observation_uses_the_running_statistics_of_the_raw_observations():
    env = NormalizeObservation(gym.make("asv_gym:ASVTracking-v1", **KW))
    raw = gym.make("asv_gym:ASVTracking-v1", **KW)
    seen = []
    for seed in (0, 1, 2):
        obs, _ = env.reset(seed=seed)
        r_obs, _ = raw.reset(seed=seed)
        seen.append(r_obs)
        for a in random_actions(20, (1,), seed=seed):
            obs, _, te, tr, _ = env.step(a)
            r_obs, *_ = raw.step(a)
            seen.append(r_obs)
            rms = env.get_wrapper_attr("obs_rms")
            expected = (r_obs - rms.mean) / np.sqrt(rms.var + env.get_wrapper_attr("epsilon"))
            assert obs.dtype == np.float32 and np.isfinite(obs).all()
            assert obs == pytest.approx(expected.astype(np.float32), rel=1e-5, abs=1e-5)
    rms = env.get_wrapper_attr("obs_rms")
    assert rms.mean == pytest.approx(np.mean(seen, axis=0), rel=1e-3, abs=1e-4)


def test_record_episode_statistics_reports_length_and_return():
    env = RecordEpisodeStatistics(gym.make("asv_gym:ASVTracking-v1", **KW))
    for seed in (0, 1):
        env.reset(seed=seed)
        total, steps = 0.0, 0
        while True:
            _, r, te, tr, info = env.step(env.action_space.sample())
            total += r
            steps += 1
            if te or tr:
                break
        assert info["episode"]["l"] == steps and info["episode"]["r"] == pytest.approx(total, abs=1e-5)
        assert steps == 20 or te


def test_clip_action_clips_to_the_env_bounds():
    env = ClipAction(gym.make("asv_gym:ASVTracking-v1", action_mode="rudder_thrust"))
    raw = gym.make("asv_gym:ASVTracking-v1", action_mode="rudder_thrust")
    assert np.isinf(env.action_space.high).all()  # the wrapper widens the space and clips
    env.reset(seed=3)
    raw.reset(seed=3)
    for _ in range(10):
        o1, r1, *_ = env.step(np.array([4.0, -6.0], np.float32))
        o2, r2, *_ = raw.step(np.array([1.0, -1.0], np.float32))
        assert np.array_equal(o1, o2) and r1 == r2


def test_wrapped_single_envs_inside_sync_vector_env():
    venv = SyncVectorEnv([lambda: RecordEpisodeStatistics(NormalizeObservation(ASVTrackingEnv(**KW)))
                          for _ in range(3)])
    venv.reset(seed=0)
    ends = 0
    for a in random_actions(45, (3, 1), seed=1):
        obs, r, te, tr, info = venv.step(a)
        assert np.isfinite(obs).all() and np.isfinite(r).all()
        if "episode" in info:
            done = te | tr
            assert np.array_equal(info["_episode"], done)
            assert (info["episode"]["l"][done] <= 20).all()
            ends += int(done.sum())
    assert ends >= 3


def test_native_vector_env_under_vector_record_episode_statistics():
    venv = vwrappers.RecordEpisodeStatistics(ASVTrackingVectorEnv(4, **DR_KWARGS))
    venv.reset(seed=0)
    returns, lengths, ended = np.zeros(4), np.zeros(4, int), 0
    just_reset = np.zeros(4, bool)
    for a in random_actions(60, (4, 2), seed=2):
        obs, r, te, tr, info = venv.step(a)
        returns[~just_reset] += r[~just_reset]
        lengths[~just_reset] += 1
        done = te | tr
        if done.any():
            assert np.array_equal(info["_episode"], done)
            assert np.array_equal(info["episode"]["l"][done], lengths[done])
            assert info["episode"]["r"][done] == pytest.approx(returns[done], abs=1e-4)
            ended += int(done.sum())
        returns[done] = 0.0
        lengths[done] = 0
        just_reset = done
    assert ended >= 8


def test_native_vector_env_under_vector_normalize_observation():
    venv = vwrappers.NormalizeObservation(ASVTrackingVectorEnv(8, **DR_KWARGS))
    raw = ASVTrackingVectorEnv(8, **DR_KWARGS)
    obs, _ = venv.reset(seed=4)
    seen = [raw.reset(seed=4)[0]]
    for a in random_actions(50, (8, 2), seed=3):
        obs, *_ = venv.step(a)
        seen.append(raw.step(a)[0])
        assert obs.shape == (8, 25) and np.isfinite(obs).all()
    rms = venv.obs_rms
    assert rms.mean == pytest.approx(np.concatenate(seen).mean(axis=0), rel=1e-3, abs=1e-4)
    expected = (seen[-1] - rms.mean) / np.sqrt(rms.var + venv.epsilon)
    assert obs == pytest.approx(expected, rel=1e-4, abs=1e-4)


def test_vector_observation_wrappers_refuse_a_same_step_env():
    # the env declares its autoreset mode, so gymnasium can refuse what it cannot wrap
    with pytest.raises(ValueError, match="NEXT_STEP or DISABLED"):
        vwrappers.NormalizeObservation(ASVTrackingVectorEnv(2, autoreset_mode=AutoresetMode.SAME_STEP))
