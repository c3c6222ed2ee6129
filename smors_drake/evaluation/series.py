"""Per-plant-step series of a run, and the criteria that judge it.

The simulation logs the plant state and the actuator signals at every plant step;
``step_series`` turns a chunk of those samples into the derived quantities every metric
is computed from (so no metric depends on how often the written logs are sampled):
tracking errors, clearances of the hub, rotor discs and tips, rotor power and force,
ground force, command limits and the PCC residuals. ``first_failure`` finds where a chunk
meets one of the scenario's limits (``RunLimits``: lost tracking, ground strike).
"""

import dataclasses

import numpy as np

from smors_drake import pcc
from smors_drake.evaluation.energy import power_series
from smors_drake.layout import REFERENCE
from smors_drake.model.kinematics import clearances, rotor_force_W, world_points
from smors_drake.so3 import rotation_angle_deg
from smors_drake.yaml_io import spec

STATUSES = ("ok", "lost_tracking", "ground_strike", "diverged", "interrupted", "dropped")  # dropped: a grasp's
FAILURE_STATUSES = STATUSES[1:]


@dataclasses.dataclass
class RunLimits:
    """When a run has failed (the scenario's ``limits`` section; sweeps may override it).

    A run that meets one of these ends with that status (``stop``: at once, keeping what it
    logged so far; else it runs on and is judged at the end).
    """

    max_position_error_m: float = spec(1.0, lo=0.001, hi=1000.0)  # m: beyond, the vehicle is lost (lost_tracking)
    max_attitude_error_deg: float = spec(45.0, lo=0.1, hi=180.0)  # deg: beyond, lost_tracking
    ground_strike: bool = True  # the hub or a rotor disc touching the ground is a failure (ground_strike)
    stop: bool = True  # stop the run at the first failure


def segment_residuals(handles, states: np.ndarray) -> dict:
    """(N, 6) curvature, chord residual max(|d_2 - d*|, |d_3 - d*|) and coupler residual |theta_1 - theta_4|."""
    curv, chord, coupler = [], [], []
    for s in handles.segments:
        th1, d2, d3, th4 = (states[:, k] for k in s.q_indices)
        q = th1 + th4
        d_star = pcc.chord_half_length(0.5 * q, s.length_m)
        curv.append(q)
        chord.append(np.maximum(np.abs(d2 - d_star), np.abs(d3 - d_star)))
        coupler.append(np.abs(th1 - th4))
    return {"curvature": np.column_stack(curv), "chord_residual": np.column_stack(chord),
            "coupler_residual": np.column_stack(coupler)}


def ground_force_indices(handles) -> np.ndarray:
    """Indices, in the vehicle's generalized contact forces, of the floating joint's linear velocity
    (world x, y, z): the total contact force on the vehicle in the world frame."""
    plant, mi = handles.plant, handles.model_instance
    marker = np.zeros(plant.num_velocities())
    fv = handles.floating_joint.velocity_start()
    marker[fv + 3:fv + 6] = [1.0, 2.0, 3.0]
    local = plant.GetVelocitiesFromArray(mi, marker)
    return np.array([int(np.flatnonzero(local == k)[0]) for k in (1.0, 2.0, 3.0)])


def step_series(loaded, built, times: np.ndarray, states: np.ndarray, signals: dict) -> dict:
    """The derived per-step quantities of logged samples (see the module docstring)."""
    handles = built.handles
    params = loaded.true_params  # what happened: the simulated vehicle
    points = world_points(handles, states)
    cl = clearances(handles.params, points)
    nq = handles.nq
    fv = handles.floating_joint.velocity_start()
    out = {"time_s": times, "hub_position_m": points["p_WB"], "hub_velocity_mps": states[:, nq + fv + 3:nq + fv + 6],
           "hub_clearance_m": cl["hub"], "rotor_clearance_m": cl["rotors"].min(axis=1),
           "tip_clearance_m": cl["tips"]}
    if handles.is_soft:
        seg = segment_residuals(handles, states)
        out["curvature_rad"] = seg["curvature"]
        out["chord_residual_m"] = seg["chord_residual"].max(axis=1)
        out["coupler_residual_rad"] = seg["coupler_residual"].max(axis=1)
    if "thrust" in signals:
        thrust = signals["thrust"]
        out.update(power_series(thrust, params))
        out["thrust_N"] = thrust
        out["rotor_force_N"] = rotor_force_W(points, thrust)
        u = signals["control"]
        r, tau_max = params.rotor, params.soft_arm.tendon_torque_max_Nm
        tol = 1e-9  # beyond a limit
        near = 1e-3 * (r.thrust_max_N - r.thrust_min_N)  # at a limit: a QP solution sits within ~1e-4 of it
        out["command_outside_limits"] = (np.any(u[:, :6] < r.thrust_min_N - tol, axis=1)
                                         | np.any(u[:, :6] > r.thrust_max_N + tol, axis=1)
                                         | np.any(np.abs(u[:, 6:]) > tau_max + tol, axis=1))
        out["command_at_limits"] = (np.any(u[:, :6] <= r.thrust_min_N + near, axis=1)
                                    | np.any(u[:, :6] >= r.thrust_max_N - near, axis=1)
                                    | np.any(np.abs(u[:, 6:]) >= tau_max - near, axis=1))
        out["tendon_torque_abs_max_Nm"] = np.abs(u[:, 6:]).max(axis=1)
    if "contact_force" in signals:
        out["ground_force_N"] = signals["contact_force"][:, ground_force_indices(handles)]
        if "object_contact" in signals:  # a grasped object's push on the vehicle is not the ground's
            out["ground_force_N"] = out["ground_force_N"] + signals["object_contact"][:, 0:3]
    elif "tip_contact" in signals:  # the reduced-coordinate plant: the sum of its tip forces
        out["ground_force_N"] = signals["tip_contact"][:, :9].reshape(-1, 3, 3).sum(axis=1)
    if "contact_phase" in signals:
        out["contact_phase"] = signals["contact_phase"][:, 0]
    if "reference" in signals:
        ref = signals["reference"]
        out["position_error_m"] = np.linalg.norm(REFERENCE.get(ref, "p_d") - points["p_WB"], axis=1)
        out["attitude_error_deg"] = rotation_angle_deg(points["R_WB"], REFERENCE.get(ref, "R_d").reshape(-1, 3, 3))
    return out


def first_failure(series: dict, limits: RunLimits) -> tuple[str, float, str] | None:
    """(status, time [s], cause) of the first sample that meets a limit, or None."""
    t = series["time_s"]
    found = []
    if "position_error_m" in series:
        for key, bound, unit in (("position_error_m", limits.max_position_error_m, "m"),
                                 ("attitude_error_deg", limits.max_attitude_error_deg, "deg")):
            bad = np.flatnonzero(series[key] > bound)
            if len(bad):
                k = bad[0]
                what = key.replace("_", " ").rsplit(" ", 1)[0]
                found.append(("lost_tracking", float(t[k]),
                              f"{what} {series[key][k]:.4g} {unit} > limit {bound:g} {unit} at t = {t[k]:.4f} s"))
    if limits.ground_strike:
        for key, what in (("hub_clearance_m", "the hub"), ("rotor_clearance_m", "a rotor disc")):
            bad = np.flatnonzero(series[key] < 0.0)
            if len(bad):
                k = bad[0]
                found.append(("ground_strike", float(t[k]), f"{what} touched the ground at t = {t[k]:.4f} s "
                                                            f"(lowest point {1000 * series[key][k]:.1f} mm)"))
    return min(found, key=lambda f: f[1]) if found else None
