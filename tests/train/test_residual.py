"""Residual agents in training (the SB3 adapter ``train.vec_env``) and through export and evaluation.

A zero residual is the classical controller exactly; the composition itself (``asv_gym.policy.residual``)
is tested in tests/asv_gym/policy/test_policy_residual.py."""

from __future__ import annotations

import json

import numpy as np
from train_helpers import tiny_config

from asv_gym import ASVTrackingVectorEnv
from baselines import make as make_baseline
from train.vec_env import ASVSB3VecEnv


def _los_pid_errors(seeds, steps):
    env = ASVTrackingVectorEnv(len(seeds), sea_state=4, episode_s=20.0)
    pol = make_baseline("los_pid", env)
    obs, _ = env.reset(seed=seeds)
    state, start, errs = None, np.ones(len(seeds), bool), []
    for _ in range(steps):
        a, state = pol.predict(obs, state, start)
        start = np.zeros(len(seeds), bool)
        obs, _, term, trunc, info = env.step(a)
        errs.append(info["tracking_error"].copy())
        start = term | trunc
    return np.array(errs)


def test_zero_residual_in_the_training_adapter_is_the_base_controller():
    seeds = [11, 12, 13]
    expected = _los_pid_errors(seeds, 150)
    venv = ASVSB3VecEnv(3, residual={"base": "los_pid", "scale": 0.5}, sea_state=4, episode_s=20.0)
    venv.seed(11)
    venv.reset()
    got = []
    for _ in range(150):
        venv.step_async(np.zeros((3, 1), np.float32))
        _, _, _, infos = venv.step_wait()
        got.append([d["tracking_error"] for d in infos])
    np.testing.assert_array_equal(np.array(got), expected)
    # and the residual acts: a constant +1 correction steers the hulls elsewhere
    venv.seed(11)
    venv.reset()
    for _ in range(50):
        venv.step_async(np.ones((3, 1), np.float32))
        _, _, _, infos = venv.step_wait()
    assert abs(infos[0]["tracking_error"] - expected[49, 0]) > 0.5


def test_a_trained_residual_agent_is_exported_and_evaluated_as_trained(tmp_path):
    from eval.evaluate import evaluate
    from eval.policies import resolve_policy
    from train.export import export_run
    from train.trainer import train

    cfg = tiny_config("ppo", residual={"base": "los_pid", "scale": 0.3},
                      env_kwargs={"observation_memory": "integral"})
    train(cfg, tmp_path / "run", progress=False)
    out = export_run(tmp_path / "run", tmp_path / "exp", "final")
    meta = json.loads((out / "policy.json").read_text())
    assert meta["residual"] == {"base": "los_pid", "scale": 0.3}
    assert meta["env_kwargs"]["observation_memory"] == "integral"
    spec = resolve_policy(str(out))
    assert spec.info["residual"] == {"base": "los_pid", "scale": 0.3}
    assert spec.env_kwargs["observation_memory"] == "integral"
    ev = evaluate([spec, resolve_policy("los_pid")], [3], ["line"], 2, 0, 10.0, progress=False)
    rms = {r["policy"]: r["rms_error_m"] for r in ev.records}
    assert rms[str(out)] != rms["los_pid"]  # a trained correction changes the motion ...
    assert abs(rms[str(out)] - rms["los_pid"]) < 1.0  # ... by at most 0.3 of the range: still near the base
