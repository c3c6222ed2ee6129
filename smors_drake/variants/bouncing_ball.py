"""``reference: !BouncingBall {...}``: the paper's forward jump (Fig. 3).

The hub tracks a friction-free deformable ball that moves forward and bounces at a
fraction of gravity (``control.trajectories``); the arms hold constant tip depths.
Adds the reference's contact phases to the metrics, the paper's six-panel figure, and
the comparison with the paper to the report.
"""

import dataclasses
import html

import numpy as np

from smors_drake import paper
from smors_drake.control.trajectories import BouncingBallConfig
from smors_drake.variants.base import ReferenceVariant, register_reference
from smors_drake.yaml_io import spec

# Ryll & Katzschmann, ICRA 2022, section Experiments (Fig. 3)
PAPER_JUMP = {
    "peak_position_error_m_contact": (f"about {paper.JUMP_PEAK_POSITION_ERROR_M} m",
                                      "peak norm position error, in contact"),
    "peak_attitude_error_deg_contact": (f"about {paper.JUMP_PEAK_ATTITUDE_ERROR_DEG:g} deg",
                                        "peak norm attitude error, in contact"),
    "first_touch_order": (paper.JUMP_FIRST_TOUCH, "order in which the soft arms first touch"),
}


@register_reference
@dataclasses.dataclass
class BouncingBall(BouncingBallConfig, ReferenceVariant):
    """The paper's bouncing-ball reference; the ball starts at (start_xy_m, release_height_m)."""

    start_xy_m: list[float] = spec(factory=lambda: [0.0, 0.0], length=2, lo=-1000.0, hi=1000.0)  # ball x, y at t=0 [m]
    # Tip depth of each soft arm below its root [m], held throughout; empty = that of the rest shape.
    arm_tip_depth_m: list[float] = spec(factory=list, length=3, lo=-0.3, hi=0.3, allow_empty=True)

    def replay_marker_radius_m(self) -> float:
        """The replay draws the ball itself (translucent) at the reference point [m]."""
        return self.ball_radius_m

    def validate(self, check, key, loaded):
        # The ranges of each key are checked by the schema (yaml_io.spec); here: the relations between keys.
        if check.errors:
            return
        check.require(self.ball_radius_m < self.release_height_m, f"{key}.ball_radius_m", self.ball_radius_m,
                      f"< release_height_m = {self.release_height_m} m (the ball is released in the air)")
        if self.gravity_fraction > 0 and self.attitude != "level":
            check.require(self.forward_speed_mps > 0, f"{key}.forward_speed_mps", self.forward_speed_mps,
                          f"> 0 with attitude {self.attitude!r} (x_d follows the velocity: with no forward speed it "
                          "flips between straight up and down); or attitude: level")
        if check.errors:
            return
        from smors_drake.control.trajectories import DeformableBall

        ball = DeformableBall(self, loaded.scenario.plant.gravity_mps2)
        if ball.g > 0:
            lowest = self.ball_radius_m - ball.max_compression()  # undamped: an upper bound of the compression
            half = loaded.params.hub.height_m / 2
            check.require(lowest > half, f"{key}.contact_frequency_radps", self.contact_frequency_radps,
                          f"a ball stiff enough to keep the hub above the ground: at the bottom of a bounce the "
                          f"reference hub height is {lowest:.3f} m, below the hub's half height {half:.3f} m "
                          "(raise contact_frequency_radps or ball_radius_m, or lower release_height_m)")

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
        source = builder.AddNamedSystem("bouncing_ball_reference", TrajectorySource(trajectory))
        ctx.systems["ball"] = ball
        return source.get_output_port()

    def metrics(self, result) -> dict:
        from smors_drake.evaluation.actuation import landing_pitch_authority
        from smors_drake.model.reduced import ReducedPccModel
        from smors_drake.model.trim import solve_hover_trim

        loaded = result.loaded
        model = ReducedPccModel(loaded.params, gravity_mps2=loaded.scenario.plant.gravity_mps2)
        trim = solve_hover_trim(loaded.params, [0.0, 0.0, 1.0], [1.0, 0.0, 0.0, 0.0], model=model)  # used twice
        ball = result.built.systems["ball"]
        s = result.series
        ratio = None
        if len(s.get("position_error_m", [])):  # the paper's Fig. 3 as one number a study can minimise
            ratio = max(float(s["position_error_m"].max()) / paper.JUMP_PEAK_POSITION_ERROR_M,
                        float(s["attitude_error_deg"].max()) / paper.JUMP_PEAK_ATTITUDE_ERROR_DEG)
        return {
            "paper_fig3_error_ratio": ratio,
            "energy_per_hover_energy": _energy_per_hover_energy(result, trim),
            "reference_contact_intervals_s": [list(iv) for iv in ball.contact_intervals(result.sim_time_s)],
            "gravity_fraction": ball.c.gravity_fraction,
            "reference_distance_m": float(ball.c.forward_speed_mps * result.sim_time_s),
            "paper_attitude_authority": landing_pitch_authority(loaded, model, trim),
            "vehicle_summary": result.loaded.params.summary(),
        }

    def figures(self, result, metrics, out):
        from smors_drake.plots.jump import jump_figure, side_view_figure

        paths = jump_figure(result, metrics, out / "jump")
        side_view_figure(result, metrics, out / "side_view.png")
        return [(paths[0], "The paper's Fig. 3 for this run: a) hub height and lateral position against the "
                           "reference (x is in the side view), b) orientation, c) position error, d) attitude "
                           "error, e) each soft arm's segment-1 bending (its propeller's tilt), f) propeller "
                           "forces, the soft arms' rotors and the rigid arms' on two axes (line: 10 ms mean; "
                           "band: the range in those 10 ms, as applied per step); red: any soft-arm tip on the "
                           "ground."),
                (out / "side_view.png", "Side view (height exaggerated, 3x or more as its title says): the hub's "
                                        "path against the reference (the ball's centre), the soft-arm tips, and "
                                        "each touch-down.")]

    @classmethod
    def report_section(cls, metrics, run_dir) -> str:
        return _jump_section(metrics)


def _energy_per_hover_energy(result, trim) -> float | None:
    """The run's rotor energy over that of hovering for as long (momentum theory, the hover ``trim``'s thrusts
    at the plant's gravity): the paper's Fig. 4 ratio from one run, since its reference, pure forward flight at
    gamma 0, costs the hover power (no drag is modelled; measured: within 0.1% of the gamma-0 run)."""
    from smors_drake.evaluation.metrics import propeller_energy_J
    from smors_drake.systems.rotors import hover_power_W

    if result.sim_time_s <= 0:
        return None
    hover = float(np.sum(hover_power_W(np.asarray(trim.u[:6]), result.loaded.params)))
    return propeller_energy_J(result) / (hover * result.sim_time_s)


def _attitude_paragraph(metrics: dict) -> str:
    ball = metrics.get("scenario_definition", {}).get("reference") or {}
    a = metrics.get("paper_attitude_authority", {})
    v = metrics.get("vehicle_summary", {})
    pitch = a.get("landing_pitch_deg", float("nan"))
    if ball.get("attitude") == "velocity_level_in_contact":
        return (
            "(1) This run's desired attitude is <b>not the paper's</b> near the ground: it follows the "
            f"velocity in flight but levels out over the last {100 * ball.get('level_band_m', float('nan')):.0f} cm "
            "before touch-down and stays level in contact (reference.attitude). With the paper's attitude the body "
            f"must swing its pitch through +-{pitch:.0f} deg within each short contact, which saturates the rotors "
            "most of the time; landing level, the legs take the landing."
        )
    if ball.get("attitude") == "velocity_transposed":
        landings = metrics.get("landing_back_arms_first") or []
        back_first = sum(landings)
        return (
            "(1) This run reads the paper's desired attitude as the <b>transpose</b> of the velocity-aligned frame "
            "(reference.attitude: velocity_transposed; the paper's printed frame has det -1, so both readings are "
            f"candidates): the hub pitches by about {pitch:.1f} deg nose-up before each landing and nose-down after "
            f"it. The two back arms touched before the front one at {back_first} of its {len(landings)} landings "
            "(the paper reports the back arms first)."
        )
    if ball.get("attitude") == "level":
        return (
            "(1) This run's desired attitude is <b>level throughout</b>, not the paper's velocity-aligned one, which "
            f"would swing the pitch through +-{pitch:.0f} deg within each short contact: the legs land and push off "
            "level."
        )
    from smors_drake.evaluation.actuation import acceleration_range_text, hold_band_text

    accelerations = acceleration_range_text(a.get("takeoff_forward_acceleration_range_mps2"))
    holds = hold_band_text(a.get("hold_speed_pitch_band_deg"))
    return (
        f"(1) The paper's desired attitude follows the ball's velocity, so the hub is asked to pitch by about "
        f"{pitch:.1f} deg nose-down before each landing and nose-up after it, at rates the "
        f"{v.get('tilt_deg', float('nan')):.0f} deg rotor tilts cannot follow while the ball decelerates; the "
        "bounded allocation then keeps the commands within limits at the price of tracking, and most of the peak "
        f"position error is along-track lag. Nose-up at take-off the thrusts give {accelerations}; the vehicle "
        f"can hold its speed only {holds} (analysis/jump_authority.py). Pitched nose-down, it lands on its front "
        "arm first. "
        "diagrams/jump_level.yaml and diagrams/jump_efficient.yaml level the attitude instead."
    )


def _contact_law_paragraph(metrics: dict) -> str:
    law = (metrics.get("scenario_definition", {}).get("controller") or {}).get("contact_law") or {}
    if not law.get("enabled"):
        return ""
    share = metrics.get("ground_impulse_share")
    gamma = metrics.get("gravity_fraction", float("nan"))
    return (
        f" (3) This run's controller switches to a <b>contact law</b> when its tip-contact sensor sees the legs "
        f"on the ground: the rotors hold {100 * law.get('hold_weight_fraction', float('nan')):.0f}% of the weight, "
        f"the position feedback is scaled by {law.get('position_feedback_scale')} (x y z) and the ball's "
        f"acceleration by {law.get('acceleration_scale')}, so the legs carry the landing: the ground carried "
        f"{share:.2f} of the weight's impulse over the run (an ideal bouncing ball at gamma {gamma:g}: {gamma:g})."
        if share is not None else ""
    )


def _jump_section(metrics: dict) -> str:
    def value(key, fmt):
        v = metrics.get(key)
        return format(v, fmt) if isinstance(v, float) else "-"

    order = metrics.get("first_touch_order") or []
    rows = [
        ("peak norm position error, in contact [m]", value("peak_position_error_m_contact", ".3f"),
         f"about {paper.JUMP_PEAK_POSITION_ERROR_M}"),
        ("peak norm position error, overall [m]", value("peak_position_error_m", ".3f"), "not given"),
        ("peak attitude error, in contact [deg]", value("peak_attitude_error_deg_contact", ".1f"),
         f"about {paper.JUMP_PEAK_ATTITUDE_ERROR_DEG:g} (during contact)"),
        ("peak attitude error, overall [deg]", value("peak_attitude_error_deg", ".1f"), "not given"),
        ("order in which the soft arms first touch", ", ".join(f"arm {a}" for a in order) + " (arm 1 points forward)"
         if order else "no touch", paper.JUMP_FIRST_TOUCH),
        ("gravity fraction of the ball", value("gravity_fraction", ".2f"), f"{paper.JUMP_GRAVITY_FRACTION}"),
    ]
    mu = metrics.get("vehicle_summary", {}).get("friction", float("nan"))
    table = "".join(f"<tr><td>{html.escape(w)}</td><td>{html.escape(o)}</td><td>{html.escape(p)}</td></tr>"
                    for w, o, p in rows)
    return (
        "<h2>Against the paper</h2><table><tr><th>quantity [unit]</th><th>this run</th><th>paper (Fig. 3)</th></tr>"
        + table + "</table>"
        + _verdict_paragraph(metrics, mu)
    )


def _meets_fig3(metrics: dict) -> bool:
    ratio, back = metrics.get("paper_fig3_error_ratio"), metrics.get("back_arms_first_fraction")
    return metrics.get("status") == "ok" and isinstance(ratio, float) and ratio <= 1.0 and back == 1.0


def _verdict_paragraph(metrics: dict, mu: float) -> str:
    """Whether this run meets the paper's Fig. 3 and, if not, why it differs; and the compared runs that do."""
    given = ("The paper gives none of its vehicle's masses, lengths, stiffnesses, rotor tilt, gains, ball "
             "parameters or forward speed, and simulated with Simscape and a rigid contact model. Every one of "
             "those numbers here comes from this run's vehicle file and scenario, whose comments give each "
             "one's reason or the study that identified it. ")
    if _meets_fig3(metrics):
        landings = metrics.get("landing_back_arms_first") or []
        return (f"<p><b>This run meets the paper's Fig. 3.</b> {given}Over the whole run its peak position error "
                f"is {metrics['peak_position_error_m']:.3f} m (paper: about {paper.JUMP_PEAK_POSITION_ERROR_M} m) "
                f"and its peak attitude error {metrics['peak_attitude_error_deg']:.1f} deg (about "
                f"{paper.JUMP_PEAK_ATTITUDE_ERROR_DEG:g} deg), and the two back arms touched before the front one "
                f"at all {len(landings)} landings. " + _attitude_paragraph(metrics) + "</p>")
    text = ("<p><b>Why they differ.</b> " + given + _attitude_paragraph(metrics) + f" (2) Our legs touch a floor "
            f"with friction (mu = {mu:g}), while the reference ball is friction-free, so every landing costs forward "
            "speed that the position loop must win back in flight." + _contact_law_paragraph(metrics) + "</p>")
    met = [c for c in metrics.get("comparisons") or [] if _meets_fig3(c)]
    if met:
        c = met[0]
        text += (f"<p><b>What it takes.</b> The compared run <a href='{html.escape(c['run_dir'])}/report.html'>"
                 f"{html.escape(c['name'])}</a> ({html.escape(c['description'])}) does meet Fig. 3: "
                 f"{c['peak_position_error_m']:.3f} m and {c['peak_attitude_error_deg']:.1f} deg over the whole "
                 f"run, the back arms first at every landing, with {c['thrust_max_N']:.1f} N per rotor against this "
                 f"run's {metrics.get('thrust_max_N', float('nan')):.1f} N (the table above; "
                 "diagrams/README.md, \"The identified paper design\").</p>")
    return text
