"""Offline-RL / imitation datasets of the benchmark's controllers, in the Minari format.

``python -m eval.datasets build --task realistic --policies mpc los_pid lyapunov --episodes 20 --out DIR``
writes one Minari dataset per policy, ``asv_gym/<task>-<policy>-v0``, under ``DIR`` (and nowhere
else: Minari's own data path is pointed into a staging folder inside ``DIR`` while it writes, and a
build that fails leaves nothing). Load them with ``MINARI_DATASETS_PATH=DIR`` and
``minari.load_dataset("asv_gym/realistic-mpc-v0")``; ``dataset.recover_environment()`` makes the
task's env (``asv_gym/<Task>-v1`` with the build's ``episode_s``).

Each step stores the observation, the executed action, reward, termination and truncation, and
the env's step infos (``tracking_error``, ``cross_track_error``, ... ``asv_gym.envs.layout.INFO_KEYS``:
what ``eval.metrics`` needs) plus ``expert_action``, the controller's own action before the
exploration noise (NaN at the reset sample). With ``--noise SIGMA`` the executed action is the
controller's plus N(0, SIGMA^2) per component, clipped to [-1, 1], drawn from
``numpy.random.default_rng(episode seed)`` (DART-style noise injection: the states leave the
controller's own path, the labels stay the controller's). Episode k has the training seed
``seed + k`` (``asv_gym.seeds.training_seed``: disjoint from validation and test seeds); the
env is reset with it, so ``env.reset(seed=episode seed)`` and the recorded actions replay the
episode bit for bit. The dataset metadata (``asv_gym`` key) records the task, controller,
asv_gym version, noise, seeds and the build command.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import shlex
import shutil
import sys
import tempfile
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from baselines.bc import minari_path  # shared with the BC trainer (baselines cannot import eval)

NAMESPACE = "asv_gym"
DATASET_VERSION = 0
MAX_EPISODES = 10_000
MAX_NOISE = 1.0  # one half of the action range: beyond it the "expert" labels no longer describe the states
MAX_EPISODE_S = 3600.0
RESET_ONLY_INFO = ("sea", "trajectory")  # reset infos only (a dict and a str): Minari needs one info layout


class DatasetError(ValueError):
    """A bad build argument (exit status 2)."""


def dataset_id(task: str, policy: str) -> str:
    """``asv_gym/<task>-<policy>-v0``; a policy folder is named by its last component."""
    name = re.sub(r"[^A-Za-z0-9_]+", "_", Path(policy).name or str(policy)).strip("_") or "policy"
    return f"{NAMESPACE}/{task}-{name}-v{DATASET_VERSION}"


def check_arguments(task: str, policies: Sequence[str], episodes: int, noise: float, seed: int,
                    episode_s: float | None) -> None:
    """``DatasetError`` naming the bad value and its valid range."""
    from asv_gym.seeds import VALIDATION_SEED_START, training_seed
    from asv_gym.tasks import TASK_NAMES

    if task not in TASK_NAMES:
        raise DatasetError(f"--task {task!r}: unknown task; valid: {', '.join(TASK_NAMES)}")
    if not policies:
        raise DatasetError("--policies: give at least one policy")
    ids = [dataset_id(task, p) for p in policies]
    if len(set(ids)) != len(ids):
        raise DatasetError(f"--policies {list(policies)}: two policies give the same dataset id ({ids})")
    if isinstance(episodes, bool) or not isinstance(episodes, int) or not 1 <= episodes <= MAX_EPISODES:
        raise DatasetError(f"--episodes {episodes!r} must be an integer in [1, {MAX_EPISODES}]")
    if not isinstance(noise, (int, float)) or not math.isfinite(noise) or not 0.0 <= noise <= MAX_NOISE:
        raise DatasetError(f"--noise {noise!r} must be a number in [0, {MAX_NOISE:g}] (action units)")
    if episode_s is not None and (not math.isfinite(episode_s) or not 0.0 < episode_s <= MAX_EPISODE_S):
        raise DatasetError(f"--episode-s {episode_s!r} must be in (0, {MAX_EPISODE_S:g}] s")
    try:
        training_seed(seed, episodes)
    except ValueError:
        raise DatasetError(f"--seed {seed!r} with {episodes} episodes: the seeds {seed} .. {seed + episodes - 1} "
                           f"must lie in the training range [0, {VALIDATION_SEED_START})") from None


def _resolve(task: str, policies: Sequence[str]) -> list[tuple[Any, dict[str, Any]]]:
    """(PolicySpec, env overrides beyond the task's kwargs) per policy; ``DatasetError`` if it cannot run."""
    from asv_gym.tasks import get_task

    from .evaluate import task_env_kwargs
    from .policies import PolicyError, resolve_policy

    out = []
    t = get_task(task)
    for p in policies:
        try:
            spec = resolve_policy(p)
        except PolicyError as e:
            raise DatasetError(f"--policies: {e}") from None
        kw = task_env_kwargs(spec, t)
        if kw is None:
            raise DatasetError(f"--policies: {p!r} cannot run task {task!r} (its interface {spec.env_kwargs} "
                               f"against the task's {t.kwargs()})")
        base = t.kwargs()
        out.append((spec, {k: v for k, v in kw.items() if k not in base or base[k] != v}))
    return out


def _episode(env: Any, policy: Any, seed: int, noise: float, episode_id: int) -> Any:
    """One episode as a Minari ``EpisodeBuffer`` (whole arrays: no per-step tree appends, no jax)."""
    from minari.data_collector import EpisodeBuffer

    act_shape = env.action_space.shape
    obs, info = env.reset(seed=seed)
    rng = np.random.default_rng([seed, 1])  # the noise's own stream: default_rng(seed) is the episode's draw
    observations, actions, rewards, terminations, truncations = [obs], [], [], [], []
    infos = [{**{k: v for k, v in info.items() if k not in RESET_ONLY_INFO},
              "expert_action": np.full(act_shape, np.nan, np.float32)}]
    state, start, done = None, True, False
    while not done:
        action, state = policy.predict(obs[None], state=state, episode_start=np.array([start]), deterministic=True)
        start = False
        expert = np.asarray(action, dtype=np.float32).reshape(act_shape)
        executed = expert
        if noise > 0:
            executed = np.clip(expert + rng.normal(0.0, noise, act_shape), -1.0, 1.0).astype(np.float32)
        obs, r, terminated, truncated, info = env.step(executed)
        done = terminated or truncated
        observations.append(obs)
        actions.append(executed)
        rewards.append(float(r))
        terminations.append(bool(terminated))
        truncations.append(bool(truncated))
        infos.append({**info, "expert_action": expert})
    stacked = {k: np.stack([np.asarray(d[k]) for d in infos]) for k in infos[0]}
    # scalars as lists: Minari's arrow storage cannot decode a 1-D array's empty shape tag (0.5.4)
    stacked = {k: v.tolist() if v.ndim == 1 else v for k, v in stacked.items()}
    return EpisodeBuffer(id=episode_id, seed=seed, observations=np.stack(observations), actions=np.stack(actions),
                         rewards=rewards, terminations=terminations, truncations=truncations, infos=stacked)


def _collect(spec: Any, overrides: dict[str, Any], task: str, episodes: int, noise: float, seed: int,
             episode_s: float | None, command: str, progress: bool) -> Any:
    """Roll out ``spec`` on the task env (``gym.make`` of its id, so the dataset records its spec);
    the new Minari dataset."""
    import gymnasium as gym
    import minari

    import asv_gym
    from asv_gym.tasks import task_env_id

    make_kwargs = dict(overrides)
    if episode_s is not None:
        make_kwargs["episode_s"] = float(episode_s)
    env = gym.make(task_env_id(task), **make_kwargs)
    policy = spec.build(env)
    seeds = [seed + k for k in range(episodes)]
    buffers = []
    for k, s in enumerate(seeds):
        buffers.append(_episode(env, policy, s, noise, k))
        if progress:
            print(f"  {spec.name}: episode {k + 1}/{episodes} (seed {s}) return {sum(buffers[-1].rewards):.1f}",
                  file=sys.stderr)
    did = dataset_id(task, spec.source or spec.name)
    with warnings.catch_warnings():  # Minari asks for a contact e-mail; the project publishes none
        warnings.filterwarnings("ignore", message="`author_email` is set to None", category=UserWarning)
        dataset = minari.create_dataset_from_buffers(
            dataset_id=did, buffer=buffers, env=env, eval_env=env.spec,
            algorithm_name=f"{spec.name} ({spec.info.get('kind', 'policy')})", author="asv-gym eval.datasets",
            code_permalink="asv-gym: eval/datasets.py",
            description=f"{episodes} episodes of {spec.name} on asv-gym task {task!r} ({task_env_id(task)}), "
                        f"exploration noise sigma {noise:g}; training seeds {seeds[0]}..{seeds[-1]}.",
            data_format="arrow")  # pyarrow comes with minari itself (hdf5 would need h5py)
    dataset.storage.update_metadata({"asv_gym": json.dumps({
        "task": task, "env_id": task_env_id(task), "env_overrides": make_kwargs, "controller": spec.name,
        "controller_source": spec.source, "controller_kind": spec.info.get("kind"),
        "asv_gym_version": asv_gym.__version__, "noise_sigma": float(noise),
        "noise": "executed = clip(expert + N(0, sigma^2), -1, 1), rng numpy default_rng(episode seed)",
        "seeds": seeds, "seed_split": "training (asv_gym.seeds.training_seed)",
        "mean_return": float(np.mean([sum(b.rewards) for b in buffers])), "command": command})})
    env.close()
    return dataset


def build(task: str, policies: Sequence[str], out: str | Path, episodes: int = 20, noise: float = 0.0,
          seed: int = 0, episode_s: float | None = None, progress: bool = False,
          command: str = "eval.datasets.build") -> list[str]:
    """Build one dataset per policy under ``out``; returns their ids. All or nothing: the datasets are
    written in a staging folder inside ``out`` and moved into place only when every one is complete."""
    check_arguments(task, policies, episodes, noise, seed, episode_s)
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise DatasetError(f"--out {str(out)!r} exists and is not a folder")
    from asv_gym.io import folder_problem

    problem = folder_problem(out)
    if problem:
        raise DatasetError(f"--out {str(out)!r}: {problem}")
    ids = [dataset_id(task, p) for p in policies]
    for did in ids:
        if (out / did).exists():
            raise DatasetError(f"dataset {did!r} already exists in {str(out)!r}; remove {str(out / did)!r} first")
    resolved = _resolve(task, policies)
    created = not out.exists()
    out.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=".staging-", dir=out))
    try:
        with minari_path(staging):
            for spec, overrides in resolved:
                _collect(spec, overrides, task, episodes, noise, seed, episode_s, command, progress)
        (out / NAMESPACE).mkdir(exist_ok=True)
        for item in (staging / NAMESPACE).iterdir():  # the datasets and Minari's namespace metadata
            target = out / NAMESPACE / item.name
            if item.is_dir():
                os.replace(item, target)
            elif not target.exists():
                os.replace(item, target)
    except BaseException:
        if created:
            shutil.rmtree(out, ignore_errors=True)
        raise
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return ids


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m eval.datasets", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)
    b = sub.add_parser("build", help="roll out controllers on a task and write Minari datasets")
    b.add_argument("--task", required=True, help="asv_gym.tasks name (line, realistic, ...)")
    b.add_argument("--policies", nargs="+", default=["mpc", "los_pid", "lyapunov"], metavar="NAME_OR_PATH",
                   help="baselines or exported policy folders, as python -m eval takes (default: mpc los_pid lyapunov)")
    b.add_argument("--episodes", type=int, default=20, help=f"episodes per policy, 1-{MAX_EPISODES} (default 20)")
    b.add_argument("--noise", type=float, default=0.0, metavar="SIGMA",
                   help=f"std of Gaussian action noise, 0-{MAX_NOISE:g} (default 0: the controller's own actions)")
    b.add_argument("--seed", type=int, default=0, help="first training seed (default 0)")
    b.add_argument("--episode-s", type=float, default=None, metavar="S", help="episode length (default: the task's)")
    b.add_argument("--out", required=True, metavar="DIR", help="the folder the datasets go to (MINARI_DATASETS_PATH)")
    b.add_argument("--quiet", action="store_true", help="no per-episode progress lines")
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    command = "python -m eval.datasets " + shlex.join(sys.argv[1:] if argv is None else argv)
    try:
        import minari  # noqa: F401
    except ImportError:
        print("python -m eval.datasets: error: needs minari: pip install 'asv-gym[datasets]'", file=sys.stderr)
        return 2
    try:
        ids = build(args.task, args.policies, args.out, args.episodes, args.noise, args.seed, args.episode_s,
                    progress=not args.quiet, command=command)
    except DatasetError as e:
        print(f"python -m eval.datasets: error: {e}", file=sys.stderr)
        return 2
    for did in ids:
        print(f"{did}: {Path(args.out) / did}")
    print(f"load with: MINARI_DATASETS_PATH={args.out} python -c \"import minari; "
          f"print(minari.load_dataset('{ids[0]}'))\"")
    return 0


if __name__ == "__main__":
    sys.exit(main())
