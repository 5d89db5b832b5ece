"""Policy API of the baselines: make(), SB3 predict signature, batch == single, bounds,
state handling, and use through gymnasium wrappers and SB3's evaluate_policy."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import asv_gym
import baselines
from baselines import BASELINE_NAMES, LOSPIDController, LyapunovController, MPCController, make

# batch vs single: the closed-form laws agree to rounding; mpc's batch is one OSQP problem whose
# ADMM stops on the whole batch's residual, so rows agree to its tolerance (eps 1e-6), the far end of the plan least
ATOL_ACTION = {"mpc": 1e-4}
ATOL_STATE = {"mpc": 5e-3}  # its plan far ahead (rad): flat cost directions, ~1e-3 apart measured


def _observations(action_mode: str = "rudder", n: int = 16, steps: int = 60) -> np.ndarray:
    """Observations from a wavy run with random initial states (sea 4, mixed trajectories)."""
    env = asv_gym.ASVTrackingVectorEnv(num_envs=n, sea_state=4, trajectory=list(asv_gym.TRAJECTORY_NAMES),
                                       action_mode=action_mode, autoreset_mode=AutoresetMode.SAME_STEP)
    obs, _ = env.reset(seed=123)
    rng = np.random.default_rng(0)
    out = [obs]
    for _ in range(steps):
        obs, *_ = env.step(rng.uniform(-1, 1, size=env.action_space.shape))
        out.append(obs)
    return np.concatenate(out[::6])


def test_names_and_make():
    assert set(BASELINE_NAMES) == {"lyapunov", "los_pid", "mpc"}
    env = asv_gym.ASVTrackingVectorEnv(num_envs=2)
    assert isinstance(make("lyapunov", env), LyapunovController)
    assert isinstance(make("los_pid", env), LOSPIDController)
    assert isinstance(make("mpc", env), MPCController)
    with pytest.raises(ValueError, match="lyapunov.*los_pid.*mpc"):
        make("pid", env)
    with pytest.raises(TypeError):
        make("lyapunov", object())


@pytest.mark.parametrize("name", BASELINE_NAMES)
@pytest.mark.parametrize("mode", ["rudder", "rudder_thrust"])
def test_batch_equals_single_and_bounds(name, mode):
    env = asv_gym.ASVTrackingVectorEnv(num_envs=1, action_mode=mode)
    pol = make(name, env)
    obs = _observations(mode)
    n = len(obs)
    state = pol.initial_state(n)
    if state is not None:  # a non-trivial integrator state
        state = np.random.default_rng(1).normal(size=state.shape)
    act, new_state = pol.predict(obs, state)
    assert act.shape == (n, env.single_action_space.shape[0]) and act.dtype == np.float32
    assert np.all(np.abs(act) <= 1.0) and np.isfinite(act).all()
    for i in range(n):
        a_i, s_i = pol.predict(obs[i], None if state is None else state[i])
        assert a_i.shape == env.single_action_space.shape and a_i.dtype == np.float32
        np.testing.assert_allclose(a_i, act[i], rtol=0, atol=ATOL_ACTION.get(name, 1e-6))
        if state is not None:
            np.testing.assert_allclose(s_i, new_state[i], rtol=0, atol=ATOL_STATE.get(name, 1e-12))
    # same call twice -> same answer: no hidden state in the object
    act2, _ = pol.predict(obs, state)
    np.testing.assert_array_equal(act, act2)


@pytest.mark.parametrize("name", BASELINE_NAMES)
def test_extreme_observations_stay_in_bounds(name):
    env = asv_gym.ASVTrackingVectorEnv(num_envs=1, action_mode="rudder_thrust")
    pol = make(name, env)
    space = env.single_observation_space
    space.seed(0)
    obs = np.stack([space.sample() for _ in range(500)] + [space.low, space.high])
    act, _ = pol.predict(obs)
    assert np.isfinite(act).all() and np.all(np.abs(act) <= 1.0)
    # saturated demands reach the limits: steering uses its full range
    assert act[:, 0].min() == -1.0 and act[:, 0].max() == 1.0


def test_los_pid_state_resets_on_episode_start():
    env = asv_gym.ASVTrackingVectorEnv(num_envs=1)
    pol = LOSPIDController(env)
    obs = _observations()[:4]
    state = np.full((4, pol.state_size), 3.0)
    start = np.array([True, False, True, False])
    act, new = pol.predict(obs, state, start)
    fresh, fresh_state = pol.predict(obs, None)
    np.testing.assert_array_equal(act[start], fresh[start])
    np.testing.assert_array_equal(new[start], fresh_state[start])
    assert not np.allclose(act[~start], fresh[~start])
    with pytest.raises(ValueError, match="state"):
        pol.predict(obs, np.zeros((3, pol.state_size)))


@pytest.mark.parametrize("name", BASELINE_NAMES)
def test_through_gym_make_wrappers(name):
    env = gym.make("ASVTracking-v1", sea_state=3, trajectory="circle", episode_s=20.0)
    assert env.unwrapped is not env  # wrapped
    pol = make(name, env)
    obs, _ = env.reset(seed=5)
    state, start = None, True
    for _ in range(200):
        act, state = pol.predict(obs, state, np.array([start]))
        start = False
        assert env.action_space.contains(act)
        obs, _, term, trunc, info = env.step(act)
        assert not term
        if trunc:
            break
    assert trunc and abs(info["cross_track_error"]) < 5.0
    venv = gym.make_vec("ASVTracking-v1", num_envs=3, vectorization_mode="vector_entry_point")
    vpol = make(name, venv)
    vobs, _ = venv.reset(seed=0)
    vact, _ = vpol.predict(vobs)
    assert venv.action_space.contains(vact)


def test_sb3_evaluate_policy():
    from stable_baselines3.common.evaluation import evaluate_policy
    from stable_baselines3.common.monitor import Monitor

    env = Monitor(gym.make("ASVTracking-v1", sea_state=2, episode_s=10.0))
    for name in BASELINE_NAMES:
        mean, std = evaluate_policy(make(name, env), env, n_eval_episodes=2, deterministic=True)
        assert np.isfinite(mean) and mean > 0.0  # reward is positive near the reference


def test_module_exports():
    assert callable(baselines.rollout)
    assert baselines.LyapunovGains().k[2] > 0
