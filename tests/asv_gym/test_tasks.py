"""The named benchmark tasks are frozen: a test pins every task's kwargs, seas, seeds and protocol."""

from __future__ import annotations

import math
from types import MappingProxyType

import numpy as np
import pytest

from asv_gym import ASVTrackingVectorEnv
from asv_gym.tasks import STEADY_STATE_AFTER_S, TASK_NAMES, TASKS, get_task

REALISTIC = {"action_mode": "rudder", "wave_model": "spectral", "current_m_s": (0.1, 0.5), "wind_m_s": "sea",
             "actuator_faults": {"steering_offset_rad": (-0.05, 0.05), "deadband_rad": (0.0, 0.017),
                                 "thrust_loss": (0.0, 0.2)}, "sensors": "rtk"}
PINNED = {
    "paper": (("paper", "paper_consistent"), ("line",), {"action_mode": "rudder"}, {"scenario": "paper"}, "true"),
    "line": ((2, 3, 4, 5), ("line",), {"action_mode": "rudder"}, {}, "true"),
    "curves": ((2, 3, 4, 5), ("circle", "figure8", "random"), {"action_mode": "rudder"}, {}, "true"),
    "realistic": ((3, 4, 5), ("line", "random"), REALISTIC, {}, "true"),
    "paper_platform": ((3, 4, 5), ("line", "random"), {**REALISTIC, "sensors": "paper"}, {}, "control"),
    "hover": ((2, 3, 4), ("hover",), {"action_mode": "rudder_thrust", "reference_timing": "clock"}, {}, "true"),
}


def test_the_task_list_is_pinned():
    assert TASK_NAMES == tuple(PINNED)


@pytest.mark.parametrize("name", list(PINNED))
def test_each_task_is_pinned(name):
    t = get_task(name)
    seas, trajs, kwargs, options, error = PINNED[name]
    assert t.sea_states == seas and t.trajectories == trajs
    assert t.kwargs() == kwargs and dict(t.reset_options) == options and t.headline_error == error
    assert (t.episodes, t.episode_s, t.seed_offset) == (20, 120.0, 0)
    assert t.steady_state_after_s == STEADY_STATE_AFTER_S == 30.0


@pytest.mark.parametrize("name", list(PINNED))
def test_each_task_builds_its_envs_and_resets_them(name):
    t = TASKS[name]
    for sea in t.sea_states:
        env = ASVTrackingVectorEnv(2, sea_state=sea, trajectory=t.trajectories[-1], episode_s=5.0, **t.kwargs())
        obs, info = env.reset(seed=1_000_000_000, options=dict(t.reset_options) or None)
        assert np.isfinite(obs).all()
        if name == "paper":  # the sec. V.A start: 10 m off the line
            np.testing.assert_allclose(info["tracking_error"], 10.0)
        env.close()


def test_tasks_are_immutable_and_hand_out_copies():
    t = get_task("realistic")
    with pytest.raises(TypeError):
        t.env_kwargs["sensors"] = "ideal"  # type: ignore[index]
    assert isinstance(t.env_kwargs, MappingProxyType)
    kw = t.kwargs()
    kw["actuator_faults"]["thrust_loss"] = (0.0, 0.9)
    assert t.kwargs()["actuator_faults"]["thrust_loss"] == (0.0, 0.2)
    with pytest.raises(AttributeError):
        t.episodes = 3  # type: ignore[misc]


def test_to_dict_is_json_ready():
    import json

    d = get_task("paper_platform").to_dict()
    assert json.loads(json.dumps(d)) == d
    assert d == {"name": "paper_platform", "description": "realistic with the paper's NEO-7 GPS; headline on the "
                 "control error", "sea_states": [3, 4, 5], "trajectories": ["line", "random"],
                 "env_kwargs": {"action_mode": "rudder", "wave_model": "spectral", "current_m_s": [0.1, 0.5],
                                "wind_m_s": "sea", "actuator_faults": {"steering_offset_rad": [-0.05, 0.05],
                                                                       "deadband_rad": [0.0, 0.017],
                                                                       "thrust_loss": [0.0, 0.2]},
                                "sensors": "paper"},
                 "episodes": 20, "episode_s": 120.0, "seed_offset": 0, "reset_options": {},
                 "headline_error": "control", "steady_state_after_s": 30.0}
    assert get_task("paper").to_dict()["reset_options"] == {"scenario": "paper"}
    assert isinstance(get_task("paper").reset_options, MappingProxyType)


def test_unknown_task_names_the_valid_ones():
    with pytest.raises(ValueError, match="^unknown task 'lines'; valid: paper, line, curves, realistic, "
                                         "paper_platform, hover$"):
        get_task("lines")


def test_realistic_task_draws_its_disturbances():
    t = get_task("realistic")
    env = ASVTrackingVectorEnv(8, sea_state=4, trajectory="line", episode_s=5.0, **t.kwargs())
    _, info = env.reset(seed=1_000_000_000)
    sea = info["sea"]
    assert np.all((sea["current_m_s"] >= 0.1) & (sea["current_m_s"] <= 0.5))
    assert np.all(sea["wind_m_s"] > 0) and np.all(np.abs(sea["steering_offset_rad"]) <= 0.05)
    assert np.all(sea["thrust_loss"] <= 0.2) and np.ptp(sea["current_m_s"]) > 0.05
    obs, *_ , info = env.step(np.zeros((8, 1)))
    assert "estimated_position" in info  # sensors on
    assert math.isfinite(float(info["estimated_position"][0, 0]))


def test_a_bad_task_definition_is_refused():
    from asv_gym.tasks import Task

    empty = MappingProxyType({})
    with pytest.raises(ValueError, match=r"^task 'x': headline_error 'estimate'; valid: true, control$"):
        Task("x", "", (3,), ("line",), empty, headline_error="estimate")
    needs = r"^task 'x': needs sea states, trajectories, episodes >= 1 and episode_s > 0$"
    for bad in ({"sea_states": ()}, {"trajectories": ()}, {"episodes": 0}, {"episode_s": 0.0}):
        args = {"sea_states": (3,), "trajectories": ("line",), "episodes": 20, "episode_s": 120.0, **bad}
        with pytest.raises(ValueError, match=needs):
            Task("x", "", args["sea_states"], args["trajectories"], empty, episodes=args["episodes"],
                 episode_s=args["episode_s"])
    one = Task("x", "", (3,), ("line",), empty, episodes=1, episode_s=0.5)  # the smallest valid protocol
    assert one.action_mode == "rudder"  # the env's default when a task does not set it
    assert hash(get_task("line")) == hash("line") and get_task("hover").action_mode == "rudder_thrust"
    assert get_task("paper").action_mode == "rudder"


def test_the_task_descriptions_are_pinned():
    """What a paper quotes of a task: its one-line description (shown in every report)."""
    assert {n: t.description for n, t in TASKS.items()} == {
        "paper": "the paper's sec. V.A scenario: line, 10 m / 10 deg start, rudder only, the paper's sea",
        "line": "straight line in sea states 2-5, ideal sensors",
        "curves": "circle, figure-8 and random paths in sea states 2-5, ideal sensors",
        "realistic": "spectral sea 3-5, current, wind, actuator faults, RTK GNSS + compass + IMU",
        "paper_platform": "realistic with the paper's NEO-7 GPS; headline on the control error",
        "hover": "station keeping over a moving AUV: rudder + thrust, clock timing, sea states 2-4",
    }
