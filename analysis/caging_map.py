"""Which spheres the soft arms cage, and with which tendon torque (issue #24, "Kinematics first").

    python analysis/caging_map.py --out runs/caging [--vehicle FILE] [--loaded [--grasp-vehicle FILE]]

Writes caging_map.json (the map's bands, the limits and the recommended object with its margins) and
caging_map.png (the map, and a side view of the arms closed around the recommended object) to DIR. The
criterion and the recommendation rule: ``smors_drake/evaluation/caging.py``; the result:
``analysis/README.md``.

``--loaded`` also writes the loaded map (``smors_drake/evaluation/loaded_caging.py``: the shapes of the hover
trim, with the object's weight on the arms and the tip depth held) of the grasp vehicle and then of
``--vehicle`` at the grasp vehicle's recommended mass: loaded_caging_map.json and loaded_caging_map.png.
"""

import argparse
import json
import math
from pathlib import Path

import matplotlib
import numpy as np

matplotlib.use("Agg")  # a batch script: files only

from smors_drake.evaluation.caging import cage, cage_profile, caging_study  # noqa: E402
from smors_drake.evaluation.loaded_caging import held_trim, loaded_study  # noqa: E402
from smors_drake.jobs.rundir import prepare_run_dir  # noqa: E402
from smors_drake.params import load_vehicle  # noqa: E402
from smors_drake.plots.caging import caging_figure, loaded_caging_figure  # noqa: E402

GRASP_VEHICLE = Path(__file__).resolve().parents[1] / "diagrams" / "vehicles" / "grasp.yaml"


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
    parser.add_argument("--loaded", action="store_true", help="also the loaded map (hover trim, object weight)")
    parser.add_argument("--grasp-vehicle", default=str(GRASP_VEHICLE), help="the candidate grasp vehicle")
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
    if args.loaded:
        loaded_maps(out, args.vehicle, args.grasp_vehicle)
    print(f"wrote {out}")


def loaded_maps(out: Path, vehicle: str | None, grasp_vehicle: str) -> None:
    """The loaded map of the grasp vehicle (its recommended object and mass), then of ``vehicle`` with that
    mass; loaded_caging_map.json and .png."""
    panels, summaries, mass = [], {}, None
    for name, file in (("grasp vehicle", grasp_vehicle), ("default vehicle" if vehicle is None else Path(vehicle).stem,
                                                            vehicle)):
        params = load_vehicle(file)
        geom, weightless, loaded, summary = loaded_study(params, mass_kg=mass)
        rec = summary["recommended"]
        if mass is None:
            mass = summary["mass_kg"]
        rest = None
        if rec is not None:
            trim0 = weightless["curve"]["trims"][list(weightless["tau_Nm"]).index(rec["hover_tau_Nm"])]
            rest = held_trim(loaded_model(loaded), geom, trim0, rec["radius_m"], rec["mass_kg"]).cage
        summaries[name] = {"vehicle": file or "default"} | summary
        panels.append({"name": name, "geom": geom, "weightless": weightless, "loaded": loaded, "rec": rec,
                       "rest": rest, "thrust_max_N": params.rotor.thrust_max_N})
        print(f"{name}: fold {summary['fold']}, held radii without weight {summary['held_radius_m_without_weight']}"
              f", with {summary['mass_kg']:.3f} kg {summary['held_radius_m_with_weight']}")
        print(f"  recommended: {json.dumps(_plain(rec))}")
    (out / "loaded_caging_map.json").write_text(json.dumps(_plain(summaries), indent=1) + "\n")
    loaded_caging_figure(out / "loaded_caging_map.png", panels)


def loaded_model(grid):
    """The model whose trims a loaded map holds (the hover curve's first trim was solved on it)."""
    return grid["model"]


if __name__ == "__main__":
    main()
