"""Training throughput for budgeting: ``python -m train.speed --algo ppo --task realistic``.

Builds the run exactly as ``python -m train --algo ALGO --task TASK`` does (the trainer's env and
model builders, its one torch thread), trains ``--warm`` steps (numba compile, SAC's
``learning_starts``, the first update), then times ``--steps`` more: env-steps per second of the
steady state, rollouts and updates together, without the periodic validation evaluations.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from typing import Any

from . import ALGO_NAMES


def throughput(algo: str, task: str, warm: int, steps: int, params: Sequence[str] = ()) -> dict[str, Any]:
    """{"steps", "seconds", "steps_per_s", "n_envs", "net_arch"} of ``steps`` timed after ``warm``."""
    from asv_gym.threads import configure_torch_threads

    from . import config as C
    from .__main__ import task_config
    from .trainer import build_model, make_train_env

    configure_torch_threads()
    over = {"learning_starts": min(warm // 2, 10_000)} if C.FAMILY[algo] == "sac" else {}
    cfg = C.validate(task_config(C.resolve(algo, None, over, list(params)), task))
    env = make_train_env(cfg, None)
    try:
        model = build_model({**cfg, "verbose": 0}, env, None)
        model.learn(warm)
        start = model.num_timesteps
        t0 = time.perf_counter()
        model.learn(steps, reset_num_timesteps=False)
        dt = time.perf_counter() - t0
    finally:
        env.close()
    n = model.num_timesteps - start
    return {"steps": n, "seconds": dt, "steps_per_s": n / dt, "n_envs": cfg["n_envs"],
            "net_arch": cfg["policy_kwargs"].get("net_arch")}


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m train.speed", description=__doc__.splitlines()[0])
    p.add_argument("--algo", choices=ALGO_NAMES, required=True)
    p.add_argument("--task", default="realistic", help="asv_gym.tasks name (default realistic)")
    p.add_argument("--warm", type=int, default=8192, help="untimed steps first (default 8192)")
    p.add_argument("--steps", type=int, default=32768, help="timed steps (default 32768)")
    p.add_argument("-p", "--param", action="append", default=[], metavar="KEY=VALUE", help="config override")
    a = p.parse_args(argv)
    if a.warm < 1 or a.steps < 1:
        p.error("--warm and --steps must be >= 1")
    try:  # an unknown task or a bad override: exit 2 with the reason
        r = throughput(a.algo, a.task, a.warm, a.steps, a.param)
    except ValueError as e:  # ConfigError is a ValueError
        p.error(str(e))
    print(f"{a.algo} on {a.task}: {r['n_envs']} envs, net {r['net_arch']}: {r['steps']} steps in "
          f"{r['seconds']:.1f} s = {r['steps_per_s']:.0f} env-steps/s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
