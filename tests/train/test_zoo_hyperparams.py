"""``hyperparams/*.yml`` for rl-baselines3-zoo: every key is one the zoo or SB3 accepts, and the
env kwargs build the env. The zoo itself is not a test dependency (it pulls moviepy and the
Hugging Face hub); this test does what its ExpManager does with the file: pop the zoo's own keys,
evaluate the policy_kwargs string with ``nn`` in scope, turn ``lin_X`` into a linear schedule,
wrap VecNormalize, and build and briefly train the algorithm on ``gym.make`` envs."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import pytest
import yaml
from stable_baselines3 import PPO, SAC
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import VecNormalize
from torch import nn

import asv_gym

HYPERPARAMS = Path(__file__).resolve().parents[2] / "hyperparams"
ZOO_KEYS = ("n_envs", "n_timesteps", "normalize", "env_kwargs", "policy")


TASK_ID = "asv_gym/Realistic-v1"


@pytest.mark.parametrize("env_id", [asv_gym.ENV_ID, TASK_ID])
@pytest.mark.parametrize("algo, cls", [("ppo", PPO), ("sac", SAC)])
def test_zoo_hyperparams_build_and_train(algo, cls, env_id):
    spec = yaml.safe_load((HYPERPARAMS / f"{algo}.yml").read_text())
    assert list(spec) == [asv_gym.ENV_ID, TASK_ID]
    hp = dict(spec[env_id])
    assert hp["n_timesteps"] >= 4e5 and hp["env_kwargs"]["observation_memory"] == "integral"
    if env_id == TASK_ID:  # the task's conditions are the env id's; the same hyper-parameters otherwise
        assert hp["env_kwargs"] == {"observation_memory": "integral"}
        assert {k: v for k, v in hp.items() if k != "env_kwargs"} == {
            k: v for k, v in spec[asv_gym.ENV_ID].items() if k != "env_kwargs"}
    zoo = {k: hp.pop(k) for k in ZOO_KEYS}
    hp["policy_kwargs"] = eval(hp["policy_kwargs"], {"nn": nn, "dict": dict})  # as rl_zoo3 does
    lr = hp["learning_rate"]
    assert lr.startswith("lin_")
    lr0 = float(lr.split("_")[1])
    hp["learning_rate"] = lambda progress: progress * lr0
    norm = eval(zoo["normalize"])
    venv = make_vec_env(lambda: gym.make(env_id, episode_s=5.0, **zoo["env_kwargs"]), n_envs=2)
    venv = VecNormalize(venv, **norm)
    assert venv.observation_space.shape == (26,)  # 25 + the cross-track integral
    small = {"ppo": {"n_steps": 32, "batch_size": 64}, "sac": {"learning_starts": 50, "buffer_size": 1000}}[algo]
    model = cls(zoo["policy"], venv, **{**hp, **small}, seed=0, device="cpu")
    model.learn(total_timesteps=128)
    assert model.num_timesteps >= 128
    venv.close()
