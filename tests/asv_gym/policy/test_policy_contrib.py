"""Exports of sb3-contrib's TQC and RecurrentPPO (``ppo_lstm``): the loaded policy acts, and for
RecurrentPPO remembers, as the sb3-contrib agent does."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
from policy_helpers import untrained, vecnormalize_with_statistics

from asv_gym.policy.loader import PolicyFileError, load_policy
from asv_gym.policy.residual import ResidualPolicy, compose


def _observations(venv, n: int, seed: int) -> np.ndarray:
    space = venv.observation_space
    rng = np.random.default_rng(seed)
    return rng.uniform(np.maximum(space.low, -50), np.minimum(space.high, 50), (n, space.shape[0])).astype(np.float32)


def test_a_tqc_export_acts_as_the_tqc_agent(exported: dict[str, Path]) -> None:
    venv = vecnormalize_with_statistics()
    model = untrained("tqc", venv)  # seeded: the fixture's weights
    policy = load_policy(exported["tqc"])
    obs = _observations(venv, 64, 3)
    expected, _ = model.predict(venv.normalize_obs(obs), deterministic=True)
    got, state = policy.predict(obs)
    assert policy.algo == "tqc" and state is None and not policy.recurrent
    np.testing.assert_allclose(got, expected, rtol=1e-6, atol=1e-6)
    venv.close()


def _assert_remembers_as_sb3(model, policy, venv, obs: np.ndarray, starts: np.ndarray) -> tuple:
    """Step ``policy`` and the sb3-contrib ``model`` through ``obs`` (steps, n, d) with ``starts``: actions and
    (h, c) equal at every step; returns the export's last state."""
    sb3_state = mine = None
    for k in range(len(obs)):
        expected, sb3_state = model.predict(venv.normalize_obs(obs[k]), state=sb3_state, episode_start=starts[k],
                                            deterministic=True)
        got, mine = policy.predict(obs[k], state=mine, episode_start=starts[k])
        np.testing.assert_allclose(got, expected, rtol=1e-5, atol=1e-6)
        for a, b in zip(mine, sb3_state, strict=True):
            assert a.shape == b.shape
            np.testing.assert_allclose(a, b, rtol=1e-5, atol=1e-6)
    return mine


def test_a_ppo_lstm_export_remembers_as_recurrent_ppo(exported: dict[str, Path]) -> None:
    """Twenty steps of three envs, with episode starts at different steps: actions and (h, c) equal
    sb3-contrib's ``predict`` at every step."""
    venv = vecnormalize_with_statistics()
    model = untrained("ppo_lstm", venv)
    policy = load_policy(exported["ppo_lstm"])
    assert policy.recurrent and policy.algo == "ppo_lstm"
    n, steps = 3, 20
    obs = _observations(venv, n * steps, 5).reshape(steps, n, -1)
    starts = np.zeros((steps, n), dtype=bool)
    starts[0] = True
    starts[7, 1] = starts[12, 2] = True
    mine = _assert_remembers_as_sb3(model, policy, venv, obs, starts)
    assert mine[0].shape == mine[1].shape == (1, n, 8)
    venv.close()


def test_the_lstm_state_changes_the_action_and_an_episode_start_clears_it(exported: dict[str, Path]) -> None:
    policy = load_policy(exported["ppo_lstm"])
    venv = vecnormalize_with_statistics(steps=2)
    obs = _observations(venv, 2, 9)
    venv.close()
    fresh, _ = policy.predict(obs[1:])
    state = None
    for _ in range(5):  # build up a memory of another observation
        _, state = policy.predict(obs[:1], state=state)
    remembered, _ = policy.predict(obs[1:], state=state)
    restarted, _ = policy.predict(obs[1:], state=state, episode_start=np.array([True]))
    assert np.abs(remembered - fresh).max() > 1e-4  # the memory acts
    np.testing.assert_array_equal(restarted, fresh)  # and a new episode forgets it
    with pytest.raises(ValueError, match="recurrent state"):
        policy.predict(obs, state=state)  # the state of one env for two


def test_a_residual_recurrent_agent_carries_its_own_state(exported: dict[str, Path]) -> None:
    """``ResidualPolicy`` keeps the pair (base state, agent state): its action is the composition of
    the base's and of the agent's with the agent's memory."""
    policy = load_policy(exported["ppo_lstm"])

    class Base:  # a base law with a step counter as its state
        def predict(self, obs, state=None, episode_start=None, deterministic=True):
            k = np.zeros(len(obs)) if state is None else state + 1
            return np.full((len(obs), 1), 0.1, np.float32) * k[:, None], k

    venv = vecnormalize_with_statistics(steps=2)
    obs = _observations(venv, 4, 11)
    venv.close()
    res = ResidualPolicy(policy, Base(), 0.25)
    state, agent_state, base_state = None, None, None
    for k in range(4):
        action, state = res.predict(obs[k:k + 1], state=state, episode_start=np.array([k == 0]))
        agent, agent_state = policy.predict(obs[k:k + 1], agent_state, np.array([k == 0]))
        base, base_state = Base().predict(obs[k:k + 1], base_state)
        np.testing.assert_array_equal(action, compose(base, agent, 0.25))
        np.testing.assert_array_equal(state[1][0], agent_state[0])


def _tampered(src: Path, dst: Path, edit) -> Path:
    shutil.copytree(src, dst)
    meta = json.loads((dst / "policy.json").read_text())
    edit(meta)
    (dst / "policy.json").write_text(json.dumps(meta))
    return dst


@pytest.mark.parametrize("edit, needle", [
    (lambda m: m["architecture"].pop("lstm"), "needs architecture.lstm"),
    (lambda m: m["architecture"]["lstm"].update(num_layers=2), "do not match the architecture"),
    (lambda m: m["architecture"]["lstm"].update(hidden_size=10 ** 6), "bad architecture.lstm"),
    (lambda m: m["architecture"]["lstm"].update(num_layers=True), "bad architecture.lstm"),
    (lambda m: m.update(algo="ppo"), "bad architecture.lstm"),
])
def test_a_bad_lstm_description_is_refused(exported: dict[str, Path], tmp_path: Path, edit, needle) -> None:
    with pytest.raises(PolicyFileError, match=needle):
        load_policy(_tampered(exported["ppo_lstm"], tmp_path / "bad", edit))


@pytest.mark.parametrize("policy_kwargs", [
    {"n_lstm_layers": 2},
    {"shared_lstm": True, "enable_critic_lstm": False},
    {"enable_critic_lstm": False},
    {"lstm_kwargs": {"bias": False}},  # exported as zero biases
], ids=["two_layers", "shared", "no_critic_lstm", "no_bias"])
def test_every_lstm_layout_exports_and_remembers_as_sb3(tmp_path: Path, policy_kwargs: dict) -> None:
    from sb3_contrib import RecurrentPPO

    from asv_gym.policy.export import export_policy

    venv = vecnormalize_with_statistics(steps=5)
    model = RecurrentPPO("MlpLstmPolicy", venv, seed=1, device="cpu", n_steps=16, batch_size=16,
                         policy_kwargs={"lstm_hidden_size": 6, "net_arch": {"pi": [8], "vf": [8]}, "ortho_init": False,
                                        **policy_kwargs})
    policy = load_policy(export_policy(model, venv, tmp_path / "export", {"env_kwargs": {"sea_state": 3}}))
    n, steps = 2, 8
    obs = _observations(venv, n * steps, 13).reshape(steps, n, -1)
    starts = np.zeros((steps, n), dtype=bool)
    starts[0], starts[4, 0] = True, True
    mine = _assert_remembers_as_sb3(model, policy, venv, obs, starts)
    assert mine[0].shape == (policy_kwargs.get("n_lstm_layers", 1), n, 6)
    venv.close()


def test_a_recurrent_policy_refuses_a_stateless_call(exported: dict[str, Path]) -> None:
    policy = load_policy(exported["ppo_lstm"])
    with pytest.raises(TypeError, match="needs its state"):
        policy(np.zeros(policy.obs_shape, np.float32))
