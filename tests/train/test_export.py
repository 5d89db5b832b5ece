"""``python -m train.export`` of trained runs: same actions as the SB3 model; the shipped agents load.

The loader's refusals of tampered / truncated / foreign files: tests/asv_gym/policy/test_policy_loader.py.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from stable_baselines3 import PPO, SAC
from stable_baselines3.common.vec_env import VecNormalize

from asv_gym.envs.vector import ASVTrackingVectorEnv
from train import load_policy
from train.callbacks import load_vecnormalize_stats
from train.config import load_yaml
from train.export import main as export_main
from train.trainer import make_eval_env

ALGOS = {"ppo": PPO, "sac": SAC}


def _sb3(run: Path, algo: str) -> tuple[object, VecNormalize]:
    model = ALGOS[algo].load(run / "model.zip", device="cpu")
    cfg = load_yaml(run / "config.yaml")
    vn = make_eval_env({**cfg, "eval_envs": 1, "eval_episodes": 1})
    assert isinstance(vn, VecNormalize)
    load_vecnormalize_stats(vn, run / "vecnormalize.npz")
    return model, vn


def _observations(n_random: int = 500, **env_kwargs: Any) -> np.ndarray:
    """Real observations from a rollout plus random points of the observation box (clipping exercised)."""
    env = ASVTrackingVectorEnv(8, sea_state=[0, 3, 5], trajectory=["line", "circle", "random"], **env_kwargs)
    obs, _ = env.reset(seed=1_000_000_000)
    rng = np.random.default_rng(0)
    rows = [obs]
    for _ in range(30):
        obs, *_ = env.step(rng.uniform(-1, 1, (8, env.single_action_space.shape[0])))
        rows.append(obs)
    space = env.single_observation_space
    rows.append(rng.uniform(space.low, space.high, (n_random, space.shape[0])).astype(np.float32))
    return np.concatenate(rows)


@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_exported_policy_matches_sb3_model(trained_runs: dict[str, Path], algo: str) -> None:
    run = trained_runs[algo]
    model, vn = _sb3(run, algo)
    policy = load_policy(run / "export", env=ASVTrackingVectorEnv(1))
    obs = _observations()
    expected, _ = model.predict(vn.normalize_obs(obs), deterministic=True)
    got, state = policy.predict(obs)
    assert state is None and got.shape == expected.shape == (len(obs), 1)
    np.testing.assert_allclose(got, expected, rtol=1e-6, atol=1e-6)
    assert np.all(np.abs(got) <= 1.0)
    single, _ = policy.predict(obs[3])  # (d,) -> (act_dim,)
    assert single.shape == (1,)
    np.testing.assert_allclose(single, expected[3], rtol=1e-6, atol=1e-6)
    # the .json and .safetensors paths load the same policy
    for p in (run / "export" / "policy.json", run / "export" / "policy.safetensors"):
        np.testing.assert_array_equal(load_policy(p).predict(obs)[0], got)
    meta = json.loads((run / "export" / "policy.json").read_text())
    assert meta["algo"] == algo and meta["architecture"]["layer_sizes"] == [25, 8, 8, 1]
    assert meta["observation_space"]["shape"] == [25] and meta["action_space"]["low"] == [-1.0]
    with pytest.raises(ValueError, match="shape"):
        policy.predict(np.zeros(7))


def test_export_cli_best_model(trained_runs: dict[str, Path], tmp_path: Path) -> None:
    run = trained_runs["ppo"]
    assert export_main([str(run), "--out", str(tmp_path / "best")]) == 0
    policy = load_policy(tmp_path / "best")
    best = PPO.load(run / "eval" / "best_model.zip", device="cpu")
    assert policy.meta["training"]["num_timesteps"] == best.num_timesteps
    vn = make_eval_env({**load_yaml(run / "config.yaml"), "eval_envs": 1, "eval_episodes": 1})
    load_vecnormalize_stats(vn, run / "eval" / "best_vecnormalize.npz")
    obs = _observations(50)
    np.testing.assert_allclose(policy.predict(obs)[0], best.predict(vn.normalize_obs(obs), deterministic=True)[0],
                               rtol=1e-6, atol=1e-6)


def test_export_files_are_small(trained_runs: dict[str, Path]) -> None:
    for run in trained_runs.values():
        assert (run / "export" / "policy.safetensors").stat().st_size < 5 << 20
        assert (run / "export" / "policy.json").stat().st_size < 5 << 20


# (name, algo, observation memory): the recurrent agent's memory is its LSTM, not the hand-made integral
SHIPPED = [("ppo", "ppo", "integral"), ("ppo_direct", "ppo", "integral"), ("sac", "sac", "integral"),
           ("ppo_hover", "ppo", "integral"), ("ppo_v2", "ppo", "integral"), ("sac_v2", "sac", "integral"),
           ("ppo_lstm_v2", "ppo_lstm", None), ("tqc_v2", "tqc", "integral")]


def test_every_shipped_agent_is_tested() -> None:
    from eval.policies import AGENT_POLICIES

    assert tuple(name for name, _, _ in SHIPPED) == AGENT_POLICIES


@pytest.mark.parametrize("name, algo, memory", SHIPPED)
def test_shipped_pretrained_agent_loads_and_fits_the_env(name: str, algo: str, memory: str | None) -> None:
    folder = Path(__file__).resolve().parents[2] / "train" / "pretrained" / name
    if not (folder / "policy.json").exists():
        pytest.skip(f"no shipped {algo} agent")
    for file in ("policy.json", "policy.safetensors"):
        assert (folder / file).stat().st_size <= 5 << 20
    assert (folder / "learning_curve.png").is_file()
    from eval.policies import INTERFACE_KEYS

    meta = json.loads((folder / "policy.json").read_text())
    iface = {k: v for k, v in meta["env_kwargs"].items() if k in INTERFACE_KEYS}
    policy = load_policy(folder, env=ASVTrackingVectorEnv(1, **iface))
    assert policy.algo == algo
    assert iface.get("observation_memory") == memory
    act, state = policy.predict(_observations(10, **iface))
    assert (state is not None) == (algo == "ppo_lstm")
    assert act.shape[1:] == ((2,) if name == "ppo_hover" else (1,)) and np.all(np.abs(act) <= 1.0)
    assert (meta.get("residual") is not None) == (name != "ppo_direct" and name != "sac")
    assert policy.env_version == (2 if name.endswith("_v2") else 1)
