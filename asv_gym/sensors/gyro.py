"""Rate gyro (InvenSense MPU-6050 class, ``config.py``): body rates with bias and white noise.

Body rates [p, q, r] of the delayed truth + bias + white noise. The bias is a per-episode
constant drawn N(0, sigma_b^2) at reset (``SensorSuite.reset``) plus a random walk of density
q_b (b += q_b sqrt(dt) n per sample). The white noise is that of the average of the samples over
the reading interval T_avg = max(1 / rate, control_dt): sigma = ND / sqrt(T_avg) (ND the rate
noise density; ``SensorSuite`` packs sigma). Draw order per sample: the three bias steps, then
the three white noises.
"""

from __future__ import annotations

import math

from numba import njit

from ..physics.rng import normal_pair
from .layout import Q_QB, Q_SG


@njit(cache=True, inline="always", error_model="numpy")
def gyro_sample(truth, bias, dt_bias_s, rng, i, Q, out) -> None:
    """Step the bias random walk over ``dt_bias_s`` and write [p, q, r] + bias + white noise
    (rad/s) of the delayed 12-state ``truth`` into ``out``."""
    qb = Q[Q_QB] * math.sqrt(dt_bias_s)
    b1, b2 = normal_pair(rng, i)
    b3, g1 = normal_pair(rng, i)
    g2, g3 = normal_pair(rng, i)
    bias[0] += qb * b1
    bias[1] += qb * b2
    bias[2] += qb * b3
    out[0] = truth[9] + bias[0] + Q[Q_SG] * g1
    out[1] = truth[10] + bias[1] + Q[Q_SG] * g2
    out[2] = truth[11] + bias[2] + Q[Q_SG] * g3


__all__ = ["gyro_sample"]
