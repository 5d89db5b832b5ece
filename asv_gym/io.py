"""Atomic file writes and writable-folder checks, shared by ``baselines``, ``eval`` and ``train``.

A file is written to a temporary name beside the target and moved onto it with ``os.replace``:
a run killed with SIGKILL mid-write leaves either the old file or the new one, never half of one.
Standard library only, so importing it costs nothing.
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any


def current_umask() -> int:
    """The process umask (``os.umask`` can only be read by setting it, so it is set back at once)."""
    mask = os.umask(0)
    os.umask(mask)
    return mask


def pid_alive(pid: int) -> bool:
    """Whether process ``pid`` exists (ours, or another user's); the current process counts as alive.
    Tells a killed run's leftovers from those of one still running."""
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def atomic_write(path: str | Path, write: Callable[[Path], Any], suffix: str = "") -> Path:
    """Call ``write(tmp_path)`` then move ``tmp_path`` onto ``path`` (same folder, so same filesystem).

    The temporary file is ``.<name>.<random><suffix>.tmp`` (``clean_stale_temporaries`` finds the
    ones a killed writer left); the result gets the umask's permissions, not mkstemp's 0600.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=f"{suffix}.tmp", dir=path.parent)
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        write(tmp_path)
        os.chmod(tmp_path, 0o666 & ~current_umask())
        with open(tmp_path, "rb") as f:
            os.fsync(f.fileno())
        os.replace(tmp_path, path)
    finally:
        if tmp_path.exists():
            tmp_path.unlink()
    return path


def atomic_write_bytes(path: str | Path, data: bytes) -> Path:
    return atomic_write(path, lambda p: p.write_bytes(data))


def atomic_write_text(path: str | Path, text: str) -> Path:
    return atomic_write(path, lambda p: p.write_text(text))


def atomic_write_json(path: str | Path, data: Any) -> Path:
    return atomic_write_text(path, json.dumps(data, indent=2, sort_keys=False) + "\n")


def clean_stale_temporaries(folders: list[Path]) -> list[Path]:
    """Delete ``.<name>.*.tmp`` files left by killed atomic writes in ``folders`` (not recursive).

    Only call this while no live writer can own them (``train`` holds the folder's run lock).
    """
    removed = []
    for d in folders:
        if not d.is_dir():
            continue
        for p in d.iterdir():
            if p.name.startswith(".") and p.name.endswith(".tmp") and (p.is_file() or p.is_symlink()):
                p.unlink(missing_ok=True)
                removed.append(p)
    return removed


def folder_problem(path: str | Path) -> str | None:
    """Why ``path`` cannot become (or be) a writable folder, or ``None``; writes nothing that stays.

    The nearest existing ancestor must be a folder in which a sub-folder can be created (a probe
    folder is made and removed): this refuses a file, a path below a file, and pseudo file
    systems such as ``/proc`` before any work is done.
    """
    p = Path(path)
    if p.exists() and not p.is_dir():
        return f"{p} exists and is not a folder"
    base = p
    while not base.exists():
        if base.is_symlink():
            return f"{base} is a dangling symbolic link"
        if base.parent == base:
            break
        base = base.parent
    if not base.is_dir():
        return f"{base} is not a folder, so {p} cannot be created"
    try:
        probe = tempfile.mkdtemp(prefix=".probe-", dir=base)
        os.rmdir(probe)
    except OSError as e:
        return f"cannot create folders in {base} ({e.strerror or e})"
    return None


__all__ = ["atomic_write", "atomic_write_bytes", "atomic_write_text", "atomic_write_json", "clean_stale_temporaries",
           "folder_problem", "current_umask"]
