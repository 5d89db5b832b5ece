"""Pieces that both ``train.trainer`` and ``train.export`` need (so neither imports the other).

Import direction inside ``train``: ``trainer -> export -> common``; ``common`` imports only
``config``, ``vec_env``, ``asv_gym`` and third-party packages.
"""

from __future__ import annotations

from typing import Any

from stable_baselines3.common.vec_env import VecEnv, VecMonitor, VecNormalize

from asv_gym.seeds import validation_seed

from . import config as C
from .vec_env import ASVSB3VecEnv


def make_eval_env(cfg: dict[str, Any]) -> VecEnv:
    """Validation env: same env kwargs, fixed validation seeds on every evaluation, frozen statistics."""
    n = min(cfg["eval_envs"], cfg["eval_episodes"])
    env = ASVSB3VecEnv(n, fixed_seed=validation_seed(0, n), residual=cfg.get("residual"),
                       **C.env_kwargs_of(cfg))
    venv: VecEnv = VecMonitor(env, info_keywords=("rms_tracking_error",))
    norm = C.normalize_kwargs(cfg)
    if norm is not None:
        # statistics are copied from the training env before each evaluation (sync_envs_normalization)
        venv = VecNormalize(venv, training=False, norm_obs=norm["norm_obs"], norm_reward=False,
                            clip_obs=norm.get("clip_obs", 10.0), epsilon=norm.get("epsilon", 1e-8))
    return venv


def custom_objects(cfg: dict[str, Any]) -> dict[str, Any]:
    # schedules come from the config, not from the pickled zip
    kw = C.algo_kwargs(cfg)
    lr = kw.get("learning_rate", 3e-4)
    out: dict[str, Any] = {"learning_rate": lr, "lr_schedule": lr if callable(lr) else (lambda _: lr)}
    if "clip_range" in kw:
        cr = kw["clip_range"]
        out["clip_range"] = cr if callable(cr) else (lambda _: cr)
    return out
