"""The command line's error contract (issue 11): every failure is one line on stderr, exit status
2 for bad input and 1 for anything else, within seconds, and nothing half-written; limits are
checked before the work starts; SIGTERM leaves no process behind; Dask trouble is one line."""
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from ridecomfort import outputs, sweep
from ridecomfort.sweep import run as sweep_run
from ridecomfort.cli import Terminated, main
from ridecomfort.errors import RideComfortError, RunError

BIG_GRID = """
[parameters]
b_cfz = { start = 0, stop = 300, num = 100 }
b_crz = { start = 0, stop = 300, num = 100 }
b_cfx = { start = 0, stop = 300, num = 100 }
b_sx = { start = 0, stop = 300, num = 100 }
"""
TINY = "[parameters]\nb_cfz = [0, 100]\n"
LONG_NAME = "x" * 300 + ".nc"

# (files to create in the working directory, argv, exit status, part of the one line)
CASES = [
    ({}, ["evaluate", "--params", "/dev/zero"], 2, "larger than 1 MiB"),
    ({}, ["evaluate", "--params", "."], 2, "is a directory"),
    ({"deep.toml": "k_sx = " + "[" * 5000 + "]" * 5000}, ["evaluate", "--params", "deep.toml"],
     2, "nested too deeply"),
    ({"long.toml": "k_sx = " + "9" * 5000}, ["evaluate", "--params", "long.toml"], 2,
     "not valid TOML"),
    ({"big.toml": "k_sx = " + "9" * 400}, ["evaluate", "--params", "big.toml"], 2, "too large"),
    ({}, ["simulate", "--seed", "-1"], 2, "--seed: must be an integer >= 0"),
    ({}, ["evaluate", "--road-class", ""], 2, "unknown ISO 8608 road class ''"),
    ({}, ["evaluate", "--road-gd0", "1e300"], 2, "up to 1 (ISO 8608 class H is 0.262144)"),
    ({"m.csv": "t,z\n0,0\n0.01,0\n"}, ["assess", "m.csv", "--time-tolerance", "nan"], 2,
     "--time-tolerance: must be a number in [0, 1)"),
    ({}, ["assess", "/dev/zero"], 2, "larger than 256 MiB"),
    ({}, ["assess", "."], 2, "is a directory"),
    ({}, ["sweep", "/dev/zero"], 2, "larger than 1 MiB"),
    ({"s.toml": BIG_GRID}, ["sweep", "s.toml"], 2, "--max-evaluations 100000000 runs it"),
    ({"s.toml": 'design = "lhs"\nsamples = 1000000000\n[parameters]\nb_cfz = { min = 0, max = 1 }'},
     ["sweep", "s.toml", "--out", "r.nc"], 2, "1e+09 evaluations"),
    ({"s.toml": "[parameters]\nb_cfz = { start = 0, stop = 1, step = 1e-300 }"},
     ["sweep", "s.toml"], 2, "at most 1000000 per parameter"),
    ({"s.toml": "[parameters]\nb_cfz = { start = 0, stop = 1, num = 1000000000000 }"},
     ["sweep", "s.toml"], 2, "at most 1000000 per parameter"),
    ({"s.toml": "chunk_size = 1000000000\n" + TINY}, ["sweep", "s.toml"], 2, "chunk_size must be"),
    ({"s.toml": "[parameters]\nb_cfz = [0, " + "9" * 400 + "]"}, ["sweep", "s.toml"], 2,
     "must be a finite number"),
    ({"s.toml": TINY}, ["sweep", "s.toml", "--workers", "1000"], 2, "more than 4 per core"),
    ({"s.toml": TINY, "d.nc/keep": ""}, ["sweep", "s.toml", "--out", "d.nc"], 2,
     "is a directory"),
    ({"s.toml": TINY}, ["sweep", "s.toml", "--out", LONG_NAME], 2, "the file system allows 255"),
    ({"s.toml": TINY}, ["sweep", "s.toml", "--out", "x" * 250 + ".nc"], 2,
     "File name too long"),       # fits NAME_MAX, but its temporary name beside it does not
    ({"s.toml": TINY}, ["sweep", "s.toml", "--out", "x" * 251 + ".csv"], 2,
     "the file system allows 255"),     # the CSV fits, its sidecar NAME.csv.json does not
    ({"s.toml": TINY}, ["sweep", "s.toml", "--scheduler", "foo"], 2, "needs tcp://HOST:PORT"),
    ({"s.toml": TINY}, ["sweep", "s.toml", "--scheduler", "tcp://h:99999"], 2,
     "needs tcp://HOST:PORT"),
]


def _files(root: Path) -> dict:
    return {p.relative_to(root): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


@pytest.mark.parametrize("files,argv,status,message", CASES,
                         ids=[" ".join(c[1])[:60] for c in CASES])
def test_bad_input_is_one_line_and_writes_nothing(tmp_path, monkeypatch, capsys, files, argv,
                                                  status, message):
    for name, text in files.items():
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text(text)
    monkeypatch.chdir(tmp_path)
    before = _files(tmp_path)
    assert main(argv) == status
    out, err = capsys.readouterr()
    assert out == ""
    assert err.count("\n") == 1 and message in err and "Traceback" not in err, err
    assert _files(tmp_path) == before and not list(tmp_path.glob(".*.tmp"))


def test_a_read_only_output_is_refused_before_the_sweep(tmp_path, capsys):
    spec = tmp_path / "s.toml"
    spec.write_text(TINY)
    target = tmp_path / "r.nc"
    target.write_text("keep")
    target.chmod(0o444)
    assert main(["sweep", str(spec), "--out", str(target), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "read-only" in err
    assert target.read_text() == "keep"


def test_a_full_file_system_is_refused_up_front(tmp_path):
    with pytest.raises(RideComfortError, match="MiB free"):
        outputs.probe_writable(tmp_path / "r.nc", size=1 << 62)
    assert list(tmp_path.iterdir()) == []
    # the sweep asks with its own estimate: CSV is larger than NetCDF
    spec = sweep.parse_spec(BIG_GRID)
    assert spec.result_bytes > 8 * 10 * spec.n_configurations


def test_the_limit_can_be_raised_and_sizes_do_not_overflow():
    spec = sweep.parse_spec(BIG_GRID)
    assert spec.n_evaluations == 10 ** 8
    sweep.check_size(sweep.parse_spec(TINY), max_evaluations=2)
    with pytest.raises(RideComfortError, match="max_evaluations=100000000 runs it"):
        sweep.check_size(spec)
    wide = sweep.parse_spec("[parameters]\n" + "".join(
        f"{n} = {{ start = 0, stop = 1, num = 1000 }}\n"
        for n in ("b_cfz", "b_crz", "b_cfx", "b_sx", "b_sz", "c_sx", "c_sz")))
    assert wide.n_configurations == 10 ** 21                      # beyond int64's range
    with pytest.raises(RideComfortError, match="evaluations"):
        sweep.run_sweep(wide, progress=False, max_evaluations=None)  # memory, before any work


# -------------------------------------------------------------------- last-resort handler
@pytest.mark.parametrize("exc,status,message", [
    (np.linalg.LinAlgError("Singular matrix"), 1, "internal error: LinAlgError: Singular matrix"),
    (OverflowError("math range error"), 1, "internal error: OverflowError: math range error"),
    (MemoryError(), 1, "error: out of memory"),
    (OSError(28, "No space left on device", "/tmp/x"), 1, "error: /tmp/x: No space left on device"),
    (RunError("every Dask worker left"), 1, "error: every Dask worker left"),
    (RideComfortError("bad"), 2, "error: bad"),
])
def test_any_failure_is_one_line_and_the_traceback_only_on_request(monkeypatch, capsys, exc,
                                                                   status, message):
    import warnings

    from ridecomfort.cli import evaluate as verb

    def broken(*args, **kwargs):
        warnings.warn(f"invalid value encountered in divide ({status}{message})", RuntimeWarning)
        raise exc

    monkeypatch.setattr(verb, "evaluate", broken)
    monkeypatch.delenv("RIDECOMFORT_TRACEBACK", raising=False)
    assert main(["evaluate"]) == status
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1, err
    assert err.startswith(f"ridecomfort evaluate: {message}") and "Traceback" not in err
    assert ("set RIDECOMFORT_TRACEBACK=1 for the traceback" in err) == ("internal" in message)
    monkeypatch.setenv("RIDECOMFORT_TRACEBACK", "1")
    assert main(["evaluate"]) == status
    err = capsys.readouterr().err
    lines = err.splitlines()
    assert lines[0].startswith(f"ridecomfort evaluate: {message}")     # the line comes first
    assert "warning: RuntimeWarning: invalid value" in lines[1] and "Traceback" in err


@pytest.mark.parametrize("interrupt,status,line", [
    (KeyboardInterrupt, 130, "interrupted"), (Terminated, 143, "terminated")])
def test_an_error_raised_while_an_interrupt_unwinds_reports_the_interrupt(monkeypatch, capsys,
                                                                          interrupt, status, line):
    """A library's cleanup failing as Ctrl-C unwinds it (CI once saw 'Bad file descriptor', exit
    1): the run ended because of the interrupt, and that is what the status and line say."""
    from ridecomfort.cli import evaluate as verb

    def cleanup_fails(*args, **kwargs):
        try:
            raise interrupt()
        finally:
            try:
                raise OSError(9, "Bad file descriptor")
            except OSError:
                raise RideComfortError("cannot write x: Bad file descriptor") from None

    monkeypatch.setattr(verb, "evaluate", cleanup_fails)
    assert main(["evaluate"]) == status
    assert capsys.readouterr().err == f"ridecomfort evaluate: {line}\n"


@pytest.mark.parametrize("interrupt,status,line", [
    (KeyboardInterrupt, 130, "interrupted"), (Terminated, 143, "terminated")])
def test_an_interrupt_a_finaliser_swallows_still_ends_the_verb(monkeypatch, capsys, interrupt,
                                                                status, line):
    """Ctrl-C landing in a finaliser (a weakref callback, a __del__) is printed by Python as
    'Exception ignored' and lost; CI saw a run go on to exit 0 that way. It is raised again."""
    import gc
    import time

    from ridecomfort.cli import evaluate as verb

    class Finalised:
        def __del__(self):
            raise interrupt()             # as if the signal came while the finaliser ran

    def runs_on(*args, **kwargs):
        Finalised()                       # collected at once: the interrupt is swallowed
        gc.collect()
        end = time.monotonic() + 5.0
        while time.monotonic() < end:     # the verb's work, which the interrupt must end
            sum(range(1000))
        raise AssertionError("the interrupt was lost")

    monkeypatch.setattr(verb, "evaluate", runs_on)
    assert main(["evaluate"]) == status
    assert capsys.readouterr().err == f"ridecomfort evaluate: {line}\n"


def test_warnings_come_after_the_output(monkeypatch, capsys):
    import warnings

    from ridecomfort.cli import evaluate as verb

    real = verb.evaluate

    def noisy(*args, **kwargs):
        for _ in range(3):
            warnings.warn("BadCoefficients: filter coefficients", UserWarning)
        return real(*args, **kwargs)

    monkeypatch.setattr(verb, "evaluate", noisy)
    assert main(["evaluate"]) == 0
    out, err = capsys.readouterr()
    assert "seat_vertical_wrms" in out
    assert err == "ridecomfort evaluate: warning: UserWarning: BadCoefficients: filter coefficients\n"


def test_a_sweep_workers_warnings_reach_the_command_line_once(monkeypatch, tmp_path, capsys):
    import warnings

    real = sweep_run.evaluate

    def noisy(*args, **kwargs):
        warnings.warn("overflow encountered in multiply", RuntimeWarning)
        return real(*args, **kwargs)

    monkeypatch.setattr(sweep_run, "evaluate", noisy)
    spec = tmp_path / "s.toml"
    spec.write_text("chunk_size = 1\n" + TINY)
    assert main(["sweep", str(spec), "--workers", "1", "--no-progress"]) == 0
    out, err = capsys.readouterr()
    assert "2 configurations" in out
    assert err == "ridecomfort sweep: warning: RuntimeWarning: overflow encountered in multiply\n"


# -------------------------------------------------------------------------------- SIGTERM
def _group_alive(pgid: int) -> list:
    """Processes of process group ``pgid`` that have not exited (zombies excluded), from /proc."""
    alive = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
        except OSError:
            continue
        fields = stat[stat.rindex(")") + 2:].split()     # after "pid (comm) "
        state, pgrp = fields[0], int(fields[2])
        if pgrp == pgid and state != "Z":
            alive.append(int(entry.name))
    return alive


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc")
def test_sigterm_stops_the_sweep_and_leaves_no_process(tmp_path):
    spec = tmp_path / "s.toml"
    spec.write_text('design = "lhs"\nsamples = 400000\n[parameters]\n'
                    'b_cfz = { min = 0, max = 300 }\nb_crz = { min = 0, max = 300 }\n')
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    proc = subprocess.Popen([sys.executable, "-m", "ridecomfort", "sweep", str(spec), "--workers",
                             "2", "--out", str(tmp_path / "r.nc"), "--no-progress"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
                            start_new_session=True)         # its own process group: pgid = pid
    try:
        deadline = time.monotonic() + 60
        # main process, resource tracker, forkserver and two workers
        while len(_group_alive(proc.pid)) < 5 and time.monotonic() < deadline:
            assert proc.poll() is None, proc.communicate()
            time.sleep(0.1)
        assert len(_group_alive(proc.pid)) >= 5
        proc.send_signal(signal.SIGTERM)
        out, err = proc.communicate(timeout=30)
        assert proc.returncode == 143 and err.strip() == "ridecomfort sweep: terminated", err
        deadline = time.monotonic() + 10
        while _group_alive(proc.pid) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert _group_alive(proc.pid) == []
        assert sorted(p.name for p in tmp_path.iterdir()) == ["s.toml"]
    finally:
        for pid in _group_alive(proc.pid):      # only what this test started
            os.kill(pid, signal.SIGKILL)


# ------------------------------------------------------------------------------------ Dask
@pytest.fixture
def fake_server():
    """A TCP server on 127.0.0.1 that accepts and then says nothing, or garbage."""
    servers = []

    def start(reply: bytes):
        srv = socket.socket()
        srv.bind(("127.0.0.1", 0))
        srv.listen(8)
        srv.settimeout(0.2)
        stop, conns = threading.Event(), []

        def serve():
            while not stop.is_set():
                try:
                    conn, _ = srv.accept()
                except OSError:
                    continue
                conns.append(conn)
                if reply:
                    conn.sendall(reply)

        thread = threading.Thread(target=serve, daemon=True)
        thread.start()
        servers.append((srv, stop, thread, conns))
        return f"tcp://127.0.0.1:{srv.getsockname()[1]}"

    yield start
    for srv, stop, thread, conns in servers:
        stop.set()
        thread.join()
        for conn in conns:
            conn.close()
        srv.close()


@pytest.mark.parametrize("reply", [b"", b"HTTP/1.1 400 Bad Request\r\n\r\n" + b"\xff" * 64],
                         ids=["silent", "garbage"])
def test_a_server_that_is_not_dask_is_one_line(fake_server, reply):
    pytest.importorskip("dask.distributed")
    address = fake_server(reply)
    # the check run_sweep makes before it creates a Client (which would wait for minutes)
    with pytest.raises(RideComfortError, match="does not answer as a Dask scheduler"):
        sweep_run._probe_scheduler(*sweep_run._scheduler_address(address), timeout=2)


def test_nothing_listening_is_one_line(capsys, tmp_path):
    pytest.importorskip("dask.distributed")
    with socket.socket() as s:                      # a port that nothing listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    spec = tmp_path / "s.toml"
    spec.write_text(TINY)
    assert main(["sweep", str(spec), "--scheduler", f"127.0.0.1:{port}"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Connection refused" in err


@pytest.mark.parametrize("moment", ["submitted", "computed"])
def test_every_worker_leaving_ends_the_sweep(monkeypatch, moment):
    """The workers leave once the first chunks reached the scheduler, or once one was computed
    (then its result, held by the leaving worker, is lost while the sweep fetches it)."""
    distributed = pytest.importorskip("dask.distributed")
    monkeypatch.setattr(sweep_run, "WORKER_GRACE", 1.0)
    spec = sweep.parse_spec('design = "lhs"\nsamples = 20000\nchunk_size = 100\n'
                            '[parameters]\nb_cfz = { min = 0, max = 300 }\n')
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        def reached():
            states = [ts.state for ts in list(cluster.scheduler.tasks.values())]
            return "memory" in states if moment == "computed" else bool(states)

        def leave():
            deadline = time.monotonic() + 60
            while not reached() and time.monotonic() < deadline:
                time.sleep(0.01)
            cluster.scale(0)
            time.sleep(30)      # a sweep that waits for ever would finish now: the test fails
            cluster.scale(1)

        threading.Thread(target=leave, daemon=True).start()
        with pytest.raises(RunError, match="every Dask worker left the cluster"):
            sweep.run_sweep(spec, scheduler=cluster.scheduler_address, progress=False)


def test_an_abandoned_local_sweep_stops_its_workers_at_once():
    """An error, Ctrl-C or SIGTERM closes the chunk generator: its workers are killed then,
    not after the chunks already queued."""
    import multiprocessing

    from tqdm import tqdm

    spec = sweep.parse_spec('design = "lhs"\nsamples = 20000\n[parameters]\n'
                            'b_cfz = { min = 0, max = 300 }\n')
    results = sweep_run._run_local(sweep_run._tasks(spec, sweep_run._unit_samples(spec)), 2,
                               tqdm(disable=True))
    next(results)
    assert multiprocessing.active_children()
    results.close()
    assert multiprocessing.active_children() == []


def test_json_output_is_strict():
    """JSON has no NaN or Infinity: an undefined value is null, an infinite one an error."""
    import json
    from ridecomfort.cli.common import strict_json

    assert strict_json({"a": [1.0, float("nan")], "b": {"c": 2}}) == {"a": [1.0, None],
                                                                      "b": {"c": 2}}
    with pytest.raises(RunError, match=r"x\.y\[1\] is infinite"):
        strict_json({"x": {"y": [0.0, float("-inf")]}})
    json.loads(json.dumps(strict_json({"v": float("nan")}), allow_nan=False))
