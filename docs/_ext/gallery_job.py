"""One gallery entry of the documentation, made during the build (run by
``loopmodes_docs.py`` as ``python gallery_job.py PRESET FOLDER``).

Analyses the preset with the public API (`loopmodes.analysis.analyze`), writes into
FOLDER the figures of `loopmodes.views.plot` (modes; for an RRRRS also theta2) and a
picture of the solid model of every mode (`loopmodes.views.still`) as PNG, and
``PRESET.json``: what the pictures are and a line of facts from the analysis.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np

import loopmodes
from loopmodes.analysis.analyze import analyze
from loopmodes.views.plot import figure_names, modes_figure, theta2_figure
from loopmodes.views.raster import RasterScene
from loopmodes.views.solid import SolidExtent
from loopmodes.views.still import StillStyle, save_still, still

STILL_STYLE = StillStyle(width=520, height=440, supersample=2)
MAX_STILLS = 3
TIMEOUT = 120.0


def facts(analysis) -> str:
    """One line: modes and their DOF, transitions, singular configurations, certificate."""
    found = analysis.modes
    if found is None:
        return f"Modes not computed: {analysis.modes_error}"
    dofs = ", ".join(str(m.dof) for m in found.modes) or "none"
    parts = [
        f"{len(found.modes)} motion mode(s) (DOF {dofs})",
        f"{len(found.transitions)} transition(s)",
        f"{len(found.singular)} singular configuration(s) inside the modes"
        + ("" if found.singular_known else " (not computed for every mode)"),
    ]
    if found.isolated:
        parts.append(f"{len(found.isolated)} isolated configuration(s)")
    certified = "certified" if found.certified else "not certified"
    return "; ".join(parts) + f"; {found.engine} route, {certified}, over {found.field}."


def main(name: str, folder: Path) -> None:
    """Analyse ``name`` and write its pictures and summary into ``folder``."""
    from loopmodes.limits import Deadline

    start = time.perf_counter()
    mech = loopmodes.load(name)
    analysis = analyze(mech, timeout=TIMEOUT, deadline=Deadline.after(TIMEOUT))
    pictures = []
    builders = {"modes": modes_figure, "theta2": theta2_figure}
    captions = {
        "modes": "every joint against the first along every mode (modes.png)",
        "theta2": "theta2 against theta1: the QME branches (theta2.png)",
    }
    for figure in figure_names(analysis):
        if figure not in builders:
            continue
        fig = builders[figure](analysis)
        file = f"{name}-{figure}.png"
        fig.savefig(folder / file, dpi=90)
        pictures.append({"file": file, "caption": f"{mech.title}: {captions[figure]}"})
    shown = [p.theta for p in analysis.paths.all()] + list(analysis.paths.pictures.values())
    extent = SolidExtent.of(mech, np.vstack(shown)) if shown else None
    scene = RasterScene.build(mech, segments=16, max_edge=np.inf, extent=extent)
    for mode_id, theta in list(analysis.paths.pictures.items())[:MAX_STILLS]:
        mode = analysis.modes.mode(mode_id) if analysis.modes is not None else None
        title = f"mode {mode_id}" + (f" ({mode.dof}-DOF)" if mode is not None else "")
        file = f"{name}-mode-{mode_id}.png"
        save_still(still(scene, theta, title=title, style=STILL_STYLE), folder / file)
        pictures.append({"file": file, "caption": f"{mech.title}: solid model, {title}"})
    summary = {
        "name": name,
        "title": mech.title,
        "facts": facts(analysis),
        "pictures": pictures,
        "seconds": time.perf_counter() - start,
    }
    (folder / f"{name}.json").write_text(json.dumps(summary, indent=1), encoding="utf-8")


if __name__ == "__main__":
    main(sys.argv[1], Path(sys.argv[2]))
