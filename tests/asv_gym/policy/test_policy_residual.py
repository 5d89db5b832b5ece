"""Residual composition (``asv_gym.policy.residual``): the check, the arithmetic and a zero correction."""

from __future__ import annotations

import numpy as np
import pytest

from asv_gym import ASVTrackingVectorEnv
from asv_gym.policy.residual import ResidualPolicy, check_residual, compose
from baselines import make as make_baseline


@pytest.mark.parametrize("value, message", [
    ("los_pid", "must be null or a mapping"), ({"base": "mpc"}, "residual.base = 'mpc'; valid: los_pid, lyapunov"),
    ({"base": "los_pid", "scale": 0.0}, r"residual.scale = 0.0 must be a number in \(0, 2\]"),
    ({"base": "los_pid", "scale": float("nan")}, "residual.scale = nan"),
    ({"base": "los_pid", "gain": 1}, r"unknown key\(s\) \['gain'\]"),
])
def test_bad_residual_settings_are_named(value, message):
    with pytest.raises(ValueError, match=message):
        check_residual(value)


def test_defaults_and_composition():
    assert check_residual(None) is None
    assert check_residual({"base": "lyapunov"}) == {"base": "lyapunov", "scale": 0.5}
    np.testing.assert_allclose(compose(np.array([[0.5], [-0.9]]), np.array([[1.0], [-1.0]]), 0.5), [[1.0], [-1.0]])
    np.testing.assert_allclose(compose(np.array([[0.2]]), np.array([[0.4]]), 0.5), [[0.4]], rtol=1e-6)


class _Constant:
    """A policy whose action is always ``value`` (the agent of a residual policy)."""

    def __init__(self, value: float) -> None:
        self.value = value

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        return np.full((np.asarray(obs).shape[0], 1), self.value, np.float32), None


def test_residual_policy_with_a_zero_agent_is_the_base():
    env = ASVTrackingVectorEnv(4, sea_state=3)
    obs, _ = env.reset(seed=5)
    base = make_baseline("los_pid", env)
    res = ResidualPolicy(_Constant(0.0), make_baseline("los_pid", env), 0.5)
    for _ in range(30):
        a0, s0 = base.predict(obs, None, None)
        a1, s1 = res.predict(obs, None, None)
        np.testing.assert_array_equal(a0, a1)
        np.testing.assert_array_equal(s0, s1)
        obs, *_ = env.step(a0)


def test_residual_policy_adds_the_scaled_correction():
    env = ASVTrackingVectorEnv(2, sea_state=0)
    obs, _ = env.reset(seed=1)
    a0, _ = make_baseline("los_pid", env).predict(obs, None, None)
    a1, _ = ResidualPolicy(_Constant(0.4), make_baseline("los_pid", env), 0.25).predict(obs, None, None)
    np.testing.assert_allclose(a1, np.clip(a0 + 0.1, -1, 1), rtol=1e-6)
