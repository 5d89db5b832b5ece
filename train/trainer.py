"""Build envs and the SB3 model from a validated config, train (or resume), save every artefact.

Run folder layout::

    OUT/config.yaml  args.yaml  cmd.txt  versions.json  run_state.json
    OUT/tb/                      TensorBoard logs
    OUT/monitor/*.monitor.csv    training episodes (VecMonitor; one file per start/resume)
    OUT/checkpoints/             model_<N>_steps.zip, vecnormalize_<N>_steps.npz, [replay_buffer_<N>_steps.pkl],
                                 latest.json (written last: names the newest complete checkpoint)
    OUT/eval/                    evaluations.npz, best_model.zip, best_vecnormalize.npz, best.json
    OUT/model.zip  OUT/vecnormalize.npz   final model
    OUT/export/                  policy.safetensors + policy.json (pickle-free, see asv_gym.policy)
    OUT/learning_curve.png
    OUT/.lock                    flock of the training that uses the folder (stale once its process died)
"""

from __future__ import annotations

import json
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import CallbackList
from stable_baselines3.common.vec_env import VecEnv, VecMonitor, VecNormalize

from asv_gym.io import atomic_write_json, atomic_write_text, clean_stale_temporaries, folder_problem
from asv_gym.policy.export import TRAINING_PACKAGES, export_policy
from asv_gym.provenance import versions
from asv_gym.seeds import VALIDATION_SEED_START, training_seed
from asv_gym.threads import configure_torch_threads

from . import config as C
from .callbacks import (
    AtomicCheckpointCallback,
    EpisodeMetricsCallback,
    GlobalProgressBarCallback,
    ProgressLogCallback,
    ValidationEvalCallback,
    checkpoint_candidates,
    load_vecnormalize_stats,
    save_model,
    save_vecnormalize,
)
from .common import custom_objects as _custom_objects
from .common import make_eval_env
from .config_yaml import dump_yaml
from .lock import LockError, RunLock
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
    env = ASVSB3VecEnv(cfg["n_envs"], residual=cfg.get("residual"), **C.env_kwargs_of(cfg))
    env.seed(env_seed_base(cfg["seed"], cfg["n_envs"], generation))
    venv: VecEnv = VecMonitor(env, str(monitor_file) if monitor_file else None, info_keywords=("rms_tracking_error",))
    norm = C.normalize_kwargs(cfg)
    if norm is not None:
        venv = VecNormalize(venv, **norm)
    return venv


def build_model(cfg: dict[str, Any], env: VecEnv, tb_dir: Path | None) -> BaseAlgorithm:
    algo_cls = C.algo_class(cfg)
    extra = {"caps": cfg["caps"]} if cfg.get("caps") is not None else {}
    try:
        return algo_cls(cfg["policy"], env, policy_kwargs=C.build_policy_kwargs(cfg["algo"], cfg["policy_kwargs"]),
                        seed=cfg["seed"], tensorboard_log=str(tb_dir) if tb_dir else None, verbose=cfg["verbose"],
                        device=cfg["device"], **C.algo_kwargs(cfg), **extra)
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
            model = build_model(small, env, None)
        _check_exportable(model, env, cfg)
    finally:
        env.close()


def _check_exportable(model: BaseAlgorithm, env: VecEnv, cfg: dict[str, Any]) -> None:
    """Export the untrained model and load it back: a config whose policy the export format cannot hold
    (gSDE, a features extractor, an LSTM beyond its sizes) fails here, not after the whole run."""
    import tempfile

    from asv_gym.policy.loader import load_policy

    with tempfile.TemporaryDirectory() as tmp:
        try:
            load_policy(export_policy(model, env if isinstance(env, VecNormalize) else None, tmp, cfg))
        except ValueError as e:  # PolicyFileError is a ValueError
            raise C.ConfigError(f"{cfg['algo']} with this config trains a policy that cannot be exported: "
                                f"{e}") from None


def _save_run_metadata(out: Path, cfg: dict[str, Any], argv: list[str] | None, args: dict[str, Any] | None,
                       generation: int) -> None:
    dump_yaml(cfg, out / "config.yaml")
    cmd = "python -m train " + " ".join(_quote(a) for a in (argv if argv is not None else sys.argv[1:]))
    prev = (out / "cmd.txt").read_text() if (out / "cmd.txt").exists() else ""
    atomic_write_text(out / "cmd.txt", prev + cmd + "\n")
    name = "args.yaml" if generation == 0 else f"args_resume{generation}.yaml"
    dump_yaml(args or {}, out / name)
    atomic_write_json(out / "versions.json", versions(TRAINING_PACKAGES, with_platform=True))


def _quote(a: str) -> str:
    import shlex

    return shlex.quote(a)


def train(cfg: dict[str, Any], out_dir: str | Path, progress: bool = True, resume: bool = False,
          argv: list[str] | None = None, args: dict[str, Any] | None = None,
          eval_hook: Callable[[int, float], bool] | None = None) -> BaseAlgorithm:
    """Train ``cfg`` (validated) into ``out_dir``; ``resume=True`` continues from the latest checkpoint.

    The run folder is locked for the whole run (``RunLock``): a second training or resume into it
    raises ``RunError`` while the first one lives. ``eval_hook(num_timesteps, mean_validation_rms_m)``
    (optional, see ``train.hooks``) runs after every validation evaluation; returning False stops
    training there.
    """
    configure_torch_threads()  # one intra-op thread unless OMP_NUM_THREADS is set (asv_gym/threads.py)
    out = Path(out_dir)
    problem = folder_problem(out)
    if problem:
        raise RunError(f"--out {out}: {problem}")
    if not resume:
        if (out / "config.yaml").exists():
            raise RunError(f"{out} already holds a run; use --resume {out} or another --out")
        check_config_buildable(cfg)
    out.mkdir(parents=True, exist_ok=True)
    try:
        lock = RunLock(out).acquire()
    except LockError as e:
        raise RunError(str(e)) from None
    try:
        if not resume and (out / "config.yaml").exists():  # a run that started and ended before the lock
            raise RunError(f"{out} already holds a run; use --resume {out} or another --out")
        return _train_locked(cfg, out, progress, resume, argv, args, eval_hook)
    finally:
        lock.release()


def _generation(state_file: Path) -> int:
    try:
        return int(json.loads(state_file.read_text())["generation"]) + 1
    except FileNotFoundError:
        return 1
    except (ValueError, KeyError, TypeError, OSError) as e:
        print(f"warning: {state_file} unreadable ({e}); counting this resume as generation 1")
        return 1


def _resume_points(out: Path) -> list[tuple[str, Path, Path | None, Path | None]]:
    """``(label, model, vecnormalize, replay buffer)`` to try, best first: checkpoints, then the final model."""
    ckpt_dir = out / "checkpoints"
    pts: list[tuple[str, Path, Path | None, Path | None]] = []
    for c in checkpoint_candidates(ckpt_dir):
        pts.append((f"checkpoint {ckpt_dir / c['model']}", ckpt_dir / c["model"],
                    ckpt_dir / c["vecnormalize"] if "vecnormalize" in c else None,
                    ckpt_dir / c["replay_buffer"] if "replay_buffer" in c else None))
    if (out / "model.zip").is_file():
        vn = out / "vecnormalize.npz"
        pts.append((f"final model {out / 'model.zip'}", out / "model.zip", vn if vn.is_file() else None, None))
    return pts


def _load_resume_point(cfg: dict[str, Any], out: Path, env: VecEnv) -> BaseAlgorithm | None:
    """The newest loadable checkpoint; unreadable ones are reported and skipped, never overwritten."""
    pts = _resume_points(out)
    failed: list[str] = []
    for label, model_path, vn_path, rb_path in pts:
        try:
            model = C.algo_class(cfg).load(model_path, env=env, device=cfg["device"],
                                          custom_objects=_custom_objects(cfg))
            if isinstance(env, VecNormalize):
                if vn_path is None:
                    raise FileNotFoundError("its VecNormalize statistics are missing")
                load_vecnormalize_stats(env, vn_path)
        except Exception as e:  # BadZipFile, "No data found", EOFError, torch errors ...: a broken file
            failed.append(label)
            print(f"warning: {label} cannot be loaded ({type(e).__name__}: {str(e)[:200]}); trying an older one")
            continue
        if failed:
            print(f"falling back to {label} ({len(failed)} newer unreadable)")
        if rb_path is not None and hasattr(model, "load_replay_buffer"):
            try:
                model.load_replay_buffer(rb_path)
            except Exception as e:
                print(f"warning: replay buffer {rb_path} cannot be loaded ({type(e).__name__}); resuming with an "
                      "empty buffer")
        elif cfg.get("save_replay_buffer") and hasattr(model, "replay_buffer"):
            print("warning: no replay buffer for this checkpoint; resuming with an empty buffer")
        return model
    if failed:
        raise RunError(f"no loadable checkpoint in {out}: {', '.join(failed)} are all unreadable. Refusing to start "
                       f"from scratch over them: move {out / 'checkpoints'} away (or use another --out)")
    return None


def _train_locked(cfg: dict[str, Any], out: Path, progress: bool, resume: bool, argv: list[str] | None,
                  args: dict[str, Any] | None,
                  eval_hook: Callable[[int, float], bool] | None = None) -> BaseAlgorithm:
    ckpt_dir, eval_dir = out / "checkpoints", out / "eval"
    state_file = out / "run_state.json"
    # we hold the lock: temporaries in the run folder belong to killed writers
    stale = clean_stale_temporaries([out, ckpt_dir, eval_dir, out / "export"])
    if stale:
        print(f"removed {len(stale)} temporary file(s) of an interrupted write: {', '.join(p.name for p in stale)}")
    generation = _generation(state_file) if resume else 0
    if resume and not (out / "config.yaml").exists():
        raise RunError(f"{out} holds no run to resume (no config.yaml)")
    env = make_train_env(cfg, out / "monitor" / f"train_{generation}", generation)
    model = _load_resume_point(cfg, out, env) if resume else None
    _save_run_metadata(out, cfg, argv, args, generation)
    atomic_write_json(state_file, {"generation": generation, "status": "running"})
    eval_env = make_eval_env(cfg)
    tb_dir = out / "tb"
    if model is not None:
        model.tensorboard_log = str(tb_dir)
        print(f"resuming {out} from {model.num_timesteps} / {cfg['n_timesteps']} steps")
    else:
        if resume:
            print(f"no checkpoint in {ckpt_dir}: starting {out} from scratch")
        model = build_model(cfg, env, tb_dir)
    resumed = resume and model.num_timesteps > 0
    # the model's set_random_seed() seeded the env with its torch seed: reseed from the training split
    env.seed(env_seed_base(cfg["seed"], cfg["n_envs"], generation))

    ckpt_cb = AtomicCheckpointCallback(cfg["save_freq"], ckpt_dir, cfg["save_replay_buffer"],
                                       cfg["keep_checkpoints"], verbose=cfg["verbose"],
                                       save_interval_s=cfg["save_interval_s"])
    callbacks: list[Any] = [ckpt_cb, EpisodeMetricsCallback()]
    eval_cb = None
    if cfg["eval_freq"] > 0:
        eval_cb = ValidationEvalCallback(eval_env, eval_dir, cfg["eval_episodes"], cfg["eval_freq"], verbose=1)
        callbacks.append(eval_cb)
        if eval_hook is not None:
            from .hooks import EvalHookCallback

            callbacks.append(EvalHookCallback(eval_cb, eval_hook))
    final, rollout = C.rounded_target(cfg)
    if progress and sys.stdout.isatty():
        callbacks.append(GlobalProgressBarCallback(final))
    elif progress:  # a log file: periodic lines instead of a bar
        callbacks.append(ProgressLogCallback(cfg["n_timesteps"], final, rollout, cfg["progress_interval_s"],
                                             eval_cb))
    remaining = cfg["n_timesteps"] - int(model.num_timesteps)
    if remaining > 0:
        model.learn(total_timesteps=remaining, callback=CallbackList(callbacks), progress_bar=False,
                    tb_log_name=cfg["algo"], reset_num_timesteps=not resumed)
    else:
        print(f"nothing left to train: {model.num_timesteps} >= n_timesteps = {cfg['n_timesteps']}")
    finish(model, cfg, out, ckpt_cb)
    env.close()
    eval_env.close()
    return model


def finish(model: BaseAlgorithm, cfg: dict[str, Any], out: Path, ckpt_cb: AtomicCheckpointCallback) -> None:
    """Final model + stats, a last checkpoint, the pickle-free export and the learning curve."""
    from .plot import plot_learning_curve

    vn = model.get_vec_normalize_env()
    save_model(model, out / "model.zip")
    if vn is not None:
        save_vecnormalize(vn, out / "vecnormalize.npz")
    if cfg["save_freq"] > 0 or cfg["save_interval_s"] > 0:
        if getattr(ckpt_cb, "model", None) is None:  # nothing trained in this process: callback not initialised
            ckpt_cb.init_callback(model)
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
