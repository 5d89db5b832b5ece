"""The sweep file of ``python -m train.sweep``: its keys, parsing and checks, and the trials it defines.

``load_sweep(path)`` / ``parse_sweep(data)`` turn the YAML (format in ``train.sweep``'s docstring)
into a spec; ``build_trials(spec)`` expands it into one resolved, validated trainer config per
(algo, task, seed). Bad input is a ``SweepError`` naming the value, before anything is written.
"""

from __future__ import annotations

import copy
import hashlib
import json
import re
from pathlib import Path
from typing import Any

SWEEP_KEYS = ("name", "algos", "seeds", "tasks", "timesteps", "params", "cpus_per_trial", "eval")
EVAL_KEYS = {"episodes": 20, "seed_offset": 0}
TRIAL_ID_RE = re.compile(r"^[A-Za-z0-9_.-]+$")
# a sweep's name is the folder sweeps/<name>: one path component that cannot climb ('..') or root ('/x')
SWEEP_NAME_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,99}$")
MAX_SEEDS = 1000
MAX_TRIALS = 10_000  # algos x tasks x seeds, checked before any trial config is resolved


class SweepError(ValueError):
    """A bad sweep file, argument or sweep folder (reported before anything is written)."""


# ---------------------------------------------------------------------- the sweep file
def listify(v: Any) -> list[Any]:
    """``v`` as a list: a list or tuple as is, anything else as its only item."""
    return list(v) if isinstance(v, (list, tuple)) else [v]


def _task_name(env_kwargs: dict[str, Any]) -> str:
    parts = []
    for key in ("trajectory", "sea_state"):
        if key in env_kwargs:
            parts.append("-".join(str(x) for x in listify(env_kwargs[key])))
    digest = hashlib.sha1(json.dumps(env_kwargs, sort_keys=True, default=str).encode()).hexdigest()[:6]
    return "_".join(parts + [digest])


def _is_int(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def check_benchmark_task(task: Any, env_kwargs: dict[str, Any], where: str) -> None:
    """A ``{task: NAME}`` entry: a named task with a training mix, overrides of the agent's interface only."""
    from asv_gym.tasks import TASK_NAMES, get_task

    from .__main__ import TASK_KEEPS

    try:
        bench = get_task(task)
    except ValueError:
        raise SweepError(f"{where}.task = {task!r}: unknown task; valid: {', '.join(TASK_NAMES)}") from None
    if bench.reset_options:  # as train --task: the training vector env applies no reset options
        valid = [n for n in TASK_NAMES if not get_task(n).reset_options]
        raise SweepError(f"{where}.task = {task!r}: its reset options {dict(bench.reset_options)} are not applied "
                         f"in training, so it has no training mix; valid: {', '.join(valid)} ('line' holds the "
                         "paper's sea states)")
    bad = sorted(set(env_kwargs) - set(TASK_KEEPS))
    if bad:
        # the task fixes the conditions; the hull model is the config's env_version (params: {env_version: 2})
        raise SweepError(f"{where}.env_kwargs: {bad} cannot override task {task!r} (it fixes the conditions); "
                         f"valid: {', '.join(TASK_KEEPS)} (the agent's interface)")


def parse_sweep(data: Any, base_dir: Path | None = None) -> dict[str, Any]:
    """Check a sweep mapping and return it normalised (agents, seeds, tasks, eval filled in)."""
    from . import config as C

    if not isinstance(data, dict):
        raise SweepError(f"a sweep file must hold a mapping, got {type(data).__name__}")
    bad = set(data) - set(SWEEP_KEYS)
    if bad:
        raise SweepError(f"unknown sweep key(s) {sorted(bad)}; valid: {', '.join(SWEEP_KEYS)}")
    algos = data.get("algos")
    if isinstance(algos, list):
        algos = {a: {} for a in algos} if all(isinstance(a, str) for a in algos) else None
    if not isinstance(algos, dict) or not algos:
        raise SweepError(f"algos = {data.get('algos')!r} must be a non-empty list of algorithm names "
                         f"({', '.join(C.ALGOS)}) or a mapping name -> {{algo, config, params}}")
    agents: dict[str, dict[str, Any]] = {}
    for name, a in algos.items():
        a = {} if a is None else a
        if not isinstance(name, str) or not TRIAL_ID_RE.match(name) or "__" in name:
            raise SweepError(f"algos: name {name!r} must use letters, digits, '_', '-', '.' (no '__')")
        if not isinstance(a, dict) or set(a) - {"algo", "config", "params"}:
            raise SweepError(f"algos.{name} = {a!r} must be a mapping with keys algo, config, params")
        algo = a.get("algo", name)
        if algo not in C.ALGOS:
            raise SweepError(f"algos.{name}: algo = {algo!r}; valid: {', '.join(C.ALGOS)}")
        cfg_file = a.get("config")
        if cfg_file is not None:
            p = Path(cfg_file)
            cfg_file = str(p if p.is_absolute() or base_dir is None else (base_dir / p).resolve())
        params = a.get("params") or {}
        if not isinstance(params, dict):
            raise SweepError(f"algos.{name}.params = {params!r} must be a mapping")
        agents[name] = {"algo": algo, "config": cfg_file, "params": params}
    seeds = data.get("seeds", [0])
    if _is_int(seeds):
        if seeds < 1:
            raise SweepError(f"seeds = {seeds} must be >= 1 (a count) or a list of seeds")
        if seeds > MAX_SEEDS:
            raise SweepError(f"seeds = {seeds} must be in [1, {MAX_SEEDS}]")
        seeds = list(range(seeds))
    if isinstance(seeds, list) and len(seeds) > MAX_SEEDS:
        raise SweepError(f"seeds: {len(seeds)} seeds, more than {MAX_SEEDS}")
    if not (isinstance(seeds, list) and seeds and all(_is_int(s) and s >= 0 for s in seeds)
            and len(set(seeds)) == len(seeds)):
        raise SweepError(f"seeds = {C.short(data.get('seeds'))} must be a count or a list of distinct integers >= 0")
    tasks_in = data.get("tasks", [{}])
    if not isinstance(tasks_in, list) or not tasks_in:
        raise SweepError(f"tasks = {tasks_in!r} must be a non-empty list of {{name, env_kwargs}} mappings")
    tasks: dict[str, dict[str, Any]] = {}
    benchmarks: dict[str, str] = {}  # sweep task name -> asv_gym.tasks name, for {task: NAME} entries
    for k, t in enumerate(tasks_in):
        if not isinstance(t, dict) or set(t) - {"name", "env_kwargs", "task"}:
            raise SweepError(f"tasks[{k}] = {t!r} must be a mapping with keys name (optional) and env_kwargs, "
                             "or task (a benchmark task) with optional name and env_kwargs")
        env_kwargs = t.get("env_kwargs") or {}
        if not isinstance(env_kwargs, dict):
            raise SweepError(f"tasks[{k}].env_kwargs = {env_kwargs!r} must be a mapping")
        if "task" in t:
            check_benchmark_task(t["task"], env_kwargs, f"tasks[{k}]")
        name = t.get("name") or t.get("task") or _task_name(env_kwargs)
        if not isinstance(name, str) or not TRIAL_ID_RE.match(name) or "__" in name:
            raise SweepError(f"tasks[{k}].name = {name!r} must use letters, digits, '_', '-', '.' (no '__')")
        if name in tasks:
            raise SweepError(f"tasks[{k}]: task name {name!r} given twice")
        tasks[name] = env_kwargs
        if "task" in t:
            benchmarks[name] = t["task"]
    ts = data.get("timesteps")
    if ts is not None and not _is_int(ts) and not isinstance(ts, dict):
        raise SweepError(f"timesteps = {ts!r} must be an integer or a mapping algo name -> integer")
    if isinstance(ts, dict):
        bad = set(ts) - set(agents)
        if bad:
            raise SweepError(f"timesteps: unknown algo name(s) {sorted(bad)}; valid: {', '.join(agents)}")
    for v in (ts.values() if isinstance(ts, dict) else [ts]):
        if v is not None and not (_is_int(v) and v >= 1):
            raise SweepError(f"timesteps = {v!r} must be an integer >= 1")
    params = data.get("params") or {}
    if not isinstance(params, dict):
        raise SweepError(f"params = {params!r} must be a mapping of config overrides")
    for where, p in [("params", params)] + [(f"algos.{n}.params", a["params"]) for n, a in agents.items()]:
        owned = {"seed", "n_timesteps", "algo"} & set(p)
        if owned:
            raise SweepError(f"{where}: {sorted(owned)} are set by the sweep (seeds, timesteps, algos)")
    cpus = data.get("cpus_per_trial", 1)
    if not (_is_int(cpus) and cpus >= 1):
        raise SweepError(f"cpus_per_trial = {cpus!r} must be an integer >= 1")
    ev = {**EVAL_KEYS, **(data.get("eval") or {})}
    if set(ev) - set(EVAL_KEYS):
        raise SweepError(f"unknown eval key(s) {sorted(set(ev) - set(EVAL_KEYS))}; valid: {', '.join(EVAL_KEYS)}")
    if not (_is_int(ev["episodes"]) and ev["episodes"] >= 1 and _is_int(ev["seed_offset"]) and ev["seed_offset"] >= 0):
        raise SweepError(f"eval = {ev!r}: episodes must be an integer >= 1, seed_offset an integer >= 0")
    name = "sweep" if data.get("name") is None else data["name"]
    if not isinstance(name, str) or not SWEEP_NAME_RE.match(name):
        raise SweepError(f"name = {C.short(name)} must be one folder name of letters, digits, '_', '-', '.' "
                         "(starting with a letter or digit, at most 100 characters): the sweep is written to "
                         "sweeps/<name>")
    n_trials = len(agents) * len(tasks) * len(seeds)
    if n_trials > MAX_TRIALS:
        raise SweepError(f"{len(agents)} algos x {len(tasks)} tasks x {len(seeds)} seeds = {n_trials} trials, more "
                         f"than {MAX_TRIALS}")
    return {"name": name, "agents": agents, "seeds": seeds, "tasks": tasks, "benchmarks": benchmarks,
            "timesteps": ts, "params": params, "cpus_per_trial": cpus, "eval": ev}


def load_sweep(path: str | Path) -> dict[str, Any]:
    """Read and check a sweep file through the project's one bounded YAML reader."""
    from .config_yaml import ConfigError, load_yaml

    p = Path(path)
    try:
        data = load_yaml(p, "sweep file")
    except ConfigError as e:
        raise SweepError(str(e)) from None
    return parse_sweep(data, p.resolve().parent)


def trial_id(agent: str, task: str, seed: int) -> str:
    return f"{agent}__{task}__s{seed}"


def _dotted(params: dict[str, Any]) -> list[str]:
    return [f"{k}={json.dumps(v)}" for k, v in params.items()]  # JSON is valid YAML: resolve() parses it


def build_trials(spec: dict[str, Any]) -> list[dict[str, Any]]:
    """Every (algo, task, seed) with its resolved, validated trainer config (``train.config.resolve``)."""
    from . import config as C
    from .__main__ import task_config
    from .trainer import check_config_buildable

    trials = []
    checked: set[tuple[str, str]] = set()
    for agent, a in spec["agents"].items():
        ts = spec["timesteps"].get(agent) if isinstance(spec["timesteps"], dict) else spec["timesteps"]
        for task, env_kwargs in spec["tasks"].items():
            bench = spec.get("benchmarks", {}).get(task)  # .get: a sweep.json written before {task: NAME}
            for seed in spec["seeds"]:
                over: dict[str, Any] = {"seed": seed, "env_kwargs": copy.deepcopy(env_kwargs)}
                if ts is not None:
                    over["n_timesteps"] = ts
                try:
                    cfg = C.resolve(a["algo"], a["config"], over, _dotted(spec["params"]) + _dotted(a["params"]))
                    if bench is not None:  # python -m train --task's own step: the task's env, interface kept
                        cfg = C.validate(task_config(cfg, bench))
                    if (agent, task) not in checked:  # bad SB3 kwargs fail here, before anything is written
                        check_config_buildable(cfg)
                        checked.add((agent, task))
                except C.ConfigError as e:
                    raise SweepError(f"algo {agent!r}, task {task!r}, seed {seed}: {e}") from None
                trials.append({"id": trial_id(agent, task, seed), "agent": agent, "algo": a["algo"], "task": task,
                               "benchmark": bench, "seed": seed, "config": cfg, "eval": dict(spec["eval"])})
    return trials


__all__ = ["SweepError", "SWEEP_KEYS", "EVAL_KEYS", "TRIAL_ID_RE", "parse_sweep", "check_benchmark_task",
           "load_sweep", "trial_id", "build_trials", "listify"]
