"""The exact special values of a family against a sweep of its members.

Run: ``PYTHONPATH=src .venv/bin/python benchmarks/bench_special_values.py [--members N]
[--only NAME]``

For each family (the docs' four-bar families and `benchmarks/families/`; a family of two
free parameters is timed to its whole map, its special curves counted as "special"):
the wall time of `family_special_values` (the complete exact answer), and the wall time
of classifying N members of the same interval one by one as a sweep does
(`loopmodes.sweep.classify.classify_many`, in this process, N = 40 by default), scaled to
1,000 members. The issue's goal: the exact answer faster than the 1,000-member sweep
(ratio < 1) and under 60 s for a four-joint family.
"""

from __future__ import annotations

import argparse
import itertools
import time
from pathlib import Path

import sympy as sp

from loopmodes.limits import Deadline
from loopmodes.special.special_values import family_special_values
from loopmodes.sweep.classify import classify_many
from loopmodes.sweep.family import load_family

ROOT = Path(__file__).resolve().parent.parent
FAMILIES = (
    ROOT / "docs" / "examples" / "four-bar-family.toml",
    ROOT / "docs" / "examples" / "four-bar-two-links.toml",
    ROOT / "docs" / "examples" / "bennett-family.toml",
    ROOT / "docs" / "examples" / "sarrus-family.toml",
    ROOT / "docs" / "examples" / "rrrrs-twist-family.toml",
    ROOT / "docs" / "examples" / "five-bar-family.toml",
    ROOT / "docs" / "examples" / "five-bar-two-links.toml",
    *sorted((ROOT / "benchmarks" / "families").glob("*.toml")),
)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--members", type=int, default=40)
    parser.add_argument("--only", default="", help="only the families whose name has this")
    args = parser.parse_args()
    print(f"{'family':<26} {'exact':>8} {'special':>7} {'sweep/member':>12} "
          f"{'1000 members':>12} {'ratio':>6}")  # fmt: skip
    for path in (p for p in FAMILIES if args.only in p.stem):
        start = time.perf_counter()
        result = family_special_values(path, deadline=Deadline.after(300))
        exact = time.perf_counter() - start
        family = load_family(path)
        grids = []
        side = args.members if len(family.axes) == 1 else max(2, round(args.members**0.5))
        for axis in family.axes:
            low, high = sp.N(axis.start), sp.N(axis.stop)
            grids.append([f"{float(low + (high - low) * (k + 0.5) / side):.6g}"
                          for k in range(side)])  # fmt: skip
        members = [family.mechanism.with_parameters(**dict(zip(family.parameters, values,
                                                                strict=True)))
                   for values in itertools.product(*grids)]  # fmt: skip
        special = len(result.special) if hasattr(result, "special") else len(result.curves)
        start = time.perf_counter()
        list(classify_many(members, timeout=20))
        per_member = (time.perf_counter() - start) / len(members)
        sweep = 1000 * per_member
        print(f"{path.stem:<26} {exact:>7.2f}s {special:>7} {per_member:>11.3f}s "
              f"{sweep:>11.0f}s {exact / sweep:>6.3f}")  # fmt: skip


if __name__ == "__main__":
    main()
