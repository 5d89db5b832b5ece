"""A hydrodynamic database is refused unless it is physically admissible, and its loader reads
no more than a valid database of the same grids holds (bombs from the hardening issue)."""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys
import zipfile

import numpy as np
import pytest

from asv_gym.physics.hull.database import default_database, load_database


@pytest.fixture(scope="module")
def db():
    return default_database()


def _arrays(db):
    out = {f.name: np.array(getattr(db, f.name)) for f in dataclasses.fields(db) if f.name != "meta"}
    out["meta"] = np.array([json.dumps(db.meta)])
    return out


def _load(tmp_path, arrays, name="bad.npz"):
    p = tmp_path / name
    np.savez(p, **arrays)
    return load_database(p)


def test_the_shipped_database_is_admissible(db, tmp_path):
    assert _load(tmp_path, _arrays(db), "ok.npz").n_omega == db.n_omega


@pytest.mark.parametrize("field,index,value,needle", [
    ("added_mass", (slice(None), 0, 0), -60.0, r"added_mass at omega = 0.2 rad/s: diagonal entry A11 = -60.0 must "
                                               r"be > 0"),
    ("added_mass_inf", (3, 3), -1.0, r"added_mass_inf: diagonal entry A44 = -1.0 must be > 0"),
    ("added_mass", (slice(None), 2, 2), 1e300, r"A33 = 1e\+300 exceeds the sanity limit 5200 "),
    ("added_mass_inf", (1, 3), 1e3, r"added_mass_inf is not positive definite"),
    ("radiation_damping", (slice(None), 2, 2), -5.0, r"radiation_damping at omega = 0.2 rad/s is not "
                                                     r"positive semi-def"),
    ("restoring", (2, 2), -15361.0, r"restoring C33 = -15361.0 must be > 0"),
    ("restoring", (3, 3), 0.0, r"restoring C44 = 0.0 must be > 0"),
    ("restoring", (4, 4), 2e4, r"restoring C55 = 20000 differs from rho g V GM_L = 11061"),
    ("gz_m", slice(None), -0.01, r"gz_m must be > 0 at every heel in \(0, 10\] deg"),
])
def test_non_physical_data_is_refused_by_name(db, tmp_path, field, index, value, needle):
    arrays = _arrays(db)
    a = arrays[field].copy()
    a[index] = value
    arrays[field] = a
    with pytest.raises(ValueError, match="bad.npz.*" + needle):
        _load(tmp_path, arrays)


def test_a_forged_header_is_refused_before_its_data_is_read(db, tmp_path):
    """A member that declares 10^12 elements: MemoryError before; now the header is checked first."""
    good = tmp_path / "good.npz"
    np.savez(good, **_arrays(db))
    forged = tmp_path / "forged.npz"
    with zipfile.ZipFile(good) as src, zipfile.ZipFile(forged, "w") as dst:
        for item in src.infolist():
            data = src.read(item)
            if item.filename == "added_mass.npy":
                header = "{'descr': '<f8', 'fortran_order': False, 'shape': (1000000000000, 6, 6), }"
                header = header.ljust(118) + "\n"
                data = b"\x93NUMPY\x01\x00" + len(header).to_bytes(2, "little") + header.encode() + b"\0" * 64
            dst.writestr(item, data)
    with pytest.raises(ValueError, match=r"forged.npz.*added_mass declares dtype float64 and shape "
                                         r"\(1000000000000, 6, 6\); expected float64 of shape \(46, 6, 6\)"):
        load_database(forged)


# VmHWM: this process's peak RSS in kB (ru_maxrss would carry the forking parent's peak across exec)
_HWM = "next(ln.split()[1] for ln in open('/proc/self/status') if ln.startswith('VmHWM'))"
_PEAK = f"""
import sys
from asv_gym.physics.hull.database import load_database
try:
    load_database(sys.argv[1])
except ValueError as e:
    print("refused", str(e).split(": ", 1)[1])
print({_HWM})
"""


def test_a_compressed_bomb_member_stays_within_twice_a_valid_database(db, tmp_path):
    """9 MB of compressed zeros declaring a 2 GB array reached 2.1 GB before its shape check."""
    arrays = _arrays(db)
    arrays["added_mass"] = np.zeros((46 * 6000, 6, 6))  # 0.8 GB of zeros, a few MB compressed
    bomb = tmp_path / "bomb.npz"
    np.savez_compressed(bomb, **arrays)
    base = subprocess.run([sys.executable, "-c", f"import asv_gym.physics.hull.database\nprint({_HWM})"],
                          capture_output=True, text=True, check=True)
    out = subprocess.run([sys.executable, "-c", _PEAK, str(bomb)], capture_output=True, text=True, check=True)
    assert "refused" in out.stdout and "added_mass declares" in out.stdout
    grown_kb = int(out.stdout.split()[-1]) - int(base.stdout.split()[-1])
    valid_kb = sum(a.nbytes for a in _arrays(db).values()) / 1024
    assert grown_kb < 2 * valid_kb + 20_000, (grown_kb, valid_kb)  # + the zip module's own buffers


@pytest.mark.parametrize("meta", ["[" * 100_000 + "]" * 100_000, '{"mass_kg": ' + "9" * 100_000 + "}"])
def test_hostile_meta_json_names_the_file(db, tmp_path, meta):
    arrays = _arrays(db)
    arrays["meta"] = np.array([meta])
    with pytest.raises(ValueError, match="bad.npz.*meta is not valid JSON"):
        _load(tmp_path, arrays)


def test_hull_summary_of_a_meta_without_mass_prints_and_exits_0(db, tmp_path, capsys):
    """Before: KeyError 'mass_kg' with a traceback."""
    from asv_gym.physics.hull.__main__ import main

    arrays = _arrays(db)
    arrays["meta"] = np.array([json.dumps({"description": "no provenance"})])
    np.savez(tmp_path / "nometa.npz", **arrays)
    assert main(["summary", str(tmp_path / "nometa.npz")]) == 0
    assert "mass (not recorded) kg" in capsys.readouterr().out


def test_hull_summary_of_a_forged_file_exits_2_with_the_reason(db, tmp_path, capsys):
    arrays = _arrays(db)
    arrays["restoring"] = -arrays["restoring"]
    np.savez(tmp_path / "neg.npz", **arrays)
    from asv_gym.physics.hull.__main__ import main

    with pytest.raises(SystemExit) as exc:
        main(["summary", str(tmp_path / "neg.npz")])
    assert exc.value.code == 2 and "restoring C33" in capsys.readouterr().err
