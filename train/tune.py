"""``python -m train.tune``: Optuna hyper-parameter search (TPE sampler, median pruner) for PPO/SAC.

Examples::

    python -m train.tune --algo ppo --trials 30 --timesteps 300000 --sea-states 3 --trajectories line
    python -m train.tune --algo sac --task line3 --tasks sweep.yaml --trials 20 --out runs/tune_sac
    python -m train.tune --algo ppo --trials 40 --storage postgresql://user:pw@db/optuna --study-name ppo_line
    python -m train.tune --algo ppo --trials 40 --workers 4 --address HEAD_IP:6379 --storage postgresql://...

Each Optuna trial trains one run (``train.trainer.train``) with the sampled hyper-parameters
into ``OUT/trials/trial_<number>/``; after every validation evaluation of the trainer (fixed
validation seeds, never the test seeds) the mean validation RMS tracking error is reported
(``trial.report``), and Optuna's ``MedianPruner`` stops trials whose RMS is worse than the
median of earlier trials at the same step. The objective (minimised) is the validation RMS
of the last evaluation. ``--trials N`` is the study's total of finished trials: rerunning
with the same storage and study continues it (trials already there count).

Storage: ``sqlite:///OUT/study.db`` by default, or any SQLAlchemy URL (PostgreSQL, MySQL, a
SQLite file on one machine) so that several processes, machines or Ray workers
(``--workers``) tune one study; the study is created here before any worker starts (two
processes creating one fresh SQLite study race). The best trial's full config is written as
``OUT/best_<algo>.yaml`` in the style of ``train/configs`` (use it with ``python -m train
--config``), with ``OUT/best.json`` beside it.

Search space: ``DEFAULT_SPACES`` below, or ``--space FILE``: a YAML mapping of config keys
(dotted for nested ones) to ``{type: float|int, low, high, log}`` or ``{type: categorical,
choices: [...]}`` (choices may be any YAML value, e.g. ``{pi: [32, 32], vf: [32, 32]}``).
Bad input (unknown algo, key or task, a bad space, a bad storage URL): exit 2, nothing written.
"""

from __future__ import annotations

import argparse
import copy
import json
import os
import sys
import time
from pathlib import Path
from typing import Any

import yaml

_PPO_SPACE: dict[str, dict[str, Any]] = {
    "learning_rate": {"type": "float", "low": 1e-5, "high": 1e-3, "log": True},
    "n_epochs": {"type": "int", "low": 3, "high": 10},
    "gamma": {"type": "float", "low": 0.95, "high": 0.999},
    "gae_lambda": {"type": "float", "low": 0.8, "high": 0.99},
    "clip_range": {"type": "float", "low": 0.1, "high": 0.3},
    "ent_coef": {"type": "float", "low": 1e-8, "high": 1e-2, "log": True},
}
_SAC_SPACE: dict[str, dict[str, Any]] = {
    "learning_rate": {"type": "float", "low": 1e-4, "high": 2e-3, "log": True},
    "batch_size": {"type": "categorical", "choices": [64, 128, 256]},
    "tau": {"type": "float", "low": 0.002, "high": 0.05, "log": True},
    "gamma": {"type": "float", "low": 0.95, "high": 0.999},
}
_OFF_POLICY_NETS = {"type": "categorical", "choices": [[32, 32], [64, 64], [128, 128]]}
DEFAULT_SPACES: dict[str, dict[str, dict[str, Any]]] = {
    "ppo": {**_PPO_SPACE, "policy_kwargs.net_arch": {"type": "categorical", "choices": [
        {"pi": [32, 32], "vf": [32, 32]}, {"pi": [64, 64], "vf": [64, 64]}, {"pi": [128, 128], "vf": [128, 128]}]}},
    "sac": {**_SAC_SPACE, "gradient_steps": {"type": "int", "low": 1, "high": 4},
            "policy_kwargs.net_arch": _OFF_POLICY_NETS},
    # PPO's space with fewer epochs and no net sizes: the LSTM's sequence update is the cost on 2 cores
    "ppo_lstm": {**_PPO_SPACE, "n_epochs": {"type": "int", "low": 2, "high": 8}},
    "tqc": {**_SAC_SPACE, "top_quantiles_to_drop_per_net": {"type": "int", "low": 0, "high": 5},
            "policy_kwargs.net_arch": _OFF_POLICY_NETS},
}
OBJECTIVE = "validation RMS tracking error of the last evaluation (m)"


class TuneError(ValueError):
    """A bad argument, space, task or storage (reported before anything is written)."""


# ---------------------------------------------------------------------- search space
def check_space(space: Any) -> dict[str, dict[str, Any]]:
    if not isinstance(space, dict) or not space:
        raise TuneError(f"search space must be a non-empty mapping of config keys, got {space!r}")
    out = {}
    for key, d in space.items():
        if not isinstance(d, dict) or d.get("type") not in ("float", "int", "categorical"):
            raise TuneError(f"space.{key} = {d!r}: needs type float, int or categorical")
        if d["type"] == "categorical":
            if set(d) - {"type", "choices"} or not isinstance(d.get("choices"), list) or not d["choices"]:
                raise TuneError(f"space.{key} = {d!r}: categorical needs a non-empty list 'choices' (and nothing else)")
        else:
            extra = set(d) - {"type", "low", "high", "log", "step"}
            if extra:
                raise TuneError(f"space.{key}: unknown field(s) {sorted(extra)}; valid: type, low, high, log, step")
            num = (int,) if d["type"] == "int" else (int, float)
            lo, hi = d.get("low"), d.get("high")
            if not (isinstance(lo, num) and isinstance(hi, num) and not isinstance(lo, bool) and lo <= hi):
                raise TuneError(f"space.{key} = {d!r}: low <= high must be {d['type']}s")
            if d.get("log") and lo <= 0:
                raise TuneError(f"space.{key} = {d!r}: log scale needs low > 0")
        out[str(key)] = d
    return out


def _choice_key(v: Any) -> Any:
    # Optuna choices must be None/bool/int/float/str: lists and mappings go in as their YAML text
    if v is None or isinstance(v, (bool, int, float, str)):
        return v
    return yaml.safe_dump(v, default_flow_style=True).strip()


def suggest(trial: Any, space: dict[str, dict[str, Any]]) -> dict[str, Any]:
    """Sampled values (config key -> value) of one Optuna trial."""
    out: dict[str, Any] = {}
    for key, d in space.items():
        if d["type"] == "float":
            out[key] = trial.suggest_float(key, float(d["low"]), float(d["high"]), log=bool(d.get("log", False)),
                                           step=d.get("step"))
        elif d["type"] == "int":
            out[key] = trial.suggest_int(key, int(d["low"]), int(d["high"]), log=bool(d.get("log", False)),
                                         step=int(d.get("step", 1)))
        else:
            choices = {_choice_key(c): c for c in d["choices"]}
            out[key] = copy.deepcopy(choices[trial.suggest_categorical(key, list(choices))])
    return out


def _dotted(params: dict[str, Any]) -> list[str]:
    return [f"{k}={json.dumps(v)}" for k, v in params.items()]


def trial_config(base: dict[str, Any], params: dict[str, Any]) -> dict[str, Any]:
    from . import config as C

    cfg = copy.deepcopy(base)
    for key, value in params.items():
        C.apply_override(cfg, key.split("."), copy.deepcopy(value))
    return C.validate(cfg)


def check_space_configs(base: dict[str, Any], space: dict[str, dict[str, Any]]) -> None:
    """Every bound / choice of every key must give a valid config (one key at a time)."""
    from . import config as C

    for key, d in space.items():
        values = d["choices"] if d["type"] == "categorical" else [d["low"], d["high"]]
        for v in values:
            v = float(v) if d["type"] == "float" else v
            try:
                trial_config(base, {key: v})
            except C.ConfigError as e:
                raise TuneError(f"space.{key} = {v!r} gives a bad {base['algo']} config: {e}") from None


# ---------------------------------------------------------------------- storage and study
def redact_url(url: str) -> str:
    """``url`` with the password of its user-info part replaced by ``***`` (never echo a secret)."""
    import re

    return re.sub(r"^([A-Za-z][A-Za-z0-9+.-]*://[^/@:]*):[^/@]*@", r"\1:***@", url)


def make_storage(url: str) -> Any:
    """Optuna RDB storage for a SQLAlchemy URL; bad or unreachable URLs -> TuneError (the URL's
    password redacted in every message)."""
    import optuna

    if not isinstance(url, str) or not url.strip():
        raise TuneError(f"--storage {url!r}: empty; give a SQLAlchemy URL such as sqlite:///study.db, or leave "
                        "--storage out for OUT/study.db")

    kwargs: dict[str, Any] = {}
    if url.startswith("sqlite"):
        kwargs["engine_kwargs"] = {"connect_args": {"timeout": 60}}  # several workers: wait for the file lock
    try:
        return optuna.storages.RDBStorage(url, **kwargs)
    except Exception as e:  # sqlalchemy ArgumentError / OperationalError, a missing DB driver, ...
        first = (str(e).splitlines() or [""])[0]
        secret = url.split("://", 1)[-1].split("@", 1)[0].partition(":")[2] if "@" in url else ""
        if secret:
            first = first.replace(secret, "***")
        raise TuneError(f"--storage {redact_url(url)!r}: {type(e).__name__}: {first}") from None


def _sampler_pruner(seed: int | None, n_startup: int, n_warmup: int) -> tuple[Any, Any]:
    import optuna

    return (optuna.samplers.TPESampler(seed=seed, n_startup_trials=n_startup),
            optuna.pruners.MedianPruner(n_startup_trials=n_startup, n_warmup_steps=n_warmup))


def _finished(study: Any) -> int:
    from optuna.trial import TrialState

    return len(study.get_trials(deepcopy=False, states=(TrialState.COMPLETE, TrialState.PRUNED)))


def last_validation_rms(run: Path) -> float:
    import numpy as np

    with np.load(run / "eval" / "evaluations.npz", allow_pickle=False) as z:
        return float(np.nanmean(z["rms_tracking_error"][-1]))


def make_objective(base: dict[str, Any], space: dict[str, dict[str, Any]], out: Path) -> Any:
    import optuna

    from .trainer import train

    def objective(trial: optuna.Trial) -> float:
        params = suggest(trial, space)
        cfg = trial_config(base, params)
        run = out / "trials" / f"trial_{trial.number}"
        trial.set_user_attr("run", str(run))
        trial.set_user_attr("config", cfg)
        pruned: list[int] = []

        def hook(step: int, rms: float) -> bool:
            trial.report(rms, step)
            if trial.should_prune():
                pruned.append(step)
                return False
            return True

        t0 = time.perf_counter()
        model = train(cfg, run, progress=False, argv=["<tune trial>"], args={"trial": trial.number}, eval_hook=hook)
        trial.set_user_attr("num_timesteps", int(model.num_timesteps))
        trial.set_user_attr("train_s", time.perf_counter() - t0)
        if pruned:
            raise optuna.TrialPruned(f"validation RMS at {pruned[0]} steps is above the median")
        return last_validation_rms(run)

    return objective


def optimize(storage_url: str, study_name: str, n_trials: int, base: dict[str, Any],
             space: dict[str, dict[str, Any]], out: str, seed: int | None, n_startup: int, n_warmup: int) -> int:
    """Run trials on the (existing) study until it holds ``n_trials`` finished ones; returns how many ran here."""
    import optuna
    from optuna.study import MaxTrialsCallback
    from optuna.trial import TrialState

    sampler, pruner = _sampler_pruner(seed, n_startup, n_warmup)
    study = optuna.load_study(study_name=study_name, storage=make_storage(storage_url), sampler=sampler,
                              pruner=pruner)
    left = n_trials - _finished(study)
    if left <= 0:
        return 0
    before = len(study.trials)
    study.optimize(make_objective(base, space, Path(out)), n_trials=left, catch=(Exception,),
                   callbacks=[MaxTrialsCallback(n_trials, states=(TrialState.COMPLETE, TrialState.PRUNED))])
    return len(study.trials) - before


def _ray_optimize(*a: Any) -> int:
    return optimize(*a)


def write_best(study: Any, out: Path, algo: str) -> Path | None:
    """``best_<algo>.yaml`` (train/configs style) and ``best.json`` of the study's best trial."""
    from asv_gym.io import atomic_write_json, atomic_write_text

    try:
        best = study.best_trial
    except ValueError:  # no completed trial
        return None
    cfg = {k: v for k, v in best.user_attrs["config"].items() if k != "algo"}
    env_id = f"ASVTracking-v{cfg.get('env_version', 1)}"
    header = (f"# {algo.upper()} on {env_id}: best trial {best.number} of Optuna study '{study.study_name}'\n"
              f"# objective ({OBJECTIVE}): {best.value:.4f}\n"
              f"# tuned: {', '.join(best.params)}\n"
              f"# use: python -m train --algo {algo} --config {out / f'best_{algo}.yaml'} [--timesteps N]\n")
    path = out / f"best_{algo}.yaml"
    atomic_write_text(path, header + yaml.safe_dump(cfg, sort_keys=False))
    atomic_write_json(out / "best.json", {"study": study.study_name, "trial": best.number, "value": best.value,
                                          "objective": OBJECTIVE, "params": best.params,
                                          "run": best.user_attrs.get("run"), "config_file": str(path)})
    return path


# ---------------------------------------------------------------------- CLI
def _sea_state(s: str) -> int | str:
    return int(s) if s.lstrip("-").isdigit() else s


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m train.tune", description=__doc__.split("\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--algo", required=True, choices=tuple(DEFAULT_SPACES), help="algorithm")
    p.add_argument("--trials", type=int, required=True, metavar="N",
                   help="finished trials the study should hold (trials already in the storage count)")
    p.add_argument("--task", metavar="NAME", help="a task of --tasks FILE (its env kwargs)")
    p.add_argument("--tasks", metavar="FILE", help="a sweep YAML whose 'tasks' list holds --task")
    p.add_argument("--config", metavar="FILE", help="base YAML config (default train/configs/<algo>.yaml)")
    p.add_argument("--timesteps", type=int, metavar="N", help="training budget of each trial (n_timesteps)")
    p.add_argument("--seed", type=int, default=0, metavar="S", help="training seed of every trial and TPE seed")
    p.add_argument("--sea-states", nargs="+", type=_sea_state, metavar="SEA", help="sea states (as python -m train)")
    p.add_argument("--trajectories", nargs="+", metavar="TRAJ", help="trajectories (as python -m train)")
    p.add_argument("-p", "--param", action="append", default=[], metavar="KEY=VALUE",
                   help="fixed config override (as python -m train)")
    p.add_argument("--space", metavar="FILE", help="search space YAML (default: DEFAULT_SPACES[algo])")
    p.add_argument("--storage", metavar="URL", help="SQLAlchemy URL (default sqlite:///OUT/study.db)")
    p.add_argument("--study-name", metavar="NAME", help="study name (default <algo>_<task>)")
    p.add_argument("--out", metavar="DIR", help="folder for trial runs and the best config (default runs/tune_<study>)")
    p.add_argument("--n-startup-trials", type=int, default=5, metavar="K",
                   help="random trials before TPE, and trials before the pruner acts (default 5)")
    p.add_argument("--n-warmup-steps", type=int, default=0, metavar="T",
                   help="timesteps before a trial can be pruned (default 0)")
    p.add_argument("--workers", type=int, default=1, metavar="W",
                   help="parallel workers as Ray tasks (default 1: in this process, no Ray)")
    p.add_argument("--address", metavar="ADDR", help="Ray cluster for --workers (default: a local Ray runtime)")
    return p


def resolve_task(args: argparse.Namespace) -> tuple[str, dict[str, Any]]:
    env: dict[str, Any] = {}
    name = "default"
    if args.task:
        if not args.tasks:
            raise TuneError(f"--task {args.task}: give the sweep YAML that defines it with --tasks FILE "
                            "(there is no built-in task registry yet)")
        from .sweep_spec import SweepError, load_sweep

        try:
            spec = load_sweep(args.tasks)
        except SweepError as e:
            raise TuneError(str(e)) from None
        tasks = spec["tasks"]
        if args.task not in tasks:
            raise TuneError(f"--task {args.task!r} is not in {args.tasks}; valid: {', '.join(tasks)}")
        bench = spec["benchmarks"]
        if args.task in bench:  # its env_kwargs are interface overrides only, not the task's env
            raw = ", ".join(t for t in tasks if t not in bench) or "none in this file"
            raise TuneError(f"--task {args.task!r} is a benchmark task entry ({{task: {bench[args.task]}}}), which "
                            f"tune does not apply; valid: {raw} (env_kwargs entries)")
        env, name = copy.deepcopy(tasks[args.task]), args.task
    elif args.tasks:
        raise TuneError("--tasks FILE needs --task NAME")
    if args.sea_states:
        env["sea_state"] = args.sea_states
    if args.trajectories:
        env["trajectory"] = args.trajectories
    return name, env


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    for flag, v, lo in (("--trials", args.trials, 1), ("--timesteps", args.timesteps, 1),
                        ("--workers", args.workers, 1), ("--n-startup-trials", args.n_startup_trials, 0),
                        ("--n-warmup-steps", args.n_warmup_steps, 0)):
        if v is not None and v < lo:
            parser.error(f"{flag} must be >= {lo}, got {v}")
    if args.address and args.workers == 1:
        parser.error("--address is for --workers W > 1 (Ray workers)")
    try:
        import optuna
    except ImportError:
        parser.error("Optuna is not installed: pip install 'asv-gym[sweep]' (or pip install optuna)")
    from . import config as C

    try:
        task, env = resolve_task(args)
        over: dict[str, Any] = {"seed": args.seed}
        if args.timesteps is not None:
            over["n_timesteps"] = args.timesteps
        if env:
            over["env_kwargs"] = env
        base = C.resolve(args.algo, args.config, over, args.param)
        if not (0 < base["eval_freq"] <= base["n_timesteps"]):
            raise TuneError(f"eval_freq = {base['eval_freq']} must be in (0, n_timesteps = {base['n_timesteps']}]: "
                            "the objective and the pruner use the validation evaluations")
        if args.space:
            space = check_space(C.load_yaml(args.space))
        else:
            space = DEFAULT_SPACES[args.algo]
        check_space_configs(base, space)
        from .trainer import check_config_buildable

        check_config_buildable(base)
        study_name = args.study_name or f"{args.algo}_{task}"
        out = Path(args.out) if args.out else Path("runs") / f"tune_{study_name}"
        if out.exists() and not out.is_dir():
            raise TuneError(f"--out {out} exists and is not a folder")
        if args.storage is not None:
            storage_url = args.storage
            storage = make_storage(storage_url)  # checked before anything is written
            out.mkdir(parents=True, exist_ok=True)
        else:
            out.mkdir(parents=True, exist_ok=True)
            storage_url = f"sqlite:///{(out / 'study.db').resolve()}"
            storage = make_storage(storage_url)
        sampler, pruner = _sampler_pruner(args.seed, args.n_startup_trials, args.n_warmup_steps)
        # created once, here, before any worker (concurrent creation of one SQLite study races)
        study = optuna.create_study(storage=storage, study_name=study_name, direction="minimize", sampler=sampler,
                                    pruner=pruner, load_if_exists=True)
        if study.direction != optuna.study.StudyDirection.MINIMIZE:
            raise TuneError(f"study {study_name!r} in {redact_url(storage_url)} maximises; this objective is minimised")
    except (C.ConfigError, TuneError) as e:
        parser.error(str(e))
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    before = _finished(study)
    print(f"[tune] study {study_name!r} in {redact_url(storage_url)}: {before} finished trials, target {args.trials}")
    t0 = time.perf_counter()
    call = (storage_url, study_name, args.trials, base, space, str(out.resolve()))
    if args.workers == 1:
        optimize(*call, args.seed, args.n_startup_trials, args.n_warmup_steps)
    else:
        import ray

        from .sweep import start_ray
        from .sweep_spec import SweepError

        try:
            start_ray(args.address, None, 1)
        except SweepError as e:
            parser.error(str(e))
        try:
            remote = ray.remote(_ray_optimize).options(num_cpus=1)
            # distinct TPE seeds, else every worker would propose the same parameters
            ray.get([remote.remote(*call, args.seed + 1000 * w, args.n_startup_trials, args.n_warmup_steps)
                     for w in range(args.workers)])
        finally:
            ray.shutdown()
    study = optuna.load_study(study_name=study_name, storage=make_storage(storage_url))
    from optuna.trial import TrialState

    counts = {s.name.lower(): len(study.get_trials(deepcopy=False, states=(s,))) for s in
              (TrialState.COMPLETE, TrialState.PRUNED, TrialState.FAIL)}
    print(f"[tune] {counts} after {time.perf_counter() - t0:.1f} s")
    path = write_best(study, out, args.algo)
    if path is None:
        print("[tune] no completed trial: no best config written", file=sys.stderr)
        return 1
    print(f"[tune] best trial {study.best_trial.number}: {OBJECTIVE} {study.best_value:.4f}; config {path}")
    return 0


if __name__ == "__main__":
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    sys.exit(main())
