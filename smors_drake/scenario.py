"""Scenario files: what to simulate, as typed strict YAML with variants.

A scenario may be written on a base (``base_scenario``), names a vehicle file (or the packaged
default), the arm model, the plant and simulator settings, the initial state, and three variant
parts chosen by YAML tags:

    plant: {time_step_s: 0.0005, kind: !ReducedCoordinates {substeps: 2}}   # or !MultibodyChain {...}
    controller: !PaperController {allocation: bounded, gains: {...}}       # or !Passive {}
    reference: !BouncingBall {gravity_fraction: 0.3, ...}                   # or !Setpoint {...}

A variant is a dataclass registered with ``register_plant`` / ``register_controller`` /
``register_reference`` of ``variants.base`` (re-exported here for plugin files; the tag is its class
name); it validates itself, adds itself to the diagram, and may contribute metrics, figures and a
report section. The built-in variants are in ``smors_drake.variants``; ``control/README.md`` shows how
to add a controller or a reference, ``model/README.md`` a plant kind. ``load_scenario`` checks every
value before any Drake object is built; errors name the file, the key and the allowed range.
"""

import copy
import dataclasses
import os
import typing
from pathlib import Path

from pydrake.systems.analysis import SimulatorConfig

import smors_drake.variants  # noqa: F401 (registers the built-in kinds: they live below this loader)
from smors_drake.evaluation.series import RunLimits
from smors_drake.model.grasp_object import GraspObject
from smors_drake.model.plant import ARM_MODELS, DEFAULT_TIME_STEP_S, ChainSettings
from smors_drake.params import STANDARD_GRAVITY_MPS2, VehicleParams, load_vehicle
from smors_drake.systems.disturbance import WindGust
from smors_drake.variants.base import (  # noqa: F401 (the plugin API: a plugin file imports these from here)
    CONTROLLERS,
    PLANTS,
    REFERENCES,
    ControllerVariant,
    PlantKind,
    ReferenceVariant,
    Variant,
    on_register,
    register_controller,
    register_plant,
    register_reference,
    registered,
)
from smors_drake.variants.multibody_chain import MultibodyChain
from smors_drake.yaml_io import (
    Checker,
    ParameterError,
    check_document,
    check_schema,
    finite,
    load_text,
    parse_text,
    read_document,
    spec,
    untagged_variants,
)

NoneType = type(None)


@dataclasses.dataclass
class InitialState:
    """Initial state of the vehicle (world frame W, z up)."""

    hub_position_m: list[float] = spec(factory=lambda: [0.0, 0.0, 0.5], length=3, lo=-1000.0, hi=1000.0)
    # roll, pitch, yaw
    hub_rpy_deg: list[float] = spec(factory=lambda: [0.0, 0.0, 0.0], length=3, lo=-180.0, hi=180.0)
    hub_velocity_mps: list[float] = spec(factory=lambda: [0.0, 0.0, 0.0], length=3, lo=-50.0, hi=50.0)  # in W
    # in B
    hub_angular_velocity_radps: list[float] = spec(factory=lambda: [0.0, 0.0, 0.0], length=3, lo=-100.0, hi=100.0)
    # Six segment curvatures [q_11, q_21, q_13, q_23, q_15, q_25] in rad; empty
    # means each segment at its rest curvature.
    arm_curvature_rad: list[float] = spec(factory=list, length=6, lo=-2.0, hi=2.0, allow_empty=True)
    # Start at the hover trim (arm curvatures that hold the reference's tip depths at rest
    # in the air); overrides arm_curvature_rad. Needs a controller with a reference.
    start_at_hover_trim: bool = False
    # Start the hub at the reference's initial position and velocity (e.g. a ball's release point and
    # forward speed, whatever its release height); hub_position_m and hub_velocity_mps are then not used.
    # Needs a controller with a reference.
    start_at_reference: bool = False


@dataclasses.dataclass
class PlantSection:
    """How the vehicle is simulated (the scenario's ``plant`` section): the keys every kind has, and the kind."""

    time_step_s: float = spec(DEFAULT_TIME_STEP_S, lo=1e-5, hi=0.01)  # plant step h [s]: inputs, logs, judgement
    gravity_mps2: float = spec(STANDARD_GRAVITY_MPS2, lo=0.0, hi=100.0)  # along -z_W [m/s^2]
    # Which plant is simulated, with its own keys: !MultibodyChain {...} (variants/multibody_chain.py, the
    # augmented-chain MultibodyPlant: the model) or !ReducedCoordinates {substeps} (variants/reduced_coordinates.py).
    kind: typing.Any = dataclasses.field(default_factory=MultibodyChain)

    @property
    def integration_step_s(self) -> float:
        """The step [s] the dynamics are integrated with (the kind's: e.g. a substep of the plant step)."""
        return self.kind.integration_step_s(self.time_step_s)

    def settings(self):
        """The ``model.plant.PlantSettings`` the vehicle's MultibodyPlant is built with."""
        return self.kind.plant_settings(self.time_step_s, self.gravity_mps2)


@dataclasses.dataclass
class Scenario:
    """One simulation job."""

    name: str = "unnamed"
    description: str = ""
    # A scenario file this one is written on, relative to this file: its keys are the defaults of this one's
    # (Drake's layering: sections merge, a variant with the same tag merges, lists replace). Empty in a run's
    # effective scenario.yaml, which holds every key.
    base_scenario: str = ""
    # Python files (relative to this file) that register variants of their own (control/README.md);
    # imported before the rest of the file is read. A base's plugins stay: this list adds to them.
    plugins: list[str] = dataclasses.field(default_factory=list)
    # Vehicle parameter file, relative to the scenario file; empty = packaged default.
    vehicle_file: str = ""
    # Scenario files (relative to this file) that `smors simulate` also runs, after this one, into
    # OUT/compare/<file stem>/, and whose headline numbers this run's report shows first, beside its own
    # (the main job: the identified paper design). Sweeps and studies do not run them; a compared run's
    # own compare_with is not followed; a run's recorded scenario.yaml holds none (they are runs of their
    # own, each with its scenario.yaml), and they are not part of the run's fingerprint. Not inherited from a
    # base_scenario.
    compare_with: list[str] = dataclasses.field(default_factory=list)
    # Model error: the simulated vehicle differs from the one the controller, the trims and the references
    # know by these vehicle keys, KEY=VALUE as in --set (e.g. "hub.mass_kg=1.32"); --set true_vehicle.KEY=VALUE
    # appends one. Empty: the plant is the vehicle the controller knows.
    true_vehicle_overrides: list[str] = dataclasses.field(default_factory=list)
    arm_model: str = spec("pcc", choices=ARM_MODELS)  # "pcc" (soft arms) or "rigid" (arms welded at rest shape)
    duration_s: float = spec(3.0, lo=0.001, hi=600.0)
    # Sample period of the logs (state, commands, thrusts, reference) [s], rounded to a whole
    # number of plant steps and never below one: every plant step at h >= 1 ms; at h = 0.5 ms every
    # second (the metrics are taken at every plant step whatever this period: evaluation.series).
    log_period_s: float = spec(0.001, lo=1e-5, hi=0.1)
    plant: PlantSection = dataclasses.field(default_factory=PlantSection)
    # Drake's simulator settings; the integrator matters only for continuous states (every state of
    # today's diagrams is discrete: plant, motor lag, controller hold).
    simulator: SimulatorConfig = dataclasses.field(default_factory=SimulatorConfig)
    initial: InitialState = dataclasses.field(default_factory=InitialState)
    limits: RunLimits = dataclasses.field(default_factory=RunLimits)  # when the run has failed
    # A 1 - cosine gust on the hub (systems.disturbance); zero duration or force: none.
    wind_gust: WindGust = dataclasses.field(default_factory=WindGust)
    # A free object on the ground for the arms to grasp (model.grasp_object); shape "none": no object.
    object: GraspObject = dataclasses.field(default_factory=GraspObject)
    # What drives the vehicle: a registered controller kind (tag), e.g. !PaperController {...};
    # !Passive {} for none. Required in a scenario file.
    controller: typing.Any = None
    # What the controller tracks: a registered reference kind (tag), e.g. !Setpoint {...}.
    reference: typing.Any = None
    # Show the run live in Meshcat (a local web server; its address is logged).
    meshcat: bool = False
    random_seed: int = spec(0, lo=0, hi=2**31 - 1)  # seeds the sensors' noise; the simulation is deterministic


@dataclasses.dataclass
class LoadedScenario:
    scenario: Scenario
    params: VehicleParams  # the vehicle the controller, the trims and the references know
    path: Path | None
    vehicle_path: Path | None = None  # None: the packaged default vehicle
    true_params: VehicleParams | None = None  # the simulated vehicle (None: ``params``, no model error)

    def __post_init__(self):
        if self.true_params is None:
            self.true_params = self.params

    @property
    def time_step_s(self) -> float:
        return self.scenario.plant.time_step_s

    @property
    def log_period_s(self) -> float:
        """The logs' sample period: ``scenario.log_period_s`` in whole plant steps, at least one."""
        h = self.time_step_s
        return h * max(1, round(self.scenario.log_period_s / h))

    @property
    def controlled(self) -> bool:
        return self.scenario.controller.needs_reference

    def parts(self) -> list[Variant]:
        """The scenario's variant parts (controller, then reference if any)."""
        return [p for p in (self.scenario.controller, self.scenario.reference) if p is not None]


def _update_unions() -> None:
    """Each variant field's type: the Union of the kinds registered for it (``variants.base``)."""
    for cls, field_name, kinds, optional in ((Scenario, "controller", CONTROLLERS, False),
                                              (Scenario, "reference", REFERENCES, True),
                                              (PlantSection, "kind", PLANTS, False)):
        members = tuple(kinds) + ((NoneType,) if optional else ())
        cls.__dataclass_fields__[field_name].type = typing.Union[members]  # noqa: UP007 (built at runtime)


on_register(_update_unions)


# The overrides that put a scenario on the MultibodyPlant (the jump scenarios run on the reduced plant;
# drop, hover and step on the MultibodyPlant). As --set arguments, or overrides= of load_scenario.
MULTIBODY_PLANT = ("plant.kind=!MultibodyChain {}",)


# omega h of the stiffest arm mode the plant step may reach: the discrete plant applies the bending
# springs explicitly, unstable beyond 2 (measured: drops diverged from omega h = 2.0-2.3 and were
# clean up to 1.5-2.2 for stiffnesses of 30-300 N m/rad); 1.5 keeps a margin.
STEP_STABILITY = 1.5


def stiffest_arm_mode_radps(params: VehicleParams) -> float:
    """The highest natural frequency [rad/s] of the free-floating vehicle's bending modes at the rest shape
    (undamped: the eigenvalues of B_q^-1 K of the reduced model)."""
    import numpy as np

    from smors_drake.model.reduced import ReducedPccModel, ReducedState

    model = ReducedPccModel(params)
    model.set_state(ReducedState([0.0, 0.0, 1.0], [1.0, 0.0, 0.0, 0.0], params.per_segment("rest_curvature_rad")))
    K = np.zeros((12, 12))
    K[6:, 6:] = np.diag(model.stiffness)
    return float(np.sqrt(np.linalg.eigvals(np.linalg.solve(model.mass_matrix(), K)).real.max()))


def validate_scenario(loaded: LoadedScenario, filename: str) -> None:
    """Raise ParameterError listing every out-of-range value of ``loaded``, one line each: the ranges of
    the schema (``yaml_io.spec``, the variant parts' included) and the relations between keys."""
    s = loaded.scenario
    c = Checker(filename)
    check_schema(c, s)  # every field's range and choices, the variant parts' fields too
    p = s.plant
    if finite(p.time_step_s) and finite(s.duration_s) and p.time_step_s > 0 and s.duration_s > 0:
        c.require(s.duration_s >= p.time_step_s, "duration_s", s.duration_s,
                  f">= plant.time_step_s = {p.time_step_s} s (at least one plant step)")
        steps = s.duration_s / p.time_step_s
        nearest = max(1, round(steps)) * p.time_step_s
        c.require(abs(steps - round(steps)) <= 1e-6 * max(1.0, steps), "duration_s", s.duration_s,
                  f"a whole number of plant steps of {p.time_step_s} s (e.g. {nearest:.6g})")
    if finite(s.log_period_s) and finite(s.duration_s) and s.duration_s > 0:
        c.require(s.log_period_s <= s.duration_s, "log_period_s", s.log_period_s,
                  f"<= duration_s = {s.duration_s} s (at least two samples)")
    from pydrake.systems.analysis import GetIntegrationSchemes

    c.choice("simulator.integration_scheme", s.simulator.integration_scheme, GetIntegrationSchemes())
    c.positive("simulator.max_step_size", s.simulator.max_step_size)
    c.number("simulator.accuracy", s.simulator.accuracy, 0.0, 1.0, lo_open=True, allowed="0 < accuracy <= 1")
    c.number("simulator.start_time", s.simulator.start_time, 0.0, 0.0, allowed="0 (runs start at t = 0)")
    c.nonnegative("simulator.target_realtime_rate", s.simulator.target_realtime_rate)
    here = Path(loaded.path).parent if loaded.path is not None else Path(".")
    for k, name in enumerate(s.compare_with):
        c.require((here / name).is_file(), f"compare_with[{k}]", name,
                  f"an existing scenario file (relative to {here})")
    init = s.initial
    if init.arm_curvature_rad and s.arm_model == "rigid":
        c.require(False, "initial.arm_curvature_rad", init.arm_curvature_rad,
                  "empty with arm_model: rigid (the rigid arms are welded at their rest shape)")
    if s.arm_model == "pcc" and not c.errors:
        omega = stiffest_arm_mode_radps(loaded.true_params)
        step = p.integration_step_s  # what integrates the springs
        limit = STEP_STABILITY / omega * p.time_step_s / step
        c.require(omega * step <= STEP_STABILITY, "plant.time_step_s", p.time_step_s,
                  f"<= {limit:.3g} s for this vehicle: its stiffest bending mode ({omega:.0f} rad/s) "
                  f"needs omega h <= {STEP_STABILITY} (the plant's springs are explicit: omega h > 2 is unstable)")
    if s.object.present:
        c.require(s.object.static_friction >= s.object.dynamic_friction, "object.static_friction",
                  s.object.static_friction, f">= object.dynamic_friction = {s.object.dynamic_friction} (Coulomb)")
    p.kind.validate(c, "plant.kind", loaded)  # what the kind does not model
    c.require(s.controller is not None, "controller", s.controller,
              "a controller kind: " + ", ".join(f"!{k.__name__}" for k in CONTROLLERS))
    if s.controller is not None:
        if s.controller.needs_reference:
            c.require(s.reference is not None, "reference", s.reference,
                      "a reference kind for the controller: " + ", ".join(f"!{k.__name__}" for k in REFERENCES))
        else:
            for flag in ("start_at_hover_trim", "start_at_reference"):
                if getattr(init, flag):
                    c.require(False, f"initial.{flag}", True, "false without a controller (!Passive)")
            if s.reference is not None:  # it would never be built, and its metrics would find nothing
                c.require(False, "reference", f"!{type(s.reference).__name__}",
                          f"none with !{type(s.controller).__name__}, which tracks no reference (remove it, or "
                          "choose a controller that tracks it, e.g. !PaperController)")
    for key, part in (("controller", s.controller), ("reference", s.reference)):
        if part is not None:
            part.validate(c, key, loaded)
    c.raise_if_any()


VEHICLE_PREFIX = "vehicle."
TRUE_VEHICLE_PREFIX = "true_vehicle."


def split_overrides(overrides) -> tuple[list[str], list[str], list[str]]:
    """(scenario overrides, vehicle overrides, true-vehicle overrides; the prefixes removed from the last two)."""
    scenario, vehicle, true = [], [], []
    for item in overrides or ():
        if not isinstance(item, str) or "=" not in item:
            raise ParameterError(f"--set {item!r}: expected KEY=VALUE, e.g. reference.gravity_fraction=0.5, "
                                 "vehicle.rotor.tilt_rad=0.5 or true_vehicle.hub.mass_kg=1.3")
        item = item.strip()
        if item.startswith(TRUE_VEHICLE_PREFIX):
            true.append(item[len(TRUE_VEHICLE_PREFIX):])
        elif item.startswith(VEHICLE_PREFIX):
            vehicle.append(item[len(VEHICLE_PREFIX):])
        else:
            scenario.append(item)
    return scenario, vehicle, true


def apply_overrides(root, overrides, filename: str, prefix: str = "") -> None:
    """Apply command-line ``key.path=value`` overrides to a scenario (or vehicle parameters).

    The value is YAML (variant tags included, e.g. ``reference=!Setpoint {position_m: [0, 0, 1]}``)
    and is checked and converted exactly as the same key in a file would be.
    """
    from smors_drake.yaml_io import _fields, is_section

    for item in overrides or ():
        if "=" not in item:
            raise ParameterError(f"--set {item!r}: expected KEY=VALUE, e.g. reference.gravity_fraction=0.5")
        key, text = item.split("=", 1)
        key = key.strip()
        parts = key.split(".")
        key = prefix + key
        if not prefix:
            moved = _moved_key(key, parse_text(f"value: {text}", f"{filename}: --set {key}")["value"], cli=True)
            if moved:
                raise ParameterError(f"{filename}: --set {key}: {moved}")
            if key == "base_scenario":
                raise ParameterError(f"{filename}: --set: key 'base_scenario' is read from the file only; write "
                                     "a scenario file that names its base")
        target = root
        for name in parts[:-1]:
            fields = _fields(type(target))
            if name not in fields or not is_section(type(getattr(target, name))):
                raise ParameterError(f"{filename}: --set: unknown key '{key}'")
            target = getattr(target, name)
        leaf = parts[-1]
        fields = _fields(type(target))
        if leaf not in fields:
            raise ParameterError(f"{filename}: --set: unknown key '{key}'; allowed here: {', '.join(fields)}")
        document = f"value: {text}"
        raw = parse_text(document, f"{filename}: --set {key}")
        holder = dataclasses.make_dataclass("Override", [("value", fields[leaf], dataclasses.field(
            default_factory=lambda target=target, leaf=leaf: copy.deepcopy(getattr(target, leaf))))])
        untagged = untagged_variants(raw, holder)
        if untagged:  # Drake would read it as the Union's first kind, silently replacing the current one
            rest = untagged[0].removeprefix("value").lstrip(".")
            current = _kind_at(getattr(target, leaf), rest) if rest else type(getattr(target, leaf)).__name__
            name = f"{key}.{rest}" if rest else key
            raise ParameterError(f"{filename}: --set {key}: key '{name}' must name its kind (a tag such as "
                                 f"!{current} {{...}}): untagged, it would be read as the first kind's defaults")
        errors = check_document(raw, holder, f"{filename}: --set")
        if errors:
            raise ParameterError("\n".join(e.replace("key 'value", f"key '{key}") for e in errors))
        setattr(target, leaf, load_text(document, raw, holder, f"{filename}: --set {key}").value)


def _vehicle_path(scenario: Scenario, path: Path) -> Path | None:
    return (path.parent / scenario.vehicle_file) if scenario.vehicle_file else None


def load_scenario(path, duration_s: float | None = None, time_step_s: float | None = None,
                  overrides=None) -> LoadedScenario:
    """Load (on its ``base_scenario``, if it names one), override (command line: duration, step, ``key=value``
    pairs) and validate a scenario.

    The result holds typed dataclasses: ``scenario`` (``Scenario``: plant, controller, reference, limits,
    ...) and ``params`` (``VehicleParams``: the vehicle). Overrides are checked like ``--set``; a field
    set by hand afterwards is not.

    Example::

        from smors_drake import load_scenario

        loaded = load_scenario("diagrams/step.yaml", duration_s=2.0, overrides=["vehicle.hub.mass_kg=1.3"])
        loaded.scenario.controller.gains.k_p = [4.0, 4.0, 4.0]
        print(loaded.params.hub.mass_kg, loaded.scenario.reference)
    """
    path = Path(path)
    scenario = _load_layered(path, ())
    scenario_overrides, vehicle_overrides, true_overrides = split_overrides(overrides)
    apply_overrides(scenario, scenario_overrides, str(path))
    scenario.true_vehicle_overrides = list(scenario.true_vehicle_overrides) + true_overrides
    if duration_s is not None:
        scenario.duration_s = duration_s
    if time_step_s is not None:
        scenario.plant.time_step_s = time_step_s
    vehicle_path = _vehicle_path(scenario, path)
    params = load_vehicle(vehicle_path)
    if vehicle_overrides:
        from smors_drake.params import validate_vehicle

        apply_overrides(params, vehicle_overrides, str(path), prefix=VEHICLE_PREFIX)
        validate_vehicle(params, f"{vehicle_path or 'the packaged vehicle'} (with --set vehicle.*)")
    true_params = None
    if scenario.true_vehicle_overrides:
        from smors_drake.params import validate_vehicle

        true_params = copy.deepcopy(params)
        apply_overrides(true_params, scenario.true_vehicle_overrides, f"{path}: true_vehicle_overrides",
                        prefix=TRUE_VEHICLE_PREFIX)
        validate_vehicle(true_params, f"{path}: the simulated vehicle (true_vehicle_overrides)")
    loaded = LoadedScenario(scenario, params, path, vehicle_path, true_params)
    validate_scenario(loaded, str(path))
    return loaded


def _load_layered(path: Path, chain: tuple[Path, ...]) -> Scenario:
    """The scenario of ``path`` on its base (recursively): the base's keys are the defaults of this file's.

    ``chain``: the files that named this one as their base (a cycle is refused). The base's relative paths
    (``vehicle_file``, ``plugins``) are rebased onto this file's folder; ``base_scenario`` is emptied."""
    resolved = path.resolve()
    if resolved in chain:
        loop = " -> ".join(str(p) for p in (*chain, resolved))
        raise ParameterError(f"{path}: key 'base_scenario': the bases form a cycle ({loop})")
    text, raw = read_document(path)
    defaults = None
    if isinstance(raw, dict):
        _import_plugins(raw.get("plugins"), path)
        _check_moved_keys(raw, path)
        base = raw.get("base_scenario")
        if base:
            if not isinstance(base, str):
                raise ParameterError(f"{path}: key 'base_scenario' = {base!r}: expected a scenario file name")
            base_path = path.parent / base
            if not base_path.is_file():
                raise ParameterError(f"{path}: key 'base_scenario' = {base!r}: no such file ({base_path})")
            defaults = _rebased(_load_layered(base_path, (*chain, resolved)), base_path.parent, path.parent)
            untagged = untagged_variants(raw, Scenario)
            if untagged:
                raise ParameterError(
                    f"{path}: key '{untagged[0]}' must name its kind (a tag such as !{_kind_at(defaults, untagged[0])}"
                    " {...}) in a scenario with a base_scenario: untagged, the loader would reset the base's section "
                    "to the first kind's defaults")
        elif "controller" not in raw and "_tag" not in raw:
            raise ParameterError(
                f"{path}: key 'controller' is required: a controller kind such as !PaperController {{...}}, or "
                "!Passive {} for an unactuated vehicle")
    scenario = load_text(text, raw, Scenario, str(path), defaults)
    if defaults is not None:  # a base's plugins define its kinds: the child's list adds to them, not replaces
        scenario.plugins = defaults.plugins + [p for p in scenario.plugins if p not in defaults.plugins]
        if "compare_with" not in raw:  # what the base's own runs are compared with: not inherited
            scenario.compare_with = []
    scenario.base_scenario = ""
    return scenario


def _kind_at(obj, key: str) -> str:
    """The class name of the variant at ``key`` (dotted) below ``obj``."""
    for name in key.split("."):
        obj = getattr(obj, name, None)
    return type(obj).__name__ if obj is not None else "Kind"


def _rebased(scenario: Scenario, base_dir: Path, child_dir: Path) -> Scenario:
    """``scenario`` (loaded from ``base_dir``) with its relative file names relative to ``child_dir``."""
    def rebase(name: str) -> str:
        return os.path.relpath(base_dir / name, child_dir) if name and not os.path.isabs(name) else name

    scenario.vehicle_file = rebase(scenario.vehicle_file)
    scenario.plugins = [rebase(name) for name in scenario.plugins]
    scenario.compare_with = [rebase(name) for name in scenario.compare_with]
    return scenario


def _import_plugins(plugins, path: Path) -> None:
    """Import the scenario's plugin files (they register their variants when imported)."""
    import importlib.util
    import sys

    if plugins is None:
        return
    if not isinstance(plugins, list) or not all(isinstance(p, str) for p in plugins):
        raise ParameterError(f"{path}: key 'plugins' = {plugins!r}: expected a list of Python file names")
    for name in plugins:
        file = (path.parent / name).resolve()
        if not file.is_file() or file.suffix != ".py":
            raise ParameterError(f"{path}: key 'plugins': {name!r} is not a Python file ({file})")
        module_name = f"smors_plugin_{file.stem}_{abs(hash(str(file)))}"
        if module_name in sys.modules:
            continue
        spec = importlib.util.spec_from_file_location(module_name, file)
        module = importlib.util.module_from_spec(spec)
        sys.modules[module_name] = module
        try:
            spec.loader.exec_module(module)
        except Exception as e:  # a user's file: report it as bad input, naming it
            del sys.modules[module_name]
            raise ParameterError(f"{path}: key 'plugins': importing {file} failed: {type(e).__name__}: {e}") from None


# The plant's keys before the plant kind was a variant (issue #22): where each went.
_CHAIN_KEYS = tuple(f.name for f in dataclasses.fields(ChainSettings))


def _moved_key(key: str, value, cli: bool = False) -> str:
    """What to write instead of the earlier format's ``key: value`` ('' when it is not one): in a file, or
    (``cli``) on the command line."""
    if key == "time_step_s":
        return "key 'time_step_s' moved to 'plant.time_step_s'"

    def write(kind: str, leaf: str = "") -> str:
        if not cli:
            return f"write 'kind: {kind}' in the plant section"
        return (f"write --set plant.kind.{leaf}=... (on that kind), or " if leaf else "write ") + \
            f"--set 'plant.kind={kind}'"

    if key == "plant.kind" and value in ("reduced", "multibody"):
        kind = "!ReducedCoordinates {substeps: N}" if value == "reduced" else "!MultibodyChain {}"
        return f"key 'plant.kind' = {value!r} is the earlier format; {write(kind)}"
    if key == "plant.reduced_substeps":
        kind = "!ReducedCoordinates {substeps: N}"
        return f"key 'plant.reduced_substeps' moved into the kind: {write(kind, 'substeps')}"
    leaf = key.removeprefix("plant.")
    if key.startswith("plant.") and leaf in _CHAIN_KEYS:
        return (f"key '{key}' moved into the kind (it sets the MultibodyPlant only): "
                f"{write(f'!MultibodyChain {{{leaf}: ...}}', leaf)}")
    return ""


def _check_moved_keys(raw: dict, path: Path) -> None:
    """Clear errors for the keys of the earlier scenario format."""
    plant = raw.get("plant")
    keys = [(k, v) for k, v in raw.items()] + ([(f"plant.{k}", v) for k, v in plant.items()]
                                             if isinstance(plant, dict) else [])
    for key, value in keys:
        moved = _moved_key(key, value)
        if moved:
            raise ParameterError(f"{path}: {moved}")
    ctrl = raw.get("controller")
    if isinstance(ctrl, dict) and "_tag" not in ctrl and ("enabled" in ctrl or "reference" in ctrl):
        raise ParameterError(
            f"{path}: key 'controller' uses the earlier format (enabled/reference/setpoint/bouncing_ball); write "
            "'controller: !PaperController {allocation, period_s, gains}' and a top-level "
            "'reference: !Setpoint {...}' or '!BouncingBall {...}' (see diagrams/*.yaml)")
