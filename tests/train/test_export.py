"""Pickle-free export: same actions as the SB3 model, refusal of tampered / truncated / foreign files."""

from __future__ import annotations

import base64
import hashlib
import json
import pickle
import shutil
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from stable_baselines3 import PPO, SAC
from stable_baselines3.common.vec_env import VecNormalize

from asv_gym.envs.vector import ASVTrackingVectorEnv
from train import PolicyFileError, load_policy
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


# ---------------------------------------------------------------------- refusals (nothing executed)
class _Payload:
    """Unpickling this creates ``marker`` (what an attacker's payload would do)."""

    def __init__(self, marker: Path) -> None:
        self.marker = str(marker)

    def __reduce__(self):  # noqa: ANN204
        return (open, (self.marker, "w"))


@pytest.fixture
def export_copy(trained_runs: dict[str, Path], tmp_path: Path) -> Path:
    dst = tmp_path / "export"
    shutil.copytree(trained_runs["ppo"] / "export", dst)
    return dst


def _rewrite_json(folder: Path, **changes: object) -> dict:
    meta = json.loads((folder / "policy.json").read_text())
    meta.update(changes)
    (folder / "policy.json").write_text(json.dumps(meta))
    return meta


def test_planted_serialized_field_in_json_is_refused(export_copy: Path, tmp_path: Path) -> None:
    marker = tmp_path / "PWNED"
    payload = base64.b64encode(pickle.dumps(_Payload(marker))).decode()
    meta = json.loads((export_copy / "policy.json").read_text())
    meta["training"]["source"] = {":type:": "<class 'function'>", ":serialized:": payload}
    (export_copy / "policy.json").write_text(json.dumps(meta))
    with pytest.raises(PolicyFileError, match="serialized"):
        load_policy(export_copy)
    assert not marker.exists()


@pytest.mark.parametrize("update_hash", [False, True])
def test_pickle_in_place_of_safetensors_is_refused(export_copy: Path, tmp_path: Path, update_hash: bool) -> None:
    marker = tmp_path / "PWNED"
    blob = pickle.dumps(_Payload(marker))
    (export_copy / "policy.safetensors").write_bytes(blob)
    if update_hash:  # an attacker who also edits the JSON still only reaches the safetensors parser
        _rewrite_json(export_copy, tensors_sha256=hashlib.sha256(blob).hexdigest())
    with pytest.raises(PolicyFileError, match="sha256|safetensors"):
        load_policy(export_copy)
    assert not marker.exists()


def test_torch_save_file_in_place_of_safetensors_is_refused(export_copy: Path, tmp_path: Path) -> None:
    import torch

    marker = tmp_path / "PWNED"
    torch.save({"x": _Payload(marker)}, export_copy / "policy.safetensors")
    blob = (export_copy / "policy.safetensors").read_bytes()
    _rewrite_json(export_copy, tensors_sha256=hashlib.sha256(blob).hexdigest())
    with pytest.raises(PolicyFileError, match="safetensors"):
        load_policy(export_copy)
    assert not marker.exists()


@pytest.mark.parametrize("name", ["policy.safetensors", "policy.json"])
def test_truncated_file_is_refused(export_copy: Path, name: str) -> None:
    p = export_copy / name
    data = p.read_bytes()
    p.write_bytes(data[: len(data) // 2])
    with pytest.raises(PolicyFileError, match="corrupt|truncated|JSON"):
        load_policy(export_copy)


def test_truncated_safetensors_with_matching_hash_is_refused(export_copy: Path) -> None:
    p = export_copy / "policy.safetensors"
    blob = p.read_bytes()[:-100]
    p.write_bytes(blob)
    _rewrite_json(export_copy, tensors_sha256=hashlib.sha256(blob).hexdigest())
    with pytest.raises(PolicyFileError, match="safetensors"):
        load_policy(export_copy)


def test_missing_files_and_bad_paths_are_refused(export_copy: Path, tmp_path: Path) -> None:
    with pytest.raises(PolicyFileError, match="missing"):
        load_policy(tmp_path / "nowhere")
    with pytest.raises(PolicyFileError):
        load_policy(tmp_path / "model.zip")
    (export_copy / "policy.safetensors").unlink()
    with pytest.raises(PolicyFileError, match="missing"):
        load_policy(export_copy)


def test_tampered_architecture_is_refused(export_copy: Path) -> None:
    meta = json.loads((export_copy / "policy.json").read_text())
    meta["architecture"]["layer_sizes"] = [25, 16, 8, 1]
    (export_copy / "policy.json").write_text(json.dumps(meta))
    with pytest.raises(PolicyFileError, match="tensor"):
        load_policy(export_copy)
    _rewrite_json(export_copy, format="something-else")
    with pytest.raises(PolicyFileError, match="not an"):
        load_policy(export_copy)


def test_policy_for_other_spaces_is_refused(trained_runs: dict[str, Path]) -> None:
    export = trained_runs["ppo"] / "export"
    with pytest.raises(PolicyFileError, match="observation space"):
        load_policy(export, env=ASVTrackingVectorEnv(1, n_preview=3))
    with pytest.raises(PolicyFileError, match="action space"):
        load_policy(export, env=ASVTrackingVectorEnv(1, action_mode="rudder_thrust"))
    with pytest.raises(PolicyFileError, match="observation space"):
        load_policy(export, env=ASVTrackingVectorEnv(1, max_distance_m=80.0))  # same shape, other bounds
    assert issubclass(PolicyFileError, ValueError)


def test_evaluate_exported_policy_on_held_out_seeds(trained_runs: dict[str, Path]) -> None:
    from train.evaluate import evaluate_policy_rms

    policy = load_policy(trained_runs["sac"] / "export")
    res = evaluate_policy_rms(policy, 3, "line", episodes=3, episode_s=5.0)
    assert res["seeds"] == "test_seeds(3, 0)" and res["episodes"] == 3
    assert 0 < res["rms_tracking_error_mean"] <= res["rms_tracking_error_max"]
    val = evaluate_policy_rms(policy, 3, "line", episodes=3, split="validation", episode_s=5.0)
    assert val["seeds"].startswith("validation 500010000")


@pytest.mark.parametrize("name", ["ppo", "ppo_direct", "sac", "ppo_hover"])
def test_shipped_pretrained_agent_loads_and_fits_the_env(name: str) -> None:
    folder = Path(__file__).resolve().parents[2] / "train" / "pretrained" / name
    algo = name.split("_")[0]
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
    assert iface["observation_memory"] == "integral"  # every 0.3.0 agent has the error integral
    act, _ = policy.predict(_observations(10, **iface))
    assert act.shape[1:] == ((2,) if name == "ppo_hover" else (1,)) and np.all(np.abs(act) <= 1.0)
    assert (meta.get("residual") is not None) == (name in ("ppo", "ppo_hover"))
