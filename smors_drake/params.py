"""Typed vehicle parameters of SMORS, loaded from strict YAML.

Every physical number of the vehicle lives in one file,
``smors_drake/data/default_vehicle.yaml``, with its unit and the reason for the
value beside it. This module holds the schema (dataclasses whose field names
carry the unit), the loader and the validation that runs before any Drake
object is built.

Conventions (used by every other module):

* Body frame B at the hub centre O_B, z up (gravity along -z_W), x along the
  first soft arm.
* Arm i (i = 1..6, odd soft, even rigid) points along R_z((i-1) pi/3) x_B.
* A soft-arm segment curvature q > 0 curls the arm *downwards* (towards -z_B),
  as the tendon of the paper does.
* All three soft arms share one set of segment parameters (the paper gives no
  reason to make them differ); the per-arm index is kept in the model code.
"""


import dataclasses
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml
from pydrake.common.yaml import yaml_load_typed

# Every number of the default vehicle is in DEFAULT_VEHICLE_FILE and nowhere else:
# the dataclass defaults are NaN, so a value that no file sets fails validation.
NAN = math.nan

DEFAULT_VEHICLE_FILE = Path(__file__).parent / "data" / "default_vehicle.yaml"


class ParameterError(ValueError):
    """A parameter or scenario file is unusable; the message names file and key."""


@dataclass
class HubParams:
    """The rigid hub: frame, battery, electronics and the three rigid arm tubes."""

    mass_kg: float = NAN
    # Principal moments of inertia about O_B along the body axes [Ixx, Iyy, Izz].
    inertia_kgm2: list[float] = field(default_factory=list)
    radius_m: float = NAN  # collision / visual cylinder radius
    height_m: float = NAN  # collision / visual cylinder height (centred on O_B)


@dataclass
class RotorParams:
    """The six identical propulsion units (eqs. propell_force, propell_drag)."""

    rigid_arm_length_m: float = NAN  # l: O_B to the rigid-arm rotor centres
    tilt_rad: float = NAN  # alpha, propeller tilt about the arm axis
    thrust_coefficient_N_s2: float = NAN  # c_f in f = c_f w^2 [N/(rad/s)^2]
    drag_torque_ratio_m: float = NAN  # c_f^tau, drag torque / thrust [N m / N]
    thrust_min_N: float = NAN
    thrust_max_N: float = NAN
    mass_kg: float = NAN  # motor + propeller + mount, a point-like body
    propeller_radius_m: float = NAN
    motor_time_constant_s: float = NAN  # first-order thrust response; 0 = ideal (instant)
    figure_of_merit: float = NAN  # hover efficiency of the propeller (momentum theory)
    air_density_kg_m3: float = NAN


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
    tip_mass_kg: float = NAN  # contact pad at the end effector
    tip_radius_m: float = NAN  # contact pad sphere radius
    tendon_torque_max_Nm: float = NAN  # |tau_i| limit of each tendon winch


@dataclass
class ContactParams:
    """Hydroelastic contact between the vehicle and a rigid ground half-space."""

    tip_hydroelastic_modulus_Pa: float = NAN
    body_hydroelastic_modulus_Pa: float = NAN  # hub and propeller guards
    hunt_crossley_dissipation_s_per_m: float = NAN
    static_friction: float = NAN
    dynamic_friction: float = NAN


@dataclass
class PlantParams:
    """Discrete plant and the way it holds the PCC manifold."""

    time_step_s: float = NAN  # discrete plant step h
    # Implicit PD actuator per segment that holds the chord relation d = L sin(q/2)/q.
    chord_stiffness_N_per_m: float = NAN
    chord_damping_Ns_per_m: float = NAN
    gravity_mps2: float = NAN


@dataclass
class VehicleParams:
    """Everything that defines one SMORS vehicle."""

    hub: HubParams = field(default_factory=HubParams)
    rotor: RotorParams = field(default_factory=RotorParams)
    soft_arm: SoftArmParams = field(default_factory=SoftArmParams)
    contact: ContactParams = field(default_factory=ContactParams)
    plant: PlantParams = field(default_factory=PlantParams)

    @property
    def segments(self) -> tuple[SegmentParams, SegmentParams]:
        return (self.soft_arm.segment1, self.soft_arm.segment2)

    def per_segment(self, key: str) -> list[float]:
        """A segment parameter for all six segments, in the reduced model's order
        (arm-major, segment-minor: q_11, q_21, q_13, q_23, q_15, q_25)."""
        return [getattr(seg, key) for _ in range(3) for seg in self.segments]

    def total_mass_kg(self) -> float:
        arm = sum(s.mass_kg for s in self.segments) + self.soft_arm.tip_mass_kg
        return self.hub.mass_kg + 6 * self.rotor.mass_kg + 3 * arm


def check_keys(raw: Any, schema: type, filename: str, prefix: str = "") -> None:
    """Reject keys that the dataclass ``schema`` does not have, naming the full key.

    ``yaml_load_typed`` rejects them too, but without saying where they sit.
    """
    if not isinstance(raw, dict):
        return
    fields = {f.name: f for f in dataclasses.fields(schema)}
    for key, value in raw.items():
        path = f"{prefix}{key}"
        if key not in fields:
            raise ParameterError(
                f"{filename}: unknown key '{path}'; allowed keys here: {', '.join(fields)}"
            )
        sub = fields[key].type
        sub_type = _resolve_type(schema, key, sub)
        if dataclasses.is_dataclass(sub_type):
            check_keys(value, sub_type, filename, prefix=path + ".")


def _resolve_type(schema: type, name: str, annotated: Any) -> Any:
    import typing

    hints = typing.get_type_hints(schema)
    return hints.get(name, annotated)


def load_yaml_file(path: str | os.PathLike, schema: type, defaults: Any = None) -> Any:
    """Load ``path`` into a ``schema`` dataclass, strictly; errors name the file."""
    path = Path(path)
    if not path.is_file():
        raise ParameterError(f"{path}: file not found")
    text = path.read_text()
    try:
        raw = yaml.safe_load(text)
    except yaml.YAMLError as e:
        raise ParameterError(f"{path}: malformed YAML: {e}") from None
    if raw is None:
        raw = {}
    if not isinstance(raw, dict):
        raise ParameterError(f"{path}: expected a mapping of keys at the top level")
    check_keys(raw, schema, str(path))
    try:
        return yaml_load_typed(
            schema=schema, data=text, defaults=defaults if defaults is not None else schema()
        )
    except (RuntimeError, ValueError, TypeError) as e:
        raise ParameterError(f"{path}: {e}") from None


def _check(errors: list[str], filename: str, key: str, value: Any, ok: bool, allowed: str) -> None:
    if not ok:
        errors.append(f"{filename}: key '{key}' = {value!r} is out of range; allowed: {allowed}")


def validate_vehicle(p: VehicleParams, filename: str = "<vehicle>") -> None:
    """Raise ParameterError listing every invalid value (one line each)."""
    e: list[str] = []

    def positive(key: str, value: float) -> None:
        _check(e, filename, key, value, math.isfinite(value) and value > 0, "> 0")

    def nonnegative(key: str, value: float) -> None:
        _check(e, filename, key, value, math.isfinite(value) and value >= 0, ">= 0")

    positive("hub.mass_kg", p.hub.mass_kg)
    positive("hub.radius_m", p.hub.radius_m)
    positive("hub.height_m", p.hub.height_m)
    inertia = p.hub.inertia_kgm2
    if len(inertia) != 3:
        e.append(f"{filename}: key 'hub.inertia_kgm2' = {inertia!r} must have 3 entries")
    else:
        for k, v in enumerate(inertia):
            positive(f"hub.inertia_kgm2[{k}]", v)
        a, b, c = inertia
        _check(
            e,
            filename,
            "hub.inertia_kgm2",
            inertia,
            a + b >= c and b + c >= a and a + c >= b,
            "each moment <= the sum of the other two (triangle inequality)",
        )

    r = p.rotor
    positive("rotor.rigid_arm_length_m", r.rigid_arm_length_m)
    _check(e, filename, "rotor.tilt_rad", r.tilt_rad, 0 < r.tilt_rad < math.pi / 2, "0 < alpha < pi/2")
    positive("rotor.thrust_coefficient_N_s2", r.thrust_coefficient_N_s2)
    positive("rotor.drag_torque_ratio_m", r.drag_torque_ratio_m)
    nonnegative("rotor.thrust_min_N", r.thrust_min_N)
    _check(
        e,
        filename,
        "rotor.thrust_max_N",
        r.thrust_max_N,
        r.thrust_max_N > r.thrust_min_N,
        f"> rotor.thrust_min_N = {r.thrust_min_N}",
    )
    positive("rotor.mass_kg", r.mass_kg)
    positive("rotor.propeller_radius_m", r.propeller_radius_m)
    _check(e, filename, "rotor.motor_time_constant_s", r.motor_time_constant_s,
           0 <= r.motor_time_constant_s <= 1, "0 <= tau_m <= 1 s (0 = ideal)")
    _check(e, filename, "rotor.figure_of_merit", r.figure_of_merit, 0 < r.figure_of_merit <= 1, "0 < FM <= 1")
    positive("rotor.air_density_kg_m3", r.air_density_kg_m3)

    a = p.soft_arm
    nonnegative("soft_arm.root_offset_m", a.root_offset_m)
    for name, s in (("segment1", a.segment1), ("segment2", a.segment2)):
        key = f"soft_arm.{name}"
        positive(f"{key}.length_m", s.length_m)
        positive(f"{key}.mass_kg", s.mass_kg)
        positive(f"{key}.bending_stiffness_Nm_per_rad", s.bending_stiffness_Nm_per_rad)
        nonnegative(f"{key}.bending_damping_Nms_per_rad", s.bending_damping_Nms_per_rad)
        _check(
            e,
            filename,
            f"{key}.rest_curvature_rad",
            s.rest_curvature_rad,
            abs(s.rest_curvature_rad) < math.pi,
            "-pi < q0 < pi",
        )
    positive("soft_arm.tip_mass_kg", a.tip_mass_kg)
    positive("soft_arm.tip_radius_m", a.tip_radius_m)
    positive("soft_arm.tendon_torque_max_Nm", a.tendon_torque_max_Nm)

    c = p.contact
    positive("contact.tip_hydroelastic_modulus_Pa", c.tip_hydroelastic_modulus_Pa)
    positive("contact.body_hydroelastic_modulus_Pa", c.body_hydroelastic_modulus_Pa)
    nonnegative("contact.hunt_crossley_dissipation_s_per_m", c.hunt_crossley_dissipation_s_per_m)
    nonnegative("contact.static_friction", c.static_friction)
    _check(
        e,
        filename,
        "contact.dynamic_friction",
        c.dynamic_friction,
        0 <= c.dynamic_friction <= c.static_friction,
        f"0 <= mu_d <= contact.static_friction = {c.static_friction}",
    )

    pl = p.plant
    _check(e, filename, "plant.time_step_s", pl.time_step_s, 0 < pl.time_step_s <= 0.01, "0 < h <= 0.01 s")
    positive("plant.chord_stiffness_N_per_m", pl.chord_stiffness_N_per_m)
    nonnegative("plant.chord_damping_Ns_per_m", pl.chord_damping_Ns_per_m)
    nonnegative("plant.gravity_mps2", pl.gravity_mps2)

    if e:
        raise ParameterError("\n".join(e))


def load_vehicle(path: str | os.PathLike | None = None) -> VehicleParams:
    """Load and validate a vehicle file (the packaged default when ``path`` is None).

    A file may give only some keys; the others keep the packaged defaults.
    """
    default = load_yaml_file(DEFAULT_VEHICLE_FILE, VehicleParams) if path is not None else None
    target = DEFAULT_VEHICLE_FILE if path is None else Path(path)
    params = load_yaml_file(target, VehicleParams, defaults=default)
    validate_vehicle(params, str(target))
    return params
