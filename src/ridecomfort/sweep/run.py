"""Running a sweep: chunks of configurations, evaluated locally in processes or on a Dask cluster.

Configurations are evaluated in chunks (bounded memory); the chunks and the arithmetic are the
same wherever they run, so the results are identical. Everything that would fail late (size,
memory, the scheduler's address) is checked before the first chunk.
"""
from __future__ import annotations

import concurrent.futures
import contextlib
import multiprocessing
import os
import sys
import time
import warnings
from concurrent.futures import FIRST_COMPLETED, CancelledError, Executor, Future, \
    ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool

import numpy as np

from .. import iso8608
from ..errors import RideComfortError, RunError
from ..frequency import evaluate
from ..gravity import STANDARD_GRAVITY
from ..iso8608 import Road
__all__ = ["MAX_EVALUATIONS", "RATE_PER_PROCESS", "MAX_WORKERS_PER_CORE", "WORKER_BYTES",
           "WORKER_GRACE", "evaluate_chunk", "local_processes", "available_memory", "check_size",
           "run_chunks", "run_sweep", "task_base", "ChunkRunner"]

from .spec import SweepSpec, _derived_targets, _one_line, _unit_samples, design_points, \
    parameter_values, vehicle_for

# ------------------------------------------------------------------- limits, checked up front
#: Default cap on the evaluations (configurations x speeds; road classes are free rescalings)
#: a sweep may start: ~15 min on 2 processes. ``max_evaluations`` / ``--max-evaluations`` raise it.
MAX_EVALUATIONS = 10_000_000
#: Evaluations per second of one process, for the time estimate in messages only (README,
#: Performance: 11 800 configurations/s in 2 processes on the update engine) [1/s].
RATE_PER_PROCESS = 5_000.0
#: Local processes allowed per core: more only add memory (the work is CPU-bound).
MAX_WORKERS_PER_CORE = 4
#: Peak memory of one local worker process on a default chunk (README: largest 213 MiB) [bytes].
WORKER_BYTES = 256 << 20


# -------------------------------------------------------------------------------- execution
def task_base(spec: SweepSpec) -> dict:
    """What every chunk of ``spec`` shares (speeds [m/s], road Gd(n0) [m^3], waviness, breaks,
    gravity [m/s^2], tolerance, the vehicle): a chunk's task adds ``start``, ``stop`` and its
    parameter ``values`` [SI] (:func:`evaluate_chunk`).

    Parameters
    ----------
    spec : SweepSpec
        The validated sweep (or an optimisation's, :mod:`ridecomfort.design`).
    """
    return {"speeds": [iso8608.kmh(v) for v in spec.speeds_kmh],
            "gd0": [iso8608.road_class(c).gd0 for c in spec.road_classes],
            "waviness": spec.road_waviness, "breaks": spec.road_breaks,
            "axle_positions": spec.axle_positions,
            "gravity": STANDARD_GRAVITY if spec.gravity else 0.0,
            "tol": spec.tol, "report": sorted(_derived_targets(spec)),
            "metrics": spec.metrics or None,
            "vehicle": vehicle_for(spec)}         # pickled by reference (module functions)


def _tasks(spec: SweepSpec, unit):
    """Chunks of the sweep as small picklable dicts of parameter arrays, generated lazily."""
    n, size = spec.n_configurations, spec.chunk_size
    base = task_base(spec)
    for start in range(0, n, size):
        values = parameter_values(spec, design_points(spec, start, start + size, unit))
        yield {**base, "start": start, "stop": min(start + size, n), "values": values}


def evaluate_chunk(task: dict) -> dict:
    """Evaluate one chunk: every metric at every speed and road class (runs in any worker).

    Returns ``{"start", "stop", "metrics": {name: (n, n_speeds, n_roads)}, "error": (n, n_speeds),
    "applied": the thesis parameters set by derived ones, ...}``.
    The roads are exact rescalings of the first one: RMS ~ sqrt(Gd(n0)) (linear model, eq. 60).

    Parameters
    ----------
    task : dict
        One chunk's work: parameter values [SI], speeds [m/s], road Gd(n0) [m^3], waviness, breaks,
        tolerance, optionally ``"metrics"`` (the names to compute; default all), ...
    """
    with warnings.catch_warnings(record=True) as caught:     # handed to the caller, see _rewarn
        vehicle = task["vehicle"]
        model = vehicle.builder(vehicle.default_parameters(**task["values"]),
                                axle_positions=task["axle_positions"],
                                gravity=task.get("gravity", 0.0))
        if task.get("metrics"):                     # only these (an optimiser's), else all
            model = model.with_metrics(task["metrics"])
        gd0 = np.asarray(task["gd0"])
        scale = np.sqrt(gd0 / gd0[0])
        road = Road(float(gd0[0]), task["waviness"], breaks=task["breaks"])
        metrics, error = {}, []
        for j, speed in enumerate(task["speeds"]):
            ev = evaluate(model, speed, road, tol=task["tol"], threads=1, engine="update")
            for name, value in ev.metrics.items():
                metrics.setdefault(name, []).append(np.atleast_1d(value)[:, None] * scale)
            error.append(np.atleast_1d(ev.details["error"]))
    return {"start": task["start"], "stop": task["stop"],
            "applied": {k: task["values"][k] for k in task["report"]},
            "metrics": {k: np.stack(v, axis=1) for k, v in metrics.items()},
            "error": np.stack(error, axis=1), "units": ev.units, "descriptions": ev.descriptions,
            "warnings": [(w.category, str(w.message)) for w in caught]}


def _rewarn(result: dict) -> None:
    """Issue a chunk's warnings in this process (a worker's own stderr would print them ahead
    of, and apart from, the command's output)."""
    for category, message in result.pop("warnings", ()):
        warnings.warn(message, category, stacklevel=2)


def _cores() -> int:
    if hasattr(os, "sched_getaffinity"):
        return len(os.sched_getaffinity(0))
    return os.cpu_count() or 1


def local_processes(workers: int | None, n_chunks: int) -> int:
    """Processes for a local run: ``workers`` (default: the cores available), never more than
    there are chunks, and refused beyond :data:`MAX_WORKERS_PER_CORE` per core.

    Parameters
    ----------
    workers : int or None
        Processes asked for (None: the cores available).
    n_chunks : int
        Chunks of the sweep.
    """
    cores = _cores()
    workers = cores if workers is None else workers
    if workers < 1:
        raise RideComfortError(f"the number of worker processes must be >= 1, got {workers}")
    if workers > MAX_WORKERS_PER_CORE * cores:
        raise RideComfortError(
            f"{workers} worker processes are more than {MAX_WORKERS_PER_CORE} per core ({cores} "
            f"here): the work is CPU-bound, more processes only add memory (~"
            f"{WORKER_BYTES >> 20} MiB each); use {cores}")
    return max(1, min(workers, n_chunks))


def available_memory() -> int | None:
    """The memory available to start new work (MemAvailable of /proc/meminfo) [bytes], or None
    where the system does not say."""
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    return None


def _duration(seconds: float) -> str:
    for unit, size in (("days", 86400.0), ("h", 3600.0), ("min", 60.0)):
        if seconds >= 2 * size:
            return f"{seconds / size:.3g} {unit}"
    return f"{seconds:.2g} s"


def _gib(nbytes: float) -> str:
    return f"{nbytes / (1 << 30):.3g} GiB"


def check_size(spec: SweepSpec, max_evaluations: int | None = MAX_EVALUATIONS,
               processes: int | None = None, allow: str = "max_evaluations={n}") -> None:
    """Refuse, before any work starts, a sweep of more than ``max_evaluations`` evaluations
    (configurations x speeds; None: no limit) or one whose results (and ``processes`` local
    workers) would not fit in the memory available. The message gives the estimate, and for the
    first case what allows it (``allow``, formatted with the evaluation count ``n``).

    Parameters
    ----------
    spec : SweepSpec
        The validated sweep.
    max_evaluations : int or None
        Largest number of evaluations allowed (None: no limit).
    processes : int or None
        Local worker processes (their memory counts).
    allow : str
        What allows a larger sweep, formatted with the evaluation count ``n``.
    """
    n, evals = spec.n_configurations, spec.n_evaluations
    cpu = evals / RATE_PER_PROCESS
    where = f"~{_duration(cpu / processes)} on {processes} processes" if processes else \
        f"~{_duration(cpu)} of CPU time"
    cost = (f"this sweep is {n} configurations x {len(spec.speeds_kmh)} speeds = {evals:.3g} "
            f"evaluations ({where} at ~{RATE_PER_PROCESS:.0f}/s each, ~"
            f"{_gib(spec.result_bytes)} of results)")
    if max_evaluations is not None and evals > max_evaluations:
        raise RideComfortError(f"{cost}; the limit is {max_evaluations:.3g} evaluations: "
                               f"{allow.format(n=evals)} runs it")
    need = 2 * spec.result_bytes + (processes or 0) * WORKER_BYTES     # results + a copy to write
    available = available_memory()
    if available is not None and need > available:
        raise RideComfortError(f"{cost}; it needs ~{_gib(need)} of memory and {_gib(available)} "
                               "is available: sweep fewer configurations, speeds or roads, or "
                               "split the spec")


_GUARD_ADVICE = ("call run_sweep() under 'if __name__ == \"__main__\":' (Python's process pools "
                 "import the main script in every worker), or pass workers=1")


def _in_worker_import() -> bool:
    """Is this a process-pool child still importing the user's main script? (The flag is the one
    multiprocessing's own ``spawn._check_not_importing_main`` reads.)"""
    return bool(getattr(multiprocessing.current_process(), "_inheriting", False))


def run_chunks(executor: Executor, tasks, bar, window: int, on_wait=None,
               keep_open: bool = False):
    """Chunk results from any :class:`concurrent.futures.Executor`, in the order they finish.

    At most ``window`` chunks are in flight: each finished one is yielded (its warnings issued in
    this process, ``bar`` advanced by its configurations) and the next task submitted, so tasks
    are generated lazily. ``on_wait(done)``, if given, is called with the configurations done so
    far whenever ``_POLL`` seconds pass without a chunk finishing, and may raise to end the sweep
    (the Dask cluster watch: a cluster without workers never fails its futures, they wait).

    The executor is shut down when the chunks are done. If anything ends the sweep early (an
    error, a chunk's exception, Ctrl-C, SIGTERM turned into an exception, the consumer dropping
    the generator), the outstanding chunks are cancelled and the executor stopped at once
    (:func:`_stop_executor`), so that no work outlives the sweep.

    Parameters
    ----------
    executor : Executor
        Any :class:`concurrent.futures.Executor` (in process, a process pool, Dask's).
    tasks : iterable of dict
        The chunks' tasks (generated lazily).
    bar : tqdm
        Progress bar, advanced by configurations.
    window : int
        Most chunks in flight.
    on_wait : callable, optional
        ``on_wait(done)``, called while no chunk finishes; may raise to end the sweep.
    keep_open : bool
        Leave the executor running when the chunks are done (an optimiser's generations share
        one pool); it is still stopped if anything ends the run early.
    """
    queue = iter(tasks)
    # range first: zip must not pull a task from the queue that it then drops
    pending = {executor.submit(evaluate_chunk, task) for _, task in zip(range(window), queue)}
    finished = 0
    try:
        while pending:
            done, pending = wait(pending, timeout=None if on_wait is None else _POLL,
                                 return_when=FIRST_COMPLETED)
            if not done:
                on_wait(finished)
                continue
            for fut in done:
                result = fut.result()
                _rewarn(result)
                finished += result["stop"] - result["start"]
                bar.update(result["stop"] - result["start"])
                yield result
                nxt = next(queue, None)
                if nxt is not None:
                    pending.add(executor.submit(evaluate_chunk, nxt))
    except BaseException:
        _stop_executor(executor, pending)
        raise
    if not keep_open:
        executor.shutdown(wait=True)


class _InProcess(Executor):
    """An :class:`~concurrent.futures.Executor` that runs each task in this process as it is
    submitted (a sweep with one worker: no process to start, and patches of this process apply)."""

    def submit(self, fn, /, *args, **kwargs):
        future = Future()
        try:
            future.set_result(fn(*args, **kwargs))
        except Exception as exc:          # not Ctrl-C, nor SIGTERM's Terminated: they end the sweep
            future.set_exception(exc)
        return future


def _stop_executor(executor: Executor, pending) -> None:
    """Cancel the outstanding chunks and stop the executor without waiting: a process pool's
    workers are killed (a running chunk cannot be cancelled; the forkserver exits with its
    parent); other executors' futures are cancelled (:class:`_DaskExecutor`'s stay pending until
    their task finishes, so ``cancel()`` works and cancels the task on the cluster)."""
    if isinstance(executor, ProcessPoolExecutor):
        _stop_pool(executor)
        return
    for fut in pending:
        fut.cancel()
    with contextlib.suppress(Exception):      # a lost scheduler: nothing left to cancel there
        executor.shutdown(wait=False)


def _process_pool(workers: int) -> ProcessPoolExecutor:
    """A pool of ``workers`` processes started by the forkserver (spawn where there is none),
    preloaded with ridecomfort, ignoring Ctrl-C (:func:`_quiet_worker`)."""
    ctx = multiprocessing.get_context("forkserver" if "forkserver" in
                                      multiprocessing.get_all_start_methods() else "spawn")
    if ctx.get_start_method() == "forkserver":
        ctx.set_forkserver_preload(["ridecomfort.sweep"])    # workers start with numpy loaded
    return ProcessPoolExecutor(workers, mp_context=ctx, initializer=_quiet_worker)


def _run_local(tasks, workers: int, bar):
    """Chunks in this process (one worker) or in a process pool, at most 2 per worker in flight.

    A worker that dies (most often: an unguarded script calling :func:`run_sweep`, which the
    pool's processes import and so run again) is a :class:`RideComfortError` saying so.
    """
    if workers <= 1:
        yield from run_chunks(_InProcess(), tasks, bar, window=1)
        return
    if _in_worker_import():
        raise RideComfortError("run_sweep() was called while a sweep worker imported your "
                               f"script: {_GUARD_ADVICE}")
    try:
        yield from run_chunks(_process_pool(workers), tasks, bar, window=2 * workers)
    except BrokenProcessPool:
        raise RideComfortError("a sweep worker process died; if run_sweep() is called from a "
                               f"script, {_GUARD_ADVICE}") from None


def _quiet_worker() -> None:
    """Workers ignore Ctrl-C (the terminal sends it to all): the main process stops them, so no
    worker prints a KeyboardInterrupt traceback of its own."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _stop_pool(pool) -> None:
    """Cancel a pool's queued work and kill its worker processes now (not after their chunks)."""
    if hasattr(pool, "terminate_workers"):          # Python >= 3.14
        pool.terminate_workers()
        return
    processes = list((pool._processes or {}).values())      # noqa: SLF001 (no public API < 3.14)
    pool.shutdown(wait=False, cancel_futures=True)
    for proc in processes:
        if proc.is_alive():
            proc.terminate()
    for proc in processes:
        proc.join(2.0)
        if proc.is_alive():
            proc.kill()
            proc.join(1.0)


#: Seconds a Dask cluster may be without workers before the sweep gives up [s].
WORKER_GRACE = 5.0
_POLL = 0.5     # [s] between checks of the cluster while waiting for chunks


_SCHEMES = ("tcp", "tls", "ws", "wss", "inproc")


def _scheduler_address(address: str) -> tuple[str, str | None, int | None]:
    """``(address, HOST, PORT)`` from ``[tcp://]HOST:PORT`` (also tls, ws, wss; inproc:// has
    no host and port); one line if it is no such address."""
    text = str(address).strip()
    scheme, sep, rest = text.partition("://")
    if not sep:
        scheme, rest = "tcp", text
    if scheme == "inproc" and rest:
        return text, None, None
    host, _, port = rest.rpartition(":")
    host = host.strip("[]")                   # [::1]:8786
    if scheme not in _SCHEMES or not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise RideComfortError(f"--scheduler needs tcp://HOST:PORT (a Dask scheduler's address, "
                               f"e.g. tcp://10.0.0.5:8786), got {text!r}")
    return f"{scheme}://{rest}", host, int(port)


def _probe_scheduler(address: str, host: str | None, port: int | None, timeout: float) -> None:
    """One line, within ``timeout`` seconds, unless a Dask scheduler answers at ``address``:
    nothing listening, an unknown host, or a server that does not speak Dask (silent or not)."""
    import asyncio
    import socket
    from concurrent.futures import ThreadPoolExecutor

    where = f"cannot reach the Dask scheduler at {address}"
    if host is not None:
        try:
            socket.create_connection((host, port), timeout=timeout).close()
        except socket.gaierror:
            raise RideComfortError(f"{where}: unknown host {host!r}") from None
        except OSError as exc:
            raise RideComfortError(f"{where}: {exc.strerror or 'no answer'}") from None
    handshake = min(timeout, 5.0)

    async def identity():
        from distributed.comm import connect
        from distributed.security import Security

        comm = await connect(address, timeout=handshake,
                             **Security().get_connection_args("client"))
        try:
            await comm.write({"op": "identity", "reply": True})
            return await comm.read()
        finally:
            comm.abort()

    def ask():
        return asyncio.run(asyncio.wait_for(identity(), handshake))

    with ThreadPoolExecutor(1) as pool:          # a thread: the caller may run an event loop
        try:
            reply = pool.submit(ask).result()
        except Exception:                        # timeout, closed, undecodable: not Dask
            reply = None
    if not isinstance(reply, dict) or reply.get("type") != "Scheduler":
        raise RideComfortError(f"{where}: the server there does not answer as a Dask "
                               f"scheduler (nothing, or not Dask's protocol, within "
                               f"{handshake:g} s)")


def _connect(scheduler, timeout: float):
    """A dask.distributed Client for ``scheduler`` (address or Client), or a clear error.

    The address is checked first (format, TCP connection, a Dask handshake, each bounded by
    ``timeout``), so that a wrong address is one line within seconds, not a hang."""
    if isinstance(scheduler, str):           # before importing Dask: a typo is told at once
        address, host, port = _scheduler_address(scheduler)
    try:
        from dask.distributed import Client
    except ImportError:
        raise RideComfortError("--scheduler needs Dask: pip install '.[dask]' from a checkout") from None
    if isinstance(scheduler, Client):
        return scheduler, False
    if not isinstance(scheduler, str):
        raise RideComfortError(f"scheduler must be an address or a dask.distributed.Client, "
                               f"got {type(scheduler).__name__}")
    _probe_scheduler(address, host, port, timeout)
    try:
        return Client(address, timeout=timeout, set_as_default=False), True
    except (OSError, TimeoutError, ValueError, TypeError) as exc:
        raise RideComfortError(f"cannot reach the Dask scheduler at {address}: "
                               f"{_one_line(exc)}") from None


def _cluster_threads(client) -> tuple[int, str]:
    """Threads of the cluster's workers now, and what is wrong when there are none."""
    if client.status != "running":               # reconnecting, or closed
        return 0, "lost the connection to the Dask scheduler"
    try:
        return sum(client.nthreads().values()), "every Dask worker left the cluster"
    except Exception as exc:
        return 0, f"lost the Dask scheduler ({type(exc).__name__}: {_one_line(exc)})"


class _ClusterWatch:
    """Raises :class:`RunError` once a cluster has had nothing to run chunks (no worker, or no
    scheduler connection) for ``grace`` seconds; checked at most every ``_POLL`` seconds."""

    def __init__(self, client, grace: float, total: int):
        self.client, self.grace, self.total = client, grace, total
        self.idle_since, self.checked = None, time.monotonic()

    def check(self, finished: int) -> None:
        """Called by :func:`run_chunks` while it waits, with the configurations done so far."""
        now = time.monotonic()
        if now - self.checked < _POLL:
            return
        self.checked = now
        threads, problem = _cluster_threads(self.client)
        if threads > 0:
            self.idle_since = None
        elif self.idle_since is None:
            self.idle_since = now
        elif now - self.idle_since > self.grace:
            raise RunError(f"{problem} ({finished} of {self.total} configurations were "
                           f"done; nothing to run them for {self.grace:g} s); nothing was written")


class _DaskExecutor(Executor):
    """A :class:`concurrent.futures.Executor` on a dask.distributed ``Client``.

    It does what ``client.get_executor()`` (distributed's ``ClientExecutor``) does, with one
    difference: a chunk's outcome is what fetching it gave (its result, its exception, or its
    cancellation). ``ClientExecutor`` fetches the result and then reads the task's status, so a
    worker that leaves just after the fetch turns a good result into ``ValueError: too many
    values to unpack`` (distributed 2026.11; 1 run in 3 of the every-worker-leaves test). As
    there, a future stays pending until its task finishes (a lost result is recomputed, and
    waited for), ``cancel()`` of a pending future cancels its task on the cluster, and
    ``shutdown(wait=False)`` cancels every unfinished one.
    """

    def __init__(self, client):
        self.client, self.tasks = client, {}         # concurrent.futures Future -> Dask Future

    def submit(self, fn, /, *args, **kwargs):
        task = self.client.submit(fn, *args, pure=False, **kwargs)   # pure=False: never reused
        future = Future()
        self.tasks[future] = task
        future.add_done_callback(self._finished)
        self.client.loop.add_callback(self._deliver, task, future)
        return future

    def _finished(self, future) -> None:
        task = self.tasks.pop(future, None)
        if future.cancelled() and task is not None:
            with contextlib.suppress(Exception):    # (a closed client: nothing to cancel there)
                task.cancel()

    async def _deliver(self, task, future) -> None:
        """Fetch a task's outcome (Dask waits for a result being recomputed) into ``future``."""
        try:
            value = (await self.client.gather([task], asynchronous=True))[0]
        except CancelledError:
            if future.cancel():                       # wake wait(), as ClientExecutor does
                future.set_running_or_notify_cancel()
            return
        except BaseException as exc:                  # the chunk's own error, or KilledWorker
            if not future.done():
                future.set_exception(exc)
            return
        if not future.done():
            future.set_result(value)

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        if wait and not cancel_futures:
            concurrent.futures.wait(list(self.tasks))    # (the argument hides wait())
            return
        unfinished = list(self.tasks.values())
        self.tasks.clear()
        self.client.cancel(unfinished)


def _run_dask(tasks, client, bar, grace: float | None = None):
    """Chunks on a Dask distributed cluster through :class:`_DaskExecutor`, at most 2 per worker
    thread in flight.

    A worker that dies while running a chunk has it recomputed elsewhere; after Dask's
    ``allowed-failures`` the chunk's future raises ``KilledWorker``. A cluster left without
    workers (or a lost scheduler) fails nothing, its futures wait, which the Executor interface
    cannot tell: the cluster is watched while :func:`run_chunks` waits (the Dask-specific
    ``on_wait`` hook), and without any worker for ``grace`` seconds, or with the scheduler gone,
    the sweep ends with a :class:`RunError` (one line) instead of waiting for ever; on any early
    end the outstanding chunks are cancelled on the cluster."""
    from distributed import KilledWorker

    watch = _ClusterWatch(client, WORKER_GRACE if grace is None else grace, bar.total)
    window = max(2, 2 * _cluster_threads(client)[0])
    try:
        yield from run_chunks(_DaskExecutor(client), tasks, bar, window, watch.check)
    except (KilledWorker, CancelledError) as exc:
        raise RunError(f"the Dask cluster lost a chunk ({type(exc).__name__}: "
                       f"{_one_line(exc)}); nothing was written") from None


class ChunkRunner:
    """One executor for many rounds of chunks (an optimiser's generations): in this process
    (``workers`` 1), a process pool kept between rounds, or a Dask cluster, as :func:`run_sweep`
    runs them. Use as a context manager; :meth:`run` yields a round's chunk results.

    Parameters
    ----------
    workers : int
        Local processes [-] (1: in this process); not used with ``scheduler``.
    scheduler : str or dask.distributed.Client, optional
        A Dask distributed cluster's address (or client).
    scheduler_timeout : float
        Seconds to wait for the scheduler [s].
    """

    def __init__(self, workers: int = 1, scheduler=None, scheduler_timeout: float = 10.0):
        self.workers, self.client, self.owned, self.executor = max(1, int(workers)), None, False, None
        if scheduler is not None:
            self.client, self.owned = _connect(scheduler, scheduler_timeout)
            self.executor = _DaskExecutor(self.client)
        elif self.workers > 1:
            if _in_worker_import():
                raise RideComfortError("an optimisation was started while a worker imported "
                                       f"your script: {_GUARD_ADVICE}")
            self.executor = _process_pool(self.workers)
        else:
            self.executor = _InProcess()

    def run(self, tasks, bar):
        """The chunk results of ``tasks`` (:func:`evaluate_chunk`), in the order they finish.

        Parameters
        ----------
        tasks : iterable of dict
            The chunks' tasks.
        bar : tqdm
            Progress bar, advanced by configurations.
        """
        if self.client is not None:
            watch = _ClusterWatch(self.client, WORKER_GRACE, bar.total)
            window = max(2, 2 * _cluster_threads(self.client)[0])
            return run_chunks(self.executor, tasks, bar, window, watch.check, keep_open=True)
        window = 1 if self.workers <= 1 else 2 * self.workers
        return run_chunks(self.executor, tasks, bar, window, keep_open=True)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if isinstance(self.executor, ProcessPoolExecutor):
            (_stop_pool(self.executor) if exc[0] is not None
             else self.executor.shutdown(wait=True))
        if self.owned:
            self.client.close()
        return False


def run_sweep(spec: SweepSpec, *, workers: int | None = None, scheduler=None,
              progress: bool = True, scheduler_timeout: float = 10.0,
              max_evaluations: int | None = MAX_EVALUATIONS):
    """Evaluate a sweep and return its :class:`xarray.Dataset`.

    Parameters
    ----------
    spec : SweepSpec
        From :func:`load_spec` or :func:`parse_spec`.
    workers : int, optional
        Local processes (default: the cores available); not used with ``scheduler``.
    scheduler : str or dask.distributed.Client, optional
        Run the chunks on an existing Dask distributed cluster (``"tcp://HOST:PORT"``).
    progress : bool
        A tqdm progress bar on stderr.
    scheduler_timeout : float
        Seconds to wait for the scheduler [s].
    max_evaluations : int or None
        Refuse (:func:`check_size`, before any work) a sweep of more configurations x speeds
        than this; None for no limit. A sweep whose results cannot fit in memory is always
        refused.
    """
    from tqdm import tqdm

    n = spec.n_configurations
    n_chunks = -(-n // spec.chunk_size)
    processes = None if scheduler is not None else local_processes(workers, n_chunks)
    check_size(spec, max_evaluations, processes)
    client, owned = (None, False)
    if scheduler is not None:
        client, owned = _connect(scheduler, scheduler_timeout)
    try:
        unit = _unit_samples(spec)
        tasks = _tasks(spec, unit)
        with tqdm(total=n, unit="config", file=sys.stderr, disable=not progress,
                  desc="sweep", dynamic_ncols=True) as bar:
            results = (_run_dask(tasks, client, bar) if client is not None
                       else _run_local(tasks, processes, bar))
            try:
                return _assemble(spec, results, unit)
            except BaseException:
                bar.leave = False        # the bar is cleared: the error line stands alone
                raise
            finally:
                results.close()          # stops the workers now, wherever the error arose
    finally:
        if owned:
            client.close()


def _assemble(spec: SweepSpec, results, unit):
    """Collect chunk results into the Dataset (grid: parameter dimensions; random: sample)."""
    import xarray as xr

    n, ns, nr = spec.n_configurations, len(spec.speeds_kmh), len(spec.road_classes)
    metrics, applied, error, units, descriptions = None, {}, np.empty((n, ns)), {}, {}
    for res in results:
        if metrics is None:
            metrics = {k: np.empty((n, ns, nr)) for k in res["metrics"]}
            applied = {k: np.empty(n) for k in res["applied"]}
            units, descriptions = res["units"], res["descriptions"]
        sl = slice(res["start"], res["stop"])
        for k, v in res["metrics"].items():
            metrics[k][sl] = v
        for k, v in res["applied"].items():
            applied[k][sl] = v
        error[sl] = res["error"]
    if spec.design == "grid":
        shape, cdims = spec.grid_shape, tuple(d.name for d in spec.dimensions)
        coords = {d.name: (d.name, d.values, {"units": d.unit}) for d in spec.dimensions}
    else:
        shape, cdims = (n,), ("sample",)
        coords = {"sample": ("sample", np.arange(n))}
        points = design_points(spec, unit=unit)
        coords.update({d.name: ("sample", points[d.name], {"units": d.unit})
                       for d in spec.dimensions})
    coords["speed_kmh"] = ("speed_kmh", np.array(spec.speeds_kmh), {"units": "km/h"})
    coords["road_class"] = ("road_class", np.array(spec.road_classes, dtype=object),
                            {"long_name": "ISO 8608 road class (geometric-mean Gd(n0))"})
    for name, v in applied.items():
        coords[name] = (cdims, v.reshape(shape), {"units": vehicle_for(spec).specs[name].unit,
                                                  "long_name": "set by eq. 64-65"})
    dims = cdims + ("speed_kmh", "road_class")
    data = {k: (dims, v.reshape(shape + (ns, nr)),
                {"units": units[k], "description": descriptions[k]})
            for k, v in metrics.items()}
    data["quadrature_error"] = (cdims + ("speed_kmh",), error.reshape(shape + (ns,)),
                                {"units": "1", "description": "estimated relative quadrature "
                                 "error of the worst RMS value"})
    attrs = {"title": spec.title or "ridecomfort sweep", "design": spec.design,
             "configurations": n, "seed": spec.seed, "axle_positions": spec.axle_positions,
             "road_waviness": spec.road_waviness, "tol": spec.tol, "spec": spec.source,
             "gravity_stiffness": int(spec.gravity), "vehicle": spec.vehicle.name,
             "software": "ridecomfort"}
    if spec.vehicle.networks:
        attrs["networks"] = "; ".join(f"{k} = {v}" for k, v in spec.vehicle.networks)
    if spec.road_breaks:
        attrs["road_breaks_cycles_per_m"] = list(spec.road_breaks)
        attrs["road_waviness"] = list(spec.road_waviness)
    return xr.Dataset(data, coords=coords, attrs=attrs)


