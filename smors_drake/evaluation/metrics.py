"""Metrics of a run, computed from its logs: the plant, tracking, actuation, energy, contact.

``run_metrics`` gives what every run's metrics.json holds; the scenario's variant parts add
their own (``scenario.Variant.metrics``).
"""

import numpy as np

from smors_drake import pcc
from smors_drake.layout import REFERENCE
from smors_drake.model.plant import SmorsPlantHandles
from smors_drake.so3 import rotation_angle_deg, rotations_from_quaternions
from smors_drake.systems.rotors import hover_power_W


def segment_series(handles: SmorsPlantHandles, states: np.ndarray) -> dict:
    """Per-segment time series from logged plant states (N x nx).

    Returns a dict with arrays of shape (N, 6): ``curvature`` q = theta_1 + theta_4,
    ``chord_residual`` max(|d_2 - d*|, |d_3 - d*|) with d* = (L/2) sinc(q/2),
    and ``coupler_residual`` |theta_1 - theta_4|.
    """
    curv, chord, coupler = [], [], []
    for s in handles.segments:
        th1, d2, d3, th4 = (states[:, k] for k in s.q_indices)
        q = th1 + th4
        d_star = pcc.chord_half_length(0.5 * q, s.length_m)
        curv.append(q)
        chord.append(np.maximum(np.abs(d2 - d_star), np.abs(d3 - d_star)))
        coupler.append(np.abs(th1 - th4))
    return {
        "curvature": np.column_stack(curv),
        "chord_residual": np.column_stack(chord),
        "coupler_residual": np.column_stack(coupler),
    }


def hub_position(handles: SmorsPlantHandles, states: np.ndarray) -> np.ndarray:
    """(N, 3) hub position p_WB [m] from logged plant states."""
    fq = handles.floating_joint.position_start()
    return states[:, fq + 4 : fq + 7]


def passive_metrics(result) -> dict:
    """metrics.json content of a passive (drop) run."""
    handles = result.built.handles
    t, x = result.times, result.states
    p = hub_position(handles, x)
    m = {
        "scenario": result.loaded.scenario.name,
        "status": result.status,
        "error": result.error,
        "arm_model": handles.arm_model,
        "sim_time_s": result.sim_time_s,
        "time_step_s": result.built.time_step_s,
        "log_period_s": result.loaded.log_period_s,
        "wall_time_s": result.wall_time_s,
        "realtime_factor": result.realtime_factor,
        "hub_height_final_m": float(p[-1, 2]),
        "hub_height_min_m": float(p[:, 2].min()),
    }
    last = t >= t[-1] - 0.5
    m["hub_height_range_last_0p5s_m"] = float(np.ptp(p[last, 2]))
    if handles.is_soft:
        seg = segment_series(handles, x)
        m["pcc_residual_max_m"] = float(seg["chord_residual"].max())
        m["coupler_residual_max_rad"] = float(seg["coupler_residual"].max())
        m["curvature_final_rad"] = seg["curvature"][-1].tolist()
    else:
        m["pcc_residual_max_m"] = 0.0
        m["coupler_residual_max_rad"] = 0.0
    return m


def hub_rotations(handles: SmorsPlantHandles, states: np.ndarray) -> np.ndarray:
    """(N, 3, 3) R_WB from the logged quaternions."""
    fq = handles.floating_joint.position_start()
    return rotations_from_quaternions(states[:, fq : fq + 4])


def tracking_errors(result) -> dict:
    """Position error norm [m] and attitude error angle [deg] at every sample."""
    handles = result.built.handles
    ref = result.signals["reference"]
    p = hub_position(handles, result.states)
    e_p = np.linalg.norm(REFERENCE.get(ref, "p_d") - p, axis=1)
    R = hub_rotations(handles, result.states)
    R_d = REFERENCE.get(ref, "R_d").reshape(-1, 3, 3)
    return {"position_error_m": e_p, "attitude_error_deg": rotation_angle_deg(R, R_d)}


def rotor_power_W(result) -> np.ndarray:
    """Total aerodynamic power [W] at each sample, from the logged applied thrusts.

    The same model as the rotor system's power output (``hover_power_W``), evaluated
    after the run rather than by a Python output port at every step.
    """
    return hover_power_W(result.signals["thrust"], result.loaded.params).sum(axis=1)


def propeller_energy_J(result) -> float:
    """Integral of the total rotor power over the run (trapezoidal, at the plant step) [J]."""
    return float(np.trapezoid(rotor_power_W(result), result.times))


def closed_loop_metrics(result) -> dict:
    """passive_metrics plus tracking, actuation and energy of a commanded run."""
    m = passive_metrics(result)
    m.update(actuation_metrics(result))
    if "reference" in result.signals:
        err = tracking_errors(result)
        m["final_position_error_m"] = float(err["position_error_m"][-1])
        m["final_attitude_error_deg"] = float(err["attitude_error_deg"][-1])
        m["peak_position_error_m"] = float(err["position_error_m"].max())
        m["peak_attitude_error_deg"] = float(err["attitude_error_deg"].max())
    return m


def actuation_metrics(result) -> dict:
    """Commands against their limits, applied thrust range, tendon torques, rotor energy."""
    m = {}
    params = result.loaded.params
    u = result.signals["control"]
    f_min, f_max = params.rotor.thrust_min_N, params.rotor.thrust_max_N
    tau_max = params.soft_arm.tendon_torque_max_Nm
    tol = 1e-9  # beyond a limit
    near = 1e-3 * (f_max - f_min)  # at a limit: the QP solution sits within ~1e-4 of its bound
    outside = (np.any(u[:, :6] < f_min - tol, axis=1) | np.any(u[:, :6] > f_max + tol, axis=1)
               | np.any(np.abs(u[:, 6:]) > tau_max + tol, axis=1))
    at_limit = (np.any(u[:, :6] <= f_min + near, axis=1) | np.any(u[:, :6] >= f_max - near, axis=1)
                | np.any(np.abs(u[:, 6:]) >= tau_max - near, axis=1))
    m["commands_outside_limits_fraction"] = float(outside.mean())
    m["commands_at_limits_fraction"] = float(at_limit.mean())
    thrust = result.signals["thrust"]
    m["thrust_min_N"] = float(thrust.min())
    m["thrust_max_N"] = float(thrust.max())
    m["tendon_torque_max_abs_Nm"] = float(np.abs(u[:, 6:]).max())
    m["propeller_energy_J"] = propeller_energy_J(result)
    warnings = []
    if outside.any():
        warnings.append(
            f"allocation commanded inputs outside the limits in {100 * outside.mean():.1f}% of samples; "
            "the rotors saturated them (allocation: pseudoinverse)"
        )
    elif at_limit.any():
        warnings.append(f"inputs at their limits in {100 * at_limit.mean():.1f}% of samples (bounded allocation)")
    m["warnings"] = warnings
    return m


def parameter_hash(loaded) -> str:
    """sha256 of the effective scenario and vehicle (their YAML, overrides applied)."""
    import hashlib

    from smors_drake.scenario import scenario_yaml, vehicle_yaml

    return hashlib.sha256((scenario_yaml(loaded.scenario) + vehicle_yaml(loaded.params)).encode()).hexdigest()


def scenario_definition(scenario) -> dict:
    """The scenario as plain data (variant kinds as ``_tag``), for metrics.json."""
    from pydrake.common.yaml import yaml_load_data

    from smors_drake.scenario import scenario_yaml

    return yaml_load_data(scenario_yaml(scenario))


def run_metrics(result) -> dict:
    """Everything a run's metrics.json holds: the plant, the commands and tracking of a commanded
    run, ground contact, the scenario, and what its variant parts add."""
    from smors_drake.evaluation.contact import contact_metrics

    commanded = "control" in result.signals
    m = closed_loop_metrics(result) if commanded else passive_metrics(result)
    errors = tracking_errors(result) if "reference" in result.signals else None
    m.update(contact_metrics(result, errors))
    loaded = result.loaded
    for part in loaded.parts():
        m.update(part.metrics(result))
    m["controller_kind"] = loaded.scenario.controller.kind()
    m["reference_kind"] = loaded.scenario.reference.kind() if loaded.scenario.reference is not None else ""
    m["parameter_hash"] = parameter_hash(loaded)
    m["scenario_definition"] = scenario_definition(loaded.scenario)
    return m
