"""Second-order mean wave drift and its slow variation.

Mean drift force of a wall-sided body in regular waves of amplitude a (Faltinsen 1990,
*Sea Loads on Ships and Offshore Structures*, eq. 5.27 and its deep-water asymptote):

    F = 1/2 rho g a^2 L_f R (1 - exp(-2 k T))

along the direction the waves travel, with T the draft, L_f = L |sin beta| + B |cos beta| the
breadth of the waterline facing the waves (eq. 5.27 integrates over the weather side: the hull's
length in beam seas, its beam in head seas) and R the fraction of the incident energy a
round-bilged kayak reflects (an estimate, ``KayakParams.drift_reflection_coefficient``).

**Amplitude convention (irregular sea).** The mean drift of an irregular sea is the sum of the
components' regular-wave drifts, 1/2 rho g sum_k a_k^2 (...), where sum_k a_k^2 / 2 = m0 =
Hs^2 / 16. So a narrow-band sea of significant height Hs has the drift of a regular wave of
amplitude a = sqrt(2 m0) = Hs / (2 sqrt 2), not Hs / 2 (which doubles it): the spectral model
sums the components, the filter model uses m0 at the peak wavenumber.

**Slow variation.** The drift is multiplied by (1 + delta), delta a first-order Gauss-Markov
process (time constant and relative std in ``KayakParams``) clipped to [-1, 1]: the bounded
random walk Fossen (2021, sec. 10.2.3) uses for slowly varying drift, stepped exactly once per
control step.
"""

from __future__ import annotations

import math

from numba import njit

from ..params import GRAVITY_M_S2, P_BWL, P_DRIFT_STD, P_DRIFT_TC, P_LWL, RHO_WATER_KG_M3
from ..rng import normal_pair
from .layout import W_DELTA


def drift_coefficient_n_m(amplitude_m: float, wavenumber_rad_m: float, draft_m: float, reflection: float) -> float:
    """1/2 rho g a^2 R (1 - exp(-2 k T)): mean drift force per metre of facing waterline (N/m)."""
    return (0.5 * RHO_WATER_KG_M3 * GRAVITY_M_S2 * amplitude_m**2 * reflection
            * (1.0 - math.exp(-2.0 * wavenumber_rad_m * draft_m)))


@njit(cache=True, inline="always", error_model="numpy")
def facing_length_m(cb: float, sb: float, P) -> float:
    """L_f = L |sin beta| + B |cos beta|: the waterline breadth facing waves at relative angle beta."""
    return P[P_LWL] * abs(sb) + P[P_BWL] * abs(cb)


@njit(cache=True, inline="always", error_model="numpy")
def drift_advance(wave, rng, i, dt, P) -> None:
    """Exact first-order Gauss-Markov step of the drift modulation over dt, clipped to [-1, 1]."""
    a = math.exp(-dt / P[P_DRIFT_TC])
    n, _ = normal_pair(rng, i)
    d = a * wave[W_DELTA] + P[P_DRIFT_STD] * math.sqrt(1.0 - a * a) * n
    wave[W_DELTA] = min(1.0, max(-1.0, d))


__all__ = ["drift_coefficient_n_m", "facing_length_m", "drift_advance"]
