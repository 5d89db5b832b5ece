"""The per-step reward of ``ASVTracking-v1``: its weights and one compiled function of its terms."""

from __future__ import annotations

import math
from dataclasses import dataclass

from numba import njit

# the terms in the order they are summed; the step's info carries each as ``reward_<term>``
REWARD_TERMS: tuple[str, ...] = ("precision", "distance", "effort", "rate")


@dataclass(frozen=True)
class RewardWeights:
    """r = precision * exp(-e / scale_m) + distance * (1 - min(e, max_distance) / max_distance)
    - effort * (alpha / alpha_max)^2 - rate * (d_alpha / (rate_max dt))^2, e = tracking error (m).

    Two tracking terms, so the reward keeps a slope at every error: the exponential one is
    steep at centimetre to decimetre errors (precision once converged: slope precision / scale_m
    per m at e = 0), the linear one keeps a constant slope over the whole convergence phase, up
    to ``max_distance`` (a Gaussian alone is flat beyond ~3x its scale). The tracking part is in
    [0, precision + distance]; with the default weights the whole reward stays positive while
    e < ~43 m (the penalties are at most 0.07), so ending an episode early does not pay there.
    Chosen (0.3.0) so that returns rank the classical controllers as their RMS errors do
    (``tests/asv_gym/test_reward_ranking.py``; the numbers are in ``docs/tasks.md``, "Reward ranking").
    """

    precision: float = 0.5
    scale_m: float = 0.5
    distance: float = 0.5
    effort: float = 0.02
    rate: float = 0.05

    def __post_init__(self) -> None:
        for name in ("precision", "scale_m", "distance", "effort", "rate"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0.0 \
                    or (name == "scale_m" and v == 0.0):
                raise ValueError(f"RewardWeights.{name} = {v!r} must be a finite number "
                                 f"{'> 0' if name == 'scale_m' else '>= 0'}")


# compiled into kernel.observe_vehicle: numba's disk cache of kernel.py does not see an edit here,
# so delete asv_gym/envs/__pycache__/*.nb[ic] after changing it
@njit(cache=True, error_model="numpy")
def reward_terms(track: float, alpha: float, prev_alpha: float, alpha_max: float, rate_step: float,
                 max_distance: float, w_precision: float, scale_m: float, w_distance: float, w_effort: float,
                 w_rate: float) -> tuple[float, float, float, float]:
    """The terms of ``RewardWeights``' formula (``REWARD_TERMS`` order), penalties negative.

    ``rate_step`` is the largest steering change of one control step (rate_max dt). The reward is
    their sum taken left to right, ((precision + distance) + effort) + rate: x + (-y) is x - y
    exactly in IEEE arithmetic, so it is the same number as the formula written with minus signs.
    """
    da = (alpha - prev_alpha) / rate_step
    an = alpha / alpha_max
    return (w_precision * math.exp(-track / scale_m),
            w_distance * (1.0 - min(track, max_distance) / max_distance),
            -(w_effort * an * an),
            -(w_rate * da * da))
