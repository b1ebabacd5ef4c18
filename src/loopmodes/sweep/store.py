"""The results folder of a sweep: Parquet parts written as results arrive, then one table.

Layout of ``--out DIR``::

    DIR/sweep.json          what the folder holds: the family's fingerprint, name, size
    DIR/family.toml         a copy of the family file (for the record)
    DIR/parts/part-*.parquet  one file per finished task, written as it arrives
    DIR/results.parquet     every member, sorted by member index (when the sweep is done)

Every file is written to a hidden temporary name, flushed to disk and renamed, so a sweep
killed at any moment leaves only whole files; whatever is in ``parts/`` is done and is
skipped when the same command runs again (``pyarrow.parquet.read_table("DIR/parts")``
reads the partial results meanwhile), but for what `ResultStore.redo` names: members
that timed out under a smaller limit, and failures when asked. Parts are numbered in the
order they are written; a member's newest row is its result. A folder that holds
another family's results is refused before anything is written.

Columns of the table: ``member`` (index in the family), one float column per varied
parameter, then `RESULT_COLUMNS`. The ``seconds`` column (wall time of each
classification) is the only one that differs between two runs of the same sweep: an
interrupted and resumed sweep gives a table equal to an uninterrupted one in every other
column and in row order.
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import shutil
import uuid
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from loopmodes.errors import InputError
from loopmodes.sweep.family import Family
from loopmodes.sweep.lock import FolderLock

MANIFEST = "sweep.json"
RESULTS = "results.parquet"
PARTS = "parts"
_NUMBERED = re.compile(r"part-r\d{12}-")
COMPACT = 256
"""Part files merged into one when there are more than this many."""
FORMAT = 2
"""Version of the folder layout and result columns (2: circuits and singular added)."""
LOCK = ".lock"
"""Held by the sweep writing into the folder (`loopmodes.sweep.lock`)."""

RESULT_COLUMNS = (
    ("signature", pa.string()),
    ("kinematotropic", pa.bool_()),
    ("modes", pa.int64()),
    ("dofs", pa.string()),
    ("isolated", pa.int64()),
    ("transitions", pa.int64()),
    ("circuits", pa.string()),
    ("singular", pa.int64()),
    ("route", pa.string()),
    ("status", pa.string()),
    ("message", pa.string()),
    ("residual", pa.float64()),
    ("tolerance", pa.float64()),
    ("length_scale", pa.float64()),
    ("parameters", pa.string()),
    ("timeout", pa.float64()),
    ("seconds", pa.float64()),
)
"""Result columns, in order. ``parameters`` holds the exact values as text
(``"alpha3=pi/2; r=1"``); ``seconds`` is the only column that varies between runs."""
VARYING = ("seconds",)
"""Columns left out when two results tables are compared."""


def results_schema(family: Family) -> pa.Schema:
    """The schema of a family's results table, with the family in its metadata."""
    fields = [pa.field("member", pa.int64(), nullable=False)]
    fields += [pa.field(name, pa.float64()) for name in family.parameters]
    fields += [pa.field(name, kind) for name, kind in RESULT_COLUMNS]
    meta = {
        "family": family.name,
        "fingerprint": family.fingerprint,
        "members": family.size,
        "parameters": list(family.parameters),
        "degrees": dict(family.angle_parameters),
        "varying_columns": list(VARYING),
    }
    return pa.schema(fields, metadata={"loopmodes.sweep": json.dumps(meta, sort_keys=True)})


def sweep_metadata(table: pa.Table) -> dict:
    """The family metadata stored with a results table."""
    raw = (table.schema.metadata or {}).get(b"loopmodes.sweep")
    if raw is None:
        raise ValueError("not a loopmodes sweep table (no loopmodes.sweep metadata)")
    return json.loads(raw)


class ResultStore:
    """A sweep's results folder (see the module docstring). Use `ResultStore.open`.

    Attributes
    ----------
    folder : Path
    family : Family
    schema : pyarrow.Schema
    """

    def __init__(self, folder: Path, family: Family):
        self.folder = folder
        self.family = family
        self.schema = results_schema(family)
        self._parts = folder / PARTS

    # ----- opening ----------------------------------------------------------------------
    @classmethod
    def check(cls, folder: str | Path, family: Family) -> None:
        """Check, without writing anything, that the folder can take the family's results.

        Whether the folder (or, for a new one, the folder it goes into) takes files is
        tried by creating and removing a hidden file there (`check_writable`): the
        permission bits alone do not tell (a read-only file system, ``/proc``, root).

        Raises
        ------
        InputError
            If the folder holds another family's results or other files, cannot be
            written into or created, or a varied parameter's name is a result column.
        """
        folder = Path(folder)
        reserved = {"member", *(name for name, _ in RESULT_COLUMNS)}
        for name in family.parameters:
            if name in reserved:
                raise InputError(
                    f"a varied parameter may not be called {name!r} (a column of the results)",
                    source=family.source,
                    field=f"parameters.{name}",
                )
        if folder.exists() and not folder.is_dir():
            raise InputError("exists and is not a folder", source=str(folder))
        manifest = folder / MANIFEST
        if manifest.exists():
            cls._check_manifest(manifest, family)
        elif folder.exists() and any(folder.iterdir()):
            raise InputError(
                f"is not empty and holds no sweep (no {MANIFEST}); give a new or empty folder",
                source=str(folder),
            )
        check_writable(folder)

    @classmethod
    def open(cls, folder: str | Path, family: Family) -> ResultStore:
        """Open (or create) the results folder of a family (see `check`)."""
        cls.check(folder, family)
        store = cls(Path(folder), family)
        if not (store.folder / MANIFEST).exists():
            store._create()
        return store

    @contextlib.contextmanager
    def writing(self):
        """Hold the folder for this sweep alone while it runs (`lock.FolderLock` on
        ``.lock``, released when the sweep ends, however it ends; the lock of a sweep
        whose process is gone is taken over).

        Yields
        ------
        FolderLock
            Its ``taken_over`` names the dead sweep whose lock was taken over, if any.

        Raises
        ------
        InputError
            If another sweep is writing into the folder.
        """
        with FolderLock(self.folder / LOCK, str(self.folder)) as lock:
            yield lock

    @staticmethod
    def _check_manifest(path: Path, family: Family) -> None:
        try:
            data = json.loads(path.read_text("utf-8"))
            fingerprint = data["fingerprint"]
        except (OSError, ValueError, KeyError, TypeError):
            raise InputError("is not a sweep manifest", source=str(path)) from None
        if data.get("format", 1) != FORMAT:
            raise InputError(
                f"was written by another version of loopmodes (results format "
                f"{data.get('format', 1)}, this one writes {FORMAT}); give another --out "
                "folder",
                source=str(path.parent),
            )
        if fingerprint != family.fingerprint:
            raise InputError(
                f"holds the results of another family ({data.get('family')!r} from "
                f"{data.get('source')}, {data.get('members')} members), not of "
                f"{family.name!r} from {family.source}; give another --out folder",
                source=str(path.parent),
            )

    def _create(self) -> None:
        self.folder.mkdir(parents=True, exist_ok=True)
        family = self.family
        try:
            text = Path(family.source).read_text("utf-8")
        except OSError:
            text = None
        if text is not None:
            _atomic_write_bytes(self.folder / "family.toml", text.encode("utf-8"))
        manifest = {
            "format": FORMAT,
            "family": family.name,
            "source": family.source,
            "fingerprint": family.fingerprint,
            "members": family.size,
            "parameters": list(family.parameters),
        }
        data = json.dumps(manifest, indent=2, sort_keys=True) + "\n"
        _atomic_write_bytes(self.folder / MANIFEST, data.encode("utf-8"))

    # ----- reading ----------------------------------------------------------------------
    def table(self) -> pa.Table:
        """Every result so far (final table and parts), one row per member, sorted."""
        tables = []
        final = self.folder / RESULTS
        if final.exists():
            tables.append(pq.read_table(final, schema=self.schema))
        for path in self._part_files():
            try:
                tables.append(pq.read_table(path, schema=self.schema))
            except (OSError, pa.ArrowInvalid):
                continue  # unreadable: its members are simply computed again
        if not tables:
            return self.schema.empty_table()
        return _unique_sorted(pa.concat_tables(tables))

    def done(self) -> np.ndarray:
        """Sorted indices of the members with a result."""
        return self.table()["member"].to_numpy()

    def redo(
        self, timeout: float, *, failed: bool = False, table: pa.Table | None = None
    ) -> dict[str, np.ndarray]:
        """Members with a result that a run with time limit ``timeout`` computes again.

        Parameters
        ----------
        timeout : float
            The time limit of each member in this run, seconds.
        failed : bool
            Also the members that failed (status ``error``) or timed out under any limit.
        table : pyarrow.Table, optional
            `table` if the caller has it already.

        Returns
        -------
        dict of str to numpy.ndarray
            ``"timeout"``: members that timed out under a smaller limit (or, with
            ``failed``, under any); ``"error"``: failed members (with ``failed`` only).
            Sorted member indices.
        """
        table = (self.table() if table is None else table).select(["member", "status", "timeout"])
        members = table["member"].to_numpy()
        status = np.asarray(table["status"].to_pylist(), dtype=object)
        limit = table["timeout"].to_numpy(zero_copy_only=False).astype(float)
        timed_out = status == "timeout"
        if not failed:
            timed_out &= limit < timeout
        out = {"timeout": members[timed_out]}
        out["error"] = members[status == "error"] if failed else members[:0]
        return out

    @property
    def finished(self) -> bool:
        """True once the final table holds every member."""
        final = self.folder / RESULTS
        return final.exists() and pq.read_metadata(final).num_rows == self.family.size

    def _part_files(self) -> list[Path]:
        if not self._parts.is_dir():
            return []
        return sorted(self._parts.glob("part-*.parquet"))  # the order they were written in

    # ----- writing ----------------------------------------------------------------------
    def write(self, rows: list[dict]) -> None:
        """Write the rows of one finished task as a part file (atomically).

        Parameters
        ----------
        rows : list of dict
            ``member`` and the result columns (`Classification.row`, ``timeout``);
            parameter columns are filled in from the family.
        """
        if not rows:
            return
        table = self._rows_table(rows)
        self._parts.mkdir(exist_ok=True)
        _atomic_write_table(table, self._new_part(int(min(r["member"] for r in rows))))
        parts = self._part_files()
        if len(parts) > COMPACT:
            self._compact(parts)

    def _rows_table(self, rows: list[dict]) -> pa.Table:
        full = []
        for row in rows:
            member = self.family.member(int(row["member"]))
            values = dict(zip(self.family.parameters, member.floats, strict=True))
            text = "; ".join(f"{k}={v}" for k, v in member.values)
            full.append({**row, **values, "parameters": text})
        return pa.Table.from_pylist(full, schema=self.schema)

    def _new_part(self, first: int) -> Path:
        """The name of the next part: after every part there, in name order (parts of
        an older version, ``part-MEMBER-*``, sort before the numbered ``part-rN-*``)."""
        numbers = [int(p.name[6:18]) for p in self._part_files() if _NUMBERED.match(p.name)]
        number = max(numbers, default=-1) + 1
        return self._parts / f"part-r{number:012d}-{first:09d}-{uuid.uuid4().hex[:8]}.parquet"

    def _compact(self, parts: list[Path]) -> None:
        tables = [pq.read_table(p, schema=self.schema) for p in parts]
        merged = _unique_sorted(pa.concat_tables(tables))
        _atomic_write_table(merged, self._new_part(int(merged["member"][0].as_py())))
        for path in parts:
            path.unlink(missing_ok=True)

    def finish(self) -> pa.Table | None:
        """Write ``results.parquet`` if every member has a result; return the table.

        Returns None (and writes nothing) while members are missing. The parts are
        removed once the final table is on disk.
        """
        table = self.table()
        if len(table) != self.family.size:
            return None
        final = self.folder / RESULTS
        if not self.finished or self._part_files():
            _atomic_write_table(table, final)
        shutil.rmtree(self._parts, ignore_errors=True)
        return table


WRITTEN = (LOCK, MANIFEST, RESULTS, PARTS, "summary.txt", "summary.json", "map.png", "map.svg")
"""What a sweep writes or replaces in its folder."""


def check_writable(folder: Path) -> None:
    """Check that a sweep can write its results into ``folder`` (existing or not).

    A hidden file (a folder, for a new results folder: in the nearest existing parent) is
    created and removed at once; the files a sweep rewrites must be writable too.

    Raises
    ------
    InputError
        Naming the folder, and what cannot be written.
    """
    folder = Path(folder)
    if not folder.exists():
        parent = next((p for p in folder.absolute().parents if p.exists()), None)
        if parent is None or not parent.is_dir():
            raise InputError(
                f"cannot create the results folder: {parent} is not a folder", source=str(folder)
            )
        problem = _probe(parent, directory=True)
        if problem:
            raise InputError(
                f"cannot create the results folder: {parent} does not take new files "
                f"({problem}); give --out a folder you may write into",
                source=str(folder),
            )
        return
    problem = _probe(folder, directory=False)
    if problem is None:
        for name in WRITTEN:
            path = folder / name
            if path.exists() and not os.access(path, os.W_OK | (os.X_OK * path.is_dir())):
                problem = f"{name} is read-only"
                break
    if problem:
        raise InputError(
            f"cannot write into the results folder ({problem}); give --out a folder you "
            "may write into",
            source=str(folder),
        )


def _probe(where: Path, *, directory: bool) -> str | None:
    """Why a new file (or folder) cannot be made in ``where``, or None (it can; the probe
    is removed at once)."""
    probe = where / f".loopmodes-probe-{uuid.uuid4().hex}"
    try:
        if directory:
            probe.mkdir()
            probe.rmdir()
        else:
            probe.touch(exist_ok=False)
            probe.unlink()
    except OSError as exc:
        return exc.strerror or type(exc).__name__
    return None


def comparable(table: pa.Table) -> pa.Table:
    """The table without the columns that vary between runs (`VARYING`)."""
    return table.drop_columns([c for c in VARYING if c in table.column_names])


def _unique_sorted(table: pa.Table) -> pa.Table:
    """One row per member, sorted; of several rows of a member (a recomputation), the
    last one (the rows come oldest first)."""
    members = table["member"].to_numpy()
    order = np.argsort(members, kind="stable")
    ordered = members[order]
    keep = np.ones(len(order), dtype=bool)
    keep[:-1] = ordered[1:] != ordered[:-1]
    return table.take(pa.array(order[keep]))


def _atomic_write_table(table: pa.Table, path: Path) -> None:
    _durable_write(path, lambda handle: pq.write_table(table, handle))


def _atomic_write_bytes(path: Path, data: bytes) -> None:
    _durable_write(path, lambda handle: handle.write(data))


def _durable_write(path: Path, write) -> None:
    """``write(handle)`` into a temporary file of a unique name (several processes may
    write the same store), synced to disk, then renamed onto ``path``."""
    temporary = path.with_name(f".tmp-{uuid.uuid4().hex}-{path.name}")
    try:
        with open(temporary, "wb") as handle:
            write(handle)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(temporary, path)
    finally:
        temporary.unlink(missing_ok=True)
