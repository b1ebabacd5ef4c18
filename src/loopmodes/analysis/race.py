"""Singular's exact decomposition raced against the probabilistic routes.

`loopmodes.analysis.engine_names.auto_order` is the order of ``engine="auto"``: the
elimination route where it proves the answer (it declines in a fraction of a second
otherwise), msolve's rigidity check, the families' engines where they apply, then
`race_exact` (in `RACE_SHARE` of the time left): Singular with `SINGULAR_SHARE` of it,
and, once it has used `WITNESS_AFTER` seconds of processor time without finishing, the
witness slice beside it, and the modular outline (lifted to Q) if the witness slice
cannot answer. Once one of these has answered (a single top-dimensional component, or
every modular component lifted and checked over Q), Singular is stopped when it has used
`EXACT_WAIT` seconds of processor time; the result then says that it is not certified
and why. Both waits count Singular's own processor time
(`loopmodes.limits.ProcessClock`), not the wall clock, so whether Singular's exact
answer is waited for does not depend on how busy the machine is. ``engine="singular"``
gives Singular the whole budget.
"""

from __future__ import annotations

import threading
import time
from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor, wait
from dataclasses import dataclass, field

from loopmodes.algebra.polynomials import LoopIdeal
from loopmodes.analysis.engines import (
    NUMERICAL_FAILURES,
    Components,
    Engine,
    EngineDeclined,
    numerical_failure,
)
from loopmodes.limits import Deadline, ProcessClock, TimeLimitExceeded
from loopmodes.model.mechanism import Mechanism

RACE_SHARE = 0.5
"""Share of the time left that the whole race may take, so that the numerical route, if it
must answer, still has time to group its configurations by component."""
SINGULAR_SHARE = 0.8
"""Share of the race's time that Singular gets."""
WITNESS_AFTER = 2.0
"""Processor seconds Singular runs alone before the witness slice starts beside it."""
EXACT_WAIT = 4.0
"""Processor seconds of Singular after which it is stopped once a probabilistic route has
answered (so that hard loops answer in seconds, not after the whole Singular share)."""
BACKUP_SHARES = {"witness": 0.4, "modular": 0.9}
"""Share of the race's time left of the routes raced beside Singular."""


@dataclass(frozen=True)
class RaceOutcome:
    """What `race_exact` found.

    Attributes
    ----------
    found : Components or None
        The best answer: Singular's, else the modular outline with every component lifted,
        else the witness slice's, else a partial modular outline; None if none answered.
    tried : tuple of str
        Engines that ran (the caller does not run them again).
    notes : tuple of str
    timings : dict of str to float
        Seconds per engine.
    """

    found: Components | None
    tried: tuple[str, ...]
    notes: tuple[str, ...]
    timings: dict = field(default_factory=dict)


def _complete(found: Components | None) -> bool:
    """A probabilistic answer that covers every component with exact equations."""
    if found is None:
        return False
    return found.engine == "witness" or all(c.exact for c in found.components)


def race_exact(
    registry: dict[str, Engine],
    order,
    mechanism: Mechanism,
    ideal: LoopIdeal,
    deadline: Deadline,
    *,
    say=None,
) -> RaceOutcome:
    """Singular's exact decomposition raced against the witness slice and the modular
    outline (see the module docstring).

    Parameters
    ----------
    registry : dict of str to Engine
        Must hold ``"singular"``; ``"witness"`` and ``"modular"`` are raced if present,
        in ``order`` and supported.
    order : sequence of str
        The engine order (`auto_order`).
    deadline : Deadline
        The whole analysis's budget; each engine gets its share of it.
    say : callable, optional
        Progress messages.

    Returns
    -------
    RaceOutcome
    """
    say = say or (lambda message: None)
    backups = [n for n in ("witness", "modular") if n in order and n in registry
               and registry[n].supports(mechanism, ideal) is None]  # fmt: skip
    race = _ExactRace(registry, backups, mechanism, ideal, deadline, say)
    race.run()
    return RaceOutcome(race.best(), tuple(race.started), tuple(race.notes), race.timings)


class _ExactRace:
    """One run of `race_exact`: Singular and the backups (``backups``: the witness slice,
    then the modular outline, those supported) on two threads, what they answered, their
    notes and their times.

    Attributes
    ----------
    started : dict of str to float
        Engine name -> its start (`time.monotonic`), in the order started.
    results : dict of str to Components
        The engines that answered.
    notes : list of str
    timings : dict of str to float
        Seconds per engine that finished.
    """

    def __init__(self, registry: dict[str, Engine], backups: list[str], mechanism: Mechanism,
                 ideal: LoopIdeal, deadline: Deadline, say) -> None:  # fmt: skip
        self.registry, self.backups = registry, backups
        self.mechanism, self.ideal, self.say = mechanism, ideal, say
        self.stop_singular, self.stop_all = threading.Event(), threading.Event()
        self.pool = ThreadPoolExecutor(max_workers=2, thread_name_prefix="engine")
        self.running: dict = {}  # future -> engine name
        self.started: dict[str, float] = {}
        self.results: dict[str, Components] = {}
        self.notes: list[str] = []
        self.timings: dict[str, float] = {}
        self.clocks: list[ProcessClock] = []  # Singular's processes, filled by its engine
        self.race = deadline.share(RACE_SHARE)

    def run(self) -> None:
        """Start Singular, then follow the race until Singular answers or nothing runs;
        every engine still running is stopped at the end."""
        self.launch("singular")
        try:
            while self.running and "singular" not in self.results:
                self._step()
        finally:
            self.stop_singular.set()
            self.stop_all.set()
            self.pool.shutdown(wait=False)

    def launch(self, name: str) -> None:
        """Start an engine (Singular or a backup) in its share of the race, once."""
        if name in self.started or (name != "singular" and name not in self.backups):
            return
        self.say(f"components ({name})")
        if name == "singular":
            share = self.race.share(SINGULAR_SHARE)
            options = {"cancel": self.stop_singular, "clocks": self.clocks}
        else:
            share = self.race.share(BACKUP_SHARES[name])
            options = {"cancel": self.stop_all} if name == "modular" else {}
        self.started[name] = time.monotonic()
        engine = self.registry[name]
        self.running[self.pool.submit(engine.run, self.mechanism, self.ideal, share,
                                      **options)] = name  # fmt: skip

    def finish(self, future) -> None:
        """Record a finished engine's answer, or the note why it gave none (not for one
        declining because it was stopped); the modular outline starts when the witness
        slice gave no answer."""
        name = self.running.pop(future)
        self.timings[name] = time.monotonic() - self.started[name]
        try:
            self.results[name] = future.result()
        except EngineDeclined as exc:
            stopped = self.stop_all.is_set() or (name == "singular" and self.stop_singular.is_set())
            if not stopped:
                self.notes.append(str(exc))
        except TimeLimitExceeded as exc:
            self.notes.append(f"engine {name}: {exc}; falling back")
        except NUMERICAL_FAILURES as exc:
            self.notes.append(numerical_failure(f"engine {name}", exc))
        if name == "witness" and name not in self.results:
            self.launch("modular")

    def singular_seconds(self) -> float:
        """Processor seconds Singular has used (its busiest process)."""
        return max((c.seconds() for c in self.clocks), default=0.0)

    def _step(self) -> None:
        """Start the first backup once Singular has used `WITNESS_AFTER` processor seconds
        (or stopped), stop Singular once a probabilistic answer is in and Singular has used
        `EXACT_WAIT`, and wait for an engine to finish or for the next of these times."""
        elapsed = self.singular_seconds()
        singular_running = "singular" in self.running.values()
        if self.backups and (elapsed >= WITNESS_AFTER or not singular_running):
            self.launch(self.backups[0])
        if self._waiting_for_singular(singular_running) and elapsed >= EXACT_WAIT:
            self._stop_singular(elapsed)
        waits = []
        if self.backups and self.backups[0] not in self.started:
            waits.append(WITNESS_AFTER - elapsed)
        if self._waiting_for_singular(singular_running):
            waits.append(EXACT_WAIT - elapsed)
        timeout = max(0.05, min(waits)) if waits else None
        done, _ = wait(list(self.running), timeout=timeout, return_when=FIRST_COMPLETED)
        for future in done:
            self.finish(future)

    def _waiting_for_singular(self, singular_running: bool) -> bool:
        """Whether Singular still runs, not stopped, while a probabilistic route (the
        witness slice, or the modular outline with every component lifted) has answered."""
        probable = _complete(self.results.get("modular")) or "witness" in self.results
        return singular_running and probable and not self.stop_singular.is_set()

    def _stop_singular(self, elapsed: float) -> None:
        """Stop Singular after ``elapsed`` processor seconds, with the note why."""
        self.stop_singular.set()
        route = "witness slice" if "witness" in self.results else "modular outline"
        self.notes.append(
            f"Singular over {self.ideal.ring.field_text()} stopped after {elapsed:.1f} "
            f"s of processor time: the {route} had answered (not certified); "
            "engine singular gives Singular the whole time limit"
        )

    def best(self) -> Components | None:
        """Singular's answer, else the modular outline with every component lifted, else
        the witness slice's, else a partial modular outline; None if none answered."""
        found = self.results.get("singular")
        if found is None:
            modular = self.results.get("modular")
            found = modular if _complete(modular) else self.results.get("witness") or modular
        return found
