"""Behaviour cloning: an MLP fitted to a controller's Minari dataset, exported as an asv-gym policy.

``python -m baselines.bc --data DIR --dataset asv_gym/line-mpc-v0 --out bc_mpc`` reads the dataset
(``python -m eval.datasets build``), regresses the controller's actions on the observations
(MSE, Adam, fixed seed, one CPU thread so the weights are the same on every run) and writes an
exported policy folder (``asv_gym.policy`` format, ``algo: "bc"``: the same tanh MLP and clipped
linear head as a PPO export, with the dataset's observation mean and variance as the
normalisation). ``python -m eval --policies bc_mpc`` then evaluates it like any agent; its env
interface (action mode, timing, preview) is the dataset task's.

Labels: the dataset's ``expert_action`` info (the controller's action before any exploration
noise) where present, else the executed action. With noise in the data (``--noise``) the states
cover the controller's neighbourhood while the labels stay the controller's (DART-style).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import sys
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

HIDDEN = (64, 64)
OBS_CLIP = 10.0
OBS_EPSILON = 1e-8


@dataclass(frozen=True)
class BCConfig:
    hidden: tuple[int, ...] = HIDDEN
    epochs: int = 60
    batch_size: int = 256
    lr: float = 1e-3
    seed: int = 0


@contextmanager
def minari_path(path: str | Path) -> Iterator[None]:
    """Point Minari's data path (``MINARI_DATASETS_PATH``) at ``path`` for the block, then restore it."""
    old = os.environ.get("MINARI_DATASETS_PATH")
    os.environ["MINARI_DATASETS_PATH"] = str(path)
    try:
        yield
    finally:
        if old is None:
            os.environ.pop("MINARI_DATASETS_PATH", None)
        else:
            os.environ["MINARI_DATASETS_PATH"] = old


def load_transitions(data: str | Path, dataset_ids: Sequence[str]) -> tuple[np.ndarray, np.ndarray, list[Any]]:
    """(observations (N, d), action labels (N, a), datasets) of ``dataset_ids`` under the folder ``data``."""
    import minari

    obs, act, sets = [], [], []
    with minari_path(data):
        for did in dataset_ids:
            ds = minari.load_dataset(did)
            sets.append(ds)
            for ep in ds.iterate_episodes():
                labels = ep.infos["expert_action"][1:] if "expert_action" in ep.infos else ep.actions
                obs.append(np.asarray(ep.observations[:-1], np.float32))
                act.append(np.asarray(labels, np.float32).reshape(len(ep.actions), -1))
    return np.concatenate(obs), np.concatenate(act), sets


def train_bc(obs: np.ndarray, act: np.ndarray, cfg: BCConfig = BCConfig()) -> tuple[Any, dict[str, np.ndarray],
                                                                                    list[float]]:
    """Fit the MLP; returns (net, normalisation tensors, per-epoch training MSE)."""
    import torch
    from torch import nn

    mean = obs.astype(np.float64).mean(axis=0)
    var = obs.astype(np.float64).var(axis=0)
    z = np.clip((obs - mean) / np.sqrt(var + OBS_EPSILON), -OBS_CLIP, OBS_CLIP).astype(np.float32)
    threads = torch.get_num_threads()
    torch.set_num_threads(1)  # reductions in one fixed order: the same weights on every machine and run
    try:
        gen = torch.Generator().manual_seed(cfg.seed)
        torch.manual_seed(cfg.seed)
        sizes = [obs.shape[1], *cfg.hidden, act.shape[1]]
        mods: list[nn.Module] = []
        for k in range(len(sizes) - 1):
            mods.append(nn.Linear(sizes[k], sizes[k + 1]))
            if k < len(sizes) - 2:
                mods.append(nn.Tanh())
        net = nn.Sequential(*mods)
        opt = torch.optim.Adam(net.parameters(), lr=cfg.lr)
        x, y = torch.from_numpy(z), torch.from_numpy(act.astype(np.float32))
        losses = []
        for _ in range(cfg.epochs):
            perm = torch.randperm(len(x), generator=gen)
            total = 0.0
            for i in range(0, len(x), cfg.batch_size):
                idx = perm[i:i + cfg.batch_size]
                loss = nn.functional.mse_loss(net(x[idx]), y[idx])
                opt.zero_grad()
                loss.backward()
                opt.step()
                total += loss.item() * len(idx)
            losses.append(total / len(x))
    finally:
        torch.set_num_threads(threads)
    norm = {"obs_mean": mean, "obs_var": var, "obs_clip": np.array([OBS_CLIP]), "obs_epsilon": np.array([OBS_EPSILON])}
    return net.eval(), norm, losses


def export_bc(net: Any, norm: dict[str, np.ndarray], dataset: Any, out: str | Path, cfg: BCConfig,
              losses: Sequence[float], sources: Sequence[str]) -> Path:
    """Write ``policy.safetensors`` + ``policy.json`` (asv_gym.policy format, algo "bc") into ``out``."""
    from safetensors.numpy import save as st_save
    from torch import nn

    from asv_gym.envs.core import make_config
    from asv_gym.io import atomic_write_bytes, atomic_write_json
    from asv_gym.policy.export import TRAINING_PACKAGES, _space_json
    from asv_gym.policy.format import FORMAT, FORMAT_VERSION, META_NAME, WEIGHTS_NAME
    from asv_gym.provenance import versions
    from asv_gym.tasks import task_make_kwargs

    info = json.loads(dataset.storage.metadata["asv_gym"])
    layers = [m for m in net if isinstance(m, nn.Linear)]
    tensors: dict[str, np.ndarray] = {}
    for k, m in enumerate(layers):
        tensors[f"layers.{k}.weight"] = m.weight.detach().numpy().astype(np.float32)
        tensors[f"layers.{k}.bias"] = m.bias.detach().numpy().astype(np.float32)
    tensors.update({k: np.asarray(v, np.float64) for k, v in norm.items()})
    blob = st_save(tensors, metadata={"format": FORMAT})
    env_kwargs = {k: v for k, v in task_make_kwargs(info["task"], **info["env_overrides"]).items()
                  if k not in ("sea_state", "trajectory", "episode_s")}
    env_kwargs["reference_timing"] = make_config(action_mode=env_kwargs.get("action_mode", "rudder"),
                                                 reference_timing=env_kwargs.get("reference_timing")).reference_timing
    env = dataset.recover_environment()
    meta = {
        "format": FORMAT, "format_version": FORMAT_VERSION, "algo": "bc",
        "architecture": {"layer_sizes": [int(layers[0].in_features)] + [int(m.out_features) for m in layers],
                         "activation": "tanh", "output": "linear_clip"},
        "observation_space": _space_json(env.observation_space), "action_space": _space_json(env.action_space),
        "normalization": {"obs": True, "clip_obs": OBS_CLIP, "epsilon": OBS_EPSILON},
        "env_id": "ASVTracking-v1", "env_kwargs": env_kwargs, "residual": None,
        "training": {"seed": cfg.seed, "num_timesteps": int(dataset.total_steps), "n_updates": len(losses),
                     "trained": True, "n_envs": None, "source": ", ".join(sources),
                     "config": {**asdict(cfg), "datasets": list(sources), "dataset_controller": info["controller"],
                                "dataset_noise_sigma": info["noise_sigma"], "dataset_seeds": info["seeds"],
                                "final_mse": losses[-1]}},
        "versions": versions((*TRAINING_PACKAGES, "minari"), with_platform=True),
        "tensors_sha256": hashlib.sha256(blob).hexdigest(),
    }
    env.close()
    out = Path(out)
    atomic_write_bytes(out / WEIGHTS_NAME, blob)
    atomic_write_json(out / META_NAME, meta)
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m baselines.bc", description=__doc__.splitlines()[0])
    p.add_argument("--data", required=True, metavar="DIR", help="the datasets folder (python -m eval.datasets --out)")
    p.add_argument("--dataset", nargs="+", required=True, metavar="ID", help="dataset ids, e.g. asv_gym/line-mpc-v0")
    p.add_argument("--out", required=True, metavar="FOLDER", help="the exported policy folder")
    p.add_argument("--epochs", type=int, default=BCConfig.epochs, help=f"1-10000 (default {BCConfig.epochs})")
    p.add_argument("--seed", type=int, default=0, help="torch seed (default 0)")
    args = p.parse_args(argv)
    if not 1 <= args.epochs <= 10_000:
        print(f"python -m baselines.bc: error: --epochs {args.epochs} must be in [1, 10000]", file=sys.stderr)
        return 2
    if not (Path(args.data) / "asv_gym").is_dir():
        print(f"python -m baselines.bc: error: --data {args.data!r} holds no asv_gym datasets", file=sys.stderr)
        return 2
    try:
        obs, act, sets = load_transitions(args.data, args.dataset)
    except (FileNotFoundError, ValueError) as e:
        print(f"python -m baselines.bc: error: {e}", file=sys.stderr)
        return 2
    cfg = BCConfig(epochs=args.epochs, seed=args.seed)
    net, norm, losses = train_bc(obs, act, cfg)
    out = export_bc(net, norm, sets[0], args.out, cfg, losses, args.dataset)
    print(f"{out}: {len(obs)} transitions, {cfg.epochs} epochs, final MSE {losses[-1]:.5f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())


__all__ = ["BCConfig", "minari_path", "load_transitions", "train_bc", "export_bc", "main"]
