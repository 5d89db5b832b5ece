"""Wave spectra, their sampling into harmonic components, and directional spreading.

* Modified Pierson-Moskowitz and JONSWAP frequency spectra S(w) (m^2 s/rad), as in MSS
  ``waveSpectrum.m`` (types 3 and 7) and DNV-RP-C205 sec. 3.5.5.
* ``sample_frequencies``: stratified inverse-CDF sampling. The spectrum between
  ``W_LOW_FACTOR w0`` and ``W_HIGH_FACTOR w0`` is cut into N bins of equal energy m0 / N;
  component k's frequency is drawn from S(w) restricted to bin k (w_k = F^-1((k + u_k) / N),
  u_k ~ U(0, 1)), and every component carries the same amplitude a = sqrt(2 m0 / N). So the
  elevation variance is m0 exactly (4 std = Hs), the *expected* power spectrum equals S(w)
  exactly (each frequency's density within its bin is S / (m0 / N)), and the frequencies are
  incommensurate: the record does not repeat within an episode (an equally spaced grid
  would repeat every 2 pi / dw).
* ``sample_directions``: the cos-2s spreading function of Longuet-Higgins et al. (1963),
  D(mu) = C(s) cos^{2s}((mu - mu0) / 2) on (-pi, pi], drawn by inverse CDF, one direction per
  component ("single direction per frequency", which avoids the phase locking of a
  frequency x direction grid). Its mean resultant length is E[cos(mu - mu0)] = s / (s + 1)
  (a closed form the tests check). s = inf is a long-crested sea.
"""

from __future__ import annotations

import math
from functools import cache

import numpy as np

SPECTRA = ("mpm", "jonswap")
JONSWAP_GAMMA = 3.3
# frequency band sampled into components, in units of the peak frequency: the modified PM
# spectrum holds 1 - 5e-5 of its energy above 0.55 w0 and 99.8 % below 5 w0
W_LOW_FACTOR = 0.55
W_HIGH_FACTOR = 5.0
DEFAULT_SPREADING_S = 10.0  # s_max of wind waves (Mitsuyasu et al. 1975; Goda 2000, sec. 2.3)


def pm_spectrum(w: np.ndarray, hs_m: float, w0_rad_s: float) -> np.ndarray:
    """Modified Pierson-Moskowitz S(w) = 5/16 Hs^2 w0^4 w^-5 exp(-5/4 (w0/w)^4) (m^2 s/rad).

    Identical to MSS ``waveSpectrum.m`` type 3 (A = 487 Hs^2/T0^4, B = 1949/T0^4).
    """
    w = np.asarray(w, dtype=float)
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
        s = 5.0 / 16.0 * hs_m**2 * w0_rad_s**4 * w**-5.0 * np.exp(-1.25 * (w0_rad_s / w) ** 4)
    return np.where(w > 0, s, 0.0)


def jonswap_spectrum(w: np.ndarray, hs_m: float, w0_rad_s: float, gamma: float = JONSWAP_GAMMA) -> np.ndarray:
    """JONSWAP (DNV-RP-C205 eq. 3.5.5): (1 - 0.287 ln gamma) S_PM gamma^exp(-(w-w0)^2 / (2 s^2 w0^2)).

    s = 0.07 below and 0.09 above the peak (m^2 s/rad).
    """
    w = np.asarray(w, dtype=float)
    sig = np.where(w <= w0_rad_s, 0.07, 0.09)
    peak = gamma ** np.exp(-((w - w0_rad_s) ** 2) / (2 * sig**2 * w0_rad_s**2))
    return (1 - 0.287 * math.log(gamma)) * pm_spectrum(w, hs_m, w0_rad_s) * peak


def spectrum(kind: str, w: np.ndarray, hs_m: float, w0_rad_s: float) -> np.ndarray:
    """S(w) of spectrum ``kind`` ("mpm" or "jonswap") in m^2 s/rad."""
    if kind == "mpm":
        return pm_spectrum(w, hs_m, w0_rad_s)
    if kind == "jonswap":
        return jonswap_spectrum(w, hs_m, w0_rad_s)
    raise ValueError(f"unknown spectrum {kind!r}; valid: {SPECTRA}")


@cache
def _normalised_cdf(kind: str) -> tuple[np.ndarray, np.ndarray]:
    """(w / w0, F) of the spectrum restricted to [W_LOW_FACTOR, W_HIGH_FACTOR] w0, F in [0, 1].

    The spectra are self-similar in (Hs, w0): one table at Hs = 1 m, w0 = 1 rad/s serves all.
    Trapezoidal integration on 20001 points (relative error of F < 1e-7)."""
    x = np.linspace(W_LOW_FACTOR, W_HIGH_FACTOR, 20001)
    s = spectrum(kind, x, 1.0, 1.0)
    f = np.concatenate([[0.0], np.cumsum(0.5 * (s[1:] + s[:-1]) * np.diff(x))])
    return x, f / f[-1]


def sample_frequencies(kind: str, w0_rad_s: float, n: int, rng: np.random.Generator) -> np.ndarray:
    """N component frequencies (rad/s), one drawn from S(w) within each equal-energy bin."""
    x, f = _normalised_cdf(kind)
    q = (np.arange(n) + rng.uniform(0.0, 1.0, n)) / n
    return w0_rad_s * np.interp(q, f, x)


def cos2s_mean_resultant(s: float) -> float:
    """E[cos(mu - mu0)] of the cos-2s spreading function: s / (s + 1) (1 for s = inf)."""
    return 1.0 if math.isinf(s) else s / (s + 1.0)


@cache
def _cos2s_cdf(s: float) -> tuple[np.ndarray, np.ndarray]:
    x = np.linspace(-math.pi, math.pi, 4001)
    d = np.cos(0.5 * x) ** (2.0 * s)
    f = np.concatenate([[0.0], np.cumsum(0.5 * (d[1:] + d[:-1]) * np.diff(x))])
    return x, f / f[-1]


def sample_directions(mean_rad: float, s: float, n: int, rng: np.random.Generator) -> np.ndarray:
    """N directions (rad, the way each component travels) from the cos-2s spreading about
    ``mean_rad``; s = inf gives all N equal to the mean (long-crested sea). The uniforms are
    drawn in both cases so the caller's stream does not depend on s."""
    u = rng.uniform(0.0, 1.0, n)
    if math.isinf(s):
        return np.full(n, float(mean_rad))
    x, f = _cos2s_cdf(float(s))
    return mean_rad + np.interp(u, f, x)


__all__ = ["SPECTRA", "JONSWAP_GAMMA", "pm_spectrum", "jonswap_spectrum", "spectrum", "sample_frequencies",
           "sample_directions", "cos2s_mean_resultant", "DEFAULT_SPREADING_S", "W_LOW_FACTOR", "W_HIGH_FACTOR"]
