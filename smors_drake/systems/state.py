"""Plant state -> reduced state: its index layout, and a C++-evaluated SymbolicVectorSystem."""

import numpy as np
from pydrake.symbolic import Expression, Variable
from pydrake.systems.primitives import SymbolicVectorSystem

from smors_drake.model.plant import SmorsPlantHandles


def plant_state_layout(handles: SmorsPlantHandles) -> np.ndarray:
    """Index layout of the plant state for ``model.compiled.reduced_from_plant`` (int64).

    [nq, nv, floating-joint position start, its velocity start, then per segment (6 each) the
    position indices of theta_1 and theta_4 and the velocity indices of theta_1 and theta_4].
    """
    qi, vi = handles.segment_q_indices, handles.segment_v_indices
    fj = handles.floating_joint
    plant = handles.plant
    return np.concatenate([[plant.num_positions(), plant.num_velocities(), fj.position_start(), fj.velocity_start()],
                           qi[:, 0], qi[:, 3], vi[:, 0], vi[:, 3]]).astype(np.int64)


def reduced_from_plant(layout, plant_x) -> np.ndarray:
    """``model.compiled.reduced_from_plant`` for any scalar type (AutoDiffXd included)."""
    from smors_drake.model.reduced import quaternion_to_rotation

    nq, _, fq, fv = (int(k) for k in layout[:4])
    seg = np.asarray(layout[4:], dtype=int).reshape(4, 6)
    q, v = plant_x[:nq], plant_x[nq:]
    R = quaternion_to_rotation(q[fq:fq + 4])
    return np.concatenate([q[fq + 4:fq + 7], q[fq:fq + 4], q[seg[0]] + q[seg[1]], v[fv + 3:fv + 6],
                           R.T @ v[fv:fv + 3], v[seg[2]] + v[seg[3]]])


def add_reduced_state(builder, handles: SmorsPlantHandles):
    """A system from the plant state (nq + nv) to the reduced state (25).

    Output: [p_WB, quat_WB, q_arms = theta_1 + theta_4, v_B, w_B = R_WB^T w_W,
    qdot_arms = theta_1' + theta_4'] (``controller.REDUCED_STATE_SIZE`` layout).
    """
    plant = handles.plant
    nq = plant.num_positions()
    x = [Variable(f"x{k}") for k in range(plant.num_multibody_states())]
    X = [Expression(v) for v in x]
    fq, fv = handles.floating_joint.position_start(), handles.floating_joint.velocity_start()
    quat = X[fq : fq + 4]
    w, qx, qy, qz = quat
    # the plant keeps |quat| = 1, so the unnormalised polynomial form is exact
    R = _rotation_polynomial(w, qx, qy, qz)
    w_W = X[nq + fv : nq + fv + 3]
    w_B = [sum(R[i][k] * w_W[i] for i in range(3)) for k in range(3)]
    qi, vi = handles.segment_q_indices, handles.segment_v_indices
    q_arms = [X[a] + X[d] for a, d in zip(qi[:, 0], qi[:, 3], strict=True)]
    qd_arms = [X[nq + a] + X[nq + d] for a, d in zip(vi[:, 0], vi[:, 3], strict=True)]
    out = X[fq + 4 : fq + 7] + quat + q_arms + X[nq + fv + 3 : nq + fv + 6] + w_B + qd_arms
    system = builder.AddSystem(SymbolicVectorSystem(input=x, output=out))
    system.set_name("reduced_state")
    builder.Connect(plant.get_state_output_port(), system.get_input_port())
    return system


def _rotation_polynomial(w, x, y, z):
    return [
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ]


