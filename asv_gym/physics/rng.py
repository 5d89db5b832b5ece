"""The compiled kernels' random numbers: a per-vehicle SplitMix64 stream (uniforms) and
Box-Muller (normals), drawn by the sea (eq. 10's filter, the drift modulation), the current,
the wind gusts and the sensors.

Each vehicle's stream state is one uint64 seeded at reset from the caller's numpy Generator
(the env's ``np_random``), so a seed determines every draw the kernel makes, independently of
the batch the vehicle runs in (Steele, Lea and Flood 2014, "Fast splittable pseudorandom
number generators"; the constants are those of ``java.util.SplittableRandom``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True, inline="always", error_model="numpy")
def splitmix64_uniform(rng, i) -> float:
    """Next uniform in (0, 1) of vehicle i's SplitMix64 stream (state rng[i], uint64)."""
    z = rng[i] + np.uint64(0x9E3779B97F4A7C15)
    rng[i] = z
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    z = z ^ (z >> np.uint64(31))
    return (float(z >> np.uint64(11)) + 0.5) * (1.0 / 9007199254740992.0)


@njit(cache=True, inline="always", error_model="numpy")
def normal_pair(rng, i):
    """Two independent standard normals from vehicle i's stream (Box-Muller)."""
    u1 = splitmix64_uniform(rng, i)
    u2 = splitmix64_uniform(rng, i)
    r = math.sqrt(-2.0 * math.log(u1))
    a = 2.0 * math.pi * u2
    return r * math.cos(a), r * math.sin(a)


__all__ = ["splitmix64_uniform", "normal_pair"]
