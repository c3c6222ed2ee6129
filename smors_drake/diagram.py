"""Scenario -> Drake Diagram.

Every diagram has the plant and a logger of its state. The scenario's variant parts add themselves
(``variants.base``), all ports connected by name:

    plant.kind.add_to_builder             -> a PlantPart: state, tip contact and the inputs of the plant
                                             (!MultibodyChain: the MultibodyPlant + SceneGraph; !ReducedCoordinates)
    reference.add_to_builder              -> the 36-vector reference port
    controller.add_to_builder(reference)  -> the 9-vector command port, or None (passive)

and a commanded vehicle gets its actuators, whose applied signals the plant part takes:

    command -> [6 | 3] -> rotor saturation [-> motor lag] -> thrust        -> PlantPart.connect_actuators
                      \\-> tendon saturation                -> tendon_torque /

Sampling: the discrete plant evaluates its inputs once per step and holds them over the
step, so a control period equal to the plant step needs no hold; a controller with a
longer period adds a zero-delay ``SampleHold`` (``BuildContext.holds``: the command of x(t_k)
acts from t_k, at every plant step), which is started at the command of the initial state.
"""

import dataclasses
import html
import re

import numpy as np
from pydrake.math import RotationMatrix
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Demultiplexer, LogVectorOutput

from smors_drake.model.plant import SmorsPlantHandles
from smors_drake.model.reduced import ReducedState
from smors_drake.model.trim import Trim, TrimInfeasible, solve_hover_trim
from smors_drake.scenario import LoadedScenario
from smors_drake.so3 import quaternion_from_rpy_deg
from smors_drake.systems.rotors import add_actuators
from smors_drake.variants.base import PlantPart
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
    plant: PlantPart = None  # the plant kind's part: its typed ports

    @property
    def plant_state_port(self):
        """The plant state [q; v] in ``handles.plant``'s layout, on every plant kind."""
        return self.plant.state

    @property
    def tip_contact_port(self):
        """The ground's force on each soft-arm tip and where it acts (18, N and m, W), on every plant kind."""
        return self.plant.tip_contact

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
    plant: PlantPart = None  # the plant kind's part (``plant.system`` is what is simulated)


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


def build_diagram(loaded: LoadedScenario, meshcat=None) -> BuiltDiagram:
    """The scenario's diagram: the plant kind's part, then each variant part, then the actuators of a
    commanded vehicle.

    ``meshcat``: a ``pydrake.geometry.Meshcat`` to show the run in live (e.g. ``StartMeshcat()`` in a
    notebook); its ``MeshcatVisualizer`` is ``systems["meshcat_visualizer"]`` (``StartRecording()`` before
    the run, ``PublishRecording()`` after it, for a replay in that browser tab). Without one, a scenario
    with ``meshcat: true`` starts its own. The diagram's systems are ``systems``, by name.

    Example::

        from smors_drake import build_diagram, load_scenario

        built = build_diagram(load_scenario("diagrams/hover.yaml"))
        print(built.diagram.get_name(), sorted(built.systems))
    """
    s = loaded.scenario
    builder = DiagramBuilder()
    h = loaded.time_step_s
    part = s.plant.kind.add_to_builder(builder, loaded)
    handles = part.handles
    ctx = BuildContext(loaded, handles, systems=dict(part.systems), plant=part)
    trim = None
    reference_port = None
    if s.controller.needs_reference:
        ctx.initial_reference = s.reference.initial_reference(ctx)
        if s.initial.start_at_reference:  # the hub starts on the reference (the scenario's values are not used)
            s.initial.hub_position_m = [float(v) for v in ctx.initial_reference.p_d]
            s.initial.hub_velocity_mps = [float(v) for v in ctx.initial_reference.v_d]
        reference_port = s.reference.add_to_builder(builder, ctx)
        if s.initial.start_at_hover_trim:
            init = s.initial
            trim = ctx.trim_at(init.hub_position_m, quaternion_from_rpy_deg(init.hub_rpy_deg),
                               ctx.initial_reference.w_end_d)
    check_initial_state(loaded, trim)
    control = s.controller.add_to_builder(builder, ctx, reference_port)
    lags = []
    if control is not None:
        split = builder.AddNamedSystem("control_split", Demultiplexer([6, 3]))
        builder.Connect(control, split.get_input_port())
        actuators = add_actuators(builder, loaded.true_params, h)
        builder.Connect(split.get_output_port(0), actuators.thrust_command)
        builder.Connect(split.get_output_port(1), actuators.tendon_command)
        part.connect_actuators(builder, actuators.thrust, actuators.tendon_torque)
        if actuators.lag is not None:
            lags.append(actuators.lag)
        ctx.logged.update(control=control, thrust=actuators.thrust, tendon_torque=actuators.tendon_torque)
        if reference_port is not None:
            ctx.logged["reference"] = reference_port
    else:
        part.connect_actuators(builder, None, None)
    ctx.systems.update(part.systems)  # what the part added while the actuators were connected
    if s.wind_gust.active:
        from smors_drake.systems.disturbance import HubGust

        gust = builder.AddNamedSystem("wind_gust", HubGust(handles.hub.index(), s.wind_gust))
        part.connect_hub_force(builder, gust)
        ctx.systems["wind_gust"] = gust
    part.finish(builder)
    ctx.logged.update(part.logged)  # every plant step (the metrics' resolution; simulate.run thins the logs)
    loggers = {}
    for name, port in ctx.logged.items():
        loggers[name] = LogVectorOutput(port, builder, publish_period=h)
        loggers[name].set_name(f"{name}_logger")
    if s.meshcat or meshcat is not None:
        from pydrake.geometry import Meshcat, MeshcatVisualizer

        meshcat = meshcat if meshcat is not None else Meshcat()
        ctx.systems["meshcat_visualizer"] = MeshcatVisualizer.AddToBuilder(builder, handles.scene_graph, meshcat)
        ctx.systems["meshcat"] = meshcat
    logger = LogVectorOutput(part.state, builder, publish_period=h)
    logger.set_name("state_logger")
    diagram = builder.Build()
    diagram.set_name(f"smors_{s.name}")
    return BuiltDiagram(diagram, handles, logger, h, loggers, ctx.systems, ctx.initial_reference, trim, ctx.holds,
                        lags, part)


def set_initial_state(built: BuiltDiagram, context, state: ReducedState) -> None:
    """Put the plant at ``state`` (the plant kind's ``set_state``), and the control holds (a controller period
    longer than the plant step) and motor lags at the command for it."""
    built.plant.set_state(context, state)
    for system in built.holds + built.lags:
        # A control hold outputs its input at t = 0 itself; its stored sample (Drake's default zero) is set
        # to the command for this state too, so nothing reads a zero command. The motors start at the
        # (saturated) command of the initial state.
        sc = system.GetMyMutableContextFromRoot(context)
        sc.SetDiscreteState(system.get_input_port().Eval(sc))


# The report's overview of a diagram: its systems collected in these blocks (by name: a name equal to an entry,
# or starting with one that ends in "_", or ending with one that starts with "_"); a system of no block is a
# block of its own, and an unnamed one (Drake's "drake/systems/...@address") joins the block it feeds.
OVERVIEW_BLOCKS = {
    "plant": ("plant", "scene_graph", "reduced_plant", "reduced_state", "to_plant_state", "spatial_forces",
              "plant_state_to_geometry_pose", "pcc_chord_"),
    "reference": ("_reference", "free_flight", "altitude_hold"),
    "controller": ("controller", "control_split", "control_hold"),
    "actuators": ("rotor_saturation", "tendon_saturation", "motor_lag", "propellers", "tendons",
                  "generalized_force_sum", "applied_inputs", "no_inputs"),
    "sensing": ("tip_contact_forces", "tip_contact_sensor", "no_tip_contact", "state_estimate_noise"),
    "disturbance": ("wind_gust",),
    "loggers": ("_logger",),
}


def _block_of(name: str) -> str | None:
    for block, entries in OVERVIEW_BLOCKS.items():
        for e in entries:
            if name == e or (e.endswith("_") and name.startswith(e)) or (e.startswith("_") and name.endswith(e)):
                return block
    return None


def overview_dot(diagram) -> str:
    """A Graphviz DOT of ``diagram`` with its subsystems collapsed into the blocks of ``OVERVIEW_BLOCKS``:
    one node per block (its systems listed small), one edge per pair of connected blocks labelled with the
    signals it carries (output port names). The full graph is ``GetGraphvizString``."""
    systems = diagram.GetSystems()
    connections = diagram.connection_map()  # (input system, input index) -> (output system, output index)
    block = {}
    for s in systems:
        b = _block_of(s.get_name())
        if b is not None or "@" not in s.get_name():
            block[s.get_name()] = b or s.get_name()
    for _ in range(len(systems)):  # unnamed systems join the block they feed (chains of them too)
        for (to, _i), (frm, _o) in connections.items():
            if frm.get_name() not in block and to.get_name() in block:
                block[frm.get_name()] = block[to.get_name()]
    for s in systems:
        block.setdefault(s.get_name(), s.get_name())
    members: dict[str, list[str]] = {}
    for s in systems:
        name = s.get_name()
        members.setdefault(block[name], []).append(type(s).__name__ if "@" in name else name)
    edges: dict[tuple[str, str], list[str]] = {}
    for (to, i), (frm, o) in sorted(connections.items(), key=lambda kv: (kv[1][0].get_name(), int(kv[1][1]))):
        a, b = block[frm.get_name()], block[to.get_name()]
        if a != b:
            signals = edges.setdefault((a, b), [])
            port = frm.get_output_port(o).get_name()
            if re.fullmatch(r"[yu]\d*", port):  # a primitive's port name says nothing: the receiving port's
                port = to.get_input_port(int(i)).get_name()
                if re.fullmatch(r"[yu]\d*", port):
                    port = frm.get_name() if "@" not in frm.get_name() else type(frm).__name__
            if port not in signals:
                signals.append(port)
    order = [b for b in OVERVIEW_BLOCKS if b in members] + sorted(b for b in members if b not in OVERVIEW_BLOCKS)

    def quoted(text: str) -> str:
        return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'

    lines = ["digraph overview {", "  rankdir=TB; nodesep=0.4; ranksep=0.45;",
             '  node [shape=box, style="rounded,filled", fillcolor="#eef3fb", fontname="sans-serif", fontsize=12];',
             '  edge [fontname="sans-serif", fontsize=9, color="#555555"];']
    for b in order:
        names = members[b]
        shown = ", ".join(names[:4]) + (f" +{len(names) - 4} more" if len(names) > 4 else "")
        label = f"<<b>{b}</b><br/><font point-size='9'>{html.escape(shown, quote=False)}</font>>"
        lines.append(f"  {quoted(b)} [label={label}];")
    for (a, b), signals in edges.items():
        text = ", ".join(signals[:3]) + (f" +{len(signals) - 3}" if len(signals) > 3 else "")
        style = ', style=dashed, color="#999999", fontcolor="#777777"' if b == "loggers" else ""
        lines.append(f"  {quoted(a)} -> {quoted(b)} [label={quoted(text)}{style}];")
    lines.append("}")
    return "\n".join(lines) + "\n"
