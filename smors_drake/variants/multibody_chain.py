"""``plant.kind: !MultibodyChain {...}``: the augmented-chain MultibodyPlant, the model itself.

Drake's discrete MultibodyPlant (SAP) + SceneGraph with hydroelastic ground contact; the PCC
manifold held by couplers and the chord PD with its reaction (``model.manifold``). Forces reach
the plant as Drake's own inputs:

    thrust        -> Drake Propeller -> applied_spatial_force (summed with the gust's)
    tendon_torque -> tendons (MatrixGain) -> applied_generalized_force (summed with the chord reaction)
"""

import dataclasses

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix

from smors_drake.model.manifold import add_chord_reference, connect_generalized_forces
from smors_drake.model.plant import ChainSettings, PlantSettings, build_plant
from smors_drake.model.reduced import augmented_positions, velocity_map
from smors_drake.systems.actuation import add_propellers, add_tendons
from smors_drake.systems.contact_sensor import TipContactForces
from smors_drake.variants.base import PlantKind, PlantPart, register_plant


class MultibodyChainPart(PlantPart):
    """The MultibodyPlant in the diagram (``PlantPart``)."""

    def __init__(self, builder, handles):
        plant = handles.plant
        # the ground's force on each tip and where it acts, from the plant's contact results (the sensor
        # reads it; its samples are the replay's force arrows)
        tips = builder.AddNamedSystem("tip_contact_forces", TipContactForces(handles))
        builder.Connect(plant.get_contact_results_output_port(), tips.get_input_port())
        super().__init__(handles, plant, handles.state_output_port, tips.GetOutputPort("tip_contact"),
                         has_manifold_residual=handles.is_soft)
        self._generalized_forces = []  # summed into applied_generalized_force, in this order
        self._spatial_forces = []  # lists of ExternallyAppliedSpatialForce, summed into applied_spatial_force
        if handles.is_soft:
            self._generalized_forces.append(add_chord_reference(builder, handles).get_output_port())
            self.systems["tip_contact_forces"] = tips
        # every plant step (the metrics' resolution; simulate.run thins the written logs to log_period_s)
        self.logged["contact_force"] = plant.get_generalized_contact_forces_output_port(handles.model_instance)
        if handles.object_body is not None:  # the object's state and the contact forces on it
            from smors_drake.systems.contact_sensor import ObjectContactForces

            forces = builder.AddNamedSystem("object_contact_forces", ObjectContactForces(handles))
            builder.Connect(plant.get_contact_results_output_port(), forces.get_input_port())
            self.systems["object_contact_forces"] = forces
            self.logged["object_state"] = plant.get_state_output_port(handles.object_instance)
            self.logged["object_contact"] = forces.get_output_port()

    def connect_actuators(self, builder, thrust, tendon_torque):
        if thrust is None:
            return
        propellers = add_propellers(builder, self.handles, connect_forces=False)
        self._spatial_forces.append(propellers.get_spatial_forces_output_port())
        builder.Connect(thrust, propellers.get_command_input_port())
        tendons = add_tendons(builder, self.handles)
        builder.Connect(tendon_torque, tendons.get_input_port())
        self._generalized_forces.append(tendons.get_output_port())
        self.systems["propellers"] = propellers

    def connect_hub_force(self, builder, gust):
        self._spatial_forces.append(gust.GetOutputPort("spatial_forces"))

    def finish(self, builder):
        plant = self.handles.plant
        if len(self._spatial_forces) == 1:
            builder.Connect(self._spatial_forces[0], plant.get_applied_spatial_force_input_port())
        elif self._spatial_forces:
            from pydrake.multibody.plant import ExternallyAppliedSpatialForceMultiplexer

            mux = builder.AddNamedSystem("spatial_forces",
                                         ExternallyAppliedSpatialForceMultiplexer(len(self._spatial_forces)))
            for k, port in enumerate(self._spatial_forces):
                builder.Connect(port, mux.get_input_port(k))
            builder.Connect(mux.get_output_port(), plant.get_applied_spatial_force_input_port())
        if self._generalized_forces:
            connect_generalized_forces(builder, self.handles, self._generalized_forces)

    def set_state(self, context, state):
        handles = self.handles
        plant = handles.plant
        pc = plant.GetMyMutableContextFromRoot(context)
        if handles.is_soft:  # on the PCC manifold
            plant.SetPositions(pc, handles.model_instance, augmented_positions(handles, state))
            J, _ = velocity_map(handles, state)
            plant.SetVelocities(pc, handles.model_instance, J @ state.nu)
            return
        plant.SetFreeBodyPose(pc, handles.hub, RigidTransform(RotationMatrix(state.R_WB), state.p_WB))
        v = np.zeros(handles.nv)
        fv = handles.floating_joint.velocity_start()
        v[fv : fv + 3] = state.R_WB @ state.nu[3:6]
        v[fv + 3 : fv + 6] = state.nu[0:3]
        plant.SetVelocities(pc, handles.model_instance, v)


@register_plant
@dataclasses.dataclass
class MultibodyChain(ChainSettings, PlantKind):
    """The augmented-chain MultibodyPlant (``model.plant``): its numerics are ``ChainSettings``' fields."""

    name = "multibody"

    def plant_settings(self, time_step_s, gravity_mps2):
        return PlantSettings(time_step_s, gravity_mps2, chain=self)

    def add_to_builder(self, builder, loaded):
        s = loaded.scenario
        # the hub's and discs' ground contact only where it could act before a run stops (ChainSettings)
        body_contact = self.body_ground_contact == "always" or not (s.limits.ground_strike and s.limits.stop)
        handles = build_plant(builder, loaded.true_params, s.arm_model, settings=s.plant.settings(),
                              body_ground_contact=body_contact,
                              grasp_object=s.object if s.object.present else None)
        return MultibodyChainPart(builder, handles)
