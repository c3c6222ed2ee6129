"""Which spheres the soft arms cage, and with which tendon torque (issue #24, "Kinematics first").

    python analysis/caging_map.py --out runs/caging [--vehicle FILE]

Writes caging_map.json (the map's bands, the limits and the recommended object with its margins) and
caging_map.png (the map, and a side view of the arms closed around the recommended object) to DIR. The
criterion and the recommendation rule: ``smors_drake/evaluation/caging.py``; the result:
``analysis/README.md``.
"""

import argparse
import json
import math
from pathlib import Path

import matplotlib
import numpy as np

matplotlib.use("Agg")  # a batch script: files only

from smors_drake.evaluation.caging import cage, cage_profile, caging_study  # noqa: E402
from smors_drake.jobs.rundir import prepare_run_dir  # noqa: E402
from smors_drake.params import load_vehicle  # noqa: E402
from smors_drake.plots.caging import caging_figure  # noqa: E402


def _plain(x):
    """JSON-ready: numpy to Python, NaN to null."""
    if isinstance(x, dict):
        return {k: _plain(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_plain(v) for v in x]
    if isinstance(x, np.generic):
        x = x.item()
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True)
    parser.add_argument("--vehicle", default=None, help="vehicle file (default: the packaged default vehicle)")
    parser.add_argument("--overwrite", action="store_true")
    args = parser.parse_args()
    out = prepare_run_dir(args.out, args.overwrite)
    params = load_vehicle(args.vehicle)
    geom, grid, summary = caging_study(params)
    summary = {"vehicle": args.vehicle or "default"} | summary
    (out / "caging_map.json").write_text(json.dumps(_plain(summary), indent=1) + "\n")
    inside, beyond = summary["recommended_within_limits"], summary["recommended_beyond_tendon_limit"]

    def full(rec):  # the figure wants the CageResult back
        if rec is None:
            return None
        return rec | {"rest": cage(geom, cage_profile(geom, rec["tau_Nm"]), rec["radius_m"])}

    name = Path(args.vehicle).stem + " vehicle" if args.vehicle else "default vehicle"
    caging_figure(geom, grid, out / "caging_map.png", full(inside), full(inside or beyond), vehicle_name=name,
                  hover_tau_Nm=summary["hover_limit_tau_Nm"])
    for key in ("cageable_radius_m_within_limits", "cageable_radius_m_within_hover_and_full_actuation",
                "cageable_radius_m_within_full_actuation", "first_caging_tau_Nm", "hover_limit_tau_Nm"):
        print(f"{key}: {summary[key]}")
    for key, rec in (("within the limits", inside), ("with the tendon limit lifted", beyond)):
        if rec is None:
            print(f"recommended {key}: none (no sphere is caged there)")
        else:
            print(f"recommended {key}: R = {rec['radius_m']:.4f} m at tau = {rec['tau_Nm']:.3f} N m "
                  f"(interval {rec['tau_interval_Nm']}), depth {rec['rest']['depth_m']:.4f} m, "
                  f"R margin {rec['radius_margin_m']:.4f} m")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
