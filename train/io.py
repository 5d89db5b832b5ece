"""Atomic file writes: write a temporary file beside the target, then ``os.replace`` it.

A run killed with SIGKILL mid-write leaves either the old file or the new one, never half of one.
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def atomic_write(path: str | Path, write: Callable[[Path], Any], suffix: str = "") -> Path:
    """Call ``write(tmp_path)`` then move ``tmp_path`` onto ``path`` (same folder, so same filesystem)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=f"{suffix}.tmp", dir=path.parent)
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        write(tmp_path)
        os.chmod(tmp_path, 0o666 & ~_umask())  # mkstemp creates 0600; give the file normal permissions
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


# ---------------------------------------------------------------------- run-folder lock and leftovers
class LockError(RuntimeError):
    """The run folder is locked by another live process."""


class RunLock:
    """Exclusive ``flock`` on ``folder/.lock`` (holder's pid written in it).

    The kernel drops a ``flock`` when its process dies (SIGKILL included), so a lock file left
    by a dead process is stale by construction and the next run simply takes it.
    """

    NAME = ".lock"

    def __init__(self, folder: str | Path) -> None:
        self.path = Path(folder) / self.NAME
        self._fd: int | None = None

    def acquire(self) -> RunLock:
        import fcntl

        fd = os.open(self.path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o666 & ~_umask())
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 64, 0).decode("ascii", "replace").strip() or "?"
            os.close(fd)
            raise LockError(f"{self.path.parent} is in use by another training (pid {holder}, lock "
                            f"{self.path}); wait for it to finish or use another folder") from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        self._fd = fd
        return self

    def release(self) -> None:
        if self._fd is not None:
            os.close(self._fd)  # closing drops the flock
            self._fd = None

    def __enter__(self) -> RunLock:
        return self.acquire()

    def __exit__(self, *exc: object) -> None:
        self.release()


def clean_stale_temporaries(folders: list[Path]) -> list[Path]:
    """Delete ``.<name>.*.tmp`` files left by killed atomic writes in ``folders`` (not recursive).

    Only call this while holding the folder's ``RunLock``: then no live writer can own them.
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
