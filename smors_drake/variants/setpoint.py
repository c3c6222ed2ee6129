"""``reference: !Setpoint {...}``: a constant hub pose and constant soft-arm tip depths."""

import dataclasses

import numpy as np

from smors_drake.variants.base import ReferenceVariant, register_reference
from smors_drake.yaml_io import spec


@register_reference
@dataclasses.dataclass
class Setpoint(ReferenceVariant):
    """A constant reference: hub pose and soft-arm tip depths."""

    position_m: list[float] = spec(factory=lambda: [0.0, 0.0, 1.0], length=3, lo=-1000.0, hi=1000.0)  # p_d in W
    # R_d as roll, pitch, yaw
    rpy_deg: list[float] = spec(factory=lambda: [0.0, 0.0, 0.0], length=3, lo=-180.0, hi=180.0)
    # Tip depth of each soft arm below its root [m]; empty = that of the rest shape.
    arm_tip_depth_m: list[float] = spec(factory=list, length=3, lo=-0.3, hi=0.3, allow_empty=True)

    def validate(self, check, key, loaded):
        if check.errors:
            return
        from smors_drake.so3 import rotation_angle_deg, rotation_from_rpy_deg

        start = loaded.scenario.initial.hub_rpy_deg
        angle = float(rotation_angle_deg(rotation_from_rpy_deg(start), rotation_from_rpy_deg(self.rpy_deg)))
        check.require(angle < 90.0, f"{key}.rpy_deg", self.rpy_deg,
                      f"within 90 deg of the initial attitude {start} (it is {angle:.0f} deg away): the paper's "
                      "attitude error 1/2 vee(R^T R_d - R_d^T R) weakens beyond 90 deg and vanishes at 180 deg")

    def initial_reference(self, ctx):
        from smors_drake.control.references import setpoint
        from smors_drake.model.trim import rest_tip_depths
        from smors_drake.so3 import rotation_from_rpy_deg

        depth = np.asarray(self.arm_tip_depth_m, float) if self.arm_tip_depth_m else rest_tip_depths(ctx.params)
        return setpoint(self.position_m, rotation_from_rpy_deg(self.rpy_deg), depth)

    def add_to_builder(self, builder, ctx):
        from smors_drake.control.references import add_setpoint_source
        from smors_drake.model.kinematics import initial_clearance
        from smors_drake.model.trim import TrimInfeasible
        from smors_drake.yaml_io import ParameterError

        ref = ctx.initial_reference
        try:
            trim = ctx.trim_at(ref.p_d, ref.R_d, ref.w_end_d)  # the hover the vehicle is asked to hold
        except TrimInfeasible as e:
            raise TrimInfeasible(f"{e}; at the setpoint reference.position_m = {self.position_m}, rpy_deg = "
                                 f"{self.rpy_deg}") from None
        lowest = initial_clearance(ctx.params, trim.state.p_WB, ref.R_d, trim.state.q_arms)
        if lowest < 0.0:
            raise ParameterError(f"{ctx.loaded.path}: key 'reference.position_m' = {self.position_m} (with rpy_deg "
                                 f"{self.rpy_deg}): hovering there puts the vehicle {-1000 * lowest:.1f} mm inside "
                                 "the ground; allowed: a setpoint with every part of the hovering vehicle above z = 0")
        return add_setpoint_source(builder, ref).get_output_port()

    def figures(self, result, metrics, out):
        from smors_drake.plots.run import closed_loop_figure, passive_run_figure

        response, arms = out / "response.png", out / "arms.png"
        closed_loop_figure(result, response)
        passive_run_figure(result, arms)
        return [(response, "Tracking (hub position and attitude against the setpoint, errors) and actuation "
                           "(applied thrusts with their limits, tendon torques)."),
                (arms, "Hub height, segment curvatures and the residuals of the PCC constraints over time.")]
