"""Packed buffers declared once: ``Layout``.

The compiled kernels take few, flat float64 buffers (numba's call overhead grows with each
argument) and address them by integer constants. A ``Layout`` declares a buffer's fields once,
as (name, width) in order; from it come the offsets, exported as module-level ints
``<prefix><NAME>`` (numba freezes module globals into the machine code as constants) plus the
buffer's width, and named views (``view(buf, name)``) and packing by name for Python code.
The buffers: ``columns.py`` (the simulator's per-vehicle columns), ``sea/layout.py`` (sea,
waves, environment, harmonic components), ``params.py`` (the packed ``KayakParams``),
``asv_gym/sensors/layout.py`` (the sensors and the navigation filter).
"""

from __future__ import annotations

import numpy as np


class Layout:
    """The fields of one packed buffer, in order: ``fields = (("name", width), ...)``.

    Offsets are contiguous from 0; ``size`` is the buffer's width. ``export`` writes the offsets
    into a module's namespace as ints ``prefix + name`` and the width as ``size_name``.
    """

    def __init__(self, prefix: str, fields: tuple[tuple[str, int], ...], size_name: str) -> None:
        self.prefix = prefix
        self.size_name = size_name
        self.fields = tuple(fields)
        self.offset: dict[str, int] = {}
        self.width: dict[str, int] = {}
        o = 0
        for name, w in self.fields:
            if not name.isidentifier() or name in self.offset:
                raise ValueError(f"field name {name!r} must be a new identifier")
            if isinstance(w, bool) or not isinstance(w, int) or w < 1:
                raise ValueError(f"field {name!r} has width {w!r}; must be an integer >= 1")
            self.offset[name] = o
            self.width[name] = w
            o += w
        self.size = o

    def slice(self, name: str) -> slice:
        """The columns of field ``name``."""
        o = self.offset[name]
        return slice(o, o + self.width[name])

    def view(self, buf: np.ndarray, name: str) -> np.ndarray:
        """Field ``name`` of a buffer (..., size) as a view (last axis: (..., width), or (...) for
        a width-1 field)."""
        if self.width[name] == 1:
            return buf[..., self.offset[name]]
        return buf[..., self.slice(name)]

    def pack(self, **values: float | np.ndarray) -> np.ndarray:
        """A float64 buffer (size,) holding every field's value, each given by name."""
        missing = set(self.offset) - set(values)
        extra = set(values) - set(self.offset)
        if missing or extra:
            raise ValueError(f"pack needs exactly the fields of the layout: missing {sorted(missing)}, "
                             f"unknown {sorted(extra)}")
        v = np.zeros(self.size)
        for name, value in values.items():
            if self.width[name] == 1:
                v[self.offset[name]] = value
            else:
                v[self.slice(name)] = value
        return v

    def constants(self) -> dict[str, int]:
        """{prefix + name: offset} of every field and {size_name: size}."""
        return {**{self.prefix + name: o for name, o in self.offset.items()}, self.size_name: self.size}

    def export(self, namespace: dict) -> None:
        """Put ``constants`` into ``namespace`` (a module's ``globals()``)."""
        namespace.update(self.constants())


def scalars(names: str) -> tuple[tuple[str, int], ...]:
    """Width-1 fields from a space-separated list of names: ``scalars("A B")`` = (("A", 1), ("B", 1))."""
    return tuple((n, 1) for n in names.split())


__all__ = ["Layout", "scalars"]
