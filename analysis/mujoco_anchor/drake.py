"""The Drake side of the anchor: the passive soft plant (plant, SceneGraph, chord reference and reaction),
a context at rest on the PCC manifold, and the vehicle without bending damping."""

import dataclasses

from smors_drake.params import VehicleParams


def drake_passive_diagram(params: VehicleParams, h: float, gravity: float, ground: bool, log: bool):
    """The Drake soft plant, passive: plant + SceneGraph + the chord reference and reaction (no controller);
    optionally a state logger at every step. Returns (diagram, handles, logger)."""
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import LogVectorOutput

    from smors_drake.model.manifold import add_chord_reference, connect_generalized_forces
    from smors_drake.model.plant import PlantSettings, build_plant

    builder = DiagramBuilder()
    handles = build_plant(builder, params, settings=PlantSettings(time_step_s=h, gravity_mps2=gravity), ground=ground)
    connect_generalized_forces(builder, handles, [add_chord_reference(builder, handles).get_output_port()])
    logger = LogVectorOutput(handles.plant.get_state_output_port(), builder, publish_period=h) if log else None
    return builder.Build(), handles, logger


def drake_context(diagram, handles, q_arms, hub_position_m=(0.0, 0.0, 0.3)):
    """A context at rest on the PCC manifold at curvatures q_arms, hub upright at hub_position_m."""
    from smors_drake.model.reduced import ReducedState, augmented_positions

    ctx = diagram.CreateDefaultContext()
    pc = handles.plant.GetMyMutableContextFromRoot(ctx)
    handles.plant.SetPositions(pc, augmented_positions(handles, ReducedState(hub_position_m, [1, 0, 0, 0], q_arms)))
    return ctx


def undamped(params: VehicleParams) -> VehicleParams:
    """``params`` without bending damping."""
    sa = params.soft_arm
    segs = {f"segment{j}": dataclasses.replace(s, bending_damping_Nms_per_rad=0.0)
            for j, s in enumerate(params.segments, start=1)}
    return dataclasses.replace(params, soft_arm=dataclasses.replace(sa, **segs))

