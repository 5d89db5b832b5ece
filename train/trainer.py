"""Build envs and the SB3 model from a validated config, train (or resume), save every artefact.

Run folder layout::

    OUT/config.yaml  args.yaml  cmd.txt  versions.json  run_state.json
    OUT/tb/                      TensorBoard logs
    OUT/monitor/*.monitor.csv    training episodes (VecMonitor; one file per start/resume)
    OUT/checkpoints/             model_<N>_steps.zip, vecnormalize_<N>_steps.npz, [replay_buffer_<N>_steps.pkl],
                                 latest.json (written last: names the newest complete checkpoint)
    OUT/eval/                    evaluations.npz, best_model.zip, best_vecnormalize.npz, best.json
    OUT/model.zip  OUT/vecnormalize.npz   final model
    OUT/export/                  policy.safetensors + policy.json (pickle-free, see train.export)
    OUT/learning_curve.png
"""

from __future__ import annotations

import json
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import torch
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import CallbackList
from stable_baselines3.common.vec_env import VecEnv, VecMonitor, VecNormalize

from asv_gym.seeds import VALIDATION_SEED_START, training_seed

from . import config as C
from .callbacks import (
    AtomicCheckpointCallback,
    EpisodeMetricsCallback,
    ValidationEvalCallback,
    latest_checkpoint,
    load_vecnormalize_stats,
    save_model,
    save_vecnormalize,
)
from .common import custom_objects as _custom_objects
from .common import make_eval_env, versions
from .io import atomic_write_json, atomic_write_text
from .vec_env import ASVSB3VecEnv


class RunError(RuntimeError):
    """A run folder that cannot be started or resumed."""


def env_seed_base(seed: int, n_envs: int, generation: int) -> int:
    """First training seed of sub-env 0 (sub-env i uses base + i), inside the training range.

    Hashing (seed, generation) spreads runs over the range so different seeds do not share
    episodes and a resumed run (generation + 1) draws fresh episodes instead of replaying them.
    """
    h = int(np.random.SeedSequence([seed, generation]).generate_state(1, np.uint64)[0])
    return training_seed(h % (VALIDATION_SEED_START - n_envs), n_envs)


def make_train_env(cfg: dict[str, Any], monitor_file: str | Path | None, generation: int = 0) -> VecEnv:
    env = ASVSB3VecEnv(cfg["n_envs"], **C.build_env_kwargs(cfg["env_kwargs"]))
    env.seed(env_seed_base(cfg["seed"], cfg["n_envs"], generation))
    venv: VecEnv = VecMonitor(env, str(monitor_file) if monitor_file else None, info_keywords=("rms_tracking_error",))
    norm = C.normalize_kwargs(cfg)
    if norm is not None:
        venv = VecNormalize(venv, **norm)
    return venv


def build_model(cfg: dict[str, Any], env: VecEnv, tb_dir: Path | None) -> BaseAlgorithm:
    algo_cls = C.ALGOS[cfg["algo"]]
    try:
        return algo_cls(cfg["policy"], env, policy_kwargs=C.build_policy_kwargs(cfg["algo"], cfg["policy_kwargs"]),
                        seed=cfg["seed"], tensorboard_log=str(tb_dir) if tb_dir else None, verbose=cfg["verbose"],
                        device=cfg["device"], **C.algo_kwargs(cfg))
    except (TypeError, ValueError, AssertionError, KeyError) as e:
        raise C.ConfigError(f"cannot build {cfg['algo']} from the config: {e}") from None


def check_config_buildable(cfg: dict[str, Any]) -> None:
    """Build the model on a 1-env copy (no training) so bad algo kwargs fail before anything is written."""
    import warnings

    small = {**cfg, "n_envs": 1}
    env = make_train_env(small, None)
    try:
        with warnings.catch_warnings():  # e.g. PPO's batch-size advice, which is about n_envs = 1 here
            warnings.simplefilter("ignore")
            build_model(small, env, None)
    finally:
        env.close()


def _save_run_metadata(out: Path, cfg: dict[str, Any], argv: list[str] | None, args: dict[str, Any] | None,
                       generation: int) -> None:
    C.dump_yaml(cfg, out / "config.yaml")
    cmd = "python -m train " + " ".join(_quote(a) for a in (argv if argv is not None else sys.argv[1:]))
    prev = (out / "cmd.txt").read_text() if (out / "cmd.txt").exists() else ""
    atomic_write_text(out / "cmd.txt", prev + cmd + "\n")
    name = "args.yaml" if generation == 0 else f"args_resume{generation}.yaml"
    C.dump_yaml(args or {}, out / name)
    atomic_write_json(out / "versions.json", versions())


def _quote(a: str) -> str:
    import shlex

    return shlex.quote(a)


def train(cfg: dict[str, Any], out_dir: str | Path, progress: bool = True, resume: bool = False,
          argv: list[str] | None = None, args: dict[str, Any] | None = None,
          eval_hook: Callable[[int, float], bool] | None = None) -> BaseAlgorithm:
    """Train ``cfg`` (validated) into ``out_dir``; ``resume=True`` continues from the latest checkpoint.

    ``eval_hook(num_timesteps, mean_validation_rms_m)`` (optional, see ``train.hooks``) runs after every
    validation evaluation; returning False stops training there.
    """
    torch.set_num_threads(1)  # 2 cores; the env runs in this process
    out = Path(out_dir)
    ckpt_dir, eval_dir = out / "checkpoints", out / "eval"
    state_file = out / "run_state.json"
    ckpt = None
    if resume:
        ckpt = latest_checkpoint(ckpt_dir)
        if ckpt is None and not (out / "config.yaml").exists():
            raise RunError(f"{out} holds no run to resume (no config.yaml / checkpoints/latest.json)")
        generation = json.loads(state_file.read_text())["generation"] + 1 if state_file.exists() else 1
    else:
        if (out / "config.yaml").exists():
            raise RunError(f"{out} already holds a run; use --resume {out} or another --out")
        generation = 0
        check_config_buildable(cfg)
    out.mkdir(parents=True, exist_ok=True)
    _save_run_metadata(out, cfg, argv, args, generation)
    atomic_write_json(state_file, {"generation": generation, "status": "running"})

    env = make_train_env(cfg, out / "monitor" / f"train_{generation}", generation)
    eval_env = make_eval_env(cfg)
    tb_dir = out / "tb"
    if ckpt is not None:
        model = C.ALGOS[cfg["algo"]].load(ckpt_dir / ckpt["model"], env=env, device=cfg["device"],
                                          custom_objects=_custom_objects(cfg))
        model.tensorboard_log = str(tb_dir)
        if "vecnormalize" in ckpt and isinstance(env, VecNormalize):
            load_vecnormalize_stats(env, ckpt_dir / ckpt["vecnormalize"])
        if "replay_buffer" in ckpt and hasattr(model, "load_replay_buffer"):
            model.load_replay_buffer(ckpt_dir / ckpt["replay_buffer"])
        print(f"resuming {out} from {ckpt['num_timesteps']} / {cfg['n_timesteps']} steps")
    else:
        if resume:
            print(f"no checkpoint in {ckpt_dir}: starting {out} from scratch")
        model = build_model(cfg, env, tb_dir)
    # the model's set_random_seed() seeded the env with its torch seed: reseed from the training split
    env.seed(env_seed_base(cfg["seed"], cfg["n_envs"], generation))

    n_envs = cfg["n_envs"]
    ckpt_cb = AtomicCheckpointCallback(cfg["save_freq"], ckpt_dir, cfg["save_replay_buffer"],
                                       cfg["keep_checkpoints"], verbose=cfg["verbose"])
    callbacks: list[Any] = [ckpt_cb, EpisodeMetricsCallback()]
    if cfg["eval_freq"] > 0:
        # EvalCallback counts env.step calls, each of which is n_envs timesteps
        eval_cb = ValidationEvalCallback(eval_env, eval_dir, cfg["eval_episodes"],
                                         max(cfg["eval_freq"] // n_envs, 1), verbose=1)
        callbacks.append(eval_cb)
        if eval_hook is not None:
            from .hooks import EvalHookCallback

            callbacks.append(EvalHookCallback(eval_cb, eval_hook))
    remaining = cfg["n_timesteps"] - int(model.num_timesteps)
    if remaining > 0:
        model.learn(total_timesteps=remaining, callback=CallbackList(callbacks), progress_bar=progress,
                    tb_log_name=cfg["algo"], reset_num_timesteps=ckpt is None)
    else:
        print(f"nothing left to train: {model.num_timesteps} >= n_timesteps = {cfg['n_timesteps']}")
    finish(model, cfg, out, ckpt_cb)
    env.close()
    eval_env.close()
    return model


def finish(model: BaseAlgorithm, cfg: dict[str, Any], out: Path, ckpt_cb: AtomicCheckpointCallback) -> None:
    """Final model + stats, a last checkpoint, the pickle-free export and the learning curve."""
    from .export import export_policy
    from .plot import plot_learning_curve

    vn = model.get_vec_normalize_env()
    save_model(model, out / "model.zip")
    if vn is not None:
        save_vecnormalize(vn, out / "vecnormalize.npz")
    if cfg["save_freq"] > 0:
        ckpt_cb.save()
    export_policy(model, vn, out / "export", cfg, source=str(out / "model.zip"))
    try:
        plot_learning_curve(out, out / "learning_curve.png")
    except Exception as e:  # a plot must never lose a finished run
        print(f"warning: learning curve not written: {e}")
    state = json.loads((out / "run_state.json").read_text())
    atomic_write_json(out / "run_state.json", {**state, "status": "finished",
                                               "num_timesteps": int(model.num_timesteps)})
    print(f"finished {model.num_timesteps} steps; run in {out}, export in {out / 'export'}")
