"""What the analysis inside the modes costs: singular configurations, joint limits, circuits.

Run: ``PYTHONPATH=src .venv/bin/python benchmarks/bench_inside_modes.py [NAME ...]``

For each loop (presets and files; default: the four-bars, spherical and Bennett presets,
the RRRRS presets and the benchmark loops that have them), `find_modes` end to end (an
RRRRS by its family's structured route, the rest by the general core), the time of
its stage "singular configurations and limits" (`timings["singular"]`), its share of the
total and the ratio total / (total - stage): the goal is at most 2 (the extra analysis
does not more than double the time of the analysis). The exact circuit count runs inside
the elimination route; its processor time (``circuits``) is counted in the stage here, and
so are the circuits and joint ranges of the 2-DOF modes (``surfaces``).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import loopmodes
from loopmodes.analysis.modes import find_modes

LOOPS = (
    "planar-4r-generic",
    "planar-parallelogram",
    "planar-rhombus",
    "planar-kite",
    "bennett",
    "spherical-3r-mixed",
    "sarrus",
    "bricard-orthogonal",
    "rccc",
    "rrrrs-generic-rational",
    "rrrrs-perpendicular",
    "benchmarks/loops/four-bar-change-point.toml",
    "benchmarks/loops/planar-5r-collinear.toml",
    "benchmarks/loops/planar-5r.toml",
    "benchmarks/loops/spherical-4r-degrees.toml",
    "benchmarks/loops/rrrrrs-generic.toml",
)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="*", help="presets or loop files (default: a list)")
    args = parser.parse_args()
    root = Path(__file__).resolve().parent.parent
    names = args.names or [str(root / n) if n.endswith(".toml") else n for n in LOOPS]
    print(f"{'loop':<28}{'total':>9}{'stage':>9}{'circuits':>9}{'share':>8}{'ratio':>8}  found")
    print("-" * 96)
    worst = 0.0
    for name in names:
        mechanism = loopmodes.load(name)
        found = find_modes(mechanism)
        total, stage = found.timings["total"], found.timings.get("singular", 0.0)
        circuits = found.timings.get("circuits", 0.0) + found.timings.get("surfaces", 0.0)
        stage += circuits
        ratio = total / max(total - stage, 1e-9)
        worst = max(worst, ratio)
        cranks = sum(1 for j in found.joint_limits if j.crank)
        what = (
            f"{len(found.singular)} singular, {len(found.joint_limits)} joints "
            f"({cranks} cranks)"
            + ("" if found.singular_known else ", singular not computed")
            + f"; circuits {[m.circuits for m in found.modes]}"
            + (" exact" if any(m.circuits_proof for m in found.modes) else "")
        )
        print(
            f"{mechanism.name:<28}{total:8.2f}s{stage:8.2f}s{circuits:8.2f}s{stage / total:8.0%}"
            f"{ratio:8.2f}  "
            f"{what}"
        )
    print(f"\nlargest ratio total / (total - stage): {worst:.2f} (goal <= 2)")


if __name__ == "__main__":
    main()
