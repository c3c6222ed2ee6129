"""Self-contained HTML reports of run directories and Meshcat replays.

``write_report_for(run_dir)`` rewrites the report of any run directory, chosen by the
``job`` that wrote it (recorded in its metrics.json).
"""

import json
from pathlib import Path


def _writers():
    from smors_drake.reports.html import write_run_report, write_study_report
    from smors_drake.reports.linearization import write_linearization_report
    from smors_drake.reports.study import write_design_study_report
    from smors_drake.reports.sweep import write_sweep_report

    return {"simulate": write_run_report, "linearize": write_linearization_report, "sweep": write_sweep_report,
            "study": write_study_report, "design_study": write_design_study_report}


def write_report_for(run_dir) -> Path:
    """Rewrite ``run_dir/report.html`` with the writer of the job that made the directory."""
    run_dir = Path(run_dir)
    job = json.loads((run_dir / "metrics.json").read_text()).get("job", "simulate")
    writers = _writers()
    if job not in writers:
        raise ValueError(f"{run_dir}: metrics.json names an unknown job {job!r}; known: {', '.join(writers)}")
    return writers[job](run_dir)
