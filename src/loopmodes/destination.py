"""Output destinations checked before any work: a folder or a file that can be written.

A command that writes files (``analyze --out``, ``paper --out``, ``export``) checks its
destination first, so that a path it cannot write fails at once with a message naming
it, not after the whole analysis. The check writes nothing that stays: the folder (and
its missing parents) are created only when the results are written.

Writability is tested by creating a temporary file (or folder) in the nearest folder
that exists and removing it at once: permission bits do not tell (a superuser writes
anywhere but in read-only file systems, ``/sys`` or ``/proc``).

Every file is then written atomically (`write_atomically`): into a temporary file next
to it, renamed onto it at the end, so that no half-written file is ever left.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Callable
from pathlib import Path

from loopmodes.errors import InputError


def write_atomically(path: Path, write: Callable[[Path], object]) -> Path:
    """Write a file through a temporary file next to it: ``write(tmp)`` writes it (``tmp``
    is ``.NAME.tmp.SUFFIX`` in the same folder, so a writer that reads the format from
    the suffix still can), then it is renamed onto ``path``. The temporary file is
    removed whatever fails. Returns ``path``."""
    tmp = path.with_name(f".{path.name}.tmp{path.suffix}")
    try:
        write(tmp)
        tmp.replace(path)
    finally:
        with contextlib.suppress(OSError):  # e.g. its folder could not be created
            tmp.unlink(missing_ok=True)
    return path


def write_text_atomically(path: Path, text: str) -> Path:
    """`write_atomically` of a UTF-8 text file."""
    return write_atomically(path, lambda tmp: tmp.write_text(text, encoding="utf-8"))


def check_folder(path: Path | str) -> None:
    """Raise `InputError` unless ``path`` is a folder, or can be created as one, that
    files can be written into.

    Raises
    ------
    InputError
        Naming the path: it is a file, a parent is a file, or the nearest existing
        folder cannot be written.
    """
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise InputError("is a file, not a folder (expected a folder to write the results "
                         "into)", source=str(path))  # fmt: skip
    _check_writable(_nearest_existing(path), path)


def check_file(path: Path | str) -> None:
    """Raise `InputError` unless a file can be written at ``path`` (its folder exists and
    can be written, or can be created).

    Raises
    ------
    InputError
        Naming the path: it is a folder, a parent is a file, or the nearest existing
        folder cannot be written.
    """
    path = Path(path)
    if path.is_dir():
        raise InputError("is a folder (expected the path of a file)", source=str(path))
    _check_writable(_nearest_existing(path.parent, path), path)


def _nearest_existing(folder: Path, path: Path | None = None) -> Path:
    """The nearest of ``folder`` and its parents that exists; InputError (naming ``path``,
    default ``folder``) if it is a file."""
    current = folder
    while not current.exists() and current.parent != current:
        current = current.parent
    if current.exists() and not current.is_dir():
        raise InputError(f"cannot be written: {current} is a file, not a folder",
                         source=str(path or folder))  # fmt: skip
    return current


def _check_writable(folder: Path, path: Path) -> None:
    """InputError naming ``path`` unless a file can be created (and removed) in ``folder``."""
    try:
        handle, probe = tempfile.mkstemp(prefix=".loopmodes-probe-", dir=folder)
    except OSError as exc:
        reason = exc.strerror or str(exc)
        raise InputError(f"cannot be written: no file can be created in {folder} ({reason})",
                         source=str(path)) from None  # fmt: skip
    os.close(handle)
    with contextlib.suppress(OSError):
        os.unlink(probe)
