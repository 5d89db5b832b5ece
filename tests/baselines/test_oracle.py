"""The sampling planners ``oracle`` and ``mppi`` (baselines/oracle.py): deterministic for a seed,
converging from a start offset at least as fast as LOS-PID, running with sensors and with thrust
control, and refusing bad settings by name."""

from __future__ import annotations

import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import baselines
from asv_gym import ASVTrackingVectorEnv
from baselines import MPPIPlanner, OracleConfig, OraclePlanner

OFFSET = {"initial_state": {"cross_track_m": 5.0, "along_track_m": 0.0, "heading_error_rad": 0.0}}
TINY = {"samples": 16, "horizon": 20}  # the smallest planner that still sees past the inverse response


def _env(n: int = 1, **kw) -> ASVTrackingVectorEnv:
    kw = {"sea_state": 0, "episode_s": 8.0, **kw}
    return ASVTrackingVectorEnv(n, autoreset_mode=AutoresetMode.DISABLED, **kw)


def _episode(env, policy, seed: int = 0, options=None, steps: int | None = None):
    obs, info = env.reset(seed=seed, options=options)
    errors, actions, state = [info["tracking_error"].copy()], [], None
    start = np.ones(env.num_envs, dtype=bool)
    for _ in range(steps or env.config.episode_steps):
        act, state = policy.predict(obs, state, start)
        start[:] = False
        actions.append(np.asarray(act, dtype=np.float64).copy())
        obs, _, term, trunc, info = env.step(act)
        errors.append(info["tracking_error"].copy())
        assert not term.any()
    return np.array(errors), np.array(actions)


def test_registered_and_the_plan_is_deterministic_for_a_seed():
    assert baselines.PLANNER_NAMES == ("oracle", "mppi")
    plans = []
    for seed in (3, 3, 4):
        env = _env(2, sea_state=3)
        pol = baselines.make("oracle", env, samples=8, horizon=5, seed=seed)
        assert isinstance(pol, OraclePlanner) and pol.clairvoyant
        plans.append(_episode(env, pol, seed=7, steps=10)[1])
    np.testing.assert_array_equal(plans[0], plans[1])
    assert not np.array_equal(plans[0], plans[2])
    assert isinstance(baselines.make("mppi", _env()), MPPIPlanner)
    with pytest.raises(ValueError, match="oracle, mppi"):
        baselines.make("oracles", _env())


def test_oracle_closes_a_start_offset_at_least_as_fast_as_los_pid():
    """Calm water, 5 m off the line, 8 s. Measured: mean tracking error 3.55 m (oracle, K 16, H 20)
    against 3.79 m (LOS-PID); at 8 s 0.56 m against 1.08 m."""
    e_pid = _episode(_env(), baselines.make("los_pid", _env()), options=OFFSET)[0][:, 0]
    env = _env()
    e_orc = _episode(env, baselines.make("oracle", env, **TINY), options=OFFSET)[0][:, 0]
    assert e_orc.mean() < e_pid.mean() - 0.1, (e_orc.mean(), e_pid.mean())
    assert e_orc[-1] < 0.8 * e_pid[-1], (e_orc[-1], e_pid[-1])
    # the terminal cost is what makes a 2 s horizon work: without it the planner turns away from
    # the line, fooled by the stern thruster's side force (measured: 10.3 m after 8 s)
    env = _env()
    e_myopic = _episode(env, baselines.make("oracle", env, **TINY, terminal_s=0.0), options=OFFSET)[0][:, 0]
    assert e_myopic[-1] > 5.0


def test_mppi_runs_with_sensors_and_plans_in_another_sea():
    env = _env(2, sea_state=3, sensors="paper", current_m_s=0.2, wind_m_s="sea", episode_s=3.0)
    pol = baselines.make("mppi", env, samples=8, horizon=10)
    errors, actions = _episode(env, pol, seed=5)
    assert np.isfinite(actions).all() and np.abs(actions).max() <= 1.0
    assert errors[-1].max() < 10.0
    planner, core, k = pol._planner, env.core, pol.cfg.samples
    for i in range(2):  # same sea state and direction, another realisation; from the estimate
        mine, real = planner.seas[i * k], core.seas[i]
        assert mine.name == real.name and mine.direction_rad == real.direction_rad
        assert not np.array_equal(mine.phases_rad, real.phases_rad)
    est = core.estimate["position"]
    assert not np.array_equal(est, core.sim.state[:, :2])
    # the oracle's planner holds the true sea
    env2 = _env(1, sea_state=3, sensors="paper", episode_s=1.0)
    orc = baselines.make("oracle", env2, samples=4, horizon=3)
    _episode(env2, orc)
    assert orc._planner.seas[3] is env2.core.seas[0]


def test_rudder_thrust_speeds_up_when_behind():
    """Clock timing (rudder_thrust's default): a hull 4 m behind its reference point must use the
    thrust channel above the cruise setting to catch up."""
    env = _env(1, action_mode="rudder_thrust", episode_s=4.0)
    pol = baselines.make("oracle", env, samples=16, horizon=20)
    behind = {"initial_state": {"along_track_m": -4.0, "cross_track_m": 0.0, "heading_error_rad": 0.0}}
    errors, actions = _episode(env, pol, options=behind)
    assert actions.shape == (40, 1, 2)
    cruise = 2.0 * env.config.cruise_thrust - 1.0
    assert actions[:10, 0, 1].mean() > cruise + 0.3
    assert errors[-1, 0] < errors[0, 0] - 1.0


@pytest.mark.parametrize("field, value, message", [
    ("samples", 1, r"OracleConfig.samples = 1 must be in \[2, 4096\]"),
    ("samples", 5000, r"OracleConfig.samples = 5000 must be in \[2, 4096\]"),
    ("samples", 8.0, r"OracleConfig.samples = 8.0 must be an integer in \[2, 4096\]"),
    ("horizon", 0, r"OracleConfig.horizon = 0 must be in \[1, 400\]"),
    ("horizon", True, r"OracleConfig.horizon = True must be an integer in \[1, 400\]"),
    ("temperature", 0.0, r"OracleConfig.temperature = 0.0 must be in \(0.0, 10.0\]"),
    ("smoothing", 1.0, r"OracleConfig.smoothing = 1.0 must be in \[0.0, 0.999\]"),
])
def test_bad_settings_raise_naming_value_and_range(field, value, message):
    with pytest.raises(ValueError, match=message):
        OracleConfig(**{field: value})
    with pytest.raises(ValueError, match=message):
        baselines.make("oracle", _env(), **{field: value})
    with pytest.raises(TypeError, match="unknown OracleConfig field"):
        baselines.make("oracle", _env(), sample=8)


def test_predict_refuses_observations_of_another_env():
    env = _env(2)
    pol = baselines.make("oracle", env, samples=4, horizon=2)
    obs, _ = env.reset(seed=0)
    with pytest.raises(ValueError, match=r"2 vehicle\(s\)"):
        pol.predict(obs[:1])
    act, state = pol.predict(obs)
    assert act.shape == (2, 1) and act.dtype == np.float32 and state is None


@pytest.mark.parametrize("name", ["oracle", "mppi"])
def test_the_oracle_planner_predicts_the_env_exactly_and_mppi_does_not(name):
    """With sensors, current, wind and faults on: the oracle's (sensorless) planner vehicles,
    loaded from the env, follow the env's true trajectory bit for bit under the same actions;
    mppi's do not (another sea, the estimate as start)."""
    env = _env(2, sea_state=4, sensors="paper", current_m_s=0.3, wind_m_s="sea", episode_s=5.0,
               actuator_faults={"steering_offset_rad": 0.05, "thrust_loss": 0.2})
    pol = baselines.make(name, env, samples=3, horizon=2)
    _episode(env, pol, seed=2, steps=10)
    planner = pol._planner_core()
    pol._load(planner)
    rng = np.random.default_rng(0)
    same = []
    for _ in range(20):
        a = rng.uniform(-1, 1, (2, 1))
        _, _, _, _, info = env.step(a)
        planner.set_actions(np.repeat(a, 3, axis=0))
        planner.advance()
        mine = planner.batch_info()
        same.append(all(np.array_equal(mine[key][3 * i + j], info[key][i]) for key in ("position", "tracking_error")
                        for i in range(2) for j in range(3)))
    assert all(same) if name == "oracle" else not any(same)


def test_mppi_keeps_the_real_hulls_radiation_memory_on_v2():
    """The planner's redrawn sea resets its vehicles; the v2 hull's own memory (radiation states, the
    seakeeping frame) must still be the real vehicle's, not zeros."""
    import warnings

    import gymnasium as gym
    import numpy as np

    import baselines

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        env = gym.make_vec("ASVTracking-v2", num_envs=1, vectorization_mode="vector_entry_point", sea_state=3)
    pol = baselines.make("mppi", env, samples=4, horizon=3)
    obs, _ = env.reset(seed=0)
    for _ in range(10):
        action, _ = pol.predict(obs)
        obs, *_ = env.step(action)
    real = env.unwrapped.core.sim
    assert np.abs(real.radiation_memory[0]).max() > 0.0
    planner = pol._planner_core()
    pol._load(planner)  # what plan() does first: the real vehicle into the planner's, on a redrawn sea
    for j in range(4):
        np.testing.assert_array_equal(planner.sim.radiation_memory[j], real.radiation_memory[0])
        np.testing.assert_array_equal(planner.sim.mean_position[j], real.mean_position[0])
