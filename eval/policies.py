"""Policies to evaluate: the classical baselines, the shipped agents, or exported policy folders.

A policy is anything with SB3's ``predict(obs, state=None, episode_start=None,
deterministic=True) -> (action, state)`` on batches ``(N, d)``. ``PolicySpec`` says how to
build one for an env and which env interface (``action_mode``, observation preview) it
was made for.
"""

from __future__ import annotations

import importlib.util
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path
from typing import Any, Protocol

import numpy as np

BASELINE_POLICIES = ("lyapunov", "los_pid", "mpc")
# shipped agents (train/pretrained/<name>; train/pretrained/README.md): ppo = residual PPO on LOS-PID,
# ppo_direct = PPO steering on its own, sac, ppo_hover = residual PPO for the hover task (rudder + thrust);
# ppo_v2 / sac_v2 = residual PPO / CAPS-SAC on LOS-PID, tuned, trained on ASVTracking-v2 (the median seed of five;
# python -m eval --env-version 2 runs them)
# ppo_lstm_v2 / tqc_v2 = residual RecurrentPPO / TQC (sb3-contrib) on LOS-PID, on ASVTracking-v2 (median seed)
AGENT_POLICIES = ("ppo", "ppo_direct", "sac", "ppo_hover", "ppo_v2", "sac_v2", "ppo_lstm_v2", "tqc_v2")
# sampling planners on the env's own simulator (baselines/oracle.py): they read the env's state, so a
# rollout must call them with the observation of the env they were built with. ``oracle`` is
# clairvoyant (the bound of a task), ``mppi`` its realisable variant; neither is a default policy
PLANNER_POLICIES = ("oracle", "mppi")
POLICY_NAMES = BASELINE_POLICIES + AGENT_POLICIES + PLANNER_POLICIES
# env kwargs that define the policy's interface (action and observation spaces); the task
# itself (sea, trajectory, dynamics, episode length) is the benchmark's, equal for all
INTERFACE_KEYS = ("action_mode", "n_preview", "preview_dt_s", "reference_timing", "observation_memory")
# env kwargs of a training run that the evaluation sets itself
EVAL_OWNED_KEYS = ("sea_state", "trajectory", "episode_s", "max_episode_steps", "wave_direction_rad", "reward")


class Policy(Protocol):
    def predict(self, observation: np.ndarray, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]: ...


class PolicyError(ValueError):
    """A bad policy argument: unknown name, missing or corrupt export, wrong spaces."""


@dataclass
class PolicySpec:
    """How to build policy ``name`` for an env, and the env interface it needs.

    The specs made here pickle (their factories are ``functools.partial`` of module functions), so
    ``evaluate(..., workers=N)`` can send them to its worker processes (``eval.jobs``).
    """

    name: str
    factory: Callable[[Any], Policy]
    env_kwargs: dict[str, Any] = field(default_factory=lambda: {"action_mode": "rudder"})
    source: str = ""
    info: dict[str, Any] = field(default_factory=dict)

    def build(self, env: Any) -> Policy:
        return self.factory(env)


def same_policy(policy: Policy, env: Any) -> Policy:
    """``policy`` itself, whatever the env (an exported agent's factory)."""
    return policy


def pretrained_dir(name: str) -> Path:
    """``train/pretrained/<name>`` of the installed ``train`` package (no import of it)."""
    spec = importlib.util.find_spec("train")
    if spec is None or not spec.submodule_search_locations:
        raise PolicyError(f"policy {name!r} needs the 'train' package (train/pretrained/{name}), "
                          "which is not importable")
    return Path(next(iter(spec.submodule_search_locations))) / "pretrained" / name


def make_baseline(name: str, env: Any) -> Policy:
    """``baselines.make(name, env)``."""
    try:
        import baselines
    except ImportError as e:
        raise PolicyError(f"policy {name!r} needs the 'baselines' package: {e}") from None
    return baselines.make(name, env)


def baseline_spec(name: str) -> PolicySpec:
    return PolicySpec(name, partial(make_baseline, name), {"action_mode": "rudder"}, source=name,
                      info={"kind": "baseline"})


def planner_spec(name: str) -> PolicySpec:
    """``oracle`` / ``mppi``: adapt to any task like a baseline (``kind`` "planner"); ``clairvoyant``
    says whether it knows the episode's future (the report marks such a policy as a bound)."""
    return PolicySpec(name, partial(make_baseline, name), {"action_mode": "rudder"}, source=name,
                      info={"kind": "planner", "clairvoyant": name == "oracle"})


# how each shipped agent is trained (its exact command, seeds and overrides: train/pretrained/README.md)
AGENT_TRAINING = {"ppo": "--algo ppo", "ppo_direct": "--algo ppo", "sac": "--algo sac", "ppo_hover": "--algo ppo",
                  **{f"{a}_v2": f"--algo {a} --config train/configs/{a}_residual_v2.yaml"
                     for a in ("ppo", "sac", "ppo_lstm", "tqc")}}


def _missing_agent_message(name: str, where: Path) -> str:
    return (f"default policy {name!r} is not available: {where} holds no exported policy "
            f"(policy.json + policy.safetensors). Train and export it (train/pretrained/README.md has the "
            f"exact commands):\n"
            f"    python -m train {AGENT_TRAINING.get(name, '--algo ppo')} --out runs/{name}\n"
            f"    python -m train.export runs/{name} --out train/pretrained/{name}\n"
            f"or evaluate the baselines only: python -m eval --policies lyapunov los_pid")


def residual_policy(agent: Policy, env: Any, residual: dict[str, Any]) -> Policy:
    """``agent`` as a correction of the classical base ``residual["base"]`` built for ``env``.

    The composition is ``asv_gym.policy.residual``'s; the base is built here because ``asv_gym``
    may not import ``baselines`` (one-way package graph) and ``eval`` may.
    """
    from asv_gym.policy.residual import ResidualPolicy, check_residual

    r = check_residual(residual)
    assert r is not None
    return ResidualPolicy(agent, make_baseline(r["base"], env), r["scale"])


def exported_spec(path: str | Path, name: str | None = None) -> PolicySpec:
    """Load an exported policy folder (``asv_gym.policy.load_policy``); errors -> ``PolicyError``."""
    try:
        from asv_gym.policy.loader import load_policy
    except ImportError as e:
        raise PolicyError(f"loading exported policy {str(path)!r} needs torch and safetensors: {e}") from None
    from asv_gym.envs.core import ACTION_MODES
    from asv_gym.envs.vector import ASVTrackingVectorEnv

    try:
        policy = load_policy(path)
    except ValueError as e:  # PolicyFileError is a ValueError
        raise PolicyError(f"cannot load policy {str(path)!r}: {e}") from None
    meta = policy.meta
    trained = meta.get("env_kwargs") or {}
    if not isinstance(trained, dict):
        raise PolicyError(f"policy {str(path)!r}: env_kwargs in policy.json is not a mapping")
    iface = {k: trained[k] for k in INTERFACE_KEYS if k in trained}
    iface.setdefault("action_mode", "rudder")
    if iface["action_mode"] not in ACTION_MODES:
        raise PolicyError(f"policy {str(path)!r}: unknown action_mode {iface['action_mode']!r} in policy.json; "
                          f"valid: {', '.join(ACTION_MODES)}")
    try:  # the spaces must match the env it will run in; a bad value or type in policy.json is the file's fault
        env = ASVTrackingVectorEnv(1, **iface)
        policy.check_env(env)
        env.close()
    except (ValueError, TypeError) as e:
        raise PolicyError(f"policy {str(path)!r} does not fit ASVTracking-v1 with {iface}: {e}") from None
    ignored = {k: v for k, v in trained.items() if k not in INTERFACE_KEYS and k not in EVAL_OWNED_KEYS}
    from asv_gym.policy.residual import check_residual

    try:
        residual = check_residual(meta.get("residual"))
    except ValueError as e:
        raise PolicyError(f"policy {str(path)!r}: {e} in policy.json") from None
    info = {"kind": "exported", "algo": meta.get("algo"), "env_version": policy.env_version,
            "tensors_sha256": meta.get("tensors_sha256"),
            "num_timesteps": (meta.get("training") or {}).get("num_timesteps"),
            "trained_env_kwargs": trained, "ignored_env_kwargs": ignored}
    if residual is not None:  # the agent corrects a classical law: rebuild the same composition
        info["residual"] = residual
        return PolicySpec(name or Path(path).name, partial(residual_policy, policy, residual=residual), iface,
                          source=str(path), info=info)
    return PolicySpec(name or Path(path).name, partial(same_policy, policy), iface, source=str(path), info=info)


RUN_EXPORTS = ("export_best", "export")  # python -m train.export's default output, then the trainer's own


def run_folder_spec(run: Path, name: str) -> PolicySpec:
    """A training run folder: its ``export_best/`` (best validation model, made by ``python -m train.export``)
    or else ``export/`` (final model, written by the trainer); without either, say how to export."""
    for sub in RUN_EXPORTS:
        if (run / sub / "policy.json").is_file():
            import sys

            print(f"python -m eval: {run} is a training run; evaluating its {sub}/ "
                  f"({'best validation' if sub == 'export_best' else 'final'} model)", file=sys.stderr)
            spec = exported_spec(run / sub, name)
            spec.info["run_folder"] = str(run)
            return spec
    raise PolicyError(f"{str(run)!r} is a training run folder without an exported policy ({' or '.join(RUN_EXPORTS)}"
                      f"/policy.json). Export it first: python -m train.export {run}  (writes {run}/export_best), "
                      f"then pass {run}/export_best or {run}")


def resolve_policy(arg: str) -> PolicySpec:
    """A policy name (``lyapunov``, ``los_pid``, ``mpc``, ``ppo``, ``sac``) or an exported policy folder."""
    if arg in BASELINE_POLICIES:
        return baseline_spec(arg)
    if arg in PLANNER_POLICIES:
        return planner_spec(arg)
    if arg in AGENT_POLICIES:
        where = pretrained_dir(arg)
        if not (where / "policy.json").is_file():
            raise PolicyError(_missing_agent_message(arg, where))
        spec = exported_spec(where, arg)
        spec.source = f"train/pretrained/{arg}"
        return spec
    p = Path(arg)
    if p.is_dir() and not (p / "policy.json").exists() and (p / "config.yaml").is_file():
        return run_folder_spec(p, arg)
    if p.exists():
        return exported_spec(p, arg)
    raise PolicyError(f"unknown policy {arg!r}; valid: {', '.join(POLICY_NAMES)}, or the path of an exported "
                      "policy folder (policy.json + policy.safetensors)")


__all__ = ["PolicySpec", "PolicyError", "Policy", "resolve_policy", "baseline_spec", "exported_spec",
           "make_baseline", "residual_policy", "planner_spec", "POLICY_NAMES", "BASELINE_POLICIES", "AGENT_POLICIES",
           "PLANNER_POLICIES", "INTERFACE_KEYS"]
