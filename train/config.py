"""Training configuration: YAML per algorithm (rl-zoo style keys), overrides, and validation.

Everything is checked here, before any training starts: unknown keys, wrong types, unknown SB3
algorithm kwargs and bad env kwargs (the env's own validation is run) raise ``ConfigError``.
Reading and writing the YAML itself (bounded against alias bombs) is ``train.config_yaml``; its
``ConfigError``, ``load_yaml``, ``parse_override``, ``apply_override``, ``short`` are importable here too.
"""

from __future__ import annotations

import copy
import inspect
import math
import warnings
from dataclasses import fields
from pathlib import Path
from typing import Any

from sb3_contrib import TQC, RecurrentPPO
from stable_baselines3 import PPO, SAC
from stable_baselines3.common.utils import LinearSchedule
from torch import nn

from asv_gym.envs.core import RewardWeights
from asv_gym.physics.params import KayakParams
from asv_gym.policy.loader import ACTIVATIONS, MAX_LSTM_HIDDEN, MAX_LSTM_LAYERS
from asv_gym.policy.residual import check_residual

from .config_yaml import ConfigError, apply_override, clip_text, load_yaml, parse_override, short

CONFIG_DIR = Path(__file__).resolve().parent / "configs"
# ppo_lstm (sb3-contrib RecurrentPPO: memory in an LSTM) and tqc (sb3-contrib TQC: SAC with a distributional,
# truncated critic) are the two algorithms a reader tries after PPO and SAC; rl-zoo3's names
ALGOS: dict[str, type] = {"ppo": PPO, "sac": SAC, "ppo_lstm": RecurrentPPO, "tqc": TQC}
# the family an algorithm's defaults and checks follow: on-policy rollouts (ppo) or a replay buffer (sac)
FAMILY: dict[str, str] = {"ppo": "ppo", "ppo_lstm": "ppo", "sac": "sac", "tqc": "sac"}
# the SB3 policy class name each algorithm trains (flat observations)
POLICY_NAME: dict[str, str] = {"ppo": "MlpPolicy", "sac": "MlpPolicy", "ppo_lstm": "MlpLstmPolicy", "tqc": "MlpPolicy"}

# keys handled by this package (everything else must be an SB3 algorithm kwarg)
FRAMEWORK_KEYS: dict[str, Any] = {
    "algo": None, "n_timesteps": 100_000, "n_envs": 8, "policy": "MlpPolicy", "policy_kwargs": {},
    "normalize": True, "env_kwargs": {}, "eval_freq": 25_000, "eval_episodes": 10, "eval_envs": 5,
    "save_freq": 50_000, "save_interval_s": 600.0, "seed": 0, "save_replay_buffer": False, "keep_checkpoints": 0,
    "device": "cpu", "verbose": 0, "progress_interval_s": 60.0, "residual": None,
    # the hull model the run trains on (ASVTracking-v<N>, asv_gym.versions); 1 for configs that predate it
    "env_version": 1,
    # SAC only: CAPS smoothness terms {temporal, spatial, sigma} (train/caps.py); null: plain SAC
    "caps": None,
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


# keys both algorithms accept with a different meaning: a PPO habit must not silently change SAC
CROSS_MEANING: dict[str, dict[str, str]] = {
    "n_steps": {"ppo": "the rollout length per env between updates",
                "sac": "the n of n-step returns in the TD target (1 = standard SAC)"},
    "ent_coef": {"ppo": "a fixed entropy-bonus weight in the loss",
                 "sac": "the entropy temperature alpha ('auto' = learned)"},
}
# hyper-parameter ranges (lo, hi, lo_open, hi_open); schedules are checked at their start value
RANGES: dict[str, tuple[float, float, bool, bool]] = {
    "gamma": (0.0, 1.0, True, False), "gae_lambda": (0.0, 1.0, False, False),
    "learning_rate": (0.0, 1.0, True, False), "clip_range": (0.0, 10.0, True, False),
    "clip_range_vf": (0.0, math.inf, True, True), "tau": (0.0, 1.0, True, False),
    "vf_coef": (0.0, math.inf, False, True), "max_grad_norm": (0.0, math.inf, True, True),
    "target_kl": (0.0, math.inf, True, True), "n_epochs": (1, math.inf, False, True),
    "n_steps": (1, math.inf, False, True), "batch_size": (1, math.inf, False, True),
    "buffer_size": (1, math.inf, False, True), "learning_starts": (0, math.inf, False, True),
    "target_update_interval": (1, math.inf, False, True), "sde_sample_freq": (-1, math.inf, False, True),
}
NORMALIZE_RANGES: dict[str, tuple[float, float, bool, bool]] = {
    "clip_obs": (0.0, math.inf, True, True), "clip_reward": (0.0, math.inf, True, True),
    "epsilon": (0.0, 1.0, True, False), "gamma": (0.0, 1.0, True, False)}

class ConfigWarning(UserWarning):
    """A config value that is legal but probably not what was meant."""


def _in_range(v: float, rng: tuple[float, float, bool, bool]) -> bool:
    lo, hi, lo_open, hi_open = rng
    return (v > lo if lo_open else v >= lo) and (v < hi if hi_open else v <= hi)


def _range_text(rng: tuple[float, float, bool, bool]) -> str:
    lo, hi, lo_open, hi_open = rng
    return f"{'(' if lo_open else '['}{lo:g}, {hi:g}{')' if hi_open else ']'}"


def algo_class(cfg: dict[str, Any]) -> type:
    """The SB3 class that trains ``cfg``: ``ALGOS[algo]``, or ``train.caps.CapsSAC`` with ``caps``."""
    if cfg.get("caps") is not None:
        from .caps import CapsSAC

        return CapsSAC
    return ALGOS[cfg["algo"]]


def family(algo: str) -> str:
    """``"ppo"`` (rollouts: ppo, ppo_lstm) or ``"sac"`` (replay buffer: sac, tqc)."""
    return FAMILY[algo]


def algo_kwarg_defaults(algo: str) -> dict[str, Any]:
    sig = inspect.signature(ALGOS[algo].__init__)
    return {k: p.default for k, p in sig.parameters.items() if k not in _EXCLUDED_ALGO_KWARGS}


def default_config_path(algo: str) -> Path:
    return CONFIG_DIR / f"{algo}.yaml"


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
    raise ConfigError(f"{key} = {short(v)} must be a number or a schedule string like 'lin_3e-4'")


def _check_algo_kwarg(algo: str, key: str, v: Any, default: Any) -> None:
    def bad(expect: str) -> ConfigError:
        return ConfigError(f"{key} = {short(v)} ({type(v).__name__}) must be {expect} for {algo}")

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
        raise ConfigError(f"policy_kwargs.activation_fn = {short(name)}; valid: {', '.join(ACTIVATIONS)}")
    return ACTIVATIONS[key]


def build_policy_kwargs(algo: str, pk: dict[str, Any]) -> dict[str, Any]:
    out = dict(pk)
    if "activation_fn" in out:
        out["activation_fn"] = resolve_activation(out["activation_fn"])
    arch = out.get("net_arch")
    if arch is not None:
        heads = ("pi", "vf") if family(algo) == "ppo" else ("pi", "qf")
        ok = isinstance(arch, list) and all(_is_int(n) and n >= 1 for n in arch)
        if isinstance(arch, dict):
            ok = set(arch) <= set(heads) and all(isinstance(a, list) and all(_is_int(n) and n >= 1 for n in a)
                                                 for a in arch.values())
        if not ok:
            raise ConfigError(f"policy_kwargs.net_arch = {short(arch)} must be a list of layer sizes or a mapping "
                              f"with keys {heads}")
    if algo == "ppo_lstm":  # the sizes the export format holds (asv_gym.policy.loader)
        for key, hi in (("n_lstm_layers", MAX_LSTM_LAYERS), ("lstm_hidden_size", MAX_LSTM_HIDDEN)):
            if key in out and not (_is_int(out[key]) and 1 <= out[key] <= hi):
                raise ConfigError(f"policy_kwargs.{key} = {short(out[key])} must be an integer in [1, {hi}]")
        extra = out.get("lstm_kwargs")
        if extra is not None and not (isinstance(extra, dict) and set(extra) <= {"dropout", "bias"}):
            raise ConfigError(f"policy_kwargs.lstm_kwargs = {short(extra)} may set dropout and bias only")
    return out


def _check_tqc_quantiles(cfg: dict[str, Any], defaults: dict[str, Any]) -> None:
    """TQC drops its critics' top quantiles from the target: at least one must be left, or the critic
    loss is NaN and the critic silently stops learning (sb3-contrib does not check)."""
    drop = cfg.get("top_quantiles_to_drop_per_net", defaults["top_quantiles_to_drop_per_net"])
    n = cfg["policy_kwargs"].get("n_quantiles", 25)
    if not (_is_int(n) and n >= 1):
        raise ConfigError(f"policy_kwargs.n_quantiles = {short(n)} must be an integer >= 1")
    if not (_is_int(drop) and 0 <= drop < n):
        raise ConfigError(f"top_quantiles_to_drop_per_net = {short(drop)} must be an integer in [0, {n - 1}] "
                          f"(n_quantiles = {n}: at least one quantile per critic stays in the target)")


def check_env_version(version: Any) -> int:
    """``env_version`` must be one of ``asv_gym.versions.ENV_VERSIONS``."""
    from asv_gym.versions import ENV_VERSIONS

    if not (_is_int(version) and version in ENV_VERSIONS):
        raise ConfigError(f"env_version = {short(version)}; valid: {', '.join(map(str, ENV_VERSIONS))} "
                          "(the hull model of ASVTracking-v<N>)")
    return int(version)


def build_env_kwargs(env_kwargs: dict[str, Any], env_version: int = 1) -> dict[str, Any]:
    """YAML env kwargs -> constructor kwargs (``reward`` / ``params`` mappings become dataclasses).

    The hull model is ``ASVTracking-v<env_version>``'s: a ``params`` mapping overrides fields of
    ``params_for_env_version(env_version)``; v1 leaves ``params`` out unless given (``KayakParams()``
    is v1's, and a run built before ``env_version`` existed must build the same env)."""
    from asv_gym.physics.params import params_for_env_version
    from asv_gym.versions import versioned_kwargs

    version = check_env_version(env_version)
    out = dict(env_kwargs)
    for key, cls in (("reward", RewardWeights), ("params", KayakParams)):
        if isinstance(out.get(key), dict):
            names = {f.name for f in fields(cls)}
            bad = set(out[key]) - names
            if bad:
                raise ConfigError(f"env_kwargs.{key}: unknown field(s) {sorted(bad)}; valid: {sorted(names)}")
            out[key] = params_for_env_version(version, **out[key]) if key == "params" else cls(**out[key])
    if version != 1 or "params" in out:
        try:  # refuses params that are another version's hull model
            out = versioned_kwargs(version, out)
        except ValueError as e:
            raise ConfigError(f"env_kwargs.params: {e}") from None
    return out


def env_kwargs_of(cfg: dict[str, Any]) -> dict[str, Any]:
    """The constructor kwargs of ``cfg``'s env: its env kwargs on its ``env_version``'s hull model."""
    return build_env_kwargs(cfg["env_kwargs"], cfg.get("env_version", 1))


def check_env_kwargs(env_kwargs: Any, env_version: int = 1) -> None:
    if not isinstance(env_kwargs, dict):
        raise ConfigError(f"env_kwargs must be a mapping, got {short(env_kwargs)}")
    bad = set(env_kwargs) - set(ENV_KWARGS)
    if bad:
        raise ConfigError(f"unknown env_kwargs key(s) {sorted(bad)}; valid: {', '.join(ENV_KWARGS)}")
    from asv_gym.envs.vector import ASVTrackingVectorEnv

    try:  # the env's own validation (sea states, trajectories, ranges)
        ASVTrackingVectorEnv(1, **build_env_kwargs(env_kwargs, env_version)).close()
    except (ValueError, TypeError, KeyError) as e:
        raise ConfigError(f"bad env_kwargs {short(env_kwargs)}: {clip_text(str(e))}") from None


def validate(cfg: dict[str, Any]) -> dict[str, Any]:
    """Check every key and value of a resolved config; returns it (unchanged)."""
    algo = cfg.get("algo")
    if algo not in ALGOS:
        raise ConfigError(f"algo = {short(algo)}; valid: {', '.join(ALGOS)}")
    algo_defaults = algo_kwarg_defaults(algo)
    unknown = set(cfg) - set(FRAMEWORK_KEYS) - set(algo_defaults)
    if unknown:
        raise ConfigError(f"unknown config key(s) {short(sorted(map(str, unknown)))} for {algo}; valid: "
                          f"{', '.join(sorted(set(FRAMEWORK_KEYS) | set(algo_defaults)))}")
    for key, lo in (("n_timesteps", 1), ("n_envs", 1), ("eval_episodes", 1), ("eval_envs", 1), ("eval_freq", 0),
                    ("save_freq", 0), ("keep_checkpoints", 0), ("verbose", 0)):
        v = cfg[key]
        if not (_is_int(v) and v >= lo):
            raise ConfigError(f"{key} = {short(v)} must be an integer >= {lo}")
    from asv_gym.seeds import training_seed

    try:
        training_seed(cfg["seed"])
    except ValueError as e:
        raise ConfigError(f"seed: {e}") from None
    if cfg["policy"] != POLICY_NAME[algo]:
        raise ConfigError(f"policy = {short(cfg['policy'])}; {algo} trains {POLICY_NAME[algo]!r} only "
                          "(flat observations)")
    if not isinstance(cfg["policy_kwargs"], dict):
        raise ConfigError(f"policy_kwargs must be a mapping, got {short(cfg['policy_kwargs'])}")
    build_policy_kwargs(algo, cfg["policy_kwargs"])
    norm = cfg["normalize"]
    if isinstance(norm, dict):
        bad = set(norm) - set(NORMALIZE_KEYS)
        if bad:
            raise ConfigError(f"unknown normalize key(s) {sorted(bad)}; valid: {', '.join(NORMALIZE_KEYS)}")
        for k, t in NORMALIZE_KEYS.items():
            if k in norm and not (isinstance(norm[k], bool) if t is bool else _is_num(norm[k])):
                want = "true/false" if t is bool else "a number"
                raise ConfigError(f"normalize.{k} = {short(norm[k])} must be {want}")
    elif not isinstance(norm, bool):
        raise ConfigError(f"normalize = {short(norm)} must be true, false or a mapping of VecNormalize options")
    for key in ("save_replay_buffer",):
        if not isinstance(cfg[key], bool):
            raise ConfigError(f"{key} = {short(cfg[key])} must be true or false")
    check_device(cfg["device"])
    if cfg["caps"] is not None:
        from .caps import check_caps

        if algo != "sac":
            raise ConfigError(f"caps = {short(cfg['caps'])} is for sac (the CAPS actor-smoothness terms); "
                              f"drop it for {algo}")
        try:
            check_caps(cfg["caps"])
        except ValueError as e:
            raise ConfigError(str(e)) from None
    try:
        check_residual(cfg["residual"])
    except ValueError as e:
        raise ConfigError(str(e)) from None
    for key in ("save_interval_s", "progress_interval_s"):
        v = cfg[key]
        if not (_is_num(v) and v >= 0):
            raise ConfigError(f"{key} = {short(v)} must be a number of seconds >= 0 (0: off)")
    for key, v in cfg.items():
        if key in algo_defaults:
            _check_algo_kwarg(algo, key, v, algo_defaults[key])
            _check_range(key, v)
    if isinstance(norm, dict):
        for k, rng in NORMALIZE_RANGES.items():
            if k in norm and not _in_range(float(norm[k]), rng):
                raise ConfigError(f"normalize.{k} = {short(norm[k])} must be in {_range_text(rng)}")
    if family(algo) == "ppo" and cfg.get("n_steps", algo_defaults["n_steps"]) * cfg["n_envs"] < 2:
        raise ConfigError(f"n_steps * n_envs = {cfg.get('n_steps', algo_defaults['n_steps']) * cfg['n_envs']} must "
                          f"be > 1 for {algo} (advantage normalisation needs two samples)")
    if algo == "tqc":
        _check_tqc_quantiles(cfg, algo_defaults)
    if family(algo) == "sac":
        starts = cfg.get("learning_starts", algo_defaults["learning_starts"])
        final = rounded_target(cfg)[0]
        if final <= starts:
            # refused, not warned: the export of a run that never took a gradient step is an untrained
            # (random) policy that looks like a finished one; nothing useful could be written
            raise ConfigError(f"{algo.upper()} would never train: n_timesteps = {cfg['n_timesteps']} (run ends at "
                              f"{final} steps) <= learning_starts = {starts}; raise --timesteps above {starts} "
                              f"or lower -p learning_starts")
    check_env_kwargs(cfg["env_kwargs"], check_env_version(cfg["env_version"]))
    return cfg


def check_device(device: Any) -> None:
    """``device`` must be ``auto`` or a torch device string (``cpu``, ``cuda``, ``cuda:1``...)."""
    import torch

    if not isinstance(device, str):
        raise ConfigError(f"device = {short(device)} must be a string like 'cpu', 'cuda' or 'auto'")
    if device == "auto":
        return
    try:
        torch.device(device)
    except (RuntimeError, ValueError):
        raise ConfigError(f"device = {short(device)} is not a torch device; valid: 'cpu', 'cuda', 'cuda:<n>', "
                          "'mps', 'auto'") from None


def _check_range(key: str, v: Any) -> None:
    rng = RANGES.get(key)
    if rng is None or v is None:
        return
    if key in _SCHEDULE_KEYS:
        sched = parse_schedule(key, v)
        x = float(sched.start) if isinstance(sched, LinearSchedule) else float(sched)
    elif _is_num(v):
        x = float(v)
    else:
        return
    if not _in_range(x, rng):
        raise ConfigError(f"{key} = {short(v)} is out of range: must be in {_range_text(rng)}")


def rollout_size(cfg: dict[str, Any]) -> int | None:
    """Timesteps per rollout (the granularity of the step count), None when episode-based (SAC)."""
    if family(cfg["algo"]) == "ppo":
        return int(cfg.get("n_steps", algo_kwarg_defaults(cfg["algo"])["n_steps"])) * cfg["n_envs"]
    tf = cfg.get("train_freq", 1)
    if isinstance(tf, list | tuple):
        if tf[1] != "step":
            return None
        tf = tf[0]
    return int(tf) * cfg["n_envs"]


def rounded_target(cfg: dict[str, Any]) -> tuple[int, int | None]:
    """``(final step count, rollout size)``: SB3 stops after the rollout that reaches ``n_timesteps``."""
    r = rollout_size(cfg)
    n = cfg["n_timesteps"]
    return (n if r is None else -(-n // r) * r), r


def cross_meaning_warnings(algo: str, keys: set[str]) -> list[str]:
    """Messages for keys the user set that the other algorithm's shipped config uses, meaning something else
    (``n_steps`` on SAC: n-step returns, not PPO's rollout length); keys of this algorithm's own shipped
    config are its normal knobs and not warned about."""
    mine = family(algo)
    other = "sac" if mine == "ppo" else "ppo"
    own, theirs = load_yaml(default_config_path(algo)), load_yaml(default_config_path(other))
    return [f"{k} for {algo} is {m[mine]}; in {other} it is {m[other]}. Check that this is meant."
            for k, m in CROSS_MEANING.items() if k in keys and k not in own and k in theirs]


def resolve(algo: str, config_file: str | Path | None = None, overrides: dict[str, Any] | None = None,
            dotted: list[str] | None = None) -> dict[str, Any]:
    """Defaults <- YAML file (default ``train/configs/<algo>.yaml``) <- CLI overrides <- ``-p`` items."""
    if algo not in ALGOS:
        raise ConfigError(f"algo = {short(algo)}; valid: {', '.join(ALGOS)}")
    file_cfg = load_yaml(config_file or default_config_path(algo))
    if file_cfg.get("algo", algo) != algo:
        raise ConfigError(f"config file {config_file} is for algo {short(file_cfg['algo'])}, not {short(algo)}")
    cfg = copy.deepcopy(FRAMEWORK_KEYS)
    cfg["policy"] = POLICY_NAME[algo]
    cfg.update(copy.deepcopy(file_cfg))
    cfg["algo"] = algo
    for key, value in (overrides or {}).items():
        if key == "env_kwargs":
            cfg["env_kwargs"] = {**(cfg.get("env_kwargs") or {}), **value}
        else:
            cfg[key] = value
    user_keys = set(overrides or {}) | (set(file_cfg) if config_file else set())
    for item in dotted or []:
        path, value = parse_override(item)
        apply_override(cfg, path, value)
        user_keys.add(path[0])
    if cfg.get("env_kwargs") is None:
        cfg["env_kwargs"] = {}
    if cfg.get("policy_kwargs") is None:
        cfg["policy_kwargs"] = {}
    validate(cfg)
    for msg in cross_meaning_warnings(algo, user_keys):
        warnings.warn(msg, ConfigWarning, stacklevel=2)
    return cfg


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
    """VecNormalize kwargs, or None for no normalisation. ``normalize: true`` = obs only for SAC/TQC,
    obs + reward for PPO/PPO-LSTM (reward scaling helps PPO's value loss; SAC's Q targets prefer raw rewards)."""
    norm = cfg["normalize"]
    if norm is False:
        return None
    out: dict[str, Any] = {"norm_obs": True, "norm_reward": family(cfg["algo"]) == "ppo"}
    if isinstance(norm, dict):
        out.update(norm)
    if "gamma" not in out:
        out["gamma"] = float(cfg.get("gamma", 0.99))
    return out
