"""Writing an exported policy (``format.py``) from a trained SB3 or sb3-contrib model: ``export_policy``.

Only the deterministic actor is written, as tensors, plus a JSON description that ``loader.py``
reads back without unpickling anything. SB3 is imported only inside ``export_policy`` (the
reader never needs it). ``python -m train.export RUN_DIR`` picks a run's model and calls this.
"""

from __future__ import annotations

import hashlib
from pathlib import Path
from typing import Any

import numpy as np
from safetensors.numpy import save as st_save
from torch import nn

from asv_gym.envs.core import make_config
from asv_gym.io import atomic_write_bytes, atomic_write_json
from asv_gym.provenance import versions

from .format import FORMAT, FORMAT_VERSION, META_NAME, WEIGHTS_NAME
from .loader import ACTIVATIONS
from .residual import check_residual

# recorded in policy.json (and in a training run's versions.json), in this order
TRAINING_PACKAGES = ("numpy", "torch", "stable_baselines3", "sb3_contrib", "gymnasium", "numba", "safetensors",
                     "asv_gym")
_ACT_NAMES = {cls: name for name, cls in ACTIVATIONS.items()}


def _linear_stack(seq: nn.Module, head: nn.Linear) -> tuple[list[nn.Linear], str]:
    layers = [m for m in seq.modules() if isinstance(m, nn.Linear)] + [head]
    acts = {type(m) for m in seq.modules() if type(m) in _ACT_NAMES}
    others = [m for m in seq.modules() if not isinstance(m, (nn.Linear, nn.Sequential)) and type(m) not in _ACT_NAMES]
    if others or len(acts) > 1:
        raise ValueError(f"cannot export actor with modules {others or acts}: only Linear + one activation")
    act = _ACT_NAMES[acts.pop()] if acts else "tanh"
    return layers, act


def _space_json(space: Any) -> dict[str, Any]:
    return {"shape": list(space.shape), "low": np.asarray(space.low, dtype=np.float64).ravel().tolist(),
            "high": np.asarray(space.high, dtype=np.float64).ravel().tolist(), "dtype": str(space.dtype)}


def export_policy(model: Any, vecnormalize: Any, out_dir: str | Path, cfg: dict[str, Any] | None = None,
                  source: str | None = None) -> Path:
    """Write ``policy.safetensors`` + ``policy.json`` for a trained PPO/SAC/RecurrentPPO/TQC ``model``."""
    from sb3_contrib import TQC, RecurrentPPO
    from stable_baselines3 import PPO, SAC
    from stable_baselines3.common.torch_layers import FlattenExtractor

    policy = model.policy
    lstm = None
    if isinstance(model, PPO | RecurrentPPO):
        algo, output = ("ppo", "linear_clip") if isinstance(model, PPO) else ("ppo_lstm", "linear_clip")
        if policy.use_sde or policy.squash_output:
            raise ValueError(f"export supports {algo} without gSDE / squash_output")
        extractor = policy.pi_features_extractor if hasattr(policy, "pi_features_extractor") else \
            policy.features_extractor
        layers, act = _linear_stack(policy.mlp_extractor.policy_net, policy.action_net)
        if algo == "ppo_lstm":
            lstm = policy.lstm_actor  # the actor's own LSTM (shared_lstm: the critic reads it too)
    elif isinstance(model, SAC | TQC):  # TQC's actor is SAC's: only the critics differ
        algo, output = ("sac" if isinstance(model, SAC) else "tqc"), "tanh_scale"
        actor = policy.actor
        if actor.use_sde:
            raise ValueError(f"export supports {algo} without gSDE")
        extractor = actor.features_extractor
        layers, act = _linear_stack(actor.latent_pi, actor.mu)
    else:
        raise ValueError(f"cannot export {type(model).__name__}: only PPO, SAC, RecurrentPPO and TQC")
    if not isinstance(extractor, FlattenExtractor):
        raise ValueError(f"cannot export features extractor {type(extractor).__name__}")
    obs_space, act_space = model.observation_space, model.action_space
    sizes = [int(layers[0].in_features)] + [int(m.out_features) for m in layers]
    tensors: dict[str, np.ndarray] = {}
    for k, m in enumerate(layers):
        tensors[f"layers.{k}.weight"] = m.weight.detach().cpu().numpy().astype(np.float32)
        tensors[f"layers.{k}.bias"] = m.bias.detach().cpu().numpy().astype(np.float32)
    architecture: dict[str, Any] = {"layer_sizes": sizes, "activation": act, "output": output}
    if lstm is not None:
        if lstm.batch_first or lstm.bidirectional or lstm.proj_size:
            raise ValueError("export supports a plain (unidirectional, sequence-first) LSTM only")
        architecture["lstm"] = {"input_size": int(lstm.input_size), "hidden_size": int(lstm.hidden_size),
                                "num_layers": int(lstm.num_layers)}
        params = dict(lstm.named_parameters())  # weight_ih_l0, weight_hh_l0, bias_ih_l0, bias_hh_l0, ...
        for k in range(lstm.num_layers):
            for kind in ("weight_ih", "weight_hh", "bias_ih", "bias_hh"):
                name = f"{kind}_l{k}"
                if name in params:
                    tensors[f"lstm.{name}"] = params[name].detach().cpu().numpy().astype(np.float32)
                else:  # an LSTM built without biases is one with zero biases
                    tensors[f"lstm.{name}"] = np.zeros(4 * lstm.hidden_size, np.float32)
    norm_obs = bool(vecnormalize is not None and vecnormalize.norm_obs)
    if norm_obs:
        tensors["obs_mean"] = np.asarray(vecnormalize.obs_rms.mean, dtype=np.float64)
        tensors["obs_var"] = np.asarray(vecnormalize.obs_rms.var, dtype=np.float64)
        tensors["obs_clip"] = np.array([vecnormalize.clip_obs], dtype=np.float64)
        tensors["obs_epsilon"] = np.array([vecnormalize.epsilon], dtype=np.float64)
    blob = st_save(tensors, metadata={"format": FORMAT})
    cfg = cfg or {}
    env_kwargs = dict(cfg.get("env_kwargs", {}))
    # record the resolved reference timing: its default depends on the action mode and may change
    env_kwargs["reference_timing"] = make_config(action_mode=env_kwargs.get("action_mode", "rudder"),
                                                 reference_timing=env_kwargs.get("reference_timing")).reference_timing
    meta = {
        "format": FORMAT, "format_version": FORMAT_VERSION, "algo": algo,
        "architecture": architecture,
        "observation_space": _space_json(obs_space), "action_space": _space_json(act_space),
        "normalization": {"obs": norm_obs,
                          "clip_obs": float(vecnormalize.clip_obs) if norm_obs else None,
                          "epsilon": float(vecnormalize.epsilon) if norm_obs else None},
        "env_id": f"ASVTracking-v{int(cfg.get('env_version', 1))}", "env_kwargs": env_kwargs,
        # a residual agent's actions are corrections of this classical law's (residual.py)
        "residual": check_residual(cfg.get("residual")),
        "training": {"seed": cfg.get("seed"), "num_timesteps": int(model.num_timesteps),
                     "n_updates": int(getattr(model, "_n_updates", 0)),
                     "trained": int(getattr(model, "_n_updates", 0)) > 0,
                     "n_envs": cfg.get("n_envs"), "source": source, "config": cfg},
        "versions": versions(TRAINING_PACKAGES, with_platform=True),
        "tensors_sha256": hashlib.sha256(blob).hexdigest(),
    }
    out = Path(out_dir)
    atomic_write_bytes(out / WEIGHTS_NAME, blob)
    atomic_write_json(out / META_NAME, meta)
    return out


__all__ = ["export_policy", "TRAINING_PACKAGES"]
