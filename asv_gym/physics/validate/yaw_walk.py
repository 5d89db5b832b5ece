"""The beam-sea yaw walk: a hull at rest in regular beam waves, heading north, no thrust, mean drift
off, at several amplitudes. Linear seakeeping (Faltinsen 1990, ch. 3) makes every first-order
response proportional to a, and a mean (second-order) yaw moment proportional to a^2; a hull
without yaw restoring then turns at a rate ~ a^2 but cannot turn by tens of degrees in a minute
at a = 5 cm. The measured yaw is compared against that scaling.

Per amplitude: yaw peak-to-peak over the run, the steady yaw amplitude at the wave frequency
(``rao.fit_harmonic`` over whole periods in the second half) and the mean yaw rate there (the
fit's trend).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..params import KayakParams
from .rao import fit_harmonic, run_cases, whole_period_window

DEFAULT_AMPLITUDES_M = (0.01, 0.02, 0.05)
DEFAULT_OMEGA_RAD_S = 4.5
BEAM_SEA_DIRECTION_RAD = math.pi / 2  # toward east, the hull heading north: beta = +90 deg


@dataclass(frozen=True)
class YawWalk:
    """Yaw statistics per amplitude (arrays over ``amplitudes_m``)."""

    omega_rad_s: float
    seconds: float
    amplitudes_m: np.ndarray
    yaw_peak_to_peak_deg: np.ndarray
    yaw_amplitude_deg: np.ndarray  # steady harmonic amplitude at w, second half
    yaw_rate_deg_s: np.ndarray  # mean yaw rate, second half
    roll_amplitude_deg: np.ndarray
    status: np.ndarray


def yaw_walk(params: KayakParams, amplitudes_m: np.ndarray, omega_rad_s: float = DEFAULT_OMEGA_RAD_S,
             seconds: float = 60.0) -> YawWalk:
    """Run the beam-sea cases (one vehicle per amplitude) and measure their yaw."""
    amps = np.asarray(amplitudes_m, dtype=float)
    t, eta, status = run_cases(params, [(omega_rad_s, BEAM_SEA_DIRECTION_RAD, a) for a in amps], seconds)
    win = whole_period_window(t, omega_rad_s)
    tw = t[win]
    basis = np.column_stack([np.ones_like(tw), tw - tw.mean()])
    yaw_pp, yaw_amp, yaw_rate, roll_amp = (np.empty(amps.size) for _ in range(4))
    for i in range(amps.size):
        psi = eta[:, i, 5]
        yaw_pp[i] = math.degrees(psi.max() - psi.min())
        yaw_amp[i] = math.degrees(abs(fit_harmonic(tw, psi[win], omega_rad_s)))
        roll_amp[i] = math.degrees(abs(fit_harmonic(tw, eta[win, i, 3], omega_rad_s)))
        yaw_rate[i] = math.degrees(np.linalg.lstsq(basis, psi[win], rcond=None)[0][1])
    return YawWalk(float(omega_rad_s), float(seconds), amps, yaw_pp, yaw_amp, yaw_rate, roll_amp, status)


def markdown_table(walk: YawWalk) -> str:
    """Rows per amplitude; the 'per a' columns are normalised by the smallest amplitude's, so
    linear scaling reads 1.00 and quadratic a / a_min."""
    a0 = walk.amplitudes_m[0]
    lines = [f"Beam seas (beta = 90 deg), w = {walk.omega_rad_s:g} rad/s, {walk.seconds:g} s, hull at rest, no thrust, "
             "mean drift off.", "",
             "| a (m) | yaw p-p (deg) | p-p / a, rel. | yaw amplitude at w (deg) | amplitude / a, rel. | "
             "mean yaw rate (deg/s) | roll amplitude (deg) | status |",
             "|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for i, a in enumerate(walk.amplitudes_m):
        pp_rel = (walk.yaw_peak_to_peak_deg[i] / a) / (walk.yaw_peak_to_peak_deg[0] / a0)
        amp_rel = (walk.yaw_amplitude_deg[i] / a) / (walk.yaw_amplitude_deg[0] / a0)
        lines.append(f"| {a:g} | {walk.yaw_peak_to_peak_deg[i]:.3g} | {pp_rel:.2f} | {walk.yaw_amplitude_deg[i]:.3g} | "
                     f"{amp_rel:.2f} | {walk.yaw_rate_deg_s[i]:+.3g} | {walk.roll_amplitude_deg[i]:.3g} | "
                     f"{int(walk.status[i])} |")
    return "\n".join(lines)


def to_json_dict(walk: YawWalk) -> dict:
    return {"omega_rad_s": walk.omega_rad_s, "seconds": walk.seconds, "beta_deg": 90.0,
            "amplitudes_m": walk.amplitudes_m.tolist(), "yaw_peak_to_peak_deg": walk.yaw_peak_to_peak_deg.tolist(),
            "yaw_amplitude_deg": walk.yaw_amplitude_deg.tolist(), "yaw_rate_deg_s": walk.yaw_rate_deg_s.tolist(),
            "roll_amplitude_deg": walk.roll_amplitude_deg.tolist(), "status": walk.status.tolist()}


__all__ = ["YawWalk", "yaw_walk", "markdown_table", "to_json_dict", "DEFAULT_AMPLITUDES_M", "DEFAULT_OMEGA_RAD_S"]
