"""The single env's step in one compiled call: action row, ``kernel.step_vehicle``, packed results.

``ASVTrackingEnv.step`` (no sensors) calls ``single_step`` once per step: it checks the action is
finite, writes vehicle 0's command row as ``TrackingCore.set_action_row`` did (clip to [-1, 1],
then scale; the same operations, so the same bits), runs ``kernel.step_vehicle`` (what the serial
env kernel runs for N = 1) and packs the info row, the reward, the termination and the truncation
into one float64 array (``OUT_*``), so that the Python side converts all scalars with one
``tolist()``. numba's disk cache of this file does not see edits to ``kernel.py`` or the physics:
delete the ``*.nb[ic]`` files after changing them.
"""

from __future__ import annotations

import math

from numba import njit

from ..physics.simulator import C_CMD
from .kernel import step_vehicle
from .layout import E_INFO, E_REWARD, N_INFO

OUT_REWARD = N_INFO  # the packed array: the info row, then these three
OUT_TERMINATED = N_INFO + 1
OUT_TRUNCATED = N_INFO + 2  # steps >= episode_steps (the env reports it only when not terminated)
OUT_SIZE = N_INFO + 3


@njit(cache=True, error_model="numpy")
def single_step(a0, a1, two, amax, episode_steps, out, buf, comp, hx, rng, status, steps, terminated, obs, ref, work,
                consts) -> bool:
    """Vehicle 0's control step from the action (a0, a1; a1 only if ``two``); False, with nothing
    changed, if an action entry is not finite (the caller then raises the precise error)."""
    if not (math.isfinite(a0) and math.isfinite(a1)):
        return False
    row = buf[0]
    x = a0
    if x > 1.0:
        x = 1.0
    elif x < -1.0:
        x = -1.0
    row[C_CMD] = x * amax
    if two:
        y = a1
        if y > 1.0:
            y = 1.0
        elif y < -1.0:
            y = -1.0
        row[C_CMD + 1] = 0.5 * (y + 1.0)
    step_vehicle(0, buf, comp, hx, rng, status, steps, terminated, obs, ref, work, consts)
    out[:N_INFO] = row[E_INFO:E_INFO + N_INFO]
    out[OUT_REWARD] = row[E_REWARD]
    out[OUT_TERMINATED] = 1.0 if terminated[0] else 0.0
    out[OUT_TRUNCATED] = 1.0 if steps[0] >= episode_steps else 0.0
    return True


__all__ = ["single_step", "OUT_REWARD", "OUT_TERMINATED", "OUT_TRUNCATED", "OUT_SIZE"]
