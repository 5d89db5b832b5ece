"""sb3-contrib's RecurrentPPO (``--algo ppo_lstm``) and TQC (``--algo tqc``) through the trainer, the
export and the evaluation, and their config checks."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from train_helpers import tiny_config

from train import ALGO_NAMES
from train import config as C


@pytest.fixture(scope="module")
def contrib_runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """One tiny finished residual run per added algorithm (trained in-process, seconds)."""
    from train.trainer import train

    runs = {}
    for algo in ("ppo_lstm", "tqc"):
        out = tmp_path_factory.mktemp(f"run_{algo}")
        cfg = tiny_config(algo, residual={"base": "los_pid", "scale": 0.25}, env_version=2)
        train(cfg, out, progress=False, argv=["--algo", algo], args={"algo": algo})
        runs[algo] = out
    return runs


def test_the_cli_names_are_the_config_algorithms() -> None:
    assert set(ALGO_NAMES) == set(C.ALGOS) == set(C.FAMILY) == set(C.POLICY_NAME)


@pytest.mark.parametrize("algo", ["ppo_lstm", "tqc"])
def test_a_run_trains_validates_and_exports(contrib_runs: dict[str, Path], algo: str) -> None:
    out = contrib_runs[algo]
    state = json.loads((out / "run_state.json").read_text())
    assert state["status"] == "finished"
    meta = json.loads((out / "export/policy.json").read_text())
    assert meta["algo"] == algo and meta["training"]["trained"] and meta["env_id"] == "ASVTracking-v2"
    assert ("lstm" in meta["architecture"]) == (algo == "ppo_lstm")
    assert meta["residual"] == {"base": "los_pid", "scale": 0.25}
    with np.load(out / "eval/evaluations.npz") as z:
        assert len(z["timesteps"]) >= 1 and np.all(np.isfinite(z["rms_tracking_error"]))


def test_the_evaluation_runs_the_recurrent_agent_as_sb3_does(contrib_runs: dict[str, Path]) -> None:
    """``eval.rollout.run_episodes`` of the run's exported residual ppo_lstm: every action it applies is
    LOS-PID plus 0.25 x the sb3-contrib model's own ``predict`` on the same observations, with the
    model's LSTM state carried from the first step and the observations normalised by the run's own
    ``vecnormalize.npz``."""
    from sb3_contrib import RecurrentPPO

    import baselines
    from asv_gym.policy.residual import compose
    from eval.policies import run_folder_spec
    from eval.rollout import make_env, run_episodes
    from train.common import custom_objects

    out = contrib_runs["ppo_lstm"]
    cfg = C.load_yaml(out / "config.yaml")
    model = RecurrentPPO.load(out / "model.zip", device="cpu", custom_objects=custom_objects(cfg))
    with np.load(out / "vecnormalize.npz") as z:
        mean, var, clip, eps = z["obs_mean"], z["obs_var"], float(z["clip_obs"]), float(z["epsilon"])
    spec = run_folder_spec(out, "lstm")  # the run's export, rebuilt as eval rebuilds it

    class Recorder:  # what the rollout hands the policy and what the policy returns
        def __init__(self, inner):
            self.inner, self.obs, self.actions = inner, [], []

        def predict(self, obs, state=None, episode_start=None, deterministic=True):
            action, state = self.inner.predict(obs, state, episode_start, deterministic)
            self.obs.append(np.array(obs))
            self.actions.append(np.array(action))
            return action, state

    env = make_env(2, 3, "line", episode_s=3.0, **spec.env_kwargs)
    rec = Recorder(spec.build(env))
    run_episodes(env, rec, [5, 6])
    base = baselines.make("los_pid", env)
    base_state = sb3_state = None
    for k, (obs, action) in enumerate(zip(rec.obs, rec.actions, strict=True)):
        start = np.full(2, k == 0)
        base_action, base_state = base.predict(obs, base_state, start)
        obs_n = np.clip((obs - mean) / np.sqrt(var + eps), -clip, clip).astype(np.float32)
        agent, sb3_state = model.predict(obs_n, state=sb3_state, episode_start=start, deterministic=True)
        np.testing.assert_allclose(action, compose(base_action, agent, 0.25), atol=2e-6)
    assert len(rec.actions) == 30
    env.close()


def test_contrib_config_checks() -> None:
    with pytest.raises(C.ConfigError, match="ppo_lstm trains 'MlpLstmPolicy' only"):
        C.resolve("ppo_lstm", None, {"policy": "MlpPolicy"})
    with pytest.raises(C.ConfigError, match="caps .* is for sac"):
        C.resolve("tqc", None, {"caps": {"temporal": 1.0, "spatial": 0.1, "sigma": 0.05}})
    with pytest.raises(C.ConfigError, match="TQC would never train"):
        C.resolve("tqc", None, {"n_timesteps": 100, "learning_starts": 1000})
    with pytest.raises(C.ConfigError, match="net_arch .* keys \\('pi', 'vf'\\)"):
        C.resolve("ppo_lstm", None, {"policy_kwargs": {"net_arch": {"qf": [8]}}})
    assert C.normalize_kwargs(C.resolve("ppo_lstm"))["norm_reward"] is True
    assert C.normalize_kwargs(C.resolve("tqc"))["norm_reward"] is False
    assert C.rounded_target(C.resolve("ppo_lstm", None, {"n_timesteps": 5000}))[1] == 16 * 256
    with pytest.warns(C.ConfigWarning, match="n_steps for tqc is the n of n-step returns"):
        C.resolve("tqc", None, {"n_steps": 3})


@pytest.mark.parametrize("algo", ALGO_NAMES)
def test_every_tuning_space_gives_valid_configs(algo: str) -> None:
    from train.tune import DEFAULT_SPACES, check_space, check_space_configs

    check_space_configs(C.resolve(algo), check_space(DEFAULT_SPACES[algo]))


@pytest.mark.parametrize("algo, over, needle", [
    ("ppo_lstm", {"policy_kwargs": {"n_lstm_layers": 5}}, "n_lstm_layers = 5 must be an integer in \\[1, 4\\]"),
    ("ppo_lstm", {"policy_kwargs": {"lstm_hidden_size": 10_000}}, "lstm_hidden_size"),
    ("ppo_lstm", {"policy_kwargs": {"lstm_kwargs": {"batch_first": True}}}, "may set dropout and bias only"),
    ("tqc", {"top_quantiles_to_drop_per_net": -1}, "must be an integer in \\[0, 24\\]"),
    ("tqc", {"policy_kwargs": {"n_quantiles": 2}}, "n_quantiles = 2: at least one quantile"),
])
def test_configs_that_would_train_a_broken_or_unexportable_agent_are_refused(algo, over, needle) -> None:
    with pytest.raises(C.ConfigError, match=needle):
        C.resolve(algo, None, over)


def test_an_unexportable_policy_is_refused_before_training() -> None:
    from train.trainer import check_config_buildable

    with pytest.raises(C.ConfigError, match="cannot be exported: export supports ppo without gSDE"):
        check_config_buildable(C.resolve("ppo", None, {"use_sde": True}))
