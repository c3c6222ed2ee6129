"""The augmented-rigid-chain MultibodyPlant of SMORS.

Structure (paper, section Kinematics, Table DHparameters):

* a floating hub (body ``hub``, frame B at O_B), carrying the three rigid-arm
  rotors (i = 2, 4, 6) in its inertia, with propeller frames
  X_BP = [R_z((i-1) pi/3) R_x(alpha), R_z((i-1) pi/3) [l 0 0]];
* three soft arms (i = 1, 3, 5), each two PCC segments j = 1, 2; every segment
  is the chain revolute(theta_1) - prismatic(d_2) - prismatic(d_3) -
  revolute(theta_4) about/along the arm's bending axis y / chord x, with the
  segment mass on the body between the prismatics (the chord midpoint). The
  propeller + motor body sits at the end of segment 1 (propeller frame tilted
  by R_x(-alpha)); the tip pad at the end of segment 2.

The PCC manifold xi = m(q) is held by the plant itself:

* coupler constraints theta_4 = theta_1 and d_3 = d_2 (SAP constraints, so the
  plant must be discrete with a SAP-family contact approximation);
* the chord relation d_2 = (L/2) sinc(theta_1) by an implicit PD actuator on
  d_2 whose desired state comes from a ``SymbolicVectorSystem`` of the plant
  state (C++ evaluation, no Python in the step loop): see
  ``add_chord_reference``.

Bending elasticity is a ``RevoluteSpring`` of stiffness 2k on each revolute,
nominal angle q0/2, and bending damping a joint damping of 2d on each: on the
manifold this is exactly the elastic energy 1/2 k (q - q0)^2 and the
dissipation d qdot^2 of a segment in curvature space.
"""

import dataclasses
import logging
import math

import numpy as np
from pydrake.geometry import (
    AddCompliantHydroelasticProperties,
    AddContactMaterial,
    AddRigidHydroelasticProperties,
    Box,
    Capsule,
    CollisionFilterDeclaration,
    Cylinder,
    GeometrySet,
    HalfSpace,
    ProximityProperties,
    Sphere,
)
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import (
    AddMultibodyPlant,
    CoulombFriction,
    MultibodyPlantConfig,
)
from pydrake.multibody.tree import (
    PdControllerGains,
    PrismaticJoint,
    QuaternionFloatingJoint,
    RevoluteJoint,
    RevoluteSpring,
    RotationalInertia,
    SpatialInertia,
    UnitInertia,
    WeldJoint,
)
from pydrake.symbolic import Expression, Variable
from pydrake.systems.primitives import Adder, DiscreteTimeDelay, Multiplexer, SymbolicVectorSystem

from smors_drake import pcc
from smors_drake.params import VehicleParams


class _DropDeformableHalfSpaceWarning(logging.Filter):
    """Drake warns, at every context creation, that rigid half-spaces take no part in
    *deformable* contact; SMORS has no deformable bodies, so the line is noise."""

    def filter(self, record: logging.LogRecord) -> bool:
        return "half spaces are not currently supported for deformable contact" not in record.getMessage()


logging.getLogger("drake").addFilter(_DropDeformableHalfSpaceWarning())

SOFT_ARMS = (1, 3, 5)
RIGID_ARMS = (2, 4, 6)
ARM_MODELS = ("pcc", "rigid")

# Colours (RGBA) for the visual geometry.
_HUB_RGBA = np.array([0.15, 0.15, 0.15, 1.0])
_SOFT_RGBA = np.array([0.95, 0.55, 0.1, 1.0])
_ROTOR_RGBA = np.array([0.3, 0.5, 0.9, 0.5])
_TIP_RGBA = np.array([0.1, 0.1, 0.1, 1.0])


@dataclasses.dataclass
class SegmentHandles:
    """Joints and bodies of one augmented segment (arm ``arm``, segment ``j``)."""

    arm: int
    j: int
    length_m: float
    revolute1: object
    prismatic2: object
    prismatic3: object
    revolute4: object
    end_body: object
    # Indices of [theta_1, d_2, d_3, theta_4] in the plant's q and v.
    q_indices: np.ndarray = None
    v_indices: np.ndarray = None


@dataclasses.dataclass
class SmorsPlantHandles:
    """What the rest of the toolbox needs to know about a built SMORS plant."""

    plant: object
    scene_graph: object
    model_instance: object
    params: VehicleParams
    arm_model: str
    hub: object
    floating_joint: object
    segments: list  # six SegmentHandles in the order (1,1),(1,2),(3,1),...,(5,2)
    propeller_bodies: dict  # rotor i -> Body that carries it
    X_BodyP: dict  # rotor i -> RigidTransform of the propeller frame in that body
    propeller_frames: dict  # rotor i -> Frame (after Finalize)
    tip_frames: dict  # soft arm i -> Frame at the tip centre
    chord_actuators: list  # JointActuator on prismatic2 of each segment (pcc only)
    # (6, 4) plant q / v indices of [theta_1, d_2, d_3, theta_4] per segment, and (6,) lengths.
    segment_q_indices: np.ndarray = None
    segment_v_indices: np.ndarray = None
    segment_lengths: np.ndarray = None

    @property
    def is_soft(self) -> bool:
        return self.arm_model == "pcc"


def _hub_spatial_inertia(params: VehicleParams) -> SpatialInertia:
    """Hub plus the three rigid-arm rotors (point-like cylinders at l), about O_B."""
    Ixx, Iyy, Izz = params.hub.inertia_kgm2
    M = SpatialInertia(
        params.hub.mass_kg,
        np.zeros(3),
        UnitInertia(Ixx / params.hub.mass_kg, Iyy / params.hub.mass_kg, Izz / params.hub.mass_kg),
    )
    for i in RIGID_ARMS:
        _, p_BP = pcc.rigid_arm_pose(i, params.rotor.rigid_arm_length_m, params.rotor.tilt_rad)
        M += _rotor_spatial_inertia(params).Shift(-p_BP)
    return M


def _rotor_spatial_inertia(params: VehicleParams) -> SpatialInertia:
    """A motor + propeller as a solid cylinder (r 2 cm, h 3 cm), about its centre."""
    return SpatialInertia(
        params.rotor.mass_kg,
        np.zeros(3),
        UnitInertia.SolidCylinder(0.02, 0.03, [0.0, 0.0, 1.0]),
    )


def _segment_mid_inertia(seg) -> SpatialInertia:
    """Segment mass as a slender rod of the segment length along the chord (x)."""
    L, m = seg.length_m, seg.mass_kg
    I_rod = m * L * L / 12.0
    return SpatialInertia.MakeFromCentralInertia(
        m, np.zeros(3), RotationalInertia(m * 1e-4, I_rod, I_rod)
    )


def _compliant(modulus: float, resolution: float, contact) -> ProximityProperties:
    props = ProximityProperties()
    AddCompliantHydroelasticProperties(resolution, modulus, props)
    AddContactMaterial(
        dissipation=contact.hunt_crossley_dissipation_s_per_m,
        point_stiffness=modulus * resolution,
        friction=CoulombFriction(contact.static_friction, contact.dynamic_friction),
        properties=props,
    )
    return props


def add_ground(plant, params: VehicleParams) -> None:
    """A rigid hydroelastic half-space z <= 0 on the world body."""
    c = params.contact
    props = ProximityProperties()
    AddRigidHydroelasticProperties(props)
    AddContactMaterial(
        dissipation=c.hunt_crossley_dissipation_s_per_m,
        point_stiffness=c.body_hydroelastic_modulus_Pa * 0.01,
        friction=CoulombFriction(c.static_friction, c.dynamic_friction),
        properties=props,
    )
    plant.RegisterCollisionGeometry(plant.world_body(), RigidTransform(), HalfSpace(), "ground_collision", props)
    plant.RegisterVisualGeometry(
        plant.world_body(),
        RigidTransform([10.0, 0, -0.005]),
        Box(40.0, 20.0, 0.01),  # m: covers a 10 m forward jump and more
        "ground_visual",
        np.array([0.8, 0.8, 0.75, 1.0]),
    )


def add_smors(plant, params: VehicleParams, arm_model: str = "pcc", name: str = "smors",
              chord_visuals: bool = True):
    """Add one SMORS vehicle to an unfinalized ``plant``.

    Args:
        plant: a MultibodyPlant registered with a SceneGraph (for geometry).
        params: validated vehicle parameters.
        arm_model: "pcc" (augmented soft arms, 24 joints) or "rigid" (the same
            bodies welded at the rest curvature: the cost-of-softness baseline).
        name: model instance name.
        chord_visuals: draw each soft segment along its chord (rigid geometry cannot follow
            the arc; the replay draws the arcs itself and turns these off).

    Returns:
        SmorsPlantHandles (frames and indices are completed by ``finalize``).
    """
    if arm_model not in ARM_MODELS:
        raise ValueError(f"arm_model must be one of {ARM_MODELS}, got {arm_model!r}")
    soft = arm_model == "pcc"
    mi = plant.AddModelInstance(name)
    hub = plant.AddRigidBody("hub", mi, _hub_spatial_inertia(params))
    floating = plant.AddJoint(
        QuaternionFloatingJoint("hub_floating", plant.world_frame(), hub.body_frame())
    )
    contact = params.contact
    has_geometry = plant.geometry_source_is_registered()

    body_props = _compliant(contact.body_hydroelastic_modulus_Pa, 0.02, contact)
    rotor_props = _compliant(contact.body_hydroelastic_modulus_Pa, 0.05, contact)
    tip_props = _compliant(
        contact.tip_hydroelastic_modulus_Pa, params.soft_arm.tip_radius_m / 2, contact
    )

    propeller_bodies, X_BodyP = {}, {}
    hub_shape = Cylinder(params.hub.radius_m, params.hub.height_m)
    if has_geometry:
        plant.RegisterVisualGeometry(hub, RigidTransform(), hub_shape, "hub_visual", _HUB_RGBA)
        plant.RegisterCollisionGeometry(hub, RigidTransform(), hub_shape, "hub_collision", body_props)
    rotor_disc = Cylinder(params.rotor.propeller_radius_m, 0.01)
    for i in RIGID_ARMS:
        R_BP, p_BP = pcc.rigid_arm_pose(i, params.rotor.rigid_arm_length_m, params.rotor.tilt_rad)
        X_BP = RigidTransform(RotationMatrix(R_BP), p_BP)
        propeller_bodies[i], X_BodyP[i] = hub, X_BP
        if has_geometry:
            psi = pcc.arm_yaw(i)
            X_tube = RigidTransform(
                RotationMatrix.MakeZRotation(psi) @ RotationMatrix.MakeYRotation(math.pi / 2),
                pcc.rot_z(psi) @ np.array([params.rotor.rigid_arm_length_m / 2, 0, 0]),
            )
            plant.RegisterVisualGeometry(
                hub, X_tube, Cylinder(0.008, params.rotor.rigid_arm_length_m), f"arm{i}_tube", _HUB_RGBA
            )
            plant.RegisterVisualGeometry(hub, X_BP, rotor_disc, f"rotor{i}_visual", _ROTOR_RGBA)
            plant.RegisterCollisionGeometry(hub, X_BP, rotor_disc, f"rotor{i}_collision", rotor_props)

    segments = []
    for i in SOFT_ARMS:
        psi = pcc.arm_yaw(i)
        X_BA = RigidTransform(
            RotationMatrix.MakeZRotation(psi),
            pcc.rot_z(psi) @ np.array([params.soft_arm.root_offset_m, 0.0, 0.0]),
        )
        parent_frame = plant.AddFrame(
            _fixed_frame(f"arm{i}_root", hub.body_frame(), X_BA)
        )
        for j, seg in enumerate(params.segments, start=1):
            pre = f"arm{i}_seg{j}"
            theta0, d0 = seg.rest_curvature_rad / 2, float(
                pcc.chord_half_length(seg.rest_curvature_rad / 2, seg.length_m)
            )
            base = plant.AddRigidBody(f"{pre}_base", mi, SpatialInertia.Zero())
            mid = plant.AddRigidBody(f"{pre}_mid", mi, _segment_mid_inertia(seg))
            chord_end = plant.AddRigidBody(f"{pre}_chord_end", mi, SpatialInertia.Zero())
            if j == 1:
                end_inertia = _rotor_spatial_inertia(params)
            else:
                end_inertia = SpatialInertia.SolidSphereWithMass(
                    params.soft_arm.tip_mass_kg, params.soft_arm.tip_radius_m
                )
            end = plant.AddRigidBody(f"{pre}_end", mi, end_inertia)
            if soft:
                k_rev, d_rev = 2.0 * seg.bending_stiffness_Nm_per_rad, 2.0 * seg.bending_damping_Nms_per_rad
                j1 = plant.AddJoint(
                    RevoluteJoint(f"{pre}_revolute1", parent_frame, base.body_frame(), [0, 1, 0], d_rev)
                )
                j2 = plant.AddJoint(
                    PrismaticJoint(f"{pre}_prismatic2", base.body_frame(), mid.body_frame(), [1, 0, 0])
                )
                j3 = plant.AddJoint(
                    PrismaticJoint(f"{pre}_prismatic3", mid.body_frame(), chord_end.body_frame(), [1, 0, 0])
                )
                j4 = plant.AddJoint(
                    RevoluteJoint(f"{pre}_revolute4", chord_end.body_frame(), end.body_frame(), [0, 1, 0], d_rev)
                )
                for jr in (j1, j4):
                    jr.set_default_angle(theta0)
                    plant.AddForceElement(RevoluteSpring(jr, theta0, k_rev))
                for jp in (j2, j3):
                    jp.set_default_translation(d0)
            else:
                j1 = plant.AddJoint(WeldJoint(f"{pre}_weld1", parent_frame, base.body_frame(),
                                              RigidTransform(RotationMatrix.MakeYRotation(theta0))))
                j2 = plant.AddJoint(WeldJoint(f"{pre}_weld2", base.body_frame(), mid.body_frame(),
                                              RigidTransform([d0, 0, 0])))
                j3 = plant.AddJoint(WeldJoint(f"{pre}_weld3", mid.body_frame(), chord_end.body_frame(),
                                              RigidTransform([d0, 0, 0])))
                j4 = plant.AddJoint(WeldJoint(f"{pre}_weld4", chord_end.body_frame(), end.body_frame(),
                                              RigidTransform(RotationMatrix.MakeYRotation(theta0))))
            segments.append(SegmentHandles(i, j, seg.length_m, j1, j2, j3, j4, end))
            if has_geometry and chord_visuals:
                _register_segment_visuals(plant, pre, seg, base, chord_end, d0)
            if j == 1:
                X_EP = RigidTransform(RotationMatrix.MakeXRotation(-params.rotor.tilt_rad))
                propeller_bodies[i], X_BodyP[i] = end, X_EP
                if has_geometry:
                    plant.RegisterVisualGeometry(end, X_EP, rotor_disc, f"rotor{i}_visual", _ROTOR_RGBA)
                    plant.RegisterCollisionGeometry(end, X_EP, rotor_disc, f"rotor{i}_collision", rotor_props)
            else:
                if has_geometry:
                    tip = Sphere(params.soft_arm.tip_radius_m)
                    plant.RegisterVisualGeometry(end, RigidTransform(), tip, f"tip{i}_visual", _TIP_RGBA)
                    plant.RegisterCollisionGeometry(end, RigidTransform(), tip, f"tip{i}_collision", tip_props)
            parent_frame = end.body_frame()

    chord_actuators = []
    if soft:
        for s in segments:
            plant.AddCouplerConstraint(s.revolute4, s.revolute1, 1.0, 0.0)
            plant.AddCouplerConstraint(s.prismatic3, s.prismatic2, 1.0, 0.0)
            act = plant.AddJointActuator(f"arm{s.arm}_seg{s.j}_chord", s.prismatic2)
            act.set_controller_gains(
                PdControllerGains(p=params.plant.chord_stiffness_N_per_m, d=params.plant.chord_damping_Ns_per_m)
            )
            chord_actuators.append(act)

    return SmorsPlantHandles(
        plant=plant,
        scene_graph=None,
        model_instance=mi,
        params=params,
        arm_model=arm_model,
        hub=hub,
        floating_joint=floating,
        segments=segments,
        propeller_bodies=propeller_bodies,
        X_BodyP=X_BodyP,
        propeller_frames={},
        tip_frames={},
        chord_actuators=chord_actuators,
    )


def _fixed_frame(name, parent_frame, X):
    from pydrake.multibody.tree import FixedOffsetFrame

    return FixedOffsetFrame(name, parent_frame, X)


def _register_segment_visuals(plant, pre, seg, base, chord_end, d0):
    """Draw the segment along its chord, one capsule half on each chord-end body.

    The chord is within the sagitta L q / 8 (1.2 cm at L = 0.2 m, q = 0.5) of the arc.
    """
    radius = 0.012
    half = Capsule(radius, max(d0, 1e-3))
    X_on_base = RigidTransform(RotationMatrix.MakeYRotation(math.pi / 2), [d0 / 2, 0, 0])
    X_on_end = RigidTransform(RotationMatrix.MakeYRotation(math.pi / 2), [-d0 / 2, 0, 0])
    plant.RegisterVisualGeometry(base, X_on_base, half, f"{pre}_visual_a", _SOFT_RGBA)
    plant.RegisterVisualGeometry(chord_end, X_on_end, half, f"{pre}_visual_b", _SOFT_RGBA)


def exclude_self_collisions(handles: SmorsPlantHandles) -> None:
    """The vehicle touches the ground, never itself (arms never reach the hub)."""
    plant, sg = handles.plant, handles.scene_graph
    bodies = [plant.get_body(b) for b in plant.GetBodyIndices(handles.model_instance)]
    ids = []
    for b in bodies:
        ids.extend(plant.GetCollisionGeometriesForBody(b))
    sg.collision_filter_manager().Apply(CollisionFilterDeclaration().ExcludeWithin(GeometrySet(ids)))


def finalize(handles: SmorsPlantHandles) -> SmorsPlantHandles:
    """Finalize the plant and fill in frames and state indices."""
    plant = handles.plant
    for i, body in handles.propeller_bodies.items():
        handles.propeller_frames[i] = plant.AddFrame(
            _fixed_frame(f"propeller{i}", body.body_frame(), handles.X_BodyP[i])
        )
    for s in handles.segments:
        if s.j == 2:
            handles.tip_frames[s.arm] = s.end_body.body_frame()
    plant.Finalize()
    if handles.scene_graph is not None:
        exclude_self_collisions(handles)
    if handles.is_soft:
        for s in handles.segments:
            joints = (s.revolute1, s.prismatic2, s.prismatic3, s.revolute4)
            s.q_indices = np.array([jt.position_start() for jt in joints])
            s.v_indices = np.array([jt.velocity_start() for jt in joints])
        handles.segment_q_indices = np.array([s.q_indices for s in handles.segments])
        handles.segment_v_indices = np.array([s.v_indices for s in handles.segments])
        handles.segment_lengths = np.array([s.length_m for s in handles.segments])
    return handles


def make_plant_config(params: VehicleParams, time_step_s: float | None = None) -> MultibodyPlantConfig:
    """Discrete SAP-family plant with hydroelastic contact.

    "lagged" is Drake's SAP-solved approximation with Hunt-Crossley dissipation,
    and SAP is what coupler constraints and implicit PD actuators need.

    Output ports are *not* sampled: with sampled ports the state output lags the
    state by one step and, after the state is set in a fresh context, still
    reports the default state during the first step, which gives the chord PD
    reference a wrong target and the arms an h-independent kick (measured: a
    3-6% error in the arm velocities after 1 ms).
    """
    h = params.plant.time_step_s if time_step_s is None else time_step_s
    return MultibodyPlantConfig(
        time_step=h,
        contact_model="hydroelastic_with_fallback",
        discrete_contact_approximation="lagged" if h > 0 else "",
        use_sampled_output_ports=False,
    )


def build_plant(builder, params: VehicleParams, arm_model: str = "pcc",
                time_step_s: float | None = None, ground: bool = True, chord_visuals: bool = True) -> SmorsPlantHandles:
    """Add plant + SceneGraph with one finalized SMORS vehicle to ``builder``.

    With ``arm_model="pcc"`` the plant must be discrete (time_step_s > 0) since
    coupler constraints and PD actuators are SAP constraints; call
    ``add_chord_reference`` to connect the chord PD reference and its reaction.
    """
    config = make_plant_config(params, time_step_s)
    if arm_model == "pcc" and config.time_step <= 0:
        raise ValueError("the constrained PCC plant must be discrete; use the reduced model for continuous time")
    plant, scene_graph = AddMultibodyPlant(config, builder)
    plant.mutable_gravity_field().set_gravity_vector([0, 0, -params.plant.gravity_mps2])
    if ground:
        add_ground(plant, params)
    handles = add_smors(plant, params, arm_model, chord_visuals=chord_visuals)
    handles.scene_graph = scene_graph
    return finalize(handles)


def add_chord_reference(builder, handles: SmorsPlantHandles):
    """Hold the chord relation d_2 = f(theta_1) = (L/2) sinc(theta_1) of every segment.

    * ``pcc_chord_reference`` (SymbolicVectorSystem of the plant state, C++):
      the PD actuators' desired state [d*; d*'] with d* = f(theta_1) and
      d*' = f'(theta_1) theta_1'. Connected here.
    * ``pcc_chord_reaction``: makes the PD an *ideal* (workless) constraint.
      The constraint d_2 - f(theta_1) = 0 carries the force lambda [-f', 1] on
      (theta_1, d_2); the PD supplies lambda on d_2 only, so this system adds
      -f'(theta_1) lambda on theta_1, with lambda the PD force that the plant
      applied in the previous step (its net actuation through a one-step
      delay, which also breaks the algebraic loop). Measured over 10 ms of
      free motion against the exactly constrained dynamics: without the
      reaction the velocities are off by 1.2% at any step size and any PD
      gains; with it the error is first order in h. An explicit state-based
      lambda instead was far worse (60% at 2 ms).

    The PD target is the manifold at the predicted end-of-step angle
    theta + h theta' (the implicit PD acts on the end-of-step chord): this
    halved the jump's peak chord residual (5.9e-4 to 4.8e-4 m at 2 ms) and cut
    the 10 ms velocity error of tests/test_plant_vs_reduced.py at h = 2 ms from
    93% to 18%.

    The reaction's output (nv plant generalized forces) must reach the plant's
    applied generalized force input: ``connect_generalized_forces``.

    Returns the reaction system.
    """
    plant = handles.plant
    n = plant.num_multibody_states()
    nq = plant.num_positions()
    h = plant.time_step()
    x = [Variable(f"x{k}") for k in range(n)]
    n_act = plant.num_actuators(handles.model_instance)
    lam = [Variable(f"u{k}") for k in range(n_act)]
    instance_actuators = sorted(int(a) for a in plant.GetJointActuatorIndices(handles.model_instance))
    pos, vel = [], []
    reaction = [Expression(0.0)] * plant.num_velocities()
    for s, act in zip(handles.segments, handles.chord_actuators, strict=True):
        theta = Expression(x[s.q_indices[0]])
        theta_dot = Expression(x[nq + s.v_indices[0]])
        half_L = 0.5 * s.length_m
        slope = half_L * pcc.sinc_d1(theta)
        # The implicit PD pulls d at the end of the step towards its target: aim at the
        # manifold where theta will be, theta + h theta', not where it was.
        theta_next = theta + h * theta_dot
        pos.append(half_L * pcc.sinc(theta_next))
        vel.append(half_L * pcc.sinc_d1(theta_next) * theta_dot)
        reaction[s.v_indices[0]] = -slope * lam[instance_actuators.index(int(act.index()))]
    reference = builder.AddSystem(SymbolicVectorSystem(input=x, output=pos + vel))
    reference.set_name("pcc_chord_reference")
    builder.Connect(plant.get_state_output_port(), reference.get_input_port())
    builder.Connect(reference.get_output_port(), plant.get_desired_state_input_port(handles.model_instance))

    delay = builder.AddSystem(DiscreteTimeDelay(plant.time_step(), 1, n_act))
    delay.set_name("pcc_chord_force_delay")
    builder.Connect(plant.get_net_actuation_output_port(handles.model_instance), delay.get_input_port())
    mux = builder.AddSystem(Multiplexer([n, n_act]))
    builder.Connect(plant.get_state_output_port(), mux.get_input_port(0))
    builder.Connect(delay.get_output_port(), mux.get_input_port(1))
    react = builder.AddSystem(SymbolicVectorSystem(input=x + lam, output=reaction))
    react.set_name("pcc_chord_reaction")
    builder.Connect(mux.get_output_port(), react.get_input_port())
    return react


def connect_generalized_forces(builder, handles: SmorsPlantHandles, ports) -> None:
    """Sum output ports of plant generalized forces (nv each) into the plant's applied input."""
    target = handles.plant.get_applied_generalized_force_input_port()
    if len(ports) == 1:
        builder.Connect(ports[0], target)
        return
    adder = builder.AddSystem(Adder(len(ports), handles.plant.num_velocities()))
    adder.set_name("generalized_force_sum")
    for k, port in enumerate(ports):
        builder.Connect(port, adder.get_input_port(k))
    builder.Connect(adder.get_output_port(), target)
