"""Plant state -> reduced state: its index layout, the map for any scalar, and a C++ system of it."""

import numpy as np
from pydrake.symbolic import Expression, Variable
from pydrake.systems.primitives import SymbolicVectorSystem

from smors_drake.layout import REDUCED_STATE
from smors_drake.model.plant import SmorsPlantHandles
from smors_drake.so3 import rotation_from_quaternion


def plant_state_layout(handles: SmorsPlantHandles) -> np.ndarray:
    """Index layout of the plant state for ``reduced_from_plant`` (int64).

    [nq, nv, floating-joint position start, its velocity start, then per segment (6 each) the
    position indices of theta_1 and theta_4 and the velocity indices of theta_1 and theta_4].
    """
    qi, vi = handles.segment_q_indices, handles.segment_v_indices
    fj = handles.floating_joint
    return np.concatenate([[handles.nq, handles.nv, fj.position_start(), fj.velocity_start()],
                           qi[:, 0], qi[:, 3], vi[:, 0], vi[:, 3]]).astype(np.int64)


def reduced_from_plant(layout, plant_x) -> np.ndarray:
    """The reduced state (``layout.REDUCED_STATE``) of a plant state [q; v], any scalar type.

    [p_WB, quat_WB, q_arms = theta_1 + theta_4, v_WB, w_B = R_WB^T w_WB, qdot_arms = theta_1' + theta_4'].
    ``compiled.dynamics.reduced_from_plant`` is the compiled copy (tested equal).
    """
    nq, _, fq, fv = (int(k) for k in layout[:4])
    seg = np.asarray(layout[4:], dtype=int).reshape(4, 6)
    plant_x = np.asarray(plant_x)
    q, v = plant_x[:nq], plant_x[nq:]
    R = rotation_from_quaternion(q[fq:fq + 4])
    parts = {"p_WB": q[fq + 4:fq + 7], "quat_WB": q[fq:fq + 4], "q_arms": q[seg[0]] + q[seg[1]],
             "v_WB": v[fv + 3:fv + 6], "w_B": R.T @ v[fv:fv + 3], "qdot_arms": v[seg[2]] + v[seg[3]]}
    return np.concatenate([parts[name] for name, _ in REDUCED_STATE.fields])


def add_reduced_state(builder, handles: SmorsPlantHandles):
    """A system (C++ ``SymbolicVectorSystem``) from the plant state (nq + nv) to the reduced state.

    Output: ``reduced_from_plant`` of the input (``layout.REDUCED_STATE``, 25).
    """
    x = [Variable(f"x{k}") for k in range(handles.nx)]
    with np.errstate(invalid="ignore"):  # numpy's object loops check FP flags that symbolic arithmetic sets
        out = reduced_from_plant(plant_state_layout(handles), np.array([Expression(v) for v in x], dtype=object))
    system = builder.AddNamedSystem("reduced_state", SymbolicVectorSystem(input=x, output=list(out)))
    builder.Connect(handles.state_output_port, system.get_input_port())
    return system
