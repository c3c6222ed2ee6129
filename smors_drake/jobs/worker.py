"""What runs one point in a worker process: the point, its run, and the worker's set-up.

A point (``Point``) is a base scenario file plus command-line style overrides (``KEY=VALUE``);
``run_point`` runs it into its own run directory in this process and returns its row (its
metrics, the package version, its wall time). It is a pure function of the point: its results
do not depend on where or with how many workers it runs. The row is also written, last and
atomically, as the point's ``done.json`` (the marker ``jobs.points`` resumes by).

A worker process ignores Ctrl-C (the parent decides) and dies with its parent
(``worker_init``); it starts warm: ``warm_up_workers`` imports in the parent what every point
needs and loads the compiled controller, ``warm_up_by_a_run`` runs one tiny point, so forked
workers inherit both.

Linear algebra runs on one BLAS thread (``one_blas_thread``), in every point and in every command:
measured, OpenBLAS on two threads and on one gives a hover's sampled closed-loop eigenvalue that
differs in the 14th digit (0.99712673123642 against ...643), so a point recomputed on a worker with
another thread count (a Dask worker restarted by its nanny) did not reproduce its uninterrupted run
bit for bit. The matrices are small (tens of rows) and the points already run one per core.
"""

import dataclasses
import json
import signal
import sys
import time
import traceback
from pathlib import Path

from smors_drake.yaml_io import ParameterError

VERSION_KEY = "package_version"


@dataclasses.dataclass
class Point:
    """One scenario run of a study: ``scenario`` with ``overrides`` into ``out_dir/name``."""

    name: str  # its run directory below the study's points/ (may contain '/')
    scenario: str  # base scenario file
    overrides: list = dataclasses.field(default_factory=list)  # KEY=VALUE, as ``smors simulate --set``
    replay: bool = False
    weight: float = 1.0  # expected cost, for ordering (longest first)


def clashing_overrides(overrides, keys) -> list[tuple[str, str]]:
    """(override, key) for every KEY=VALUE of ``overrides`` that sets one of ``keys``, a part of one or a
    section holding one (e.g. ``reference.gravity_fraction`` and ``reference={...}``)."""
    out = []
    for item in overrides:
        given = str(item).split("=", 1)[0].strip()
        for key in keys:
            if given == key or given.startswith(key + ".") or key.startswith(given + "."):
                out.append((str(item), key))
                break
    return out


def package_version() -> str:
    """The installed smors-drake version (recorded with every point)."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("smors-drake")
    except PackageNotFoundError:
        return "unknown"


def point_dir(out: Path, point: Point) -> Path:
    """The run directory of ``point`` below ``out/points``."""
    return Path(out) / "points" / point.name


def load_point(point: Point):
    """The point's LoadedScenario (overrides applied and validated)."""
    from smors_drake.scenario import load_scenario

    return load_scenario(point.scenario, overrides=point.overrides)


def one_blas_thread():
    """A context in which numpy's and scipy's BLAS run on one thread, whatever the machine's core count
    or the environment (``OPENBLAS_NUM_THREADS``) say: a result does not depend on where it ran."""
    from threadpoolctl import threadpool_limits

    return threadpool_limits(limits=1, user_api="blas")


def run_point(point: Point, out: str) -> dict:
    """Run one point into its directory in this process; returns its row (metrics and hashes)."""
    with one_blas_thread():  # a remote Dask worker was not forked from a process that set it
        return _run_point(point, out)


def _run_point(point: Point, out: str) -> dict:
    from smors_drake.jobs.simulate import simulate_to_dir

    target = point_dir(Path(out), point)
    start = time.perf_counter()
    try:
        loaded = load_point(point)
        metrics = simulate_to_dir(loaded, target, overwrite=True, replay=point.replay, console=False)
        row = {"name": point.name, **{k: v for k, v in metrics.items() if k != "scenario_definition"},
               VERSION_KEY: package_version(), "wall_time_s": time.perf_counter() - start}
        tmp = target / "done.json.tmp"  # the completion marker, last and atomic (rename)
        tmp.write_text(json.dumps(row, sort_keys=True))
        tmp.replace(target / "done.json")
        return row
    except ParameterError as e:  # refused when built (e.g. no hover trim within the limits): judged, not failed
        target.mkdir(parents=True, exist_ok=True)
        (target / "refused.txt").write_text(str(e) + "\n")
        return {"name": point.name, "status": "refused", "error": str(e).splitlines()[0],
                "wall_time_s": time.perf_counter() - start}
    except Exception as e:  # a failed point is reported, the study goes on
        target.mkdir(parents=True, exist_ok=True)
        (target / "error.txt").write_text(traceback.format_exc())
        return {"name": point.name, "status": "failed", "error": f"{type(e).__name__}: {e}",
                "wall_time_s": time.perf_counter() - start}


def worker_init() -> None:
    """Workers ignore Ctrl-C (the parent stops them) and die with the parent (Linux)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if sys.platform.startswith("linux"):
        import ctypes

        try:
            ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
        except OSError:
            pass


def warm_up_workers() -> None:
    """Import in the parent what every point needs, so that forked workers inherit it."""
    import smors_drake.jobs.simulate  # noqa: F401
    import smors_drake.plots.jump  # noqa: F401
    import smors_drake.plots.run  # noqa: F401
    from smors_drake.compiled import cache

    cache.warm_up()


WARM_UP_SCENARIO = """name: warm_up
controller: !PaperController {allocation: bounded, gains: {arm_control: pfl}}
reference: !Setpoint {position_m: [0.0, 0.0, 1.0]}
initial: {hub_position_m: [0.0, 0.0, 1.0], start_at_hover_trim: true}
duration_s: 0.02
"""


_WARM = {"done": False}  # this process has run warm_up_by_a_run (a forked worker inherits it)


def warm_up_by_a_run() -> None:
    """One tiny closed-loop run with its report and replay in a temporary directory: what a point does the
    first time in a process (lazy imports, Meshcat, matplotlib's fonts, the trim's and the QP's first
    calls) is done once here, so each point forked from this process starts warm (measured: +0.7 s per
    point without it on a Dask worker)."""
    import logging
    import tempfile

    if _WARM["done"]:
        return
    root = logging.getLogger()
    handlers = list(root.handlers)
    with tempfile.TemporaryDirectory() as tmp:
        from smors_drake.variants.base import PLANTS

        for kind in (cls.__name__ for cls in PLANTS):  # every plant kind (the reduced one loads its compiled step)
            scenario = Path(tmp) / f"warm_up_{kind}.yaml"
            scenario.write_text(WARM_UP_SCENARIO + f"plant: {{kind: !{kind} {{}}}}\n")
            run_point(Point(f"warm_up_{kind}", str(scenario), replay=True), tmp)
    for handler in root.handlers[:]:  # pydrake's first log line configures the root logger: undo it here
        if handler not in handlers:
            root.removeHandler(handler)
    import gc

    gc.collect()  # the replay's Meshcat must die here, in the thread that made it, not in a forked child
    _WARM["done"] = True
