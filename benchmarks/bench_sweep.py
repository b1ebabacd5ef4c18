"""Sweep throughput: architectures per second per core, and the speed-up from 1 to 2 workers.

Two families, each swept by the default engine (worker processes on this machine) with
one worker and then with two, in the same run:

- generic: rrrrs-generic-rational (rational twists and lengths, no special geometry) with
  the offset d_4 and the length a_4 varied on a grid;
- degenerate: rrrrs-perpendicular with the twist alpha_3 crossing pi/2, where the 2-DOF
  mode appears (one member exactly degenerate, the others transcendental twists that the
  exact route replaces by nearby rational ones).

For each run it prints architectures per second of wall time (per worker), architectures
per CPU-second of the workers (what one core does, independent of other load on the
machine), and the speed-up. Then where the time of one generic architecture goes (in
this process): the structured route with and without printing polynomials, the real
points, the transitions, the forked child of the time limit (one per architecture, or
one per task as a sweep runs it), and `find_modes` for comparison.
Goal: >= 5 generic architectures per second per core, speed-up >= 1.8.

Usage: python benchmarks/bench_sweep.py [--generic N] [--degenerate N] [--dask]
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import tempfile
import time
from pathlib import Path

import loopmodes
from loopmodes.analysis.modes import find_modes
from loopmodes.families.rrrrs.signature import real_pieces, rrrrs_signature
from loopmodes.families.rrrrs.structured import structured_decomposition
from loopmodes.families.rrrrs.transitions import find_meetings
from loopmodes.limits import Deadline, run_limited
from loopmodes.model.mechfile import preset_text
from loopmodes.sweep.classify import classify, classify_many
from loopmodes.sweep.engines import DaskEngine, ProcessEngine
from loopmodes.sweep.family import parse_family
from loopmodes.sweep.progress import Progress
from loopmodes.sweep.runner import run_sweep


def generic_family(side: int):
    text = preset_text("rrrrs-generic-rational")
    head, *rows = text.split("[[joints]]")
    rows[3] = rows[3].replace('d = "0"', 'd = "d4"').replace('a = "6/5"', 'a = "a4"')
    grid = (
        f'[parameters]\nd4 = {{ from = 0, to = "3/2", count = {side} }}\n'
        f'a4 = {{ from = "4/5", to = "8/5", count = {side} }}\n'
    )
    head = head.replace('angle_unit = "rad"\n', f'angle_unit = "rad"\n{grid}')
    return parse_family("[[joints]]".join([head, *rows]), source="generic")


def degenerate_family(count: int):
    text = preset_text("rrrrs-perpendicular")
    head, *rows = text.split("[[joints]]")
    rows[2] = rows[2].replace('alpha = "pi/2"', 'alpha = "alpha3"')
    odd = count + (count + 1) % 2  # odd: pi/2 is a member
    head = head.replace(
        "[parameters]\nr = 1\n",
        f'[parameters]\nr = 1\nalpha3 = {{ from = "pi/2 - 1/5", to = "pi/2 + 1/5", '
        f"count = {odd} }}\n",
    )
    return parse_family("[[joints]]".join([head, *rows]), source="degenerate")


def children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def sweep_rate(family, engine, workers: int) -> tuple[float, float, int]:
    """(architectures per wall second, per worker CPU second, count) of one fresh sweep."""
    folder = Path(tempfile.mkdtemp(prefix="bench-sweep-"))
    try:
        cpu = children_cpu()
        bar = Progress(family.size, stream=open(os.devnull, "w"))
        outcome = run_sweep(family, folder, engine=engine, progress=bar)
        if isinstance(engine, DaskEngine):
            used = float("nan")  # Dask workers are not our children
        else:
            used = children_cpu() - cpu
        statuses = set(outcome.table["status"].to_pylist())
        if statuses != {"ok"}:
            print(f"    (statuses: {sorted(statuses)})")
        return outcome.computed / outcome.seconds, outcome.computed / used, outcome.computed
    finally:
        shutil.rmtree(folder, ignore_errors=True)


def warm_up() -> None:
    """Import and use the classification once (in a fresh Dask worker)."""
    classify(loopmodes.load("rrrrs-generic-rational"))


def report(name: str, family, dask: bool) -> None:
    print(f"{name}: {family.size} architectures")
    rates, cpus = {}, {}
    for workers in (1, 2):
        wall, cpu, _ = sweep_rate(family, ProcessEngine(workers), workers)
        rates[workers], cpus[workers] = wall, cpu
        print(
            f"  {workers} worker{'s' if workers > 1 else ' '}: {wall:6.2f} arch/s wall "
            f"({wall / workers:5.2f} per worker), {cpu:5.2f} arch per CPU-second"
        )
    print(
        f"  speed-up 1 -> 2 workers: {rates[2] / rates[1]:.2f} wall; "
        f"{2 * cpus[2] / cpus[1]:.2f} if each worker has a core of its own "
        "(2 x the ratio of the CPU rates)"
    )
    if dask:
        from distributed import LocalCluster

        for workers in (1, 2):
            with LocalCluster(
                n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
            ) as cluster:
                engine = DaskEngine.connect(cluster.scheduler_address)
                try:
                    engine.client.run(warm_up)  # imports and first use, not throughput
                    wall, _, _ = sweep_rate(family, engine, workers)
                finally:
                    engine.close()
            rates[f"dask{workers}"] = wall
            print(f"  Dask LocalCluster, {workers} worker(s): {wall:6.2f} arch/s wall")
        print(f"  Dask speed-up 1 -> 2 workers: {rates['dask2'] / rates['dask1']:.2f}")


def seconds(function, *args, repeat: int = 5) -> float:
    start = time.perf_counter()
    for _ in range(repeat):
        function(*args)
    return (time.perf_counter() - start) / repeat


def breakdown(family) -> None:
    mechanisms = [family.mechanism_of(m) for m in family.members(range(6))]
    rrrrs_signature(mechanisms[0])  # warm
    n = len(mechanisms)
    t_struct = sum(seconds(structured_decomposition, m, repeat=1) for m in mechanisms) / n
    t_lean = (
        sum(
            seconds(lambda m: structured_decomposition(m, describe=False), m, repeat=1)
            for m in mechanisms
        )
        / n
    )
    import cProfile
    import pstats

    profile = cProfile.Profile()
    profile.enable()
    for m in mechanisms:
        structured_decomposition(m)
    profile.disable()
    stats = pstats.Stats(profile)
    total = sum(v[3] for k, v in stats.stats.items() if k[2] == "structured_decomposition")
    text = sum(v[3] for k, v in stats.stats.items() if k[2] == "_text")
    decompositions = [structured_decomposition(m) for m in mechanisms]
    t_real = sum(seconds(real_pieces, d, repeat=1) for d in decompositions) / n
    reals = [real_pieces(d)[0] for d in decompositions]
    t_meet = (
        sum(
            seconds(find_meetings, d, r, repeat=1)
            for d, r in zip(decompositions, reals, strict=True)
        )
        / n
    )
    t_sig = sum(seconds(rrrrs_signature, m, repeat=1) for m in mechanisms) / n
    t_classify = sum(seconds(lambda m: classify(m), m, repeat=1) for m in mechanisms) / n
    t_many = seconds(lambda: list(classify_many(mechanisms)), repeat=1) / n
    t_fork = seconds(lambda: run_limited(len, (), deadline=Deadline.after(60), stage="x"))
    t_full = sum(seconds(find_modes, m, repeat=1) for m in mechanisms[:3]) / 3
    print("where the time of one generic architecture goes (this process, mean of 6):")
    print(
        f"  structured route          {t_struct * 1e3:7.1f} ms as find_modes runs it, "
        f"{100 * text / total:.0f}% of it printing polynomials (sympy factor_terms)"
    )
    print(f"    without display text    {t_lean * 1e3:7.1f} ms (describe=False, the sweep's)")
    print(f"  real points of the pieces {t_real * 1e3:7.1f} ms (2048 input angles)")
    print(f"  transitions               {t_meet * 1e3:7.1f} ms")
    print(f"  signature in-process      {t_sig * 1e3:7.1f} ms")
    print(
        f"  classify, a child each    {t_classify * 1e3:7.1f} ms; empty fork {t_fork * 1e3:.1f} ms"
    )
    print(f"  classify_many, one child  {t_many * 1e3:7.1f} ms (what a sweep task does)")
    print(f"  find_modes (full)         {t_full * 1e3:7.1f} ms")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--generic", type=int, default=20, help="grid side of the generic family")
    parser.add_argument("--degenerate", type=int, default=41, help="members of the twist family")
    parser.add_argument("--dask", action="store_true", help="also time a Dask LocalCluster")
    args = parser.parse_args()
    print(
        f"loopmodes {loopmodes.__version__}; {os.cpu_count()} cores; load average "
        f"{', '.join(f'{x:.1f}' for x in os.getloadavg())} (other processes share the cores)"
    )
    generic = generic_family(args.generic)
    report("generic RRRRS", generic, args.dask)
    report("twist crossing pi/2", degenerate_family(args.degenerate), args.dask)
    breakdown(generic)
    print(f"load average at the end {', '.join(f'{x:.1f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
