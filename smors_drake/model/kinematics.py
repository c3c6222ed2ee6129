"""Vectorised kinematics of logged runs: hub pose, propeller frames, tip positions, clearances.

Every quantity is computed for all N samples at once from the closed-form PCC kinematics
(``pcc``) of the segment curvatures q = theta_1 + theta_4 of the logged plant states, so a
run's per-step series (10^4-10^5 samples) cost milliseconds. Tested against the plant's
own frame poses (``tests/test_evaluation.py``); the plant's chord differs from the exact
PCC chord by its residual (~1e-5 m), far below what contact and clearance need.
"""

import numpy as np

from smors_drake import pcc
from smors_drake.model.plant import RIGID_ARMS, SOFT_ARMS, SmorsPlantHandles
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


def _rot_y(a) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    z, o = np.zeros_like(a), np.ones_like(a)
    return np.stack([np.stack([c, z, s], -1), np.stack([z, o, z], -1), np.stack([-s, z, c], -1)], -2)


def _planar(T) -> np.ndarray:
    """(..., 3) arm-frame position (u, 0, -w) of planar transforms (..., 3, 3)."""
    return np.stack([T[..., 0, 2], np.zeros_like(T[..., 0, 2]), -T[..., 1, 2]], -1)


def body_frame_points(handles: SmorsPlantHandles, q: np.ndarray) -> dict:
    """Propeller frames and tips in the hub frame B for curvatures q (N, 6).

    Returns {"p_BP": (N, 6, 3), "z_BP": (N, 6, 3) propeller axes, "p_BT": (N, 3, 3) tips}.
    """
    params = handles.params
    sa, r = params.soft_arm, params.rotor
    n = len(q)
    p_BP, z_BP, p_BT = np.zeros((n, 6, 3)), np.zeros((n, 6, 3)), np.zeros((n, 3, 3))
    for i in RIGID_ARMS:
        R_BP, p = pcc.rigid_arm_pose(i, r.rigid_arm_length_m, r.tilt_rad)
        p_BP[:, i - 1], z_BP[:, i - 1] = p, R_BP[:, 2]
    z_tilted = np.array([0.0, np.sin(r.tilt_rad), np.cos(r.tilt_rad)])  # R_x(-alpha) e_z
    for k, i in enumerate(SOFT_ARMS):
        R_BA = pcc.rot_z(pcc.arm_yaw(i))
        p_BA = R_BA @ np.array([sa.root_offset_m, 0.0, 0.0])
        q1, q2 = q[:, 2 * k], q[:, 2 * k + 1]
        T1 = pcc.segment_transform(q1, sa.segment1.length_m)
        T12 = T1 @ pcc.segment_transform(q2, sa.segment2.length_m)
        p_BP[:, i - 1] = p_BA + _planar(T1) @ R_BA.T
        z_BP[:, i - 1] = (R_BA @ _rot_y(q1) @ z_tilted)
        p_BT[:, k] = p_BA + _planar(T12) @ R_BA.T
    return {"p_BP": p_BP, "z_BP": z_BP, "p_BT": p_BT}


def world_points(handles: SmorsPlantHandles, states: np.ndarray) -> dict:
    """Everything of ``body_frame_points`` in the world frame, plus the hub pose.

    Returns {"p_WB", "R_WB", "p_WP" (N, 6, 3), "z_WP" (N, 6, 3), "p_WT" (N, 3, 3)}.
    """
    p_WB, R_WB = hub_pose(handles, states)
    b = body_frame_points(handles, curvatures(handles, states))
    return {"p_WB": p_WB, "R_WB": R_WB,
            "p_WP": p_WB[:, None, :] + np.einsum("nij,nkj->nki", R_WB, b["p_BP"]),
            "z_WP": np.einsum("nij,nkj->nki", R_WB, b["z_BP"]),
            "p_WT": p_WB[:, None, :] + np.einsum("nij,nkj->nki", R_WB, b["p_BT"])}


def cylinder_lowest_point(center_z, axis, radius: float, height: float) -> np.ndarray:
    """Height of the lowest point of a solid cylinder (centre height, unit axis (..., 3))."""
    az = np.abs(axis[..., 2])
    return center_z - 0.5 * height * az - radius * np.sqrt(np.clip(1.0 - az * az, 0.0, 1.0))


def clearances(handles: SmorsPlantHandles, points: dict) -> dict:
    """Heights above the ground [m] of the hub cylinder's and each rotor disc's lowest point,
    and of each tip pad's lowest point: {"hub": (N,), "rotors": (N, 6), "tips": (N, 3)}."""
    params = handles.params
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
    import types

    fake = types.SimpleNamespace(params=params, is_soft=True)
    b = body_frame_points(fake, np.asarray(q_arms, float)[None, :])
    R = np.asarray(R_WB, float)[None]
    p = np.asarray(p_WB, float)[None]
    points = {"p_WB": p, "R_WB": R, "p_WP": p[:, None, :] + np.einsum("nij,nkj->nki", R, b["p_BP"]),
              "z_WP": np.einsum("nij,nkj->nki", R, b["z_BP"]),
              "p_WT": p[:, None, :] + np.einsum("nij,nkj->nki", R, b["p_BT"])}
    c = clearances(fake, points)
    return float(min(c["hub"].min(), c["rotors"].min(), c["tips"].min()))
