"""``plant.kind: !ReducedCoordinates {substeps: N}``: the vehicle stepped in its 12 PCC coordinates.

``model.reduced_plant.ReducedPlant``: the exact PCC dynamics (no manifold to hold), the tips'
hydroelastic spheres in closed form. Its ``u`` input takes the applied thrusts and tendon torques
(its input map G(q) applies them), its ``hub_force_W`` input the gust. The same vehicle's
MultibodyPlant, outside the diagram, serves the kinematics, the judgement and the replay; its
SceneGraph is in the diagram, posed from ``plant_state`` (live Meshcat, geometry queries).
"""

import dataclasses

import numpy as np
from pydrake.systems.primitives import ConstantVectorSource, Multiplexer
from pydrake.systems.rendering import MultibodyPositionToGeometryPose

from smors_drake.model.plant import build_plant
from smors_drake.model.reduced_plant import ReducedPlant
from smors_drake.systems.contact_sensor import TipContactSamples
from smors_drake.variants.base import PlantKind, PlantPart, register_plant
from smors_drake.yaml_io import spec


class ReducedCoordinatesPart(PlantPart):
    """The ReducedPlant in the diagram (``PlantPart``)."""

    def __init__(self, builder, handles, reduced):
        super().__init__(handles, reduced, reduced.GetOutputPort("plant_state"), reduced.GetOutputPort("tip_contact"),
                         has_manifold_residual=False)  # on the manifold by construction
        scene_graph = builder.AddNamedSystem("scene_graph", handles.scene_graph)
        to_pose = builder.AddNamedSystem("plant_state_to_geometry_pose",
                                         MultibodyPositionToGeometryPose(handles.plant, input_multibody_state=True))
        builder.Connect(self.state, to_pose.get_input_port())
        builder.Connect(to_pose.get_output_port(), scene_graph.get_source_pose_port(handles.plant.get_source_id()))
        self.logged["tip_contact"] = self.tip_contact
        tips = builder.AddNamedSystem("tip_contact_forces", TipContactSamples())  # the replay's force arrows
        builder.Connect(self.tip_contact, tips.get_input_port())
        self.systems.update(reduced_plant=reduced, tip_contact_forces=tips)

    def connect_actuators(self, builder, thrust, tendon_torque):
        reduced = self.system
        if thrust is None:  # a passive vehicle: no thrust, no tendon torque
            zero = builder.AddNamedSystem("no_inputs", ConstantVectorSource(np.zeros(9)))
            builder.Connect(zero.get_output_port(), reduced.GetInputPort("u"))
            return
        applied = builder.AddNamedSystem("applied_inputs", Multiplexer([6, 3]))
        builder.Connect(thrust, applied.get_input_port(0))
        builder.Connect(tendon_torque, applied.get_input_port(1))
        builder.Connect(applied.get_output_port(), reduced.GetInputPort("u"))

    def connect_hub_force(self, builder, gust):
        builder.Connect(gust.GetOutputPort("force_W"), self.system.GetInputPort("hub_force_W"))

    def set_state(self, context, state):
        from smors_drake.control.law import reduced_state_to_vector

        self.system.set_reduced_state(self.system.GetMyMutableContextFromRoot(context), reduced_state_to_vector(state))


@register_plant
@dataclasses.dataclass
class ReducedCoordinates(PlantKind):
    """The reduced-coordinate plant (``model.reduced_plant``)."""

    name = "reduced"

    # Integration steps per plant step (each plant.time_step_s / substeps, the inputs held); the controller,
    # the loggers and the run's judgement stay at plant.time_step_s.
    substeps: int = spec(1, lo=1, hi=16)

    def integration_step_s(self, time_step_s):
        return time_step_s / self.substeps

    def validate(self, check, key, loaded):
        s = loaded.scenario
        why = "with plant.kind: !ReducedCoordinates"
        check.require(s.arm_model == "pcc", "arm_model", s.arm_model, f"pcc {why} (it is the PCC model)")
        check.require(s.limits.ground_strike and s.limits.stop, "limits.stop", s.limits.stop,
                      f"true, with limits.ground_strike true, {why}: the hub and rotor discs are not in contact, so "
                      "a run must stop when they touch the ground")
        check.require(not s.object.present, "object.shape", s.object.shape,
                      f"none {why}: it has no object (grasp on plant.kind: !MultibodyChain {{}})")

    def add_to_builder(self, builder, loaded):
        s = loaded.scenario
        # the same vehicle as a MultibodyPlant, outside the diagram: kinematics, layouts, judgement, replay
        handles = build_plant(None, loaded.true_params, s.arm_model, settings=s.plant.settings())
        reduced = builder.AddNamedSystem("reduced_plant", ReducedPlant(
            loaded.true_params, handles, s.plant.time_step_s, s.plant.gravity_mps2, substeps=self.substeps))
        return ReducedCoordinatesPart(builder, handles, reduced)
