"""Where the points of a study run: a local process pool (the default) or a Dask cluster.

Every engine runs ``jobs.points.run_point`` (a pure function of the point: its results do not
depend on the engine or the number of workers), hands each finished row to a callback, and
on Ctrl-C stops its workers and returns ``interrupted``. Workers import pydrake and load the
compiled controller once, before their first point.

* ``ProcessPoolEngine(workers)``: forked local processes (no service to start).
* ``DaskEngine(address=...)``: an existing ``distributed`` cluster (``dask scheduler`` and
  ``dask worker`` on other hosts); the workers need smors-drake installed and the study's
  files and output directory at the same paths (a shared file system).
* ``DaskEngine(local_workers=N)``: a ``distributed.LocalCluster`` of N single-threaded worker
  processes on this machine, for a try.
"""

import multiprocessing
import signal
import time

from smors_drake.jobs.points import _worker_init, run_point, warm_up_workers
from smors_drake.yaml_io import ParameterError


class ProcessPoolEngine:
    """A local pool of forked worker processes (they inherit the parent's imports)."""

    name = "process pool"

    def __init__(self, workers: int | None = None):
        import os

        self.workers = max(1, workers or os.cpu_count() or 1)

    def describe(self, n_todo: int) -> str:
        return f"{min(self.workers, max(n_todo, 1))} local worker process(es)"

    def close(self) -> None:
        """Nothing to release: each ``run`` makes and shuts down its own pool."""

    def run(self, todo, out: str, done) -> bool:
        from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

        warm_up_workers()
        pool = ProcessPoolExecutor(max_workers=min(self.workers, len(todo)), initializer=_worker_init,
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


def run_point_isolated(point, out: str) -> dict:
    """``run_point`` in a child forked from this (warmed-up) worker, the row sent back through a pipe.

    Dask runs tasks in a thread beside the worker's event loop; measured: one run in two of a study whose
    points linearise the controller (pydrake scalar conversion of Python systems) failed there with a
    Context-System mismatch, never in a process of its own. Each point in its own forked child (as the
    process pool's workers are) costs a fork (~10 ms) and leaves the worker untouched.
    """
    import os
    import pickle

    read, write = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: one thread, the worker's imports and compiled controller inherited
        code = 0
        try:
            os.close(read)
            _worker_init()
            data = pickle.dumps(run_point(point, out))
        except BaseException as e:  # noqa: BLE001 -- reported to the parent, never raised in a forked child
            data = pickle.dumps({"name": point.name, "status": "failed", "error": f"{type(e).__name__}: {e}"})
            code = 1
        with os.fdopen(write, "wb") as f:
            f.write(data)
        os._exit(code)
    os.close(write)
    with os.fdopen(read, "rb") as f:
        data = f.read()
    os.waitpid(pid, 0)
    if not data:
        return {"name": point.name, "status": "failed", "error": "the point's process died without a result"}
    return pickle.loads(data)


def _dask_worker_setup() -> str:
    """Run once on every Dask worker: ignore Ctrl-C from the terminal (the client decides), import
    pydrake and load the compiled controller."""
    try:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    except ValueError:  # not the main thread of the worker process
        pass
    warm_up_workers()
    return "ready"


class DaskEngine:
    """Points as tasks on a Dask ``distributed`` cluster (an address, or a LocalCluster of N workers)."""

    name = "dask"

    def __init__(self, address: str | None = None, local_workers: int | None = None):
        try:
            import distributed  # noqa: F401
        except ImportError:
            raise ParameterError("--scheduler / --dask-local need Dask: pip install -e '.[dask]'") from None
        if (address is None) == (local_workers is None):
            raise ParameterError("DaskEngine: give a scheduler address or a number of local workers")
        self.address, self.local_workers = address, local_workers
        self.client = self.cluster = None

    def describe(self, n_todo: int) -> str:
        return (f"a Dask LocalCluster of {self.local_workers} worker(s)" if self.address is None
                else f"the Dask cluster at {self.address}")

    def _connect(self):
        import logging

        from distributed import Client, LocalCluster

        if self.address is None:
            self.cluster = LocalCluster(n_workers=self.local_workers, threads_per_worker=1, processes=True,
                                        dashboard_address=None, silence_logs=logging.ERROR)
            self.client = Client(self.cluster)
        else:
            try:
                self.client = Client(self.address, timeout=20)
            except OSError as e:
                raise ParameterError(f"--scheduler {self.address}: cannot connect ({e})") from None
        self.client.run(_dask_worker_setup)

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
