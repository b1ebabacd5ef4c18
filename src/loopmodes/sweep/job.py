"""One sweep from a family file to a results folder: what ``loopmodes sweep`` does.

Every input is checked before anything starts or is written (the family file, the map
axes, the results folder, the scheduler); then the members still missing are classified,
and the summary (``summary.txt``, ``summary.json``) and the map (``map.png``,
``map.svg``) are written next to ``results.parquet``.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from loopmodes.errors import AnalysisError, InputError
from loopmodes.sweep.classify import TIMEOUT
from loopmodes.sweep.engines import DaskEngine, ProcessEngine
from loopmodes.sweep.family import load_family
from loopmodes.sweep.runner import SweepOutcome, run_sweep
from loopmodes.sweep.signature_map import map_axes, signature_map, write_map
from loopmodes.sweep.store import ResultStore
from loopmodes.sweep.summary import Summary, summarize


@dataclass(frozen=True)
class SweepReport:
    """What a finished sweep wrote.

    Attributes
    ----------
    outcome : SweepOutcome
    summary : Summary
    files : tuple of Path
        The results table, the summary and the map.
    map_note : str
        What the ``curves`` function said about the map's special values ("" without).
    """

    outcome: SweepOutcome
    summary: Summary
    files: tuple[Path, ...]
    map_note: str = ""


def sweep(
    family_file: str | Path,
    out: str | Path,
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    chunk: int | None = None,
    timeout: float = TIMEOUT,
    retry_failed: bool = False,
    axes: str | None = None,
    curves=None,
) -> SweepReport:
    """Classify a family into a results folder (resuming it), then summarise and map it.

    Parameters
    ----------
    family_file : path
        The family file (`loopmodes.sweep.family`).
    out : path
        The results folder (`loopmodes.sweep.store`).
    scheduler : str, optional
        Address of an existing Dask scheduler; default: worker processes on this machine.
    workers : int, optional
        Worker processes on this machine (not with ``scheduler``).
    chunk : int, optional
        Members per task.
    timeout : float
        Time limit of each architecture, seconds (members stored as timed out under a
        smaller one are computed again).
    retry_failed : bool
        Compute again the members stored as failed or timed out.
    axes : str, optional
        The map's parameters, ``"X,Y"`` or ``"X"`` (default: the first two varied).
    curves : callable, optional
        ``curves(family, x, y) -> (functions, note)``: exact special curves to draw on
        the map (`signature_map`) and a note on them; the CLI passes
        `loopmodes.special.sweep_curves.sweep_curves`.

    Raises
    ------
    InputError
        Bad family file, map axes or folder, unreachable scheduler (nothing written).
    """
    family = load_family(family_file)
    x, y = map_axes(family.parameters, axes)
    if scheduler is not None and workers is not None:
        raise InputError(
            "--workers is for this machine's processes; a cluster given with "
            "--scheduler has its own workers",
            source="--workers",
        )
    ResultStore.check(out, family)
    engine = DaskEngine.connect(scheduler) if scheduler is not None else None
    try:
        outcome = run_sweep(
            family,
            out,
            engine=engine if engine is not None else (lambda: ProcessEngine(workers)),
            chunk=chunk,
            timeout=timeout,
            retry_failed=retry_failed,
        )
    finally:
        if engine is not None:
            engine.close()
    if outcome.table is None:
        raise AnalysisError(f"the sweep ended with members missing in {out}; run it again")
    folder = Path(out)
    summary = summarize(outcome.table, family.name)
    (folder / "summary.txt").write_text(summary.text() + "\n", "utf-8")
    (folder / "summary.json").write_text(json.dumps(summary.to_json(), indent=2) + "\n", "utf-8")
    drawn, note = curves(family, x, y) if curves is not None else ((), "")
    figure = signature_map(
        outcome.table,
        x,
        y,
        degrees=dict(family.angle_parameters),
        title=family.name,
        curves=drawn,
    )
    maps = write_map(figure, folder)
    files = (folder / "results.parquet", folder / "summary.txt", folder / "summary.json", *maps)
    return SweepReport(outcome, summary, files, note)
