"""Where sweep tasks run: worker processes on this machine, or an existing Dask cluster.

Both engines take an iterator of `Chunk` tasks and hand each task's result rows to a
callback as soon as the task finishes; both keep a few tasks per worker in flight, so
an interruption loses only the work in progress. loopmodes never grows a scheduler of
its own.

- `ProcessEngine` (the default): a pool of worker processes forked from this one (they
  start in milliseconds with loopmodes already imported, and die with it). When a worker
  dies, the pool breaks; the tasks that were running are retried one at a time, so that
  a task that kills its worker is known; it gets `ATTEMPTS` tries, is then split into one
  task per member, and a member whose worker still dies is recorded as an error.
- `DaskEngine` (``--scheduler ADDRESS``): the same tasks on an existing
  ``dask.distributed`` cluster, whose scheduler retries a task whose worker died (up to
  its ``allowed-failures``, default 3; then ``KilledWorker``: split as above).
"""

from __future__ import annotations

import gc
import multiprocessing
import os
import signal
import socket
import sys
import threading
import uuid
from collections import deque
from collections.abc import Callable, Iterator
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool

from loopmodes.errors import AnalysisError, InputError
from loopmodes.lifetime import die_with_parent
from loopmodes.sweep.classify import Classification
from loopmodes.sweep.tasks import Chunk, classify_chunk, worker_ready

IN_FLIGHT = 2
"""Tasks in flight per worker."""
ATTEMPTS = 3
"""Tries of a task that kills its worker, before it is split (or recorded as an error)."""
CONNECT_TIMEOUT = 10.0
"""Seconds to reach a scheduler."""
READY_TIMEOUT = 120.0
"""Seconds for a worker of a cluster to answer that it can run loopmodes tasks."""

Rows = Callable[[list[dict]], None]


class ProcessEngine:
    """Worker processes on this machine.

    Parameters
    ----------
    workers : int, optional
        Number of processes (default: the number of cores).
    """

    def __init__(self, workers: int | None = None):
        self.workers = int(workers or os.cpu_count() or 1)
        plural = "es" if self.workers != 1 else ""
        self.description = f"{self.workers} worker process{plural} on this machine"

    def run(self, chunks: Iterator[Chunk], on_rows: Rows) -> None:
        """Run every chunk; call ``on_rows`` with each task's rows as it finishes."""
        tasks = _PoolTasks(self, chunks, on_rows)
        finished_cleanly = False
        try:
            while True:
                broken = tasks.dispatch()
                if not tasks.running and not broken:
                    finished_cleanly = True
                    return
                if not broken:
                    broken = tasks.collect()
                if broken:  # every task still running fails too: collect, then a new pool
                    tasks.replace_pool()
        finally:
            tasks.shut_down(finished_cleanly)

    def _pool(self) -> ProcessPoolExecutor:
        context = multiprocessing.get_context("fork")
        return ProcessPoolExecutor(
            self.workers, mp_context=context, initializer=_start_worker, initargs=(os.getpid(),)
        )

    def close(self) -> None:
        """Nothing to release (each `run` stops its processes)."""


class _PoolTasks:
    """The tasks of one `ProcessEngine.run` and the pool they run in.

    Attributes
    ----------
    running : dict
        Future -> (chunk, failures, alone) of the tasks sent to the pool.
    unsent : deque of (chunk, failures, alone)
        Tasks a broken pool did not take; sent first to the next pool.
    suspects : deque of (chunk, failures)
        Tasks that were running when a worker died, to run alone (failures: deaths of
        their worker while they ran alone).
    """

    def __init__(self, engine: ProcessEngine, chunks: Iterator[Chunk], on_rows: Rows):
        self.engine, self.chunks, self.on_rows = engine, chunks, on_rows
        self.suspects: deque[tuple[Chunk, int]] = deque()
        self.running: dict = {}
        self.unsent: deque = deque()
        self.before = {p.pid for p in multiprocessing.active_children()}
        self.pool = engine._pool()

    def send(self, item) -> bool:
        """Submit one task; False if the pool is broken (the task is kept as unsent)."""
        # a worker may die between two submissions: the pool then refuses the task
        try:
            self.running[_submit(self.pool, item[0])] = item
        except BrokenProcessPool:
            self.unsent.appendleft(item)
            return False
        return True

    def dispatch(self) -> bool:
        """Send what may run now: the unsent tasks; else, once the pool is idle, one
        suspect alone; else, with no suspect waiting, new chunks up to `IN_FLIGHT` per
        worker. Whether the pool broke."""
        if self.unsent:
            broken = False
            while self.unsent and not broken:
                broken = not self.send(self.unsent.popleft())
            return broken
        if not self.running and self.suspects:
            chunk, failures = self.suspects.popleft()
            return not self.send((chunk, failures, True))
        if not self.suspects:
            return self.fill()
        return False

    def fill(self) -> bool:
        """Send new chunks until `IN_FLIGHT` per worker run; whether the pool broke."""
        while len(self.running) < IN_FLIGHT * self.engine.workers:
            chunk = next(self.chunks, None)
            if chunk is None:
                return False
            if not self.send((chunk, 0, False)):
                return True
        return False

    def collect(self) -> bool:
        """Wait for the next task(s) to finish and hand on their rows; whether a worker
        died (its tasks are retried, see `retry`)."""
        broken = False
        finished, _ = wait(self.running, return_when=FIRST_COMPLETED)
        for future in finished:
            chunk, failures, alone = self.running.pop(future)
            try:
                rows = future.result()
            except BrokenProcessPool:
                broken = True
                self.retry(chunk, failures, alone)
                continue
            self.on_rows(rows)
        return broken

    def replace_pool(self) -> None:
        """After a worker died: collect every task still running (those that fail are
        retried), then start a new pool."""
        for future in wait(self.running).done:
            chunk, failures, alone = self.running.pop(future)
            try:
                self.on_rows(future.result())
            except BrokenProcessPool:
                self.retry(chunk, failures, alone)
        self.pool.shutdown(wait=True)
        self.pool = self.engine._pool()

    def retry(self, chunk: Chunk, failures: int, alone: bool) -> None:
        """Queue a task whose worker died: alone, up to `ATTEMPTS` times, then split
        into its members; a single member is then recorded as an error row."""
        if not alone:
            self.suspects.append((chunk, 0))  # not known to be the culprit: retry it alone
        elif failures + 1 < ATTEMPTS:
            self.suspects.appendleft((chunk, failures + 1))
        elif len(chunk.members) > 1:
            self.suspects.extendleft(reversed([(single, 0) for single in chunk.split()]))
        else:
            self.on_rows([lost_worker_row(chunk)])

    def shut_down(self, finished_cleanly: bool) -> None:
        """Stop the pool: wait for it after a clean end, else (interrupted) end the
        workers still running a task."""
        if finished_cleanly:
            self.pool.shutdown(wait=True)
            return
        self.pool.shutdown(wait=False, cancel_futures=True)
        for process in multiprocessing.active_children():
            if process.pid not in self.before:
                process.terminate()


class DaskEngine:
    """An existing ``dask.distributed`` cluster. Use `DaskEngine.connect`; `close` at the end.

    Attributes
    ----------
    client : distributed.Client
    description : str
    """

    def __init__(self, client, description: str):
        self.client = client
        self.description = description

    @classmethod
    def connect(cls, address: str, *, timeout: float = CONNECT_TIMEOUT) -> DaskEngine:
        """Connect to a scheduler and check that its workers can run loopmodes tasks.

        Raises
        ------
        InputError
            (source ``--scheduler``) If the scheduler cannot be reached within
            ``timeout`` seconds, what answers there is not a Dask scheduler (asked for its
            identity within ``timeout``: ``distributed.Client`` itself waits without limit
            for the handshake of a service that accepts the connection and stays silent,
            such as a web server), no worker answers, or the workers cannot import
            loopmodes.
        """
        from distributed import Client

        problem = _unreachable(address, timeout) or _not_a_scheduler(address, timeout)
        if problem is None:
            try:
                client = Client(address, timeout=timeout, set_as_default=False)
            except Exception as exc:  # OSError, TimeoutError, ValueError (bad address), ...
                problem = f"{type(exc).__name__}: {exc}"
            if problem is not None:
                _discard_failed_clients()
        if problem is not None:
            raise InputError(
                f"cannot reach a Dask scheduler at {address!r} within {timeout:g} s ({problem})",
                source="--scheduler",
            )
        engine = cls(client, f"the Dask cluster at {address}")
        try:
            engine.check_workers()
        except BaseException:
            engine.close()
            raise
        return engine

    def check_workers(self, timeout: float = READY_TIMEOUT) -> None:
        """Run a trivial loopmodes task; InputError if no worker can."""
        future = self.client.submit(worker_ready, pure=False)
        try:
            future.result(timeout=timeout)
        except TimeoutError:
            raise InputError(
                f"no worker of {self.description} answered within {timeout:g} s",
                source="--scheduler",
            ) from None
        except Exception as exc:
            raise InputError(
                f"the workers of {self.description} cannot run loopmodes tasks "
                f"({type(exc).__name__}: {exc}); install loopmodes[sweep] on every worker",
                source="--scheduler",
            ) from None
        finally:
            future.release()

    @property
    def workers(self) -> int:
        """Worker threads of the cluster now (at least 1)."""
        info = self.client.scheduler_info()
        return max(1, sum(w.get("nthreads", 1) for w in info.get("workers", {}).values()))

    def run(self, chunks: Iterator[Chunk], on_rows: Rows) -> None:
        """Run every chunk; call ``on_rows`` with each task's rows as it finishes."""
        from distributed import as_completed

        owners: dict = {}
        running = as_completed([], loop=self.client.loop)

        def submit(chunk: Chunk) -> None:
            key = f"loopmodes-sweep-{chunk.indices[0]}-{uuid.uuid4().hex[:12]}"
            future = self.client.submit(classify_chunk, chunk, key=key, pure=False)
            owners[future] = chunk
            running.add(future)

        def refill() -> None:
            limit = IN_FLIGHT * self.workers
            while len(owners) < limit:
                chunk = next(chunks, None)
                if chunk is None:
                    return
                submit(chunk)

        try:
            refill()
            for future in running:
                chunk = owners.pop(future)
                rows = self._rows(future, chunk)
                if rows is None:
                    for single in chunk.split():  # find the member that kills its worker
                        submit(single)
                    future.release()
                    continue
                future.release()
                on_rows(rows)
                refill()
        finally:
            if owners:
                try:
                    self.client.cancel(list(owners))
                except Exception:
                    pass

    def _rows(self, future, chunk: Chunk) -> list[dict] | None:
        """The rows of a finished task; None if its worker died and the chunk has several
        members (to be split), the error row of a single member.

        Raises
        ------
        AnalysisError
            If the task failed otherwise.
        """
        from distributed.scheduler import KilledWorker

        if future.status == "finished":
            return future.result()
        error = future.exception()
        if not isinstance(error, KilledWorker):
            raise AnalysisError(
                f"a sweep task failed on {self.description}: {type(error).__name__}: {error}"
            )
        if len(chunk.members) > 1:
            return None
        return [lost_worker_row(chunk)]

    def close(self) -> None:
        """Close the client (the cluster goes on)."""
        self.client.close()


def lost_worker_row(chunk: Chunk) -> dict:
    """The result row of a one-member chunk whose worker died at every attempt."""
    result = Classification(
        "error", "", message="the worker process died on this architecture at every attempt"
    )
    return {"member": chunk.indices[0], "timeout": chunk.timeout, **result.row()}


def _unreachable(address: str, timeout: float) -> str | None:
    """Why nothing listens at a TCP scheduler address (None: something does, or not TCP)."""
    from distributed.comm import parse_address, parse_host_port

    try:
        scheme, location = parse_address(address)
        if scheme not in ("tcp", "tls"):
            return None
        host, port = parse_host_port(location)
    except (ValueError, TypeError) as exc:
        return f"not a scheduler address: {exc}"
    try:
        with socket.create_connection((host, port), timeout=timeout):
            return None
    except OSError as exc:
        return f"{type(exc).__name__}: {exc}"


def _not_a_scheduler(address: str, timeout: float) -> str | None:
    """Why what listens at ``address`` is not a Dask scheduler (None: it is one), asked
    within ``timeout`` seconds in an event loop of its own."""
    import asyncio

    async def identity():
        from distributed.comm import connect

        comm = await connect(address, timeout=timeout)
        try:
            await comm.write({"op": "identity", "reply": True})
            return await comm.read()
        finally:
            comm.abort()

    async def limited():
        try:
            reply = await asyncio.wait_for(identity(), timeout)
        except TimeoutError:
            return "something accepted the connection but gave no Dask handshake"
        except Exception as exc:  # closed by the other side, not Dask's protocol, ...
            return f"not a Dask scheduler: {type(exc).__name__}: {exc}"
        kind = reply.get("type") if isinstance(reply, dict) else None
        if kind != "Scheduler":
            return f"a Dask {kind}, not a scheduler" if kind else "not a Dask scheduler"
        return None

    try:
        asyncio.get_running_loop()
    except RuntimeError:
        return asyncio.run(limited())
    answer: list = []  # an event loop runs in this thread (a notebook): ask from another
    thread = threading.Thread(target=lambda: answer.append(asyncio.run(limited())))
    thread.start()
    thread.join()
    return answer[0] if answer else "not a Dask scheduler"


def _discard_failed_clients() -> None:
    """Collect a client whose connection failed, without its close-time noise on stderr."""
    hook = sys.unraisablehook
    sys.unraisablehook = lambda unraisable: None
    try:
        gc.collect()
    finally:
        sys.unraisablehook = hook


def _submit(pool: ProcessPoolExecutor, chunk: Chunk):
    """Submit a task with SIGINT held back: the pool may fork a worker meanwhile, and a
    Ctrl-C during a fork would be lost in the fork handlers (it is delivered after)."""
    if threading.current_thread() is not threading.main_thread():
        return pool.submit(classify_chunk, chunk)
    signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        return pool.submit(classify_chunk, chunk)
    finally:
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})


def _start_worker(parent: int) -> None:
    """A pool worker dies with the sweep's process, however that ends (a SIGKILL too: a
    worker left behind would idle for ever, holding the results folder's lock), and
    leaves Ctrl-C to the sweep's process, which stops it."""
    die_with_parent(parent)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
