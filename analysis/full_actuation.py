"""Full actuation over arm configurations: rank and conditioning of the wrench allocation.

    python analysis/full_actuation.py --out runs/full_actuation

Writes full_actuation.png, metrics.json and report.html to the run directory.
"""

import argparse

import matplotlib
import numpy as np

matplotlib.use("Agg")  # a batch script: files only

from smors_drake.evaluation.actuation import (  # noqa: E402
    actuation_grid,
    singular_segment1_curvatures,
    wrench_allocation,
)
from smors_drake.jobs.rundir import prepare_run_dir, write_metrics  # noqa: E402
from smors_drake.model.reduced import ReducedPccModel  # noqa: E402
from smors_drake.params import load_vehicle  # noqa: E402
from smors_drake.plots.actuation import actuation_figure  # noqa: E402
from smors_drake.reports.html import write_figure_list, write_study_report  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True)
    parser.add_argument("--overwrite", action="store_true")
    args = parser.parse_args()
    out = prepare_run_dir(args.out, args.overwrite)
    params = load_vehicle()
    model = ReducedPccModel(params)
    q = np.linspace(-2.5, 2.5, 101)
    grid = actuation_grid(model, q, q)
    singular = singular_segment1_curvatures(model)
    rest = (params.soft_arm.segment1.rest_curvature_rad, params.soft_arm.segment2.rest_curvature_rad)
    actuation_figure(grid, out / "full_actuation.png", rest=rest, singular=singular)
    inside = np.abs(q) < min(abs(s) for s in singular) - 0.05 if singular else np.ones_like(q, bool)
    metrics = {
        "job": "study", "scenario": "full_actuation",
        "status": "ok",
        "grid_q_min_rad": float(q[0]),
        "grid_q_max_rad": float(q[-1]),
        "min_rank_on_grid": int(grid["rank"].min()),
        "singular_segment1_curvatures_rad": singular,
        "max_condition_number_inside_rad_band": float(grid["condition_number"][inside].max()),
        "condition_number_at_rest": float(np.linalg.cond(wrench_allocation(model, list(rest) * 3))),
    }
    write_metrics(out, metrics)
    (out / "scenario.yaml").write_text("# full actuation sweep of the default vehicle\n")
    write_figure_list(out, [(out / "full_actuation.png", "Condition number of the 6 x 6 wrench allocation over "
                                                         "the arm curvatures (all arms alike); red: det F = 0.")])
    write_study_report(out)
    print(f"singular segment-1 curvatures (all arms alike): {singular}")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
