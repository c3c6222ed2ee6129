"""``controller: !PaperController {...}``: the paper's controller (partial feedback linearisation).

Connects ``control.controller.SmorsController`` to the plant state and the reference, and
holds its command over its period: a zero-delay ``systems.sample_hold.SampleHold`` where the
period is longer than the plant step (the command of x(t_k) acts from t_k at every step size);
at period = step the controller is connected directly, since the discrete plant holds its
inputs over a step already.
"""

import dataclasses

from smors_drake.control.gains import ALLOCATIONS, ContactLaw, ControllerGains
from smors_drake.systems.contact_sensor import ContactSensorConfig
from smors_drake.systems.disturbance import StateNoise
from smors_drake.variants.base import ControllerVariant, register_controller
from smors_drake.yaml_io import spec


@register_controller
@dataclasses.dataclass
class PaperController(ControllerVariant):
    """The paper's closed-loop controller (section Control), made well posed."""

    allocation: str = spec("pseudoinverse", choices=ALLOCATIONS)  # or "bounded" (QP within thrust, tendon limits)
    period_s: float = spec(0.002, lo=1e-5, hi=0.1)  # sampling period [s], a whole multiple of the plant step
    gains: ControllerGains = dataclasses.field(default_factory=ControllerGains)
    # What the law does while the legs are on the ground; disabled = the paper's law throughout.
    contact_law: ContactLaw = dataclasses.field(default_factory=ContactLaw)
    # The tip-contact sensor that drives the contact law (built only when it is enabled).
    contact_sensor: ContactSensorConfig = dataclasses.field(default_factory=ContactSensorConfig)
    # Noise on the state the controller sees, redrawn every period_s (built only when any is > 0).
    state_noise: StateNoise = dataclasses.field(default_factory=StateNoise)

    def validate(self, check, key, loaded):
        # The ranges of each key are checked by the schema (yaml_io.spec); here: the relations between keys.
        check.require(loaded.scenario.arm_model == "pcc", "arm_model", loaded.scenario.arm_model,
                      "pcc with a controller (its model is the soft vehicle's)")
        if check.errors:
            return
        h = loaded.time_step_s
        periods = [("period_s", self.period_s)]
        if self.contact_law.enabled:
            periods.append(("contact_sensor.period_s", self.contact_sensor.period_s))
        for name, period in periods:
            n = round(period / h)
            check.require(n >= 1 and abs(n * h - period) <= 1e-9 * period, f"{key}.{name}", period,
                          f"a whole multiple of the plant step {h!r} s")
        sensor = self.contact_sensor
        check.require(sensor.force_off_N <= sensor.force_on_N, f"{key}.contact_sensor.force_off_N",
                      sensor.force_off_N, f"<= contact_sensor.force_on_N = {sensor.force_on_N} N (hysteresis)")

    def metrics(self, result) -> dict:
        """With PFL arms: the stability of this controller linearised at a level hover of this vehicle
        (translation-invariant, so at any position; the reference's tip depths), continuous and sampled at
        period_s. An unstable hover is a warning: a short run may end ok while its actuators chatter."""
        if self.gains.arm_control != "pfl":
            return {}
        import numpy as np

        from smors_drake.evaluation.linearization import linearize_hover, sampled_closed_loop_eigenvalues
        from smors_drake.yaml_io import ParameterError

        loaded = result.loaded
        depth = getattr(loaded.scenario.reference, "arm_tip_depth_m", None) or None
        try:
            lin = linearize_hover(loaded.params, self.gains, (0.0, 0.0, 1.0), depth,
                                  gravity_mps2=loaded.scenario.plant.gravity_mps2)
        except ParameterError as e:
            return {"hover_linearization": f"not available: {e}"}
        re = float(lin.eig_closed_loop.real.max())
        mag = float(np.abs(sampled_closed_loop_eigenvalues(lin, self.period_s)).max())
        m = {"hover_closed_loop_max_real_1ps": re, "hover_sampled_max_abs_eigenvalue": mag}
        if re >= 0.0 and mag < 1.0:
            if loaded.time_step_s >= self.period_s:  # a plant step shorter than the period resolves it already
                m["warnings"] = [f"the controller's continuous law linearised at hover is unstable (largest real "
                                 f"part {re:.4g} 1/s); sampled at period_s = {self.period_s:g} s it is stable "
                                 f"(largest |z| {mag:.4f}), which a plant step equal to the period may not resolve: "
                                 "check the run at a shorter plant step (smors linearize shows the modes)"]
        elif re >= 0.0 or mag >= 1.0:
            m["warnings"] = [f"the controller linearised at hover is unstable (largest real part {re:.4g} 1/s, "
                             f"largest sampled |z| {mag:.4f} at period_s = {self.period_s:g} s): the actuator "
                             "limits bound what grows, so expect chatter at the limits (smors linearize shows "
                             "the modes)"]
        return m

    def add_to_builder(self, builder, ctx, reference_port):
        from smors_drake.control.controller import SmorsController
        from smors_drake.systems.state import plant_state_layout

        ref0 = ctx.initial_reference
        tendon_hover = None
        if self.gains.arm_control == "impedance":
            tendon_hover = ctx.trim_at(ref0.p_d, ref0.R_d, ref0.w_end_d).u[6:]
        controller = builder.AddNamedSystem("controller", SmorsController(
            ctx.params, self.gains, ref0, self.allocation, tendon_hover, plant_state_layout(ctx.handles),
            ctx.gravity_mps2, self.contact_law))
        plant = ctx.handles.plant
        state = ctx.plant_state_port
        if self.state_noise.active:
            from smors_drake.systems.disturbance import StateEstimateNoise

            noise = builder.AddNamedSystem("state_estimate_noise", StateEstimateNoise(
                ctx.handles.nx, plant_state_layout(ctx.handles), self.state_noise, self.period_s,
                ctx.time_step_s, ctx.loaded.scenario.random_seed))
            builder.Connect(state, noise.get_input_port())
            state = noise.get_output_port()
            ctx.systems["state_estimate_noise"] = noise
        builder.Connect(state, controller.GetInputPort("plant_state"))
        builder.Connect(reference_port, controller.GetInputPort("reference"))
        ctx.systems["controller"] = controller
        if self.contact_law.enabled:
            from smors_drake.systems.contact_sensor import TipContactSensor

            sensor = builder.AddNamedSystem("tip_contact_sensor", TipContactSensor(
                ctx.handles, self.contact_sensor, ctx.loaded.scenario.random_seed))
            builder.Connect(ctx.tip_contact_port, sensor.GetInputPort("tip_contact"))
            builder.Connect(sensor.GetOutputPort("contact_phase"), controller.GetInputPort("contact_phase"))
            ctx.systems["tip_contact_sensor"] = sensor
            ctx.logged["contact_phase"] = sensor.GetOutputPort("contact_phase")
            ctx.logged["tip_normal_force"] = sensor.GetOutputPort("tip_normal_force")
        control = controller.GetOutputPort("control")
        if round(self.period_s / ctx.time_step_s) > 1:
            from smors_drake.systems.sample_hold import SampleHold

            if plant.has_sampled_output_ports():  # the hold's timing needs the plant to read inputs in its step
                raise RuntimeError("the control hold needs a plant without sampled output ports")
            hold = builder.AddNamedSystem("control_hold", SampleHold(self.period_s, ctx.time_step_s, 9))
            builder.Connect(control, hold.get_input_port())
            ctx.systems["control_hold"] = hold
            ctx.holds.append(hold)
            control = hold.get_output_port()
        return control
