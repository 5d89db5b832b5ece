"""Step-rate benchmark: ``python -m asv_gym.benchmark [--json] [--seconds S] [--repeats R] [--load [N]]``.

Measures, in one process and interleaved (so machine noise hits all alike), env-steps per
second of gymnasium's Pendulum-v1 (reference), ``gym.make("asv_gym:ASVTracking-v1")`` and
the native vector env at N = 1, 64 and 1024 (``gym.make_vec``, vector entry point), plus
vehicle-control-steps per second of the bare simulator kernel at N = 1 and 1024 (keys
``kernel_1``, ``kernel_1024``), each the median of R timed runs. These use the default spectral
sea (32 components, sea state 3); the ``*_filter`` rows repeat the single env, the vector env at
N = 1024 and the kernel at N = 1024 with the paper's eq. 10 (``wave_model="filter"``), and
``vector_1024_paper_platform`` the vector env with ``conditions="paper_platform"`` (sensors,
navigation filter, current and wind on), ``single_sensors`` the single env with ``sensors="paper"``
(the table adds both against their ideal rows). Actions are zero (steering
centred, cruise thrust); finished episodes are reset (single envs by the loop, the vector
env by its NEXT_STEP autoreset), so reset costs are included.

``--load N`` (N = 1 if omitted) times the same table twice per repeat, idle and with N
competing busy processes (pure-Python spin loops started and stopped by the benchmark, so
anyone can see how the speeds degrade when the CPU is shared), and prints both columns.

``--kernel-cost`` prints only the serial kernel's CPU time per vehicle-control-step for v1, v2 and v3
physics and the ratios to v1 (``kernel_cost``): a cost, not a rate, so it holds on a shared machine.
``--kernel-bound`` prints the serial v1 kernel's CPU time in calm water, with the eq. 10 filter and with
the spectral sea, and the rate ceiling each gives on this machine's cores (``kernel_bound``).
``--env-ratios [ROUNDS]`` prints only issue 23's two Python-path ratios, ``gym.make`` and the vector env at N = 1
over Pendulum-v1, the three alternating block by block in one process (``env_ratios``).
``--sensor-ratios [ROUNDS]`` prints only issue 23's two sensor ratios, the sensor and the ideal env
alternating block by block in one process (``sensor_ratios``), by CPU time and by wall clock.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import statistics
import subprocess
import sys
import time
from collections.abc import Callable, Iterator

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


def _kernel_rate(n: int, seconds: float, wave_model: str = "spectral") -> float:
    """Vehicle-control-steps/s of the bare compiled simulator (no env), sea state 3."""
    from asv_gym.physics import BatchSimulator, sample_sea

    sim = BatchSimulator(n)
    rng = np.random.default_rng(0)
    for i in range(n):
        sim.reset_vehicle(i, sample_sea(3, rng, sim.params, wave_model=wave_model), thrust_fraction=0.5)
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


def _serial_sims(setups: dict, n: int) -> dict:
    """One serial ``BatchSimulator`` of ``n`` vehicles per entry of ``setups`` (name -> (params or None,
    sea code, wave model)), every vehicle on its own draw of that sea in the steady turn of ``_kernel_rate``,
    stepped once (compiled)."""
    from asv_gym.physics import BatchSimulator, sample_sea
    from asv_gym.physics.simulator import _step_serial

    sims = {}
    for name, (params, code, model) in setups.items():
        sim = BatchSimulator(n, params)
        rng = np.random.default_rng(0)
        for i in range(n):
            sim.reset_vehicle(i, sample_sea(code, rng, sim.params, wave_model=model), thrust_fraction=0.5)
        sim.command[:] = (0.05, 0.5)
        sim._kernel = _step_serial  # one thread: the cost, not the machine's parallelism
        sim.step()
        sims[name] = sim
    return sims


def _serial_us(sims: dict, seconds: float, repeats: int) -> dict:
    """The thread's CPU time per vehicle-control-step (us) of each simulator, interleaved, ``repeats`` rounds
    of at least ``seconds`` each: name -> the rounds' times."""
    us: dict = {k: [] for k in sims}
    for _ in range(repeats):
        for name, sim in sims.items():
            k, t0 = 0, time.thread_time()
            while True:
                sim.step()
                k += sim.n
                dt = time.thread_time() - t0
                if dt >= seconds:
                    break
            us[name].append(dt / k * 1e6)
    return us


def kernel_cost(seconds: float = 0.3, repeats: int = 7, n: int = 256) -> dict[str, float]:
    """The serial simulator kernel's CPU time per vehicle-control-step (us), v1, v2 and v3 physics
    (spectral sea state 3, the steady turn of ``_kernel_rate``), timed with the thread's CPU time so that
    neighbours on a shared machine count less, the versions interleaved; medians of ``repeats`` rounds,
    and ``v2_over_v1``, ``v3_over_v1``, the medians of the per-round ratios (issue 24's "memory states
    cost")."""
    from asv_gym.physics.params import params_for_env_version

    sims = _serial_sims({v: (params_for_env_version(v), 3, "spectral") for v in (1, 2, 3)}, n)
    us = _serial_us(sims, seconds, repeats)
    out = {f"kernel_serial_us_v{v}": statistics.median(us[v]) for v in us}
    for v in (2, 3):
        out[f"v{v}_over_v1"] = statistics.median([b / a for a, b in zip(us[1], us[v], strict=True)])
    return out


def kernel_bound(seconds: float = 0.3, repeats: int = 7, n: int = 256) -> dict[str, float]:
    """What bounds the N = 1024 kernel row: the serial v1 kernel's CPU time per vehicle-control-step (us)
    in calm water (sea state 0: the hull, actuators and checks, no sea at all), with the eq. 10 filter and
    with the spectral sea (sea state 3), interleaved as ``kernel_cost``, medians of ``repeats`` rounds; and
    ``ceiling_<sea>``, the vehicle-steps/s that ``os.cpu_count()`` cores would give at that cost with perfect
    parallel scaling (the parallel kernel's rate cannot exceed it)."""
    seas = {"calm": (None, 0, "spectral"), "filter": (None, 3, "filter"), "spectral": (None, 3, "spectral")}
    us = _serial_us(_serial_sims(seas, n), seconds, repeats)
    cores = os.cpu_count() or 1
    out = {f"kernel_serial_us_{k}": statistics.median(v) for k, v in us.items()}
    out.update({f"ceiling_{k}": cores / out[f"kernel_serial_us_{k}"] * 1e6 for k in us})
    return out


def sensor_ratios(rounds: int = 21, single_steps: int = 1000, vector_steps: int = 100) -> dict[str, float]:
    """Issue 23's two sensor ratios timed in-process, ideal and sensor env alternating block by block
    (zero actions; a finished single-env episode is reset), medians of the per-round ratios:
    ``single_sensors_over_ideal_cpu`` / ``_wall``, the step time of ``gym.make(..., sensors="paper")`` over the
    ideal env's (``single_steps`` steps a block; thread CPU time and wall clock), and
    ``paper_platform_over_ideal_1024_cpu`` / ``_wall``, the rate of the N = 1024 vector env with
    ``conditions="paper_platform"`` over the ideal one's (``vector_steps`` steps a block; process CPU time,
    all threads, and wall clock)."""
    def single_block(env: gym.Env) -> tuple[float, float]:
        action = np.zeros(env.action_space.shape, dtype=env.action_space.dtype)
        c0, w0 = time.thread_time(), time.perf_counter()
        for _ in range(single_steps):
            _, _, term, trunc, _ = env.step(action)
            if term or trunc:
                env.reset()
        return time.thread_time() - c0, time.perf_counter() - w0

    def vector_block(env: gym.vector.VectorEnv) -> tuple[float, float]:
        action = np.zeros(env.action_space.shape, dtype=env.action_space.dtype)
        c0, w0 = time.process_time(), time.perf_counter()
        for _ in range(vector_steps):
            env.step(action)
        return time.process_time() - c0, time.perf_counter() - w0

    def vec(**kw: object) -> gym.vector.VectorEnv:
        return gym.make_vec("asv_gym:ASVTracking-v1", num_envs=1024, vectorization_mode="vector_entry_point", **kw)

    pairs = ((gym.make("asv_gym:ASVTracking-v1"), gym.make("asv_gym:ASVTracking-v1", sensors="paper"), single_block),
             (vec(), vec(conditions="paper_platform"), vector_block))
    out: dict[str, float] = {}
    for (ideal, sensing, block), name in zip(pairs, ("single_sensors_over_ideal", "paper_platform_over_ideal_1024"),
                                             strict=True):
        for e in (ideal, sensing):
            e.reset(seed=0)
            e.step(np.zeros(e.action_space.shape, dtype=e.action_space.dtype))  # compiles, warms up
        cpu, wall = [], []
        for _ in range(rounds):
            (ic, iw), (sc, sw) = block(ideal), block(sensing)
            # single: step time ratio (sensors / ideal); vector: rate ratio (ideal time / sensor time)
            cpu.append(sc / ic if block is single_block else ic / sc)
            wall.append(sw / iw if block is single_block else iw / sw)
        out[f"{name}_cpu"], out[f"{name}_wall"] = statistics.median(cpu), statistics.median(wall)
    return out


def env_ratios(rounds: int = 21, steps: int = 2000) -> dict[str, float]:
    """Issue 23's two Python-path ratios timed in-process: ``gym.make("asv_gym:ASVTracking-v1")`` and the vector
    env at N = 1 against Pendulum-v1, the three alternating block by block (``steps`` steps a block, zero actions,
    a finished single-env episode reset), medians of the per-round rate ratios by the thread's CPU time
    (``single_over_pendulum_cpu``, ``vector_1_over_pendulum_cpu``) and by wall clock (``..._wall``)."""
    def block(env: gym.Env | gym.vector.VectorEnv, vector: bool) -> tuple[float, float]:
        action = np.zeros(env.action_space.shape, dtype=env.action_space.dtype)
        c0, w0 = time.thread_time(), time.perf_counter()
        for _ in range(steps):
            if vector:
                env.step(action)
            else:
                _, _, term, trunc, _ = env.step(action)
                if term or trunc:
                    env.reset()
        return time.thread_time() - c0, time.perf_counter() - w0

    envs = {"pendulum": (gym.make("Pendulum-v1"), False), "single": (gym.make("asv_gym:ASVTracking-v1"), False),
            "vector_1": (gym.make_vec("asv_gym:ASVTracking-v1", num_envs=1, vectorization_mode="vector_entry_point"),
                         True)}
    for env, _ in envs.values():
        env.reset(seed=0)
        env.step(np.zeros(env.action_space.shape, dtype=env.action_space.dtype))  # compiles, warms up
    ratios: dict[str, list[float]] = {f"{k}_over_pendulum_{c}": [] for k in ("single", "vector_1")
                                      for c in ("cpu", "wall")}
    for _ in range(rounds):
        times = {k: block(env, vector) for k, (env, vector) in envs.items()}
        for k in ("single", "vector_1"):  # rate ratio = Pendulum's time / this env's time for the same steps
            ratios[f"{k}_over_pendulum_cpu"].append(times["pendulum"][0] / times[k][0])
            ratios[f"{k}_over_pendulum_wall"].append(times["pendulum"][1] / times[k][1])
    return {k: statistics.median(v) for k, v in ratios.items()}


# a busy neighbour: spins until stopped, and also stops by itself once its parent is gone
# (killed benchmark: the orphan is re-parented and sees a new parent pid)
_SPIN = "import os\nparent = os.getppid()\nwhile os.getppid() == parent:\n    for _ in range(100000):\n        pass\n"


@contextlib.contextmanager
def busy_neighbours(n: int) -> Iterator[list[subprocess.Popen]]:
    """Run ``n`` CPU-bound spinning processes for the duration of the block; always stopped after it."""
    procs: list[subprocess.Popen] = []
    try:
        for _ in range(n):
            procs.append(subprocess.Popen([sys.executable, "-c", _SPIN], stdin=subprocess.DEVNULL,
                                          stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        time.sleep(0.2)  # let them start spinning before anything is timed
        yield procs
    finally:
        for p in procs:
            p.kill()
        for p in procs:
            p.wait()


def run(seconds: float = 1.0, repeats: int = 5, load: int = 0) -> dict[str, float] | dict[str, dict[str, float]]:
    """Median env-steps/s of each configuration (keys as in ``--json``).

    ``load`` > 0: ``{"idle": {...}, "loaded": {...}}``, each repeat timing every configuration
    idle and then next to ``load`` busy processes.
    """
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
    single_f = gym.make("asv_gym:ASVTracking-v1", wave_model="filter")
    venv_f = gym.make_vec("asv_gym:ASVTracking-v1", num_envs=1024, vectorization_mode="vector_entry_point",
                          wave_model="filter")
    benches["single_filter"] = lambda: _single_rate(single_f, seconds)
    single_s = gym.make("asv_gym:ASVTracking-v1", sensors="paper")
    benches["single_sensors"] = lambda: _single_rate(single_s, seconds)
    benches["vector_1024_filter"] = lambda: _vector_rate(venv_f, seconds)
    benches["kernel_1024_filter"] = lambda: _kernel_rate(1024, seconds, "filter")
    venv_pp = gym.make_vec("asv_gym:ASVTracking-v1", num_envs=1024, vectorization_mode="vector_entry_point",
                           conditions="paper_platform")
    benches["vector_1024_paper_platform"] = lambda: _vector_rate(venv_pp, seconds)
    samples: dict[str, list[float]] = {k: [] for k in benches}
    loaded: dict[str, list[float]] = {k: [] for k in benches}
    for _ in range(repeats):
        for k, f in benches.items():
            samples[k].append(f())
        if load:
            with busy_neighbours(load):
                for k, f in benches.items():
                    loaded[k].append(f())
    idle = {k: statistics.median(v) for k, v in samples.items()}
    if not load:
        return idle
    return {"idle": idle, "loaded": {k: statistics.median(v) for k, v in loaded.items()}}


LABELS = {"pendulum_v1": "Pendulum-v1 (gym.make)", "single": "ASVTracking-v1 (gym.make)",
          "kernel_1": "simulator kernel, N = 1", "kernel_1024": "simulator kernel, N = 1024",
          "single_filter": "eq. 10 filter: gym.make", "vector_1024_filter": "eq. 10 filter: vector 1024",
          "kernel_1024_filter": "eq. 10 filter: kernel 1024",
          "vector_1024_paper_platform": "paper_platform: vector 1024",
          "single_sensors": "sensors='paper': gym.make"}


def _label(k: str) -> str:
    return LABELS[k] if k in LABELS else f"vector env, N = {k.split('_')[1]}"


def _table(res: dict[str, float], loaded: dict[str, float] | None, load: int) -> list[str]:
    ref = res["pendulum_v1"]
    if loaded is None:
        lines = [f"{'configuration':<28}{'env-steps/s':>14}{'x Pendulum-v1':>16}"]
        lines += [f"{_label(k):<28}{v:>14,.0f}{v / ref:>16.2f}" for k, v in res.items()]
        return lines + _sensor_lines(res)
    busy = f"{load} busy" if load > 1 else "1 busy"
    lines = [f"{'':<28}{'idle':>25}{'with ' + busy:>24}",
             f"{'configuration':<28}{'env-steps/s':>13}{'x Pendulum':>12}{'env-steps/s':>13}{'x idle':>11}"]
    lines += [f"{_label(k):<28}{v:>13,.0f}{v / ref:>12.2f}{loaded[k]:>13,.0f}{loaded[k] / v:>11.2f}"
              for k, v in res.items()]
    lines.append("")
    for name, big, small in (("vector env N = 1024 / N = 64", "vector_1024", "vector_64"),
                             ("kernel N = 1024 / N = 1", "kernel_1024", "kernel_1")):
        lines.append(f"{name:<28}{res[big] / res[small]:>12.2f}x idle{loaded[big] / loaded[small]:>12.2f}x loaded")
    return lines + _sensor_lines(res)


def _sensor_lines(res: dict[str, float]) -> list[str]:
    """The sensor rows against their ideal ones (issue 23's targets: <= 1.5x and >= 0.70)."""
    single, vector = res["single"] / res["single_sensors"], res["vector_1024_paper_platform"] / res["vector_1024"]
    return ["", f"{'sensors / ideal single-env step time':<40}{single:>8.2f}x",
            f"{'paper_platform / ideal vector 1024 rate':<40}{vector:>8.2f}"]


# the in-process ratio modes' text lines: (label, key without its _cpu / _wall suffix)
RATIO_ROWS = {"env": (("gym.make / Pendulum-v1 rate", "single_over_pendulum"),
                      ("vector env N = 1 / Pendulum-v1 rate", "vector_1_over_pendulum")),
              "sensor": (("sensors='paper' / ideal single-env step time", "single_sensors_over_ideal"),
                         ("paper_platform / ideal vector env rate, N = 1024", "paper_platform_over_ideal_1024"))}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m asv_gym.benchmark", description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true", help="print one JSON line of env-steps/s")
    ap.add_argument("--seconds", type=float, default=None,
                    help="length of one timed run (default 1.0; 0.3 with --kernel-cost)")
    ap.add_argument("--repeats", type=int, default=5, help="timed runs per configuration; medians (default 5)")
    ap.add_argument("--load", type=int, nargs="?", const=1, default=0, metavar="N",
                    help="also time every configuration next to N busy processes (N = 1 if omitted; default: off); "
                         "--json then prints {\"idle\": {...}, \"loaded\": {...}}")
    ap.add_argument("--kernel-cost", action="store_true",
                    help="only the serial kernel's CPU time per vehicle-step, v1, v2 and v3, and v2 / v1, v3 / v1")
    ap.add_argument("--sensor-ratios", type=int, nargs="?", const=21, default=0, metavar="ROUNDS",
                    help="only issue 23's sensor ratios, timed in-process block by block (sensor_ratios; "
                         "ROUNDS = 21 if omitted)")
    ap.add_argument("--kernel-bound", action="store_true",
                    help="only the serial v1 kernel's CPU time per vehicle-step in calm water, the eq. 10 filter and "
                         "the spectral sea, and the rate ceiling it gives on this machine's cores")
    ap.add_argument("--env-ratios", type=int, nargs="?", const=21, default=0, metavar="ROUNDS",
                    help="only issue 23's gym.make and vector N = 1 rates over Pendulum-v1's, timed in-process block "
                         "by block (env_ratios; ROUNDS = 21 if omitted)")
    args = ap.parse_args(argv)
    if args.seconds is None:
        args.seconds = 0.3 if args.kernel_cost or args.kernel_bound else 1.0
    if not args.seconds > 0 or args.repeats < 1:
        ap.error(f"--seconds {args.seconds} must be > 0 and --repeats {args.repeats} >= 1")
    if not 0 <= args.load <= 64:
        ap.error(f"--load {args.load} must be in [0, 64] busy processes")
    for rounds, measure, rows in ((args.env_ratios, env_ratios, RATIO_ROWS["env"]),
                                  (args.sensor_ratios, sensor_ratios, RATIO_ROWS["sensor"])):
        if rounds:
            r = measure(rounds)
            print(json.dumps({k: round(v, 4) for k, v in r.items()}) if args.json else "\n".join(
                f"{label}: CPU {r[key + '_cpu']:.3f}, wall {r[key + '_wall']:.3f}" for label, key in rows))
            return 0
    if args.kernel_bound:
        b = kernel_bound(args.seconds, args.repeats)
        print(json.dumps({k: round(v, 4) for k, v in b.items()}) if args.json else "\n".join(
            f"{k:<9} serial kernel {b['kernel_serial_us_' + k]:.3f} us per vehicle-control-step, ceiling on "
            f"{os.cpu_count()} cores {b['ceiling_' + k]:,.0f} vehicle-steps/s" for k in ("calm", "filter", "spectral")))
        return 0
    if args.kernel_cost:
        cost = kernel_cost(args.seconds, args.repeats)
        print(json.dumps({k: round(v, 4) for k, v in cost.items()}) if args.json else
              f"serial kernel, N = 256, CPU time per vehicle-control-step: v1 {cost['kernel_serial_us_v1']:.3f} us, "
              f"v2 {cost['kernel_serial_us_v2']:.3f} us, v3 {cost['kernel_serial_us_v3']:.3f} us, "
              f"v2 / v1 = {cost['v2_over_v1']:.3f}, v3 / v1 = {cost['v3_over_v1']:.3f}")
        return 0
    res = run(args.seconds, args.repeats, args.load)
    if args.json:
        if args.load:
            print(json.dumps({part: {k: round(v, 1) for k, v in d.items()} for part, d in res.items()}))
        else:
            print(json.dumps({k: round(v, 1) for k, v in res.items()}))
        return 0
    if args.load:
        lines = _table(res["idle"], res["loaded"], args.load)
    else:
        lines = _table(res, None, 0)
    print("\n".join(lines))
    print(f"(threading: numba layer {_threading_layer()}, OMP_WAIT_POLICY={os.environ.get('OMP_WAIT_POLICY', '')!r}, "
          f"{os.cpu_count()} CPUs)")
    return 0


def _threading_layer() -> str:
    import numba

    try:
        return numba.threading_layer()
    except ValueError:  # no parallel kernel ran
        return "not started"


if __name__ == "__main__":
    sys.exit(main())
