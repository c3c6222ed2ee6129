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
  ``model.manifold.add_chord_reference``.

Bending elasticity is a ``RevoluteSpring`` of stiffness 2k on each revolute,
nominal angle q0/2, and bending damping a joint damping of 2d on each: on the
manifold this is exactly the elastic energy 1/2 k (q - q0)^2 and the
dissipation d qdot^2 of a segment in curvature space.

This module builds bodies, joints, springs and the manifold constraints; geometry and
contact properties are ``model.geometry``, the chord systems ``model.manifold``.
"""

import dataclasses
import logging

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.multibody.tree import (
    FixedOffsetFrame,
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

from smors_drake import pcc
from smors_drake.params import STANDARD_GRAVITY_MPS2, VehicleParams
from smors_drake.pcc import RIGID_ARMS, SOFT_ARMS
from smors_drake.yaml_io import spec


class _DropDeformableHalfSpaceWarning(logging.Filter):
    """Drake warns, at every context creation, that rigid half-spaces take no part in
    *deformable* contact; SMORS has no deformable bodies, so the line is noise."""

    def filter(self, record: logging.LogRecord) -> bool:
        return "half spaces are not currently supported for deformable contact" not in record.getMessage()


logging.getLogger("drake").addFilter(_DropDeformableHalfSpaceWarning())

ARM_MODELS = ("pcc", "rigid")
CONTACT_MODELS = ("hydroelastic_with_fallback", "hydroelastic", "point")
BODY_GROUND_CONTACT = ("auto", "always")
# SAP-family approximations: the couplers and the chord PD are SAP constraints
DISCRETE_CONTACT_APPROXIMATIONS = ("lagged", "similar", "sap")


DEFAULT_TIME_STEP_S = 0.002  # s: the paper's Simscape step


@dataclasses.dataclass
class ChainSettings:
    """The augmented chain's own numerics: a typed subset of Drake's ``MultibodyPlantConfig`` plus the PCC
    chord constraint's gains (a scenario's ``plant.kind: !MultibodyChain {...}``)."""

    # Every collision geometry has hydroelastic properties, so strict "hydroelastic" needs no fallback;
    # strict makes a geometry without them an error instead of a silent point contact (measured with
    # analysis/benchmark_jump.py: bit-identical to "hydroelastic_with_fallback" in the jump, same cost).
    contact_model: str = spec("hydroelastic", choices=CONTACT_MODELS)
    # SAP with Hunt-Crossley ("lagged") or the other SAP-family approximations
    discrete_contact_approximation: str = spec("lagged", choices=DISCRETE_CONTACT_APPROXIMATIONS)
    # Implicit PD actuator per segment that holds the chord relation d = L sin(q/2)/q [N/m, N s/m].
    # At 1e8 N/m the chord mode (~60 kHz) is far above the fastest bending mode (~110 Hz) and SAP
    # treats it as near-rigid; the 1e6 N/m of DRAKE-NOTES left the plant 1.2% off the exactly
    # constrained dynamics at any step. Damping ~ critical for the ~30 g chord mass.
    chord_stiffness_N_per_m: float = spec(1.0e8, lo=1e4, hi=1e12)
    chord_damping_Ns_per_m: float = spec(3000.0, lo=0.0, hi=1e7)
    # Contact of the hub and rotor discs with the ground. "auto": left out when the scenario's limits
    # stop the run at a ground strike, which is judged at every plant step from the exact cylinders,
    # no later than their inscribed contact meshes could touch, so the pairs can never act before the
    # run stops (measured: the jump bit-identical, 5% less CPU per step); kept otherwise; "always" keeps them.
    body_ground_contact: str = spec("auto", choices=BODY_GROUND_CONTACT)


@dataclasses.dataclass
class PlantSettings:
    """How ``build_plant`` builds the MultibodyPlant: its step, gravity and the chain's numerics."""

    time_step_s: float = DEFAULT_TIME_STEP_S  # discrete plant step h [s]
    gravity_mps2: float = STANDARD_GRAVITY_MPS2  # along -z_W [m/s^2]
    chain: ChainSettings = dataclasses.field(default_factory=ChainSettings)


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
    base_body: object
    mid_body: object
    chord_end_body: object
    end_body: object
    rest_chord_half_m: float  # d at the rest curvature (the chord visuals' length)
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
    settings: PlantSettings = None
    # The free object of a grasp scenario (``model.grasp_object``): its body and model instance, or None.
    object_body: object = None
    object_instance: object = None

    @property
    def is_soft(self) -> bool:
        return self.arm_model == "pcc"

    # The vehicle's own state [q; v] (its model instance): the whole plant's when there is no object. Its
    # coordinates lead the plant's (checked in ``finalize``), so a joint's position_start() indexes both.
    @property
    def nq(self) -> int:
        return self.plant.num_positions(self.model_instance)

    @property
    def nv(self) -> int:
        return self.plant.num_velocities(self.model_instance)

    @property
    def nx(self) -> int:
        return self.nq + self.nv

    @property
    def state_output_port(self):
        """The vehicle's state [q; v] (``nx``): what every consumer of "the plant state" reads."""
        return self.plant.get_state_output_port(self.model_instance)


def _hub_spatial_inertia(params: VehicleParams) -> SpatialInertia:
    """Hub (its centre of mass at com_offset_m in B) plus the three rigid-arm rotors (cylinders about their
    tilted propeller axes), about O_B."""
    Ixx, Iyy, Izz = params.hub.inertia_kgm2
    M = SpatialInertia.MakeFromCentralInertia(params.hub.mass_kg, np.asarray(params.hub.com_offset_m, float),
                                              RotationalInertia(Ixx, Iyy, Izz))
    for i in RIGID_ARMS:
        R_BP, p_BP = pcc.rigid_arm_pose(i, params.rotor.rigid_arm_length_m, params.rotor.tilt_rad)
        M += rotor_spatial_inertia(params, R_BP[:, 2]).Shift(-p_BP)
    return M


def rotor_spatial_inertia(params: VehicleParams, axis) -> SpatialInertia:
    """A motor + propeller as a solid cylinder about its propeller axis ``axis`` (a unit vector in
    the frame the inertia is expressed in), about its centre."""
    r = params.rotor
    return SpatialInertia(r.mass_kg, np.zeros(3),
                          UnitInertia.SolidCylinder(r.body_radius_m, r.body_height_m, np.asarray(axis, float)))


def segment_mid_inertia(seg, beam_radius_m: float) -> SpatialInertia:
    """Segment mass as a solid cylinder of the segment length along its chord (x), about its centre."""
    return SpatialInertia.SolidCylinderWithMass(seg.mass_kg, beam_radius_m, seg.length_m, [1.0, 0.0, 0.0])


def add_smors(plant, params: VehicleParams, arm_model: str = "pcc", name: str = "smors",
              chord_stiffness_N_per_m: float | None = None, chord_damping_Ns_per_m: float | None = None):
    """Add one SMORS vehicle's bodies, joints, springs and manifold constraints to an unfinalized ``plant``.

    Args:
        plant: a MultibodyPlant (with or without SceneGraph; geometry is ``model.geometry``).
        params: validated vehicle parameters.
        arm_model: "pcc" (augmented soft arms, 24 joints) or "rigid" (the same
            bodies welded at the rest curvature: the cost-of-softness baseline).
        name: model instance name.
        chord_stiffness_N_per_m, chord_damping_Ns_per_m: gains of the chord PD actuators
            (default: ``ChainSettings``'s); only a discrete plant uses them.

    Returns:
        SmorsPlantHandles (frames and indices are completed by ``finalize``).
    """
    if arm_model not in ARM_MODELS:
        raise ValueError(f"arm_model must be one of {ARM_MODELS}, got {arm_model!r}")
    defaults = ChainSettings()
    kp = defaults.chord_stiffness_N_per_m if chord_stiffness_N_per_m is None else chord_stiffness_N_per_m
    kd = defaults.chord_damping_Ns_per_m if chord_damping_Ns_per_m is None else chord_damping_Ns_per_m
    soft = arm_model == "pcc"
    mi = plant.AddModelInstance(name)
    hub = plant.AddRigidBody("hub", mi, _hub_spatial_inertia(params))
    floating = plant.AddJoint(QuaternionFloatingJoint("hub_floating", plant.world_frame(), hub.body_frame()))
    propeller_bodies, X_BodyP = {}, {}
    for i in RIGID_ARMS:
        R_BP, p_BP = pcc.rigid_arm_pose(i, params.rotor.rigid_arm_length_m, params.rotor.tilt_rad)
        propeller_bodies[i], X_BodyP[i] = hub, RigidTransform(RotationMatrix(R_BP), p_BP)

    segments = []
    for i in SOFT_ARMS:
        psi = pcc.arm_yaw(i)
        X_BA = RigidTransform(
            RotationMatrix.MakeZRotation(psi),
            pcc.rot_z(psi) @ np.array([params.soft_arm.root_offset_m, 0.0, 0.0]),
        )
        parent_frame = plant.AddFrame(FixedOffsetFrame(f"arm{i}_root", hub.body_frame(), X_BA))
        for j, seg in enumerate(params.segments, start=1):
            pre = f"arm{i}_seg{j}"
            theta0, d0 = seg.rest_curvature_rad / 2, float(
                pcc.chord_half_length(seg.rest_curvature_rad / 2, seg.length_m)
            )
            base = plant.AddRigidBody(f"{pre}_base", mi, SpatialInertia.Zero())
            mid = plant.AddRigidBody(f"{pre}_mid", mi, segment_mid_inertia(seg, params.soft_arm.beam_radius_m))
            chord_end = plant.AddRigidBody(f"{pre}_chord_end", mi, SpatialInertia.Zero())
            if j == 1:  # the rotor, its propeller tilted by R_x(-alpha) on the segment end
                X_EP = RigidTransform(RotationMatrix.MakeXRotation(-params.rotor.tilt_rad))
                end_inertia = rotor_spatial_inertia(params, X_EP.rotation().matrix()[:, 2])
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
            segments.append(SegmentHandles(i, j, seg.length_m, j1, j2, j3, j4, base, mid, chord_end, end, d0))
            if j == 1:
                propeller_bodies[i], X_BodyP[i] = end, X_EP
            parent_frame = end.body_frame()

    chord_actuators = []
    if soft:
        for s in segments:
            plant.AddCouplerConstraint(s.revolute4, s.revolute1, 1.0, 0.0)
            plant.AddCouplerConstraint(s.prismatic3, s.prismatic2, 1.0, 0.0)
            act = plant.AddJointActuator(f"arm{s.arm}_seg{s.j}_chord", s.prismatic2)
            act.set_controller_gains(PdControllerGains(p=kp, d=kd))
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


def finalize(handles: SmorsPlantHandles) -> SmorsPlantHandles:
    """Finalize the plant and fill in frames and state indices."""
    plant = handles.plant
    for i, body in handles.propeller_bodies.items():
        handles.propeller_frames[i] = plant.AddFrame(FixedOffsetFrame(f"propeller{i}", body.body_frame(),
                                                                      handles.X_BodyP[i]))
    for s in handles.segments:
        if s.j == 2:
            handles.tip_frames[s.arm] = s.end_body.body_frame()
    plant.Finalize()
    if handles.scene_graph is not None:
        from smors_drake.model.geometry import exclude_self_collisions

        exclude_self_collisions(handles)
    if handles.is_soft:
        for s in handles.segments:
            joints = (s.revolute1, s.prismatic2, s.prismatic3, s.revolute4)
            s.q_indices = np.array([jt.position_start() for jt in joints])
            s.v_indices = np.array([jt.velocity_start() for jt in joints])
        handles.segment_q_indices = np.array([s.q_indices for s in handles.segments])
        handles.segment_v_indices = np.array([s.v_indices for s in handles.segments])
        handles.segment_lengths = np.array([s.length_m for s in handles.segments])
    # The vehicle's coordinates lead the plant's (an object added after it comes last), so its instance
    # state and the whole plant's share indices; a Drake that ordered them otherwise would fail here.
    joints = [plant.get_joint(j) for j in plant.GetJointIndices(handles.model_instance)]
    if any(jt.position_start() + jt.num_positions() > handles.nq or jt.velocity_start() + jt.num_velocities()
           > handles.nv for jt in joints):
        raise RuntimeError("the vehicle's coordinates are not the plant's leading ones")
    return handles


def make_plant_config(settings: PlantSettings) -> MultibodyPlantConfig:
    """Drake's MultibodyPlantConfig of ``settings``: a discrete SAP-family plant.

    "lagged" is Drake's SAP-solved approximation with Hunt-Crossley dissipation,
    and SAP is what coupler constraints and implicit PD actuators need.

    Output ports are *not* sampled: with sampled ports the state output lags the
    state by one step and, after the state is set in a fresh context, still
    reports the default state during the first step, which gives the chord PD
    reference a wrong target and the arms an h-independent kick (measured: a
    3-6% error in the arm velocities after 1 ms).
    """
    h = settings.time_step_s
    return MultibodyPlantConfig(
        time_step=h,
        contact_model=settings.chain.contact_model,
        discrete_contact_approximation=settings.chain.discrete_contact_approximation if h > 0 else "",
        use_sampled_output_ports=False,
    )


def build_plant(builder, params: VehicleParams, arm_model: str = "pcc", settings: PlantSettings | None = None,
                ground: bool = True, chord_visuals: bool = True, body_ground_contact: bool = True,
                grasp_object=None) -> SmorsPlantHandles:
    """Add plant + SceneGraph with one finalized SMORS vehicle (and its geometry) to ``builder``.

    ``builder`` None: the plant and its SceneGraph stand alone, in no diagram (the reduced-coordinate
    plant's calculator: a diagram may add the SceneGraph and drive its poses from a state port).

    With ``arm_model="pcc"`` the plant must be discrete (time_step_s > 0) since
    coupler constraints and PD actuators are SAP constraints; call
    ``model.manifold.add_chord_reference`` to connect the chord PD reference and its reaction.
    ``body_ground_contact`` False: only the tips touch the ground (``ChainSettings.body_ground_contact``).
    ``grasp_object``: a ``model.grasp_object.GraspObject`` to add as a free body in its own model instance
    (after the vehicle, so the vehicle's coordinates stay the leading ones), with the soft segments'
    collision capsules it needs (``model.grasp_object``).
    """
    from smors_drake.model.geometry import add_ground, exclude_body_ground_contact, register_vehicle_geometry

    settings = settings or PlantSettings()
    config = make_plant_config(settings)
    if arm_model == "pcc" and config.time_step <= 0:
        raise ValueError("the constrained PCC plant must be discrete; use the reduced model for continuous time")
    if builder is None:
        from pydrake.geometry import SceneGraph
        from pydrake.multibody.plant import ApplyMultibodyPlantConfig, MultibodyPlant

        scene_graph, plant = SceneGraph(), MultibodyPlant(config.time_step)
        ApplyMultibodyPlantConfig(config, plant)
        plant.RegisterAsSourceForSceneGraph(scene_graph)
    else:
        plant, scene_graph = AddMultibodyPlant(config, builder)
    plant.mutable_gravity_field().set_gravity_vector([0, 0, -settings.gravity_mps2])
    if ground:
        add_ground(plant, params)
    handles = add_smors(plant, params, arm_model, chord_stiffness_N_per_m=settings.chain.chord_stiffness_N_per_m,
                        chord_damping_Ns_per_m=settings.chain.chord_damping_Ns_per_m)
    handles.scene_graph = scene_graph
    handles.settings = settings
    register_vehicle_geometry(handles, chord_visuals)
    if grasp_object is not None:
        from smors_drake.model.grasp_object import add_grasp_object, register_segment_collision

        add_grasp_object(handles, grasp_object)
        register_segment_collision(handles)
    finalize(handles)
    if ground and not body_ground_contact:
        exclude_body_ground_contact(handles)
    if grasp_object is not None:
        from smors_drake.model.grasp_object import exclude_segment_ground_contact

        exclude_segment_ground_contact(handles)
    return handles
