"""Where the points of a study run: a local process pool (the default) or a Dask cluster.

Every engine is an ``Engine``: it runs ``jobs.worker.run_point`` (a pure function of the point:
its results do not depend on the engine or the number of workers), hands each finished row to a
callback, and on Ctrl-C stops its workers and returns ``interrupted``. Workers import pydrake
and load the compiled controller once, before their first point. An engine counts what it ran
(``points_run``, ``points_wall_s``: ``jobs.points.run_points`` records every row it hands back),
for a study's report.

* ``ProcessPoolEngine(workers)``: forked local processes (no service to start).
* ``DaskEngine(address=...)``: an existing ``distributed`` cluster (``dask scheduler`` and
  ``dask worker`` on other hosts); the workers need smors-drake installed and the study's
  files and output directory at the same paths (a shared file system).
* ``DaskEngine(local_workers=N)``: a ``distributed.LocalCluster`` of N single-threaded worker
  processes on this machine, for a try.
"""

import abc
import multiprocessing
import signal
import time

from smors_drake.jobs.worker import run_point, warm_up_by_a_run, warm_up_workers, worker_init
from smors_drake.yaml_io import ParameterError


class Engine(abc.ABC):
    """Where the points of a study run; it counts the points it ran over its life (a study's generations)."""

    name = "engine"

    def __init__(self):
        self.points_run = 0  # points finished on this engine (handed to ``done``)
        self.points_wall_s = 0.0  # the sum of their own wall times [s]

    def record(self, row: dict) -> None:
        """Count one finished point (its row, as handed to ``done``)."""
        self.points_run += 1
        self.points_wall_s += float(row.get("wall_time_s") or 0.0)

    @abc.abstractmethod
    def describe(self, n_todo: int) -> str:
        """Where ``n_todo`` points will run, for the progress line and the report."""

    @abc.abstractmethod
    def run(self, todo, out: str, done) -> bool:
        """Run the points ``todo`` into ``out``, calling ``done(row)`` for each finished one; returns True when
        interrupted (Ctrl-C: the workers are stopped, the points not finished are lost)."""

    @abc.abstractmethod
    def close(self) -> None:
        """Release what the engine holds (a cluster, a client)."""


class ProcessPoolEngine(Engine):
    """A local pool of forked worker processes (they inherit the parent's imports)."""

    name = "process pool"

    def __init__(self, workers: int | None = None):
        import os

        super().__init__()
        self.workers = max(1, workers or os.cpu_count() or 1)

    def describe(self, n_todo: int) -> str:
        return f"{min(self.workers, max(n_todo, 1))} local worker process(es)"

    def close(self) -> None:
        """Nothing to release: each ``run`` makes and shuts down its own pool."""

    def run(self, todo, out: str, done) -> bool:
        from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

        warm_up_workers()
        if len(todo) > 1:  # the workers fork from a warm parent (a no-op once this process is warm)
            warm_up_by_a_run()
        pool = ProcessPoolExecutor(max_workers=min(self.workers, len(todo)), initializer=worker_init,
                                   mp_context=multiprocessing.get_context("fork"))
        pending = {pool.submit(run_point, p, out): p for p in todo}
        try:
            while pending:
                finished, _ = wait(pending, return_when=FIRST_COMPLETED)
                for fut in finished:
                    pending.pop(fut)
                    done(fut.result())
            pool.shutdown(wait=True)
            return False
        except KeyboardInterrupt:
            signal.signal(signal.SIGINT, signal.SIG_DFL)  # a second Ctrl-C exits at once
            for proc in list(getattr(pool, "_processes", {}).values()):
                if proc.is_alive():
                    proc.terminate()
            pool.shutdown(wait=True, cancel_futures=True)
            signal.signal(signal.SIGINT, signal.default_int_handler)
            return True


class _PointProcess:
    """A child forked once from this (warmed-up) process that runs points sent to it through a pipe, one at a
    time, in its main thread (Dask's worker processes are daemonic: multiprocessing may not start one)."""

    def __init__(self):
        import os
        import pickle

        to_child_r, to_child_w = os.pipe()
        to_parent_r, to_parent_w = os.pipe()
        pid = os.fork()
        if pid == 0:  # the child: one thread, the worker's imports and compiled controller inherited
            try:
                os.close(to_child_w)
                os.close(to_parent_r)
                worker_init()
                with os.fdopen(to_child_r, "rb") as inp, os.fdopen(to_parent_w, "wb") as outp:
                    while True:
                        try:
                            point, out = pickle.load(inp)
                        except EOFError:  # the worker closed the pipe
                            break
                        try:
                            row = run_point(point, out)
                        except BaseException as e:  # noqa: BLE001 -- reported, never raised in a forked child
                            row = {"name": point.name, "status": "failed", "error": f"{type(e).__name__}: {e}"}
                        pickle.dump(row, outp)
                        outp.flush()
            finally:
                os._exit(0)
        os.close(to_child_r)
        os.close(to_parent_w)
        self.pid = pid
        self.send, self.receive = os.fdopen(to_child_w, "wb"), os.fdopen(to_parent_r, "rb")

    def run(self, point, out: str) -> dict:
        import pickle

        pickle.dump((point, out), self.send)
        self.send.flush()
        return pickle.load(self.receive)  # EOFError if the child died

    def close(self) -> None:
        import os

        for f in (self.send, self.receive):
            try:
                f.close()
            except OSError:
                pass
        try:
            os.waitpid(self.pid, 0)
        except ChildProcessError:
            pass


_ISOLATED = {"process": None}  # this Dask worker's point process


def run_point_isolated(point, out: str) -> dict:
    """``run_point`` in a process of its own, forked once from this (warmed-up) worker and kept.

    Dask runs tasks in a thread beside the worker's event loop; measured: one run in two of a study whose
    points linearise the controller (pydrake scalar conversion of Python systems) failed there with a
    Context-System mismatch, never in a process of its own. A fork per point (tried first) cost ~0.5 s
    per point (copy-on-write faults and the teardown of a large process); the kept child pays that once.
    If the child dies (a crash in a point), the point is tried once more in a new child, then reported
    failed.
    """
    for _attempt in range(2):
        if _ISOLATED["process"] is None:
            _ISOLATED["process"] = _PointProcess()
        try:
            return _ISOLATED["process"].run(point, out)
        except (EOFError, BrokenPipeError, OSError):
            _ISOLATED["process"].close()
            _ISOLATED["process"] = None
    return {"name": point.name, "status": "failed", "error": "the point's process died without a result (twice)"}


def _dask_worker_setup() -> str:
    """Run once on every Dask worker: ignore Ctrl-C from the terminal (the client decides), import
    pydrake, load the compiled controller and warm up by one tiny run."""
    try:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    except ValueError:  # not the main thread of the worker process
        pass
    warm_up_workers()
    warm_up_by_a_run()
    return "ready"


def _worker_setup_plugin():
    """``_dask_worker_setup`` as a Dask worker plugin: it runs on every worker, also on one that joins
    later (a worker its nanny restarted after it died, measured by a SIGKILL in tests/test_trust.py);
    ``client.run`` reaches only the workers of the moment. (Defined here: Dask is an optional extra.)"""
    from distributed.diagnostics.plugin import WorkerPlugin

    class WorkerSetup(WorkerPlugin):
        name = "smors-worker-setup"
        idempotent = True

        def setup(self, worker) -> None:
            _dask_worker_setup()

    return WorkerSetup()


class DaskEngine(Engine):
    """Points as tasks on a Dask ``distributed`` cluster (an address, or a LocalCluster of N workers)."""

    name = "dask"

    def __init__(self, address: str | None = None, local_workers: int | None = None):
        try:
            import distributed  # noqa: F401
        except ImportError:
            raise ParameterError("--scheduler / --dask-local need Dask: pip install -e '.[dask]'") from None
        if (address is None) == (local_workers is None):
            raise ParameterError("DaskEngine: give a scheduler address or a number of local workers")
        super().__init__()
        self.address, self.local_workers = address, local_workers
        self.client = self.cluster = None
        self.setup_s = 0.0  # the wall time of connecting (and starting a LocalCluster) [s]

    def describe(self, n_todo: int) -> str:
        return (f"a Dask LocalCluster of {self.local_workers} worker(s)" if self.address is None
                else f"the Dask cluster at {self.address}")

    def _connect(self):
        import logging

        from distributed import Client, LocalCluster

        if self.address is None:
            # The local workers fork from this process once it is warm (as the process pool's do): measured,
            # the cluster's start fell from ~5 s (spawned workers each import pydrake and warm up) to ~2 s,
            # with identical results. (Forking first failed: the warm-up's Meshcat, collected later in a
            # worker's thread, aborted it; warm_up_by_a_run now collects it in its own thread.)
            import dask

            warm_up_workers()
            warm_up_by_a_run()
            with dask.config.set({"distributed.worker.multiprocessing-method": "fork"}):
                self.cluster = LocalCluster(n_workers=self.local_workers, threads_per_worker=1, processes=True,
                                            dashboard_address=None, silence_logs=logging.ERROR)
            self.client = Client(self.cluster)
        else:
            try:
                self.client = Client(self.address, timeout=20)
            except OSError as e:
                raise ParameterError(f"--scheduler {self.address}: cannot connect ({e})") from None
        self.client.register_plugin(_worker_setup_plugin())

    def close(self) -> None:
        for thing in (self.client, self.cluster):
            if thing is not None:
                try:
                    thing.close()
                except Exception:  # noqa: BLE001 -- closing after Ctrl-C or a lost worker: best effort
                    pass
        self.client = self.cluster = None

    def run(self, todo, out: str, done) -> bool:
        from distributed import as_completed

        if self.client is None:  # connected once, kept over the runs of a study (its generations)
            start = time.perf_counter()
            self._connect()
            self.setup_s = time.perf_counter() - start
        stamp = time.time_ns()  # task keys unique over the runs of a study on one client
        futures = [self.client.submit(run_point_isolated, p, out, pure=False, key=f"smors-point-{p.name}-{stamp}",
                                      priority=len(todo) - k) for k, p in enumerate(todo)]
        try:
            for fut in as_completed(futures):
                done(fut.result())
            return False
        except KeyboardInterrupt:
            signal.signal(signal.SIGINT, signal.SIG_DFL)  # a second Ctrl-C exits at once
            try:
                self.client.cancel(futures, force=True)
            except Exception:  # noqa: BLE001 -- the cluster may already be going down
                pass
            self.close()
            signal.signal(signal.SIGINT, signal.default_int_handler)
            return True


def engine_from_args(workers=None, scheduler=None, dask_local=None):
    """The engine the command-line flags ask for (at most one of --scheduler and --dask-local)."""
    if scheduler and dask_local:
        raise ParameterError("give at most one of --scheduler and --dask-local")
    if scheduler:
        return DaskEngine(address=scheduler)
    if dask_local:
        return DaskEngine(local_workers=dask_local)
    return ProcessPoolEngine(workers)
