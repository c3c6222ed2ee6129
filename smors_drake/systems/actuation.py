"""Plant-side actuation: rotor forces (Drake's Propeller) and tendon torques.

Both apply the reduced model's input map G(q) on the augmented plant:

* rotor i: thrust f_i along z_Pi at O_Pi and drag torque (-1)^(i-1) c_f^tau f_i
  about z_Pi (eqs. propell_force, propell_drag), as body-fixed spatial forces
  on the body that carries the propeller (the hub or a soft arm's segment-1
  end). Drake's ``Propeller`` does exactly this in C++.
* tendon k: a bending moment tau_k on every revolute joint of soft arm k
  (both segments, both revolutes): on the PCC manifold the generalized force
  J_m^T [tau, 0, 0, tau] = tau on each segment curvature, a constant bending
  moment along the arm. The map is constant, so a ``MatrixGain`` applies it.
"""

import numpy as np
from pydrake.multibody.plant import Propeller, PropellerInfo
from pydrake.systems.primitives import MatrixGain

from smors_drake import pcc
from smors_drake.model.plant import SmorsPlantHandles
from smors_drake.pcc import SOFT_ARMS


def add_propellers(builder, handles: SmorsPlantHandles, connect_forces: bool = True) -> Propeller:
    """A Propeller system whose input ``command`` is the six thrusts f_1..f_6 [N].

    Connects the plant's body poses to it and (``connect_forces``) its spatial forces to the plant.
    """
    plant = handles.plant
    c_tau = handles.params.rotor.drag_torque_ratio_m
    infos = [
        PropellerInfo(
            handles.propeller_bodies[i].index(),
            handles.X_BodyP[i],
            1.0,  # thrust [N] per unit command: the command is the thrust itself
            pcc.propeller_spin_sign(i) * c_tau,  # drag torque [N m] per N of thrust
        )
        for i in range(1, 7)
    ]
    propeller = builder.AddNamedSystem("propellers", Propeller(infos))
    if connect_forces:
        builder.Connect(propeller.get_spatial_forces_output_port(), plant.get_applied_spatial_force_input_port())
    builder.Connect(plant.get_body_poses_output_port(), propeller.get_body_poses_input_port())
    return propeller


def tendon_force_matrix(handles: SmorsPlantHandles) -> np.ndarray:
    """(nv x 3) map from tendon torques [N m] to plant generalized forces."""
    plant = handles.plant
    S = np.zeros((plant.num_velocities(), 3))
    for s in handles.segments:
        k = SOFT_ARMS.index(s.arm)
        S[s.v_indices[0], k] = 1.0
        S[s.v_indices[3], k] = 1.0
    return S


def add_tendons(builder, handles: SmorsPlantHandles) -> MatrixGain:
    """A MatrixGain from the three tendon torques to plant generalized forces (nv).

    Not connected: its output is one of the terms that ``connect_generalized_forces``
    sums into the plant's applied generalized force input.
    """
    gain = builder.AddNamedSystem("tendons", MatrixGain(tendon_force_matrix(handles)))
    return gain
