"""Serial and parallel numba compilations of one kernel (``compile_twice``): the simulator's, the env's and
the sensors' batch kernels."""

from __future__ import annotations

from numba import njit


def compile_twice(py_func):
    """(serial, parallel) numba compilations of one Python function.

    Each gets its own ``__qualname__``: numba's on-disk cache is keyed by it, and two
    dispatchers of one function would otherwise load each other's machine code.
    """
    out = []
    for parallel in (False, True):
        f = type(py_func)(py_func.__code__, py_func.__globals__, py_func.__name__, py_func.__defaults__,
                          py_func.__closure__)
        f.__qualname__ = f"{py_func.__qualname__}_{'parallel' if parallel else 'serial'}"
        out.append(njit(cache=True, parallel=parallel, error_model="numpy")(f))
    return tuple(out)


__all__ = ["compile_twice"]
