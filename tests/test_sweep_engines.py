"""Engines with real parts: a dask.distributed LocalCluster of two worker processes, the
local process pool, and workers killed in the middle of a sweep.

The reference is a one-process run (one worker process, no failure); every other run
must give the same table in every column but ``seconds`` (the wall time of each
classification), in the same row order.
"""

import multiprocessing
import os
import signal
import threading
import time

import pytest
from distributed import Client, LocalCluster

from loopmodes.errors import InputError
from loopmodes.model.mechfile import preset_text
from loopmodes.sweep.engines import DaskEngine, ProcessEngine
from loopmodes.sweep.family import parse_family
from loopmodes.sweep.runner import run_sweep
from loopmodes.sweep.store import comparable

MEMBERS = 16


def generic_family_text(count: int = MEMBERS) -> str:
    """rrrrs-generic-rational with the offset d_4 varied (rational: the exact route)."""
    text = preset_text("rrrrs-generic-rational")
    head, *rows = text.split("[[joints]]")
    rows[3] = rows[3].replace('d = "0"', 'd = "d4"')
    head = head.replace(
        'angle_unit = "rad"\n',
        f'angle_unit = "rad"\n[parameters]\nd4 = {{ from = 0, to = "3/2", count = {count} }}\n',
    )
    return "[[joints]]".join([head, *rows])


def generic_family(count: int = MEMBERS):
    return parse_family(generic_family_text(count), source="generic-d4.toml")


@pytest.fixture(scope="module")
def family():
    return generic_family()


@pytest.fixture(scope="module")
def reference(family, tmp_path_factory):
    """The one-process run."""
    outcome = run_sweep(family, tmp_path_factory.mktemp("one"), engine=ProcessEngine(1))
    assert outcome.complete and outcome.computed == MEMBERS
    assert set(outcome.table["status"].to_pylist()) == {"ok"}
    return comparable(outcome.table)


@pytest.fixture(scope="module")
def cluster():
    with LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as local:
        yield local


def first_part_written(folder, stop: threading.Event, timeout: float = 300.0) -> bool:
    """Wait until the sweep in ``folder`` has written a part (True) or ``stop`` is set."""
    end = time.monotonic() + timeout
    while time.monotonic() < end and not stop.is_set():
        parts = folder / "parts"
        if parts.is_dir() and any(parts.glob("part-*.parquet")):
            return True
        time.sleep(0.01)
    return False


def test_local_cluster_with_two_workers_gives_the_one_process_table(
    family, reference, cluster, tmp_path
):
    engine = DaskEngine.connect(cluster.scheduler_address)
    try:
        assert engine.workers == 2
        outcome = run_sweep(family, tmp_path, engine=engine, chunk=3)
    finally:
        engine.close()
    assert outcome.complete and outcome.computed == MEMBERS
    assert comparable(outcome.table).equals(reference)


def test_a_killed_dask_worker_loses_nothing(family, reference, cluster, tmp_path):
    client = Client(cluster.scheduler_address, set_as_default=False)
    before = client.run(os.getpid)
    engine = DaskEngine.connect(cluster.scheduler_address)
    stop, killed = threading.Event(), {}

    def kill_a_busy_worker():
        if not first_part_written(tmp_path, stop):
            return
        while not stop.is_set():
            busy = [w for w, keys in client.processing().items() if keys and w in before]
            if busy:
                killed["parts"] = len(list((tmp_path / "parts").glob("part-*.parquet")))
                os.kill(before[busy[0]], signal.SIGKILL)
                return
            time.sleep(0.01)

    killer = threading.Thread(target=kill_a_busy_worker, daemon=True)
    killer.start()
    try:
        outcome = run_sweep(family, tmp_path, engine=engine, chunk=2)
    finally:
        stop.set()
        killer.join(10)
        engine.close()
    assert killed, "no worker was killed while the sweep ran"
    assert killed["parts"] < MEMBERS // 2  # tasks of 2: the sweep was not finished
    assert outcome.complete
    assert comparable(outcome.table).equals(reference)
    after = client.run(os.getpid)  # the nanny replaced the killed process
    assert set(after.values()) != set(before.values())
    client.close()


def test_a_killed_pool_worker_loses_nothing(family, reference, tmp_path):
    others = {p.pid for p in multiprocessing.active_children()}
    stop, killed = threading.Event(), {}

    def kill_a_worker():
        if not first_part_written(tmp_path, stop):
            return
        workers = [p for p in multiprocessing.active_children() if p.pid not in others]
        if workers:
            killed["parts"] = len(list((tmp_path / "parts").glob("part-*.parquet")))
            os.kill(workers[0].pid, signal.SIGKILL)

    killer = threading.Thread(target=kill_a_worker, daemon=True)
    killer.start()
    try:
        outcome = run_sweep(family, tmp_path, engine=ProcessEngine(2), chunk=2)
    finally:
        stop.set()
        killer.join(10)
    assert killed, "no worker was killed while the sweep ran"
    assert killed["parts"] < MEMBERS // 2
    assert outcome.complete
    assert comparable(outcome.table).equals(reference)


def test_unreachable_scheduler_is_bad_input():
    with pytest.raises(InputError, match=r"--scheduler: cannot reach a Dask scheduler"):
        DaskEngine.connect("tcp://127.0.0.1:9", timeout=2)
    with pytest.raises(InputError, match="not a scheduler address"):
        DaskEngine.connect("tcp://no port here", timeout=2)


def test_a_worker_dying_between_two_submissions_loses_nothing(family):
    """The pool breaks while the engine is still handing out tasks (a worker is killed
    right before the third task is taken, and the pool has noticed by then): the task the
    broken pool refuses is sent again to a new pool, and every member gets its row."""
    from loopmodes.sweep.sizing import TaskSizer, chunks

    others = {p.pid for p in multiprocessing.active_children()}

    def chunks_with_a_kill():
        sizer = TaskSizer(2, MEMBERS, fixed=2)
        for k, chunk in enumerate(chunks(family, range(MEMBERS), sizer, 20.0)):
            if k == 2:
                workers = [p for p in multiprocessing.active_children() if p.pid not in others]
                os.kill(workers[0].pid, signal.SIGKILL)
                time.sleep(1.0)  # the pool's manager thread marks the pool broken
            yield chunk

    rows: list[dict] = []
    ProcessEngine(2).run(chunks_with_a_kill(), rows.extend)
    assert sorted(r["member"] for r in rows) == list(range(MEMBERS))
    assert {r["status"] for r in rows} == {"ok"}


def free_port() -> int:
    import socket

    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def dask_process(*args: str):
    """``dask scheduler ...`` or ``dask worker ...`` as a cluster is started: its own
    process (and process group, so that it is killed whole, as a lost machine is)."""
    import subprocess
    import sys

    env = dict(os.environ)
    source = str(__import__("pathlib").Path(__file__).resolve().parents[1] / "src")
    env["PYTHONPATH"] = os.pathsep.join([source, env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    return subprocess.Popen(
        [sys.executable, "-m", "dask", *args],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
        env=env,
    )


def test_a_cluster_of_separate_processes_losing_and_gaining_a_worker(tmp_path):
    """A scheduler and two workers started with the ``dask`` command, each a process of
    its own; while the sweep runs one worker is killed (SIGKILL, its whole process group)
    and another one joins: the table equals the one-process run's."""
    members = 40
    family = generic_family(members)
    reference = run_sweep(family, tmp_path / "one", engine=ProcessEngine(1))
    assert reference.complete
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    processes = [dask_process("scheduler", "--host", "127.0.0.1", "--port", str(port),
                              "--no-dashboard")]  # fmt: skip
    worker = ("worker", address, "--nthreads", "1", "--no-dashboard")
    events: dict = {}
    stop = threading.Event()
    out = tmp_path / "cluster"
    try:
        processes += [dask_process(*worker), dask_process(*worker)]
        client = Client(address, timeout=60, set_as_default=False)
        client.wait_for_workers(2, timeout=60)
        first = set(client.scheduler_info()["workers"])

        def lose_one_gain_one():
            if not first_part_written(out, stop):
                return
            events["parts"] = len(list((out / "parts").glob("part-*.parquet")))
            os.killpg(processes[1].pid, signal.SIGKILL)
            events["killed"] = True
            processes.append(dask_process(*worker))
            end = time.monotonic() + 60
            while time.monotonic() < end and not stop.is_set():
                added = set(client.scheduler_info()["workers"]) - first
                if added:
                    events["joined"] = True
                if any(client.processing().get(w) for w in added):
                    events["worked"] = True  # the new worker runs a task of the sweep
                    return
                time.sleep(0.02)

        changer = threading.Thread(target=lose_one_gain_one, daemon=True)
        changer.start()
        engine = DaskEngine.connect(address)
        try:
            outcome = run_sweep(family, out, engine=engine, chunk=1)
        finally:
            stop.set()
            changer.join(10)
            engine.close()
            client.close()
    finally:
        for process in processes:
            try:
                os.killpg(process.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            process.wait(10)
    assert events.get("killed"), "no worker was killed while the sweep ran"
    assert events["parts"] < members // 2
    assert events.get("worked"), "the worker that joined ran no task"
    assert outcome.complete
    assert comparable(outcome.table).equals(comparable(reference.table))
