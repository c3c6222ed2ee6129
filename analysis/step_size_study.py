"""Step-size study of the forward jump: rerun it at h = 2, 1, 0.5, 0.25 and 0.125 ms.

    python analysis/step_size_study.py --out runs/step_size [--scenario diagrams/jump_level.yaml]
        [--steps 0.002 0.001 0.0005] [--overwrite]

Prints and writes (metrics.json, step_size.png, report.html) the peak metrics at
each step and their relative change against the finest step. The issue's rule:
the scenario's default h must be within 5% of the finest, or the default changes.
The issue names 2, 1 and 0.5 ms; the two finer steps are there because the
jump's peaks still move below 0.5 ms (measured), so 0.5 ms is no reference.

It also measures how well posed the peaks are: the run at the default step is
repeated with the initial forward speed raised by 1 mm/s (0.04%). A change of
the peaks under that perturbation as large as the step-size changes means the
closed loop, not the integrator, sets them (saturated, switching commands), and
no step size can make them agree to 5%.
"""

import argparse
from pathlib import Path

from smors_drake.evaluation.metrics import run_metrics
from smors_drake.jobs.rundir import prepare_run_dir, write_metrics
from smors_drake.reports.html import write_figure_list, write_study_report
from smors_drake.scenario import load_scenario
from smors_drake.simulate import run

JUMP = Path(__file__).resolve().parents[1] / "diagrams" / "jump.yaml"
STEPS = (0.002, 0.001, 0.0005, 0.00025, 0.000125)
PERTURBATION_MPS = 1e-3
KEYS = ("peak_position_error_m", "peak_attitude_error_deg", "peak_position_error_m_contact",
        "peak_attitude_error_deg_contact", "pcc_residual_max_m", "propeller_energy_J")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True)
    parser.add_argument("--scenario", default=str(JUMP), help="jump scenario (default: diagrams/jump.yaml)")
    parser.add_argument("--steps", type=float, nargs="+", default=list(STEPS),
                        help="plant steps [s], coarsest first (default: 2, 1, 0.5, 0.25, 0.125 ms)")
    parser.add_argument("--overwrite", action="store_true")
    args = parser.parse_args()
    steps = tuple(sorted(args.steps, reverse=True))
    scenario = Path(args.scenario)
    out = prepare_run_dir(args.out, args.overwrite)
    default = load_scenario(scenario).time_step_s
    if default not in steps:
        raise SystemExit(f"{scenario}: its step {default} s is not one of the studied steps {steps}")

    def peaks(h, dv=0.0):
        loaded = load_scenario(scenario, time_step_s=h)
        v0 = loaded.scenario.initial.hub_velocity_mps
        loaded.scenario.initial.hub_velocity_mps = [v0[0] + dv, v0[1], v0[2]]
        result = run(loaded)
        if result.status != "ok":
            raise SystemExit(f"the jump at h = {h} s diverged: {result.error}")
        m = run_metrics(result)
        return {k: m[k] for k in KEYS} | {"realtime_factor": m["realtime_factor"]}

    rows = {h: peaks(h) for h in steps}
    perturbed = peaks(default, PERTURBATION_MPS)
    sensitivity = {k: abs(perturbed[k] - rows[default][k]) / abs(rows[default][k]) for k in KEYS}
    finest = rows[steps[-1]]
    change = {h: {k: abs(rows[h][k] - finest[k]) / abs(finest[k]) for k in KEYS} for h in steps}
    print(f"{'h [ms]':>7} " + " ".join(f"{k:>32}" for k in KEYS))
    for h in steps:
        print(f"{h * 1e3:7.2f} " + " ".join(f"{rows[h][k]:18.4g} ({100 * change[h][k]:6.2f}%)" for k in KEYS))
    print(f"{'+1 mm/s':>7} " + " ".join(f"{perturbed[k]:18.4g} ({100 * sensitivity[k]:6.2f}%)" for k in KEYS)
          + f"   <- h = {default * 1e3:g} ms, initial speed +{PERTURBATION_MPS:g} m/s, change against unperturbed")
    peak_keys = [k for k in KEYS if k.startswith("peak")]
    worst = max(change[default][k] for k in peak_keys)
    worst_sensitivity = max(sensitivity[k] for k in peak_keys)
    verdict = "within" if worst <= 0.05 else "NOT within"
    print(f"{scenario.name}: default h = {default * 1e3:g} ms: worst peak-metric change against h = "
          f"{steps[-1] * 1e3:g} ms is {100 * worst:.1f}% ({verdict} 5%); a {PERTURBATION_MPS * 1e3:g} mm/s "
          f"initial-speed change moves the peaks by up to {100 * worst_sensitivity:.1f}%")
    metrics = {
        "job": "study", "scenario": "step_size_study",
        "study_of": scenario.name,
        "status": "ok",
        "default_step_s": default,
        "perturbation_mps": PERTURBATION_MPS,
        "metrics_perturbed": perturbed,
        "relative_change_under_perturbation": sensitivity,
        "worst_peak_change_under_perturbation": worst_sensitivity,
        "steps_s": list(steps),
        "metrics_by_step": {str(h): rows[h] for h in steps},
        "relative_change_vs_finest": {str(h): change[h] for h in steps},
        "default_worst_peak_change": worst,
        "default_within_5_percent": bool(worst <= 0.05),
    }
    write_metrics(out, metrics)
    import matplotlib

    matplotlib.use("Agg")  # a batch script: files only
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    for k in peak_keys:
        ax.plot([h * 1e3 for h in steps], [100 * change[h][k] for h in steps], "o-", label=k)
    ax.axhline(5.0, color="red", ls=":", lw=2, zorder=3, label="5% rule")
    ax.axhline(100 * worst_sensitivity, color="gray", ls="--",
               label=f"largest peak change for +{PERTURBATION_MPS * 1e3:g} mm/s initial speed "
               f"(h = {default * 1e3:g} ms)")
    ax.set_xscale("log")
    ax.set_xticks([h * 1e3 for h in steps], [f"{h * 1e3:g}" for h in steps])
    ax.minorticks_off()
    ax.set_xlabel("plant step h [ms]")
    ax.set_ylabel(f"change against h = {steps[-1] * 1e3:g} ms [%]")
    ax.set_title(f"{scenario.name}: convergence of the peak metrics with the step", fontsize=9)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3, which="both")
    fig.tight_layout()
    fig.savefig(out / "step_size.png", dpi=110)
    plt.close(fig)
    (out / "scenario.yaml").write_text(scenario.read_text())
    write_figure_list(out, [(out / "step_size.png", "Change of each peak metric against the finest step, over "
                                                    "the plant step; dashed: the largest change under a 1 mm/s "
                                                    "change of the initial speed.")])
    write_study_report(out)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
