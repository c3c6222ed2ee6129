"""The option matrix: every option of the scenario and vehicle schemas, in short runs.

The cases are generated from the schemas (``yaml_io.spec`` metadata): every choice of a
string option, the other value of every boolean, every number (and every list, all its
elements at once) at each end of its allowed range, each in the short runs where it acts
(``PLACES``). An option added to a schema is in the matrix the day it is added.

Every case must end as ``EXPECTED`` says (default: ``ok``): a documented refusal (one clear
line, before anything runs), or a run whose status matches its numbers. A traceback, a
divergence, non-finite metrics, or a status its numbers contradict fails it.

    python tests/option_matrix.py                 # run every case, print the table
    python tests/option_matrix.py --only vehicle.rotor --workers 2
"""

import argparse
import dataclasses
import math
import multiprocessing
import sys
import time
import traceback
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DIAGRAMS = ROOT / "diagrams"

# The short runs an option is tried in: scenario file and duration [s].
BASES = {
    "closed": ("step.yaml", 0.3),  # 0.5 m and 20 deg steps from hover, pseudo-inverse, 2 ms
    "passive": ("drop.yaml", 0.3),  # the passive drop: the tips land at about 0.21 s
    "jump": ("jump_efficient.yaml", 0.8),  # the gait: release, landing, push-off; 0.5 ms, bounded QP, reduced plant
    "grasp": ("grasp.yaml", 0.1),  # the pick and place's start: the ball on the ground, the MultibodyPlant at 2 ms
}
# The variant parts whose kind a case may swap in: a field of a plant kind other than the base's runs on
# that base with the kind swapped in first (e.g. the MultibodyPlant's contact model on the gait's base).
SWAPPABLE = ("plant.kind",)

# Where each option acts (first matching key prefix wins).
PLACES = (
    ("vehicle.contact.", ("passive", "jump")),
    ("vehicle.", ("closed", "passive")),
    ("plant.kind.contact_model", ("passive", "jump")),
    ("plant.kind.discrete_contact_approximation", ("passive", "jump")),
    ("plant.kind.substeps", ("closed", "passive", "jump")),
    ("plant.kind.chord_", ("closed", "passive")),
    ("plant.kind.body_ground_contact", ("closed", "passive")),
    ("plant.kind", ("closed", "passive", "jump")),  # the kind itself: every other plant kind on each base
    ("plant.", ("closed", "passive")),
    ("initial.", ("closed", "passive")),
    ("limits.", ("closed", "jump")),
    ("controller.contact_law.", ("jump",)),
    ("controller.contact_sensor.", ("jump",)),
    ("controller.allocation", ("closed", "jump")),
    ("controller.gains.arm_control", ("closed", "jump")),
    ("controller.", ("closed",)),
    ("reference.", ("closed", "jump", "grasp")),  # a reference variant's fields: only where the base uses it
    ("object.", ("grasp",)),
    ("", ("closed", "passive")),
)

# Options that are not in the matrix, and why (a new non-spec option fails test_every_option_is_covered).
NOT_IN_MATRIX = {
    "name": "a label", "description": "a label", "vehicle_file": "a path (the second vehicle is tested apart)",
    "plugins": "paths of plugin files (tests/test_extensions.py)",
    "compare_with": "paths of scenarios run beside this one (tests/test_scenario.py, tests/test_jump.py)",
    "controller": "the variant kind itself (each base uses one)", "reference": "the variant kind itself",
    "base_scenario": "a path (the layering is tested in tests/test_scenario.py); the bases of the matrix use it",
    "true_vehicle_overrides": "model error, KEY=VALUE vehicle overrides: tests/test_study.py (and every vehicle "
                              "key is in the matrix itself)",
    "simulator": "Drake's SimulatorConfig: every diagram is discrete (plant, motor lag, controller), so the "
                 "integrator never runs; validate_scenario checks its values",
}
# Ends that are not run, and why.
SKIPPED_ENDS = {
    ("duration_s", "hi"): "600 s costs minutes; its only effect is length (the 4 s jump tests run long)",
    ("meshcat", True): "starts a web server; the live view is tested in tests/test_replay.py",
}

# Extra overrides that an end needs to be meaningful: (key, end) or (key, end, base) -> overrides.
STIFF = {"plant.time_step_s": 0.0005}  # the step rule's h for a stiffer arm (controller period 4 steps)
CONTEXT = {
    # 1e-5 s steps: 0.3 s would be 30 000 steps; 10 ms shows that the step works.
    ("plant.time_step_s", "lo"): {"duration_s": 0.01, "controller.period_s": 1e-5},
    ("plant.time_step_s", "hi", "passive"): {"arm_model": "rigid"},  # the PCC arms need h <= 4 ms (step rule)
    ("duration_s", "lo"): {"plant.time_step_s": 0.001, "controller.period_s": 0.001},  # one plant step
    # the reduced plant refuses a run that goes on after a strike (tests/test_reduced_plant.py): the gait on the
    # MultibodyPlant
    ("limits.stop", False, "jump"): {"plant.kind": "!MultibodyChain {}"},
    ("limits.ground_strike", False, "jump"): {"plant.kind": "!MultibodyChain {}"},
    ("controller.period_s", "lo"): {"plant.time_step_s": 1e-5, "duration_s": 0.01},
    ("controller.contact_sensor.period_s", "lo"): {"plant.time_step_s": 1e-5, "duration_s": 0.02},
    ("controller.contact_sensor.force_on_N", "lo"): {"controller.contact_sensor.force_off_N": 0.0},
    ("controller.contact_sensor.force_off_N", "hi"): {"controller.contact_sensor.force_on_N": 1000.0},
    ("vehicle.rotor.thrust_min_N", "hi"): {"vehicle.rotor.thrust_max_N": 200.0},
    ("vehicle.rotor.thrust_max_N", "lo"): {"vehicle.rotor.thrust_min_N": 0.0},
    ("vehicle.contact.static_friction", "lo"): {"vehicle.contact.dynamic_friction": 0.0},
    ("object.static_friction", "lo"): {"object.dynamic_friction": 0.0},
    ("object.dynamic_friction", "hi"): {"object.static_friction": 2.0},
    ("vehicle.contact.dynamic_friction", "hi"): {"vehicle.contact.static_friction": 2.0},
    ("plant.gravity_mps2", "lo", "closed"): {"vehicle.rotor.thrust_min_N": 0.0},  # weightless: no idle thrust
    # The step far from the origin (float precision at 1 km).
    ("initial.hub_position_m", "hi", "closed"): {"reference.position_m": [999.5, 1000.0, 1000.0]},
    ("reference.position_m", "hi", "closed"): {"initial.hub_position_m": [999.5, 1000.0, 1000.0]},
    ("reference.start_xy_m", "lo"): {"initial.hub_position_m": [-1000.0, -1000.0, 0.38]},
    ("reference.start_xy_m", "hi"): {"initial.hub_position_m": [1000.0, 1000.0, 0.38]},
    ("reference.forward_speed_mps", "hi"): {"initial.hub_velocity_mps": [10.0, 0.0, 0.0]},
    ("reference.release_height_m", "hi"): {"initial.hub_position_m": [0.0, 0.0, 10.0],
                                           "reference.contact_frequency_radps": 200.0},
    ("vehicle.soft_arm.segment1.length_m", "lo"): STIFF,
    ("vehicle.soft_arm.segment2.length_m", "lo"): STIFF,
    ("vehicle.soft_arm.segment1.bending_stiffness_Nm_per_rad", "hi"): STIFF,
    ("vehicle.soft_arm.segment2.bending_stiffness_Nm_per_rad", "hi"): {"plant.time_step_s": 0.00025},
    ("vehicle.soft_arm.segment1.length_m", "hi", "passive"): {"initial.hub_position_m": [0.0, 0.0, 1.3]},
    ("vehicle.soft_arm.segment2.length_m", "hi", "passive"): {"initial.hub_position_m": [0.0, 0.0, 1.3]},
}

# The outcome of every case that does not end ok: case id -> (outcome, why). "refused:TEXT" = a
# clear ParameterError containing TEXT before anything runs.
def _expect(outcome: str, why: str, *ids: str) -> dict:
    return {i: (outcome, why) for i in ids}


HOVER = "refused:hover needs rotor thrusts"
EXPECTED: dict[str, tuple[str, str]] = (
    _expect("refused:pcc with a controller", "the controller's model is the soft vehicle's", "arm_model=rigid@closed")
    | _expect("refused:stiffest bending mode", "the PCC arms' explicit springs need omega h <= 1.5",
              "plant.time_step_s=hi@closed")
    | _expect("refused:inside the ground", "z = -1000 m", "initial.hub_position_m=lo@closed",
              "initial.hub_position_m=lo@passive", "reference.position_m=lo@closed")
    | _expect("refused:without a controller", "nothing holds a trim", "initial.start_at_hover_trim=True@passive")
    | _expect("refused:without a controller", "nothing has a reference to start on",
              "initial.start_at_reference=True@passive")
    | _expect("refused:the ball is released in the air", "ball radius >= release height",
              "reference.release_height_m=lo@jump", "reference.ball_radius_m=hi@jump")
    | _expect("refused:a ball stiff enough", "the reference would take the hub into the ground",
              "reference.ball_radius_m=lo@jump", "reference.contact_frequency_radps=lo@jump")
    | _expect("refused:no hover trim with the soft-arm tips", "the default arms cannot reach +-0.3 m",
              "reference.arm_tip_depth_m=lo@jump", "reference.arm_tip_depth_m=hi@jump",
              "reference.arm_tip_depth_m=lo@closed", "reference.arm_tip_depth_m=hi@closed",
              "vehicle.soft_arm.segment1.rest_curvature_rad=lo@closed")
    | _expect(HOVER, "the default rotors cannot hold the vehicle (the step's 20 deg roll included) within "
                     "0.3..9 N", "plant.gravity_mps2=hi@closed", "vehicle.hub.mass_kg=hi@closed",
              "vehicle.rotor.mass_kg=hi@closed", "vehicle.soft_arm.segment1.mass_kg=hi@closed",
              "vehicle.soft_arm.segment2.mass_kg=hi@closed", "vehicle.soft_arm.tip_mass_kg=hi@closed",
              "vehicle.rotor.tilt_rad=lo@closed", "vehicle.rotor.tilt_rad=hi@closed",
              "vehicle.rotor.rigid_arm_length_m=hi@closed", "vehicle.rotor.thrust_min_N=hi@closed",
              "vehicle.rotor.thrust_max_N=lo@closed", "vehicle.soft_arm.root_offset_m=hi@closed",
              "vehicle.soft_arm.segment1.length_m=hi@closed", "vehicle.soft_arm.segment1.rest_curvature_rad=hi@closed")
    | _expect("refused:the propeller discs must not overlap", "the 0.114 m propellers on a smaller vehicle",
              "vehicle.rotor.rigid_arm_length_m=lo@closed", "vehicle.rotor.rigid_arm_length_m=lo@passive",
              "vehicle.soft_arm.segment1.length_m=lo@closed", "vehicle.soft_arm.segment1.length_m=lo@passive",
              "vehicle.rotor.propeller_radius_m=hi@closed", "vehicle.rotor.propeller_radius_m=hi@passive")
    | _expect("refused:needs tendon torques", "0.01 N m cannot hold the arms",
              "vehicle.soft_arm.tendon_torque_max_Nm=lo@closed")
    | _expect("refused:an object (sphere)", "the pick and place needs its object", "object.shape=none@grasp")
    | _expect("refused:a radius the closed arms cage", "a 10 mm ball falls through the closed tips, a 1 m one does "
              "not fit", "object.radius_m=lo@grasp", "object.radius_m=hi@grasp",
              "reference.close_tendon_Nm=lo@grasp")
    | _expect("refused:the heaviest ball", "50 kg is beyond the grasp vehicle's thrust", "object.mass_kg=hi@grasp")
    | _expect("refused:<= the tendon limit", "100 N m is beyond the 6 N m winch", "reference.close_tendon_Nm=hi@grasp")
    | _expect("lost_tracking", "50 m/s leaves the 1 m limit within 20 ms", "initial.hub_velocity_mps=lo@closed",
              "initial.hub_velocity_mps=hi@closed")
    | _expect("lost_tracking", "100 rad/s turns the hub beyond 45 deg within 5 ms",
              "initial.hub_angular_velocity_radps=lo@closed", "initial.hub_angular_velocity_radps=hi@closed")
    | _expect("lost_tracking", "the limit is below the step itself or the gait's own error",
              "limits.max_position_error_m=lo@closed", "limits.max_position_error_m=lo@jump",
              "limits.max_attitude_error_deg=lo@closed", "limits.max_attitude_error_deg=lo@jump")
    | _expect("lost_tracking", "1e4 1/s^2 asks far beyond the thrust limits on the 0.5 m / 20 deg step: saturated, "
                               "the attitude passes 45 deg", "controller.gains.k_p=hi@closed",
              "controller.gains.k_R=hi@closed")
    | _expect("lost_tracking", "mu = 2 at 2.5 m/s: the legs stick at landing and the vehicle trips",
              "vehicle.contact.dynamic_friction=hi@jump")
    | _expect("ground_strike", "a tip law that inverts a pinned tip chatters between the tendon limits in contact "
                               "(control/gains.py)", "controller.gains.arm_control=pfl@jump")
    | _expect("ground_strike", "the passive drop lands with 21 mm rotor clearance: a heavier, softer, more slippery "
                               "or more curled vehicle, or a harder fall, sags or tips onto a rotor disc",
              "plant.gravity_mps2=hi@passive", "initial.hub_velocity_mps=lo@passive",
              "initial.hub_angular_velocity_radps=lo@passive", "initial.hub_angular_velocity_radps=hi@passive",
              "vehicle.hub.mass_kg=hi@passive", "vehicle.hub.height_m=hi@passive", "vehicle.rotor.tilt_rad=hi@passive",
              "vehicle.rotor.mass_kg=hi@passive", "vehicle.rotor.disc_thickness_m=hi@passive",
              "vehicle.soft_arm.segment1.mass_kg=hi@passive",
              "vehicle.soft_arm.segment1.bending_stiffness_Nm_per_rad=lo@passive",
              "vehicle.soft_arm.segment1.rest_curvature_rad=lo@passive",
              "vehicle.soft_arm.segment1.rest_curvature_rad=hi@passive",
              "vehicle.soft_arm.segment2.length_m=lo@passive",
              "vehicle.soft_arm.segment2.mass_kg=hi@passive", "vehicle.soft_arm.segment2.rest_curvature_rad=lo@passive",
              "vehicle.soft_arm.tip_radius_m=lo@passive", "vehicle.contact.tip_hydroelastic_modulus_Pa=lo@passive",
              "vehicle.contact.tip_hydroelastic_modulus_Pa=lo@jump", "vehicle.contact.static_friction=lo@passive",
              "vehicle.contact.dynamic_friction=lo@passive")
)


@dataclasses.dataclass
class Case:
    key: str
    end: object  # "lo", "hi", a choice, a bool, "empty"
    base: str
    overrides: dict  # key -> value (scenario keys; vehicle keys start with "vehicle.")
    duration_s: float

    @property
    def id(self) -> str:
        return f"{self.key}={self.end}@{self.base}"


def _yaml(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, list):
        return "[" + ", ".join(_yaml(v) for v in value) + "]"
    if isinstance(value, float):
        return repr(value)
    return str(value)


def _places(key: str) -> tuple[str, ...]:
    return next(bases for prefix, bases in PLACES if key.startswith(prefix))


def _builtin(classes) -> list[type]:
    return [c for c in classes if c.__module__.startswith("smors_drake.")]


def _leaves():
    """(key, type, spec, owner) of every option: the scenario's, the built-in variants' and the vehicle's."""
    from smors_drake.params import VehicleParams
    from smors_drake.scenario import CONTROLLERS, PLANTS, REFERENCES, Scenario
    from smors_drake.yaml_io import schema_leaves

    for key, typ, spec in schema_leaves(Scenario):
        if key not in SWAPPABLE:  # the kind itself: cases() swaps in every other kind
            yield key, typ, spec, None
    for part, classes in (("plant.kind", PLANTS), ("controller", CONTROLLERS), ("reference", REFERENCES)):
        for cls in _builtin(classes):
            for key, typ, spec in schema_leaves(cls, part + "."):
                yield key, typ, spec, cls
    for key, typ, spec in schema_leaves(VehicleParams, "vehicle."):
        yield key, typ, spec, None


def _values(typ, spec, default):
    """(end, value) pairs of one option, the default's own value left out."""
    if typ is bool:
        return [(not default, not default)]
    if spec is None:
        return []
    if spec["choices"] is not None:
        return [(c, c) for c in spec["choices"] if c != default]
    out = []
    for end, bound, is_open, sign in (("lo", spec["lo"], spec["lo_open"], 1), ("hi", spec["hi"], spec["hi_open"], -1)):
        if bound is None:
            continue
        value = bound + sign * 1e-6 * max(1.0, abs(bound)) if is_open else bound
        if typ is int:
            value = int(math.ceil(value) if sign > 0 else math.floor(value))
        elif not isinstance(value, float):
            value = float(value)
        if typing_is_list(typ):
            n = spec["length"] or 1
            value = [value] * n
        if value != default:
            out.append((end, value))
    if spec["allow_empty"] and default != []:
        out.append(("empty", []))
    return out


def typing_is_list(typ) -> bool:
    import typing

    return typing.get_origin(typ) is list


def _base_value(loaded, key: str):
    obj = loaded.params if key.startswith("vehicle.") else loaded.scenario
    for name in key.removeprefix("vehicle.").split("."):
        obj = getattr(obj, name)
    return obj


def _part_of(key: str) -> str:
    """The variant part a key of a variant's field sits in ('plant.kind', 'controller', 'reference')."""
    return next((p for p in SWAPPABLE if key.startswith(p + ".")), key.split(".", 1)[0])


def _kind_swaps(loaded, part: str) -> list[tuple[str, str]]:
    """(end, value) of every other built-in kind of a swappable part: the kind itself as an option."""
    from smors_drake.scenario import PLANTS

    used = type(_base_value(loaded, part))
    return [(f"!{cls.__name__}", f"!{cls.__name__} {{}}") for cls in _builtin(PLANTS) if cls is not used]


def cases(only: str = "") -> list[Case]:
    """Every case of the matrix (those of keys starting with ``only``), the bases' own runs first."""
    from smors_drake.scenario import load_scenario

    bases = {name: load_scenario(DIAGRAMS / path, duration_s=T) for name, (path, T) in BASES.items()}
    out = [Case("base", name, name, {}, T) for name, (_, T) in BASES.items()] if not only else []
    leaves = [(part, None, None, None) for part in SWAPPABLE] + list(_leaves())
    for key, typ, spec, owner in leaves:
        if key in NOT_IN_MATRIX or not key.startswith(only):
            continue
        for base in _places(key):
            loaded = bases[base]
            swap = {}
            part = _part_of(key)
            if owner is not None and type(_base_value(loaded, part)) is not owner:
                if part not in SWAPPABLE:
                    continue  # a controller's or reference's fields run where the base uses the variant
                swap = {part: f"!{owner.__name__} {{}}"}  # a plant kind's fields: on that kind
            ends = _kind_swaps(loaded, key) if key in SWAPPABLE else _values(
                typ, spec, getattr(owner(), key.removeprefix(part + ".")) if swap else _base_value(loaded, key))
            for end, value in ends:
                if (key, end) in SKIPPED_ENDS:
                    continue
                extra = CONTEXT.get((key, end), {}) | CONTEXT.get((key, end, base), {})
                duration = extra.pop("duration_s", BASES[base][1])
                if loaded.scenario.controller.needs_reference is False:
                    extra = {k: v for k, v in extra.items() if not k.startswith("controller.")}
                out.append(Case(key, end, base, swap | {key: value} | extra, duration))
    return out


def covered_variants() -> set[type]:
    """The variant classes some base uses."""
    from smors_drake.scenario import load_scenario

    used = set()
    for path, T in BASES.values():
        s = load_scenario(DIAGRAMS / path, duration_s=T).scenario
        used |= {type(s.controller), type(s.reference)}
    return used


def consistency(metrics: dict, limits) -> list[str]:
    """What in ``metrics`` contradicts its status or is not finite."""
    problems = [f"{k} = {v!r} is not finite" for k, v in metrics.items()
                if isinstance(v, float) and not math.isfinite(v)]
    status = metrics["status"]
    pos, att = metrics.get("peak_position_error_m"), metrics.get("peak_attitude_error_deg")
    lost = pos is not None and (pos > limits.max_position_error_m or att > limits.max_attitude_error_deg)
    strike = limits.ground_strike and (metrics["hub_clearance_min_m"] < 0 or metrics["rotor_clearance_min_m"] < 0)
    if status == "ok" and (lost or strike):
        problems.append(f"status ok with peak errors {pos} m / {att} deg, clearances "
                        f"{metrics['hub_clearance_min_m']:.4f} / {metrics['rotor_clearance_min_m']:.4f} m")
    if status == "lost_tracking" and not lost:
        problems.append(f"status lost_tracking with peak errors {pos} m, {att} deg within the limits")
    if status == "ground_strike" and not strike:
        problems.append("status ground_strike with both clearances >= 0")
    if status == "ok" and metrics["sim_time_s"] < metrics.get("duration_s", metrics["sim_time_s"]):
        problems.append("status ok but the run ended early")
    return problems


def run_case(case: Case) -> dict:
    """Load, build, run and judge one case (in this process); returns its outcome."""
    from smors_drake.diagram import build_diagram
    from smors_drake.evaluation.metrics import run_metrics
    from smors_drake.scenario import load_scenario
    from smors_drake.simulate import run
    from smors_drake.yaml_io import ParameterError

    t0 = time.perf_counter()
    path = DIAGRAMS / BASES[case.base][0]
    overrides = [f"{k}={_yaml(v)}" for k, v in case.overrides.items()]
    try:
        loaded = load_scenario(path, duration_s=case.duration_s, overrides=overrides)
        built = build_diagram(loaded)
    except ParameterError as e:
        return {"id": case.id, "outcome": "refused", "message": str(e), "wall_s": time.perf_counter() - t0}
    except Exception:  # noqa: BLE001 -- a traceback is what the matrix looks for
        return {"id": case.id, "outcome": "traceback", "message": traceback.format_exc(),
                "wall_s": time.perf_counter() - t0}
    try:
        result = run(loaded, built)
        metrics = run_metrics(result)
    except Exception:  # noqa: BLE001
        return {"id": case.id, "outcome": "traceback", "message": traceback.format_exc(),
                "wall_s": time.perf_counter() - t0}
    scalars = {k: v for k, v in metrics.items() if isinstance(v, int | float | str | type(None))}
    return {"id": case.id, "outcome": metrics["status"], "message": metrics.get("error", ""),
            "problems": consistency(metrics | {"duration_s": loaded.scenario.duration_s}, loaded.scenario.limits),
            "metrics": scalars, "wall_s": time.perf_counter() - t0}


# The linearisation matrix: every vehicle option and controller gain at the ends of its range, at the
# hover of diagrams/hover.yaml; each case is refused (one line), or its linearised closed loop is stable
# (continuous and sampled at the controller period) unless LINEAR_EXPECTED says otherwise.
LINEAR_BASE = "hover.yaml"
LINEAR_CONTEXT = {"controller.period_s=lo": {"plant.time_step_s": 1e-5},  # (the scenario's step rule)
                  "vehicle.soft_arm.segment2.length_m=lo": {"plant.time_step_s": 0.00025},
                  "vehicle.soft_arm.segment1.bending_stiffness_Nm_per_rad=hi": {"plant.time_step_s": 0.00025},
                  "vehicle.soft_arm.segment2.bending_stiffness_Nm_per_rad=hi": {"plant.time_step_s": 0.00025},
                  "vehicle.rotor.thrust_min_N=hi": {"vehicle.rotor.thrust_max_N": 200.0},
                  "vehicle.rotor.thrust_max_N=lo": {"vehicle.rotor.thrust_min_N": 0.0},
                  "vehicle.contact.static_friction=lo": {"vehicle.contact.dynamic_friction": 0.0},
                  "vehicle.contact.dynamic_friction=hi": {"vehicle.contact.static_friction": 2.0}}
ZERO_DYNAMICS = ("the PFL tip-depth tasks leave one bending mode per arm to its internal (zero) dynamics, "
                 "which this vehicle makes unstable: a real limit of the paper's arm law (arm_control: impedance "
                 "avoids it)")
LINEAR_EXPECTED: dict[str, tuple[str, str]] = (
    _expect("refused:pfl for linearisation", "the linear model is the PFL law's",
            "controller.gains.arm_control=impedance@linearize")
    | _expect(HOVER, "the default rotors cannot hold this vehicle within 0.3..9 N", "vehicle.hub.mass_kg=hi@linearize",
              "vehicle.rotor.tilt_rad=hi@linearize", "vehicle.rotor.thrust_min_N=hi@linearize",
              "vehicle.rotor.thrust_max_N=lo@linearize", "vehicle.rotor.mass_kg=hi@linearize",
              "vehicle.soft_arm.segment1.mass_kg=hi@linearize", "vehicle.soft_arm.segment2.mass_kg=hi@linearize",
              "vehicle.soft_arm.tip_mass_kg=hi@linearize")
    | _expect("refused:the propeller discs must not overlap", "the 0.114 m propellers on a smaller vehicle",
              "vehicle.rotor.rigid_arm_length_m=lo@linearize", "vehicle.soft_arm.segment1.length_m=lo@linearize",
              "vehicle.rotor.propeller_radius_m=hi@linearize")
    | _expect("refused:no hover trim with the soft-arm tips", "the arms curled up by 2 rad cannot hold their shape",
              "vehicle.soft_arm.segment1.rest_curvature_rad=lo@linearize")
    | _expect("refused:needs tendon torques", "beyond the tendon limit",
              "vehicle.soft_arm.segment1.rest_curvature_rad=hi@linearize",
              "vehicle.soft_arm.tendon_torque_max_Nm=lo@linearize")
    | _expect("unstable", "a 0.1 s period samples the 6 rad/s attitude loop far too slowly",
              "controller.period_s=hi@linearize")
    | _expect("unstable", "heavy damping of a light segment: a fast real mode that the 2 ms sampled PFL cancels "
                          "late", "vehicle.soft_arm.segment1.bending_damping_Nms_per_rad=hi@linearize")
    | _expect("unstable", ZERO_DYNAMICS, "vehicle.rotor.rigid_arm_length_m=hi@linearize",
              "vehicle.rotor.mass_kg=lo@linearize", "vehicle.soft_arm.root_offset_m=hi@linearize",
              "vehicle.soft_arm.segment1.bending_damping_Nms_per_rad=lo@linearize",
              "vehicle.soft_arm.segment2.length_m=hi@linearize",
              "vehicle.soft_arm.segment2.bending_damping_Nms_per_rad=lo@linearize",
              "vehicle.soft_arm.segment2.rest_curvature_rad=lo@linearize",
              "vehicle.soft_arm.segment2.rest_curvature_rad=hi@linearize",
              "vehicle.soft_arm.segment1.bending_stiffness_Nm_per_rad=hi@linearize",
              "vehicle.soft_arm.segment2.bending_stiffness_Nm_per_rad=hi@linearize")
)


def linearization_cases(only: str = "") -> list[Case]:
    from smors_drake.scenario import load_scenario

    loaded = load_scenario(DIAGRAMS / LINEAR_BASE)
    out = [Case("base", "hover", "linearize", {}, 0.0)] if not only else []
    for key, typ, spec, owner in _leaves():
        if not key.startswith(("vehicle.", "controller.gains.", "controller.period_s")) or not key.startswith(only):
            continue
        if owner is not None and type(loaded.scenario.controller) is not owner:
            continue
        for end, value in _values(typ, spec, _base_value(loaded, key)):
            out.append(Case(key, end, "linearize", {key: value} | LINEAR_CONTEXT.get(f"{key}={end}", {}), 0.0))
    return out


def run_linearization_case(case: Case) -> dict:
    """check_linearization, then the hover linearisation; outcome refused, stable or unstable."""
    import numpy as np

    from smors_drake.evaluation.linearization import linearize_hover, sampled_closed_loop_eigenvalues
    from smors_drake.jobs.linearize import check_linearization
    from smors_drake.scenario import load_scenario
    from smors_drake.yaml_io import ParameterError

    t0 = time.perf_counter()
    overrides = [f"{k}={_yaml(v)}" for k, v in case.overrides.items()]
    try:
        loaded = load_scenario(DIAGRAMS / LINEAR_BASE, overrides=overrides)
        check_linearization(loaded)
        c, ref = loaded.scenario.controller, loaded.scenario.reference
        lin = linearize_hover(loaded.params, c.gains, ref.position_m, ref.arm_tip_depth_m or None,
                              gravity_mps2=loaded.scenario.plant.gravity_mps2)
    except ParameterError as e:
        return {"id": case.id, "outcome": "refused", "message": str(e), "wall_s": time.perf_counter() - t0}
    except Exception:  # noqa: BLE001
        return {"id": case.id, "outcome": "traceback", "message": traceback.format_exc(),
                "wall_s": time.perf_counter() - t0}
    re = float(lin.eig_closed_loop.real.max())
    mag = float(np.abs(sampled_closed_loop_eigenvalues(lin, c.period_s)).max())
    problems = [] if np.all(np.isfinite(lin.A_closed_loop)) else ["non-finite closed-loop matrix"]
    stable = re < 0.0 and mag < 1.0
    return {"id": case.id, "outcome": "stable" if stable else "unstable", "problems": problems,
            "message": f"max Re = {re:.4g} 1/s, sampled max |z| = {mag:.6f}",
            "metrics": {"max_real_1ps": re, "sampled_max_abs": mag}, "wall_s": time.perf_counter() - t0}


def judge_linearization(case: Case, outcome: dict) -> str:
    expected, _ = LINEAR_EXPECTED.get(case.id, ("stable", ""))
    if outcome.get("problems"):
        return "; ".join(outcome["problems"])
    got = outcome["outcome"]
    if expected.startswith("refused:"):
        text = expected.removeprefix("refused:")
        ok = got == "refused" and text in outcome["message"]
        return "" if ok else f"expected a refusal containing {text!r}, got {got}: {outcome['message'][:300]}"
    return "" if got == expected else f"expected {expected}, got {got}: {outcome['message'][:400]}"


def _init_worker():
    import matplotlib

    matplotlib.use("Agg")


def run_cases(todo: list[Case], workers: int = 2, runner=None) -> list[dict]:
    """Run ``todo`` on ``workers`` forked processes (results in the order of ``todo``)."""
    runner = runner or run_case
    if workers <= 1:
        return [runner(c) for c in todo]
    with multiprocessing.get_context("fork").Pool(workers, initializer=_init_worker, maxtasksperchild=40) as pool:
        return pool.map(runner, todo, chunksize=1)


def judge(case: Case, outcome: dict) -> str:
    """'' when ``outcome`` is what ``EXPECTED`` says for ``case``, else why not."""
    expected, _ = EXPECTED.get(case.id, ("ok", ""))
    got = outcome["outcome"]
    if outcome.get("problems"):
        return "; ".join(outcome["problems"])
    if expected.startswith("refused:"):
        text = expected.removeprefix("refused:")
        if got != "refused" or text not in outcome["message"]:
            return f"expected a refusal containing {text!r}, got {got}: {outcome['message'][:300]}"
        return ""
    if got == "refused" and "\n" in outcome["message"].strip() and expected != "refused":
        return f"refused with several lines: {outcome['message'][:300]}"
    if got != expected:
        return f"expected {expected}, got {got}: {outcome['message'][:400]}"
    return ""


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--only", default="", help="run the cases of keys starting with this")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--linearize", action="store_true", help="the linearisation matrix instead")
    args = parser.parse_args(argv)
    _init_worker()
    todo = linearization_cases(args.only) if args.linearize else cases(args.only)
    t0 = time.perf_counter()
    results = run_cases(todo, args.workers, run_linearization_case if args.linearize else run_case)
    bad = 0
    for case, r in zip(todo, results, strict=True):
        verdict = (judge_linearization if args.linearize else judge)(case, r)
        bad += bool(verdict)
        m = r.get("metrics", {})
        print(f"{'FAIL' if verdict else 'ok  '} {case.id:70s} {r['outcome']:14s} {r['wall_s']:5.1f}s "
              f"pos {m.get('peak_position_error_m', float('nan')):.3g} att {m.get('peak_attitude_error_deg', 0):.3g} "
              f"| {verdict or r['message'].splitlines()[-1][:150] if (verdict or r['message']) else ''}")
    counts = {}
    for r in results:
        counts[r["outcome"]] = counts.get(r["outcome"], 0) + 1
    print(f"{len(todo)} cases in {time.perf_counter() - t0:.0f} s: {counts}; {bad} not as expected")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
