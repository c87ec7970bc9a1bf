"""One writer per output folder: an exclusive lock that ``snamo run``, ``compare`` and
``batch`` take on the folder they write, so that a second command on the same folder
is refused with a clear message instead of silently replacing the first one's files.

The lock is ``flock`` on a file in the folder (:data:`LOCK_FILE`): the system releases
it when the process ends, however it ends, so a crashed run never leaves a stale
lock behind. Where ``fcntl`` does not exist (Windows) there is no protection.
"""

from __future__ import annotations

import os
from pathlib import Path

#: The lock file every command that writes an output folder locks.
LOCK_FILE = ".snamo.lock"


class FolderBusy(Exception):
    """Another snamo process is writing the folder."""


class FolderLock:
    """``with FolderLock(folder, "another snamo batch is writing its results here"):``

    Raises ``error(f"{folder}: {busy}")`` (default :class:`FolderBusy`) when another
    process holds the lock; ``folder`` must exist.
    """

    def __init__(self, folder: Path, busy: str, error: type[Exception] = FolderBusy) -> None:
        self.path = Path(folder) / LOCK_FILE
        self.busy = busy
        self.error = error
        self._fd: int | None = None

    def __enter__(self) -> FolderLock:
        try:
            import fcntl
        except ImportError:  # not on this platform: no protection
            return self
        fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            os.close(fd)
            raise self.error(f"{self.path.parent}: {self.busy}") from None
        self._fd = fd
        return self

    def __exit__(self, *exc: object) -> None:
        if self._fd is not None:
            os.close(self._fd)  # releases the lock
            self._fd = None
