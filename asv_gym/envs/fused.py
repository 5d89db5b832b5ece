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
def single_step(a0, a1, two, amax, episode_steps, out, buf, steps, terminated, *step_args) -> bool:
    """Vehicle 0's control step from the action (a0, a1; a1 only if ``two``); False, with nothing
    changed, if an action entry is not finite (the caller then raises the precise error).
    ``step_args`` are ``kernel.step_vehicle``'s after the vehicle index (``TrackingCore._step_args``);
    ``buf``, ``steps`` and ``terminated`` are three of them, given again by name."""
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
    step_vehicle(0, *step_args)
    out[:N_INFO] = row[E_INFO:E_INFO + N_INFO]
    out[OUT_REWARD] = row[E_REWARD]
    out[OUT_TERMINATED] = 1.0 if terminated[0] else 0.0
    out[OUT_TRUNCATED] = 1.0 if steps[0] >= episode_steps else 0.0
    return True




@njit(cache=True, error_model="numpy")
def write_actions(actions, buf, amax, two) -> bool:
    """Every vehicle's (N, act_dim) action -> its command columns, as ``TrackingCore.set_actions``
    (clip to [-1, 1], then scale, in float64: the same bits); False, with nothing written, if an
    entry is not finite (the caller then raises the precise error)."""
    n, d = actions.shape
    for i in range(n):
        for k in range(d):
            if not math.isfinite(actions[i, k]):
                return False
    for i in range(n):
        x = float(actions[i, 0])
        if x > 1.0:
            x = 1.0
        elif x < -1.0:
            x = -1.0
        buf[i, C_CMD] = x * amax
        if two:
            y = float(actions[i, 1])
            if y > 1.0:
                y = 1.0
            elif y < -1.0:
                y = -1.0
            buf[i, C_CMD + 1] = 0.5 * (y + 1.0)
    return True




@njit(cache=True, error_model="numpy")
def vector_outputs(buf, steps, terminated, episode_steps, rewards, term, trunc, done) -> bool:
    """The vector env's per-step arrays after ``core.advance``, into fresh (N,) arrays: rewards, terminated,
    truncated (``steps >= episode_steps`` and not terminated) and done; returns whether any is done."""
    any_done = False
    for i in range(buf.shape[0]):
        rewards[i] = buf[i, E_REWARD]
        t = terminated[i]
        term[i] = t
        u = (steps[i] >= episode_steps) and not t
        trunc[i] = u
        done[i] = t or u
        any_done = any_done or t or u
    return any_done


@njit(cache=True, error_model="numpy")
def vector_step(actions, amax, two, episode_steps, rewards, term, trunc, done, buf, steps, terminated,
                *step_args) -> int:
    """The vector env's step for the serial kernel without sensors in one call: ``write_actions``, then
    ``kernel.step_vehicle`` for every vehicle (what ``kernel._env_step_serial`` runs), then
    ``vector_outputs``. Returns -1, with nothing changed, for a non-finite action, else 1 if any
    vehicle is done, else 0. ``step_args`` as in ``single_step``."""
    if not write_actions(actions, buf, amax, two):
        return -1
    for i in range(buf.shape[0]):
        step_vehicle(i, *step_args)
    return 1 if vector_outputs(buf, steps, terminated, episode_steps, rewards, term, trunc, done) else 0


__all__ = ["single_step", "write_actions", "vector_outputs", "vector_step", "OUT_REWARD", "OUT_TERMINATED",
           "OUT_TRUNCATED", "OUT_SIZE"]
