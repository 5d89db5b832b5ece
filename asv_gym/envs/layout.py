"""The env's packed buffers, each field declared once as (name, width).

Three blocks, each a run of named fields: ``ENV`` columns of the simulator's per-vehicle buffer
(after its ``SIM_COLUMNS``), ``CONSTS`` appended to the packed physics parameters (after
``N_PARAMS``; the observation bounds follow them, 2 * obs_dim floats), and ``INFO`` columns
inside the env block's ``info`` field. The indices are generated as module-level ints
(``E_ARC``, ``K_DS``, ``I_TRACKING_ERROR``, ...; ``N_INFO``, ``N_K``, ``ENV_COLUMNS`` the ends),
so the compiled kernels see them as constants; code outside the kernels reads fields by name
(``Layout.view``).
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

from ..physics.params import N_PARAMS
from ..physics.simulator import SIM_COLUMNS
from .reward import REWARD_TERMS


class Field(NamedTuple):
    name: str
    width: int = 1
    kind: type = float  # the info's Python type of a scalar field (int: ``status``)


class Layout:
    """Consecutive fields from index ``start``: ``slices[name] = (first, end)``."""

    def __init__(self, prefix: str, fields: tuple[Field, ...], start: int = 0) -> None:
        self.prefix = prefix
        self.fields = fields
        self.start = start
        self.slices: dict[str, tuple[int, int]] = {}
        end = start
        for f in fields:
            self.slices[f.name] = (end, end + f.width)
            end += f.width
        self.stop = end
        self.size = end - start

    def constants(self) -> dict[str, int]:
        """``PREFIX_NAME`` -> the field's first index."""
        return {f"{self.prefix}_{name.upper()}": a for name, (a, _) in self.slices.items()}

    def view(self, a: np.ndarray, name: str) -> np.ndarray:
        """Field ``name`` of ``a``'s last axis: a view, without that axis for a one-wide field."""
        lo, hi = self.slices[name]
        return a[..., lo] if hi - lo == 1 else a[..., lo:hi]

    def pack(self, values: dict[str, Any]) -> np.ndarray:
        """The float64 block of one-wide fields from {name: value}, every field given exactly once."""
        if set(values) != set(self.slices):
            raise KeyError(f"{self.prefix} fields missing {sorted(set(self.slices) - set(values))}, "
                           f"unknown {sorted(set(values) - set(self.slices))}")
        out = np.zeros(self.size)
        for name, v in values.items():
            out[self.slices[name][0] - self.start] = v
        return out


# per-step info, in the order the info dicts list it; the reward terms sum to the reward
INFO = Layout("I", (
    Field("tracking_error"), Field("cross_track_error"), Field("along_track_error"), Field("heading_error"),
    Field("rudder_angle"), Field("wave_elevation"), Field("speed"), Field("thrust_fraction"),
    *(Field(f"reward_{t}") for t in REWARD_TERMS),
    Field("position", 3), Field("euler", 3), Field("reference_position", 2), Field("time"), Field("status", kind=int)))
N_INFO = INFO.size
INFO_KEYS: tuple[str, ...] = tuple(f.name for f in INFO.fields)
SCALAR_INFO_KEYS: tuple[str, ...] = tuple(f.name for f in INFO.fields if f.width == 1)
REWARD_INFO_KEYS: tuple[str, ...] = tuple(f"reward_{t}" for t in REWARD_TERMS)



# the sensor infos (``sensors=...``), in the order the info dicts list them after INFO's: the last measurements
# (NaN before an episode's first) and the navigation estimate; one row per vehicle (``TrackingCore.sensor_values``)
SENSOR_INFO = Layout("S", (Field("gps_position", 2), Field("compass_heading"), Field("gyro_rate", 3),
                           Field("estimated_position", 2), Field("estimated_heading")))
N_SENSOR_INFO = SENSOR_INFO.size

# the single env's packed step results (``fused.single_step``): the info row, then these three, then (sensor
# mode, ``fused_sensors.single_sensor_step``) the sensor info row
OUT_REWARD = N_INFO
OUT_TERMINATED = N_INFO + 1
OUT_TRUNCATED = N_INFO + 2  # steps >= episode_steps (the env reports it only when not terminated)
OUT_SIZE = N_INFO + 3
OUT_SENSOR_SIZE = OUT_SIZE + N_SENSOR_INFO


def _row_reader(info: Layout, sensors: Layout | None = None, offset: int = 0):
    """``row_info(f, v)``: the info dict of one vehicle's info row ``f`` (a copy) and ``v = f.tolist()``,
    written out field by field from the declaration as one dict display (the single env's hot path:
    as fast as a hand-written one, a loop over the fields takes twice as long). ``sensors``: its fields
    follow, from ``f[offset]`` on, each an array (a one-wide field a 0-d one: ``f[k, ...]`` is a view, as
    ``np.array`` of a float64 scalar gives), stored one by one after the display (measured ~5 % faster
    than one display of 30 entries, which CPython builds in chunks)."""
    items = []
    for fl in info.fields:
        lo, hi = info.slices[fl.name]
        value = f"f[{lo}:{hi}]" if fl.width > 1 else f"v[{lo}]" if fl.kind is float else f"{fl.kind.__name__}(v[{lo}])"
        items.append(f"{fl.name!r}: {value}")
    stores = ""
    for fl in sensors.fields if sensors is not None else ():
        lo, hi = (offset + k for k in sensors.slices[fl.name])
        stores += f"    d[{fl.name!r}] = " + (f"f[{lo}:{hi}]\n" if fl.width > 1 else f"f[{lo}, ...]\n")
    namespace: dict[str, Any] = {}
    exec(f"def row_info(f, v):\n    d = {{{', '.join(items)}}}\n{stores}    return d\n", namespace)  # noqa: S102
    return namespace["row_info"]


row_info = _row_reader(INFO)
row_info_sensors = _row_reader(INFO, SENSOR_INFO, OUT_SIZE)

ENV = Layout("E", (Field("ref_speed"), Field("time"), Field("prev_alpha"), Field("reward"), Field("arc"),
                   Field("info", N_INFO)), start=SIM_COLUMNS)
ENV_COLUMNS = ENV.size

CONSTS = Layout("K", (
    Field("ds"), Field("n_preview"), Field("preview_dt"), Field("max_distance"), Field("alpha_max"),
    Field("rate_step"), Field("w_scale"), Field("w_distance"), Field("w_effort"), Field("w_rate"), Field("dt"),
    Field("h"), Field("n_sub"), Field("hull_timing"), Field("w_precision")), start=N_PARAMS)
N_K = CONSTS.stop  # the observation bounds start here: low at N_K + k, high at N_K + obs_dim + k

globals().update({**INFO.constants(), **ENV.constants(), **CONSTS.constants(), **SENSOR_INFO.constants()})
__all__ = ["Field", "Layout", "INFO", "ENV", "CONSTS", "N_INFO", "N_K", "ENV_COLUMNS", "INFO_KEYS",
           "SCALAR_INFO_KEYS", "REWARD_INFO_KEYS", "row_info", "row_info_sensors", "SENSOR_INFO", "N_SENSOR_INFO",
           "OUT_REWARD", "OUT_TERMINATED", "OUT_TRUNCATED", "OUT_SIZE", "OUT_SENSOR_SIZE", *INFO.constants(),
           *ENV.constants(), *CONSTS.constants(), *SENSOR_INFO.constants()]
