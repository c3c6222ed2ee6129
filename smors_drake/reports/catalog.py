"""What each metric of a run means: its group, unit and a one-line meaning, for the reports.

A metric the catalogue does not know is still shown (under "other"), so a new metric is never
hidden; ``tests/test_reports.py`` checks that every metric a run writes is catalogued.
"""

import html
import math

GROUPS = ("run", "tracking", "contact and impulse", "energy and actuation", "model fidelity", "controller",
          "reference", "linearisation", "study or sweep", "other")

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
    # a study's and a sweep's own metrics.json (smors study, smors sweep energy)
    "study": ("study or sweep", "", "the study's name"),
    "sweep": ("study or sweep", "", "the sweep's name"),
    "description": ("study or sweep", "", "what the study asks"),
    "design": ("study or sweep", "", "the design's kind: Grid, MonteCarlo or CmaEs"),
    "keys": ("study or sweep", "", "the keys the design sets, per point"),
    "base_scenario": ("study or sweep", "", "the scenario every point is built on"),
    "overrides": ("study or sweep", "", "KEY=VALUE applied to every point (the file's, then --set)"),
    "engine": ("study or sweep", "", "where the points ran"),
    "points": ("study or sweep", "", "points of the design"),
    "points_finished": ("study or sweep", "", "points with a result (run now or resumed)"),
    "points_run_now": ("study or sweep", "", "points this invocation ran (the others resumed)"),
    "points_wall_time_sum_s": ("study or sweep", "s", "the points' wall times added up (over all workers)"),
    "statuses": ("study or sweep", "", "how many points ended how"),
    "success_rate": ("study or sweep", "", "fraction of the finished points that are ok"),
    "gait_scenarios": ("study or sweep", "", "the scenario of each gait"),
    "gaits": ("study or sweep", "", "per gait: its points, how they ended, the energy at full gravity and its "
                                    "largest rise between neighbours, its worst errors"),
    "paper_energy_normalized_at_gamma1": ("study or sweep", "", "the paper's Fig. 4 at full gravity (~0.70)"),
    "vehicle": ("study or sweep", "", "the vehicle's numbers the report cites"),
    "authority": ("study or sweep", "", "per gait: what the paper's velocity-aligned attitude asks at take-off "
                                        "(landing pitch; the forward accelerations the thrusts can give, none if "
                                        "they cannot balance the weight there; the pitches at which the vehicle "
                                        "can hold its speed, none if no pitch within +-40 deg can)"),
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


def _scalar_html(value) -> str:
    if isinstance(value, float) and not math.isfinite(value):
        return "none" if math.isnan(value) else html.escape(_text(value))
    return "none" if value is None else html.escape(_text(value))


def _has_unit(value) -> bool:  # a number or a short list of numbers (not none, a text or a table)
    if isinstance(value, list | tuple):
        return bool(value) and all(isinstance(v, int | float) and not isinstance(v, bool) for v in value)
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


def _is_scalar(value) -> bool:
    return not isinstance(value, dict | list | tuple)


def value_html(value) -> str:
    """A metric's value for a table cell: a number or a short list as text, a flat mapping as a sentence
    ("ok: 3; lost_tracking: 1"), anything nested as a table of its own (rows: keys or items); NaN and None
    as "none" (the metric's meaning says when it has none)."""
    if _is_scalar(value):
        return _scalar_html(value)
    if isinstance(value, dict):
        if len(value) <= 6 and all(_is_scalar(v) or (isinstance(v, list | tuple) and len(v) <= 3 and
                                                      all(_is_scalar(x) for x in v)) for v in value.values()):
            return "; ".join(f"{html.escape(str(k))}: {value_html(v)}" for k, v in value.items())
        rows = "".join(f"<tr><td>{html.escape(str(k))}</td><td>{value_html(v)}</td></tr>" for k, v in value.items())
        return f"<table class='nested'>{rows}</table>"
    if all(_is_scalar(v) for v in value):
        shown = [_scalar_html(v) for v in value[:12]]
        return "[" + ", ".join(shown) + (f", ... ({len(value)} in all)" if len(value) > 12 else "") + "]"
    rows = "".join("<tr>" + ("".join(f"<td>{_scalar_html(x)}</td>" for x in v) if isinstance(v, list | tuple)
                             and all(_is_scalar(x) for x in v) else f"<td>{value_html(v)}</td>") + "</tr>"
                   for v in value)
    return f"<table class='nested'>{rows}</table>"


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
            f"<tr><td><code>{html.escape(k)}</code></td><td>{value_html(metrics[k])}"
            f"{' ' + html.escape(u) if u and _has_unit(metrics[k]) else ''}"
            "</td>"
            f"<td>{html.escape(m)}</td></tr>" for k, u, m in rows)
        out.append(f"<h3>{html.escape(group.capitalize())}</h3><table class='metrics'><tr><th>quantity</th>"
                   f"<th>value</th><th>meaning</th></tr>{body}</table>")
    return "".join(out)
