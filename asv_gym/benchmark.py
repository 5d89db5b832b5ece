"""Step-rate benchmark: ``python -m asv_gym.benchmark [--json] [--seconds S] [--repeats R]``.

Measures, in one process and interleaved (so machine noise hits all alike), env-steps per
second of gymnasium's Pendulum-v1 (reference), ``gym.make("asv_gym:ASVTracking-v1")`` and
the native vector env at N = 1, 64 and 1024 (``gym.make_vec``, vector entry point), plus
vehicle-control-steps per second of the bare simulator kernel at N = 1 and 1024 (keys
``kernel_1``, ``kernel_1024``), each the median of R timed runs. Actions are zero (steering
centred, cruise thrust); finished episodes are reset (single envs by the loop, the vector
env by its NEXT_STEP autoreset), so reset costs are included.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from collections.abc import Callable

import gymnasium as gym
import numpy as np

import asv_gym  # noqa: F401  (registers the env)

VECTOR_SIZES = (1, 64, 1024)


def _single_rate(env: gym.Env, seconds: float) -> float:
    action = np.zeros(env.action_space.shape, dtype=env.action_space.dtype)
    env.reset(seed=0)
    for _ in range(100):  # warm-up
        env.step(action)
    n, t0 = 0, time.perf_counter()
    while True:
        for _ in range(500):
            _, _, term, trunc, _ = env.step(action)
            if term or trunc:
                env.reset()
        n += 500
        dt = time.perf_counter() - t0
        if dt >= seconds:
            return n / dt


def _vector_rate(env: gym.vector.VectorEnv, seconds: float) -> float:
    action = np.zeros(env.action_space.shape, dtype=env.action_space.dtype)
    env.reset(seed=0)
    for _ in range(5):
        env.step(action)
    n, t0 = 0, time.perf_counter()
    while True:
        for _ in range(10):
            env.step(action)
        n += 10 * env.num_envs
        dt = time.perf_counter() - t0
        if dt >= seconds:
            return n / dt


def _kernel_rate(n: int, seconds: float) -> float:
    """Vehicle-control-steps/s of the bare compiled simulator (no env), sea state 3."""
    from asv_gym.physics import BatchSimulator, sample_sea

    sim = BatchSimulator(n)
    rng = np.random.default_rng(0)
    for i in range(n):
        sim.reset_vehicle(i, sample_sea(3, rng, sim.params), thrust_fraction=0.5)
    sim.command[:] = (0.05, 0.5)  # a steady turn keeps every vehicle in the valid domain
    sim.step()
    k, t0 = 0, time.perf_counter()
    while True:
        for _ in range(20):
            sim.step()
        k += 20 * n
        dt = time.perf_counter() - t0
        if dt >= seconds:
            return k / dt


def run(seconds: float = 1.0, repeats: int = 5) -> dict[str, float]:
    """Median env-steps/s of each configuration (keys as in ``--json``)."""
    benches: dict[str, Callable[[], float]] = {}
    pend = gym.make("Pendulum-v1")
    single = gym.make("asv_gym:ASVTracking-v1")
    benches["pendulum_v1"] = lambda: _single_rate(pend, seconds)
    benches["single"] = lambda: _single_rate(single, seconds)
    for n in VECTOR_SIZES:
        venv = gym.make_vec("asv_gym:ASVTracking-v1", num_envs=n, vectorization_mode="vector_entry_point")
        benches[f"vector_{n}"] = (lambda v: lambda: _vector_rate(v, seconds))(venv)
    for n in (1, 1024):
        benches[f"kernel_{n}"] = (lambda m: lambda: _kernel_rate(m, seconds))(n)
    samples: dict[str, list[float]] = {k: [] for k in benches}
    for _ in range(repeats):
        for k, f in benches.items():
            samples[k].append(f())
    return {k: statistics.median(v) for k, v in samples.items()}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m asv_gym.benchmark", description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true", help="print one JSON line of env-steps/s")
    ap.add_argument("--seconds", type=float, default=1.0, help="length of one timed run (default 1.0)")
    ap.add_argument("--repeats", type=int, default=5, help="timed runs per configuration; medians (default 5)")
    args = ap.parse_args(argv)
    if not args.seconds > 0 or args.repeats < 1:
        ap.error(f"--seconds {args.seconds} must be > 0 and --repeats {args.repeats} >= 1")
    res = run(args.seconds, args.repeats)
    if args.json:
        print(json.dumps({k: round(v, 1) for k, v in res.items()}))
        return 0
    ref = res["pendulum_v1"]
    print(f"{'configuration':<28}{'env-steps/s':>14}{'x Pendulum-v1':>16}")
    labels = {"pendulum_v1": "Pendulum-v1 (gym.make)", "single": "ASVTracking-v1 (gym.make)",
              "kernel_1": "simulator kernel, N = 1", "kernel_1024": "simulator kernel, N = 1024"}
    for k, v in res.items():
        label = labels[k] if k in labels else f"vector env, N = {k.split('_')[1]}"
        print(f"{label:<28}{v:>14,.0f}{v / ref:>16.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
