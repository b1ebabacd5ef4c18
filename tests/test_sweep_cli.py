"""``loopmodes sweep`` as a user meets it: files written, Ctrl-C and resume, bad input."""

import json
import os
import shutil
import signal
import subprocess
import sys
import time

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.compute
import pyarrow.parquet as pq
import pytest
from PIL import Image
from test_sweep_engines import generic_family_text
from test_sweep_family import perpendicular_family

from loopmodes.cli import main
from loopmodes.model.mechfile import preset_text
from loopmodes.sweep.signature_map import KINEMATOTROPIC_COLORS
from loopmodes.sweep.store import comparable

TWIST = perpendicular_family(
    'r = 1\nalpha3 = { from = "pi/2 - 1/20", to = "pi/2 + 1/20", count = 3 }'
)
MEMBERS = 10
SCALED = 'name = "scaled"\nbase = "rrrrs-perpendicular"\n[parameters]\nr = { values = [1] }\n'


def run(capsys, *args):
    code = main(["sweep", *map(str, args)])
    out, err = capsys.readouterr()
    return code, out, err


def write(folder, name, text):
    path = folder / name
    path.write_text(text)
    return path


def red_pixels(path) -> int:
    rgb = np.asarray(Image.open(path).convert("RGB")).reshape(-1, 3)
    red = tuple(int(KINEMATOTROPIC_COLORS[0][k : k + 2], 16) for k in (1, 3, 5))
    return int(np.all(rgb == red, axis=1).sum())


def test_sweep_writes_table_summary_and_map(tmp_path, capsys):
    family = write(tmp_path, "twist.toml", TWIST)
    code, out, err = run(capsys, family, "--out", tmp_path / "out", "--workers", 2)
    assert code == 0, err
    assert "3 architectures, 1 kinematotropic" in out
    assert "modes 2,1,1,1,1; transitions 5" in out
    assert "sweep [" in err and "3/3" in err  # the progress bar
    folder = tmp_path / "out"
    table = pd.read_parquet(folder / "results.parquet")
    assert list(table["member"]) == [0, 1, 2]
    assert table["alpha3"].tolist() == pytest.approx(np.pi / 2 + np.array([-0.05, 0, 0.05]))
    assert table["kinematotropic"].tolist() == [False, True, False]
    # pi/2 -+ 1/20 have no algebraic cosine: answered on the nearest rational twist, as
    # analyze labels it
    assert set(table["status"]) == {"ok"}
    assert table["route"].tolist() == ["rational approximation", "exact", "rational approximation"]
    assert (table["residual"] <= table["tolerance"] * table["length_scale"]).all()
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["kinematotropic"] == 1 and summary["total"] == 3
    assert (folder / "map.svg").read_text().lstrip().startswith("<?xml")
    # the kinematotropic member stands out in the strongest colour; a family without
    # one has none of it
    assert red_pixels(folder / "map.png") > 1000


def test_plain_family_map_has_no_kinematotropic_colour(tmp_path, capsys):
    family = write(tmp_path, "twist.toml", TWIST.replace("count = 3", "count = 2"))
    code, _, err = run(capsys, family, "--out", tmp_path / "out", "--workers", 1)
    assert code == 0, err
    assert red_pixels(tmp_path / "out" / "map.png") == 0


def sweep_process(family, out, *extra):
    return subprocess.Popen(
        [sys.executable, "-m", "loopmodes", "sweep", str(family), "--out", str(out), *extra],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,  # its own process group, as a terminal's Ctrl-C sees it
        env=os.environ.copy(),
    )


def group_ends(group: int, wait: float = 60.0) -> bool:
    """True once no process of the group is left (a classification still running in a
    forked child ends with its current architecture: it checks that its parent lives)."""
    end = time.monotonic() + wait
    while time.monotonic() < end:
        try:
            os.killpg(group, 0)
        except ProcessLookupError:
            return True
        time.sleep(0.05)
    return False


def test_interrupt_and_resume_equals_an_uninterrupted_run(tmp_path, capsys):
    family = write(tmp_path, "generic.toml", generic_family_text(MEMBERS))
    out = tmp_path / "out"
    args = ("--workers", "2", "--chunk", "1")
    process = sweep_process(family, out, *args)
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and process.poll() is None:
        if (out / "parts").is_dir() and any((out / "parts").glob("part-*.parquet")):
            break
        time.sleep(0.01)
    assert process.poll() is None, "the sweep ended before it could be interrupted"
    os.killpg(process.pid, signal.SIGINT)  # Ctrl-C
    _, err = process.communicate(timeout=120)
    assert process.returncode == 130, err
    assert "run the same command again to finish" in err
    assert "Traceback" not in err
    done = pq.read_table(out / "parts")
    assert 0 < len(done) < MEMBERS
    assert not (out / "results.parquet").exists()
    assert group_ends(process.pid), "processes of the interrupted sweep were left running"

    code, _, err = run(capsys, family, "--out", out, *args)  # the same command again
    assert code == 0, err
    assert f"({len(done)} already in {out})" in err
    code, _, err = run(capsys, family, "--out", tmp_path / "whole")  # never interrupted
    assert code == 0, err
    table = pq.read_table(out / "results.parquet")
    whole = pq.read_table(tmp_path / "whole" / "results.parquet")
    assert comparable(table).equals(comparable(whole))
    assert not (out / "parts").exists()


def one_line_error(code, err, *phrases):
    assert code == 2
    assert err.startswith("loopmodes: error: ") and err.count("\n") == 1, err
    for phrase in phrases:
        assert phrase in err


@pytest.mark.parametrize(
    ("parameters", "phrases"),
    [
        ("r = 1\nalpha3 = { values = [] }", ["parameters.alpha3.values", "no members"]),
        ("r = 1\nalpha3 = { from = 0, to = 1, count = -2 }", ["alpha3.count", "-2"]),
        ("r = 1\nalpha3 = { from = 0, to = 1, count = 0 }", ["no members"]),
    ],
)
def test_bad_family_is_one_line_and_writes_nothing(tmp_path, capsys, parameters, phrases):
    family = write(tmp_path, "bad.toml", perpendicular_family(parameters))
    code, out, err = run(capsys, family, "--out", tmp_path / "out")
    one_line_error(code, err, str(family), *phrases)
    assert not (tmp_path / "out").exists() and out == ""


def test_unknown_parameter_of_a_base(tmp_path, capsys):
    family = write(tmp_path, "bad.toml", SCALED.replace("r = ", "radius = "))
    code, _, err = run(capsys, family, "--out", tmp_path / "out")
    one_line_error(code, err, "parameters.radius", "unknown parameter 'radius'")


def test_out_of_another_family_is_refused_untouched(tmp_path, capsys):
    first = write(tmp_path, "first.toml", SCALED)
    out = tmp_path / "out"
    assert run(capsys, first, "--out", out, "--workers", 1)[0] == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    second = write(tmp_path, "second.toml", SCALED.replace("[1]", "[2]"))
    code, _, err = run(capsys, second, "--out", out)
    one_line_error(code, err, "holds the results of another family", "first.toml")
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    code, out_text, err = run(capsys, first, "--out", out)  # the same family: nothing to do
    assert code == 0 and "scaled: 1 architectures" in out_text


def test_folder_with_other_files_is_refused(tmp_path, capsys):
    family = write(tmp_path, "f.toml", SCALED)
    (tmp_path / "busy").mkdir()
    (tmp_path / "busy" / "notes.txt").write_text("mine")
    code, _, err = run(capsys, family, "--out", tmp_path / "busy")
    one_line_error(code, err, "holds no sweep")
    assert [p.name for p in (tmp_path / "busy").iterdir()] == ["notes.txt"]


def test_unreachable_scheduler_and_bad_options(tmp_path, capsys):
    family = write(tmp_path, "f.toml", SCALED)
    code, _, err = run(capsys, family, "--out", tmp_path / "o", "--scheduler", "tcp://127.0.0.1:9")
    one_line_error(code, err, "--scheduler: cannot reach a Dask scheduler at 'tcp://127.0.0.1:9'")
    assert not (tmp_path / "o").exists()
    code, _, err = run(capsys, family, "--out", tmp_path / "o", "--map-axes", "r,alpha")
    one_line_error(code, err, "--map-axes", "'alpha' is not a varied parameter")
    code, _, err = run(
        capsys, family, "--out", tmp_path / "o", "--workers", 2, "--scheduler", "tcp://x:1"
    )
    one_line_error(code, err, "--workers")


def test_a_folder_another_sweep_is_writing_into_is_refused(tmp_path, capsys):
    """While one sweep holds the results folder (its lock, as a running sweep holds it),
    a second one into the same folder stops with a clear message and changes nothing."""
    import fcntl

    family = write(tmp_path, "scaled.toml", SCALED)
    out = tmp_path / "out"
    assert run(capsys, family, "--out", out, "--workers", 1)[0] == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    with open(out / ".lock", "a") as held:
        fcntl.flock(held, fcntl.LOCK_EX | fcntl.LOCK_NB)
        code, _, err = run(capsys, family, "--out", out)
        one_line_error(code, err, "out", "another sweep", "is writing into this folder")
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert run(capsys, family, "--out", out)[0] == 0  # released: fine again


def permission_bits_ignored() -> bool:
    """True if this process writes into a folder without write permission (root with its
    capabilities: ``os.geteuid() == 0`` and not dropped)."""
    import tempfile

    if os.geteuid() != 0:
        return False
    with tempfile.TemporaryDirectory() as scratch:
        locked = os.path.join(scratch, "locked")
        os.mkdir(locked, 0o555)
        try:
            open(os.path.join(locked, "probe"), "w").close()
        except PermissionError:
            return False
        finally:
            os.chmod(locked, 0o755)
    return True


ROOT = permission_bits_ignored()
ROOT_REASON = "permission bits do not stop root, and setpriv is not there to drop that"


def run_bound_by_permissions(capsys, *args):
    """`run`, where permission bits apply: in this process, or (for root) in a child
    whose capabilities to override them are dropped (``setpriv``)."""
    if not ROOT:
        return run(capsys, *args)
    if shutil.which("setpriv") is None:
        pytest.skip(ROOT_REASON)
    command = ["setpriv", "--bounding-set", "-dac_override,-dac_read_search", "--",
               sys.executable, "-m", "loopmodes", "sweep", *map(str, args)]  # fmt: skip
    done = subprocess.run(command, capture_output=True, text=True, timeout=300, check=False)
    return done.returncode, done.stdout, done.stderr


@pytest.mark.parametrize("where", ["proc", "read-only parent"])
def test_an_out_folder_that_cannot_be_created_is_one_line_before_any_work(tmp_path, capsys, where):
    """``/proc`` takes no new folder, even for root; a parent without write permission
    stops every other user."""
    if where == "proc":
        out = "/proc/loopmodes-sweep-out/results"
    else:
        parent = tmp_path / "locked"
        parent.mkdir(mode=0o555)
        out = parent / "out"
    family = write(tmp_path, "f.toml", SCALED)
    code, stdout, err = run_bound_by_permissions(capsys, family, "--out", out)
    one_line_error(code, err, str(out), "cannot create the results folder")
    assert stdout == "" and "sweep [" not in err  # refused before any work
    assert not os.path.exists(out)


def test_read_only_results_folder_is_one_line_and_unchanged(tmp_path, capsys):
    family = write(tmp_path, "f.toml", SCALED)
    out = tmp_path / "out"
    assert run(capsys, family, "--out", out, "--workers", 1)[0] == 0
    before = {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()}
    out.chmod(0o555)
    try:
        code, _, err = run_bound_by_permissions(capsys, family, "--out", out)
        one_line_error(code, err, str(out), "cannot write into the results folder")
        assert {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()} == before
    finally:
        out.chmod(0o755)


class SilentWebServer:
    """A real HTTP server on a free loopback port, in a thread; `connected` is set once a
    client has opened a connection (a Dask client then waits for a handshake that never
    comes)."""

    def __init__(self):
        import http.server
        import threading

        connected = self.connected = threading.Event()

        class Server(http.server.ThreadingHTTPServer):
            daemon_threads = True

            def verify_request(self, request, client_address):
                connected.set()
                return True

        class Quiet(http.server.SimpleHTTPRequestHandler):
            def log_message(self, *args):
                pass

        self.server = Server(("127.0.0.1", 0), Quiet)
        self.address = f"tcp://127.0.0.1:{self.server.server_address[1]}"
        self.thread = threading.Thread(target=self.server.serve_forever, daemon=True)

    def __enter__(self):
        self.thread.start()
        return self

    def __exit__(self, *exc):
        self.server.shutdown()
        self.server.server_close()


def closed_port() -> int:
    import socket

    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def test_a_scheduler_address_that_is_not_a_dask_scheduler_is_one_line(tmp_path, capsys):
    family = write(tmp_path, "f.toml", SCALED)
    out = tmp_path / "o"
    with SilentWebServer() as web:
        start = time.monotonic()
        code, _, err = run(capsys, family, "--out", out, "--scheduler", web.address)
        assert time.monotonic() - start < 60
    one_line_error(code, err, f"--scheduler: cannot reach a Dask scheduler at '{web.address}'")
    address = f"tcp://127.0.0.1:{closed_port()}"
    code, _, err = run(capsys, family, "--out", out, "--scheduler", address)
    one_line_error(code, err, f"cannot reach a Dask scheduler at '{address}'", "refused")
    assert not out.exists()


def test_ctrl_c_while_connecting_to_a_silent_service_ends_the_sweep(tmp_path):
    family = write(tmp_path, "f.toml", SCALED)
    with SilentWebServer() as web:
        process = sweep_process(family, tmp_path / "o", "--scheduler", web.address)
        try:
            assert web.connected.wait(60), "the sweep never connected"
            os.killpg(process.pid, signal.SIGINT)
            _, err = process.communicate(timeout=30)
        finally:
            if process.poll() is None:
                os.killpg(process.pid, signal.SIGKILL)
    assert process.returncode == 130, err
    assert "interrupted" in err and "Traceback" not in err
    assert group_ends(process.pid, 10)


def first_part(out, process, wait: float = 300.0) -> None:
    """Wait until the sweep writing into ``out`` has stored a task's results."""
    end = time.monotonic() + wait
    while time.monotonic() < end and process.poll() is None:
        if (out / "parts").is_dir() and any((out / "parts").glob("part-*.parquet")):
            return
        time.sleep(0.01)
    assert process.poll() is None, "the sweep ended before it could be killed"


def test_sigkill_of_the_sweep_ends_its_workers_and_a_rerun_resumes(tmp_path, capsys):
    """SIGKILL (the out-of-memory killer, ``timeout -s KILL``) runs no clean-up code: the
    pool workers must die with the sweep's process by themselves, and the next run must
    take the folder (not "another sweep is writing") and keep what was stored."""
    family = write(tmp_path, "generic.toml", generic_family_text(MEMBERS))
    out = tmp_path / "out"
    args = ("--workers", "2", "--chunk", "1")
    process = sweep_process(family, out, *args)
    try:
        first_part(out, process)
        os.kill(process.pid, signal.SIGKILL)  # the main process only, not its group
        process.wait(timeout=60)
        assert group_ends(process.pid, 15), "worker processes outlived the killed sweep"
    finally:
        try:
            os.killpg(process.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    stored = pq.read_table(out / "parts")
    assert 0 < len(stored) < MEMBERS
    code, _, err = run(capsys, family, "--out", out, *args)
    assert code == 0, err
    assert f"({len(stored)} already in {out})" in err
    table = pq.read_table(out / "results.parquet")
    assert table["member"].to_pylist() == list(range(MEMBERS))
    assert set(table["status"].to_pylist()) == {"ok"}
    kept = table.filter(pa.compute.is_in(table["member"], stored["member"]))
    assert kept["seconds"].to_pylist() == stored.sort_by("member")["seconds"].to_pylist()


def hold_lock(out, pid_text: str):
    """A real process holding ``out/.lock`` as a sweep holds it, with ``pid_text`` as the
    holder it names; it prints "held" once it holds the lock."""
    code = (
        "import fcntl, sys, time\n"
        f"h = open({str(out / '.lock')!r}, 'a+')\n"
        "fcntl.flock(h, fcntl.LOCK_EX)\n"
        f"h.truncate(0); h.write({pid_text!r}); h.flush()\n"
        "print('held', flush=True)\n"
        "time.sleep(120)\n"
    )
    holder = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    assert holder.stdout.readline().strip() == "held"
    return holder


def test_a_lock_whose_holder_is_gone_is_taken_over_with_a_message(tmp_path, capsys):
    """Left-over processes of a killed sweep still hold the lock file, whose text names
    the sweep's own process, long gone: the next sweep says so and takes the folder."""
    import socket

    family = write(tmp_path, "scaled.toml", SCALED)
    out = tmp_path / "out"
    assert run(capsys, family, "--out", out, "--workers", 1)[0] == 0
    gone = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True, check=True)  # fmt: skip
    dead = int(gone.stdout)
    holder = hold_lock(out, f"{dead} {socket.gethostname()}\n")
    try:
        code, _, err = run(capsys, family, "--out", out)
        assert code == 0, err
        assert f"(process {dead} on {socket.gethostname()}) is gone" in err
        assert "taken over" in err
    finally:
        holder.kill()
        holder.wait()


@pytest.mark.parametrize("alive", ["here", "elsewhere"])
def test_a_lock_whose_holder_may_live_is_refused(tmp_path, capsys, alive):
    import socket

    family = write(tmp_path, "scaled.toml", SCALED)
    out = tmp_path / "out"
    assert run(capsys, family, "--out", out, "--workers", 1)[0] == 0
    before = {p.name: p.read_bytes() for p in out.iterdir() if p.name != ".lock"}
    # elsewhere: a process id that is not running here, on another host
    pid, host = (os.getpid(), socket.gethostname()) if alive == "here" else (1, "other-host")
    holder = hold_lock(out, f"{pid} {host}\n")
    try:
        code, _, err = run(capsys, family, "--out", out)
        one_line_error(code, err, "another sweep", f"(process {pid} on {host})")
    finally:
        holder.kill()
        holder.wait()
    assert {p.name: p.read_bytes() for p in out.iterdir() if p.name != ".lock"} == before


def test_timed_out_members_are_computed_again_under_a_larger_limit(tmp_path, capsys):
    """Under a limit of 1 ms every member times out; the same limit again computes
    nothing, --retry-failed computes them again, and a larger limit computes them again
    by itself and gives the table of a sweep that had the larger limit from the start."""
    family = write(tmp_path, "generic.toml", generic_family_text(4))
    out = tmp_path / "out"
    args = ("--workers", "2")
    code, _, err = run(capsys, family, "--out", out, *args, "--timeout", "0.001")
    assert code == 0, err
    assert set(pq.read_table(out / "results.parquet")["status"].to_pylist()) == {"timeout"}
    code, _, err = run(capsys, family, "--out", out, *args, "--timeout", "0.001")
    assert code == 0 and "computing again" not in err and "to classify" not in err
    code, _, err = run(capsys, family, "--out", out, *args, "--timeout", "0.001", "--retry-failed")
    assert code == 0, err
    assert "computing again 4 that timed out" in err
    code, _, err = run(capsys, family, "--out", out, *args, "--timeout", "60")
    assert code == 0, err
    assert "computing again 4 that timed out under a limit below 60 s" in err
    table = pq.read_table(out / "results.parquet")
    assert set(table["status"].to_pylist()) == {"ok"}
    code, _, err = run(capsys, family, "--out", tmp_path / "whole", *args, "--timeout", "60")
    assert code == 0, err
    assert comparable(table).equals(
        comparable(pq.read_table(tmp_path / "whole" / "results.parquet"))
    )


def slow_family_text(count: int) -> str:
    """Line-symmetric Bricard linkages (the preset, both offsets d_3 = d_6 = d varied):
    no route finishes on them within a few seconds, so each member takes its whole time
    limit."""
    return (
        preset_text("bricard-line-symmetric")
        .replace('d = "1/4"', 'd = "d"')
        .replace(
            'angle_unit = "rad"\n',
            'angle_unit = "rad"\n[parameters]\n'
            f'd = {{ from = "1/4", to = "1/2", count = {count} }}\n',
        )
    )


def test_an_interrupted_sweep_of_slow_members_keeps_what_finished(tmp_path):
    """10,000 members of 3 s each: tasks were 32 members (96 s of work) from the start,
    and Ctrl-C within a minute kept nothing. Tasks now start with one member, so results
    are stored within seconds, and Ctrl-C keeps them."""
    family = write(tmp_path, "slow.toml", slow_family_text(10_000))
    out = tmp_path / "out"
    process = sweep_process(family, out, "--workers", "2", "--timeout", "3")
    try:
        first_part(out, process, wait=45)
        assert any((out / "parts").glob("part-*.parquet")), "no result stored within 45 s"
        os.killpg(process.pid, signal.SIGINT)  # Ctrl-C
        _, err = process.communicate(timeout=60)
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
    assert process.returncode == 130, err
    assert "10,000 architectures" in err and "tasks grow from 1 member" in err
    kept = pq.read_table(out / "parts")
    assert len(kept) >= 1 and set(kept["status"].to_pylist()) == {"timeout"}
    assert group_ends(process.pid, 30)


def test_a_million_members_start_at_once_with_their_size_and_an_estimate(tmp_path):
    """A range of 10^6 values: the size, the first progress line and a first estimate of
    the time left come within seconds of the start (first line after 38 s, first
    estimate after 66 s before)."""
    family = write(tmp_path, "million.toml", generic_family_text(1_000_000))
    process = sweep_process(family, tmp_path / "out", "--workers", "2")
    lines: list[str] = []
    try:
        start = time.monotonic()
        while time.monotonic() - start < 60:
            line = process.stderr.readline()
            lines.append(line)
            if "ETA" in line and "ETA ?" not in line:
                break
    finally:
        os.killpg(process.pid, signal.SIGKILL)
        process.communicate()
    text = "".join(lines)
    assert "1,000,000 architectures, 1,000,000 to classify" in text, text
    assert "sweep [" in text and "0/1000000" in text
    eta = lines[-1].rsplit("ETA ", 1)[-1].strip()
    assert eta and eta != "?", text
