"""Thread set-up that degrades gracefully when the CPU is shared.

numba's parallel kernels (the vector env above ``PARALLEL_THRESHOLD`` vehicles) run on
numba's OpenMP threading layer. libgomp's default lets idle worker threads spin; with a
busy neighbour process (or torch's threads in the same training process) the spinning
threads steal the cores the work needs, and the parallel kernel at N = 1024 fell to 4-15x
below the serial one. ``OMP_WAIT_POLICY=PASSIVE`` makes waiting threads sleep:
idle speed stays close to the spinning default and the loaded speed stays above the serial
kernel. numba's ``workqueue`` layer also avoids spinning but aborts the process when two
Python threads launch parallel kernels at once, so OpenMP with a passive wait policy is the
default here (``docs/speed.md`` has the measurements).

``configure_numba_threading`` runs first thing in ``import asv_gym``; it only fills in
variables the user has not set (``os.environ.setdefault``), and libgomp reads them when
numba starts its thread pool (the first parallel kernel call), so it has to run before that.
``configure_torch_threads`` is for processes that train small MLPs next to the env.
"""

from __future__ import annotations

import os

# (variable, value) pairs set when absent: passive waiting for libgomp (numba's omp layer)
NUMBA_THREAD_DEFAULTS: tuple[tuple[str, str], ...] = (("OMP_WAIT_POLICY", "PASSIVE"),)
# variables that mean "the user chose the intra-op thread count": configure_torch_threads keeps it
TORCH_THREAD_VARIABLES: tuple[str, ...] = ("OMP_NUM_THREADS", "MKL_NUM_THREADS")


def numba_pool_started() -> bool:
    """True once numba has launched its thread pool (then the wait policy can no longer change)."""
    import sys

    parallel = sys.modules.get("numba.np.ufunc.parallel")
    return bool(parallel is not None and getattr(parallel, "_is_initialized", False))


def parallel_kernel_useful() -> bool:
    """False when numba has a single thread (``NUMBA_NUM_THREADS=1``, ``numba.set_num_threads(1)``, one CPU).

    The env then runs its serial kernel at every N: the parallel one would only add the
    thread pool's launch and barrier to each call.
    """
    import numba

    return numba.get_num_threads() > 1


def configure_numba_threading() -> dict[str, str]:
    """Fill in ``NUMBA_THREAD_DEFAULTS`` for variables that are unset; returns those it set.

    A variable the user exported (any value, even empty) is left alone. Called by
    ``import asv_gym``; calling it again is harmless.
    """
    set_now: dict[str, str] = {}
    for name, value in NUMBA_THREAD_DEFAULTS:
        if name not in os.environ:
            os.environ[name] = value
            set_now[name] = value
    return set_now


def configure_torch_threads(num_threads: int = 1) -> int:
    """Set torch's intra-op threads to ``num_threads`` unless the user chose a count; returns the count in force.

    The policies trained here are MLPs of a few thousand weights: one thread does a forward
    pass in microseconds, and more threads only compete with the env's numba threads in the
    same process. An exported ``OMP_NUM_THREADS`` or ``MKL_NUM_THREADS`` (which torch reads
    at start-up) counts as the user's choice and is kept.
    """
    import torch

    if isinstance(num_threads, bool) or not isinstance(num_threads, int) or num_threads < 1:
        raise ValueError(f"num_threads = {num_threads!r} must be an integer >= 1")
    if not any(os.environ.get(v) for v in TORCH_THREAD_VARIABLES):
        torch.set_num_threads(num_threads)
    return torch.get_num_threads()


configure_numba_threading()  # on import: ``asv_gym/__init__.py`` imports this module first

__all__ = ["configure_numba_threading", "parallel_kernel_useful", "configure_torch_threads", "numba_pool_started",
           "NUMBA_THREAD_DEFAULTS", "TORCH_THREAD_VARIABLES"]
