"""Run many scenario points, each in its own run directory: resumable, parallel, interruptible.

A point (``jobs.worker.Point``) is a base scenario file plus command-line style overrides
(``KEY=VALUE``); it is a pure function of them, so its results do not depend on where or with
how many workers it runs. ``run_points`` runs the missing points on an engine
(``jobs.engines``; default a local process pool whose workers fork after the parent imported
pydrake and loaded the compiled controller, so each point pays no imports), longest first,
and returns one row of metrics per point.

* **Done** means the point's ``done.json`` exists: written atomically (rename) after every
  other file, with the point's metrics (``parameter_hash`` among them: the fingerprint of its
  loaded scenario, ``yaml_io.scenario_fingerprint``) and the package version. A rerun keeps
  done points and runs the rest; a done point whose inputs changed is refused, naming what
  changed (or recomputed with ``recompute_changed``).
* **Ctrl-C**: the first SIGINT cancels the queued points, stops the workers and returns the
  finished rows with ``interrupted`` set; a second one exits at once. Workers ignore SIGINT
  (the parent decides) and die with the parent (PR_SET_PDEATHSIG), so none outlives it.
"""

import json
import sys
import time
from pathlib import Path

from smors_drake.jobs.engines import Engine, ProcessPoolEngine
from smors_drake.jobs.worker import VERSION_KEY, Point, load_point, package_version, point_dir
from smors_drake.yaml_io import ParameterError


class PointsChanged(ParameterError):
    """Resuming would mix points computed from different inputs."""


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


def finished(out: Path, point: Point) -> dict | None:
    """The row of a point whose done.json exists, else None. A done.json that is not a row (cut short or
    corrupted on the disk: it is written atomically, so never by a crash here) is said in one line, and the
    point is run again."""
    done = point_dir(out, point) / "done.json"
    if not done.is_file():
        return None
    try:
        row = json.loads(done.read_text())
    except (ValueError, UnicodeDecodeError) as e:
        row = e
    if not isinstance(row, dict) or row.get("name") != point.name:
        why = f"not valid JSON ({row})" if isinstance(row, Exception) else "not this point's row"
        print(f"smors: {done} is {why}: the point is run again", file=sys.stderr)
        return None
    return row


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


def run_points(points: list[Point], out, workers: int | None = None, progress=None,
               recompute_changed: bool = False, on_row=None, engine: Engine | None = None) -> tuple[list[dict], bool]:
    """Run (or resume) ``points`` into ``out/points``; returns (rows in the points' order, interrupted).

    ``engine`` (``jobs.engines``) runs the missing points: default a local process pool of ``workers``; it
    counts every row it hands back (``Engine.record``: a study's report compares them with its wall time)."""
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
            engine.record(row)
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
