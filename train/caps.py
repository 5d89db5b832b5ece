"""SAC with CAPS smoothness regularisation (Mysore, Mabsout, Mancuso & Saenko, "Regularizing Action
Policies for Smooth Control with Reinforcement Learning", ICRA 2021).

SAC's deterministic policy steers at wave frequency ("chatter": steering total variation ~100 rad
per episode against LOS-PID's 15-20). CAPS adds two terms to the actor's loss, on the actor's
deterministic action ``mu``:

- temporal: ``lambda_T * ||mu(s_t) - mu(s_{t+1})||`` over replayed transitions (not across an
  episode end): consecutive actions close;
- spatial: ``lambda_S * ||mu(s) - mu(s~)||`` with ``s~ ~ N(s, sigma^2)`` in the (normalised)
  observation space: similar states, similar actions.

``D`` is the Euclidean distance, as in the paper. The terms are added to SB3's own SAC update
without copying it: the batch SAC draws is kept, and the CAPS gradient is accumulated into the
actor's gradients just before the actor's optimiser steps (after SAC's actor loss backward).
"""

from __future__ import annotations

from typing import Any

import torch as th
from stable_baselines3 import SAC

CAPS_KEYS = {"temporal": 0.0, "spatial": 0.0, "sigma": 0.05}  # mapping keys of the config's ``caps``


def check_caps(caps: Any) -> dict[str, float] | None:
    """``caps`` config value -> its full mapping (None: off); ``ValueError`` naming the bad value."""
    if caps is None:
        return None
    if not isinstance(caps, dict) or set(caps) - set(CAPS_KEYS):
        raise ValueError(f"caps = {caps!r} must be a mapping with keys {', '.join(CAPS_KEYS)} (or null: off)")
    out = {**CAPS_KEYS, **caps}
    for k, v in out.items():
        if not (isinstance(v, (int, float)) and not isinstance(v, bool) and 0.0 <= float(v) < 1e6):
            raise ValueError(f"caps.{k} = {v!r} must be a number in [0, 1e6)")
    if out["sigma"] <= 0.0:
        raise ValueError(f"caps.sigma = {out['sigma']!r} must be > 0 (the spatial perturbation's std)")
    return {k: float(v) for k, v in out.items()}


def caps_loss(actor: Any, obs: th.Tensor, next_obs: th.Tensor, dones: th.Tensor, temporal: float,
              spatial: float, sigma: float, generator: th.Generator | None = None) -> th.Tensor:
    """The CAPS terms (module docstring) on one replay batch; ``dones`` (n, 1) masks episode ends."""
    mu = actor(obs, deterministic=True)
    loss = th.zeros((), device=mu.device)
    if temporal > 0.0:
        step = th.linalg.vector_norm(mu - actor(next_obs, deterministic=True), dim=1)
        loss = loss + temporal * (step * (1.0 - dones.reshape(-1))).mean()
    if spatial > 0.0:
        noise = th.randn(obs.shape, generator=generator, device=obs.device, dtype=obs.dtype) * sigma
        loss = loss + spatial * th.linalg.vector_norm(mu - actor(obs + noise, deterministic=True), dim=1).mean()
    return loss


class CapsSAC(SAC):
    """SB3 ``SAC`` whose actor update carries the CAPS terms (``caps``: ``check_caps``'s mapping)."""

    def __init__(self, *args: Any, caps: dict[str, float] | None = None, **kwargs: Any) -> None:
        self.caps = check_caps(caps) or dict(CAPS_KEYS)
        super().__init__(*args, **kwargs)

    def train(self, gradient_steps: int, batch_size: int = 64) -> None:
        buffer, optimizer = self.replay_buffer, self.actor.optimizer
        sample, step = buffer.sample, optimizer.step
        batch: dict[str, Any] = {}
        losses: list[float] = []
        c = self.caps

        def kept_sample(*args: Any, **kwargs: Any) -> Any:
            batch["data"] = sample(*args, **kwargs)
            return batch["data"]

        def caps_step(*args: Any, **kwargs: Any) -> Any:
            d = batch["data"]
            loss = caps_loss(self.actor, d.observations, d.next_observations, d.dones, c["temporal"],
                             c["spatial"], c["sigma"])
            if loss.requires_grad:
                loss.backward()  # adds to the gradients of SAC's actor loss, which zero_grad cleared
            losses.append(float(loss.item()))
            return step(*args, **kwargs)

        buffer.sample, optimizer.step = kept_sample, caps_step  # instance attributes shadow the methods
        try:
            super().train(gradient_steps, batch_size)
        finally:
            del buffer.sample, optimizer.step
        if losses:
            self.logger.record("train/caps_loss", sum(losses) / len(losses))


__all__ = ["CAPS_KEYS", "CapsSAC", "caps_loss", "check_caps"]
