"""Metrics of a run, computed from its per-plant-step series (``evaluation.series``).

``run_metrics`` gives what every run's metrics.json holds: how it ended, the plant (PCC
residuals, heights), and for a commanded vehicle the commands, tracking, the rotors'
energy under three measures and the vertical impulse split between rotors and ground;
ground contact of the tips; the scenario; and what its variant parts add
(``variants.base.Variant.metrics``). Every integral is a sum over plant steps, every peak a
maximum over them, so no metric depends on ``log_period_s``.
"""

import numpy as np

from smors_drake.evaluation.series import segment_residuals
from smors_drake.model.plant import SmorsPlantHandles
from smors_drake.so3 import rotations_from_quaternions
from smors_drake.yaml_io import scenario_fingerprint, scenario_yaml


def hub_position(handles: SmorsPlantHandles, states: np.ndarray) -> np.ndarray:
    """(N, 3) hub position p_WB [m] from logged plant states."""
    fq = handles.floating_joint.position_start()
    return states[:, fq + 4 : fq + 7]


def hub_rotations(handles: SmorsPlantHandles, states: np.ndarray) -> np.ndarray:
    """(N, 3, 3) R_WB from the logged quaternions."""
    fq = handles.floating_joint.position_start()
    return rotations_from_quaternions(states[:, fq : fq + 4])


def segment_series(handles: SmorsPlantHandles, states: np.ndarray) -> dict:
    """Per-segment curvature, chord and coupler residuals (N, 6) of logged states (``series.segment_residuals``)."""
    return segment_residuals(handles, states)


def tracking_errors(result) -> dict:
    """Position error norm [m] and attitude error angle [deg] at every plant step (with ``time_s``)."""
    s = result.series
    return {k: s[k] for k in ("time_s", "position_error_m", "attitude_error_deg")}


def _steps(result) -> int:
    """Plant steps the series covers: its samples but the last (each sample's inputs act over its step)."""
    return max(len(result.series["time_s"]) - 1, 0)


def step_sum(result, key: str, mask=None):
    """sum_k x_k h over the run's plant steps (``mask``: only the steps where it is True) [x s];
    a float for a scalar series, an array per column otherwise."""
    n = _steps(result)
    values = np.asarray(result.series[key])[:n]
    if mask is not None:
        values = values[np.asarray(mask)[:n]]
    total = np.sum(values, axis=0) * result.loaded.time_step_s
    return float(total) if np.ndim(total) == 0 else total


def rotor_power_W(result) -> np.ndarray:
    """Total aerodynamic power [W] at every plant step (momentum theory, ``systems.rotors.hover_power_W``)."""
    return result.series["power_W"]


def propeller_energy_J(result) -> float:
    """The rotors' energy over the run under momentum theory [J] (the headline measure)."""
    return step_sum(result, "power_W")


def passive_metrics(result) -> dict:
    """How the run ended, the plant's heights and PCC residuals (every run)."""
    handles = result.built.handles
    s = result.series
    p = s["hub_position_m"]
    t = s["time_s"]
    m = {
        "scenario": result.loaded.scenario.name,
        "status": result.status,
        "error": result.error,
        "failure_time_s": result.failure_time_s,
        "arm_model": handles.arm_model,
        "sim_time_s": result.sim_time_s,
        "time_step_s": result.built.time_step_s,
        "plant_kind": result.loaded.scenario.plant.kind.name,
        "integration_step_s": result.loaded.scenario.plant.integration_step_s,
        "log_period_s": result.loaded.log_period_s,
        "wall_time_s": result.wall_time_s,
        "realtime_factor": result.realtime_factor,
        "hub_height_final_m": float(p[-1, 2]),
        "hub_height_min_m": float(p[:, 2].min()),
        "hub_clearance_min_m": float(s["hub_clearance_m"].min()),
        "rotor_clearance_min_m": float(s["rotor_clearance_m"].min()),
        "distance_travelled_m": float(np.linalg.norm(p[-1, :2] - p[0, :2])),
    }
    last = t >= t[-1] - 0.5
    m["hub_height_range_last_0p5s_m"] = float(np.ptp(p[last, 2]))
    if handles.is_soft:
        if result.built.plant.has_manifold_residual:  # a plant on the manifold by construction has none
            m["pcc_residual_max_m"] = float(s["chord_residual_m"].max())
            m["coupler_residual_max_rad"] = float(s["coupler_residual_rad"].max())
        m["curvature_final_rad"] = s["curvature_rad"][-1].tolist()
    else:
        m["pcc_residual_max_m"] = 0.0
        m["coupler_residual_max_rad"] = 0.0
    return m


def actuation_metrics(result) -> dict:
    """Commands against their limits, applied thrust range, tendon torques, the three energy measures."""
    s = result.series
    n = _steps(result)
    outside = s["command_outside_limits"][:n] if n else s["command_outside_limits"]
    at_limit = s["command_at_limits"][:n] if n else s["command_at_limits"]
    m = {
        "commands_outside_limits_fraction": float(outside.mean()),
        "commands_at_limits_fraction": float(at_limit.mean()),
        "thrust_min_N": float(s["thrust_N"].min()),
        "thrust_max_N": float(s["thrust_N"].max()),
        "tendon_torque_max_abs_Nm": float(s["tendon_torque_abs_max_Nm"].max()),
        "propeller_energy_J": propeller_energy_J(result),
        "electrical_energy_J": step_sum(result, "electrical_power_W"),
        "thrust_impulse_Ns": step_sum(result, "thrust_sum_N"),
    }
    warnings = []
    loaded = result.loaded
    allocation = getattr(loaded.scenario.controller, "allocation", None)  # the controller's, if it has one
    named = [f"allocation: {allocation}"] if allocation else []
    if outside.any():
        if loaded.true_params is not loaded.params:
            named.append("the controller knows another vehicle: true_vehicle_overrides")
        warnings.append(
            f"the controller commanded inputs outside the simulated vehicle's limits in {100 * outside.mean():.1f}% "
            "of steps; the actuators saturated them" + (f" ({'; '.join(named)})" if named else "")
        )
    elif at_limit.any():
        warnings.append(
            f"inputs at their limits in {100 * at_limit.mean():.1f}% of steps"
            + (f" ({'; '.join(named)})" if named else "")
            + ": held there, never beyond, so where the motion asks for more than the rotors and tendons give, the "
            "tracking pays (the report's reading of the run says why)"
        )
    m["warnings"] = warnings
    return m


def impulse_metrics(result, in_contact: np.ndarray) -> dict:
    """Vertical impulses over the run [N s]: rotors (in flight, in contact) and ground, and their
    shares of the weight's impulse M g T (an ideal bouncing ball's ground share is its gravity fraction)."""
    loaded = result.loaded
    mass = loaded.true_params.total_mass_kg()  # the simulated vehicle's
    weight = mass * loaded.scenario.plant.gravity_mps2 * _steps(result) * loaded.time_step_s
    s = result.series
    m = {"weight_impulse_Ns": weight}
    if "ground_force_N" in s:
        m["ground_vertical_impulse_Ns"] = float(step_sum(result, "ground_force_N")[2])
    if "rotor_force_N" in s:
        m["rotor_vertical_impulse_Ns"] = float(step_sum(result, "rotor_force_N")[2])
        m["rotor_vertical_impulse_contact_Ns"] = float(step_sum(result, "rotor_force_N", in_contact)[2])
        m["rotor_vertical_impulse_flight_Ns"] = float(step_sum(result, "rotor_force_N", ~in_contact)[2])
    if weight > 0:
        for key in list(m):
            if key.endswith("vertical_impulse_Ns") or key.endswith("_contact_Ns") or key.endswith("_flight_Ns"):
                share = key.replace("vertical_impulse", "impulse").replace("_Ns", "_share")
                m[share] = m[key] / weight
    return m


def closed_loop_metrics(result) -> dict:
    """passive_metrics plus tracking, actuation and energy of a commanded run."""
    m = passive_metrics(result)
    if "thrust_N" in result.series:
        m.update(actuation_metrics(result))
    if "position_error_m" in result.series:
        s = result.series
        m["final_position_error_m"] = float(s["position_error_m"][-1])
        m["final_attitude_error_deg"] = float(s["attitude_error_deg"][-1])
        m["peak_position_error_m"] = float(s["position_error_m"].max())
        m["peak_attitude_error_deg"] = float(s["attitude_error_deg"].max())
    return m


def scenario_definition(scenario) -> dict:
    """The scenario as plain data (variant kinds as ``_tag``), for metrics.json."""
    from pydrake.common.yaml import yaml_load_data

    return yaml_load_data(scenario_yaml(scenario))


# The MultibodyPlant holds each segment on the PCC manifold by stiff chord couplers; a residual above this
# fraction of the shortest segment means it left the model (the drop: 0.21 mm, the jump: 0.02 mm; measured).
PCC_RESIDUAL_WARN_FRACTION = 0.01


def residual_warning(m: dict, params) -> None:
    """Warn (in ``m["warnings"]``) when the chord residual says the plant left the PCC manifold."""
    residual = m.get("pcc_residual_max_m")
    shortest = min(seg.length_m for seg in params.segments)
    if isinstance(residual, float) and residual > PCC_RESIDUAL_WARN_FRACTION * shortest:
        m.setdefault("warnings", []).append(
            f"the plant left the PCC manifold: chord residual up to {1000 * residual:.1f} mm, "
            f"{100 * residual / shortest:.1f}% of the shortest segment ({1000 * shortest:.0f} mm; warned above "
            f"{100 * PCC_RESIDUAL_WARN_FRACTION:g}%): the arms' couplers do not hold the constant-curvature shape "
            "there, so this run's arm motion is not the PCC model's")


def run_metrics(result) -> dict:
    """Everything a run's metrics.json holds (see the module docstring).

    Example::

        from smors_drake import load_scenario, run_metrics, simulate_scenario

        metrics = run_metrics(simulate_scenario(load_scenario("diagrams/step.yaml", duration_s=1.0)))
        print(metrics["status"], metrics["peak_position_error_m"])
    """
    from smors_drake.evaluation.contact import contact_masks, contact_metrics

    m = closed_loop_metrics(result)
    residual_warning(m, result.loaded.true_params)
    m.update(contact_metrics(result))
    m.update(impulse_metrics(result, contact_masks(result).any(axis=1)))
    loaded = result.loaded
    for part in loaded.parts():
        extra = dict(part.metrics(result))
        m.setdefault("warnings", []).extend(extra.pop("warnings", []))
        m.update(extra)
    m["duration_s"] = loaded.scenario.duration_s  # asked; sim_time_s is what was reached
    m["controller_kind"] = loaded.scenario.controller.kind()
    m["reference_kind"] = loaded.scenario.reference.kind() if loaded.scenario.reference is not None else ""
    m["parameter_hash"] = scenario_fingerprint(loaded)
    m["scenario_definition"] = scenario_definition(loaded.scenario)
    return m
