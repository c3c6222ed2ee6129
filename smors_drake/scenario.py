"""Scenario files: what to simulate, as typed strict YAML.

A scenario names a vehicle file (or the packaged default), the arm model, the
duration and step, and the initial state. ``load_scenario`` checks every value
before any Drake object is built; errors name the file, the key and the range.
"""

import math
from dataclasses import dataclass, field
from pathlib import Path

from smors_drake.model.plant import ARM_MODELS
from smors_drake.params import ParameterError, VehicleParams, load_vehicle, load_yaml_file


@dataclass
class InitialState:
    """Initial state of the vehicle (world frame W, z up)."""

    hub_position_m: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.5])
    hub_rpy_deg: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])  # roll, pitch, yaw
    hub_velocity_mps: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])  # in W
    hub_angular_velocity_radps: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])  # in B
    # Six segment curvatures [q_11, q_21, q_13, q_23, q_15, q_25] in rad; empty
    # means each segment at its rest curvature.
    arm_curvature_rad: list[float] = field(default_factory=list)


@dataclass
class Scenario:
    """One simulation job."""

    name: str = "unnamed"
    description: str = ""
    # Vehicle parameter file, relative to the scenario file; empty = packaged default.
    vehicle_file: str = ""
    arm_model: str = "pcc"  # "pcc" (soft arms) or "rigid" (arms welded at rest shape)
    duration_s: float = 3.0
    time_step_s: float = 0.0  # plant step h [s]; 0 = the vehicle file's plant.time_step_s
    initial: InitialState = field(default_factory=InitialState)
    random_seed: int = 0  # recorded with the run; the drop itself is deterministic


@dataclass
class LoadedScenario:
    scenario: Scenario
    params: VehicleParams
    path: Path | None

    @property
    def time_step_s(self) -> float:
        return self.scenario.time_step_s or self.params.plant.time_step_s


def validate_scenario(s: Scenario, filename: str) -> None:
    errors = []

    def bad(key, value, allowed):
        errors.append(f"{filename}: key '{key}' = {value!r} is out of range; allowed: {allowed}")

    if s.arm_model not in ARM_MODELS:
        bad("arm_model", s.arm_model, " or ".join(ARM_MODELS))
    if not (math.isfinite(s.duration_s) and 0 < s.duration_s <= 600):
        bad("duration_s", s.duration_s, "0 < T <= 600 s")
    if not (s.time_step_s == 0 or 0 < s.time_step_s <= 0.01):
        bad("time_step_s", s.time_step_s, "0 (vehicle default) or 0 < h <= 0.01 s")
    init = s.initial
    for key, value, n in (
        ("initial.hub_position_m", init.hub_position_m, 3),
        ("initial.hub_rpy_deg", init.hub_rpy_deg, 3),
        ("initial.hub_velocity_mps", init.hub_velocity_mps, 3),
        ("initial.hub_angular_velocity_radps", init.hub_angular_velocity_radps, 3),
    ):
        if len(value) != n or not all(math.isfinite(v) for v in value):
            bad(key, value, f"{n} finite numbers")
    if init.arm_curvature_rad and (
        len(init.arm_curvature_rad) != 6 or not all(abs(v) < math.pi for v in init.arm_curvature_rad)
    ):
        bad("initial.arm_curvature_rad", init.arm_curvature_rad, "empty or 6 values in (-pi, pi)")
    if init.hub_position_m and len(init.hub_position_m) == 3 and init.hub_position_m[2] < 0:
        bad("initial.hub_position_m[2]", init.hub_position_m[2], ">= 0 m (above the ground)")
    if errors:
        raise ParameterError("\n".join(errors))


def load_scenario(path, duration_s: float | None = None, time_step_s: float | None = None) -> LoadedScenario:
    """Load, override (command line) and validate a scenario and its vehicle."""
    path = Path(path)
    scenario = load_yaml_file(path, Scenario)
    if duration_s is not None:
        scenario.duration_s = duration_s
    if time_step_s is not None:
        scenario.time_step_s = time_step_s
    validate_scenario(scenario, str(path))
    vehicle = (path.parent / scenario.vehicle_file) if scenario.vehicle_file else None
    params = load_vehicle(vehicle)
    return LoadedScenario(scenario, params, path)
