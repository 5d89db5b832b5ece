"""load_database / save_database: round trip, atomic write, and a clear ValueError for every bad file."""

from __future__ import annotations

import dataclasses
import pickle

import numpy as np
import pytest

from asv_gym.physics.hull.database import HydroDatabase, default_database, load_database, save_database

FIELDS = [f.name for f in dataclasses.fields(HydroDatabase)]


@pytest.fixture(scope="module")
def db():
    return default_database()


def _arrays(db):
    with np.load(db_path(), allow_pickle=False) as npz:
        return {k: npz[k] for k in npz.files}


def db_path():
    from asv_gym.physics.hull.database import DEFAULT_DATABASE_PATH

    return DEFAULT_DATABASE_PATH


def test_round_trip_and_atomic(db, tmp_path):
    out = tmp_path / "db.npz"
    save_database(db, out)
    assert [p.name for p in tmp_path.iterdir()] == ["db.npz"]  # no temp file left behind
    back = load_database(out)
    for name in FIELDS:
        a, b = getattr(db, name), getattr(back, name)
        if isinstance(a, np.ndarray):
            np.testing.assert_array_equal(a, b)
        else:
            assert a == b, name


def test_missing_file(tmp_path):
    p = tmp_path / "nope.npz"
    with pytest.raises(ValueError, match="nope.npz.*not found"):
        load_database(p)


def test_not_an_npz_and_truncated(tmp_path):
    txt = tmp_path / "text.npz"
    txt.write_text("hello")
    with pytest.raises(ValueError, match="text.npz"):
        load_database(txt)
    good = db_path().read_bytes()
    cut = tmp_path / "cut.npz"
    cut.write_bytes(good[: len(good) // 2])
    with pytest.raises(ValueError, match="cut.npz"):
        load_database(cut)


def _write(tmp_path, name, arrays):
    p = tmp_path / name
    np.savez(p, **arrays)
    return p


@pytest.mark.parametrize("key", ["added_mass", "excitation", "meta", "draft_m"])
def test_missing_key(db, tmp_path, key):
    arrays = _arrays(db)
    del arrays[key]
    with pytest.raises(ValueError, match=f"missing.npz.*missing key '{key}'"):
        load_database(_write(tmp_path, "missing.npz", arrays))


def test_wrong_shape_and_dtype(db, tmp_path):
    arrays = _arrays(db)
    arrays["added_mass"] = arrays["added_mass"][:, :5, :5]
    with pytest.raises(ValueError, match=r"shape.npz.*added_mass declares dtype float64 and shape \(46, 5, 5\); "
                                         r"expected float64 of shape \(46, 6, 6\)"):
        load_database(_write(tmp_path, "shape.npz", arrays))
    arrays = _arrays(db)
    arrays["excitation"] = np.abs(arrays["excitation"])
    with pytest.raises(ValueError, match="dtype.npz.*excitation declares dtype float64 .*expected complex128"):
        load_database(_write(tmp_path, "dtype.npz", arrays))


def test_non_finite(db, tmp_path):
    arrays = _arrays(db)
    arrays["radiation_damping"] = arrays["radiation_damping"].copy()
    arrays["radiation_damping"][3, 2, 2] = np.nan
    with pytest.raises(ValueError, match="nan.npz.*radiation_damping contains non-finite"):
        load_database(_write(tmp_path, "nan.npz", arrays))


def test_bad_grids(db, tmp_path):
    arrays = _arrays(db)
    arrays["omega_rad_s"] = arrays["omega_rad_s"][::-1].copy()
    with pytest.raises(ValueError, match="order.npz.*omega_rad_s must be strictly increasing"):
        load_database(_write(tmp_path, "order.npz", arrays))
    arrays = _arrays(db)  # 12 headings: 30 deg spacing
    arrays["heading_rad"] = arrays["heading_rad"][::2].copy()
    arrays["excitation"] = arrays["excitation"][:, ::2].copy()
    arrays["froude_krylov"] = arrays["froude_krylov"][:, ::2].copy()
    with pytest.raises(ValueError, match="coarse.npz.*heading spacing 30.00 deg exceeds 15 deg"):
        load_database(_write(tmp_path, "coarse.npz", arrays))


def test_pickled_object_array_is_refused(db, tmp_path):
    arrays = _arrays(db)
    arrays["meta"] = np.array([{"evil": 1}], dtype=object)  # np.savez pickles object arrays
    p = _write(tmp_path, "pickle.npz", arrays)
    with pytest.raises(ValueError, match="pickle.npz"):
        load_database(p)
    raw = tmp_path / "raw.npz"
    raw.write_bytes(pickle.dumps({"added_mass": 1}))
    with pytest.raises(ValueError, match="raw.npz"):
        load_database(raw)


def test_single_npy_and_bad_meta(db, tmp_path):
    p = tmp_path / "single.npz"
    with open(p, "wb") as fh:
        np.save(fh, np.zeros(3))
    with pytest.raises(ValueError, match="single.npz.*not a valid npz archive"):
        load_database(p)
    arrays = _arrays(db)
    arrays["meta"] = np.array(["{not json"])
    with pytest.raises(ValueError, match="json.npz.*meta is not valid JSON"):
        load_database(_write(tmp_path, "json.npz", arrays))


def test_default_database_is_read_only(db):
    with pytest.raises(ValueError):
        db.added_mass[0, 0, 0] = 1.0
