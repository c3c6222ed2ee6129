"""Vectorised kinematics of logged runs: hub pose, propeller frames, tip positions, clearances.

Every quantity is computed for all N samples at once from the closed-form PCC kinematics
(``pcc``) of the segment curvatures q = theta_1 + theta_4 of the logged plant states, so a
run's per-step series (10^4-10^5 samples) cost milliseconds. Tested against the plant's
own frame poses (``tests/test_evaluation.py``); the plant's chord differs from the exact
PCC chord by its residual (~1e-5 m), far below what contact and clearance need.
"""

import numpy as np

from smors_drake.model.plant import SmorsPlantHandles
from smors_drake.pcc import body_frame_points
from smors_drake.so3 import rotations_from_quaternions


def hub_pose(handles: SmorsPlantHandles, states: np.ndarray):
    """(p_WB (N, 3) [m], R_WB (N, 3, 3)) from plant states (N, nq + nv)."""
    fq = handles.floating_joint.position_start()
    return states[:, fq + 4:fq + 7], rotations_from_quaternions(states[:, fq:fq + 4])


def curvatures(handles: SmorsPlantHandles, states: np.ndarray) -> np.ndarray:
    """(N, 6) segment curvatures q = theta_1 + theta_4 [rad] (rest curvatures for rigid arms)."""
    if not handles.is_soft:
        return np.tile(handles.params.per_segment("rest_curvature_rad"), (len(states), 1))
    qi = handles.segment_q_indices
    return states[:, qi[:, 0]] + states[:, qi[:, 3]]


def world_points(handles: SmorsPlantHandles, states: np.ndarray) -> dict:
    """Everything of ``body_frame_points`` in the world frame, plus the hub pose.

    Returns {"p_WB", "R_WB", "p_WP" (N, 6, 3), "z_WP" (N, 6, 3), "p_WT" (N, 3, 3)}.
    """
    p_WB, R_WB = hub_pose(handles, states)
    b = body_frame_points(handles.params, curvatures(handles, states))
    return {"p_WB": p_WB, "R_WB": R_WB,
            "p_WP": p_WB[:, None, :] + np.einsum("nij,nkj->nki", R_WB, b["p_BP"]),
            "z_WP": np.einsum("nij,nkj->nki", R_WB, b["z_BP"]),
            "p_WT": p_WB[:, None, :] + np.einsum("nij,nkj->nki", R_WB, b["p_BT"])}


def cylinder_lowest_point(center_z, axis, radius: float, height: float) -> np.ndarray:
    """Height of the lowest point of a solid cylinder (centre height, unit axis (..., 3))."""
    az = np.abs(axis[..., 2])
    return center_z - 0.5 * height * az - radius * np.sqrt(np.clip(1.0 - az * az, 0.0, 1.0))


def clearances(params, points: dict) -> dict:
    """Heights above the ground [m] of the hub cylinder's and each rotor disc's lowest point,
    and of each tip pad's lowest point of the vehicle ``params``: {"hub": (N,), "rotors": (N, 6), "tips": (N, 3)}."""
    hub = cylinder_lowest_point(points["p_WB"][:, 2], points["R_WB"][:, :, 2], params.hub.radius_m,
                                params.hub.height_m)
    rotors = cylinder_lowest_point(points["p_WP"][..., 2], points["z_WP"], params.rotor.propeller_radius_m,
                                   params.rotor.disc_thickness_m)
    tips = points["p_WT"][..., 2] - params.soft_arm.tip_radius_m
    return {"hub": hub, "rotors": rotors, "tips": tips}


def rotor_force_W(points: dict, thrust: np.ndarray) -> np.ndarray:
    """(N, 3) total rotor force in the world [N]: sum_i f_i z_WPi (eq. propell_force)."""
    return np.einsum("nk,nki->ni", thrust, points["z_WP"])


def initial_clearance(params, p_WB, R_WB, q_arms) -> float:
    """Height [m] above the ground of the lowest point of the hub, the rotor discs and the tip pads for
    one hub pose and arm shape (negative: inside the ground)."""
    b = body_frame_points(params, np.asarray(q_arms, float)[None, :])
    R = np.asarray(R_WB, float)[None]
    p = np.asarray(p_WB, float)[None]
    points = {"p_WB": p, "R_WB": R, "p_WP": p[:, None, :] + np.einsum("nij,nkj->nki", R, b["p_BP"]),
              "z_WP": np.einsum("nij,nkj->nki", R, b["z_BP"]),
              "p_WT": p[:, None, :] + np.einsum("nij,nkj->nki", R, b["p_BT"])}
    c = clearances(params, points)
    return float(min(c["hub"].min(), c["rotors"].min(), c["tips"].min()))
