"""What each metric of a run means: its group, unit and a one-line meaning, for the reports.

A metric the catalogue does not know is still shown (under "other"), so a new metric is never
hidden; ``tests/test_reports.py`` checks that every metric a run writes is catalogued.
"""

import html

GROUPS = ("run", "tracking", "contact and impulse", "energy and actuation", "model fidelity", "controller",
          "reference", "linearisation", "other")

# key: (group, unit, meaning)
METRICS = {
    "status": ("run", "", "how the run ended: ok, lost_tracking, ground_strike, diverged, interrupted"),
    "error": ("run", "", "why it ended early, with the time"),
    "failure_time_s": ("run", "s", "when a limit was first met"),
    "sim_time_s": ("run", "s", "simulated time reached"),
    "duration_s": ("run", "s", "simulated time asked for"),
    "wall_time_s": ("run", "s", "wall-clock time of the simulation"),
    "realtime_factor": ("run", "", "simulated seconds per wall-clock second"),
    "plant_kind": ("run", "", "the simulated plant: multibody (the augmented chain, SAP, meshed hydroelastic tips) or "
                   "reduced (12 PCC coordinates, the tips' spheres in closed form; no manifold residual to report)"),
    "integration_step_s": ("run", "s", "the dynamics' integration step: the plant step, or the reduced plant's "
                           "substep"),
    "time_step_s": ("run", "s", "the discrete plant's step h"),
    "log_period_s": ("run", "s", "sample period of the written logs (metrics use every plant step)"),
    "arm_model": ("run", "", "soft (pcc) or rigid arms"),
    "scenario": ("run", "", "scenario name"),
    "parameter_hash": ("run", "", "hash of the effective scenario and vehicle"),
    "warnings": ("run", "", "what the run noticed but did not judge as failure"),
    "comparisons": ("run", "", "the runs the scenario's compare_with named: each one's folder and headline numbers"),
    "peak_position_error_m": ("tracking", "m", "largest |p_d - p| over the run"),
    "peak_attitude_error_deg": ("tracking", "deg", "largest rotation angle between R_d and R over the run"),
    "peak_position_error_m_contact": ("tracking", "m", "largest position error while a tip touches the ground"),
    "peak_attitude_error_deg_contact": ("tracking", "deg", "largest attitude error while a tip touches the ground"),
    "peak_position_error_m_flight": ("tracking", "m", "largest position error in the air"),
    "peak_attitude_error_deg_flight": ("tracking", "deg", "largest attitude error in the air"),
    "final_position_error_m": ("tracking", "m", "position error at the end"),
    "final_attitude_error_deg": ("tracking", "deg", "attitude error at the end"),
    "distance_travelled_m": ("tracking", "m", "horizontal distance the hub moved"),
    "hub_height_final_m": ("tracking", "m", "hub height at the end"),
    "hub_height_min_m": ("tracking", "m", "lowest hub height"),
    "hub_height_range_last_0p5s_m": ("tracking", "m", "hub height range over the last 0.5 s (settling)"),
    "hub_clearance_min_m": ("contact and impulse", "m", "lowest point of the hub above the ground (< 0: strike)"),
    "rotor_clearance_min_m": ("contact and impulse", "m", "lowest point of any rotor disc above the ground"),
    "contact_time_fraction": ("contact and impulse", "", "share of the run with a tip on the ground"),
    "contact_intervals_s": ("contact and impulse", "s", "when any tip touched the ground"),
    "first_touch_order": ("contact and impulse", "", "soft arms in the order they first touched"),
    "landing_touch_order": ("contact and impulse", "", "per landing, the soft arms in the order their tips touched"),
    "landing_back_arms_first": ("contact and impulse", "", "per landing, whether both back arms (the two not along "
                                "the hub's horizontal velocity) touched before the front arm"),
    "back_arms_first_fraction": ("contact and impulse", "", "fraction of landings on which both back arms touched "
                                 "before the front arm (the paper's Fig. 3: all of them)"),
    "first_touch_time_s": ("contact and impulse", "s", "first touch per soft arm"),
    "weight_impulse_Ns": ("contact and impulse", "N s", "the weight's impulse M g T"),
    "ground_vertical_impulse_Ns": ("contact and impulse", "N s", "vertical impulse of the ground on the tips"),
    "rotor_vertical_impulse_Ns": ("contact and impulse", "N s", "vertical impulse of the rotors"),
    "rotor_vertical_impulse_contact_Ns": ("contact and impulse", "N s", "rotors' vertical impulse in contact"),
    "rotor_vertical_impulse_flight_Ns": ("contact and impulse", "N s", "rotors' vertical impulse in the air"),
    "ground_impulse_share": ("contact and impulse", "", "ground's share of M g T (a bouncing ball: its gravity "
                             "fraction)"),
    "rotor_impulse_share": ("contact and impulse", "", "rotors' share of M g T"),
    "rotor_impulse_contact_share": ("contact and impulse", "", "rotors' share of M g T, in contact"),
    "rotor_impulse_flight_share": ("contact and impulse", "", "rotors' share of M g T, in the air"),
    "propeller_energy_J": ("energy and actuation", "J", "rotor energy by momentum theory (the headline measure)"),
    "electrical_energy_J": ("energy and actuation", "J", "electrical energy of a DC motor model"),
    "thrust_impulse_Ns": ("energy and actuation", "N s", "sum of the thrusts over time"),
    "thrust_min_N": ("energy and actuation", "N", "smallest applied thrust"),
    "thrust_max_N": ("energy and actuation", "N", "largest applied thrust"),
    "tendon_torque_max_abs_Nm": ("energy and actuation", "N m", "largest commanded tendon torque"),
    "commands_at_limits_fraction": ("energy and actuation", "", "share of steps with an input at its limit"),
    "commands_outside_limits_fraction": ("energy and actuation", "", "share of steps whose command the actuators "
                                         "saturated"),
    "pcc_residual_max_m": ("model fidelity", "m", "largest distance of a segment from the PCC manifold (chord)"),
    "coupler_residual_max_rad": ("model fidelity", "rad", "largest |theta_1 - theta_4| of a segment"),
    "curvature_final_rad": ("model fidelity", "rad", "segment curvatures at the end"),
    "hover_closed_loop_max_real_1ps": ("controller", "1/s", "the controller linearised at hover: largest real "
                                       "part (> 0: unstable)"),
    "hover_sampled_max_abs_eigenvalue": ("controller", "", "the same, sampled at the controller period (> 1: "
                                         "unstable)"),
    "hover_linearization": ("controller", "", "why the hover linearisation is not available"),
    "controller_kind": ("controller", "", "the controller variant"),
    "reference_kind": ("reference", "", "the reference variant"),
    "gravity_fraction": ("reference", "", "the bouncing ball's gravity fraction"),
    "reference_distance_m": ("reference", "m", "the ball's forward distance over the run"),
    "paper_fig3_error_ratio": ("tracking", "", "the larger of peak |e_p| / 0.09 m and peak e_R / 8 deg over the "
                               "whole run: at most 1 meets the paper's Fig. 3 (its peaks, which occur in contact)"),
    "energy_per_hover_energy": ("energy and actuation", "", "rotor energy over that of hovering for as long: the "
                                "paper's Fig. 4 ratio from one run (pure forward flight costs the hover power)"),
    "reference_contact_intervals_s": ("reference", "s", "when the ball is in contact"),
    "paper_attitude_authority": ("reference", "", "forward-acceleration authority at the paper's landing pitch"),
    "vehicle_summary": ("reference", "", "the vehicle's numbers the report cites"),
    "trim_residual": ("linearisation", "", "largest residual of the hover trim's equations"),
    "n_states": ("linearisation", "", "states of the minimal linear model"),
    "max_real_open_loop": ("linearisation", "1/s", "largest real part of the open-loop poles"),
    "max_real_closed_loop": ("linearisation", "1/s", "largest real part with the paper's controller (< 0: stable)"),
    "max_real_lqr": ("linearisation", "1/s", "largest real part with an LQR on the same model"),
    "max_abs_z_sampled": ("linearisation", "", "largest |z| of the closed loop sampled at the period (< 1: stable)"),
    "control_period_s": ("linearisation", "s", "the controller's sampling period"),
    "controllability_rank": ("linearisation", "", "rank of the controllability matrix"),
    "uncontrollable_eigenvalues": ("linearisation", "1/s", "eigenvalues the inputs cannot move"),
    "gramian_1s_condition_number": ("linearisation", "", "condition number of the 1 s controllability Gramian"),
    "allocation_condition_number": ("linearisation", "", "condition number of the 9 x 9 allocation at hover"),
    "linearize_time_s": ("linearisation", "s", "wall time of the linearisation"),
    "closed_loop_modes": ("linearisation", "1/s", "closed-loop eigenvalues and their dominant states (the table "
                          "above)"),
    "settings_used": ("linearisation", "", "the scenario settings the linearisation used"),
    "settings_not_used": ("linearisation", "", "the scenario settings it did not use, and why"),
    "sweep_max_real_closed_loop_max": ("linearisation", "1/s", "least stable point of the curvature x tilt sweep"),
}


def _text(value) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, dict):
        return "; ".join(f"{k}: {_text(v)}" for k, v in value.items())
    if isinstance(value, list):
        if len(value) > 12:
            return ", ".join(_text(v) for v in value[:12]) + f", ... ({len(value)} in all)"
        return "[" + ", ".join(_text(v) for v in value) + "]"
    return "" if value is None else str(value)


def grouped_tables(metrics: dict, skip=("scenario_definition", "job", "comparisons")) -> str:
    """The metrics as one table per group: quantity, value [unit], meaning."""
    groups = {g: [] for g in GROUPS}
    for key in sorted(metrics):
        if key in skip:
            continue
        group, unit, meaning = METRICS.get(key, ("other", "", ""))
        groups[group].append((key, unit, meaning))
    out = []
    for group, rows in groups.items():
        if not rows:
            continue
        body = "".join(
            f"<tr><td><code>{html.escape(k)}</code></td><td>{html.escape(_text(metrics[k]))}"
            f"{' ' + html.escape(u) if u and metrics[k] is not None and not isinstance(metrics[k], str | dict) else ''}"
            "</td>"
            f"<td>{html.escape(m)}</td></tr>" for k, u, m in rows)
        out.append(f"<h3>{html.escape(group.capitalize())}</h3><table><tr><th>quantity</th><th>value</th>"
                   f"<th>meaning</th></tr>{body}</table>")
    return "".join(out)
