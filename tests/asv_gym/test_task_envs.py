"""Every task is an env id carrying the env's version (``gym.make("asv_gym/Realistic-v1")``),
and it builds the same env as ``python -m eval --tasks`` does for a baseline."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import asv_gym  # noqa: F401  (registers the ids)
from asv_gym.tasks import TASK_NAMES, get_task, task_env_id, task_make_kwargs


def test_every_task_has_a_versioned_id():
    assert [task_env_id(n) for n in TASK_NAMES] == [
        "asv_gym/Paper-v1", "asv_gym/Line-v1", "asv_gym/Curves-v1", "asv_gym/Realistic-v1",
        "asv_gym/PaperPlatform-v1", "asv_gym/Hover-v1"]
    assert all(task_env_id(n) in gym.registry for n in TASK_NAMES)
    assert asv_gym.ENV_ID.endswith(f"-v{asv_gym.tasks.ENV_VERSION}")
    assert [task_env_id(n, 2) for n in TASK_NAMES] == [
        "asv_gym/Paper-v2", "asv_gym/Line-v2", "asv_gym/Curves-v2", "asv_gym/Realistic-v2",
        "asv_gym/PaperPlatform-v2", "asv_gym/Hover-v2"]
    assert all(task_env_id(n, 2) in gym.registry for n in TASK_NAMES)
    assert task_env_id("hover", 3) == "asv_gym/Hover-v3" and all(task_env_id(n, 3) in gym.registry for n in TASK_NAMES)
    with pytest.raises(ValueError, match="unknown env version"):
        task_env_id("line", 4)


@pytest.mark.parametrize("version", [1, 2, 3])
def test_a_task_id_carries_its_versions_hull_model(version):
    """``asv_gym/<Task>-v<N>`` (scalar and vector) builds the env with version N's KayakParams; a
    caller's own ``params`` of that version win."""
    from asv_gym.physics.params import params_for_env_version

    env = gym.make(task_env_id("line", version))
    assert env.unwrapped.config.params == params_for_env_version(version)
    venv = gym.make_vec(task_env_id("hover", version), num_envs=2)
    assert venv.unwrapped.config.params == params_for_env_version(version)
    own = params_for_env_version(version, max_thrust_n=120.0)
    assert gym.make(task_env_id("line", version), params=own).unwrapped.config.params == own


@pytest.mark.parametrize("name", TASK_NAMES)
def test_the_id_draws_the_tasks_sea_states_and_trajectories(name):
    task = get_task(name)
    cfg = gym.make(task_env_id(name)).unwrapped.config
    assert cfg.sea_state == tuple(task.sea_states) and cfg.trajectory == tuple(task.trajectories)
    assert cfg.episode_s == task.episode_s and cfg.action_mode == task.action_mode


@pytest.mark.parametrize("name", TASK_NAMES)
def test_the_id_builds_the_env_eval_builds_for_one_sea_and_path(name):
    """eval's env for (sea, path) of a task and the id with that sea and path: the same config
    and the same first observations, bit for bit (reset options included)."""
    from eval.rollout import make_env

    task = get_task(name)
    sea, traj = task.sea_states[-1], task.trajectories[-1]
    ev = make_env(1, sea, traj, task.episode_s, **task.kwargs())
    env = gym.make(task_env_id(name), sea_state=sea, trajectory=traj)
    assert env.unwrapped.config == ev.config
    o_eval, _ = ev.reset(seed=123, options=dict(task.reset_options) or None)
    o_id, info = env.reset(seed=123)
    np.testing.assert_array_equal(o_eval[0], o_id)
    a = np.zeros(env.action_space.shape, np.float32)
    for _ in range(20):
        o_eval, *_ = ev.step(a[None])
        o_id, *_ = env.step(a)
    np.testing.assert_array_equal(o_eval[0], o_id)


def test_paper_id_starts_as_the_papers_scenario_and_caller_options_win():
    env = gym.make("asv_gym/Paper-v1")
    _, info = env.reset(seed=0)
    assert info["cross_track_error"] == pytest.approx(10.0) and info["trajectory"] == "line"
    _, info = env.reset(seed=0, options={"initial_state": {"cross_track_m": 3.0}})
    assert info["cross_track_error"] == pytest.approx(3.0)


def test_vector_id_is_the_native_vector_env_with_the_tasks_kwargs():
    venv = gym.make_vec("asv_gym/Hover-v1", num_envs=3)
    assert venv.num_envs == 3 and venv.unwrapped.config.action_mode == "rudder_thrust"
    obs, _ = venv.reset(seed=5)
    single = gym.make("asv_gym/Hover-v1")
    np.testing.assert_array_equal(obs[2], single.reset(seed=7)[0])
    paper = gym.make_vec("asv_gym/Paper-v1", num_envs=2)
    _, info = paper.reset(seed=0)
    np.testing.assert_allclose(info["cross_track_error"], 10.0)


def test_task_make_kwargs_overrides_win_and_unknown_tasks_are_named():
    assert task_make_kwargs("line", episode_s=5.0)["episode_s"] == 5.0
    with pytest.raises(ValueError, match="unknown task 'lines'; valid: paper, line"):
        task_make_kwargs("lines")


def test_the_v2_id_refuses_params_of_the_v1_hull_model_and_takes_its_own():
    """A plain KayakParams(...) is v1's hull model: on the v2 id it would silently run the v1 dynamics."""
    import warnings

    from asv_gym import KayakParams
    from asv_gym.physics.params import params_for_env_version
    from asv_gym.versions import params_version

    assert params_version(KayakParams()) == 1 and params_version(params_for_env_version(2)) == 2
    assert params_version(KayakParams(coriolis_rotation="yaw")) is None  # a mixture of one's own
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        with pytest.raises(ValueError, match=r"params hold the hull model of ASVTracking-v1, but the id is "
                                             r"ASVTracking-v2; build them with .*params_for_env_version\(2"):
            gym.make("ASVTracking-v2", params=KayakParams(mass_kg=52.0))
        env = gym.make("ASVTracking-v2", params=params_for_env_version(2, yaw_quadratic_factor=5.0))
    assert env.unwrapped.config.params.radiation_model == "memory"
    assert env.unwrapped.config.params.yaw_quadratic_factor == 5.0
