"""The lock of a results folder: one sweep writes into it at a time, and a dead one's lock
is taken over.

The lock is an advisory ``flock`` on ``DIR/.lock``, whose text names the holder
(``pid host``). ``flock`` belongs to the open file, which forked processes share: worker
processes left behind by a sweep that was killed (SIGKILL cannot be caught) would hold it
for ever. So when the lock is taken, the text is read: if the holder named there is a
process that no longer runs on this host, the lock file is replaced by a new one (a new
file, which nobody holds) and taken, and the caller is told whose lock it took over. A
holder on another host, or alive here, is never overridden.
"""

from __future__ import annotations

import fcntl
import os
import socket
import uuid
from dataclasses import dataclass
from pathlib import Path

from loopmodes.errors import InputError

ATTEMPTS = 5
"""Tries to take a lock file that another sweep replaces at the same moment."""


@dataclass(frozen=True)
class Holder:
    """Who holds a folder's lock, as written in the lock file.

    Attributes
    ----------
    pid : int
    host : str
    """

    pid: int
    host: str

    @classmethod
    def me(cls) -> Holder:
        """This process."""
        return cls(os.getpid(), socket.gethostname())

    @classmethod
    def parse(cls, text: str) -> Holder | None:
        """The holder written in a lock file (None if the text names none)."""
        parts = text.split()
        if len(parts) != 2 or not parts[0].isdigit():
            return None
        return cls(int(parts[0]), parts[1])

    def text(self) -> str:
        """The lock file's text."""
        return f"{self.pid} {self.host}\n"

    def gone(self) -> bool:
        """True if this holder is known to have ended: a process of this host that does
        not run any more (a holder on another host is never known to be gone)."""
        if self.host != socket.gethostname():
            return False
        try:
            os.kill(self.pid, 0)
        except ProcessLookupError:
            return True
        except PermissionError:
            return False  # alive, another user's
        return False


class FolderLock:
    """Hold ``path`` (a lock file) for this process; use as a context manager.

    Attributes
    ----------
    path : Path
    source : str
        The folder, for messages.
    taken_over : Holder or None
        The dead holder whose lock this one replaced (None if the lock was free).
    """

    def __init__(self, path: str | Path, source: str):
        self.path = Path(path)
        self.source = source
        self.taken_over: Holder | None = None
        self._handle = None

    def __enter__(self) -> FolderLock:
        for _ in range(ATTEMPTS):
            handle = open(self.path, "a+")
            try:
                fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                handle.close()
                self.taken_over = self._take_over() or self.taken_over
                continue
            if not _same_file(handle, self.path):  # replaced meanwhile: take the new one
                handle.close()
                continue
            handle.seek(0)
            handle.truncate()
            handle.write(Holder.me().text())
            handle.flush()
            self._handle = handle
            return self
        raise self._refusal(None)

    def __exit__(self, *exc) -> None:
        handle, self._handle = self._handle, None
        if handle is not None:
            fcntl.flock(handle, fcntl.LOCK_UN)
            handle.close()

    def _take_over(self) -> Holder | None:
        """Replace a dead holder's lock file by a new, unheld one; return that holder
        (None if the lock was meanwhile released). Refuse a live or unknown holder.

        Done under a short lock of the folder itself, so that two sweeps that find the
        same dead holder do not both replace the file.
        """
        folder = os.open(self.path.parent, os.O_RDONLY)
        try:
            fcntl.flock(folder, fcntl.LOCK_EX)
            with open(self.path, "a+") as handle:
                try:
                    fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
                except BlockingIOError:
                    handle.seek(0)
                    holder = Holder.parse(handle.read())
                else:
                    fcntl.flock(handle, fcntl.LOCK_UN)
                    return None
            if holder is None or not holder.gone():
                raise self._refusal(holder)
            fresh = self.path.with_name(f".tmp-{uuid.uuid4().hex}-{self.path.name}")
            fresh.write_text("")
            os.replace(fresh, self.path)
            return holder
        finally:
            os.close(folder)  # releases the folder's lock

    def _refusal(self, holder: Holder | None) -> InputError:
        who = f" (process {holder.pid} on {holder.host})" if holder is not None else ""
        return InputError(
            f"another sweep{who} is writing into this folder; wait for it to end or give "
            "another --out",
            source=self.source,
        )


def _same_file(handle, path: Path) -> bool:
    try:
        return os.stat(path).st_ino == os.fstat(handle.fileno()).st_ino
    except FileNotFoundError:
        return False
