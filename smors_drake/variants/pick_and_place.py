"""``reference: !PickAndPlace {...}``: grasp the scenario's object, lift it, carry it and put it down (issue #24).

The phases are ``control.pick_and_place.PHASES``, switched by time. The controller must fly impedance arms
(``controller.gains.arm_control: impedance``): the closing is a tendon torque the reference adds to the
arms' hover torque (``tendon_ff``), with the tip-depth target at the closed arms' depth. The targets come
from the vehicle's model alone; the object is a disturbance to the controller.

The closing torque and the object's held depth are designed from the vehicle and the object's size and
weight (``evaluation.grasp_design``: the middle of the tendon torques whose loaded hover holds it), unless
given. Before the run the reference refuses an object no torque holds: one the closed arms never cage (its
radius against the caged band), one too heavy to hover with (its mass against the heaviest held). A run
whose object is not held through the carry ends "dropped" (``evaluation.grasp``).
"""

import dataclasses

import numpy as np

from smors_drake.variants.base import ReferenceVariant, register_reference
from smors_drake.yaml_io import spec


@register_reference
@dataclasses.dataclass
class PickAndPlace(ReferenceVariant):
    """Approach, descend, close, settle, lift, hold, carry, lower, release, retreat (module docstring)."""

    # m, the hub's start (and approach) this far above its height at the grasp
    approach_rise_m: float = spec(0.5, lo=0.0, hi=100.0)
    # N m, the tendon torque of the closed arms (their hover torque + the reference's feedforward); empty: the
    # middle of the torques that hold the object in hover (``evaluation.grasp_design``)
    close_tendon_Nm: list[float] = spec(factory=list, length=1, lo=0.0, hi=100.0, allow_empty=True)
    # m, the object's centre below O_B when held; empty: where it rests on the closed arms in that hover
    object_depth_m: list[float] = spec(factory=list, length=1, lo=0.0, hi=2.0, allow_empty=True)
    # m, the tip pads' clearance over the ground at their deepest while the arms close (the hub's grasp height
    # is the higher of this and the object's held height): the tip depth folds, so on their way in the pads
    # pass below where they end (on the grasp vehicle 34 mm below, at 3.05 N m); pressed into the ground, the
    # closing arms threw the vehicle (measured: a rotor disc struck the ground at 6.6 s)
    closing_clearance_m: float = spec(0.01, lo=0.0, hi=0.5)
    # m, where the plan believes the object lies (x, y in W); empty: where it is (object.position_m). A study
    # of placement errors moves the object and keeps this
    object_xy_m: list[float] = spec(factory=list, length=2, lo=-1000.0, hi=1000.0, allow_empty=True)
    lift_m: float = spec(0.7, lo=0.0, hi=100.0)  # m, hub lift above the grasp height (the object >= 0.5 m)
    target_xy_m: list[float] = spec(factory=lambda: [1.2, 0.0], length=2, lo=-1000.0, hi=1000.0)  # m, W
    retreat_m: float = spec(0.3, lo=0.0, hi=100.0)  # m, the hub's rise after the release
    # s, each phase's duration: approach, descend, close, settle, lift, hold, carry, lower, release, retreat
    phase_durations_s: list[float] = spec(factory=lambda: [0.5, 2.5, 2.0, 1.0, 2.5, 1.0, 3.5, 2.5, 1.5, 1.5],
                                          length=10, lo=0.05, hi=600.0)
    # m, the object is held when it is this far above the ground and touches only the vehicle
    held_height_m: float = spec(0.02, lo=0.0, hi=1.0)

    # ------------------------------------------------------------------ the plan
    def design(self, loaded):
        """The grasp's closing torque and the object's depth (``evaluation.grasp_design``; keys given win)."""
        from smors_drake.evaluation.grasp_design import design_grasp

        obj = loaded.scenario.object
        design = design_grasp(loaded.params, obj.radius_m, obj.mass_kg, loaded.scenario.plant.gravity_mps2,
                              self.close_tendon_Nm[0] if self.close_tendon_Nm else None)
        if self.object_depth_m:
            design.object_depth_m = float(self.object_depth_m[0])
        return design

    def grasp_height_m(self, loaded, design) -> float:
        """The hub's height at the grasp: the object's held height (its rest centre + its held depth), or, if
        higher, where the tip pads clear the ground by ``closing_clearance_m`` all the way while the arms close."""
        params = loaded.params
        held = loaded.scenario.object.radius_m + design.object_depth_m
        pads = deepest_closing_pad_m(params, loaded.scenario.plant.gravity_mps2, design.close_tendon_Nm)
        return max(held, pads + self.closing_clearance_m)

    def planned_object_xy(self, loaded) -> list[float]:
        """Where the plan believes the object lies (``object_xy_m``, or the object's own position)."""
        return list(self.object_xy_m) if self.object_xy_m else list(loaded.scenario.object.position_m)

    def open_depth_m(self, params) -> float:
        from smors_drake.model.trim import rest_tip_depths

        return float(rest_tip_depths(params)[0])

    def closed_trim(self, params, gravity_mps2, tau_Nm):
        """The closed arms' hover (no object): the tip depth the impedance arms hold when closed."""
        from smors_drake.evaluation.loaded_caging import hover_equilibrium
        from smors_drake.model.reduced import ReducedPccModel

        return hover_equilibrium(ReducedPccModel(params, gravity_mps2=gravity_mps2), tau_Nm)

    def plan(self, ctx):
        from smors_drake.control.pick_and_place import make_plan

        if "pick_and_place_plan" in ctx.systems:
            return ctx.systems["pick_and_place_plan"]
        loaded = ctx.loaded
        design = self.design(loaded)
        ref0 = ctx.initial_reference
        tendon_hover = ctx.trim_at(ref0.p_d, ref0.R_d, ref0.w_end_d).u[6:]  # the controller's feedforward
        closed = self.closed_trim(ctx.params, ctx.gravity_mps2, design.close_tendon_Nm)
        grasp = self.grasp_height_m(loaded, design)
        plan = make_plan(self.planned_object_xy(loaded), self.target_xy_m, grasp, grasp + self.approach_rise_m,
                         self.lift_m, self.retreat_m, self.open_depth_m(ctx.params), float(closed.tip_depth_m[0]),
                         design.close_tendon_Nm - float(tendon_hover[0]), self.phase_durations_s)
        plan.design = design
        ctx.systems["pick_and_place_plan"] = plan
        return plan

    # ------------------------------------------------------------------ variant
    def validate(self, check, key, loaded):
        s = loaded.scenario
        obj = s.object
        check.require(obj.present, "object.shape", obj.shape, f"an object (sphere) with {key}: !PickAndPlace")
        arm = getattr(getattr(s.controller, "gains", None), "arm_control", None)
        check.require(arm == "impedance", "controller.gains.arm_control", arm,
                      f"impedance with {key}: !PickAndPlace (the arms close by a tendon torque)")
        limit = loaded.params.soft_arm.tendon_torque_max_Nm
        if self.close_tendon_Nm:
            check.require(self.close_tendon_Nm[0] <= limit, f"{key}.close_tendon_Nm", self.close_tendon_Nm,
                          f"<= the tendon limit soft_arm.tendon_torque_max_Nm = {limit:g} N m")
        if check.errors or not obj.present:
            return
        design = self.design(loaded)
        if not design.held:  # refused before the run, with the number that rules it out
            check.require(False, *design.refusal)

    def initial_reference(self, ctx):
        from smors_drake.control.references import setpoint

        x, y = self.planned_object_xy(ctx.loaded)
        z = self.grasp_height_m(ctx.loaded, self.design(ctx.loaded)) + self.approach_rise_m
        return setpoint([x, y, z], np.eye(3), np.full(3, self.open_depth_m(ctx.params)))

    def add_to_builder(self, builder, ctx):
        from pydrake.systems.primitives import TrajectorySource

        from smors_drake.control.pick_and_place import pick_and_place_reference

        trajectory = pick_and_place_reference(self.plan(ctx), ctx.duration_s + 0.01)
        return builder.AddNamedSystem("pick_and_place_reference", TrajectorySource(trajectory)).get_output_port()

    def metrics(self, result) -> dict:
        from smors_drake.evaluation.grasp import grasp_metrics

        plan = result.built.systems["pick_and_place_plan"]
        return {**grasp_metrics(result, plan, self), "grasp_design": plan.design.summary()}

    def figures(self, result, metrics, out):
        from smors_drake.plots.grasp import grasp_figure
        from smors_drake.plots.run import closed_loop_figure

        grasp, response = out / "grasp.png", out / "response.png"
        grasp_figure(result, result.built.systems["pick_and_place_plan"], metrics, grasp)
        closed_loop_figure(result, response)
        return [(grasp, "The grasp: the object's and the hub's heights and horizontal paths against the plan's "
                        "phases, the contact forces on the object against its weight, the object's slip "
                        "relative to the hub, and the tendon torques against their limit."),
                (response, "Tracking (hub position and attitude against the reference, errors) and actuation "
                           "(applied thrusts with their limits, tendon torques).")]

    @classmethod
    def report_section(cls, metrics, run_dir):
        from smors_drake.evaluation.grasp import grasp_report_section

        return grasp_report_section(metrics)


def deepest_closing_pad_m(params, gravity_mps2: float, close_tendon_Nm: float, step_Nm: float = 0.1) -> float:
    """The lowest point of the tip pads below O_B [m] while the unloaded arms close quasi-statically in hover,
    from no tendon torque to ``close_tendon_Nm`` (level hub; ``loaded_caging.hover_curve`` every ``step_Nm``).
    Computed once per arguments (~2 s: a scenario's check and its plan, and a study's points, ask the same)."""
    key = (repr(params), float(gravity_mps2), float(close_tendon_Nm), float(step_Nm))
    if key not in _DEEPEST:
        from smors_drake.evaluation.loaded_caging import hover_curve
        from smors_drake.model.reduced import ReducedPccModel

        model = ReducedPccModel(params, gravity_mps2=gravity_mps2)
        taus = np.append(np.arange(0.0, close_tendon_Nm, step_Nm), close_tendon_Nm)
        curve = hover_curve(model, taus)
        _DEEPEST[key] = float(curve["tip_depth_m"].max()) + params.soft_arm.tip_radius_m
    return _DEEPEST[key]


_DEEPEST: dict = {}
