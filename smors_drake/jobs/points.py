"""Run many scenario points, each in its own run directory: resumable, parallel, interruptible.

A point is a base scenario file plus command-line style overrides (``KEY=VALUE``); it is a
pure function of them, so its results do not depend on where or with how many workers it
runs. ``run_points`` runs the missing points on a local process pool (workers forked after
the parent imported pydrake and loaded the compiled controller, so each point pays no
imports), longest first, and returns one row of metrics per point.

* **Done** means the point's ``done.json`` exists: written atomically (rename) after every
  other file, with the point's metrics (``parameter_hash`` among them: the fingerprint of its
  loaded scenario, ``yaml_io.scenario_fingerprint``) and the package version. A rerun keeps
  done points and runs the rest; a done point whose inputs changed is refused, naming what
  changed (or recomputed with ``recompute_changed``).
* **Ctrl-C**: the first SIGINT cancels the queued points, stops the workers and returns the
  finished rows with ``interrupted`` set; a second one exits at once. Workers ignore SIGINT
  (the parent decides) and die with the parent (PR_SET_PDEATHSIG), so none outlives it.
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


class PointsChanged(ParameterError):
    """Resuming would mix points computed from different inputs."""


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


FINGERPRINT_KEY = "parameter_hash"  # the point's metrics hold the fingerprint of its loaded scenario


def changed_inputs(done: dict, loaded, directory: Path) -> list[str]:
    """What differs between a finished point (its done.json row ``done``, its run directory) and the same
    point loaded now: "scenario", "vehicle" (told apart by the directory's vehicle.yaml) and the package
    version; [] when the point's result still holds."""
    from smors_drake.jobs.simulate import stored_vehicle_text
    from smors_drake.yaml_io import fingerprint_digest, fingerprint_texts

    what = []
    scenario_text, vehicle_text = fingerprint_texts(loaded)
    if done.get(FINGERPRINT_KEY) != fingerprint_digest(scenario_text, vehicle_text):
        stored = stored_vehicle_text(directory)
        if stored is None:
            what.append("scenario or vehicle")
        else:
            if done.get(FINGERPRINT_KEY) != fingerprint_digest(scenario_text, stored):
                what.append("scenario")
            if stored != vehicle_text:
                what.append("vehicle")
    if done.get(VERSION_KEY) != package_version():
        what.append(VERSION_KEY)
    return what


def run_point(point: Point, out: str) -> dict:
    """Run one point into its directory in this process; returns its row (metrics and hashes)."""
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


def finished(out: Path, point: Point) -> dict | None:
    """The row of a point whose done.json exists, else None."""
    done = point_dir(out, point) / "done.json"
    return json.loads(done.read_text()) if done.is_file() else None


def finished_pairs(points: list[Point], rows: list[dict]) -> list[tuple[Point, dict]]:
    """(point, its row) for every point that has a row, in the points' order."""
    by_name = {r["name"]: r for r in rows}
    return [(p, by_name[p.name]) for p in points if p.name in by_name]


def check_resume(out: Path, points: list[Point], recompute_changed: bool) -> tuple[dict, list[Point]]:
    """(rows of the done points whose inputs are unchanged, points to run). Changed done points
    are refused (PointsChanged naming what changed) unless ``recompute_changed``."""
    rows, todo, changed = {}, [], []
    for point in points:
        done = finished(out, point)
        if done is None:
            todo.append(point)
            continue
        what = changed_inputs(done, load_point(point), point_dir(out, point))
        if what:
            changed.append(f"{point.name} ({', '.join(what)})")
            todo.append(point)
        else:
            rows[point.name] = done | {"resumed": True}
    if changed and not recompute_changed:
        raise PointsChanged(
            f"{out}: {len(changed)} finished point(s) were computed from other inputs: {'; '.join(changed[:4])}"
            + (" ..." if len(changed) > 4 else "") + "; pass --overwrite to recompute them, or choose another --out")
    return rows, todo


def _worker_init() -> None:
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
    from smors_drake.control import compiled_law

    compiled_law.warm_up()


def run_points(points: list[Point], out, workers: int | None = None, progress=None,
               recompute_changed: bool = False, on_row=None, engine=None) -> tuple[list[dict], bool]:
    """Run (or resume) ``points`` into ``out/points``; returns (rows in the points' order, interrupted).

    ``engine`` (``jobs.engines``) runs the missing points: default a local process pool of ``workers``."""
    from smors_drake.jobs.engines import ProcessPoolEngine

    progress = progress or sys.stderr
    out = Path(out)
    rows, todo = check_resume(out, points, recompute_changed)
    engine = engine or ProcessPoolEngine(workers)
    print(f"{len(rows)} of {len(points)} points already done, {len(todo)} to run on {engine.describe(len(todo))}",
          file=progress)
    interrupted = False
    if todo:
        start = time.perf_counter()
        n_pending = [len(todo)]

        def done(row):
            rows[row["name"]] = row
            n_pending[0] -= 1
            # what the engine ran in this invocation (a study's report compares it with its wall time)
            engine.points_run = getattr(engine, "points_run", 0) + 1
            engine.points_wall_s = getattr(engine, "points_wall_s", 0.0) + float(row.get("wall_time_s") or 0.0)
            if on_row is not None:
                on_row(row)
            _report_progress(progress, row, len(rows), len(points), start, n_pending[0])

        interrupted = engine.run(sorted(todo, key=lambda p: -p.weight), str(out), done)
        if interrupted:
            # A point a worker finished (done.json written) while the workers were being stopped has not
            # reached ``done``: read it from its directory, so the table holds every finished point.
            for point in todo:
                row = finished(out, point) if point.name not in rows else None
                if row is not None:
                    rows[point.name] = row
            print(f"interrupted: stopped the workers; {len(rows)} of {len(points)} points finished", file=progress)
    return [rows[p.name] for p in points if p.name in rows], interrupted


def _report_progress(stream, row, n_done, n_total, start, n_pending) -> None:
    elapsed = time.perf_counter() - start
    rate = elapsed / max(n_done, 1)
    bar = "#" * int(30 * n_done / n_total)
    eta = f", ~{rate * n_pending:.0f} s left" if n_pending else ""
    note = f"  {row['error']}" if row.get("status") != "ok" and row.get("error") else ""
    print(f"[{bar:<30}] {n_done}/{n_total}  {row['name']}  {row.get('status')}  ({row.get('wall_time_s', 0):.1f} s"
          f"{eta}){note}", file=stream)
