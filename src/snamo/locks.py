"""One writer per output folder: an exclusive lock that ``snamo run``, ``compare`` and
``batch`` take on the folder they write, so that a second command on the same folder
is refused with a clear message instead of silently replacing the first one's files.

The lock is ``flock`` on a file in the folder (:data:`LOCK_FILE`): the system releases
it when the process ends, however it ends, so a crashed run never leaves a stale
lock behind (only, then, an empty file, which the next command reuses). The holder
removes the file when it is done, so a finished run's folder holds its outputs only;
a waiter that locked the removed file notices (the path is another file now) and
locks again. Where ``fcntl`` does not exist (Windows) there is no protection.
"""

from __future__ import annotations

import contextlib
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
        while True:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                os.close(fd)
                raise self.error(f"{self.path.parent}: {self.busy}") from None
            # the holder before us removes the file as it leaves: locked an unlinked
            # inode? then try again on the file now at the path
            try:
                same = os.path.samestat(os.fstat(fd), os.stat(self.path))
            except FileNotFoundError:
                same = False
            if same:
                self._fd = fd
                return self
            os.close(fd)

    def __exit__(self, *exc: object) -> None:
        if self._fd is not None:
            with contextlib.suppress(OSError):
                os.unlink(self.path)  # while locked: no stale file left in the folder
            os.close(self._fd)  # releases the lock
            self._fd = None
