"""Observation layout of ``ASVTracking-v1`` and its public decoder.

The observation is a float32 vector; every entry is clipped to the finite bounds below
(documented, so the observation never leaves the declared Box). Errors are expressed in
the reference frame at time t (along = the reference's heading, cross = 90 deg to
starboard of it); the preview gives the reference position at t + j * preview_dt in the
hull's horizontal frame (x forward, y starboard; roll and pitch ignored).

==== =========================== ====== ===========================================
idx  name                        unit   bounds
==== =========================== ====== ===========================================
0    along_track_error           m      +/- max_distance (hull ahead of ref: > 0)
1    cross_track_error           m      +/- max_distance (starboard of ref: > 0)
2    heading_error               rad    +/- pi (psi - psi_ref, wrapped)
3-5  u, v, w                     m/s    +/- 6 (body surge, sway, heave)
6-8  p, q, r                     rad/s  +/- 10 (body roll, pitch, yaw rates)
9    roll (phi)                  rad    +/- pi/2
10   pitch (theta)               rad    +/- pi/2
11   steering_angle (alpha_r)    rad    +/- max_steering_angle
12   thrust_fraction             -      [0, 1] of static thrust
13   reference_speed             m/s    [0, 6]
14   reference_curvature         1/m    +/- 1 (> 0: turning to starboard)
15+  preview (x_1, y_1, ...)     m      +/- PREVIEW_BOUND_M, n_preview points
last cross_track_integral        m s    +/- INTEGRAL_BOUND_M_S (``observation_memory="integral"`` only)
==== =========================== ====== ===========================================

``cross_track_integral`` is a leaky integral of the observed cross-track error,
I_k = exp(-dt / tau) I_(k-1) + dt e_k with tau = ``INTEGRAL_TIME_CONSTANT_S`` (60 s), reset to
0 with the episode and clipped to its bounds (anti-windup). It is the memory a feedback
policy needs to cancel a slowly varying disturbance (current, wind, wave drift, a steering
offset), as the integral term of a PID does: in steady state under a constant bias it settles
at tau times the residual offset. It is the only entry that makes the observation odd-sized,
so ``decode_observation`` tells the two layouts apart by the size's parity.
"""

from __future__ import annotations

import math

import numpy as np

OBS_NAMES: tuple[str, ...] = ("along_track_error", "cross_track_error", "heading_error", "u", "v", "w",
                              "p", "q", "r", "roll", "pitch", "steering_angle", "thrust_fraction",
                              "reference_speed", "reference_curvature")
N_BASE_OBS = len(OBS_NAMES)
PREVIEW_BOUND_M = 200.0
INTEGRAL_TIME_CONSTANT_S = 60.0
INTEGRAL_BOUND_M_S = 10.0 * INTEGRAL_TIME_CONSTANT_S  # a 10 m steady offset; beyond it, anti-windup
OBSERVATION_MEMORIES = (None, "integral")
(O_ALONG, O_CROSS, O_HEADING, O_U, O_V, O_W, O_P, O_Q, O_R, O_ROLL, O_PITCH, O_ALPHA, O_THRUST,
 O_REF_SPEED, O_REF_KAPPA) = range(N_BASE_OBS)


def observation_size(n_preview: int, memory: str | None = None) -> int:
    return N_BASE_OBS + 2 * n_preview + (memory == "integral")


def observation_bounds(max_distance_m: float, max_steering_rad: float, n_preview: int,
                       memory: str | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(low, high) float32 arrays of the observation Box."""
    hi = np.array([max_distance_m, max_distance_m, math.pi, 6.0, 6.0, 6.0, 10.0, 10.0, 10.0,
                   math.pi / 2, math.pi / 2, max_steering_rad, 1.0, 6.0, 1.0]
                  + [PREVIEW_BOUND_M] * (2 * n_preview) + [INTEGRAL_BOUND_M_S] * (memory == "integral"),
                  dtype=np.float32)
    lo = -hi
    lo[O_THRUST] = 0.0
    lo[O_REF_SPEED] = 0.0
    return lo, hi


def decode_observation(obs: np.ndarray) -> dict[str, np.ndarray]:
    """Split an observation (d,) or a batch (N, d) into named fields.

    Returns arrays of shape () or (N,) for each name in ``OBS_NAMES``, plus ``preview``
    of shape (P, 2) or (N, P, 2), plus ``cross_track_integral`` when the observation has it
    (an odd size: ``observation_memory="integral"``).
    """
    o = np.asarray(obs)
    if o.ndim not in (1, 2) or o.shape[-1] < N_BASE_OBS:
        raise ValueError(
            f"observation of shape {o.shape} is not an ASVTracking observation: expected (d,) or (N, d) "
            f"with d = {N_BASE_OBS} + 2 * n_preview (+ 1 with observation_memory='integral')")
    memory = (o.shape[-1] - N_BASE_OBS) % 2 == 1
    out = {name: o[..., i] for i, name in enumerate(OBS_NAMES)}
    end = o.shape[-1] - memory
    out["preview"] = o[..., N_BASE_OBS:end].reshape(*o.shape[:-1], -1, 2)
    if memory:
        out["cross_track_integral"] = o[..., end]
    return out
