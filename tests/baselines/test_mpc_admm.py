"""The MPC baseline's compiled per-vehicle ADMM (``MPCConfig.solver="admm"``) against OSQP."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest

from baselines import make
from baselines.mpc import MPCConfig


def _venv(n: int, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return gym.make_vec("asv_gym:ASVTracking-v1", num_envs=n, vectorization_mode="vector_entry_point", **kw)


@pytest.mark.parametrize("mode", ["rudder", "rudder_thrust"])
def test_admm_actions_are_osqps_to_the_solver_tolerance(mode):
    pytest.importorskip("osqp")
    n = 4
    env = _venv(n, sea_state=4, trajectory=["random", "circle", "hover", "line"], action_mode=mode)
    admm, osqp = make("mpc", env), make("mpc", env, config=MPCConfig(solver="osqp"))
    obs, _ = env.reset(seed=5)
    state, start = None, np.ones(n, dtype=bool)
    worst = 0.0
    for _ in range(60):
        a1, s1 = admm.predict(obs, state, start)
        a2, _ = osqp.predict(obs, state, start)
        worst = max(worst, float(np.max(np.abs(a1 - a2))))
        state, start[:] = s1, False
        obs, *_ = env.step(a1)
    assert set(admm.status) == {1}
    assert worst < 1e-5  # eps 1e-6 abs + rel; measured 1e-6 .. 9e-6 over longer runs


def test_admm_batch_row_is_the_row_alone_bit_for_bit():
    n = 5
    env = _venv(n, sea_state=4, trajectory=["random", "circle", "hover", "line", "figure8"])
    pol = make("mpc", env)
    obs, _ = env.reset(seed=6)
    state, start = None, np.ones(n, dtype=bool)
    for _ in range(30):
        act, state = pol.predict(obs, state, start)
        start[:] = False
        obs, *_ = env.step(act)
    act, new = pol.predict(obs, state)
    for i in range(n):
        a_i, s_i = pol.predict(obs[i:i + 1], state[i:i + 1])
        assert a_i.tobytes() == act[i:i + 1].tobytes()
        assert s_i.tobytes() == new[i:i + 1].tobytes()


def test_unknown_solver_raises():
    with pytest.raises(ValueError, match="solver"):
        make("mpc", _venv(1), config=MPCConfig(solver="cvx"))
