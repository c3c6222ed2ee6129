"""Scenario -> Drake Diagram.

The passive vehicle diagram: MultibodyPlant + SceneGraph (hydroelastic ground
contact), the PCC chord reference that holds the soft arms on the manifold,
and a logger of the plant state at every plant step.
"""

import dataclasses

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from smors_drake.model.plant import (
    SmorsPlantHandles,
    add_chord_reference,
    build_plant,
    connect_generalized_forces,
)
from smors_drake.model.reduced import ReducedState, augmented_positions, velocity_map
from smors_drake.scenario import LoadedScenario


@dataclasses.dataclass
class BuiltDiagram:
    diagram: object
    handles: SmorsPlantHandles
    state_logger: object
    time_step_s: float


def initial_reduced_state(loaded: LoadedScenario) -> ReducedState:
    """The scenario's initial state in reduced coordinates."""
    init = loaded.scenario.initial
    segs = loaded.params.segments
    q_arms = init.arm_curvature_rad or [segs[j].rest_curvature_rad for _ in range(3) for j in (0, 1)]
    R = RotationMatrix(RollPitchYaw(np.radians(init.hub_rpy_deg)))
    nu = np.concatenate([init.hub_velocity_mps, init.hub_angular_velocity_radps, np.zeros(6)])
    return ReducedState(init.hub_position_m, R.ToQuaternion().wxyz(), q_arms, nu)


def build_passive_diagram(loaded: LoadedScenario) -> BuiltDiagram:
    """Plant + SceneGraph + chord reference + state logger, no actuation."""
    builder = DiagramBuilder()
    h = loaded.time_step_s
    handles = build_plant(builder, loaded.params, loaded.scenario.arm_model, time_step_s=h)
    if handles.is_soft:
        reaction = add_chord_reference(builder, handles)
        connect_generalized_forces(builder, handles, [reaction.get_output_port()])
    logger = LogVectorOutput(handles.plant.get_state_output_port(), builder, publish_period=h)
    logger.set_name("state_logger")
    diagram = builder.Build()
    diagram.set_name(f"smors_{loaded.scenario.name}")
    return BuiltDiagram(diagram, handles, logger, h)


def set_initial_state(built: BuiltDiagram, context, state: ReducedState) -> None:
    """Put the plant on the PCC manifold at ``state`` (or the rigid arms' hub pose)."""
    handles = built.handles
    plant = handles.plant
    pc = plant.GetMyMutableContextFromRoot(context)
    if handles.is_soft:
        plant.SetPositions(pc, augmented_positions(handles, state))
        J, _ = velocity_map(handles, state)
        plant.SetVelocities(pc, J @ state.nu)
    else:
        X = RigidTransform(RotationMatrix(state.R_WB), state.p_WB)
        plant.SetFreeBodyPose(pc, handles.hub, X)
        v = np.zeros(plant.num_velocities())
        fv = handles.floating_joint.velocity_start()
        v[fv : fv + 3] = state.R_WB @ state.nu[3:6]
        v[fv + 3 : fv + 6] = state.nu[0:3]
        plant.SetVelocities(pc, v)
