"""The simulator's per-vehicle columns, its actuator state and the actuator faults (``Layout``).

Per-vehicle columns of ``BatchSimulator.buf`` (N, SIM_COLUMNS + the caller's extra columns),
constants ``C_<NAME>``:

    STATE (12)  [x, y, z, phi, theta, psi, u, v, w, p, q, r] (NED m, rad; body m/s, rad/s)
    ACT (2)     the actuator state: ``A_ALPHA`` steering angle (rad), ``A_THRUST`` thrust fraction (-)
    WAVE        the sea's state advanced by the kernel (``sea/layout.py``, ``W_*``)
    SEA         the sea's parameters set at reset (``sea/layout.py``, ``S_*``)
    FAULT       the episode's actuator faults (``FAULT_*`` below; ``thruster.py``)
    ENV         current, wind and gust (``sea/layout.py``, ``ENV_*``)
    CMD (2)     the command: steering angle (rad), thrust fraction (-)
    MEAN (4)    the hull's mean position and velocity ``M_X, M_Y`` (m, NED), ``M_VX, M_VY`` (m/s), where
                the waves' phase is taken (``KayakParams.wave_phase_position = "mean"``)
    RAD         the radiation memory's states (``params.N_RADIATION_STATES``; zero unless
                ``KayakParams.radiation_model = "memory"``, ``dynamics.radiation_memory``)

Faults, constants ``FAULT_<NAME>`` (zero: a healthy actuator):

    STEER_OFFSET  constant offset of the servo's zero (rad)
    DEADBAND      command changes smaller than this do not move the servo (rad)
    THRUST_LOSS   fraction of the delivered thrust lost, in [0, 1)
"""

from __future__ import annotations

from numba import njit

from .layout import Layout
from .params import N_RADIATION_STATES
from .sea.layout import N_ENV, N_SEA, N_WAVE

N_STATE = 12
N_XSTATE = N_STATE + N_RADIATION_STATES  # what RK4 integrates: the hull's state and the radiation memory
ACTUATOR = Layout("A_", (("ALPHA", 1), ("THRUST", 1)), "N_ACT")
ACTUATOR.export(globals())
FAULTS = Layout("FAULT_", (("STEER_OFFSET", 1), ("DEADBAND", 1), ("THRUST_LOSS", 1)), "N_FAULT")
FAULTS.export(globals())
MEAN = Layout("M_", (("X", 1), ("Y", 1), ("VX", 1), ("VY", 1)), "N_MEAN")
MEAN.export(globals())
COLUMNS = Layout("C_", (("STATE", N_STATE), ("ACT", ACTUATOR.size), ("WAVE", N_WAVE), ("SEA", N_SEA),
                        ("FAULT", FAULTS.size), ("ENV", N_ENV), ("CMD", 2),
                        ("MEAN", MEAN.size), ("RAD", N_RADIATION_STATES)), "SIM_COLUMNS")
COLUMNS.export(globals())
_C_STATE, _C_RAD = COLUMNS.slice("STATE").start, COLUMNS.slice("RAD").start  # for the kernels below



@njit(cache=True, inline="always", error_model="numpy")
def load_state(row, x, nx: int) -> None:
    """x[:12] = row's STATE columns, x[12:nx] = its RAD columns (element loops: a numba slice
    assignment checks the two for overlap at every call)."""
    for j in range(N_STATE):
        x[j] = row[_C_STATE + j]
    for j in range(N_STATE, nx):
        x[j] = row[_C_RAD + j - N_STATE]


@njit(cache=True, inline="always", error_model="numpy")
def store_state(row, x, nx: int) -> None:
    """The inverse of ``load_state``: x[:nx] back into the row's STATE and RAD columns."""
    for j in range(N_STATE):
        row[_C_STATE + j] = x[j]
    for j in range(N_STATE, nx):
        row[_C_RAD + j - N_STATE] = x[j]


__all__ = ["load_state", "store_state", "N_STATE", "N_XSTATE", "ACTUATOR", "FAULTS", "MEAN", "COLUMNS",
           *ACTUATOR.constants(), *FAULTS.constants(), *MEAN.constants(), *COLUMNS.constants()]
