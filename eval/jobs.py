"""The evaluation's jobs in worker processes: ``evaluate(..., workers=N)`` / ``python -m eval --workers N``.

Why: one (policy, sea state, trajectory) rollout is a job of its own; they are independent (the
same seeds, a fresh env of the same construction, ``eval.evaluate.run_job``), and one process
leaves every core but one idle while the MPC's and the env's kernels run.

How: ``run_jobs`` sends the jobs to a ``ProcessPoolExecutor`` and returns their results in job
order, whatever order they finish in, so ``results.json`` is the serial run's byte for byte.

* Start method "spawn": the parent has loaded torch policies (their load runs a forward pass) and
  may have run numba's OpenMP kernels; a forked child of such a process can hang in libgomp. A
  spawned worker starts a fresh interpreter, imports ``eval`` and loads numba's compiled kernels
  from the on-disk cache; what it receives is pickled (a job holds its ``PolicySpec``; the specs of
  ``eval.policies`` pickle, an exported agent with its torch weights).
* Threads: each worker gets ``max(1, cpu_count // workers)`` numba threads (``numba.set_num_threads``)
  and as many torch intra-op threads, so N workers use about the cores there are (1 each with 2 workers
  on 2 cores) instead of N x cpu_count busy threads. The kernels' results do not depend on the
  thread count (the prange loops are over independent vehicles).
* Workers ignore SIGINT: Ctrl-C reaches the parent, which, like any exception (a job's own
  included, re-raised with its message), cancels the queued jobs, terminates the workers and
  joins them before it propagates, so no worker outlives ``run_jobs``. A worker whose parent is
  killed outright (SIGTERM, SIGKILL: no clean-up runs there) exits by itself.
* One pool per ``evaluate`` call, or one ``worker_pool`` that ``python -m eval`` opens for all its
  ``--tasks`` (the workers' start-up, a few seconds each, is paid once).
"""

from __future__ import annotations

import multiprocessing
import multiprocessing.connection
import os
import signal
import sys
import threading
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import metrics as M
from .evaluate import CONVERGED_M, EPISODE_METRICS, _f, episode_metrics, summarize
from .policies import PolicySpec
from .rollout import Rollout, make_env, run_episodes

MAX_AUTO_WORKERS = 8  # "auto" takes at most this many processes (each holds its own copy of the env kernels)
START_METHOD = "spawn"
_THREADS = 0  # a worker's thread count (``_init_worker``); 0 in the parent


@dataclass
class EvalJob:
    """One (policy, sea state, trajectory) rollout of ``evaluate``: all it needs, picklable (``eval.jobs``)."""

    traj: str
    sea: Any
    spec: PolicySpec
    kw: dict[str, Any]  # env kwargs (task's and policy interface's)
    episodes: int
    episode_s: float
    hull: dict[str, Any]
    seeds: list[int]
    reset_options: dict[str, Any] | None
    steady_after: float
    keep_rollout: bool  # the showcase (sea, trajectory): the rollout goes back to the caller

    def make_env(self) -> Any:
        return make_env(self.episodes, self.sea, self.traj, self.episode_s, **self.kw, **self.hull)


@dataclass
class JobResult:
    record: dict[str, Any]
    per_ep: dict[str, np.ndarray]
    errors: np.ndarray
    cross_errors: np.ndarray
    rollout: Rollout | None
    timings: list[tuple[float, int]]


def run_job(job: EvalJob, env: Any) -> JobResult:
    """Build ``job``'s policy for ``env``, run its episodes and take their metrics and record."""
    policy = job.spec.build(env)
    ro = run_episodes(env, policy, job.seeds, job.reset_options)
    per_ep = episode_metrics(ro, job.episode_s, job.steady_after, env.config.params)
    e, c = ro["tracking_error"], ro["cross_track_error"]
    converged = np.isfinite(M.convergence_time(e, ro.time, CONVERGED_M))
    rec = {"policy": job.spec.name, "sea_state": job.sea, "trajectory": job.traj, "episodes": job.episodes,
           "action_mode": job.kw.get("action_mode", "rudder")}
    rec.update(summarize(per_ep, converged, ro))
    rec["per_episode"] = {key_: [_f(v) for v in per_ep[key_]] for key_ in EPISODE_METRICS}
    rec["per_episode"]["initial_state"] = [[_f(v) for v in row] for row in ro.initial_state]
    rec["per_episode"]["hs_m"] = [_f(v) for v in ro.sea.get("hs_m", [])]
    rec["seeds"] = list(job.seeds)
    return JobResult(rec, per_ep, e[~np.isnan(e)], np.abs(c[~np.isnan(c)]), ro if job.keep_rollout else None,
                     list(getattr(policy, "timings", None) or []))


def run_job_in_fresh_env(job: EvalJob) -> JobResult:
    """``run_job`` in an env of its own (a worker's job; the same rollouts as in the serial run's shared env)."""
    env = job.make_env()
    try:
        return run_job(job, env)
    finally:
        env.close()


def parse_workers(value: Any, what: str = "workers") -> int | str:
    """``"auto"`` or an integer >= 1 (an int or its text); anything else: ValueError naming ``what`` and the value."""
    if value == "auto":
        return "auto"
    n = int(value) if isinstance(value, str) and value.strip().isdigit() else value
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ValueError(f"{what} {value!r} must be 'auto' or an integer >= 1 (1: every job in this process)")
    return n


def resolve_workers(workers: Any, jobs: int) -> int:
    """The number of processes for ``jobs`` jobs: ``"auto"`` is min(cpu_count, jobs, MAX_AUTO_WORKERS)."""
    w = parse_workers(workers)
    if w == "auto":
        return max(1, min(os.cpu_count() or 1, jobs, MAX_AUTO_WORKERS))
    return int(w)


def worker_threads(workers: int) -> int:
    """Numba / torch threads per worker: the cores shared out, at least 1."""
    return max(1, (os.cpu_count() or 1) // workers)


def _init_worker(threads: int) -> None:
    global _THREADS
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
    parent = multiprocessing.parent_process()
    if parent is not None:  # a killed parent (SIGTERM, SIGKILL) cannot stop its workers: they end themselves
        threading.Thread(target=_exit_with_parent, args=(parent.sentinel,), daemon=True).start()
    _THREADS = threads
    import numba

    numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))


def _exit_with_parent(sentinel: int) -> None:
    multiprocessing.connection.wait([sentinel])
    os._exit(1)


def _call(fn: Callable[[Any], Any], job: Any) -> Any:
    if "torch" in sys.modules:  # imported by unpickling an agent: its intra-op threads as numba's
        sys.modules["torch"].set_num_threads(_THREADS)
    return fn(job)


def open_pool(workers: int) -> ProcessPoolExecutor:
    """``workers`` spawned worker processes (their threads: ``worker_threads``)."""
    return ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context(START_METHOD),
                               initializer=_init_worker, initargs=(worker_threads(workers),))


@contextmanager
def worker_pool(workers: int) -> Iterator[ProcessPoolExecutor | None]:
    """A pool for several ``run_jobs`` calls (``python -m eval --tasks``: one start-up for all tasks);
    None for ``workers`` 1. Shut down on leaving; stopped (``_stop``) on an exception."""
    if workers <= 1:
        yield None
        return
    pool = open_pool(workers)
    try:
        yield pool
    except BaseException:
        _stop(pool)
        raise
    pool.shutdown(wait=True)


def run_jobs(fn: Callable[[Any], Any], jobs: Sequence[Any], workers: int,
             on_done: Callable[[int, Any], None] | None = None, pool: ProcessPoolExecutor | None = None) -> list[Any]:
    """``[fn(job) for job in jobs]`` in ``workers`` spawned processes (or those of ``pool``, left open);
    ``on_done(index, result)`` as each finishes (in the parent, in completion order). ``fn`` and the
    jobs must pickle. On any exception the pool is stopped (``_stop``) before it propagates."""
    own = pool is None
    pool = open_pool(workers) if pool is None else pool
    results: list[Any] = [None] * len(jobs)
    try:
        pending = {pool.submit(_call, fn, job): i for i, job in enumerate(jobs)}
        while pending:
            done, _ = wait(pending, return_when=FIRST_COMPLETED)
            for fut in done:
                i = pending.pop(fut)
                results[i] = fut.result()  # a job's exception is raised here, with its message
                if on_done is not None:
                    on_done(i, results[i])
    except BaseException:
        _stop(pool)
        raise
    if own:
        pool.shutdown(wait=True)
    return results


def _stop(pool: ProcessPoolExecutor) -> None:
    """Cancel the queued jobs, end the running ones and wait until every worker is gone."""
    procs = list((getattr(pool, "_processes", None) or {}).values())  # the executor has no public handle
    pool.shutdown(wait=False, cancel_futures=True)
    for p in procs:
        if p.is_alive():
            p.terminate()
    pool.shutdown(wait=True)  # its manager thread joins the workers (a second waiter here could miss their exit)
    for p in procs:
        p.join()


__all__ = ["EvalJob", "JobResult", "run_job", "run_job_in_fresh_env", "run_jobs", "open_pool", "worker_pool",
           "parse_workers", "resolve_workers", "worker_threads", "MAX_AUTO_WORKERS", "START_METHOD"]
