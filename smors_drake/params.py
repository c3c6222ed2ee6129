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

from smors_drake.yaml_io import Checker, ParameterError, check_schema, load_text, read_document, spec

# Every number of the default vehicle is in DEFAULT_VEHICLE_FILE and nowhere else:
# the dataclass defaults are NaN, so a value that no file sets fails validation.
NAN = math.nan

DEFAULT_VEHICLE_FILE = Path(__file__).parent / "data" / "default_vehicle.yaml"

# m/s^2: the paper's g ("g = 30% * 9.81 m/s^2", section Experiments). Not a vehicle number: the
# default of the scenario's plant.gravity_mps2, and of the models built outside a scenario.
STANDARD_GRAVITY_MPS2 = 9.81

__all__ = ["ParameterError", "VehicleParams", "load_vehicle", "validate_vehicle", "DEFAULT_VEHICLE_FILE",
           "STANDARD_GRAVITY_MPS2"]


# Allowed ranges (``yaml_io.spec``): what a vehicle of this class can physically be, closed at both
# ends wherever a physical end exists; every end is run in closed loop by tests/test_options.py
# (runs correctly, or is refused with one line naming the key).


@dataclass
class HubParams:
    """The rigid hub: frame, battery, electronics and the three rigid arm tubes."""

    mass_kg: float = spec(NAN, lo=0.1, hi=20.0)
    # Principal moments of inertia about the hub's centre of mass along the body axes [Ixx, Iyy, Izz].
    inertia_kgm2: list[float] = spec(factory=list, lo=1e-4, hi=10.0, length=3)
    # The hub's centre of mass in B [m] (O_B is the rotors' geometric centre): battery placement.
    com_offset_m: list[float] = spec(factory=list, lo=-0.05, hi=0.05, length=3)
    radius_m: float = spec(NAN, lo=0.01, hi=0.5)  # collision / visual cylinder radius
    height_m: float = spec(NAN, lo=0.005, hi=0.5)  # collision / visual cylinder height (centred on O_B)
    arm_tube_radius_m: float = spec(NAN, lo=0.001, hi=0.05)  # the rigid arm tubes (drawn only; mass in mass_kg)


@dataclass
class RotorParams:
    """The six identical propulsion units (eqs. propell_force, propell_drag)."""

    rigid_arm_length_m: float = spec(NAN, lo=0.05, hi=2.0)  # l: O_B to the rigid-arm rotor centres
    tilt_rad: float = spec(NAN, lo=0.05, hi=1.4, allowed="0.05 <= alpha <= 1.4 rad")  # propeller tilt (3-80 deg)
    thrust_coefficient_N_s2: float = spec(NAN, lo=1e-8, hi=1e-2)  # c_f in f = c_f w^2 [N/(rad/s)^2]
    drag_torque_ratio_m: float = spec(NAN, lo=1e-4, hi=0.1)  # c_f^tau, drag torque / thrust [N m / N]
    thrust_min_N: float = spec(NAN, lo=0.0, hi=50.0)
    thrust_max_N: float = spec(NAN, lo=0.1, hi=200.0)
    mass_kg: float = spec(NAN, lo=0.005, hi=2.0)  # motor + propeller + mount, a solid cylinder about the axis
    body_radius_m: float = spec(NAN, lo=0.002, hi=0.2)  # that cylinder's radius (the motor bell)
    body_height_m: float = spec(NAN, lo=0.002, hi=0.2)  # and its height along the propeller axis
    propeller_radius_m: float = spec(NAN, lo=0.01, hi=1.0)
    disc_thickness_m: float = spec(NAN, lo=0.001, hi=0.1)  # the propeller disc's collision / visual height
    motor_time_constant_s: float = spec(NAN, lo=0.0, hi=0.1, allowed="0 <= tau_m <= 0.1 s (0 = ideal)")
    figure_of_merit: float = spec(NAN, lo=0.1, hi=1.0)  # hover efficiency of the propeller (momentum theory)
    air_density_kg_m3: float = spec(NAN, lo=0.1, hi=2.0)
    # DC motor (the electrical energy measure): speed constant KV, winding resistance, no-load current.
    motor_velocity_constant_rpm_per_V: float = spec(NAN, lo=10.0, hi=1e5)
    motor_resistance_ohm: float = spec(NAN, lo=0.0, hi=10.0)
    motor_no_load_current_A: float = spec(NAN, lo=0.0, hi=20.0)


@dataclass
class SegmentParams:
    """One constant-curvature segment of a soft arm (eq. armKinematics)."""

    # L_{j,i}, arc length (nominal, inextensible). Up to 0.5 m: with a 1 m leg (segment 2) the closed loop
    # diverged (the option matrix, tests/option_matrix.py); beyond ~0.2 m the "pfl" arm law saturates the tendons.
    length_m: float = spec(NAN, lo=0.01, hi=0.5)
    mass_kg: float = spec(NAN, lo=0.001, hi=2.0)  # lumped at the chord midpoint (augmented model)
    bending_stiffness_Nm_per_rad: float = spec(NAN, lo=0.1, hi=1000.0)  # k: elastic energy 1/2 k (q - q0)^2
    bending_damping_Nms_per_rad: float = spec(NAN, lo=0.0, hi=10.0)  # d: dissipation d qdot^2
    rest_curvature_rad: float = spec(NAN, lo=-2.0, hi=2.0)  # q0, the unloaded shape (full actuation is lost at ~2.05)


@dataclass
class SoftArmParams:
    """The three identical tendon-driven soft arms."""

    root_offset_m: float = spec(NAN, lo=0.0, hi=0.5)  # O_B to the arm root along the arm axis
    segment1: SegmentParams = field(default_factory=SegmentParams)
    segment2: SegmentParams = field(default_factory=SegmentParams)
    # Cross-section radius of the beam with its brackets: the segment's inertia about its chord
    # (a solid cylinder of the segment's length) and its drawn radius.
    beam_radius_m: float = spec(NAN, lo=0.001, hi=0.05)
    tip_mass_kg: float = spec(NAN, lo=0.001, hi=1.0)  # contact pad at the end effector
    tip_radius_m: float = spec(NAN, lo=0.003, hi=0.1)  # contact pad sphere radius
    tendon_torque_max_Nm: float = spec(NAN, lo=0.01, hi=50.0)  # |tau_i| limit of each tendon winch


@dataclass
class ContactParams:
    """Hydroelastic contact between the vehicle and a rigid ground half-space."""

    tip_hydroelastic_modulus_Pa: float = spec(NAN, lo=1e4, hi=1e9)
    body_hydroelastic_modulus_Pa: float = spec(NAN, lo=1e5, hi=1e11)  # hub and propeller guards
    # Resolution hints of the compliant hydroelastic meshes [m] (edge length of the tessellation).
    tip_mesh_resolution_m: float = spec(NAN, lo=0.001, hi=0.1)
    body_mesh_resolution_m: float = spec(NAN, lo=0.002, hi=0.5)  # the hub cylinder
    rotor_mesh_resolution_m: float = spec(NAN, lo=0.002, hi=0.5)  # the propeller discs
    hunt_crossley_dissipation_s_per_m: float = spec(NAN, lo=0.0, hi=50.0)
    static_friction: float = spec(NAN, lo=0.0, hi=2.0)
    dynamic_friction: float = spec(NAN, lo=0.0, hi=2.0)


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


def rotor_disc_spacing_m(p: VehicleParams) -> float:
    """The smallest distance [m] between two rotor centres with the soft arms at their rest shape."""
    import numpy as np

    from smors_drake.pcc import body_frame_points

    q = np.array([p.per_segment("rest_curvature_rad")])
    centres = body_frame_points(p, q)["p_BP"][0]
    d = np.linalg.norm(centres[:, None, :] - centres[None, :, :], axis=-1)
    return float(d[~np.eye(6, dtype=bool)].min())


def validate_vehicle(p: VehicleParams, filename: str = "<vehicle>") -> None:
    """Raise ParameterError listing every invalid value (one line each): the ranges of the schema
    (``spec``) and the relations between keys."""
    c = Checker(filename)
    check_schema(c, p)
    if not c.errors:
        a, b, d = p.hub.inertia_kgm2
        c.require(a + b >= d and b + d >= a and a + d >= b, "hub.inertia_kgm2", p.hub.inertia_kgm2,
                  "each moment <= the sum of the other two (triangle inequality)")
        r = p.rotor
        c.require(r.thrust_max_N > r.thrust_min_N, "rotor.thrust_max_N", r.thrust_max_N,
                  f"> rotor.thrust_min_N = {r.thrust_min_N}")
        k = p.contact
        c.require(k.dynamic_friction <= k.static_friction, "contact.dynamic_friction", k.dynamic_friction,
                  f"0 <= mu_d <= contact.static_friction = {k.static_friction}")
        if not c.errors:
            gap = rotor_disc_spacing_m(p)
            c.require(2 * r.propeller_radius_m <= gap, "rotor.propeller_radius_m", r.propeller_radius_m,
                      f"<= {gap / 2:.3f} m for this vehicle: half the distance between the nearest two rotor "
                      "centres at the rest shape (the propeller discs must not overlap)")
    c.raise_if_any()


_MOVED = {"plant": "the scenario's 'plant' section (time step and gravity; the chord constraint in its kind: "
                   "!MultibodyChain {...}: they belong to what is simulated, not to the vehicle)"}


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
