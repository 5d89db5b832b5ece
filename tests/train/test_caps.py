"""CAPS-regularised SAC (train/caps.py): the loss is the paper's, it reaches the actor's update, and
the config refuses what it cannot mean."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch as th
from train_helpers import tiny_config

from train import config as C
from train.caps import CapsSAC, caps_loss, check_caps
from train.trainer import train


class _Linear(th.nn.Module):
    """An actor whose deterministic action is w . obs (so the CAPS terms have closed forms)."""

    def __init__(self, w: np.ndarray) -> None:
        super().__init__()
        self.w = th.nn.Parameter(th.tensor(w, dtype=th.float32))

    def forward(self, obs: th.Tensor, deterministic: bool = True) -> th.Tensor:
        return (obs @ self.w).reshape(-1, 1)


def test_temporal_term_is_the_mean_action_step_masked_at_episode_ends() -> None:
    actor = _Linear(np.array([1.0, 2.0]))
    obs = th.tensor([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    nxt = th.tensor([[1.0, 0.0], [1.0, 1.0], [5.0, 5.0]])
    dones = th.tensor([[0.0], [0.0], [1.0]])  # the third transition ends its episode: not counted
    got = caps_loss(actor, obs, nxt, dones, temporal=2.0, spatial=0.0, sigma=0.1)
    # |mu(s) - mu(s')| = |0 - 1| = 1, |1 - 3| = 2, masked; mean over all 3 rows, times lambda_T = 2
    assert got.item() == pytest.approx(2.0 * (1.0 + 2.0) / 3.0)


def test_spatial_term_is_the_action_change_under_observation_noise() -> None:
    actor = _Linear(np.array([3.0, 4.0]))
    obs = th.zeros((20000, 2))
    got = caps_loss(actor, obs, obs, th.zeros((20000, 1)), temporal=0.0, spatial=1.0, sigma=0.1)
    # mu(s~) - mu(s) = w . eps ~ N(0, (0.1 * |w|)^2) = N(0, 0.25): E|.| = 0.5 * sqrt(2 / pi)
    assert got.item() == pytest.approx(0.5 * np.sqrt(2 / np.pi), rel=0.03)
    assert caps_loss(actor, obs, obs, th.zeros((20000, 1)), 0.0, 0.0, 0.1).item() == 0.0


@pytest.mark.parametrize("bad", [{"temporal": -1.0}, {"sigma": 0.0}, {"smooth": 1.0}, [1.0], {"spatial": True}])
def test_bad_caps_values_are_refused(bad: object) -> None:
    with pytest.raises(ValueError, match="caps"):
        check_caps(bad)


def test_caps_is_sac_only_and_checked_by_the_config() -> None:
    with pytest.raises(C.ConfigError, match="caps.*for sac"):
        C.validate(tiny_config("ppo", caps={"temporal": 1.0}))
    with pytest.raises(C.ConfigError, match="caps.sigma"):
        C.validate(tiny_config("sac", caps={"sigma": -1.0}))
    cfg = C.validate(tiny_config("sac", caps={"temporal": 1.0}))
    assert C.algo_class(cfg) is CapsSAC and C.algo_class(tiny_config("sac")).__name__ == "SAC"


def _actor_step_size(caps: dict | None, tmp_path: Path, name: str) -> float:
    """Mean |mu(s) - mu(s')| over a fixed batch after a short run (same seed, same data)."""
    cfg = tiny_config("sac", n_timesteps=600, learning_starts=100, gradient_steps=4, seed=3,
                      **({"caps": caps} if caps else {}))
    model = train(C.validate(cfg), tmp_path / name, progress=False)
    data = model.replay_buffer.sample(512, env=model._vec_normalize_env)
    with th.no_grad():
        return caps_loss(model.actor, data.observations, data.next_observations, data.dones, 1.0, 0.0, 1.0).item()


def test_a_strong_temporal_term_smooths_the_trained_actor(tmp_path: Path) -> None:
    plain = _actor_step_size(None, tmp_path, "plain")
    smooth = _actor_step_size({"temporal": 50.0}, tmp_path, "caps")
    assert smooth < 0.5 * plain, (smooth, plain)
