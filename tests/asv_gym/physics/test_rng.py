"""The kernel's random numbers: SplitMix64 against a plain-Python transcription of
``java.util.SplittableRandom`` (and its published first output), Box-Muller against ``math``."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

from asv_gym.physics.rng import normal_pair, splitmix64_uniform

MASK = (1 << 64) - 1


def _splitmix64(state: int) -> tuple[int, int]:
    """(new state, 64-bit output) of SplitMix64 (Steele, Lea and Flood 2014), in Python ints."""
    state = (state + 0x9E3779B97F4A7C15) & MASK
    z = state
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK
    return state, z ^ (z >> 31)


def test_splitmix64_matches_the_reference_stream():
    assert _splitmix64(0)[1] == 0xE220A8397B1DCDAF  # the published first output for seed 0
    for seed in (0, 1, 0xDEADBEEF, MASK):
        rng = np.array([0, seed], dtype=np.uint64)
        s = seed
        for _ in range(50):
            s, z = _splitmix64(s)
            assert splitmix64_uniform(rng, 1) == ((z >> 11) + 0.5) / 2.0**53
            assert int(rng[1]) == s and int(rng[0]) == 0  # only vehicle i's state moves


def test_normal_pair_is_box_muller_of_two_consecutive_uniforms():
    rng = np.array([12345], dtype=np.uint64)
    ref = rng.copy()
    for _ in range(20):
        u1, u2 = splitmix64_uniform(ref, 0), splitmix64_uniform(ref, 0)
        n1, n2 = normal_pair(rng, 0)
        r = math.sqrt(-2.0 * math.log(u1))
        assert n1 == pytest.approx(r * math.cos(2 * math.pi * u2), rel=1e-14, abs=1e-15)
        assert n2 == pytest.approx(r * math.sin(2 * math.pi * u2), rel=1e-14, abs=1e-15)


def test_normal_pairs_are_standard_normal():
    rng = np.array([7], dtype=np.uint64)
    x = np.array([normal_pair(rng, 0) for _ in range(20000)]).ravel()
    # 40000 draws: the KS test at 1 %; mean and std to ~4 standard errors (0.005 / 0.0035)
    assert stats.kstest(x, "norm").pvalue > 0.01
    assert abs(x.mean()) < 0.02 and abs(x.std() - 1.0) < 0.015
