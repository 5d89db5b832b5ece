"""Sea states: WMO sea-state codes 0-6 and the two presets for the paper's experiment day.

A sea state is a *distribution*; ``sample_sea`` draws one realisation (Hs within the code's
range, mean wave direction, the kernel's noise seed and, for the spectral model, the harmonic
components' frequencies, directions and phases) from the caller's numpy Generator, so a sea
state plus a seed determine the realisation.

WMO / Douglas codes (docs/sources.md §3): Hs is drawn uniformly in the code's range; the peak
period follows the fully developed Pierson-Moskowitz relation w0 = 1.25 / sqrt(Hs)
(Tp = 5.03 sqrt(Hs)), a lower bound for real seas; the spectrum is modified
Pierson-Moskowitz. Code 0 is flat calm (no waves, no drift).

The paper's experiment day: "wave height and frequency were about 80 cm and 0.5 Hz".

* ``"paper"``: taken literally: Hs = 0.8 m, peak frequency 0.5 Hz (w0 = pi rad/s,
  Tp = 2 s), JONSWAP gamma = 3.3. This sea is nearly breaking: w0 sqrt(Hs) = 2.81, far
  above the 1.25..1.75 of physical seas; steepness Hs / lambda_p = 1/7.8, wavelength 6.2 m.
  Kept because it is what the paper states.
* ``"paper_consistent"``: the physically consistent reading. "80 cm" is the largest wave
  height seen (for a few hundred waves, H_max ~ 1.86 Hs, Rayleigh), so Hs = 0.43 m; the
  peak sits at the steep end of physical wind seas, w0 sqrt(Hs) = 1.75 (w0 = 2.67 rad/s,
  0.42 Hz, Tp = 2.35 s), JONSWAP gamma = 3.3. Heading into it at the 1.7 m/s cruise speed
  the kayak *encounters* 0.5-0.6 Hz, the "0.5 Hz" felt on board.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..params import GRAVITY_M_S2, KayakParams
from .filter import fit_damping_ratio
from .layout import WAVE_MODELS
from .spectra import DEFAULT_SPREADING_S, JONSWAP_GAMMA, sample_directions, sample_frequencies


@dataclass(frozen=True)
class SeaState:
    """A named sea-state distribution."""

    name: str
    code: int  # WMO code; the paper presets carry their nearest code (3 and 2)
    description: str
    hs_range_m: tuple[float, float]
    spectrum: str  # "mpm" or "jonswap"
    w0_rad_s: float | None = None  # fixed peak frequency; None -> PM relation 1.25 / sqrt(Hs)


SEA_STATES: dict[str, SeaState] = {
    "0": SeaState("0", 0, "calm (glassy)", (0.0, 0.0), "mpm"),
    "1": SeaState("1", 1, "calm (rippled)", (0.0, 0.1), "mpm"),
    "2": SeaState("2", 2, "smooth (wavelets)", (0.1, 0.5), "mpm"),
    "3": SeaState("3", 3, "slight", (0.5, 1.25), "mpm"),
    "4": SeaState("4", 4, "moderate", (1.25, 2.5), "mpm"),
    "5": SeaState("5", 5, "rough", (2.5, 4.0), "mpm"),
    "6": SeaState("6", 6, "very rough", (4.0, 6.0), "mpm"),
    "paper": SeaState("paper", 3, "paper's experiment day, literal (0.8 m, 0.5 Hz; nearly breaking)",
                      (0.8, 0.8), "jonswap", math.pi),
    "paper_consistent": SeaState("paper_consistent", 2,
                                 "paper's experiment day, consistent reading (Hs 0.43 m, 0.42 Hz)",
                                 (0.43, 0.43), "jonswap", 1.75 / math.sqrt(0.43)),
}
SEA_STATE_NAMES: tuple[str, ...] = tuple(SEA_STATES)
PM_PEAK_CONSTANT = 1.25  # w0 sqrt(Hs) of a fully developed PM sea, rad/s m^0.5


def get_sea_state(sea_state: int | str) -> SeaState:
    """Look up a sea state by WMO code (0-6, int or str) or preset name."""
    if isinstance(sea_state, (bool, np.bool_)):
        raise ValueError(f"unknown sea state {sea_state!r}; valid: 0-6, {', '.join(map(repr, SEA_STATE_NAMES[7:]))}")
    key = str(int(sea_state)) if isinstance(sea_state, (int, np.integer)) else str(sea_state)
    if key not in SEA_STATES:
        raise ValueError(
            f"unknown sea state {sea_state!r}; valid: WMO codes 0-6 or "
            f"{', '.join(map(repr, SEA_STATE_NAMES[7:]))}")
    return SEA_STATES[key]


@dataclass(frozen=True, eq=False)
class SeaRealisation:
    """One drawn sea: what the kernel needs plus what ``info['sea']`` reports.

    ``frequencies_rad_s``, ``directions_rad``, ``amplitudes_m`` and ``phases_rad`` are the
    harmonic components of the spectral model (empty for the filter model and calm water).
    """

    name: str
    code: int
    spectrum: str
    hs_m: float
    w0_rad_s: float
    damping_ratio: float  # eq. 10's lambda
    direction_rad: float  # mean direction the waves travel toward, NED (0 = toward north)
    noise_seed: int  # seed of the kernel's per-vehicle SplitMix64 stream
    wave_model: str = "spectral"
    spreading_s: float = DEFAULT_SPREADING_S
    frequencies_rad_s: np.ndarray = field(default_factory=lambda: np.zeros(0))
    directions_rad: np.ndarray = field(default_factory=lambda: np.zeros(0))
    amplitudes_m: np.ndarray = field(default_factory=lambda: np.zeros(0))
    phases_rad: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @property
    def tp_s(self) -> float:
        return 2 * math.pi / self.w0_rad_s if self.w0_rad_s > 0 else 0.0

    @property
    def wavenumber_rad_m(self) -> float:
        return self.w0_rad_s**2 / GRAVITY_M_S2

    @property
    def m0_m2(self) -> float:
        return self.hs_m**2 / 16.0

    def info(self) -> dict[str, float | int | str]:
        return {"name": self.name, "code": self.code, "spectrum": self.spectrum, "hs_m": self.hs_m,
                "tp_s": self.tp_s, "w0_rad_s": self.w0_rad_s, "direction_rad": self.direction_rad,
                "wave_model": self.wave_model, "spreading_s": self.spreading_s,
                "n_components": int(self.frequencies_rad_s.size)}


def sample_sea(sea_state: int | str, rng: np.random.Generator, params: KayakParams | None = None,
               direction_rad: float | None = None, wave_model: str = "spectral", n_components: int = 32,
               spreading_s: float = DEFAULT_SPREADING_S) -> SeaRealisation:
    """Draw one realisation of ``sea_state`` from ``rng`` (the env's seeded Generator).

    The draws are always made in the same order (Hs, mean direction, noise seed, then for the
    spectral model the components' frequencies, directions and phases), so that a fixed
    direction does not shift the stream. ``params`` is accepted for symmetry with the kernel
    (the realisation does not depend on the hull).
    """
    del params
    if wave_model not in WAVE_MODELS:
        raise ValueError(f"unknown wave_model {wave_model!r}; valid: {', '.join(map(repr, WAVE_MODELS))}")
    ss = get_sea_state(sea_state)
    lo, hi = ss.hs_range_m
    hs = float(rng.uniform(lo, hi)) if hi > lo else float(lo)
    drawn_dir = float(rng.uniform(-math.pi, math.pi))
    seed = int(rng.integers(0, 2**63 - 1, dtype=np.int64))
    direction = drawn_dir if direction_rad is None else float(direction_rad)
    if hs <= 0.0:
        return SeaRealisation(ss.name, ss.code, ss.spectrum, 0.0, 0.0, 0.0, direction, seed, wave_model, spreading_s)
    w0 = ss.w0_rad_s if ss.w0_rad_s is not None else PM_PEAK_CONSTANT / math.sqrt(hs)
    lam = fit_damping_ratio(ss.spectrum)
    if wave_model == "filter":
        return SeaRealisation(ss.name, ss.code, ss.spectrum, hs, w0, lam, direction, seed, wave_model, spreading_s)
    freqs = sample_frequencies(ss.spectrum, w0, n_components, rng)
    dirs = sample_directions(direction, spreading_s, n_components, rng)
    phases = rng.uniform(-math.pi, math.pi, n_components)
    amps = np.full(n_components, math.sqrt(2.0 * hs * hs / 16.0 / n_components))
    return SeaRealisation(ss.name, ss.code, ss.spectrum, hs, w0, lam, direction, seed, wave_model, spreading_s,
                          freqs, dirs, amps, phases)


__all__ = ["SeaState", "SeaRealisation", "SEA_STATES", "SEA_STATE_NAMES", "get_sea_state",
           "sample_sea", "JONSWAP_GAMMA", "PM_PEAK_CONSTANT"]
