"""ASVTracking-v2 as an env: its rollouts are finite and reproducible, the vector env's sub-env i is
the single env seeded s + i (the radiation memory and the mean position are per-vehicle states reset
with the hull), and it differs from v1 where the physics does."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import asv_gym  # noqa: F401  (registers the ids)
from asv_gym import ASVTrackingEnv, ASVTrackingVectorEnv
from asv_gym.physics.params import params_for_env_version

KW = {"sea_state": 4, "trajectory": "line", "episode_s": 20.0}


def _rollout(env, steps: int, seed: int) -> np.ndarray:
    obs, _ = env.reset(seed=seed)
    out = [obs]
    a = np.array([0.3], np.float32)
    for _ in range(steps):
        obs, *_ = env.step(a)
        out.append(obs)
    return np.array(out)


def test_v3_rollout_is_finite_reproducible_and_not_v2s():
    """v3 differs from v2 in a sea (the waterline-mean water velocity, the rebuilt excitation), not in calm
    water with a current."""
    v3 = _rollout(gym.make("ASVTracking-v3", **KW), 150, 3)
    assert np.all(np.isfinite(v3))
    np.testing.assert_array_equal(v3, _rollout(gym.make("ASVTracking-v3", **KW), 150, 3))
    v2 = _rollout(gym.make("ASVTracking-v2", **KW), 150, 3)
    np.testing.assert_array_equal(v2[0, :3], v3[0, :3])  # the same start, but riding another water velocity
    assert not np.array_equal(v2[0], v3[0]) and not np.array_equal(v2[-1], v3[-1])
    calm = {**KW, "sea_state": 0, "current_m_s": 0.3}
    np.testing.assert_array_equal(_rollout(gym.make("ASVTracking-v3", **calm), 100, 3),
                                  _rollout(gym.make("ASVTracking-v2", **calm), 100, 3))


def test_v2_rollout_is_finite_reproducible_and_not_v1s():
    v2 = _rollout(gym.make("ASVTracking-v2", **KW), 150, 3)
    assert np.all(np.isfinite(v2))
    np.testing.assert_array_equal(v2, _rollout(gym.make("ASVTracking-v2", **KW), 150, 3))
    v1 = _rollout(gym.make("ASVTracking-v1", **KW), 150, 3)
    np.testing.assert_array_equal(v1[0], v2[0])  # the same start: reset does not see the hull model
    assert not np.array_equal(v1[-1], v2[-1])


@pytest.mark.parametrize("version", [2, 3])
def test_vector_sub_env_i_is_the_single_env_seeded_s_plus_i_across_an_autoreset(version):
    p = params_for_env_version(version)
    kw = {**KW, "episode_s": 5.0}
    venv = ASVTrackingVectorEnv(3, params=p, **kw)
    singles = [ASVTrackingEnv(params=p, **kw) for _ in range(3)]
    vobs, _ = venv.reset(seed=10)
    for i, env in enumerate(singles):
        obs, _ = env.reset(seed=10 + i)
        np.testing.assert_array_equal(obs, vobs[i])
    a = np.array([0.3], np.float32)
    done = [False] * 3
    for _ in range(70):  # 50 steps per episode: one autoreset
        vobs, _, vterm, vtrunc, _ = venv.step(np.tile(a, (3, 1)))
        for i, env in enumerate(singles):
            if done[i]:
                obs, _ = env.reset()
                done[i] = False
            else:
                obs, _, term, trunc, _ = env.step(a)
                done[i] = term or trunc
            np.testing.assert_array_equal(obs, vobs[i])
