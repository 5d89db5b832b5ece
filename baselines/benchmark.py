"""MPC cost benchmark: ``python -m baselines.benchmark [--json] [--seconds S] [--repeats R]``.

The MPC baseline's ``predict`` in wall milliseconds per vehicle-control-step on the native vector
env at N = 1 and 64 (keys ``mpc_1_ms``, ``mpc_64_ms``), each the median of R timed runs of the
median call (env stepping excluded; the first calls, which build the OSQP problem, are not
counted). A row of its own beside ``python -m asv_gym.benchmark``'s env table: the env package
cannot import the baselines (the packages import one way, ``tests/test_architecture.py``).
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

import gymnasium as gym
import numpy as np

import asv_gym  # noqa: F401  (registers ASVTracking-v1)

MPC_SIZES = (1, 64)


def mpc_ms(n: int, seconds: float) -> float:
    """Median wall ms per vehicle-step of ``baselines.make("mpc", env).predict`` at N = n over ``seconds``."""
    from . import make

    env = gym.make_vec("asv_gym:ASVTracking-v1", num_envs=n, vectorization_mode="vector_entry_point")
    pol = make("mpc", env)
    obs, _ = env.reset(seed=0)
    state, start = None, np.ones(n, dtype=bool)
    t0 = time.perf_counter()
    k = 0
    while k < 10 or time.perf_counter() - t0 < seconds:
        if k == 5:  # the first calls build the OSQP problem
            pol.timings.clear()
        act, state = pol.predict(obs, state, start)
        start[:] = False
        obs, *_ = env.step(act)
        k += 1
    env.close()
    return 1e3 * statistics.median(t for t, _ in pol.timings) / n


def run_mpc(seconds: float = 1.0, repeats: int = 5) -> dict[str, float]:
    """Median ms per vehicle-step of the MPC baseline at N = 1 and 64 (keys ``mpc_1_ms``, ``mpc_64_ms``)."""
    out: dict[str, list[float]] = {f"mpc_{n}_ms": [] for n in MPC_SIZES}
    for _ in range(repeats):
        for n in MPC_SIZES:
            out[f"mpc_{n}_ms"].append(mpc_ms(n, seconds))
    return {k: statistics.median(v) for k, v in out.items()}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m baselines.benchmark", description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true", help="print one JSON line of ms per vehicle-step")
    ap.add_argument("--seconds", type=float, default=1.0, help="length of one timed run (default 1.0)")
    ap.add_argument("--repeats", type=int, default=5, help="timed runs per size; medians (default 5)")
    args = ap.parse_args(argv)
    if not args.seconds > 0 or not 1 <= args.repeats <= 1000:
        ap.error(f"--seconds {args.seconds} must be > 0 and --repeats {args.repeats} in [1, 1000]")
    res = run_mpc(args.seconds, args.repeats)
    if args.json:
        print(json.dumps({k: round(v, 4) for k, v in res.items()}))
    else:
        print("\n".join(f"MPC baseline predict, N = {k.split('_')[1]}: {v:.4f} ms per vehicle-step"
                        for k, v in res.items()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
