"""``reference: !BouncingBall {...}``: the paper's forward jump (Fig. 3).

The hub tracks a friction-free deformable ball that moves forward and bounces at a
fraction of gravity (``control.trajectories``); the arms hold constant tip depths.
Adds the reference's contact phases to the metrics, the paper's six-panel figure, and
the comparison with the paper to the report.
"""

import dataclasses
import html
import math

import numpy as np

from smors_drake.control.trajectories import ATTITUDES, BouncingBallConfig
from smors_drake.scenario import ReferenceVariant, register_reference

# Ryll & Katzschmann, ICRA 2022, section Experiments (Fig. 3)
PAPER_JUMP = {
    "peak_position_error_m_contact": ("about 0.09 m", "peak norm position error, in contact"),
    "peak_attitude_error_deg_contact": ("about 8 deg", "peak norm attitude error, in contact"),
    "first_touch_order": ("the two back arms, then the front arm", "order in which the soft arms first touch"),
}


@register_reference
@dataclasses.dataclass
class BouncingBall(BouncingBallConfig, ReferenceVariant):
    """The paper's bouncing-ball reference; the ball starts at (start_xy_m, release_height_m)."""

    start_xy_m: list[float] = dataclasses.field(default_factory=lambda: [0.0, 0.0])  # x, y of the ball at t = 0 [m]
    # Tip depth of each soft arm below its root [m], held throughout; empty = that of the rest shape.
    arm_tip_depth_m: list[float] = dataclasses.field(default_factory=list)

    def validate(self, check, key, loaded):
        for name, ok, allowed in (
            ("gravity_fraction", 0 <= self.gravity_fraction <= 1, "0 <= gamma <= 1"),
            ("forward_speed_mps", 0 <= self.forward_speed_mps <= 10, "0 <= v <= 10 m/s"),
            ("release_height_m", 0 < self.release_height_m <= 10, "0 < z_0 <= 10 m"),
            ("ball_radius_m", 0 < self.ball_radius_m < self.release_height_m,
             f"0 < r < release_height_m = {self.release_height_m}"),
            ("contact_frequency_radps", 0 < self.contact_frequency_radps <= 200, "0 < w_b <= 200 rad/s"),
            ("damping_ratio", 0 <= self.damping_ratio < 1, "0 <= zeta < 1"),
            ("start_time_s", 0 <= self.start_time_s, ">= 0 s"),
            ("level_band_m", 0 < self.level_band_m <= 1, "0 < band <= 1 m"),
        ):
            value = getattr(self, name)
            check.require(isinstance(value, float | int) and math.isfinite(value) and ok, f"{key}.{name}", value,
                          allowed)
        check.choice(f"{key}.attitude", self.attitude, ATTITUDES)
        check.vector(f"{key}.start_xy_m", self.start_xy_m, 2)
        if self.arm_tip_depth_m:
            check.vector(f"{key}.arm_tip_depth_m", self.arm_tip_depth_m, 3, -0.3, 0.3,
                         "empty or 3 values in (-0.3, 0.3) m")

    def _start(self) -> np.ndarray:
        return np.array([self.start_xy_m[0], self.start_xy_m[1], self.release_height_m], dtype=float)

    def _tip_depth(self, ctx) -> np.ndarray:
        from smors_drake.model.trim import rest_tip_depths

        return np.asarray(self.arm_tip_depth_m, float) if self.arm_tip_depth_m else rest_tip_depths(ctx.params)

    def ball(self, ctx):
        from smors_drake.control.trajectories import DeformableBall

        return DeformableBall(self, ctx.gravity_mps2)

    def initial_reference(self, ctx):
        from smors_drake.control.references import Reference
        from smors_drake.control.trajectories import bouncing_ball_reference

        dt = 1e-3
        first = bouncing_ball_reference(self.ball(ctx), self._start(), dt, self._tip_depth(ctx), sample_dt=dt)
        ref = Reference.from_vector(first.value(0.0).ravel())
        ref.p_d = self._start()
        return ref

    def add_to_builder(self, builder, ctx):
        from pydrake.systems.primitives import TrajectorySource

        from smors_drake.control.trajectories import bouncing_ball_reference

        ball = self.ball(ctx)
        trajectory = bouncing_ball_reference(ball, self._start(), ctx.duration_s + 0.01, self._tip_depth(ctx))
        source = builder.AddSystem(TrajectorySource(trajectory))
        source.set_name("bouncing_ball_reference")
        ctx.systems["ball"] = ball
        return source.get_output_port()

    def metrics(self, result) -> dict:
        ball = result.built.systems["ball"]
        return {
            "reference_contact_intervals_s": [list(iv) for iv in ball.contact_intervals(result.sim_time_s)],
            "gravity_fraction": ball.c.gravity_fraction,
            "forward_distance_m": float(ball.c.forward_speed_mps * result.sim_time_s),
        }

    def figures(self, result, metrics, out):
        from smors_drake.plots.jump import jump_figure

        paths = jump_figure(result, metrics, out / "jump")
        return [(paths[0], "The paper's Fig. 3 for this run: a) position, b) orientation, c) position error, "
                           "d) attitude error, e) propeller tilt by arm bending, f) propeller forces; red: any "
                           "soft-arm tip on the ground.")]

    @classmethod
    def report_section(cls, metrics, run_dir) -> str:
        return _jump_section(metrics)


def _attitude_paragraph(metrics: dict) -> str:
    ball = metrics.get("scenario_definition", {}).get("reference") or {}
    if ball.get("attitude") == "velocity_level_in_contact":
        return (
            "(1) This run's desired attitude is <b>not the paper's</b> near the ground: it follows the "
            "velocity in flight but levels out over the last "
            f"{100 * ball.get('level_band_m', float('nan')):.0f} cm before touch-down and stays level in "
            "contact (scenario key controller.bouncing_ball.attitude). With the paper's attitude the body "
            "must swing its pitch through about twice the landing angle within each short contact, which "
            "saturates the rotors most of the time and makes the peaks depend sensitively on small changes "
            "(see analysis/step_size_study.py); landing level, the legs take the landing."
        )
    return (
        "(1) The paper's desired attitude follows the ball's velocity, so the hub is asked to pitch by about "
        "23 deg nose-down before each landing and nose-up after it, at rates the 35 deg rotor tilts cannot "
        "follow while the ball decelerates; the bounded allocation then keeps the commands within limits at "
        "the price of tracking, and most of the peak position error is along-track lag. Pitched nose-down, "
        "the vehicle lands on its front arm first, unlike the paper's vehicle. Nose-up at take-off the "
        "thrusts cannot even hold the forward speed (analysis/jump_authority.py computes the feasible "
        "forward accelerations over the pitch). diagrams/jump_level.yaml levels the attitude in contact "
        "instead."
    )


def _jump_section(metrics: dict) -> str:
    rows = []
    for key, (paper, what) in PAPER_JUMP.items():
        ours = metrics.get(key)
        if isinstance(ours, float):
            ours = f"{ours:.3g}"
        elif isinstance(ours, list):
            ours = ", ".join(f"arm {a}" for a in ours) + " (arm 1 points forward)"
        rows.append(f"<tr><td>{html.escape(what)}</td><td>{html.escape(str(ours))}</td>"
                    f"<td>{html.escape(paper)}</td></tr>")
    return (
        "<h2>Against the paper</h2><table><tr><th>quantity</th><th>this run</th><th>paper (Fig. 3)</th></tr>"
        + "".join(rows) + "</table>"
        "<p><b>Why they differ.</b> The paper gives none of its vehicle's masses, lengths, stiffnesses, "
        "rotor tilt, gains, ball parameters or forward speed, and simulated with Simscape and a rigid "
        "contact model. Every one of those numbers here is our own physically argued choice (see the "
        "vehicle file and the scenario), not a fit: nothing was tuned towards the paper's values. Two "
        "choices matter most. " + _attitude_paragraph(metrics) + " (2) Our legs touch a floor with friction "
        "(smooth skids, mu = 0.2), while the reference ball is friction-free, so every landing costs forward "
        "speed that the position loop must win back in flight.</p>"
    )
