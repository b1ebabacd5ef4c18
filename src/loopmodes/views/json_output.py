"""JSON views of results (plain dicts of str, float, bool, list; angles in radians).

These dicts are the machine contract of the CLI's ``--json`` output.
"""

from __future__ import annotations

import math

import numpy as np

from loopmodes.analysis.analyze import Analysis
from loopmodes.analysis.local import LocalMobility
from loopmodes.families.rrrrs.branches import BranchEnd
from loopmodes.families.rrrrs.solutions import Solutions
from loopmodes.model.mechanism import Mechanism


def solutions_json(mechanism: Mechanism, solutions: Solutions) -> dict:
    """The ``loopmodes solve --json`` document.

    Each result lists its configurations under ``solutions``; where theta2 is free (all
    coefficients vanish) they are the verified samples of the free fibre, each marked
    ``"fibre_sample": true``, the same the text output lists.
    """
    results = []
    for n in range(len(solutions)):
        items = []
        for k in range(int(solutions.count[n])):
            item = {
                "theta": _floats(solutions.theta[n, k]),
                "residual": float(solutions.residual[n, k]),
            }
            if solutions.theta3_free[n, k]:
                item["theta3_free"] = True  # theta3 is arbitrary; the value given is 0
            items.append(item)
        # where theta2 is free: the verified samples of the fibre, as the text lists them
        for m in np.flatnonzero(solutions.fibre_rows == n):
            for k in range(int(solutions.fibre_count[m])):
                item = {
                    "theta": _floats(solutions.fibre_samples[m, k]),
                    "residual": float(solutions.fibre_residual[m, k]),
                    "fibre_sample": True,
                }
                if solutions.fibre_theta3_free[m, k]:
                    item["theta3_free"] = True
                items.append(item)
        items.sort(key=lambda item: item["theta"][1])
        results.append(
            {
                "theta1": float(solutions.theta1[n]),
                "coefficients": _floats(solutions.coefficients[n]),
                "theta2_free": bool(solutions.theta2_free[n]),
                "solutions": items,
            }
        )
    return {
        "mechanism": mechanism.name,
        "tolerance": solutions.tolerance,
        "length_scale": solutions.length_scale,
        "tolerance_meaning": "residual |O_4 - S| <= tolerance * length_scale",
        "results": results,
    }


def mechanism_json(mechanism: Mechanism) -> dict:
    """Name, source, exact and float D-H values of a mechanism."""
    rows = mechanism.exact_joints()
    dh = mechanism.dh
    return {
        "name": mechanism.name,
        "title": mechanism.title,
        "reference": mechanism.reference,
        "reconstruction": mechanism.reconstruction,
        "notes": mechanism.notes,
        "source": mechanism.source,
        "parameters": {k: str(v) for k, v in mechanism.parameters.items()},
        "joints": [_joint_json(row, dh, i) for i, row in enumerate(rows)],
        "variables": list(mechanism.variable_names),
        "closure": _closure_json(mechanism),
    }


def _joint_json(row, dh, i: int) -> dict:
    out = {
        "type": row.kind,
        "alpha": str(row.alpha),
        "a": str(row.a),
        "alpha_value": float(dh.alpha[i]),
        "a_value": float(dh.a[i]),
    }
    if row.revolute:
        out.update(d=str(row.d), d_value=float(dh.d[i]))
    else:
        out.update(theta=str(row.theta), theta_value=float(dh.theta[i]))
    return out


def _closure_json(mechanism: Mechanism) -> dict:
    if mechanism.closure.type != "spherical":
        return {"type": mechanism.closure.type}
    return {
        "type": "spherical",
        "center": [str(c) for c in mechanism.exact_center()],
        "center_value": _floats(mechanism.dh.center),
    }


def analysis_json(analysis: Analysis, figures: dict | None = None) -> dict:
    """The ``loopmodes analyze --json`` document.

    Keys ``engine``, ``certified``, ``modes``, ``transitions``,
    ``isolated_configurations``, ``singular_configurations``, ``joint_limits``,
    ``complex_components``, ``unproved`` and ``paper`` are
    the modes contract (see `loopmodes.analysis.result.ModeAnalysis.to_json`, whose other
    keys are under ``modes_analysis``); ``qme``, ``vanishing``, ``branches`` and
    ``branch_ends`` are the paper's method (None and empty for loops other than the
    RRRRS); ``paths`` lists the configuration paths (animations, viewer) and
    ``figures`` the files written, relative to the output folder.
    """
    doc = {
        "mechanism": mechanism_json(analysis.mechanism),
        "tolerance": analysis.tolerance,
        "length_scale": analysis.length_scale,
        "tolerance_meaning": "every configuration's loop residual <= tolerance * length_scale",
        **qme_json(analysis),
        "figures": {k: [str(p) for p in v] for k, v in (figures or {}).items()},
        **modes_json(analysis),
        "paths": paths_json(analysis),
        "timings": dict(analysis.timings),
    }
    return doc


def qme_json(analysis: Analysis) -> dict:
    """The paper's method keys: ``qme``, ``vanishing``, ``branches``, ``branch_ends``."""
    qme = analysis.method
    if qme is None:
        return {"qme": None, "vanishing": None, "branches": [], "branch_ends": []}
    curves = qme.coefficients
    on = analysis.paths.branch_modes or ((),) * len(qme.branches.branches)
    branches = []
    for k, (branch, modes) in enumerate(zip(qme.branches.branches, on, strict=False), start=1):
        theta1 = branch.theta[:, 0]
        branches.append(
            {
                "id": k,
                "modes": list(modes),
                "closed": branch.closed,
                "theta1_range": [float(theta1.min()), float(theta1.max())],
                "theta2_range": [float(branch.theta[:, 1].min()), float(branch.theta[:, 1].max())],
                "samples": len(branch.theta),
                "start": _end(branch.start),
                "stop": _end(branch.stop),
            }
        )
    return {
        "qme": {
            "case": qme.case,
            "max_abs_coefficients": _floats(curves.max_abs),
            "identically_zero": [bool(z) for z in curves.identically_zero],
        },
        "vanishing": {
            "method": qme.vanishing.method,
            "everywhere": qme.vanishing.everywhere,
            "gcd": qme.vanishing.gcd,
            "points": [
                {
                    "theta1": p.theta1,
                    "theta1_deg": math.degrees(p.theta1),
                    "exact": p.exact,
                    "u_exact": p.u_exact,
                    "multiplicity": p.multiplicity,
                }
                for p in qme.vanishing.points
            ],
        },
        "branches": branches,
        "branch_ends": [_end(e) for e in qme.ends()],
    }


CONTRACT = ("engine", "certified", "modes", "transitions", "isolated_configurations",
            "singular_configurations", "joint_limits", "complex_components",
            "unproved")  # fmt: skip
"""Keys of `loopmodes.analysis.result.ModeAnalysis.to_json` at the top of the document."""


def modes_json(analysis: Analysis) -> dict:
    """The modes keys of the ``analyze --json`` document."""
    paper = [c.to_json() for c in analysis.method.paper] if analysis.method is not None else []
    if analysis.modes is None:
        return {
            "engine": None,
            "certified": False,
            "modes": [],
            "transitions": [],
            "isolated_configurations": [],
            "singular_configurations": [],
            "joint_limits": [],
            "complex_components": [],
            "unproved": [],
            "paper": paper,
            "modes_error": analysis.modes_error,
        }
    doc = analysis.modes.to_json()
    contract = {key: doc.pop(key) for key in CONTRACT}
    return {**contract, "paper": paper, "modes_analysis": doc, "modes_error": None}


def paths_json(analysis: Analysis) -> dict:
    """Summary of the configuration paths: what each shows and how it is driven."""
    names = analysis.mechanism.variable_names
    paths = analysis.paths

    def one(p) -> dict:
        return {
            "name": p.name,
            "title": p.title,
            "modes": list(p.modes),
            "transitions": list(p.transitions),
            "configurations": len(p),
            "closed": p.closed,
            "drive": [names[k] for k in p.drive],
        }

    return {
        "modes": [one(p) for p in paths.modes],
        "transitions": [one(p) for p in paths.transitions],
        "branches": len(paths.branches),
        "grids": [
            {
                "mode": g.mode,
                "drive": [names[k] for k in g.drive],
                "nodes": list(g.theta.shape[:2]),
                "closing_nodes": int(g.closes.sum()),
            }
            for g in paths.grids
        ],
        "notes": list(paths.notes),
    }


def local_json(mechanism: Mechanism, result: LocalMobility) -> dict:
    """The ``loopmodes local --json`` document."""
    return {"mechanism": mechanism.name, **result.to_json()}


def _end(end: BranchEnd | None) -> dict | None:
    if end is None:
        return None
    return {
        "kind": end.kind,
        "theta": _floats(end.theta),
        "residual": end.residual,
        "theta3_free": end.theta3_free,
    }


def _floats(values) -> list[float]:
    return [float(v) for v in np.asarray(values, dtype=float)]
