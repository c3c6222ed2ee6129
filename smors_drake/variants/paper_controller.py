"""``controller: !PaperController {...}``: the paper's controller (partial feedback linearisation).

Connects ``control.controller.SmorsController`` to the plant state and the reference, and
holds its command over its period (a ZeroOrderHold where the period is longer than the
plant step; the discrete plant holds its inputs over a step already).
"""

import dataclasses

from smors_drake.control.gains import ALLOCATIONS, ARM_CONTROLS, ControllerGains
from smors_drake.scenario import ControllerVariant, register_controller


@register_controller
@dataclasses.dataclass
class PaperController(ControllerVariant):
    """The paper's closed-loop controller (section Control), made well posed."""

    allocation: str = "pseudoinverse"  # or "bounded" (QP within thrust and tendon limits)
    period_s: float = 0.002  # sampling period [s], a whole multiple of the plant step
    gains: ControllerGains = dataclasses.field(default_factory=ControllerGains)

    def validate(self, check, key, loaded):
        check.choice(f"{key}.allocation", self.allocation, ALLOCATIONS)
        if check.number(f"{key}.period_s", self.period_s, 0.0, 0.1, lo_open=True, allowed="0 < T_c <= 0.1 s"):
            h = loaded.time_step_s
            n = round(self.period_s / h) if h > 0 else 0
            check.require(n >= 1 and abs(n * h - self.period_s) <= 1e-12, f"{key}.period_s", self.period_s,
                          f"a whole multiple of the plant step {h!r} s")
        g = self.gains
        for name in ("k_p", "k_v", "k_R", "k_w"):
            check.vector(f"{key}.gains.{name}", getattr(g, name), 3, 0.0, float("inf"), "3 positive numbers")
            if all(isinstance(v, float | int) for v in getattr(g, name)):
                check.require(all(v > 0 for v in getattr(g, name)), f"{key}.gains.{name}", getattr(g, name),
                              "3 positive numbers")
        for name in ("k_p_arm", "k_d_arm"):
            check.positive(f"{key}.gains.{name}", getattr(g, name))
        check.choice(f"{key}.gains.arm_control", g.arm_control, ARM_CONTROLS)
        check.nonnegative(f"{key}.gains.k_imp_arm_Nm_per_m", g.k_imp_arm_Nm_per_m)
        check.nonnegative(f"{key}.gains.d_imp_arm_Nms_per_m", g.d_imp_arm_Nms_per_m)
        check.vector(f"{key}.gains.bounded_task_weights", g.bounded_task_weights, 3, 0.0, float("inf"),
                     "3 positive numbers [position, attitude, arm]")
        if all(isinstance(v, float | int) for v in g.bounded_task_weights):
            check.require(all(v > 0 for v in g.bounded_task_weights), f"{key}.gains.bounded_task_weights",
                          g.bounded_task_weights, "3 positive numbers [position, attitude, arm]")
        check.require(loaded.scenario.arm_model == "pcc", "arm_model", loaded.scenario.arm_model,
                      "pcc with a controller (its model is the soft vehicle's)")

    def add_to_builder(self, builder, ctx, reference_port):
        from pydrake.systems.primitives import ZeroOrderHold

        from smors_drake.control.controller import SmorsController
        from smors_drake.systems.state import plant_state_layout

        ref0 = ctx.initial_reference
        tendon_hover = None
        if self.gains.arm_control == "impedance":
            tendon_hover = ctx.trim_at(ref0.p_d, ref0.R_d, ref0.w_end_d).u[6:]
        controller = builder.AddSystem(SmorsController(
            ctx.params, self.gains, ref0, self.allocation, tendon_hover, plant_state_layout(ctx.handles),
            ctx.gravity_mps2))
        controller.set_name("controller")
        builder.Connect(ctx.handles.plant.get_state_output_port(), controller.GetInputPort("plant_state"))
        builder.Connect(reference_port, controller.GetInputPort("reference"))
        ctx.systems["controller"] = controller
        control = controller.GetOutputPort("control")
        if round(self.period_s / ctx.time_step_s) > 1:
            zoh = builder.AddSystem(ZeroOrderHold(self.period_s, 9))
            zoh.set_name("control_zoh")
            builder.Connect(control, zoh.get_input_port())
            ctx.systems["control_zoh"] = zoh
            ctx.holds.append(zoh)
            control = zoh.get_output_port()
        return control
