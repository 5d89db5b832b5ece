"""The run-folder lock of a training run: one live ``python -m train`` per folder."""

from __future__ import annotations

import os
from pathlib import Path

from asv_gym.io import current_umask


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

        fd = os.open(self.path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o666 & ~current_umask())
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


__all__ = ["LockError", "RunLock"]
