"""Scenario -> Drake Diagram.

Every diagram has the plant and a logger of its state: the MultibodyPlant + SceneGraph
(hydroelastic ground contact) with the PCC chord reference and reaction that hold the soft arms on
the manifold, or (``plant.kind: reduced``) the reduced-coordinate plant, whose ``plant_state`` output
poses the same vehicle's SceneGraph. The scenario's variant parts then add themselves (``scenario.Variant``):

    reference.add_to_builder            -> the 33-vector reference port
    controller.add_to_builder(reference) -> the 9-vector command port, or None (passive)

and a commanded vehicle gets its actuators, all ports connected by name:

    command -> [6 | 3] -> rotor saturation [-> motor lag] -> Drake Propeller -> plant (spatial forces)
                      \\-> tendon saturation -> tendons (MatrixGain)  -> plant (generalized forces)

Sampling: the discrete plant evaluates its inputs once per step and holds them over the
step, so a control period equal to the plant step needs no hold; a controller with a
longer period adds a zero-delay ``SampleHold`` (``BuildContext.holds``: the command of x(t_k)
acts from t_k, at every plant step), which is started at the command of the initial state.
"""

import dataclasses

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Demultiplexer, LogVectorOutput, Multiplexer
from pydrake.systems.rendering import MultibodyPositionToGeometryPose

from smors_drake.model.manifold import add_chord_reference, connect_generalized_forces
from smors_drake.model.plant import SmorsPlantHandles, build_plant
from smors_drake.model.reduced import ReducedState, augmented_positions, velocity_map
from smors_drake.model.trim import Trim, TrimInfeasible, solve_hover_trim
from smors_drake.scenario import LoadedScenario
from smors_drake.so3 import quaternion_from_rpy_deg
from smors_drake.systems.actuation import add_propellers, add_tendons
from smors_drake.systems.rotors import add_actuators
from smors_drake.yaml_io import ParameterError


@dataclasses.dataclass
class BuildContext:
    """What a variant part sees while it adds itself to the builder."""

    loaded: LoadedScenario
    handles: SmorsPlantHandles
    systems: dict  # name -> system or object, kept in BuiltDiagram.systems
    initial_reference: object = None  # control.references.Reference at t = 0 (set before the controller)
    holds: list = dataclasses.field(default_factory=list)  # SampleHolds to start at the initial command
    logged: dict = dataclasses.field(default_factory=dict)  # name -> output port logged at every plant step
    _trims: dict = dataclasses.field(default_factory=dict)
    # the plant state [q; v] in ``handles.plant``'s layout, and (reduced-coordinate plant only) the
    # ground's force on each tip and where it acts (18, N and m, W): what variant parts connect to
    # instead of the plant's ports
    plant_state_port: object = None
    tip_contact_port: object = None

    @property
    def params(self):
        return self.loaded.params

    @property
    def time_step_s(self) -> float:
        return self.loaded.time_step_s

    @property
    def duration_s(self) -> float:
        return self.loaded.scenario.duration_s

    @property
    def gravity_mps2(self) -> float:
        return self.loaded.scenario.plant.gravity_mps2

    def trim_at(self, p_WB, R_or_quat, tip_depth_m) -> Trim:
        """The hover trim at a hub pose (rotation matrix or quaternion [w x y z]) and tip depths, solved once."""
        R_or_quat = np.asarray(R_or_quat, float)
        quat = RotationMatrix(R_or_quat).ToQuaternion().wxyz() if R_or_quat.shape == (3, 3) else R_or_quat
        key = (tuple(np.asarray(p_WB, float)), tuple(quat), tuple(np.asarray(tip_depth_m, float)))
        if key not in self._trims:
            try:
                self._trims[key] = solve_hover_trim(self.params, list(p_WB), quat, tip_depth_m,
                                                    gravity_mps2=self.gravity_mps2)
            except TrimInfeasible as e:
                raise TrimInfeasible(f"{self.loaded.path}: {e}") from None
        return self._trims[key]


@dataclasses.dataclass
class BuiltDiagram:
    diagram: object
    handles: SmorsPlantHandles
    state_logger: object
    time_step_s: float
    loggers: dict = dataclasses.field(default_factory=dict)  # name -> VectorLogSink
    systems: dict = dataclasses.field(default_factory=dict)  # name -> System (or a variant's object)
    reference: object = None  # the initial Reference of a commanded vehicle
    trim: Trim | None = None
    holds: list = dataclasses.field(default_factory=list)
    lags: list = dataclasses.field(default_factory=list)  # motor-lag systems, started at the initial command
    # plant.kind "reduced": the simulated ReducedPlant (``handles.plant`` is then a calculator outside the diagram)
    reduced_plant: object = None


def initial_reduced_state(loaded: LoadedScenario, trim: Trim | None = None) -> ReducedState:
    """The scenario's initial state in reduced coordinates."""
    init = loaded.scenario.initial
    if trim is not None:
        q_arms = trim.state.q_arms
    else:
        q_arms = init.arm_curvature_rad or loaded.true_params.per_segment("rest_curvature_rad")
    nu = np.concatenate([init.hub_velocity_mps, init.hub_angular_velocity_radps, np.zeros(6)])
    return ReducedState(init.hub_position_m, quaternion_from_rpy_deg(init.hub_rpy_deg), q_arms, nu)


def check_initial_state(loaded: LoadedScenario, trim: Trim | None) -> None:
    """Refuse (ParameterError) a start with any part of the vehicle inside the ground."""
    from smors_drake.model.kinematics import initial_clearance

    state = initial_reduced_state(loaded, trim)
    lowest = initial_clearance(loaded.true_params, state.p_WB, state.R_WB, state.q_arms)
    if lowest < -1e-9:
        init = loaded.scenario.initial
        raise ParameterError(f"{loaded.path}: key 'initial.hub_position_m' = {init.hub_position_m} (with hub_rpy_deg "
                             f"{init.hub_rpy_deg}): the vehicle starts {-1000 * lowest:.1f} mm inside the ground; "
                             "allowed: every part above z = 0")


def build_diagram(loaded: LoadedScenario) -> BuiltDiagram:
    """The scenario's diagram: the plant, then each variant part, then the actuators of a commanded vehicle."""
    s = loaded.scenario
    builder = DiagramBuilder()
    h = loaded.time_step_s
    body_contact = s.plant.body_ground_contact == "always" or not (s.limits.ground_strike and s.limits.stop)
    reduced = None
    if s.plant.kind == "reduced":
        from smors_drake.model.reduced_plant import ReducedPlant

        # the same vehicle as a MultibodyPlant, outside the diagram: kinematics, layouts, judgement, replay;
        # its SceneGraph in the diagram, the poses driven by the reduced plant's plant_state (live Meshcat,
        # and geometry queries for a plugin)
        handles = build_plant(None, loaded.true_params, s.arm_model, settings=s.plant)
        reduced = builder.AddSystem(ReducedPlant(loaded.true_params, handles, h, s.plant.gravity_mps2,
                                                 substeps=s.plant.reduced_substeps))
        state_port = reduced.GetOutputPort("plant_state")
        builder.AddSystem(handles.scene_graph).set_name("scene_graph")
        to_pose = builder.AddSystem(MultibodyPositionToGeometryPose(handles.plant, input_multibody_state=True))
        to_pose.set_name("plant_state_to_geometry_pose")
        builder.Connect(state_port, to_pose.get_input_port())
        builder.Connect(to_pose.get_output_port(),
                        handles.scene_graph.get_source_pose_port(handles.plant.get_source_id()))
    else:
        handles = build_plant(builder, loaded.true_params, s.arm_model, settings=s.plant,  # the simulated vehicle
                              body_ground_contact=body_contact)
        state_port = handles.plant.get_state_output_port()
    plant = handles.plant
    generalized_forces = []
    if handles.is_soft and reduced is None:
        generalized_forces.append(add_chord_reference(builder, handles).get_output_port())
    ctx = BuildContext(loaded, handles, systems={}, plant_state_port=state_port,
                       tip_contact_port=reduced.GetOutputPort("tip_contact") if reduced is not None else None)
    if reduced is not None:
        ctx.systems["reduced_plant"] = reduced
    loggers = {}
    trim = None
    reference_port = None
    if s.controller.needs_reference:
        ctx.initial_reference = s.reference.initial_reference(ctx)
        reference_port = s.reference.add_to_builder(builder, ctx)
        if s.initial.start_at_hover_trim:
            init = s.initial
            trim = ctx.trim_at(init.hub_position_m, quaternion_from_rpy_deg(init.hub_rpy_deg),
                               ctx.initial_reference.w_end_d)
    check_initial_state(loaded, trim)
    control = s.controller.add_to_builder(builder, ctx, reference_port)
    lags = []
    spatial_forces = []  # output ports of lists of ExternallyAppliedSpatialForce for the plant
    if control is not None:
        split = builder.AddSystem(Demultiplexer([6, 3]))
        split.set_name("control_split")
        builder.Connect(control, split.get_input_port())
        actuators = add_actuators(builder, loaded.true_params, h)
        builder.Connect(split.get_output_port(0), actuators.thrust_command)
        builder.Connect(split.get_output_port(1), actuators.tendon_command)
        if reduced is not None:  # its input map G(q) applies the thrusts and tendon torques itself
            applied = builder.AddSystem(Multiplexer([6, 3]))
            applied.set_name("applied_inputs")
            builder.Connect(actuators.thrust, applied.get_input_port(0))
            builder.Connect(actuators.tendon_torque, applied.get_input_port(1))
            builder.Connect(applied.get_output_port(), reduced.GetInputPort("u"))
        else:
            propellers = add_propellers(builder, handles, connect_forces=False)
            spatial_forces.append(propellers.get_spatial_forces_output_port())
            builder.Connect(actuators.thrust, propellers.get_command_input_port())
            tendons = add_tendons(builder, handles)
            builder.Connect(actuators.tendon_torque, tendons.get_input_port())
            generalized_forces.append(tendons.get_output_port())
            ctx.systems.update(propellers=propellers)
        if actuators.lag is not None:
            lags.append(actuators.lag)
        ctx.logged.update(control=control, thrust=actuators.thrust, tendon_torque=actuators.tendon_torque)
        if reference_port is not None:
            ctx.logged["reference"] = reference_port
    if s.wind_gust.active:
        from smors_drake.systems.disturbance import HubGust

        gust = builder.AddSystem(HubGust(handles.hub.index(), s.wind_gust))
        gust.set_name("wind_gust")
        if reduced is not None:
            builder.Connect(gust.GetOutputPort("force_W"), reduced.GetInputPort("hub_force_W"))
        else:
            spatial_forces.append(gust.GetOutputPort("spatial_forces"))
        ctx.systems["wind_gust"] = gust
    if len(spatial_forces) == 1:
        builder.Connect(spatial_forces[0], plant.get_applied_spatial_force_input_port())
    elif spatial_forces:
        from pydrake.multibody.plant import ExternallyAppliedSpatialForceMultiplexer

        mux = builder.AddSystem(ExternallyAppliedSpatialForceMultiplexer(len(spatial_forces)))
        mux.set_name("spatial_forces")
        for k, port in enumerate(spatial_forces):
            builder.Connect(port, mux.get_input_port(k))
        builder.Connect(mux.get_output_port(), plant.get_applied_spatial_force_input_port())
    if reduced is not None:
        if control is None:  # a passive vehicle: no thrust, no tendon torque
            from pydrake.systems.primitives import ConstantVectorSource

            zero = builder.AddSystem(ConstantVectorSource(np.zeros(9)))
            zero.set_name("no_inputs")
            builder.Connect(zero.get_output_port(), reduced.GetInputPort("u"))
        ctx.logged["tip_contact"] = reduced.GetOutputPort("tip_contact")
        from smors_drake.systems.contact_sensor import TipContactSamples

        tips = builder.AddSystem(TipContactSamples())
        tips.set_name("tip_contact_forces")
        builder.Connect(reduced.GetOutputPort("tip_contact"), tips.get_input_port())
        ctx.systems["tip_contact_forces"] = tips
    else:  # every plant step (the metrics' resolution; simulate.run thins the written logs to log_period_s)
        ctx.logged["contact_force"] = plant.get_generalized_contact_forces_output_port(handles.model_instance)
        if handles.is_soft:  # the ground's force on each tip and where it acts (the replay draws it)
            from smors_drake.systems.contact_sensor import TipContactForces

            tips = builder.AddSystem(TipContactForces(handles))
            tips.set_name("tip_contact_forces")
            builder.Connect(plant.get_contact_results_output_port(), tips.get_input_port())
            ctx.systems["tip_contact_forces"] = tips
    for name, port in ctx.logged.items():
        loggers[name] = LogVectorOutput(port, builder, publish_period=h)
        loggers[name].set_name(f"{name}_logger")
    if generalized_forces:
        connect_generalized_forces(builder, handles, generalized_forces)
    if s.meshcat:
        from pydrake.geometry import Meshcat, MeshcatVisualizer

        meshcat = Meshcat()
        MeshcatVisualizer.AddToBuilder(builder, handles.scene_graph, meshcat)
        ctx.systems["meshcat"] = meshcat
    logger = LogVectorOutput(state_port, builder, publish_period=h)
    logger.set_name("state_logger")
    diagram = builder.Build()
    diagram.set_name(f"smors_{s.name}")
    return BuiltDiagram(diagram, handles, logger, h, loggers, ctx.systems, ctx.initial_reference, trim, ctx.holds,
                        lags, reduced)


def set_initial_state(built: BuiltDiagram, context, state: ReducedState) -> None:
    """Put the plant on the PCC manifold at ``state`` (or the rigid arms' hub pose), and the
    control holds (a controller period longer than the plant step) at the command for it."""
    handles = built.handles
    plant = handles.plant
    if built.reduced_plant is not None:
        from smors_drake.control.law import reduced_state_to_vector

        built.reduced_plant.set_reduced_state(built.reduced_plant.GetMyMutableContextFromRoot(context),
                                              reduced_state_to_vector(state))
    elif handles.is_soft:
        pc = plant.GetMyMutableContextFromRoot(context)
        plant.SetPositions(pc, augmented_positions(handles, state))
        J, _ = velocity_map(handles, state)
        plant.SetVelocities(pc, J @ state.nu)
    else:
        pc = plant.GetMyMutableContextFromRoot(context)
        X = RigidTransform(RotationMatrix(state.R_WB), state.p_WB)
        plant.SetFreeBodyPose(pc, handles.hub, X)
        v = np.zeros(plant.num_velocities())
        fv = handles.floating_joint.velocity_start()
        v[fv : fv + 3] = state.R_WB @ state.nu[3:6]
        v[fv + 3 : fv + 6] = state.nu[0:3]
        plant.SetVelocities(pc, v)
    for system in built.holds + built.lags:
        # A control hold outputs its input at t = 0 itself; its stored sample (Drake's default zero) is set
        # to the command for this state too, so nothing reads a zero command. The motors start at the
        # (saturated) command of the initial state.
        sc = system.GetMyMutableContextFromRoot(context)
        sc.SetDiscreteState(system.get_input_port().Eval(sc))
