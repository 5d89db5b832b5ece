"""Training configuration: YAML per algorithm (rl-zoo style keys), overrides, and validation.

Everything is checked here, before any training starts: unknown keys, wrong types, unknown SB3
algorithm kwargs and bad env kwargs (the env's own validation is run) raise ``ConfigError``.
"""

from __future__ import annotations

import copy
import inspect
import math
from dataclasses import fields
from pathlib import Path
from typing import Any

import yaml
from stable_baselines3 import PPO, SAC
from stable_baselines3.common.utils import LinearSchedule
from torch import nn

from asv_gym.envs.core import RewardWeights
from asv_gym.physics.params import KayakParams

CONFIG_DIR = Path(__file__).resolve().parent / "configs"
ALGOS: dict[str, type] = {"ppo": PPO, "sac": SAC}

# keys handled by this package (everything else must be an SB3 algorithm kwarg)
FRAMEWORK_KEYS: dict[str, Any] = {
    "algo": None, "n_timesteps": 100_000, "n_envs": 8, "policy": "MlpPolicy", "policy_kwargs": {},
    "normalize": True, "env_kwargs": {}, "eval_freq": 25_000, "eval_episodes": 10, "eval_envs": 5,
    "save_freq": 50_000, "seed": 0, "save_replay_buffer": False, "keep_checkpoints": 0, "device": "cpu",
    "verbose": 0,
}
# SB3 kwargs that need Python objects (not expressible in YAML) or that this package sets itself
_EXCLUDED_ALGO_KWARGS = {"self", "policy", "env", "policy_kwargs", "seed", "tensorboard_log", "verbose", "device",
                         "_init_setup_model", "action_noise", "replay_buffer_class", "rollout_buffer_class"}
_SCHEDULE_KEYS = {"learning_rate", "clip_range", "clip_range_vf"}


def _env_kwarg_names() -> tuple[str, ...]:
    # from the env's signature, so kwargs the env gains (e.g. reference_timing) are accepted
    from asv_gym.envs.vector import ASVTrackingVectorEnv

    skip = {"self", "num_envs", "autoreset_mode", "render_mode"}
    return tuple(k for k in inspect.signature(ASVTrackingVectorEnv.__init__).parameters if k not in skip)


ENV_KWARGS = _env_kwarg_names()
NORMALIZE_KEYS = {"norm_obs": bool, "norm_reward": bool, "clip_obs": float, "clip_reward": float,
                  "epsilon": float, "gamma": float}
ACTIVATIONS: dict[str, type[nn.Module]] = {"tanh": nn.Tanh, "relu": nn.ReLU, "elu": nn.ELU,
                                           "leaky_relu": nn.LeakyReLU, "silu": nn.SiLU, "gelu": nn.GELU}


class ConfigError(ValueError):
    """A bad configuration key or value (reported before training starts)."""


def algo_kwarg_defaults(algo: str) -> dict[str, Any]:
    sig = inspect.signature(ALGOS[algo].__init__)
    return {k: p.default for k, p in sig.parameters.items() if k not in _EXCLUDED_ALGO_KWARGS}


def default_config_path(algo: str) -> Path:
    return CONFIG_DIR / f"{algo}.yaml"


def load_yaml(path: str | Path) -> dict[str, Any]:
    try:
        data = yaml.safe_load(Path(path).read_text())
    except FileNotFoundError:
        raise ConfigError(f"config file {path} not found") from None
    except yaml.YAMLError as e:
        raise ConfigError(f"config file {path} is not valid YAML: {e}") from None
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError(f"config file {path} must hold a mapping of keys, got {type(data).__name__}")
    return data


def parse_override(item: str) -> tuple[list[str], Any]:
    """``key=value`` or ``a.b=value`` (nested); the value is parsed as YAML."""
    if "=" not in item:
        raise ConfigError(f"override {item!r} must look like key=value")
    key, raw = item.split("=", 1)
    key = key.strip()
    if not key or any(not part for part in key.split(".")):
        raise ConfigError(f"override {item!r} has an empty key")
    try:
        value = yaml.safe_load(raw)
    except yaml.YAMLError as e:
        raise ConfigError(f"override {item!r}: value is not valid YAML: {e}") from None
    return key.split("."), value


def apply_override(cfg: dict[str, Any], path: list[str], value: Any) -> None:
    node = cfg
    for part in path[:-1]:
        nxt = node.get(part)
        if nxt is None:
            nxt = node[part] = {}
        if not isinstance(nxt, dict):
            raise ConfigError(f"override {'.'.join(path)}: {part!r} is not a mapping")
        node = nxt
    node[path[-1]] = value


def _is_int(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _is_num(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(float(v))


def parse_schedule(key: str, v: Any) -> float | LinearSchedule:
    """A float, or ``lin_<start>`` (linear decay to 0 over training, rl-zoo convention)."""
    if _is_num(v):
        return float(v)
    if isinstance(v, str) and v.startswith("lin_"):
        try:
            return LinearSchedule(float(v[4:]), 0.0, 1.0)
        except ValueError:
            pass
    raise ConfigError(f"{key} = {v!r} must be a number or a schedule string like 'lin_3e-4'")


def _check_algo_kwarg(algo: str, key: str, v: Any, default: Any) -> None:
    def bad(expect: str) -> ConfigError:
        return ConfigError(f"{key} = {v!r} ({type(v).__name__}) must be {expect} for {algo}")

    if key in _SCHEDULE_KEYS:
        if v is None and default is None:
            return
        parse_schedule(key, v)
    elif key == "train_freq":
        ok = (_is_int(v) and v >= 1) or (isinstance(v, list) and len(v) == 2 and _is_int(v[0]) and v[0] >= 1
                                          and v[1] in ("step", "episode"))
        if not ok:
            raise bad("an integer >= 1 or [n, 'step'|'episode']")
    elif key in ("ent_coef", "target_entropy") and isinstance(default, str):
        if not (_is_num(v) or (isinstance(v, str) and (v == "auto" or v.startswith("auto_")))):
            raise bad("a number, 'auto' or 'auto_<init>'")
    elif isinstance(default, bool):
        if not isinstance(v, bool):
            raise bad("true or false")
    elif _is_int(default):
        if not _is_int(v):
            raise bad("an integer")
    elif isinstance(default, float):
        if not _is_num(v):
            raise bad("a number")
    elif default is None:
        if key.endswith("_kwargs"):
            if v is not None and not isinstance(v, dict):
                raise bad("a mapping")
        elif v is not None and not _is_num(v):
            raise bad("a number or null")


def resolve_activation(name: Any) -> type[nn.Module]:
    key = str(name).lower().replace("nn.", "").replace("torch.", "")
    if key not in ACTIVATIONS:
        raise ConfigError(f"policy_kwargs.activation_fn = {name!r}; valid: {', '.join(ACTIVATIONS)}")
    return ACTIVATIONS[key]


def build_policy_kwargs(algo: str, pk: dict[str, Any]) -> dict[str, Any]:
    out = dict(pk)
    if "activation_fn" in out:
        out["activation_fn"] = resolve_activation(out["activation_fn"])
    arch = out.get("net_arch")
    if arch is not None:
        heads = ("pi", "vf") if algo == "ppo" else ("pi", "qf")
        ok = isinstance(arch, list) and all(_is_int(n) and n >= 1 for n in arch)
        if isinstance(arch, dict):
            ok = set(arch) <= set(heads) and all(isinstance(a, list) and all(_is_int(n) and n >= 1 for n in a)
                                                 for a in arch.values())
        if not ok:
            raise ConfigError(f"policy_kwargs.net_arch = {arch!r} must be a list of layer sizes or a mapping "
                              f"with keys {heads}")
    return out


def build_env_kwargs(env_kwargs: dict[str, Any]) -> dict[str, Any]:
    """YAML env kwargs -> constructor kwargs (``reward`` / ``params`` mappings become dataclasses)."""
    out = dict(env_kwargs)
    for key, cls in (("reward", RewardWeights), ("params", KayakParams)):
        if isinstance(out.get(key), dict):
            names = {f.name for f in fields(cls)}
            bad = set(out[key]) - names
            if bad:
                raise ConfigError(f"env_kwargs.{key}: unknown field(s) {sorted(bad)}; valid: {sorted(names)}")
            out[key] = cls(**out[key])
    return out


def check_env_kwargs(env_kwargs: Any) -> None:
    if not isinstance(env_kwargs, dict):
        raise ConfigError(f"env_kwargs must be a mapping, got {env_kwargs!r}")
    bad = set(env_kwargs) - set(ENV_KWARGS)
    if bad:
        raise ConfigError(f"unknown env_kwargs key(s) {sorted(bad)}; valid: {', '.join(ENV_KWARGS)}")
    from asv_gym.envs.vector import ASVTrackingVectorEnv

    try:  # the env's own validation (sea states, trajectories, ranges)
        ASVTrackingVectorEnv(1, **build_env_kwargs(env_kwargs)).close()
    except (ValueError, TypeError, KeyError) as e:
        raise ConfigError(f"bad env_kwargs {env_kwargs!r}: {e}") from None


def validate(cfg: dict[str, Any]) -> dict[str, Any]:
    """Check every key and value of a resolved config; returns it (unchanged)."""
    algo = cfg.get("algo")
    if algo not in ALGOS:
        raise ConfigError(f"algo = {algo!r}; valid: {', '.join(ALGOS)}")
    algo_defaults = algo_kwarg_defaults(algo)
    unknown = set(cfg) - set(FRAMEWORK_KEYS) - set(algo_defaults)
    if unknown:
        raise ConfigError(f"unknown config key(s) {sorted(unknown)} for {algo}; valid: "
                          f"{', '.join(sorted(set(FRAMEWORK_KEYS) | set(algo_defaults)))}")
    for key, lo in (("n_timesteps", 1), ("n_envs", 1), ("eval_episodes", 1), ("eval_envs", 1), ("eval_freq", 0),
                    ("save_freq", 0), ("keep_checkpoints", 0), ("verbose", 0)):
        v = cfg[key]
        if not (_is_int(v) and v >= lo):
            raise ConfigError(f"{key} = {v!r} must be an integer >= {lo}")
    from asv_gym.seeds import training_seed

    try:
        training_seed(cfg["seed"])
    except ValueError as e:
        raise ConfigError(f"seed: {e}") from None
    if cfg["policy"] != "MlpPolicy":
        raise ConfigError(f"policy = {cfg['policy']!r}; only 'MlpPolicy' is supported (flat observations)")
    if not isinstance(cfg["policy_kwargs"], dict):
        raise ConfigError(f"policy_kwargs must be a mapping, got {cfg['policy_kwargs']!r}")
    build_policy_kwargs(algo, cfg["policy_kwargs"])
    norm = cfg["normalize"]
    if isinstance(norm, dict):
        bad = set(norm) - set(NORMALIZE_KEYS)
        if bad:
            raise ConfigError(f"unknown normalize key(s) {sorted(bad)}; valid: {', '.join(NORMALIZE_KEYS)}")
        for k, t in NORMALIZE_KEYS.items():
            if k in norm and not (isinstance(norm[k], bool) if t is bool else _is_num(norm[k])):
                raise ConfigError(f"normalize.{k} = {norm[k]!r} must be {'true/false' if t is bool else 'a number'}")
    elif not isinstance(norm, bool):
        raise ConfigError(f"normalize = {norm!r} must be true, false or a mapping of VecNormalize options")
    for key in ("save_replay_buffer",):
        if not isinstance(cfg[key], bool):
            raise ConfigError(f"{key} = {cfg[key]!r} must be true or false")
    if not isinstance(cfg["device"], str):
        raise ConfigError(f"device = {cfg['device']!r} must be a string like 'cpu'")
    for key, v in cfg.items():
        if key in algo_defaults:
            _check_algo_kwarg(algo, key, v, algo_defaults[key])
    check_env_kwargs(cfg["env_kwargs"])
    return cfg


def resolve(algo: str, config_file: str | Path | None = None, overrides: dict[str, Any] | None = None,
            dotted: list[str] | None = None) -> dict[str, Any]:
    """Defaults <- YAML file (default ``train/configs/<algo>.yaml``) <- CLI overrides <- ``-p`` items."""
    if algo not in ALGOS:
        raise ConfigError(f"algo = {algo!r}; valid: {', '.join(ALGOS)}")
    file_cfg = load_yaml(config_file or default_config_path(algo))
    if file_cfg.get("algo", algo) != algo:
        raise ConfigError(f"config file {config_file} is for algo {file_cfg['algo']!r}, not {algo!r}")
    cfg = copy.deepcopy(FRAMEWORK_KEYS)
    cfg.update(copy.deepcopy(file_cfg))
    cfg["algo"] = algo
    for key, value in (overrides or {}).items():
        if key == "env_kwargs":
            cfg["env_kwargs"] = {**(cfg.get("env_kwargs") or {}), **value}
        else:
            cfg[key] = value
    for item in dotted or []:
        path, value = parse_override(item)
        apply_override(cfg, path, value)
    if cfg.get("env_kwargs") is None:
        cfg["env_kwargs"] = {}
    if cfg.get("policy_kwargs") is None:
        cfg["policy_kwargs"] = {}
    return validate(cfg)


def algo_kwargs(cfg: dict[str, Any]) -> dict[str, Any]:
    """The SB3 constructor kwargs of a validated config (schedules parsed, lists -> tuples)."""
    defaults = algo_kwarg_defaults(cfg["algo"])
    out: dict[str, Any] = {}
    for key, v in cfg.items():
        if key not in defaults:
            continue
        if key in _SCHEDULE_KEYS and v is not None:
            v = parse_schedule(key, v)
        elif key == "train_freq" and isinstance(v, list):
            v = tuple(v)
        out[key] = v
    return out


def normalize_kwargs(cfg: dict[str, Any]) -> dict[str, Any] | None:
    """VecNormalize kwargs, or None for no normalisation. ``normalize: true`` = obs only for SAC,
    obs + reward for PPO (reward scaling helps PPO's value loss; SAC's Q targets prefer raw rewards)."""
    norm = cfg["normalize"]
    if norm is False:
        return None
    out: dict[str, Any] = {"norm_obs": True, "norm_reward": cfg["algo"] == "ppo"}
    if isinstance(norm, dict):
        out.update(norm)
    if "gamma" not in out:
        out["gamma"] = float(cfg.get("gamma", 0.99))
    return out


def dump_yaml(data: Any, path: str | Path) -> None:
    from .io import atomic_write_text

    atomic_write_text(path, yaml.safe_dump(data, sort_keys=False))
