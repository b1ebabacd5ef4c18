"""Certified in seconds? The mode analysis of every preset and benchmark loop, per route.

Run: ``.venv/bin/python benchmarks/bench_certify.py [--limit SECONDS] [--skip-singular]
[NAME ...]``

For each loop (the general presets and ``benchmarks/loops/*.toml``: planar 5R-7R,
spherical 4R-6R with twists in whole degrees, both Bricards, Sarrus with offsets, RRRS,
RRRRRS, a generic 7R, a 6R of right twists) prints the wall time of the whole analysis
(`find_modes_general`, engines, real points, meetings, traced modes, local tests) under a
``--limit`` second budget (default 60, as ``analyze --timeout 60``), the route that
answered, whether the answer is certified, what it found, and, in the same process with
the same limit, the time of Singular's minAssGTZ over Q (or the number field) on the whole
loop ideal alone, or that it did not finish. The last column is the ratio of the two
times (how many times faster the analysis answers than Singular alone decomposes). The
circuits column gives, per 1- or 2-DOF mode, its real circuits, ``x`` when counted exactly
and ``t`` when counted by tracing (for 2-DOF modes: fibres between exact critical points),
``?`` when not counted.
Goal (2 quiet cores): every loop certified, each under 10 s, four-joint loops under 1 s.
"""

from __future__ import annotations

import argparse
import pathlib
import time

import loopmodes
from loopmodes.algebra.decompose import minimal_primes
from loopmodes.algebra.singular import SingularError
from loopmodes.analysis.general import exact_loop_ideal, find_modes_general
from loopmodes.errors import InputError
from loopmodes.limits import Deadline

PRESETS = (
    "planar-4r-generic",
    "planar-parallelogram",
    "planar-rhombus",
    "planar-kite",
    "planar-4r-flat",
    "bennett",
    "sarrus",
    "general-6r",
    "bricard-line-symmetric",
    "bricard-orthogonal",
    "spherical-3r-mixed",
    "rccc",
)
LOOPS = pathlib.Path(__file__).parent / "loops"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--limit", type=float, default=60.0, help="budget, seconds")
    parser.add_argument("--skip-singular", action="store_true", help="no Singular column")
    parser.add_argument("names", nargs="*", help="presets or loop files (default: all)")
    args = parser.parse_args()
    names = args.names or [*PRESETS, *sorted(str(p) for p in LOOPS.glob("*.toml"))]
    header = (
        f"{'loop':<26} {'analysis':>9}  {'route':<12} {'certified':<9} "
        f"{'found':<30} {'circuits':<9} {'Singular alone':>15} {'ratio':>6}"
    )
    print(header)
    print("-" * len(header))
    certified = total = 0
    for name in names:
        mech = loopmodes.load(name)
        label = pathlib.Path(name).stem if name.endswith(".toml") else name
        start = time.perf_counter()
        try:
            analysis = find_modes_general(mech, deadline=Deadline.after(args.limit))
        except InputError as exc:
            print(f"{label:<26} refused: {exc}")
            continue
        seconds = time.perf_counter() - start
        total += 1
        certified += bool(analysis.certified)
        dofs = ",".join(str(m.dof) for m in analysis.modes) or "-"
        found = (
            f"{len(analysis.modes)} modes ({dofs}), {len(analysis.transitions)} tr, "
            f"{len(analysis.isolated)} iso"
        )
        curves = [m for m in analysis.modes if m.dof <= 2]
        circuits = (
            ",".join(
                "?" if m.circuits is None else f"{m.circuits}{'x' if m.circuits_proof else 't'}"
                for m in curves
            )
            or "-"
        )
        alone, ratio = "-", ""
        if not args.skip_singular:
            ideal, _ = exact_loop_ideal(mech)
            t = time.perf_counter()
            try:
                minimal_primes(ideal, timeout=args.limit)
                singular = time.perf_counter() - t
                alone, ratio = f"{singular:.2f} s", f"{singular / seconds:.2g}"
            except SingularError:
                alone, ratio = f"> {args.limit:g} s", f"> {args.limit / seconds:.2g}"
        print(
            f"{label:<26} {seconds:>7.2f} s  {analysis.engine:<12} "
            f"{'yes' if analysis.certified else 'no':<9} {found:<30} {circuits:<9} "
            f"{alone:>15} {ratio:>6}"
        )
    print(f"\n{certified} of {total} loops certified (budget {args.limit:g} s each)")


if __name__ == "__main__":
    main()
