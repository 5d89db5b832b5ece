"""The single env's sensor-mode step in one compiled call (``fused.py``'s ``single_step`` for ``sensors=...``).

``single_sensor_step`` writes the command row (``fused.command_row``), runs ``kernel.truth_step_vehicle`` and
``kernel.sensor_vehicle`` (inlined; what ``kernel.env_sensor_step`` runs for N = 1: the same bits) and packs
the info row, reward, termination, truncation and the sensor info row (``layout.SENSOR_INFO``) into one
float64 array (``OUT_*``, ``OUT_SENSOR_SIZE`` long), so that the env builds its info from one ``tolist()``
(``layout.row_info_sensors``). ``c_single_sensor_step`` is the same as a C function of one address table
(``fused.single_table`` with ``SENSOR_SPEC``): numba's dispatcher would unbox its 29 arrays on every call,
about as long as the compiled step itself. Delete the ``*.nb[ic]`` caches after editing the kernels.
"""

from __future__ import annotations

import ctypes
from typing import Any

import numpy as np
from numba import carray, cfunc, njit, types

from .fused import SINGLE_SPEC, _pointer, command_row, pack_results
from .kernel import sensor_inline, truth_step_inline
from .layout import N_SENSOR_INFO, OUT_SIZE

# after SINGLE_SPEC's arrays, kernel.sensor_vehicle's: truth, t, hist, head, fresh, vs,
# srng, Q, meas, flags, X, PP, ework, C, est, then the sensor info rows
SENSOR_SPEC: tuple[tuple[Any, int], ...] = (*SINGLE_SPEC, (np.float64, 2), (np.float64, 1), (np.float64, 3),
                                            (np.int64, 1), (np.bool_, 1), (np.float64, 2), (np.uint64, 1),
                                            (np.float64, 1), (np.float64, 2), (np.bool_, 2), (np.float64, 2),
                                            (np.float64, 3), (np.float64, 3), (np.float64, 1), (np.float64, 2),
                                            (np.float64, 2))


@njit(cache=True, error_model="numpy")
def single_sensor_step(a0, a1, two, amax, episode_steps, out, buf, comp, hx, rng, status, steps, terminated, obs, ref,
                       work, consts, truth, t, hist, head, fresh, vs, srng, Q, meas, flags, X, PP, ework, C, est,
                       svals) -> bool:
    """Vehicle 0's sensor-mode control step from the action (a0, a1; a1 only if ``two``); False, with
    nothing changed, if an action entry is not finite. The arguments after ``out`` are
    ``TrackingCore._step_args`` and ``_sensor_args``."""
    if not command_row(a0, a1, two, amax, buf[0]):
        return False
    truth_step_inline(0, buf, comp, hx, rng, status, steps, terminated, obs, ref, work, consts)
    sensor_inline(0, buf, obs, ref, consts, truth, t, hist, head, fresh, vs, srng, Q, meas, flags, X, PP, ework, C,
                  est, svals)
    pack_results(out, buf[0], steps, terminated, episode_steps)
    for k in range(N_SENSOR_INFO):
        out[OUT_SIZE + k] = svals[0, k]
    return True


def _single_sensor_step_c_impl(a0, a1, tb):
    out = carray(_pointer(tb[0], types.float64), (tb[1],))
    par = carray(_pointer(tb[4], types.float64), (tb[5],))
    buf = carray(_pointer(tb[8], types.float64), (tb[9], tb[10]))
    comp = carray(_pointer(tb[12], types.float64), (tb[13], tb[14], tb[15]))
    hx = carray(_pointer(tb[16], types.float64), (tb[17], tb[18], tb[19]))
    rng = carray(_pointer(tb[20], types.uint64), (tb[21],))
    status = carray(_pointer(tb[24], types.int8), (tb[25],))
    steps = carray(_pointer(tb[28], types.int64), (tb[29],))
    terminated = carray(_pointer(tb[32], types.boolean), (tb[33],))
    obs = carray(_pointer(tb[36], types.float32), (tb[37], tb[38]))
    ref = carray(_pointer(tb[40], types.float64), (tb[41], tb[42], tb[43]))
    work = carray(_pointer(tb[44], types.float64), (tb[45], tb[46], tb[47]))
    consts = carray(_pointer(tb[48], types.float64), (tb[49],))
    truth = carray(_pointer(tb[52], types.float64), (tb[53], tb[54]))
    t = carray(_pointer(tb[56], types.float64), (tb[57],))
    hist = carray(_pointer(tb[60], types.float64), (tb[61], tb[62], tb[63]))
    head = carray(_pointer(tb[64], types.int64), (tb[65],))
    fresh = carray(_pointer(tb[68], types.boolean), (tb[69],))
    vs = carray(_pointer(tb[72], types.float64), (tb[73], tb[74]))
    srng = carray(_pointer(tb[76], types.uint64), (tb[77],))
    Q = carray(_pointer(tb[80], types.float64), (tb[81],))
    meas = carray(_pointer(tb[84], types.float64), (tb[85], tb[86]))
    flags = carray(_pointer(tb[88], types.boolean), (tb[89], tb[90]))
    X = carray(_pointer(tb[92], types.float64), (tb[93], tb[94]))
    PP = carray(_pointer(tb[96], types.float64), (tb[97], tb[98], tb[99]))
    ework = carray(_pointer(tb[100], types.float64), (tb[101], tb[102], tb[103]))
    C = carray(_pointer(tb[104], types.float64), (tb[105],))
    est = carray(_pointer(tb[108], types.float64), (tb[109], tb[110]))
    svals = carray(_pointer(tb[112], types.float64), (tb[113], tb[114]))
    return single_sensor_step(a0, a1, par[0] != 0.0, par[1], int(par[2]), out, buf, comp, hx, rng, status, steps,
                              terminated, obs, ref, work, consts, truth, t, hist, head, fresh, vs, srng, Q, meas,
                              flags, X, PP, ework, C, est, svals)


_C_STEP: list[Any] = []


def c_single_sensor_step() -> Any:
    """``single_sensor_step`` as ``f(a0, a1, table_address) -> bool`` (ctypes, GIL held); compiled (or
    loaded from numba's cache) on first use."""
    if not _C_STEP:
        sig = types.boolean(types.float64, types.float64, types.CPointer(types.int64))
        cf = cfunc(sig, cache=True, error_model="numpy")(_single_sensor_step_c_impl)
        _C_STEP.append(ctypes.PYFUNCTYPE(ctypes.c_bool, ctypes.c_double, ctypes.c_double, ctypes.c_void_p)(cf.address))
        _C_STEP.append(cf)  # keeps the compiled code alive
    return _C_STEP[0]


__all__ = ["single_sensor_step", "c_single_sensor_step", "SENSOR_SPEC"]
