"""Copy one vehicle's full episode state into other vehicles of a ``TrackingCore``: the basis of
sampling planners that roll candidate action sequences through the env's own compiled kernel
(``baselines/oracle.py``).

The rule. A *per-vehicle* value is a numpy array whose first axis has one entry per vehicle, or a
Python list with one element per vehicle, reachable from the core through its attributes (and
those of every asv_gym object it holds: the simulator, the sensor suite, the navigation filter,
..., dicts and tuples included). Which values are per-vehicle is not read from any column layout
or private name: it is found by building two probe cores of the same class and config with 1 and
2 vehicles, stepping them once (so that state created lazily, such as the sensor measurements,
exists) and keeping the paths whose leading length follows the vehicle count. A constant whose
length happens to equal N (a parameter table, the observation bounds) is therefore never taken
for a vehicle's state. Copying vehicle ``src`` into ``dst`` copies row ``src`` of every such
array into rows ``dst`` (views into the simulator's buffer included: redundant, harmless) and
element ``src`` of every such list (the ``SeaRealisation`` objects, the trajectory names; arrays
held in a list are copied in place, as they are views). Anything a restructure adds that follows
the rule is copied without a change here; ``tests/asv_gym/test_planning.py`` walks the core
independently and fails if a per-vehicle array is left out.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import numpy as np

Path = tuple[Any, ...]
_MISSING = object()


def _is_asv_object(v: Any) -> bool:
    return type(v).__module__.startswith("asv_gym") and hasattr(v, "__dict__")


def iter_values(root: Any) -> Iterator[tuple[Path, Any]]:
    """(path, value) of every array and list reachable from ``root`` through the attributes of
    asv_gym objects, dict values and tuple items; each object once (first path wins, and the
    walk order is the attribute order, so two cores of one class give the same paths)."""
    seen: set[int] = set()
    stack: list[tuple[Path, Any]] = [((), root)]
    while stack:
        path, v = stack.pop()
        if isinstance(v, (np.ndarray, list, dict, tuple)) or _is_asv_object(v):
            if id(v) in seen:
                continue
            seen.add(id(v))
        if isinstance(v, (np.ndarray, list)):
            yield path, v
        children: list[tuple[Any, Any]] = []
        if isinstance(v, dict):
            children = [(k, x) for k, x in v.items() if isinstance(k, str)]
        elif isinstance(v, tuple):
            children = list(enumerate(v))
        elif _is_asv_object(v):
            children = list(vars(v).items())
        # reversed: the stack pops the first attribute first
        stack.extend((path + (k,), x) for k, x in reversed(children))


def _leading(v: Any) -> int | None:
    if isinstance(v, np.ndarray):
        return v.shape[0] if v.ndim else None
    return len(v)


_LAYOUTS: dict[tuple[type, int], tuple[Any, frozenset[Path]]] = {}
_MAX_LAYOUTS = 64


def core_config(core: Any) -> Any:
    """The config a core was built with (``TrackingCore(n, config)``)."""
    cfg = getattr(core, "cfg", None)
    return cfg if cfg is not None else core.config


def vehicle_paths(core: Any) -> frozenset[Path]:
    """The paths of the per-vehicle arrays and lists of cores of ``core``'s class and config
    (probed once per config, see the module docstring)."""
    cfg = core_config(core)
    key = (type(core), id(cfg))
    hit = _LAYOUTS.get(key)
    if hit is not None and hit[0] is cfg:
        return hit[1]
    probes = []
    for n in (1, 2):
        p = type(core)(n, cfg)
        for i in range(n):
            p.reset_vehicle(i, np.random.default_rng(i))
        p.observe()
        p.set_actions(np.zeros((n, p.act_dim)))
        p.advance()
        probes.append(dict(iter_values(p)))
    one, two = probes
    paths = frozenset(k for k, v in one.items() if k in two and _leading(v) == 1 and _leading(two[k]) == 2)
    _LAYOUTS[key] = (cfg, paths)  # the config is kept alive, so its id is not reused
    if len(_LAYOUTS) > _MAX_LAYOUTS:  # bounded: a planner per env would grow it forever
        del _LAYOUTS[next(iter(_LAYOUTS))]
    return paths


def _resolve(root: Any, path: Path) -> Any:
    v = root
    for k in path:
        if isinstance(v, dict):
            v = v.get(k, _MISSING)
        elif isinstance(v, tuple):
            v = v[k] if isinstance(k, int) and k < len(v) else _MISSING
        else:
            v = getattr(v, k, _MISSING) if v is not None else _MISSING
        if v is _MISSING or v is None:
            return _MISSING
    return v


def _materialise(root: Any, path: Path, source: Any, n: int) -> Any:
    """Create the missing (None) value at ``path`` of ``root``, shaped as ``source``'s for ``n``
    vehicles (a core that never stepped has no sensor measurements yet); returns it or _MISSING."""
    parent = root
    for depth, k in enumerate(path):
        nxt = _resolve(parent, (k,))
        if nxt is _MISSING:
            like = _resolve(source, path[:depth + 1])
            if isinstance(like, dict):
                nxt = {}
            elif isinstance(like, np.ndarray):
                nxt = np.zeros((n,) + like.shape[1:], dtype=like.dtype)
            else:
                return _MISSING
            if isinstance(parent, dict):
                parent[k] = nxt
            elif _is_asv_object(parent) and getattr(parent, k, _MISSING) is None:
                setattr(parent, k, nxt)
            else:
                return _MISSING
        parent = nxt
    return parent


def copy_vehicle(core: Any, src: int, dst: int | np.ndarray | list[int], dst_core: Any = None,
                 strict: bool = True) -> None:
    """Copy vehicle ``src`` of ``core`` into vehicle(s) ``dst`` of ``dst_core`` (default: ``core``).

    Everything per-vehicle is copied (module docstring): hull and actuator states, the sea's
    components and noise generator state, current, wind, gust and fault states, the clocks and
    step counters, the reference table and arc length, the observation (integral memory
    included), the sensor suite and navigation filter, the ``SeaRealisation`` objects and the
    info arrays. After the copy, the same actions give ``dst`` the same future as ``src``, bit
    for bit. ``dst_core`` must have the same class and config; with ``strict=False`` it may
    lack some per-vehicle values (e.g. a planner core built without sensors) and only those
    both have are copied.
    """
    dst_core = core if dst_core is None else dst_core
    n_src, n_dst = int(core.n), int(dst_core.n)
    if not (isinstance(src, (int, np.integer)) and 0 <= src < n_src):
        raise ValueError(f"src = {src!r} must be a vehicle index in [0, {n_src - 1}]")
    d = np.atleast_1d(np.asarray(dst))
    if d.ndim != 1 or d.dtype.kind not in "iu" or (d.size and (d.min() < 0 or d.max() >= n_dst)):
        raise ValueError(f"dst = {dst!r} must be vehicle indices in [0, {n_dst - 1}]")
    if d.size == 0:
        return
    src_paths = vehicle_paths(core)
    paths = src_paths if dst_core is core else src_paths & vehicle_paths(dst_core)
    if strict and dst_core is not core and paths != src_paths:
        raise ValueError(f"dst_core lacks per-vehicle values {sorted(map(str, src_paths - paths))}; "
                         "build it with the same config, or pass strict=False")
    for path in sorted(paths, key=str):
        a = _resolve(core, path)
        if a is _MISSING or _leading(a) != n_src:
            continue  # not there yet (no step taken) or held only for small N (a fast-path cache)
        b = _resolve(dst_core, path)
        if b is _MISSING and strict:
            b = _materialise(dst_core, path, core, n_dst)
        if b is _MISSING or _leading(b) != n_dst:
            continue
        if isinstance(a, np.ndarray):
            if a.shape[1:] != b.shape[1:]:
                raise ValueError(f"per-vehicle array {path} has shape {a.shape} in the source and {b.shape} "
                                 "in the destination: not the same config")
            b[d] = a[src]
        else:
            for j in d.tolist():
                if isinstance(a[src], np.ndarray):
                    b[j][...] = a[src]
                else:
                    b[j] = a[src]


def vehicle_arrays(core: Any) -> dict[Path, Any]:
    """The per-vehicle arrays and lists of ``core`` now present, by path."""
    out = {}
    for path in vehicle_paths(core):
        v = _resolve(core, path)
        if v is not _MISSING and _leading(v) == core.n:
            out[path] = v
    return out


__all__ = ["copy_vehicle", "vehicle_arrays", "vehicle_paths", "iter_values", "core_config"]
