"""Scenario -> Drake Diagram.

Passive vehicle: MultibodyPlant + SceneGraph (hydroelastic ground contact), the
PCC chord reference and reaction that hold the soft arms on the manifold, and
a logger of the plant state at every plant step.

Closed loop (``controller.enabled``), all ports connected by name:

    plant state -> controller -> [ZOH] -> rotors -> propellers -> plant
                                               \\-> tendons -> plant (generalized forces)
    setpoint_reference -> controller.reference

The controller reads the plant state and converts it to the reduced state inside its
compiled law (``systems.state.plant_state_layout``); ``systems.state.add_reduced_state``
is the same map as a system, for other uses.

Sampling: the discrete plant evaluates its inputs once per step and holds them
over the step, so a control period equal to the plant step is a zero-order hold
with no added delay, and the controller is connected directly. A longer period
inserts a ZeroOrderHold of that period (which, like any sampled controller,
then acts one plant step after it samples).
"""

import dataclasses

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, ZeroOrderHold

from smors_drake.model.plant import SmorsPlantHandles, add_chord_reference, build_plant, connect_generalized_forces
from smors_drake.model.reduced import ReducedState, augmented_positions, velocity_map
from smors_drake.model.trim import Trim, rest_tip_depths, solve_hover_trim
from smors_drake.scenario import LoadedScenario
from smors_drake.systems.actuation import add_propellers, add_tendons
from smors_drake.systems.controller import SmorsController
from smors_drake.systems.references import Reference, add_setpoint_source, setpoint
from smors_drake.systems.rotors import RotorSystem


@dataclasses.dataclass
class BuiltDiagram:
    diagram: object
    handles: SmorsPlantHandles
    state_logger: object
    time_step_s: float
    loggers: dict = dataclasses.field(default_factory=dict)  # name -> VectorLogSink
    systems: dict = dataclasses.field(default_factory=dict)  # name -> System
    reference: Reference | None = None
    trim: Trim | None = None


def _rotation(rpy_deg) -> np.ndarray:
    return RotationMatrix(RollPitchYaw(np.radians(rpy_deg))).matrix()


def _quaternion(rpy_deg) -> np.ndarray:
    """[w, x, y, z] of a roll-pitch-yaw given in degrees."""
    return RotationMatrix(RollPitchYaw(np.radians(rpy_deg))).ToQuaternion().wxyz()


def initial_reduced_state(loaded: LoadedScenario, trim: Trim | None = None) -> ReducedState:
    """The scenario's initial state in reduced coordinates."""
    init = loaded.scenario.initial
    if trim is not None:
        q_arms = trim.state.q_arms
    else:
        q_arms = init.arm_curvature_rad or loaded.params.per_segment("rest_curvature_rad")
    nu = np.concatenate([init.hub_velocity_mps, init.hub_angular_velocity_radps, np.zeros(6)])
    return ReducedState(init.hub_position_m, _quaternion(init.hub_rpy_deg), q_arms, nu)


def setpoint_reference(loaded: LoadedScenario) -> Reference:
    sp = loaded.scenario.controller.setpoint
    depth = np.asarray(sp.arm_tip_depth_m, float) if sp.arm_tip_depth_m else rest_tip_depths(loaded.params)
    return setpoint(sp.position_m, _rotation(sp.rpy_deg), depth)


def build_passive_diagram(loaded: LoadedScenario) -> BuiltDiagram:
    """Plant + SceneGraph + chord reference + state logger, no actuation."""
    return build_diagram(loaded, controlled=False)


def build_diagram(loaded: LoadedScenario, controlled: bool | None = None) -> BuiltDiagram:
    """The scenario's diagram: passive, or closed loop when its controller is enabled."""
    s = loaded.scenario
    controlled = s.controller.enabled if controlled is None else controlled
    builder = DiagramBuilder()
    h = loaded.time_step_s
    handles = build_plant(builder, loaded.params, s.arm_model, time_step_s=h)
    plant = handles.plant
    generalized_forces = []
    if handles.is_soft:
        generalized_forces.append(add_chord_reference(builder, handles).get_output_port())
    loggers, systems = {}, {}
    reference = trim = None
    if controlled:
        from smors_drake.systems.state import plant_state_layout

        reference = setpoint_reference(loaded)
        if s.initial.start_at_hover_trim:
            init = s.initial
            trim = solve_hover_trim(loaded.params, init.hub_position_m, _quaternion(init.hub_rpy_deg),
                                    reference.w_end_d)
        tendon_hover = None
        if s.controller.gains.arm_control == "impedance":
            sp = s.controller.setpoint
            tendon_hover = (trim or solve_hover_trim(loaded.params, sp.position_m, _quaternion(sp.rpy_deg),
                                                     reference.w_end_d)).u[6:]
        controller = builder.AddSystem(
            SmorsController(loaded.params, s.controller.gains, reference, s.controller.allocation, tendon_hover,
                            plant_state_layout(handles))
        )
        controller.set_name("controller")
        if s.controller.reference == "bouncing_ball":
            from pydrake.systems.primitives import TrajectorySource

            from smors_drake.systems.trajectories import BouncingBall, bouncing_ball_reference

            ball = BouncingBall(s.controller.bouncing_ball, loaded.params.plant.gravity_mps2)
            trajectory = bouncing_ball_reference(ball, s.controller.setpoint.position_m, s.duration_s + 0.01,
                                                 reference.w_end_d)
            source = builder.AddSystem(TrajectorySource(trajectory))
            source.set_name("bouncing_ball_reference")
            systems["ball"] = ball
        else:
            source = add_setpoint_source(builder, reference)
        builder.Connect(plant.get_state_output_port(), controller.GetInputPort("plant_state"))
        builder.Connect(source.get_output_port(), controller.GetInputPort("reference"))
        control = controller.GetOutputPort("control")
        if round(s.controller.period_s / h) > 1:
            zoh = builder.AddSystem(ZeroOrderHold(s.controller.period_s, 9))
            zoh.set_name("control_zoh")
            builder.Connect(control, zoh.get_input_port())
            control = zoh.get_output_port()
            systems["control_zoh"] = zoh
        from pydrake.systems.primitives import Demultiplexer

        split = builder.AddSystem(Demultiplexer([6, 3]))
        split.set_name("control_split")
        builder.Connect(control, split.get_input_port())
        rotors = builder.AddSystem(RotorSystem(loaded.params))
        rotors.set_name("rotors")
        builder.Connect(split.get_output_port(0), rotors.GetInputPort("thrust_command"))
        propellers = add_propellers(builder, handles)
        builder.Connect(rotors.GetOutputPort("thrust"), propellers.get_command_input_port())
        tendons = add_tendons(builder, handles)
        builder.Connect(split.get_output_port(1), tendons.get_input_port())
        generalized_forces.append(tendons.get_output_port())
        systems.update(controller=controller, rotors=rotors, propellers=propellers)
        for name, port in (
            ("control", control),
            ("thrust", rotors.GetOutputPort("thrust")),
            ("reference", source.get_output_port()),
        ):
            loggers[name] = LogVectorOutput(port, builder, publish_period=loaded.log_period_s)
            loggers[name].set_name(f"{name}_logger")
    if generalized_forces:
        connect_generalized_forces(builder, handles, generalized_forces)
    if s.meshcat:
        from pydrake.geometry import Meshcat, MeshcatVisualizer

        meshcat = Meshcat()
        MeshcatVisualizer.AddToBuilder(builder, handles.scene_graph, meshcat)
        systems["meshcat"] = meshcat
    logger = LogVectorOutput(plant.get_state_output_port(), builder, publish_period=loaded.log_period_s)
    logger.set_name("state_logger")
    diagram = builder.Build()
    diagram.set_name(f"smors_{s.name}")
    return BuiltDiagram(diagram, handles, logger, h, loggers, systems, reference, trim)


def set_initial_state(built: BuiltDiagram, context, state: ReducedState) -> None:
    """Put the plant on the PCC manifold at ``state`` (or the rigid arms' hub pose), and a
    control hold (controller period longer than the plant step) at the command for it."""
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
    zoh = built.systems.get("control_zoh")
    if zoh is not None:
        # The hold's first discrete update happens at t = 0 together with the plant's first step,
        # which uses the hold's value from before it: start it at the command for this state
        # (Drake's default is zero, i.e. no thrust during the first plant step).
        zc = zoh.GetMyMutableContextFromRoot(context)
        zc.SetDiscreteState(zoh.get_input_port().Eval(zc))
