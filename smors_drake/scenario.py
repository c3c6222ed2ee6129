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
from smors_drake.systems.controller import ALLOCATIONS, ControllerGains
from smors_drake.systems.trajectories import ATTITUDES, BouncingBallConfig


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
    # Start at the hover trim (arm curvatures that hold the setpoint's tip depths
    # at rest in the air); overrides arm_curvature_rad. Needs the controller.
    start_at_hover_trim: bool = False


@dataclass
class SetpointConfig:
    """A constant reference: hub pose and soft-arm tip depths."""

    position_m: list[float] = field(default_factory=lambda: [0.0, 0.0, 1.0])  # p_d in W
    rpy_deg: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])  # R_d as roll, pitch, yaw
    # Tip depth of each soft arm below its root [m]; empty = that of the rest shape.
    arm_tip_depth_m: list[float] = field(default_factory=list)


@dataclass
class ControllerConfig:
    """The paper's closed-loop controller."""

    enabled: bool = False
    allocation: str = "pseudoinverse"  # or "bounded" (QP within thrust and tendon limits)
    period_s: float = 0.002  # sampling period [s], a whole multiple of the plant step
    gains: ControllerGains = field(default_factory=ControllerGains)
    # "setpoint" (constant, below) or "bouncing_ball" (the paper's jump, starting at the
    # setpoint's position and attitude and keeping its arm tip depths).
    reference: str = "setpoint"
    setpoint: SetpointConfig = field(default_factory=SetpointConfig)
    bouncing_ball: BouncingBallConfig = field(default_factory=BouncingBallConfig)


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
    # Sample period of the logs (state, commands, thrusts, reference) [s], rounded to a whole
    # number of plant steps and never below one: every plant step at h >= 1 ms; at h = 0.25 ms
    # every fourth (a 4 s jump logged at every step writes an 18 MB CSV).
    log_period_s: float = 0.001
    initial: InitialState = field(default_factory=InitialState)
    controller: ControllerConfig = field(default_factory=ControllerConfig)
    # Show the run live in Meshcat (a local web server; its address is logged). Every jump
    # run also writes an offline replay, replay.html, whatever this says.
    meshcat: bool = False
    random_seed: int = 0  # recorded with the run; the drop itself is deterministic


@dataclass
class LoadedScenario:
    scenario: Scenario
    params: VehicleParams
    path: Path | None

    @property
    def time_step_s(self) -> float:
        return self.scenario.time_step_s or self.params.plant.time_step_s

    @property
    def log_period_s(self) -> float:
        """The logs' sample period: ``scenario.log_period_s`` in whole plant steps, at least one."""
        h = self.time_step_s
        return h * max(1, round(self.scenario.log_period_s / h))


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
    if not (math.isfinite(s.log_period_s) and 0 < s.log_period_s <= 0.1):
        bad("log_period_s", s.log_period_s, "0 < period <= 0.1 s")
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
    c = s.controller
    if c.allocation not in ALLOCATIONS:
        bad("controller.allocation", c.allocation, " or ".join(ALLOCATIONS))
    if not (0 < c.period_s <= 0.1):
        bad("controller.period_s", c.period_s, "0 < T_c <= 0.1 s")
    for key in ("k_p", "k_v", "k_R", "k_w"):
        value = getattr(c.gains, key)
        if len(value) != 3 or not all(math.isfinite(v) and v > 0 for v in value):
            bad(f"controller.gains.{key}", value, "3 positive numbers")
    for key in ("k_p_arm", "k_d_arm"):
        value = getattr(c.gains, key)
        if not (math.isfinite(value) and value > 0):
            bad(f"controller.gains.{key}", value, "> 0")
    w = c.gains.bounded_task_weights
    if len(w) != 3 or not all(v > 0 for v in w):
        bad("controller.gains.bounded_task_weights", w, "3 positive numbers")
    sp = c.setpoint
    if len(sp.position_m) != 3 or not all(math.isfinite(v) for v in sp.position_m):
        bad("controller.setpoint.position_m", sp.position_m, "3 finite numbers")
    if len(sp.rpy_deg) != 3 or not all(math.isfinite(v) for v in sp.rpy_deg):
        bad("controller.setpoint.rpy_deg", sp.rpy_deg, "3 finite numbers")
    if sp.arm_tip_depth_m and (len(sp.arm_tip_depth_m) != 3 or not all(-0.3 < v < 0.3 for v in sp.arm_tip_depth_m)):
        bad("controller.setpoint.arm_tip_depth_m", sp.arm_tip_depth_m, "empty or 3 values in (-0.3, 0.3) m")
    if c.reference not in ("setpoint", "bouncing_ball"):
        bad("controller.reference", c.reference, "setpoint or bouncing_ball")
    b = c.bouncing_ball
    for key, value, ok, allowed in (
        ("gravity_fraction", b.gravity_fraction, 0 <= b.gravity_fraction <= 1, "0 <= gamma <= 1"),
        ("forward_speed_mps", b.forward_speed_mps, 0 <= b.forward_speed_mps <= 10, "0 <= v <= 10 m/s"),
        ("ball_radius_m", b.ball_radius_m, 0 < b.ball_radius_m < b.release_height_m,
         f"0 < r < release_height_m = {b.release_height_m}"),
        ("contact_frequency_radps", b.contact_frequency_radps, 0 < b.contact_frequency_radps <= 200, "0 < w_b <= 200"),
        ("damping_ratio", b.damping_ratio, 0 <= b.damping_ratio < 1, "0 <= zeta < 1"),
        ("start_time_s", b.start_time_s, 0 <= b.start_time_s, ">= 0 s"),
        ("level_band_m", b.level_band_m, 0 < b.level_band_m <= 1, "0 < band <= 1 m"),
    ):
        if not (math.isfinite(value) and ok):
            bad(f"controller.bouncing_ball.{key}", value, allowed)
    if b.attitude not in ATTITUDES:
        bad("controller.bouncing_ball.attitude", b.attitude, " or ".join(ATTITUDES))
    if s.initial.start_at_hover_trim and not c.enabled:
        bad("initial.start_at_hover_trim", True, "only with controller.enabled: true")
    if c.enabled and s.arm_model != "pcc":
        bad("arm_model", s.arm_model, "pcc when controller.enabled is true")
    if errors:
        raise ParameterError("\n".join(errors))


def check_timing(loaded: "LoadedScenario") -> None:
    """The control period must be a whole multiple of the plant step."""
    h, T = loaded.time_step_s, loaded.scenario.controller.period_s
    n = round(T / h)
    if loaded.scenario.controller.enabled and (n < 1 or abs(n * h - T) > 1e-12):
        raise ParameterError(
            f"{loaded.path}: key 'controller.period_s' = {T!r} is out of range; allowed: a whole multiple of "
            f"the plant step {h!r} s"
        )


def apply_overrides(scenario: Scenario, overrides, filename: str) -> None:
    """Apply command-line ``key.path=value`` overrides (value in YAML) to a loaded scenario."""
    import dataclasses

    import yaml

    for item in overrides or ():
        if "=" not in item:
            raise ParameterError(f"--set {item!r}: expected KEY=VALUE, e.g. controller.gains.k_p_arm=200")
        key, text = item.split("=", 1)
        parts = key.strip().split(".")
        target = scenario
        for name in parts[:-1]:
            if not dataclasses.is_dataclass(target) or not hasattr(target, name):
                raise ParameterError(f"{filename}: --set: unknown key '{key}'")
            target = getattr(target, name)
        leaf = parts[-1]
        if not dataclasses.is_dataclass(target) or leaf not in {f.name for f in dataclasses.fields(target)}:
            raise ParameterError(f"{filename}: --set: unknown key '{key}'")
        old = getattr(target, leaf)
        try:
            value = yaml.safe_load(text)
        except yaml.YAMLError as e:
            raise ParameterError(f"{filename}: --set {key}: malformed value {text!r}: {e}") from None
        if isinstance(old, float) and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        if dataclasses.is_dataclass(old) or type(value) is not type(old):
            raise ParameterError(f"{filename}: --set {key}={text}: expected a {type(old).__name__}, got {value!r}")
        setattr(target, leaf, value)


def load_scenario(path, duration_s: float | None = None, time_step_s: float | None = None,
                  overrides=None) -> LoadedScenario:
    """Load, override (command line: duration, step, ``key=value`` pairs) and validate a scenario."""
    path = Path(path)
    scenario = load_yaml_file(path, Scenario)
    apply_overrides(scenario, overrides, str(path))
    if duration_s is not None:
        scenario.duration_s = duration_s
    if time_step_s is not None:
        scenario.time_step_s = time_step_s
    validate_scenario(scenario, str(path))
    vehicle = (path.parent / scenario.vehicle_file) if scenario.vehicle_file else None
    params = load_vehicle(vehicle)
    loaded = LoadedScenario(scenario, params, path)
    check_timing(loaded)
    return loaded
