"""Tasks by name in training: ``python -m train --task NAME`` trains on the env of ``asv_gym/<Task>-v1``,
the one ``python -m eval --tasks NAME`` evaluates (every field of the env's config equal; eval's env
holds one sea state and trajectory of the task's mix)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import gymnasium as gym
import pytest
from train_helpers import TINY

import asv_gym
from asv_gym.envs.vector import ASVTrackingVectorEnv
from asv_gym.tasks import get_task, task_env_id
from train import config as C
from train.__main__ import main, task_config


def _id_config(task: str):
    env = gym.make(task_env_id(task))
    cfg = env.unwrapped.config
    env.close()
    return cfg


def _train_config(env_kwargs: dict):
    env = ASVTrackingVectorEnv(1, **C.build_env_kwargs(env_kwargs))
    cfg = env.config
    env.close()
    return cfg


@pytest.mark.parametrize("task", ["line", "realistic", "paper_platform", "hover"])
def test_env_id_train_task_and_eval_tasks_build_the_same_env(task: str) -> None:
    from eval.evaluate import task_env_kwargs
    from eval.policies import baseline_spec
    from eval.rollout import make_env

    ref = _id_config(task)
    cfg = task_config(C.resolve("ppo"), task)
    assert _train_config(cfg["env_kwargs"]) == ref
    t = get_task(task)
    assert tuple(ref.sea_state) == t.sea_states and tuple(ref.trajectory) == t.trajectories
    kw = task_env_kwargs(baseline_spec("lyapunov"), t)
    for sea in t.sea_states:
        for traj in t.trajectories:
            env = make_env(2, sea, traj, t.episode_s, **kw)
            assert env.config == dataclasses.replace(ref, sea_state=(sea,), trajectory=(traj,))
            env.close()


def test_task_keeps_the_interface_kwargs_and_drops_the_conditions(capsys) -> None:
    cfg = C.resolve("ppo", None, {"env_kwargs": {"observation_memory": "integral", "current_m_s": 0.7}})
    out = task_config(cfg, "line")["env_kwargs"]
    assert out["observation_memory"] == "integral" and "current_m_s" not in out
    assert out["sea_state"] == [2, 3, 4, 5] and out["trajectory"] == ["line"]
    assert "current_m_s" in capsys.readouterr().err


def test_train_task_cli_trains_on_the_task_env(tmp_path: Path) -> None:
    tiny = TINY["ppo"]
    out = tmp_path / "run"
    argv = ["--algo", "ppo", "--task", "realistic", "--timesteps", "128", "--n-envs", "2", "--out", str(out),
            "--no-progress", "-p", "n_steps=64", "-p", "batch_size=64", "-p", "n_epochs=1", "-p", "eval_freq=1000000",
            "-p", "save_freq=1000000", "-p", f"policy_kwargs.net_arch={tiny['policy_kwargs']['net_arch']}"]
    assert main(argv) == 0
    saved = C.load_yaml(out / "config.yaml")
    assert _train_config(saved["env_kwargs"]) == _id_config("realistic")


@pytest.mark.parametrize("argv, message", [
    (["--task", "nope"], "unknown task"),
    (["--task", "line", "--sea-states", "3"], "--task fixes"),
    (["--task", "paper"], "reset options"),
])
def test_bad_task_arguments_exit_2(argv: list[str], message: str, capsys) -> None:
    with pytest.raises(SystemExit) as e:
        main(["--algo", "ppo", *argv])
    assert e.value.code == 2 and message in capsys.readouterr().err


def test_zoo_hyperparams_cover_the_task_ids() -> None:
    import yaml

    root = Path(asv_gym.__file__).resolve().parents[1] / "hyperparams"
    for algo in ("ppo", "sac"):
        spec = yaml.safe_load((root / f"{algo}.yml").read_text())
        assert task_env_id("realistic") in spec
