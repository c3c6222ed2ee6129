"""Convergence of a jump scenario in the plant step and in the tip-pad mesh.

    python analysis/step_size_study.py --out runs/convergence [--scenario diagrams/jump.yaml]
        [--steps 0.002 0.001 0.0005 0.00025 0.000125] [--tip-meshes 0.0075 0.00375 0.001875]
        [--set KEY=VALUE ...] [--overwrite]

Step study: the scenario at every step h. Each metric is compared with the run at h/4 (the
issue's rule: the default step is converged when every metric is within 5% of its value at
a quarter of the step, the energy within 2%). The metrics: peak and RMS position and
attitude errors, the forward speed lost per landing (mean over the landings) and the
propeller energy.

Mesh study (``--tip-meshes``): the scenario at its default step with each tip-pad mesh
resolution, compared with the finest mesh by the same rule; and the finest mesh at h/4.

It also measures how well posed the metrics are: the run at the default step is repeated
with the initial forward speed raised by 1 mm/s (0.04%). A change under that perturbation
as large as the step-size changes means the closed loop, not the integrator, sets them.

Writes metrics.json, convergence.png, report.html. Exit status 0 when the default step (and
the default mesh, when studied) passes the rule, 3 when not; a run that is not ok at any step
stops the study with a message (status 1).
"""

import argparse
import sys
from pathlib import Path

from smors_drake.evaluation.convergence import RULE, convergence_metrics, failures, relative_change
from smors_drake.jobs.convergence import run_at_step
from smors_drake.jobs.rundir import prepare_run_dir, write_metrics
from smors_drake.reports.html import write_figure_list, write_study_report
from smors_drake.scenario import load_scenario

JUMP = Path(__file__).resolve().parents[1] / "diagrams" / "jump.yaml"
STEPS = (0.002, 0.001, 0.0005, 0.00025, 0.000125)
PERTURBATION_MPS = 1e-3
MESH_KEY = "vehicle.contact.tip_mesh_resolution_m"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True)
    parser.add_argument("--scenario", default=str(JUMP), help="jump scenario (default: diagrams/jump.yaml)")
    parser.add_argument("--steps", type=float, nargs="*", default=list(STEPS),
                        help="plant steps [s] (default: 2, 1, 0.5, 0.25, 0.125 ms)")
    parser.add_argument("--tip-meshes", type=float, nargs="*", default=[],
                        help="tip-pad mesh resolutions [m] for the mesh study at the default step (default: none)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="scenario or vehicle override for every run, e.g. vehicle_file=... (repeatable)")
    parser.add_argument("--overwrite", action="store_true")
    args = parser.parse_args()
    scenario = Path(args.scenario)
    base = load_scenario(scenario, overrides=args.set)
    if args.tip_meshes and base.scenario.plant.kind.name == "reduced":
        raise SystemExit(f"{scenario}: --tip-meshes with plant.kind: !ReducedCoordinates: it has no tip mesh "
                         "(its spheres are integrated in closed form), so every mesh would give the same run")
    out = prepare_run_dir(args.out, args.overwrite)
    default = base.time_step_s
    default_mesh = base.params.contact.tip_mesh_resolution_m
    steps = tuple(sorted(set(args.steps) | {default, default / 4}, reverse=True))

    def metrics(h, mesh=None, dv=0.0):
        overrides = list(args.set) + ([f"{MESH_KEY}={mesh}"] if mesh is not None else [])
        result = run_at_step(scenario, h, overrides, forward_speed_offset_mps=dv)
        label = f"h = {h * 1e3:g} ms" + (f", tip mesh {mesh * 1e3:g} mm" if mesh is not None else "")
        if result.status != "ok":
            raise SystemExit(f"{scenario}: the run at {label} is {result.status}: {result.error}")
        print(f"  ran {label}: {result.wall_time_s:.1f} s", flush=True)
        return convergence_metrics(result)

    print(f"{scenario.name}: step study over {[h * 1e3 for h in steps]} ms", flush=True)
    rows = {h: metrics(h) for h in steps}
    step_change = {h: relative_change(rows[h], rows[h / 4]) for h in rows if h / 4 in rows}
    perturbed = metrics(default, dv=PERTURBATION_MPS)
    sensitivity = relative_change(perturbed, rows[default])
    keys = list(RULE)
    print(f"{'h [ms]':>8} " + " ".join(f"{k:>28}" for k in keys) + "   (change vs h/4), speed")
    for h in sorted(rows, reverse=True):
        ch = step_change.get(h)
        print(f"{h * 1e3:8.4g} " + " ".join(
            f"{rows[h][k]:18.4g}" + (f" ({100 * ch[k]:5.1f}%)" if ch else " " * 9) for k in keys)
            + f"   {rows[h]['realtime_factor']:.2f}x real time")
    print(f"{'+1 mm/s':>8} " + " ".join(f"{perturbed[k]:18.4g} ({100 * sensitivity[k]:5.1f}%)" for k in keys)
          + f"   <- h = {default * 1e3:g} ms, initial speed +{PERTURBATION_MPS:g} m/s, change against unperturbed")
    step_failures = failures(rows[default], rows[default / 4])
    step_ok = not step_failures
    worst = max(step_change[default][k] / RULE[k] for k in keys)
    print(f"{scenario.name}: default h = {default * 1e3:g} ms against h/4: "
          + ", ".join(f"{k} {100 * step_change[default][k]:.1f}%" for k in keys)
          + f" -> {'converged' if step_ok else 'NOT converged: ' + '; '.join(step_failures)} (rule: 5%, energy 2%)")

    mesh_rows, mesh_change, mesh_ok, fine_step_change = {}, {}, None, {}
    if args.tip_meshes:
        meshes = sorted(set(args.tip_meshes) | {default_mesh}, reverse=True)
        print(f"mesh study at h = {default * 1e3:g} ms over {[m * 1e3 for m in meshes]} mm", flush=True)
        mesh_rows = {m: rows[default] if m == default_mesh else metrics(default, mesh=m) for m in meshes}
        finest = meshes[-1]
        mesh_rows_fine_step = metrics(default / 4, mesh=finest)
        mesh_change = {m: relative_change(mesh_rows[m], mesh_rows[finest]) for m in meshes}
        fine_step_change = relative_change(mesh_rows[finest], mesh_rows_fine_step)
        for m in meshes:
            print(f"{m * 1e3:6.4g} mm " + " ".join(f"{mesh_rows[m][k]:12.4g} ({100 * mesh_change[m][k]:5.1f}%)"
                                                   for k in keys) + f"  RTF {mesh_rows[m]['realtime_factor']:.2f}")
        print("finest mesh, h/4: " + " ".join(f"{mesh_rows_fine_step[k]:12.4g} ({100 * fine_step_change[k]:5.1f}%)"
                                               for k in keys))
        mesh_failures = failures(mesh_rows[default_mesh], mesh_rows[finest])
        mesh_ok = not mesh_failures
        print(f"default tip mesh {default_mesh * 1e3:g} mm against {finest * 1e3:g} mm: "
              f"{'converged' if mesh_ok else 'NOT converged: ' + '; '.join(mesh_failures)}")

    converged = step_ok and mesh_ok is not False  # the default step, and the default mesh if studied
    write_metrics(out, {
        "job": "study", "scenario": "convergence_study", "study_of": scenario.name,
        "status": "ok" if converged else "not_converged",
        "overrides": list(args.set), "rule": RULE,
        "default_step_s": default, "default_tip_mesh_m": default_mesh,
        "metrics_by_step": {str(h): rows[h] for h in sorted(rows, reverse=True)},
        "relative_change_vs_quarter_step": {str(h): c for h, c in step_change.items()},
        "default_step_converged": step_ok, "default_worst_change_over_tolerance": worst,
        "perturbation_mps": PERTURBATION_MPS, "metrics_perturbed": perturbed,
        "relative_change_under_perturbation": sensitivity,
        "metrics_by_tip_mesh": {str(m): r for m, r in mesh_rows.items()},
        "relative_change_vs_finest_mesh": {str(m): c for m, c in mesh_change.items()},
        "finest_mesh_relative_change_vs_quarter_step": fine_step_change,
        "default_tip_mesh_converged": mesh_ok,
    })
    _figure(out, scenario.name, default, step_change, sensitivity, default_mesh, mesh_change)
    (out / "scenario.yaml").write_text(scenario.read_text())
    write_study_report(out)
    print(f"wrote {out}")
    sys.exit(0 if converged else 3)


def _panel(ax, changes: dict, default, label: str, xlabel: str, ylabel: str, title: str) -> None:
    """Relative change [%] of each rule metric over x (steps or meshes [m], drawn in ms or mm), with the
    rule's tolerances and the default marked."""
    xs = sorted(changes, reverse=True)
    for k in RULE:
        ax.plot([x * 1e3 for x in xs], [100 * changes[x][k] for x in xs], "o-", label=k)
    ax.axhline(5.0, color="red", ls=":", lw=2, label="rule: 5% (energy 2%)")
    ax.axhline(2.0, color="red", ls=":", lw=1)
    ax.axvline(default * 1e3, color="k", lw=0.8, ls="--", label=label)
    ax.set_xscale("log")
    ax.set_xticks([x * 1e3 for x in xs], [f"{x * 1e3:g}" for x in xs])
    ax.minorticks_off()
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3, which="both")


def _figure(out, name, default, step_change, sensitivity, default_mesh, mesh_change):
    import matplotlib

    matplotlib.use("Agg")  # a batch script: files only
    import matplotlib.pyplot as plt

    panels = 2 if mesh_change else 1
    fig, axes = plt.subplots(1, panels, figsize=(6.5 * panels, 4.2), squeeze=False)
    ax = axes[0, 0]
    _panel(ax, step_change, default, f"default h = {default * 1e3:g} ms", "plant step h [ms]",
           "change against the run at h/4 [%]", f"{name}: convergence in the plant step")
    worst_sens = 100 * max(sensitivity.values())
    ax.axhline(worst_sens, color="gray", ls="--", label=f"largest change for +1 mm/s initial speed ({worst_sens:.1f}%)")
    ax.legend(fontsize=6)
    caption = ("Relative change of each metric of the rule against the run at a quarter of the step, over the "
               "plant step; red: the rule's tolerances; dashed grey: the largest change under a 1 mm/s change of "
               "the initial speed.")
    if mesh_change:
        finest = min(mesh_change)
        _panel(axes[0, 1], mesh_change, default_mesh, f"default {default_mesh * 1e3:g} mm",
               "tip-pad mesh resolution [mm]", f"change against {finest * 1e3:g} mm [%]",
               f"convergence in the tip mesh at h = {default * 1e3:g} ms")
        axes[0, 1].legend(fontsize=6)
        caption += " Right: the same against the finest tip-pad mesh, at the default step."
    fig.tight_layout()
    fig.savefig(out / "convergence.png", dpi=110)
    plt.close(fig)
    write_figure_list(out, [(out / "convergence.png", caption)])


if __name__ == "__main__":
    main()
