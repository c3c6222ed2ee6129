"""Typed vehicle parameters of SMORS, loaded from strict YAML.

Every physical number of the vehicle lives in one file,
``smors_drake/data/default_vehicle.yaml``, with its unit and the reason for the
value beside it. This module holds the schema (dataclasses whose field names
carry the unit), the loader and the validation that runs before any Drake
object is built. What is simulated around the vehicle (time step, gravity, the
numerics of the PCC constraint, contact model) belongs to the scenario
(``smors_drake.scenario``).

Conventions (used by every other module):

* Body frame B at the hub centre O_B, z up (gravity along -z_W), x along the
  first soft arm.
* Arm i (i = 1..6, odd soft, even rigid) points along R_z((i-1) pi/3) x_B.
* A soft-arm segment curvature q > 0 curls the arm *downwards* (towards -z_B),
  as the tendon of the paper does.
* All three soft arms share one set of segment parameters (the paper gives no
  reason to make them differ); the per-arm index is kept in the model code.
"""

import math
import os
from dataclasses import dataclass, field
from pathlib import Path

from smors_drake.yaml_io import Checker, ParameterError, load_text, read_document

# Every number of the default vehicle is in DEFAULT_VEHICLE_FILE and nowhere else:
# the dataclass defaults are NaN, so a value that no file sets fails validation.
NAN = math.nan

DEFAULT_VEHICLE_FILE = Path(__file__).parent / "data" / "default_vehicle.yaml"

# m/s^2: the paper's g ("g = 30% * 9.81 m/s^2", section Experiments). Not a vehicle number: the
# default of the scenario's plant.gravity_mps2, and of the models built outside a scenario.
STANDARD_GRAVITY_MPS2 = 9.81

__all__ = ["ParameterError", "VehicleParams", "load_vehicle", "validate_vehicle", "DEFAULT_VEHICLE_FILE",
           "STANDARD_GRAVITY_MPS2"]


@dataclass
class HubParams:
    """The rigid hub: frame, battery, electronics and the three rigid arm tubes."""

    mass_kg: float = NAN
    # Principal moments of inertia about O_B along the body axes [Ixx, Iyy, Izz].
    inertia_kgm2: list[float] = field(default_factory=list)
    radius_m: float = NAN  # collision / visual cylinder radius
    height_m: float = NAN  # collision / visual cylinder height (centred on O_B)
    arm_tube_radius_m: float = NAN  # the rigid arm tubes (drawn only; their mass is in mass_kg)


@dataclass
class RotorParams:
    """The six identical propulsion units (eqs. propell_force, propell_drag)."""

    rigid_arm_length_m: float = NAN  # l: O_B to the rigid-arm rotor centres
    tilt_rad: float = NAN  # alpha, propeller tilt about the arm axis
    thrust_coefficient_N_s2: float = NAN  # c_f in f = c_f w^2 [N/(rad/s)^2]
    drag_torque_ratio_m: float = NAN  # c_f^tau, drag torque / thrust [N m / N]
    thrust_min_N: float = NAN
    thrust_max_N: float = NAN
    mass_kg: float = NAN  # motor + propeller + mount, a solid cylinder about the propeller axis
    body_radius_m: float = NAN  # that cylinder's radius (the motor bell)
    body_height_m: float = NAN  # and its height along the propeller axis
    propeller_radius_m: float = NAN
    disc_thickness_m: float = NAN  # the propeller disc's collision / visual cylinder height
    motor_time_constant_s: float = NAN  # first-order thrust response; 0 = ideal (instant)
    figure_of_merit: float = NAN  # hover efficiency of the propeller (momentum theory)
    air_density_kg_m3: float = NAN
    # DC motor (the electrical energy measure): speed constant KV, winding resistance, no-load current.
    motor_velocity_constant_rpm_per_V: float = NAN
    motor_resistance_ohm: float = NAN
    motor_no_load_current_A: float = NAN


@dataclass
class SegmentParams:
    """One constant-curvature segment of a soft arm (eq. armKinematics)."""

    length_m: float = NAN  # L_{j,i}, arc length (nominal, inextensible)
    mass_kg: float = NAN  # lumped at the chord midpoint (augmented model)
    bending_stiffness_Nm_per_rad: float = NAN  # k: elastic energy 1/2 k (q - q0)^2
    bending_damping_Nms_per_rad: float = NAN  # d: dissipation d qdot^2
    rest_curvature_rad: float = NAN  # q0, the unloaded shape


@dataclass
class SoftArmParams:
    """The three identical tendon-driven soft arms."""

    root_offset_m: float = NAN  # O_B to the arm root along the arm axis
    segment1: SegmentParams = field(default_factory=SegmentParams)
    segment2: SegmentParams = field(default_factory=SegmentParams)
    # Cross-section radius of the beam with its brackets: the segment's inertia about its chord
    # (a solid cylinder of the segment's length) and its drawn radius.
    beam_radius_m: float = NAN
    tip_mass_kg: float = NAN  # contact pad at the end effector
    tip_radius_m: float = NAN  # contact pad sphere radius
    tendon_torque_max_Nm: float = NAN  # |tau_i| limit of each tendon winch


@dataclass
class ContactParams:
    """Hydroelastic contact between the vehicle and a rigid ground half-space."""

    tip_hydroelastic_modulus_Pa: float = NAN
    body_hydroelastic_modulus_Pa: float = NAN  # hub and propeller guards
    # Resolution hints of the compliant hydroelastic meshes [m] (edge length of the tessellation).
    tip_mesh_resolution_m: float = NAN
    body_mesh_resolution_m: float = NAN  # the hub cylinder
    rotor_mesh_resolution_m: float = NAN  # the propeller discs
    hunt_crossley_dissipation_s_per_m: float = NAN
    static_friction: float = NAN
    dynamic_friction: float = NAN


@dataclass
class VehicleParams:
    """Everything that defines one SMORS vehicle."""

    hub: HubParams = field(default_factory=HubParams)
    rotor: RotorParams = field(default_factory=RotorParams)
    soft_arm: SoftArmParams = field(default_factory=SoftArmParams)
    contact: ContactParams = field(default_factory=ContactParams)

    @property
    def segments(self) -> tuple[SegmentParams, SegmentParams]:
        return (self.soft_arm.segment1, self.soft_arm.segment2)

    def per_segment(self, key: str) -> list[float]:
        """A segment parameter for all six segments, in the reduced model's order
        (arm-major, segment-minor: q_11, q_21, q_13, q_23, q_15, q_25)."""
        return [getattr(seg, key) for _ in range(3) for seg in self.segments]

    def soft_arm_mass_kg(self) -> float:
        """Mass carried by one soft arm [kg]: its two segments, its rotor and its tip pad."""
        return sum(s.mass_kg for s in self.segments) + self.rotor.mass_kg + self.soft_arm.tip_mass_kg

    def summary(self) -> dict:
        """The numbers reports cite when they explain a result (all from these parameters)."""
        return {"total_mass_kg": self.total_mass_kg(), "soft_arms_mass_kg": 3 * self.soft_arm_mass_kg(),
                "tilt_deg": math.degrees(self.rotor.tilt_rad), "lift_share_in_hover": math.cos(self.rotor.tilt_rad),
                "friction": self.contact.dynamic_friction, "figure_of_merit": self.rotor.figure_of_merit,
                "thrust_max_N": self.rotor.thrust_max_N}

    def total_mass_kg(self) -> float:
        """Hub, six rotors, and the three soft arms' segments and tip pads [kg]."""
        arm = sum(s.mass_kg for s in self.segments) + self.soft_arm.tip_mass_kg
        return self.hub.mass_kg + 6 * self.rotor.mass_kg + 3 * arm


def validate_vehicle(p: VehicleParams, filename: str = "<vehicle>") -> None:
    """Raise ParameterError listing every invalid value (one line each)."""
    c = Checker(filename)
    c.positive("hub.mass_kg", p.hub.mass_kg)
    c.positive("hub.radius_m", p.hub.radius_m)
    c.positive("hub.height_m", p.hub.height_m)
    c.positive("hub.arm_tube_radius_m", p.hub.arm_tube_radius_m)
    inertia = p.hub.inertia_kgm2
    if c.vector("hub.inertia_kgm2", inertia, 3, 0.0, math.inf, "3 positive numbers [Ixx, Iyy, Izz]"):
        for k, v in enumerate(inertia):
            c.positive(f"hub.inertia_kgm2[{k}]", v)
        a, b, d = inertia
        c.require(a + b >= d and b + d >= a and a + d >= b, "hub.inertia_kgm2", inertia,
                  "each moment <= the sum of the other two (triangle inequality)")

    r = p.rotor
    c.positive("rotor.rigid_arm_length_m", r.rigid_arm_length_m)
    c.number("rotor.tilt_rad", r.tilt_rad, 0.0, math.pi / 2, lo_open=True, hi_open=True, allowed="0 < alpha < pi/2")
    c.positive("rotor.thrust_coefficient_N_s2", r.thrust_coefficient_N_s2)
    c.positive("rotor.drag_torque_ratio_m", r.drag_torque_ratio_m)
    c.nonnegative("rotor.thrust_min_N", r.thrust_min_N)
    c.number("rotor.thrust_max_N", r.thrust_max_N, r.thrust_min_N if math.isfinite(r.thrust_min_N) else 0.0,
             lo_open=True, allowed=f"finite and > rotor.thrust_min_N = {r.thrust_min_N}")
    c.positive("rotor.mass_kg", r.mass_kg)
    c.positive("rotor.body_radius_m", r.body_radius_m)
    c.positive("rotor.body_height_m", r.body_height_m)
    c.positive("rotor.propeller_radius_m", r.propeller_radius_m)
    c.positive("rotor.disc_thickness_m", r.disc_thickness_m)
    c.number("rotor.motor_time_constant_s", r.motor_time_constant_s, 0.0, 1.0, allowed="0 <= tau_m <= 1 s (0 = ideal)")
    c.number("rotor.figure_of_merit", r.figure_of_merit, 0.0, 1.0, lo_open=True, allowed="0 < FM <= 1")
    c.positive("rotor.air_density_kg_m3", r.air_density_kg_m3)
    c.positive("rotor.motor_velocity_constant_rpm_per_V", r.motor_velocity_constant_rpm_per_V)
    c.nonnegative("rotor.motor_resistance_ohm", r.motor_resistance_ohm)
    c.nonnegative("rotor.motor_no_load_current_A", r.motor_no_load_current_A)

    a = p.soft_arm
    c.nonnegative("soft_arm.root_offset_m", a.root_offset_m)
    for name, s in (("segment1", a.segment1), ("segment2", a.segment2)):
        key = f"soft_arm.{name}"
        c.positive(f"{key}.length_m", s.length_m)
        c.positive(f"{key}.mass_kg", s.mass_kg)
        c.positive(f"{key}.bending_stiffness_Nm_per_rad", s.bending_stiffness_Nm_per_rad)
        c.nonnegative(f"{key}.bending_damping_Nms_per_rad", s.bending_damping_Nms_per_rad)
        c.number(f"{key}.rest_curvature_rad", s.rest_curvature_rad, -math.pi, math.pi, lo_open=True, hi_open=True,
                 allowed="-pi < q0 < pi")
    c.positive("soft_arm.beam_radius_m", a.beam_radius_m)
    c.positive("soft_arm.tip_mass_kg", a.tip_mass_kg)
    c.positive("soft_arm.tip_radius_m", a.tip_radius_m)
    c.positive("soft_arm.tendon_torque_max_Nm", a.tendon_torque_max_Nm)

    k = p.contact
    c.positive("contact.tip_hydroelastic_modulus_Pa", k.tip_hydroelastic_modulus_Pa)
    c.positive("contact.body_hydroelastic_modulus_Pa", k.body_hydroelastic_modulus_Pa)
    for key in ("tip_mesh_resolution_m", "body_mesh_resolution_m", "rotor_mesh_resolution_m"):
        c.positive(f"contact.{key}", getattr(k, key))
    c.nonnegative("contact.hunt_crossley_dissipation_s_per_m", k.hunt_crossley_dissipation_s_per_m)
    c.nonnegative("contact.static_friction", k.static_friction)
    c.number("contact.dynamic_friction", k.dynamic_friction, 0.0,
             k.static_friction if math.isfinite(k.static_friction) else math.inf,
             allowed=f"0 <= mu_d <= contact.static_friction = {k.static_friction}")
    c.raise_if_any()


_MOVED = {"plant": "the scenario's 'plant' section (time step, gravity and the chord constraint belong to what "
                   "is simulated, not to the vehicle)"}


def _load(path: Path, defaults: VehicleParams | None) -> VehicleParams:
    text, raw = read_document(path)
    if isinstance(raw, dict):
        for key, where in _MOVED.items():
            if key in raw:
                raise ParameterError(f"{path}: key '{key}' is no longer a vehicle key; it moved to {where}")
    return load_text(text, raw, VehicleParams, str(path), defaults)


def load_vehicle(path: str | os.PathLike | None = None) -> VehicleParams:
    """Load and validate a vehicle file (the packaged default when ``path`` is None).

    A file may give only some keys; the others keep the packaged defaults.
    """
    default = _load(DEFAULT_VEHICLE_FILE, None) if path is not None else None
    target = DEFAULT_VEHICLE_FILE if path is None else Path(path)
    params = _load(target, default)
    validate_vehicle(params, str(target))
    return params
