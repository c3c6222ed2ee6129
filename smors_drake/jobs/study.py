"""Studies: many runs of one base scenario, on one engine, into one table.

The study file (``jobs.study_definition``) names a base scenario, overrides and a design: a grid,
a Monte Carlo sample or a CMA-ES optimisation (``jobs.optimize``). Every point is a
``jobs.worker.Point``: its own run directory, resumable, judged (``jobs.points``).
``results.csv`` holds per point its keys, status and scalar metrics (``jobs.study_results``);
``report.html`` links every point (``reports.study``).
"""

import time
from pathlib import Path

from smors_drake.jobs.engines import ProcessPoolEngine
from smors_drake.jobs.optimize import run_optimization
from smors_drake.jobs.points import run_points
from smors_drake.jobs.rundir import definition_copy, write_metrics
from smors_drake.jobs.study_definition import CmaEs, load_study, study_points
from smors_drake.jobs.study_results import result_rows, study_metrics, write_results_csv
from smors_drake.reports.study import write_study_outputs


def run_study(study_file, out, engine=None, progress=None, recompute_changed: bool = False,
              overrides=()) -> dict:
    """Run (or resume) a study into ``out`` (``overrides`` after the file's): its points, results.csv,
    figures, metrics.json, report.html."""
    study = load_study(study_file, overrides)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "study.yaml").write_text(definition_copy(study.path, overrides))
    start = time.perf_counter()
    engine = engine or ProcessPoolEngine()
    try:
        if isinstance(study.design, CmaEs):
            points, rows, interrupted, extra = run_optimization(study, out, engine, progress, recompute_changed)
        else:
            points = study_points(study)
            rows, interrupted = run_points(points, out, progress=progress, recompute_changed=recompute_changed,
                                           engine=engine)
            extra = {}
    finally:
        engine.close()
    columns, table = result_rows(points, rows)
    write_results_csv(out, columns, table)
    metrics = study_metrics(study, points, table, interrupted, time.perf_counter() - start, engine) | extra
    write_metrics(out, metrics)
    write_study_outputs(out)
    return metrics
