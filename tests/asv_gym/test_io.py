"""``asv_gym.io``: atomic writes (old or new file, never half), their leftovers, writable-folder checks."""

from __future__ import annotations

import os
import stat
from pathlib import Path

import pytest

from asv_gym.io import (
    atomic_write,
    atomic_write_json,
    atomic_write_text,
    clean_stale_temporaries,
    current_umask,
    folder_problem,
)


def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path: Path) -> None:
    target = tmp_path / "a.txt"
    atomic_write_text(target, "old")

    def half(p: Path) -> None:
        p.write_text("ne")
        raise RuntimeError("killed mid-write")

    with pytest.raises(RuntimeError):
        atomic_write(target, half, suffix=".txt")
    assert target.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt"]


def test_the_file_gets_the_umask_permissions_and_its_folder(tmp_path: Path) -> None:
    old = os.umask(0o027)
    try:
        assert current_umask() == 0o027 and current_umask() == 0o027  # reading does not change it
        p = atomic_write_json(tmp_path / "new" / "sub" / "x.json", {"b": 1, "a": [1, 2]})
    finally:
        os.umask(old)
    assert stat.S_IMODE(p.stat().st_mode) == 0o640  # not mkstemp's 0600
    assert p.read_text() == '{\n  "b": 1,\n  "a": [\n    1,\n    2\n  ]\n}\n'  # key order kept, newline at the end


def test_stale_temporaries_are_the_ones_an_atomic_write_names(tmp_path: Path) -> None:
    names: list[str] = []
    atomic_write(tmp_path / "m.zip", lambda p: (names.append(p.name), p.write_text("x")), suffix=".zip")
    leftover = tmp_path / names[0]
    leftover.write_text("partial")  # what a SIGKILL between write and replace leaves
    for name in ("m.tmp", ".hidden"):
        (tmp_path / name).write_text("x")
    assert clean_stale_temporaries([tmp_path, tmp_path / "missing"]) == [leftover]
    assert sorted(p.name for p in tmp_path.iterdir()) == [".hidden", "m.tmp", "m.zip"]


def test_folder_problem_names_what_is_in_the_way(tmp_path: Path) -> None:
    assert folder_problem(tmp_path / "new" / "deeper") is None
    assert not (tmp_path / "new").exists()  # the probe leaves nothing
    (tmp_path / "file").write_text("x")
    assert folder_problem(tmp_path / "file") == f"{tmp_path / 'file'} exists and is not a folder"
    assert "is not a folder, so" in str(folder_problem(tmp_path / "file" / "below"))
    (tmp_path / "dangling").symlink_to(tmp_path / "nowhere")
    assert "dangling symbolic link" in str(folder_problem(tmp_path / "dangling" / "x"))
    if Path("/proc/self").is_dir():
        assert "cannot create folders in /proc" in str(folder_problem("/proc/asv_gym_report"))
