"""Writing an export (``asv_gym.policy.export``): the loaded policy acts as the SB3 agent did."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from policy_helpers import untrained, vecnormalize_with_statistics

from asv_gym.policy.export import TRAINING_PACKAGES, export_policy
from asv_gym.policy.format import FORMAT, FORMAT_VERSION
from asv_gym.policy.loader import load_policy


@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_an_export_acts_as_the_sb3_agent(exported: dict[str, Path], algo: str) -> None:
    venv = vecnormalize_with_statistics()
    model = untrained(algo, venv)  # seeded: the same weights as the fixture's
    policy = load_policy(exported[algo])
    rng = np.random.default_rng(3)
    space = venv.observation_space
    obs = rng.uniform(np.maximum(space.low, -50), np.minimum(space.high, 50), (64, space.shape[0])).astype(np.float32)
    expected, _ = model.predict(venv.normalize_obs(obs), deterministic=True)
    got, state = policy.predict(obs)
    assert state is None
    np.testing.assert_allclose(got, expected, rtol=1e-6, atol=1e-6)
    np.testing.assert_array_equal(policy.obs_mean, venv.obs_rms.mean)
    venv.close()


def test_policy_json_describes_the_export(exported: dict[str, Path]) -> None:
    meta = json.loads((exported["sac"] / "policy.json").read_text())
    assert meta["format"] == FORMAT and meta["format_version"] == FORMAT_VERSION and meta["algo"] == "sac"
    assert meta["architecture"] == {"layer_sizes": [25, 8, 8, 1], "activation": "relu", "output": "tanh_scale"}
    assert meta["normalization"] == {"obs": True, "clip_obs": 10.0, "epsilon": 1e-8}
    assert meta["residual"] is None and meta["training"]["trained"] is False
    # the resolved reference timing is recorded next to the given env kwargs
    assert meta["env_kwargs"]["sea_state"] == 3 and meta["env_kwargs"]["reference_timing"] is not None
    assert list(meta["versions"]) == ["python", "platform", *TRAINING_PACKAGES]


def test_a_bad_residual_setting_is_not_exported(tmp_path: Path) -> None:
    venv = vecnormalize_with_statistics(steps=2)
    with pytest.raises(ValueError, match="residual.base"):
        export_policy(untrained("ppo", venv), venv, tmp_path, {"residual": {"base": "mpc"}})
    assert not (tmp_path / "policy.json").exists()
    venv.close()
