"""The envs' steps in one compiled call each: action rows, ``kernel.step_vehicle``, packed results.

``ASVTrackingEnv.step`` (no sensors; with sensors ``fused_sensors.single_sensor_step``, the same way) calls
``single_step`` once per step, through its C entry point
``c_single_step`` where the arrays allow (one table of addresses instead of 14 unboxed arguments): it
checks the action is finite, writes vehicle 0's command row as ``TrackingCore.set_action_row`` did
(clip to [-1, 1], then scale; the same operations, so the same bits), runs ``kernel.step_vehicle``
(what the serial env kernel runs for N = 1) and packs the info row, the reward, the termination and
the truncation into one float64 array (``OUT_*``), so that the Python side converts all scalars with
one ``tolist()``. ``ASVTrackingVectorEnv.step`` calls ``vector_step`` (serial kernel, no sensors or
integral memory; else ``write_actions``, ``core.advance`` and ``vector_outputs``): the commands as
``TrackingCore.set_actions`` wrote them, the step, and rewards / terminated / truncated / done into
fresh arrays. numba's disk cache of this file does not see edits to ``kernel.py`` or the physics:
delete the ``*.nb[ic]`` files after changing them.
"""

from __future__ import annotations

import ctypes
import math
from typing import Any

import numpy as np
from numba import carray, cfunc, njit, types
from numba.core.extending import intrinsic

from ..physics.simulator import C_CMD
from .kernel import step_vehicle
from .layout import E_INFO, E_REWARD, N_INFO, OUT_REWARD, OUT_SIZE, OUT_TERMINATED, OUT_TRUNCATED


@njit(cache=True, error_model="numpy")
def command_row(a0, a1, two, amax, row) -> bool:
    """Vehicle 0's command columns from the action (a0, a1; a1 only if ``two``), as
    ``TrackingCore.set_action_row`` wrote them (clip to [-1, 1], then scale: the same bits); False, with
    nothing written, if an action entry is not finite (the caller then raises the precise error)."""
    if not (math.isfinite(a0) and math.isfinite(a1)):
        return False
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
    return True


@njit(cache=True, error_model="numpy")
def pack_results(out, row, steps, terminated, episode_steps) -> None:
    """Vehicle 0's info row, reward, termination and truncation into ``out`` (``OUT_*``)."""
    out[:N_INFO] = row[E_INFO:E_INFO + N_INFO]
    out[OUT_REWARD] = row[E_REWARD]
    out[OUT_TERMINATED] = 1.0 if terminated[0] else 0.0
    out[OUT_TRUNCATED] = 1.0 if steps[0] >= episode_steps else 0.0


@njit(cache=True, error_model="numpy")
def single_step(a0, a1, two, amax, episode_steps, out, buf, steps, terminated, *step_args) -> bool:
    """Vehicle 0's control step from the action (a0, a1; a1 only if ``two``); False, with nothing
    changed, if an action entry is not finite (the caller then raises the precise error).
    ``step_args`` are ``kernel.step_vehicle``'s after the vehicle index (``TrackingCore._step_args``);
    ``buf``, ``steps`` and ``terminated`` are three of them, given again by name."""
    if not command_row(a0, a1, two, amax, buf[0]):
        return False
    step_vehicle(0, *step_args)
    pack_results(out, buf[0], steps, terminated, episode_steps)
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


# --- the same step through a C entry point ------------------------------------------------------------
# numba's dispatcher unboxes each of single_step's 14 arrays on every call (type check, a reference-counted
# wrapper each): about half the cost of the compiled step itself. ``c_single_step()`` is single_step as a
# C function of one table of raw addresses and shapes (``single_table``), called through ctypes with the
# GIL held. The arrays must stay where they are (the table's owner keeps them, as it keeps the tuple of
# arguments) and match ``SINGLE_SPEC``; ``single_table`` returns None otherwise (the caller keeps single_step).
SINGLE_SPEC: tuple[tuple[Any, int], ...] = (
    (np.float64, 1), (np.float64, 1),  # the packed results; (two, amax, episode_steps)
    # kernel.step_vehicle's arrays: buf, comp, hx, rng, status, steps, terminated, obs, ref, work, consts
    (np.float64, 2), (np.float64, 3), (np.float64, 3), (np.uint64, 1), (np.int8, 1), (np.int64, 1), (np.bool_, 1),
    (np.float32, 2), (np.float64, 3), (np.float64, 3), (np.float64, 1))
_SLOT = 4  # table entries per array: address, up to three extents


@intrinsic
def _pointer(typingctx, address, ty):
    """An int64 address as a typed pointer (``ty``: the element type's class, e.g. ``types.float64``)."""
    sig = types.CPointer(ty.dtype)(address, ty)

    def codegen(context, builder, signature, args):
        return builder.inttoptr(args[0], context.get_value_type(types.CPointer(ty.dtype)))

    return sig, codegen


def _single_step_c_impl(a0, a1, t):
    out = carray(_pointer(t[0], types.float64), (t[1],))
    par = carray(_pointer(t[4], types.float64), (t[5],))
    buf = carray(_pointer(t[8], types.float64), (t[9], t[10]))
    comp = carray(_pointer(t[12], types.float64), (t[13], t[14], t[15]))
    hx = carray(_pointer(t[16], types.float64), (t[17], t[18], t[19]))
    rng = carray(_pointer(t[20], types.uint64), (t[21],))
    status = carray(_pointer(t[24], types.int8), (t[25],))
    steps = carray(_pointer(t[28], types.int64), (t[29],))
    terminated = carray(_pointer(t[32], types.boolean), (t[33],))
    obs = carray(_pointer(t[36], types.float32), (t[37], t[38]))
    ref = carray(_pointer(t[40], types.float64), (t[41], t[42], t[43]))
    work = carray(_pointer(t[44], types.float64), (t[45], t[46], t[47]))
    consts = carray(_pointer(t[48], types.float64), (t[49],))
    return single_step(a0, a1, par[0] != 0.0, par[1], int(par[2]), out, buf, steps, terminated, buf, comp, hx, rng,
                       status, steps, terminated, obs, ref, work, consts)


_C_STEP: list[Any] = []


def c_single_step() -> Any:
    """``single_step`` as ``f(a0, a1, table_address) -> bool`` (ctypes, GIL held); compiled (or loaded
    from numba's cache) on first use."""
    if not _C_STEP:
        sig = types.boolean(types.float64, types.float64, types.CPointer(types.int64))
        cf = cfunc(sig, cache=True, error_model="numpy")(_single_step_c_impl)
        _C_STEP.append(ctypes.PYFUNCTYPE(ctypes.c_bool, ctypes.c_double, ctypes.c_double, ctypes.c_void_p)(cf.address))
        _C_STEP.append(cf)  # keeps the compiled code alive
    return _C_STEP[0]


def single_table(arrays: tuple[np.ndarray, ...], spec: tuple[tuple[Any, int], ...] = SINGLE_SPEC) -> np.ndarray | None:
    """The address table of ``arrays`` (``spec``'s order, by default ``SINGLE_SPEC``), or None if one does not
    match it (dtype, dimensions, C order, writeable, aligned)."""
    if len(arrays) != len(spec):
        return None
    t = np.zeros(_SLOT * len(arrays), dtype=np.int64)
    for k, (a, (dtype, ndim)) in enumerate(zip(arrays, spec, strict=True)):
        if not (type(a) is np.ndarray and a.dtype == dtype and a.ndim == ndim and a.flags.c_contiguous
                and a.flags.writeable and a.flags.aligned):
            return None
        t[_SLOT * k] = a.ctypes.data
        t[_SLOT * k + 1:_SLOT * k + 1 + ndim] = a.shape
    return t


__all__ = ["single_step", "command_row", "pack_results", "c_single_step", "single_table", "SINGLE_SPEC",
           "write_actions", "vector_outputs", "vector_step", "OUT_REWARD", "OUT_TERMINATED", "OUT_TRUNCATED",
           "OUT_SIZE"]
