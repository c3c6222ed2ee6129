"""Forward-acceleration authority of the pitched vehicle: why the paper's attitude costs tracking.

    python analysis/jump_authority.py --out runs/jump_authority [--overwrite]

For each hub pitch, the interval of forward accelerations the six thrusts can give the
vehicle at rest (quasi-static, arms at the hover trim, zero angular acceleration;
``analysis.actuation.forward_acceleration_range``), in hover (a_z = 0) and in the jump's
30%-gravity flight (a_z = -0.3 g). Marks the pitch that the paper's velocity-aligned
attitude asks for at touch-down and take-off in diagrams/jump.yaml. Writes
jump_authority.png, metrics.json and report.html.
"""

import argparse
import math

import numpy as np

from smors_drake.control.trajectories import DeformableBall
from smors_drake.evaluation.actuation import forward_acceleration_range
from smors_drake.jobs.rundir import prepare_run_dir, write_metrics
from smors_drake.model.reduced import ReducedPccModel
from smors_drake.model.trim import solve_hover_trim
from smors_drake.reports.html import write_figure_list, write_study_report
from smors_drake.scenario import load_scenario

JUMP = "diagrams/jump.yaml"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True)
    parser.add_argument("--overwrite", action="store_true")
    args = parser.parse_args()
    out = prepare_run_dir(args.out, args.overwrite)
    loaded = load_scenario(JUMP)
    params = loaded.params
    model = ReducedPccModel(params, gravity_mps2=loaded.scenario.plant.gravity_mps2)
    trim = solve_hover_trim(params, [0, 0, 1], [1, 0, 0, 0], model=model)
    r = params.rotor
    ball = DeformableBall(loaded.scenario.reference, loaded.scenario.plant.gravity_mps2)
    landing_pitch_deg = math.degrees(math.atan2(ball.impact_speed(), ball.c.forward_speed_mps))
    flight_az = -ball.g
    pitches = np.linspace(-35.0, 35.0, 141)
    ranges = {}
    for name, a_z in (("hover", 0.0), ("flight", flight_az)):
        ranges[name] = np.array([forward_acceleration_range(model, trim.state.q_arms, math.radians(p), a_z,
                                                            r.thrust_min_N, r.thrust_max_N) for p in pitches])
    # pitch > 0 is nose-down (R_y): the paper's attitude at touch-down; nose-up (< 0) at take-off
    at = {}
    for label, p in (("takeoff_nose_up", -landing_pitch_deg), ("touchdown_nose_down", landing_pitch_deg)):
        lo, hi = forward_acceleration_range(model, trim.state.q_arms, math.radians(p), flight_az,
                                            r.thrust_min_N, r.thrust_max_N)
        at[label] = {"pitch_deg": p, "a_x_min_mps2": lo, "a_x_max_mps2": hi}
    zero_feasible = ranges["flight"][:, 0] <= 0.0
    zero_feasible &= ranges["flight"][:, 1] >= 0.0
    metrics = {
        "job": "study", "scenario": "jump_authority",
        "status": "ok",
        "landing_pitch_deg": landing_pitch_deg,
        "flight_vertical_acceleration_mps2": flight_az,
        "at_landing_pitch": at,
        "flight_pitch_band_holding_speed_deg": [float(pitches[zero_feasible].min()),
                                                float(pitches[zero_feasible].max())],
    }
    write_metrics(out, metrics)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 4.8))
    for name, color in (("hover", "tab:gray"), ("flight", "tab:blue")):
        lo, hi = ranges[name][:, 0], ranges[name][:, 1]
        label = "hover (a_z = 0)" if name == "hover" else f"30% g flight (a_z = {flight_az:.2f} m/s^2)"
        ax.fill_between(pitches, lo, hi, color=color, alpha=0.25 if name == "flight" else 0.15, label=label)
        ax.plot(pitches, lo, color=color, lw=1)
        ax.plot(pitches, hi, color=color, lw=1)
    ax.axhline(0.0, color="k", lw=0.8)
    for p, text in ((-landing_pitch_deg, "take-off\n(nose up)"), (landing_pitch_deg, "touch-down\n(nose down)")):
        ax.axvline(p, color="red", ls="--", lw=1)
        ax.text(p, ax.get_ylim()[1] * 0.85, text, color="red", ha="center", fontsize=8)
    ax.set_xlabel("hub pitch [deg] (positive: nose down, R_y)")
    ax.set_ylabel("feasible forward acceleration a_x [m/s^2]")
    tilt = math.degrees(r.tilt_rad)
    ax.set_title(f"Forward-acceleration authority of the pitched vehicle at rest ({tilt:.0f} deg rotor tilt, "
                 f"thrusts {r.thrust_min_N:g}-{r.thrust_max_N:g} N)\nred: the paper's velocity-aligned pitch "
                 "at the jump's touch-down and take-off", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    fig.savefig(out / "jump_authority.png", dpi=110)
    plt.close(fig)
    (out / "scenario.yaml").write_text(f"# forward-acceleration authority over the pitch, vehicle of {JUMP}\n")
    write_figure_list(out, [(out / "jump_authority.png", "Feasible forward accelerations of the pitched vehicle "
                                                         "at rest, in hover and in the jump's flight; red: the "
                                                         "paper's pitch at touch-down and take-off.")])
    write_study_report(out)
    t, d = at["takeoff_nose_up"], at["touchdown_nose_down"]
    print(f"paper attitude at the jump's landings: +-{landing_pitch_deg:.1f} deg")
    print(f"  take-off (nose up):    feasible a_x in [{t['a_x_min_mps2']:.2f}, {t['a_x_max_mps2']:.2f}] m/s^2")
    print(f"  touch-down (nose down): feasible a_x in [{d['a_x_min_mps2']:.2f}, {d['a_x_max_mps2']:.2f}] m/s^2")
    print(f"  in 30% g flight the speed can be held for pitches in {metrics['flight_pitch_band_holding_speed_deg']}")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
