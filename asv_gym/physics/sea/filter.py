"""The paper's eq. 10: Fossen's linear second-order wave model (``wave_model="filter"``).

    h(s) = K_w s / (s^2 + 2 lambda w0 s + w0^2),   K_w = 2 lambda w0 sigma,  sigma = sqrt(max S)

driven by white noise gives the wave elevation at the hull. ``w0`` is the spectrum's peak
frequency and ``lambda`` is fitted to the spectrum's shape by least squares
(``fit_damping_ratio``: 0.257 for modified Pierson-Moskowitz, 0.102 for JONSWAP gamma 3.3,
independent of Hs and Tp; as MSS ``exLinspec.m``).

Choices where the paper is silent (tested in ``tests/asv_gym/physics/sea``):

* **Intensity.** The driving noise is scaled so that the stationary elevation variance is the
  spectrum's m0 = Hs^2 / 16 exactly (4 std = Hs); with unit-intensity noise it would be
  lambda w0 sigma^2, 37 % (MPM) / 32 % (JONSWAP) of m0 (docs/sources.md §3's pitfall).
* **Exact discretisation.** In normalised coordinates z = [w x1, x2] (x2 the elevation, x1 its
  integral, so z1 is the quadrature component, a quarter period from the elevation, with the
  same variance) z_dot = w [[0, 1], [-1, -2 lambda]] z + [0, K] n is advanced with the
  closed-form transition Phi and process-noise covariance Q = m0 (I - Phi Phi^T): exact for any
  step, so the statistics do not depend on the physics step.
* **Encounter frequency.** The filter runs at w_e = |w0 - w0^2 U cos(beta) / g| (MSS
  ``encounter.m``; beta the mean wave direction relative to the heading, 0 = following sea),
  floored at 0.1 w0 and recomputed every control step.
* **Loads.** One elevation drives all six DOF coherently, with the hull's complex excitation
  X_i(w0, beta) from the hydrodynamic database (``hull.database``) at the peak frequency:
  tau_i = Re(X_i (zeta_lp + i zeta_q,lp)) for the narrow-band signal zeta = A cos(theta),
  zeta_q = A sin(theta). (Fossen's textbook drives each DOF by its own noise; one elevation
  keeps heave, pitch and the horizontal loads in their physical phase with the wave.)
* **The heave over-excitation, fixed at its root.** Eq. 10's spectrum decays as w^-2 above the
  peak (the real sea as w^-5), so its elevation has an infinite velocity variance (the
  integral of w^2 |h|^2 diverges) and, with a constant peak-frequency gain, it drove the hull's
  12-13 rad/s heave resonance hard (heave-velocity spread 3.2 m/s in code 6 against the sea's
  sqrt(m2) = 0.98 m/s). A real hull does not feel that tail: waves shorter than the hull average
  out along it, and the database's heave excitation falls with frequency; nor does a real sea
  have eq. 10's tail. So the loads see the elevation through a first-order low-pass at
  w_c = min(w_hull, 2 w0): w_hull the database's heave roll-off (where |X_3| has fallen to
  1/sqrt(2) of its long-wave value: 2.2 rad/s for this hull), 2 w0 where eq. 10's tail starts to
  exceed the modified PM spectrum (by 2x at 2.4 w0, 5x at 4 w0). The excitation at the encounter
  frequency is divided by the low-pass's response there, X / H(i w_e), so the loads at the peak
  are unchanged. The load spectrum then decays as w^-4 and the heave velocity is finite: a
  free-floating hull in long-crested beam seas of code 6 has a heave-velocity spread of 0.86 m/s
  (the spectral model: 0.91 m/s; with w_c = 3 w0: 1.01 m/s; the old model: 3.2 m/s).
* **Water velocity.** The orbital velocity at the hull is w0 zeta (horizontal, along the mean
  direction) and w0 zeta_q (vertical, down), times e^{-k T / 2}.
"""

from __future__ import annotations

import math
from functools import cache

import numpy as np
from numba import njit
from scipy.optimize import minimize_scalar

from ..params import GRAVITY_M_S2
from ..rng import normal_pair
from .layout import S_DIR, S_LAMBDA, S_M0, S_W0, W_Z1, W_Z2
from .spectra import spectrum

LOAD_LOWPASS_PEAK_FACTOR = 2.0  # w_c <= 2 w0 (module docstring)


def filter_psd(w: np.ndarray, w0_rad_s: float, lam: float, sigma: float) -> np.ndarray:
    """|h(jw)|^2 of eq. 10 with K_w = 2 lambda w0 sigma (peaks at sigma^2 at w = w0)."""
    kw = 2 * lam * w0_rad_s * sigma
    return (kw * w) ** 2 / ((w0_rad_s**2 - w**2) ** 2 + (2 * lam * w0_rad_s * w) ** 2)


@cache
def fit_damping_ratio(kind: str) -> float:
    """Least-squares fit of eq. 10's lambda to a spectrum (as MSS ``exLinspec.m`` does).

    The spectra are self-similar in (Hs, w0), so the fit is done once at Hs = 1 m,
    w0 = 1 rad/s over 0.2..4 w0.
    """
    w = np.linspace(0.2, 4.0, 800)
    s = spectrum(kind, w, 1.0, 1.0)
    sigma = math.sqrt(s.max())
    res = minimize_scalar(lambda lam: float(np.sum((filter_psd(w, 1.0, lam, sigma) - s) ** 2)),
                          bounds=(0.01, 1.0), method="bounded", options={"xatol": 1e-6})
    return float(res.x)


@njit(cache=True, inline="always", error_model="numpy")
def encounter_frequency(w0: float, u_m_s: float, beta_rad: float) -> float:
    """w_e = |w0 - w0^2 U cos(beta) / g|, floored at 0.1 w0 (rad/s); beta = 0 following sea."""
    we = abs(w0 - w0 * w0 * u_m_s * math.cos(beta_rad) / GRAVITY_M_S2)
    return max(we, 0.1 * w0)


@njit(cache=True, error_model="numpy")
def wave_filter_coefficients(sea, w):
    """Exact one-step transition of eq. 10 at frequency ``w`` (rad/s) over the step ``h``
    folded into ``w`` by the caller: returns (f11, f12, f21, f22, l11, l21, l22), Phi in closed
    form for the normalised state and the Cholesky factor of Q = m0 (I - Phi Phi^T).

    ``sea`` is the vehicle's sea vector; ``w`` is w_e h, the encounter frequency times the step.
    """
    m0 = sea[S_M0]
    lam = sea[S_LAMBDA]
    sd = lam * w
    wd = w * math.sqrt(1.0 - lam * lam)
    e = math.exp(-sd)
    c = math.cos(wd)
    s = math.sin(wd)
    f11 = e * (c + sd / wd * s)
    f12 = e * (w / wd * s)
    f21 = -f12
    f22 = e * (c - sd / wd * s)
    q11 = m0 * (1.0 - f11 * f11 - f12 * f12)
    q21 = -m0 * (f11 * f21 + f12 * f22)
    q22 = m0 * (1.0 - f21 * f21 - f22 * f22)
    l11 = math.sqrt(max(q11, 0.0))
    l21 = q21 / l11 if l11 > 0.0 else 0.0
    l22 = math.sqrt(max(q22 - l21 * l21, 0.0))
    return f11, f12, f21, f22, l11, l21, l22


@njit(cache=True, inline="always", error_model="numpy")
def wave_filter_advance(wave, rng, i, coef) -> None:
    """z <- Phi z + L n with n ~ N(0, I): one exact step of eq. 10 (vehicle i's stream)."""
    f11, f12, f21, f22, l11, l21, l22 = coef
    n1, n2 = normal_pair(rng, i)
    z1, z2 = wave[W_Z1], wave[W_Z2]
    wave[W_Z1] = f11 * z1 + f12 * z2 + l11 * n1
    wave[W_Z2] = f21 * z1 + f22 * z2 + l21 * n1 + l22 * n2


def encounter_of(sea: np.ndarray, u_m_s: float, psi_rad: float) -> float:
    """Python-side encounter frequency of a vehicle's mean wave (rad/s)."""
    return float(encounter_frequency(float(sea[S_W0]), u_m_s, float(sea[S_DIR]) - psi_rad))


__all__ = ["LOAD_LOWPASS_PEAK_FACTOR", "filter_psd", "fit_damping_ratio", "encounter_frequency",
           "wave_filter_coefficients", "wave_filter_advance"]
