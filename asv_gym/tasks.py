"""Named benchmark tasks: frozen env kwargs plus the evaluation protocol that goes with them.

A task is what a paper cites: "``line`` task of asv-gym 0.3.0". It fixes every env keyword
argument that defines the problem (sea states, trajectories, disturbances, sensors, action
mode, timing), the episodes (count, length, held-out seeds ``asv_gym.seeds.test_seeds``) and
which error the headline metric uses. ``python -m eval --tasks NAME ...`` runs them;
``tests/asv_gym/test_tasks.py`` pins every definition, so a change is a visible, versioned act.

======================= ===========================================================================
task                    what it measures
======================= ===========================================================================
``paper``               the paper's sec. V.A simulation: straight line, start 10 m off and 10 deg
                        out, rudder only, in the paper's sea (literal 0.8 m / 0.5 Hz) and its
                        physically consistent reading (``paper_consistent``)
``line``                straight-line tracking in sea states 2-5 (ideal sensors, no current/wind)
``curves``              circle, figure-8 and a seeded random path in sea states 2-5
``realistic``           what a modern research ASV meets: spectral sea (codes 3-5), a 0.1-0.5 m/s
                        current, the sea's own wind, actuator non-idealities (steering offset,
                        deadband, thrust loss) and RTK-grade GNSS with compass and IMU (EKF)
``paper_platform``      ``realistic`` with the paper's NEO-7-grade GPS (2.5 m CEP): the headline
                        error is the *control* error (estimate vs reference), because the true
                        error is dominated by navigation error that no controller can remove
``hover``               station keeping over a moving AUV (the paper's motivating mission):
                        rudder + thrust, clock timing, sea states 2-4
======================= ===========================================================================

Steady state (``STEADY_STATE_AFTER_S``): the samples after a fixed 30 s. A fixed window gives
every policy the same samples of every episode (a paired comparison), and 30 s covers the
convergence of every classical baseline from the start distribution (offsets up to 5 m, 30 deg;
10 m in ``paper``). The alternative rule (after the first time |e| stays below 1 m) would let a
policy that converges late be judged on a shorter window, and is undefined in rough seas where
the error never stays below 1 m; the convergence time is reported separately instead.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import gymnasium as gym
from gymnasium.vector import VectorWrapper

STEADY_STATE_AFTER_S = 30.0
ERRORS = ("true", "control")  # which error a task's headline metric uses


@dataclass(frozen=True)
class Task:
    """One benchmark task (see the module docstring). ``env_kwargs`` exclude the sea state and
    trajectory, which the evaluation loops over (one vector env per combination)."""

    name: str
    description: str
    sea_states: tuple[Any, ...]
    trajectories: tuple[str, ...]
    env_kwargs: MappingProxyType
    episodes: int = 20
    episode_s: float = 120.0
    seed_offset: int = 0
    reset_options: MappingProxyType = field(default_factory=lambda: MappingProxyType({}))
    headline_error: str = "true"
    steady_state_after_s: float = STEADY_STATE_AFTER_S

    def __post_init__(self) -> None:
        if self.headline_error not in ERRORS:
            raise ValueError(f"task {self.name!r}: headline_error {self.headline_error!r}; valid: {', '.join(ERRORS)}")
        if not (self.sea_states and self.trajectories and self.episodes >= 1 and self.episode_s > 0):
            raise ValueError(f"task {self.name!r}: needs sea states, trajectories, episodes >= 1 and episode_s > 0")

    def __hash__(self) -> int:  # the mapping fields are unhashable; a task is identified by its name
        return hash(self.name)

    @property
    def action_mode(self) -> str:
        return str(self.env_kwargs.get("action_mode", "rudder"))

    def kwargs(self) -> dict[str, Any]:
        """Plain-dict env kwargs (a fresh copy: nested dicts too)."""
        return {k: (dict(v) if isinstance(v, (dict, MappingProxyType)) else v) for k, v in self.env_kwargs.items()}

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description (results.json records it)."""
        def plain(v: Any) -> Any:
            if isinstance(v, (dict, MappingProxyType)):
                return {k: plain(x) for k, x in v.items()}
            if isinstance(v, tuple):
                return [plain(x) for x in v]
            return v

        return {"name": self.name, "description": self.description, "sea_states": list(self.sea_states),
                "trajectories": list(self.trajectories), "env_kwargs": plain(self.env_kwargs),
                "episodes": self.episodes, "episode_s": self.episode_s, "seed_offset": self.seed_offset,
                "reset_options": plain(self.reset_options), "headline_error": self.headline_error,
                "steady_state_after_s": self.steady_state_after_s}


def _task(name: str, description: str, sea_states: tuple, trajectories: tuple, env_kwargs: dict[str, Any],
          **kw: Any) -> Task:
    frozen = {k: (MappingProxyType(dict(v)) if isinstance(v, dict) else v) for k, v in env_kwargs.items()}
    if "reset_options" in kw:
        kw["reset_options"] = MappingProxyType(dict(kw["reset_options"]))
    return Task(name, description, tuple(sea_states), tuple(trajectories), MappingProxyType(frozen), **kw)


# actuator non-idealities of a small electric thruster on a servo-steered mount: a mounting offset of
# up to 3 deg, a servo deadband up to 1 deg, up to 20 % thrust lost to fouling or a weak battery
REALISTIC_FAULTS = {"steering_offset_rad": (-0.05, 0.05), "deadband_rad": (0.0, 0.017), "thrust_loss": (0.0, 0.2)}
REALISTIC = {"action_mode": "rudder", "wave_model": "spectral", "current_m_s": (0.1, 0.5), "wind_m_s": "sea",
             "actuator_faults": REALISTIC_FAULTS, "sensors": "rtk"}

TASKS: dict[str, Task] = {t.name: t for t in (
    _task("paper", "the paper's sec. V.A scenario: line, 10 m / 10 deg start, rudder only, the paper's sea",
          ("paper", "paper_consistent"), ("line",), {"action_mode": "rudder"},
          reset_options={"scenario": "paper"}),
    _task("line", "straight line in sea states 2-5, ideal sensors", (2, 3, 4, 5), ("line",),
          {"action_mode": "rudder"}),
    _task("curves", "circle, figure-8 and random paths in sea states 2-5, ideal sensors", (2, 3, 4, 5),
          ("circle", "figure8", "random"), {"action_mode": "rudder"}),
    _task("realistic", "spectral sea 3-5, current, wind, actuator faults, RTK GNSS + compass + IMU",
          (3, 4, 5), ("line", "random"), REALISTIC),
    _task("paper_platform", "realistic with the paper's NEO-7 GPS; headline on the control error",
          (3, 4, 5), ("line", "random"), {**REALISTIC, "sensors": "paper"}, headline_error="control"),
    _task("hover", "station keeping over a moving AUV: rudder + thrust, clock timing, sea states 2-4",
          (2, 3, 4), ("hover",), {"action_mode": "rudder_thrust", "reference_timing": "clock"}),
)}
TASK_NAMES: tuple[str, ...] = tuple(TASKS)


def get_task(name: str) -> Task:
    """The task of that name; ``ValueError`` naming the valid ones otherwise."""
    if not isinstance(name, str) or name not in TASKS:
        raise ValueError(f"unknown task {name!r}; valid: {', '.join(TASK_NAMES)}")
    return TASKS[name]


# ---------------------------------------------------------------------------- tasks as env ids
ENV_VERSION = 1  # the default version of a task id (ASVTracking-v1's dynamics, which eval and training use)
# every version registered: asv_gym/<Task>-v1, -v2 and -v3 (asv_gym/versions.py)
from .versions import ENV_VERSIONS  # noqa: E402

NAMESPACE = "asv_gym"


def task_env_id(name: str, version: int = ENV_VERSION) -> str:
    """``"realistic"`` -> ``"asv_gym/Realistic-v1"``, ``"paper_platform"`` -> ``"asv_gym/PaperPlatform-v1"``;
    ``version=2`` -> ``"asv_gym/Realistic-v2"``."""
    if version not in ENV_VERSIONS:
        raise ValueError(f"unknown env version {version!r}; known: {ENV_VERSIONS}")
    return f"{NAMESPACE}/{''.join(w.capitalize() for w in get_task(name).name.split('_'))}-v{version}"


def task_make_kwargs(name: str, **overrides: Any) -> dict[str, Any]:
    """The env kwargs of the whole task: every sea state and trajectory, drawn per episode as the
    task's training mix, the task's episode length and its env kwargs; ``overrides`` win."""
    task = get_task(name)
    kw: dict[str, Any] = {"sea_state": list(task.sea_states), "trajectory": list(task.trajectories),
                          "episode_s": task.episode_s, **task.kwargs()}
    kw.update(overrides)
    return kw


def _merged(defaults: dict[str, Any], options: Any) -> Any:
    """The task's reset options under the caller's own (a non-dict is left to the env's check)."""
    if options is not None and not isinstance(options, dict):
        return options
    return {**defaults, **(options or {})}


class TaskResetOptions(gym.Wrapper):
    """Applies a task's reset options (``paper``: the sec. V.A start) at every reset."""

    def __init__(self, env: gym.Env, defaults: dict[str, Any]) -> None:
        super().__init__(env)
        self.defaults = dict(defaults)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        return self.env.reset(seed=seed, options=_merged(self.defaults, options))


class TaskResetOptionsVector(VectorWrapper):
    """``TaskResetOptions`` for the native vector env."""

    def __init__(self, env: Any, defaults: dict[str, Any]) -> None:
        super().__init__(env)
        self.defaults = dict(defaults)

    def reset(self, *, seed: Any = None, options: dict | None = None):
        return self.env.reset(seed=seed, options=_merged(self.defaults, options))


def make_task_env(task: str, version: int = ENV_VERSION, **overrides: Any) -> gym.Env:
    """Entry point of the task env ids (``gym.make("asv_gym/Line-v1")``): an ``ASVTrackingEnv``
    built from ``task_make_kwargs``; a task with reset options (``paper``) applies them at every
    reset, under the options a caller passes."""
    from .envs import ASVTrackingEnv
    from .versions import versioned_kwargs

    env = ASVTrackingEnv(**versioned_kwargs(version, task_make_kwargs(task, **overrides)))
    options = dict(get_task(task).reset_options)
    return TaskResetOptions(env, options) if options else env


def make_task_vector_env(task: str, num_envs: int = 1, version: int = ENV_VERSION, **overrides: Any) -> Any:
    """Vector entry point of the task env ids (``gym.make_vec("asv_gym/Line-v1", num_envs=16)``):
    the native ``ASVTrackingVectorEnv`` with the task's kwargs and reset options."""
    from .envs import ASVTrackingVectorEnv
    from .versions import versioned_kwargs

    env = ASVTrackingVectorEnv(num_envs=num_envs, **versioned_kwargs(version, task_make_kwargs(task, **overrides)))
    options = dict(get_task(task).reset_options)
    return TaskResetOptionsVector(env, options) if options else env


def register_task_envs() -> None:
    """Register ``asv_gym/<Task>-v<N>`` for every task and version (``import asv_gym`` calls it)."""
    from gymnasium.envs.registration import register, registry

    for version in ENV_VERSIONS:
        for name in TASK_NAMES:
            env_id = task_env_id(name, version)
            if env_id not in registry:
                # the env truncates itself at the task's episode length (no TimeLimit: see asv_gym/__init__.py)
                register(id=env_id, entry_point="asv_gym.tasks:make_task_env",
                         vector_entry_point="asv_gym.tasks:make_task_vector_env",
                         kwargs={"task": name, "version": version}, max_episode_steps=None)


__all__ = ["Task", "TASKS", "TASK_NAMES", "get_task", "STEADY_STATE_AFTER_S", "ERRORS", "ENV_VERSION",
           "ENV_VERSIONS", "task_env_id", "task_make_kwargs", "make_task_env", "make_task_vector_env",
           "register_task_envs"]
