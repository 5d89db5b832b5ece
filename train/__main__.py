"""``python -m train`` / ``asv-train``: train PPO or SAC on ``ASVTracking-v1`` or ``-v2``.

Examples::

    python -m train --algo ppo --timesteps 2000000 --out runs/ppo_s0
    python -m train --algo sac -p policy_kwargs.net_arch=[64,64] -p gradient_steps=2
    python -m train --resume runs/ppo_s0          # after a crash / SIGKILL

Config: ``train/configs/<algo>.yaml`` (or ``--config FILE``), then the flags below, then
``-p key=value`` items (YAML values, dotted keys for nested ones). Every key and value is
checked before training starts; a bad one exits with status 2.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
import warnings
from pathlib import Path
from typing import Any

from . import ALGO_NAMES


def _sea_state(s: str) -> int | str:
    return int(s) if s.lstrip("-").isdigit() else s


class HelpFormatter(argparse.ArgumentDefaultsHelpFormatter, argparse.RawDescriptionHelpFormatter):
    """Raw description/epilog; '(default: X)' appended unless the help already says its default."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        if "default" in text or action.default in (None, False, argparse.SUPPRESS) or not action.option_strings:
            return text
        return super()._get_help_string(action) or text


def prog_name(module: str, script: str) -> str:
    """``asv-train`` when run through the console script, else ``python -m train`` (from ``sys.argv[0]``)."""
    base = os.path.basename(sys.argv[0]) if sys.argv and sys.argv[0] else ""
    if base in ("", "__main__.py", "-c", "-m") or base.endswith(".py"):
        return f"python -m {module}"
    return script if base.startswith(script) else base


def _config_defaults() -> dict[str, dict[str, Any]]:
    """The shipped YAML configs (for the help texts; the bounded reader, no torch import)."""
    from .config_yaml import ConfigError, load_yaml

    here = Path(__file__).resolve().parent / "configs"
    out: dict[str, dict[str, Any]] = {}
    for algo in ALGO_NAMES:
        try:
            out[algo] = load_yaml(here / f"{algo}.yaml")
        except ConfigError:
            out[algo] = {}
    return out


def _both(d: dict[str, dict[str, Any]], key: str, sub: str | None = None) -> str:
    def get(algo: str) -> Any:
        v = d[algo].get(key)
        v = v.get(sub) if sub and isinstance(v, dict) else v
        return " ".join(map(str, v)) if isinstance(v, list) else v

    values = {algo: get(algo) for algo in d}
    if len({str(v) for v in values.values()}) == 1:
        return str(next(iter(values.values())))
    return ", ".join(f"{algo} {v}" for algo, v in values.items())


# env kwargs of a config that a task keeps: the agent's interface, not the benchmark's conditions
TASK_KEEPS = ("n_preview", "preview_dt_s", "observation_memory")


def task_config(cfg: dict[str, Any], task: str) -> dict[str, Any]:
    """``cfg`` with the env kwargs of ``task`` (``asv_gym.tasks.task_make_kwargs``: the env of
    ``asv_gym/<Task>-v1``); of the config's own env kwargs only the interface ones (``TASK_KEEPS``)
    stay, so that the run trains on the very env the task id and ``python -m eval --tasks`` build."""
    from asv_gym.tasks import task_make_kwargs

    own = cfg.get("env_kwargs") or {}
    dropped = sorted(k for k in own if k not in TASK_KEEPS and k not in ("sea_state", "trajectory", "action_mode"))
    if dropped:
        print(f"warning: --task {task} replaces the config's env_kwargs {dropped}", file=sys.stderr)
    kept = {k: v for k, v in own.items() if k in TASK_KEEPS}
    plain = json.loads(json.dumps(task_make_kwargs(task)))  # tuples as lists: config.yaml holds plain YAML
    return {**cfg, "env_kwargs": {**plain, **kept}}


def build_parser() -> argparse.ArgumentParser:
    d = _config_defaults()
    p = argparse.ArgumentParser(prog=prog_name("train", "asv-train"),
                                description="Train PPO, SAC, RecurrentPPO (ppo_lstm) or TQC on ASVTracking-v1 or -v2.",
                                formatter_class=HelpFormatter,
                                epilog="Hyper-parameters: train/configs/<algo>.yaml (ppo, sac, ppo_lstm, tqc) "
                                       "(every key can be set with -p).")
    p.add_argument("--algo", choices=ALGO_NAMES, help="algorithm (default: none; required unless --resume)")
    p.add_argument("--config", metavar="FILE", help="YAML config (default: train/configs/<algo>.yaml)")
    p.add_argument("--timesteps", type=int, metavar="N",
                   help="total timesteps, all envs together (default: n_timesteps of the config: "
                        f"{_both(d, 'n_timesteps')}); rounded up to whole rollouts")
    p.add_argument("--seed", type=int, metavar="S",
                   help="training seed (asv_gym.seeds training range; default: seed of the config, "
                        f"{_both(d, 'seed')})")
    p.add_argument("--n-envs", type=int, metavar="K",
                   help=f"vehicles in the vector env (default: n_envs of the config: {_both(d, 'n_envs')})")
    p.add_argument("--sea-states", nargs="+", type=_sea_state, metavar="SEA",
                   help="sea states drawn per episode: WMO codes 0-6, 'paper', 'paper_consistent' "
                        f"(default: env_kwargs.sea_state of the config: {_both(d, 'env_kwargs', 'sea_state')})")
    p.add_argument("--trajectories", nargs="+", metavar="TRAJ",
                   help="trajectories drawn per episode (default: env_kwargs.trajectory of the config: "
                        f"{_both(d, 'env_kwargs', 'trajectory')})")
    p.add_argument("--task", metavar="TASK",
                   help="a named benchmark task (asv_gym.tasks: line, curves, realistic, paper_platform, hover): "
                        "its env kwargs and its training mix (every sea state and trajectory, drawn per episode), "
                        "the env of asv_gym/<Task>-v1; the config's interface kwargs (observation_memory, preview) "
                        "stay (default: none, the config's env_kwargs)")
    p.add_argument("--env-version", type=int, metavar="N",
                   help="hull model: ASVTracking-v<N> (asv_gym.versions; 2 = the BEM-consistent one); the export "
                        f"records it (default: env_version of the config: {_both(d, 'env_version')})")
    p.add_argument("--out", metavar="DIR", help="run folder (default: runs/<algo>_s<seed>_<time>)")
    p.add_argument("--resume", metavar="DIR",
                   help="continue the run in DIR from its newest loadable checkpoint (default: a new run)")
    p.add_argument("-p", "--param", action="append", default=[], metavar="KEY=VALUE",
                   help="override a config key, repeatable (YAML value; dotted keys for nested ones: "
                        "policy_kwargs.net_arch=[64,64]; default: none)")
    p.add_argument("--no-progress", action="store_true",
                   help="no progress bar (terminal) or progress lines (log file) (default: shown)")
    return p


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    argv_list = list(sys.argv[1:] if argv is None else argv)
    for name in ("timesteps", "n_envs"):
        v = getattr(args, name)
        if v is not None and v < 1:
            parser.error(f"--{name.replace('_', '-')} must be >= 1, got {v}")

    from . import config as C
    from .trainer import RunError, train

    overrides: dict[str, Any] = {}
    if args.timesteps is not None:
        overrides["n_timesteps"] = args.timesteps
    if args.seed is not None:
        overrides["seed"] = args.seed
    if args.n_envs is not None:
        overrides["n_envs"] = args.n_envs
    if args.env_version is not None:
        overrides["env_version"] = args.env_version
    env_over: dict[str, Any] = {}
    if args.sea_states:
        env_over["sea_state"] = args.sea_states
    if args.trajectories:
        env_over["trajectory"] = args.trajectories
    if env_over:
        overrides["env_kwargs"] = env_over

    if args.task is not None:
        from asv_gym.tasks import get_task

        try:
            task = get_task(args.task)
        except ValueError as e:
            parser.error(f"--task: {e}")
        if args.sea_states or args.trajectories or args.resume:
            parser.error("--task fixes the sea states and trajectories (and a resumed run keeps its config); "
                         "drop --sea-states / --trajectories / --resume")
        if task.reset_options:  # the training vector env applies no reset options
            parser.error(f"--task {task.name}: its reset options {dict(task.reset_options)} are not applied in "
                         "training; train on task 'line' (its sea states hold the paper's) instead")

    try:
        if args.out is not None:
            from asv_gym.io import folder_problem

            problem = folder_problem(args.out)
            if problem:
                parser.error(f"--out {args.out}: {problem}")
        if args.resume:
            run = Path(args.resume)
            if not (run / "config.yaml").exists():
                parser.error(f"--resume {run}: no config.yaml there (not a training run)")
            changing = [f for f in ("config", "seed", "n_envs", "env_version", "sea_states", "trajectories", "out")
                        if getattr(args, f)] + (["-p"] if args.param else [])
            if changing:
                parser.error(f"--resume continues a run with its saved config; drop {', '.join(changing)} "
                             "(only --timesteps and --no-progress may change)")
            cfg = C.load_yaml(run / "config.yaml")
            if args.algo and args.algo != cfg.get("algo"):
                parser.error(f"--algo {args.algo} but {run} is a {cfg.get('algo')} run")
            if args.timesteps is not None:
                cfg["n_timesteps"] = args.timesteps
            cfg = C.validate({**C.FRAMEWORK_KEYS, **cfg})
            out = run
        else:
            if not args.algo:
                parser.error("--algo is required (or --resume DIR)")
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always", C.ConfigWarning)
                cfg = C.resolve(args.algo, args.config, overrides, args.param)
            if args.task is not None:
                cfg = C.validate(task_config(cfg, args.task))
            for w in caught:
                if issubclass(w.category, C.ConfigWarning):
                    print(f"warning: {w.message}", file=sys.stderr)
                else:
                    warnings.showwarning(w.message, w.category, w.filename, w.lineno)
            stamp = time.strftime("%Y%m%d_%H%M%S")
            out = Path(args.out) if args.out else Path("runs") / f"{args.algo}_s{cfg['seed']}_{stamp}"
        train(cfg, out, progress=not args.no_progress, resume=bool(args.resume), argv=argv_list,
              args={k: v for k, v in vars(args).items()})
    except (C.ConfigError, RunError) as e:
        parser.error(str(e))
    return 0


if __name__ == "__main__":
    sys.exit(main())
