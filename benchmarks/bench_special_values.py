"""The exact special values of a family against a sweep of its members.

Run: ``PYTHONPATH=src .venv/bin/python benchmarks/bench_special_values.py [--members N]``

For each family (the docs' four-bar over its ground link and `benchmarks/families/`):
the wall time of `family_special_values` (the complete exact answer), and the wall time
of classifying N members of the same interval one by one as a sweep does
(`loopmodes.sweep.classify.classify_many`, in this process, N = 40 by default), scaled to
1,000 members. The issue's goal: the exact answer faster than the 1,000-member sweep
(ratio < 1) and under 60 s for a four-joint family.
"""

from __future__ import annotations

import argparse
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
    *sorted((ROOT / "benchmarks" / "families").glob("*.toml")),
)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--members", type=int, default=40)
    args = parser.parse_args()
    print(f"{'family':<26} {'exact':>8} {'special':>7} {'sweep/member':>12} "
          f"{'1000 members':>12} {'ratio':>6}")  # fmt: skip
    for path in FAMILIES:
        start = time.perf_counter()
        result = family_special_values(path, deadline=Deadline.after(300))
        exact = time.perf_counter() - start
        family = load_family(path)
        [axis] = family.axes
        low, high = sp.N(axis.start), sp.N(axis.stop)
        values = [low + (high - low) * (k + 0.5) / args.members for k in range(args.members)]
        members = [family.mechanism.with_parameters(**{axis.name: f"{float(v):.6g}"})
                   for v in values]  # fmt: skip
        start = time.perf_counter()
        list(classify_many(members, timeout=20))
        per_member = (time.perf_counter() - start) / args.members
        sweep = 1000 * per_member
        print(f"{path.stem:<26} {exact:>7.2f}s {len(result.special):>7} {per_member:>11.3f}s "
              f"{sweep:>11.0f}s {exact / sweep:>6.3f}")  # fmt: skip


if __name__ == "__main__":
    main()
