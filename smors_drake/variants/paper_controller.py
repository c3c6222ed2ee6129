"""``controller: !PaperController {...}``: the paper's controller (partial feedback linearisation).

Connects ``control.controller.SmorsController`` to the plant state and the reference, and
holds its command over its period (a ZeroOrderHold where the period is longer than the
plant step; the discrete plant holds its inputs over a step already).
"""

import dataclasses

from smors_drake.control.gains import ALLOCATIONS, ARM_CONTROLS, ContactLaw, ControllerGains
from smors_drake.scenario import ControllerVariant, register_controller
from smors_drake.systems.contact_sensor import ContactSensorConfig


@register_controller
@dataclasses.dataclass
class PaperController(ControllerVariant):
    """The paper's closed-loop controller (section Control), made well posed."""

    allocation: str = "pseudoinverse"  # or "bounded" (QP within thrust and tendon limits)
    period_s: float = 0.002  # sampling period [s], a whole multiple of the plant step
    gains: ControllerGains = dataclasses.field(default_factory=ControllerGains)
    # What the law does while the legs are on the ground; disabled = the paper's law throughout.
    contact_law: ContactLaw = dataclasses.field(default_factory=ContactLaw)
    # The tip-contact sensor that drives the contact law (built only when it is enabled).
    contact_sensor: ContactSensorConfig = dataclasses.field(default_factory=ContactSensorConfig)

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
        law, sensor = self.contact_law, self.contact_sensor
        check.number(f"{key}.contact_law.hold_weight_fraction", law.hold_weight_fraction, 0.0, 2.0,
                     allowed="0 <= w <= 2 (1: the rotors hold the weight)")
        for name in ("position_feedback_scale", "acceleration_scale"):
            check.vector(f"{key}.contact_law.{name}", getattr(law, name), 3, 0.0, 2.0, "3 numbers in [0, 2]")
        check.number(f"{key}.contact_law.attitude_feedback_scale", law.attitude_feedback_scale, 0.0, 2.0)
        if law.enabled and check.positive(f"{key}.contact_sensor.period_s", sensor.period_s):
            h = loaded.time_step_s
            n = round(sensor.period_s / h) if h > 0 else 0
            check.require(n >= 1 and abs(n * h - sensor.period_s) <= 1e-12, f"{key}.contact_sensor.period_s",
                          sensor.period_s, f"a whole multiple of the plant step {h!r} s")
        if check.positive(f"{key}.contact_sensor.force_on_N", sensor.force_on_N):
            check.number(f"{key}.contact_sensor.force_off_N", sensor.force_off_N, 0.0, sensor.force_on_N,
                         allowed=f"0 <= off <= contact_sensor.force_on_N = {sensor.force_on_N}")
        check.nonnegative(f"{key}.contact_sensor.blend_time_s", sensor.blend_time_s)
        check.number(f"{key}.contact_sensor.latency_s", sensor.latency_s, 0.0, 0.1, allowed="0 <= latency <= 0.1 s")
        check.nonnegative(f"{key}.contact_sensor.noise_std_N", sensor.noise_std_N)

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
            ctx.gravity_mps2, self.contact_law))
        controller.set_name("controller")
        plant = ctx.handles.plant
        builder.Connect(plant.get_state_output_port(), controller.GetInputPort("plant_state"))
        builder.Connect(reference_port, controller.GetInputPort("reference"))
        ctx.systems["controller"] = controller
        if self.contact_law.enabled:
            from smors_drake.systems.contact_sensor import TipContactSensor

            sensor = builder.AddSystem(TipContactSensor(ctx.handles, self.contact_sensor,
                                                        ctx.loaded.scenario.random_seed))
            sensor.set_name("tip_contact_sensor")
            builder.Connect(plant.get_contact_results_output_port(), sensor.GetInputPort("contact_results"))
            builder.Connect(sensor.GetOutputPort("contact_phase"), controller.GetInputPort("contact_phase"))
            ctx.systems["tip_contact_sensor"] = sensor
            ctx.logged["contact_phase"] = sensor.GetOutputPort("contact_phase")
            ctx.logged["tip_normal_force"] = sensor.GetOutputPort("tip_normal_force")
        control = controller.GetOutputPort("control")
        if round(self.period_s / ctx.time_step_s) > 1:
            zoh = builder.AddSystem(ZeroOrderHold(self.period_s, 9))
            zoh.set_name("control_zoh")
            builder.Connect(control, zoh.get_input_port())
            ctx.systems["control_zoh"] = zoh
            ctx.holds.append(zoh)
            control = zoh.get_output_port()
        return control
