"""Hydrodynamic database of the hull: the contract between the BEM build and the simulator.

A :class:`HydroDatabase` holds, on a frequency grid ``omega_rad_s`` (nw,) and a heading grid
``heading_rad`` (nb,), the added mass A(w), radiation damping B(w), infinite-frequency added mass,
the complex first-order excitation X(w, beta) (Froude-Krylov + diffraction) and its Froude-Krylov part,
the hydrostatic restoring matrix and the hull's hydrostatic curves, with provenance in ``meta``.

Conventions (all arrays; converted from capytaine's at build time by ``build.py``):

* DOF order (surge, sway, heave, roll, pitch, yaw); body frame x forward, y starboard, z down,
  origin and rotation centre at the CG. Units: kg, kg m, kg m^2 (A), N s/m ... (B), N/m, N, N m/rad (C).
  capytaine's frame is x forward, y port, z up, so with S = diag(1, -1, -1, 1, -1, -1):
  A_ours = S A_cap S, B_ours = S B_cap S, X_ours = S X_cap.
* Heading beta = direction the waves travel toward, relative to the body x axis, positive toward
  starboard: 0 following sea, pi head sea, +pi/2 waves travelling toward starboard (coming from port).
  capytaine's wave_direction is positive toward port: beta_cap = -beta.
* Phase: for a wave elevation at the body origin zeta(t) = a cos(w t + eps), the load in DOF i is
  tau_i(t) = a |X_i| cos(w t + eps + arg X_i). capytaine's complex amplitudes use exp(-i w t), so
  X_ours = S conj(X_cap(beta_cap = -beta)). Checks (tests): long waves give heave X_3 -> -rho g A_wp
  (real, negative: a crest pushes the hull up, z down) and, in beam sea beta = +pi/2,
  sway X_2 -> +i (rho V + A22) w^2 (the water's acceleration leads the elevation by a quarter period).

File format: an ``.npz`` (numpy arrays only; ``meta`` is a 1-element unicode array holding JSON), read
with ``allow_pickle=False``; written atomically (temp file in the same folder + ``os.replace``).
"""

from __future__ import annotations

import functools
import json
import math
import os
import tempfile
import zipfile
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np

DEFAULT_DATABASE_PATH = Path(__file__).resolve().parent / "data" / "kayak_hydro.npz"
# the shipped databases by name (``KayakParams.hydro_database`` takes a name or a path): "kayak_hydro" is
# v1's and v2's, built with the internal lid at half the draft; "kayak_hydro_v3" the same hull rebuilt with
# the lid on the free surface (build.LIDS; head-sea heave and pitch excitation within 3 % of the lid-free
# solution, where the half-draft lid was up to 24 % off)
SHIPPED_DATABASES = {"kayak_hydro": DEFAULT_DATABASE_PATH,
                     "kayak_hydro_v3": DEFAULT_DATABASE_PATH.with_name("kayak_hydro_v3.npz")}
MAX_HEADING_SPACING_RAD = math.radians(15.0) + 1e-9

# DOF sign vector between capytaine's frame (x fwd, y port, z up) and ours (x fwd, y stbd, z down).
S_CAPYTAINE_TO_BODY = np.array([1.0, -1.0, -1.0, 1.0, -1.0, -1.0])

_ARRAY_FIELDS = ("omega_rad_s", "heading_rad", "added_mass", "added_mass_inf", "radiation_damping", "excitation",
                 "froude_krylov", "restoring", "centre_of_buoyancy_m", "gz_heel_rad", "gz_m", "sinkage_m",
                 "immersed_volume_m3")
_SCALAR_FIELDS = ("displacement_m3", "draft_m", "waterplane_area_m2", "gm_transverse_m", "gm_longitudinal_m")


@dataclass(frozen=True)
class HydroDatabase:
    """Frequency-domain hydrodynamic coefficients of one hull (see the module docstring for conventions)."""

    omega_rad_s: np.ndarray  # (nw,) strictly increasing [rad/s]
    heading_rad: np.ndarray  # (nb,) uniform over [0, 2 pi), heading_rad[0] == 0
    added_mass: np.ndarray  # (nw, 6, 6) kg, kg m, kg m^2
    added_mass_inf: np.ndarray  # (6, 6) infinite-frequency added mass
    radiation_damping: np.ndarray  # (nw, 6, 6) kg/s, kg m/s, kg m^2/s
    excitation: np.ndarray  # (nw, nb, 6) complex128, FK + diffraction, per metre of wave amplitude
    froude_krylov: np.ndarray  # (nw, nb, 6) complex128, FK part alone
    restoring: np.ndarray  # (6, 6) hydrostatic restoring about the CG (N/m, N, N m/rad)
    displacement_m3: float
    draft_m: float
    waterplane_area_m2: float
    centre_of_buoyancy_m: np.ndarray  # (3,) body frame, relative to the CG
    gm_transverse_m: float
    gm_longitudinal_m: float
    gz_heel_rad: np.ndarray  # (ng,) heel 0..pi
    gz_m: np.ndarray  # (ng,) righting arm, > 0 rights the hull
    sinkage_m: np.ndarray  # (ns,) relative to the design waterline, > 0 deeper
    immersed_volume_m3: np.ndarray  # (ns,) upright submerged volume at that sinkage
    meta: dict  # provenance

    def __post_init__(self) -> None:
        _validate(self, "HydroDatabase")

    @property
    def n_omega(self) -> int:
        return int(self.omega_rad_s.size)

    @property
    def n_heading(self) -> int:
        return int(self.heading_rad.size)


def _expected_shapes(nw: int, nb: int, ng: int, ns: int) -> dict[str, tuple[int, ...]]:
    return {"omega_rad_s": (nw,), "heading_rad": (nb,), "added_mass": (nw, 6, 6), "added_mass_inf": (6, 6),
            "radiation_damping": (nw, 6, 6), "excitation": (nw, nb, 6), "froude_krylov": (nw, nb, 6),
            "restoring": (6, 6), "centre_of_buoyancy_m": (3,), "gz_heel_rad": (ng,), "gz_m": (ng,),
            "sinkage_m": (ns,), "immersed_volume_m3": (ns,)}


def _validate(db: HydroDatabase, where: str) -> None:
    """Shapes, dtypes, finiteness and grid rules; ValueError naming ``where`` and the problem."""
    for name in _ARRAY_FIELDS:
        v = getattr(db, name)
        if not isinstance(v, np.ndarray):
            raise ValueError(f"{where}: {name} must be a numpy array, got {type(v).__name__}")
        complex_field = name in ("excitation", "froude_krylov")
        if complex_field and v.dtype != np.complex128:
            raise ValueError(f"{where}: {name} has dtype {v.dtype}, expected complex128")
        if not complex_field and v.dtype != np.float64:
            raise ValueError(f"{where}: {name} has dtype {v.dtype}, expected float64")
    for name in ("omega_rad_s", "heading_rad", "gz_heel_rad", "sinkage_m"):
        if getattr(db, name).ndim != 1 or getattr(db, name).size < 2:
            raise ValueError(f"{where}: {name} must be 1-D with >= 2 points, got shape {getattr(db, name).shape}")
    shapes = _expected_shapes(db.omega_rad_s.size, db.heading_rad.size, db.gz_heel_rad.size, db.sinkage_m.size)
    for name, shape in shapes.items():
        if getattr(db, name).shape != shape:
            raise ValueError(f"{where}: {name} has shape {getattr(db, name).shape}, expected {shape}")
    for name in _ARRAY_FIELDS:
        if not np.all(np.isfinite(getattr(db, name))):
            raise ValueError(f"{where}: {name} contains non-finite values")
    for name in _SCALAR_FIELDS:
        v = getattr(db, name)
        if not isinstance(v, float) or not math.isfinite(v):
            raise ValueError(f"{where}: {name} = {v!r} must be a finite float")
    for name in ("displacement_m3", "draft_m", "waterplane_area_m2"):
        if getattr(db, name) <= 0:
            raise ValueError(f"{where}: {name} = {getattr(db, name)!r} must be > 0")
    for name in ("omega_rad_s", "gz_heel_rad", "sinkage_m"):
        if np.any(np.diff(getattr(db, name)) <= 0):
            raise ValueError(f"{where}: {name} must be strictly increasing")
    if db.omega_rad_s[0] <= 0:
        raise ValueError(f"{where}: omega_rad_s must be > 0, got {db.omega_rad_s[0]!r}")
    h = db.heading_rad
    if h[0] != 0.0:
        raise ValueError(f"{where}: heading_rad[0] = {h[0]!r} must be 0")
    step = 2 * math.pi / h.size
    if not np.allclose(h, step * np.arange(h.size), atol=1e-9):
        raise ValueError(f"{where}: heading_rad must be uniform over [0, 2 pi) (k 2 pi / {h.size})")
    if step > MAX_HEADING_SPACING_RAD:
        raise ValueError(f"{where}: heading spacing {math.degrees(step):.2f} deg exceeds 15 deg")
    if not isinstance(db.meta, dict):
        raise ValueError(f"{where}: meta must be a dict, got {type(db.meta).__name__}")
    _validate_physics(db, where)


RHO_WATER_KG_M3 = 1025.0  # sea water, when meta does not say (build.py writes rho_kg_m3 and g_m_s2)
G_M_S2 = 9.81
ADDED_MASS_LIMIT = 100.0  # x the displaced mass (translations) or x displaced mass * waterplane area (rotations)
RESTORING_TOLERANCE = 0.02  # C33, C44, C55 against their hydrostatic formulas (the shipped file: < 0.1 %)
GZ_UPRIGHT_RAD = math.radians(10.0)  # the righting arm must be positive over (0, 10 deg]


def _meta_real(meta: dict, key: str, default: float, lo: float, hi: float, where: str) -> float:
    v = meta.get(key, default)
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not lo <= float(v) <= hi:
        raise ValueError(f"{where}: meta[{key!r}] = {v!r} must be a number in [{lo}, {hi}]")
    return float(v)


def _min_eigenvalue(m: np.ndarray) -> float:
    return float(np.linalg.eigvalsh(0.5 * (m + m.T)).min())


def _validate_physics(db: HydroDatabase, where: str) -> None:
    """Physical admissibility (each violation named): added mass positive definite and below a
    sanity limit, radiation damping positive semi-definite (a floating body radiates energy, it
    never absorbs it: Newman 1977, sec. 6.16), hydrostatic restoring positive and equal to its
    formulas C33 = rho g A_wp, C44 = rho g V GM_T, C55 = rho g V GM_L (Fossen 2021, sec. 4.2), and a
    righting arm that rights the hull near upright."""
    rho = _meta_real(db.meta, "rho_kg_m3", RHO_WATER_KG_M3, 900.0, 1100.0, where)
    g = _meta_real(db.meta, "g_m_s2", G_M_S2, 9.7, 9.9, where)
    mass = rho * db.displacement_m3
    limits = ADDED_MASS_LIMIT * mass * np.array([1.0, 1.0, 1.0, *[max(1.0, db.waterplane_area_m2)] * 3])
    for name, mats in (("added_mass_inf", db.added_mass_inf[None]), ("added_mass", db.added_mass)):
        for k, a in enumerate(mats):
            at = f"{name}" if name == "added_mass_inf" else f"{name} at omega = {db.omega_rad_s[k]:.4g} rad/s"
            diag = np.diag(a)
            bad = np.flatnonzero(~(diag > 0.0))
            if bad.size:
                raise ValueError(f"{where}: {at}: diagonal entry A{bad[0] + 1}{bad[0] + 1} = {float(diag[bad[0]])!r} "
                                 "must be > 0 (a hull accelerates water with it)")
            big = np.flatnonzero(diag > limits)
            if big.size:
                raise ValueError(f"{where}: {at}: A{big[0] + 1}{big[0] + 1} = {diag[big[0]]:.6g} exceeds the "
                                 f"sanity limit {limits[big[0]]:.6g} ({ADDED_MASS_LIMIT:g} x the displaced mass)")
            if _min_eigenvalue(a) <= 0.0:
                raise ValueError(f"{where}: {at} is not positive definite (smallest eigenvalue "
                                 f"{_min_eigenvalue(a):.6g})")
    for k, b in enumerate(db.radiation_damping):
        scale = float(np.abs(b).max())
        if _min_eigenvalue(b) < -1e-4 * max(1.0, scale):
            raise ValueError(f"{where}: radiation_damping at omega = {db.omega_rad_s[k]:.4g} rad/s is not positive "
                             f"semi-definite (smallest eigenvalue {_min_eigenvalue(b):.6g}): it would feed energy "
                             "into the hull")
    c = db.restoring
    expected = {2: rho * g * db.waterplane_area_m2, 3: rho * g * db.displacement_m3 * db.gm_transverse_m,
                4: rho * g * db.displacement_m3 * db.gm_longitudinal_m}
    for i, (label, formula) in zip((2, 3, 4), (("C33", "rho g A_wp"), ("C44", "rho g V GM_T"),
                                               ("C55", "rho g V GM_L")), strict=True):
        if not c[i, i] > 0.0:
            raise ValueError(f"{where}: restoring {label} = {float(c[i, i])!r} must be > 0 (the hull would not float "
                             "upright)")
        if abs(c[i, i] - expected[i]) > RESTORING_TOLERANCE * abs(expected[i]):
            raise ValueError(f"{where}: restoring {label} = {c[i, i]:.6g} differs from {formula} = "
                             f"{expected[i]:.6g} by more than {RESTORING_TOLERANCE:.0%}")
    near = (db.gz_heel_rad > 0.0) & (db.gz_heel_rad <= GZ_UPRIGHT_RAD)
    if not near.any() or not np.all(db.gz_m[near] > 0.0):
        raise ValueError(f"{where}: gz_m must be > 0 at every heel in (0, 10] deg (the hull must right itself "
                         "near upright)")


def save_database(db: HydroDatabase, path: str | os.PathLike) -> None:
    """Write ``db`` to an ``.npz`` atomically (temp file in the same folder, then os.replace)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    arrays = {name: getattr(db, name) for name in _ARRAY_FIELDS}
    arrays.update({name: np.array(getattr(db, name), dtype=np.float64) for name in _SCALAR_FIELDS})
    arrays["meta"] = np.array([json.dumps(db.meta, sort_keys=True)])
    fd, tmp = tempfile.mkstemp(prefix=path.name + ".", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            np.savez_compressed(fh, **arrays)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, 0o644)  # mkstemp creates 0600; a data file is world-readable
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


MAX_DATABASE_BYTES = 64 << 20  # the shipped file is 0.2 MB
MAX_GRID_POINTS = 10_000  # frequencies, headings, heel angles, sinkages
MAX_META_CHARS = 1 << 20
_MEMBER_DTYPES = {**{k: np.dtype(np.float64) for k in (*_ARRAY_FIELDS, *_SCALAR_FIELDS)},
                  "excitation": np.dtype(np.complex128), "froude_krylov": np.dtype(np.complex128)}
_GRIDS = ("omega_rad_s", "heading_rad", "gz_heel_rad", "sinkage_m")


def _read_member(zf: zipfile.ZipFile, key: str, where: str, shape_ok: Any, expected: str) -> np.ndarray:
    """One array of the archive, its dtype and shape checked from the .npy header before any data
    is read (``shape_ok(shape)``; ``expected`` says what is valid), so a forged header cannot make
    the loader allocate more than a valid database of the same grids holds."""
    with zf.open(key + ".npy") as fh:
        version = np.lib.format.read_magic(fh)
        if version == (1, 0):
            shape, fortran, dtype = np.lib.format.read_array_header_1_0(fh)
        elif version == (2, 0):
            shape, fortran, dtype = np.lib.format.read_array_header_2_0(fh)
        else:
            raise ValueError(f"{where}: {key} has an unsupported .npy version {version}")
        if key == "meta":
            ok = dtype.kind == "U" and dtype.itemsize <= 4 * MAX_META_CHARS and shape == (1,)
        else:
            ok = dtype == _MEMBER_DTYPES[key] and shape_ok(shape)
        if not ok or fortran:
            raise ValueError(f"{where}: {key} declares dtype {dtype} and shape {shape}; expected {expected}")
        count = math.prod(shape)
        raw = fh.read(count * dtype.itemsize + 1)
    if len(raw) != count * dtype.itemsize:
        raise ValueError(f"{where}: {key} holds {len(raw)} bytes of data, its header declares {count * dtype.itemsize}")
    return np.frombuffer(raw, dtype=dtype).reshape(shape).copy()


def load_database(path: str | os.PathLike) -> HydroDatabase:
    """Read and validate a database file (never unpickles). ValueError naming the file and the problem."""
    path = Path(path)
    where = f"hydrodynamic database {str(path)!r}"
    if not path.is_file():
        raise ValueError(f"{where}: file not found")
    if path.stat().st_size > MAX_DATABASE_BYTES:
        raise ValueError(f"{where}: {path.stat().st_size} bytes, more than the {MAX_DATABASE_BYTES} a database "
                         "may have")
    try:
        with zipfile.ZipFile(path) as zf:
            names = set(zf.namelist())
            missing = [k for k in (*_ARRAY_FIELDS, *_SCALAR_FIELDS, "meta") if k + ".npy" not in names]
            if missing:
                raise ValueError(f"{where}: missing key {missing[0]!r}")
            data = {k: _read_member(zf, k, where, lambda s: len(s) == 1 and 2 <= s[0] <= MAX_GRID_POINTS,
                                    f"float64 of shape (n,), 2 <= n <= {MAX_GRID_POINTS}") for k in _GRIDS}
            shapes = _expected_shapes(*(data[k].size for k in _GRIDS))
            shapes.update({k: () for k in _SCALAR_FIELDS})
            for key, shape in shapes.items():
                if key not in data:
                    data[key] = _read_member(zf, key, where, lambda s, shape=shape: s == shape,
                                             f"{_MEMBER_DTYPES[key]} of shape {shape} (C order)")
            data["meta"] = _read_member(zf, "meta", where, lambda s: s == (1,),
                                        f"a 1-element unicode array of at most {MAX_META_CHARS} characters")
    except ValueError as exc:
        if str(exc).startswith(where):
            raise
        # numpy raises ValueError("Object arrays cannot be loaded when allow_pickle=False") for pickles
        raise ValueError(f"{where}: unreadable ({exc})") from exc
    except (OSError, EOFError, zipfile.BadZipFile, KeyError) as exc:
        raise ValueError(f"{where}: not a valid npz archive ({type(exc).__name__}: {exc})") from exc
    kwargs = {}
    for key in _ARRAY_FIELDS:
        kwargs[key] = data[key]
    for key in _SCALAR_FIELDS:
        v = data[key]
        if v.shape != () or v.dtype != np.float64:
            raise ValueError(f"{where}: {key} must be a float64 scalar, got shape {v.shape} dtype {v.dtype}")
        kwargs[key] = float(v)
    m = data["meta"]
    if m.shape != (1,) or m.dtype.kind != "U":
        raise ValueError(f"{where}: meta must be a 1-element unicode array holding JSON")
    try:
        meta = json.loads(str(m[0]))
    except (ValueError, RecursionError) as exc:  # bad JSON, too deep, or an int of 10^5 digits
        raise ValueError(f"{where}: meta is not valid JSON ({type(exc).__name__}: {str(exc)[:200]})") from None
    if not isinstance(meta, dict):
        raise ValueError(f"{where}: meta JSON must be an object")
    kwargs["meta"] = meta
    try:
        return HydroDatabase(**kwargs)
    except ValueError as exc:
        raise ValueError(str(exc).replace("HydroDatabase", where, 1)) from None


@functools.lru_cache(maxsize=1)
def default_database() -> HydroDatabase:
    """The shipped database of the default kayak (52 kg, KG 0.21 m), loaded once and cached.

    Its arrays are read-only (the object is shared by every caller): copy before modifying.
    """
    return shipped_database("kayak_hydro")


@functools.lru_cache(maxsize=4)
def shipped_database(name: str) -> HydroDatabase:
    """A shipped database by name (``SHIPPED_DATABASES``), loaded once, read-only arrays."""
    if name not in SHIPPED_DATABASES:
        raise ValueError(f"unknown shipped hydrodynamic database {name!r}; known: {sorted(SHIPPED_DATABASES)}")
    db = load_database(SHIPPED_DATABASES[name])
    for field in _ARRAY_FIELDS:
        getattr(db, field).flags.writeable = False
    return db


RADIATION_FIELDS = ("added_mass", "added_mass_inf", "radiation_damping")
EXCITATION_FIELDS = ("excitation", "froude_krylov")


def combine_databases(radiation: HydroDatabase, excitation: HydroDatabase, command: str = "") -> HydroDatabase:
    """One database from two builds of the same hull: the radiation problems' A(w), A(inf), B(w) of
    ``radiation`` and the diffraction problems' X(w, beta) (and its Froude-Krylov part) of
    ``excitation``; grids and hydrostatics must be equal to the bit. The two problem sets are solved
    independently, so this is the database a build with one lid for each would write (v3's:
    ``SHIPPED_DATABASES``). ``ValueError`` naming the first field that differs."""
    same = ("omega_rad_s", "heading_rad", "restoring", "centre_of_buoyancy_m", "gz_heel_rad", "gz_m", "sinkage_m",
            "immersed_volume_m3", *_SCALAR_FIELDS)
    for name in same:
        if not np.array_equal(getattr(radiation, name), getattr(excitation, name)):
            raise ValueError(f"cannot combine: {name} differs between the two databases (not the same hull and grids)")
    values = {f.name: getattr(radiation, f.name) for f in fields(HydroDatabase) if f.name != "meta"}
    for name in EXCITATION_FIELDS:
        values[name] = getattr(excitation, name)
    values = {k: (np.array(v) if isinstance(v, np.ndarray) else v) for k, v in values.items()}  # writeable copies
    meta = {"combined": {"radiation_from": radiation.meta, "excitation_from": excitation.meta},
            "build_command": command}
    for key in ("mass_kg", "kg_m", "rho_kg_m3", "g_m_s2"):
        if key in radiation.meta:
            meta[key] = radiation.meta[key]
    return HydroDatabase(**values, meta=meta)


def field_names() -> tuple[str, ...]:
    return tuple(f.name for f in fields(HydroDatabase))
