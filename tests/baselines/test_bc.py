"""Behaviour cloning (baselines/bc.py): trained on a real Minari dataset, exported in the
asv_gym.policy format (algo "bc") and evaluated by ``python -m eval --policies <folder>``."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("minari")
torch = pytest.importorskip("torch")

from baselines import bc  # noqa: E402
from eval import datasets as D  # noqa: E402


@pytest.fixture(scope="module")
def data(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("bc") / "ds"
    D.build("line", ["lyapunov"], root, episodes=3, noise=0.1, seed=7, episode_s=5.0)
    return root


def test_labels_are_the_controllers_actions(data):
    obs, act, sets = bc.load_transitions(data, ["asv_gym/line-lyapunov-v0"])
    assert obs.shape == (150, 25) and act.shape == (150, 1)
    ep = sets[0][0]
    np.testing.assert_array_equal(act[:50], ep.infos["expert_action"][1:])  # not the noisy executed actions
    assert not np.array_equal(act[:50], ep.actions)


def test_training_is_deterministic_and_fits(data):
    obs, act, _ = bc.load_transitions(data, ["asv_gym/line-lyapunov-v0"])
    cfg = bc.BCConfig(epochs=30, seed=3)
    net1, norm, losses = bc.train_bc(obs, act, cfg)
    net2, _, _ = bc.train_bc(obs, act, cfg)
    for a, b in zip(net1.state_dict().values(), net2.state_dict().values(), strict=True):
        assert torch.equal(a, b)
    assert losses[-1] < 0.25 * losses[0]
    np.testing.assert_allclose(norm["obs_mean"], obs.astype(np.float64).mean(axis=0))


def test_export_loads_and_evaluates_like_any_agent(data, tmp_path, capsys):
    from asv_gym.policy.loader import load_policy
    from eval.__main__ import main as eval_main
    from eval.policies import resolve_policy

    obs, act, sets = bc.load_transitions(data, ["asv_gym/line-lyapunov-v0"])
    folder = tmp_path / "bc_lyapunov"
    assert bc.main(["--data", str(data), "--dataset", "asv_gym/line-lyapunov-v0", "--out", str(folder),
                    "--epochs", "20"]) == 0
    policy = load_policy(folder)
    assert policy.algo == "bc"
    net, norm, _ = bc.train_bc(obs, act, bc.BCConfig(epochs=20))
    z = np.clip((obs - norm["obs_mean"]) / np.sqrt(norm["obs_var"] + bc.OBS_EPSILON), -10, 10).astype(np.float32)
    with torch.no_grad():
        expected = np.clip(net(torch.from_numpy(z)).numpy(), -1, 1)
    np.testing.assert_allclose(policy.predict(obs)[0], expected, atol=1e-6)  # the exported net is the trained one
    spec = resolve_policy(str(folder))
    assert spec.info["algo"] == "bc" and spec.env_kwargs == {"action_mode": "rudder", "reference_timing": "hull"}
    meta = json.loads((folder / "policy.json").read_text())
    assert meta["training"]["config"]["dataset_controller"] == "lyapunov"
    out = tmp_path / "report"
    assert eval_main(["--tasks", "line", "--policies", "lyapunov", str(folder), "--episodes", "1", "--episode-s", "3",
                      "--out", str(out), "--no-progress"]) == 0
    res = json.loads((out / "results.json").read_text())
    assert [p["name"] for p in res["config"]["policies"]] == ["lyapunov", str(folder)]
    assert any(r["policy"] == str(folder) and r["rms_error_m"] is not None for r in res["results"])


def test_bad_arguments_exit_2(data, tmp_path, capsys):
    assert bc.main(["--data", str(tmp_path), "--dataset", "x", "--out", str(tmp_path / "o")]) == 2
    assert "holds no asv_gym datasets" in capsys.readouterr().err
    assert bc.main(["--data", str(data), "--dataset", "asv_gym/line-lyapunov-v0", "--out", str(tmp_path / "o"),
                    "--epochs", "0"]) == 2
    assert "--epochs 0 must be in [1, 10000]" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()
