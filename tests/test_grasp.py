"""Grasping an object with the soft arms (issue #24): the object in the MultibodyPlant, the pick-and-place
reference, the grasp's design and refusals, and the grasp itself on two vehicles, judged."""

import json
from pathlib import Path

import numpy as np
import pytest

from smors_drake.cli import EXIT_CODES, EXIT_DROPPED, main
from smors_drake.control.law import SmorsControlLaw, reduced_state_from_vector
from smors_drake.control.pick_and_place import PHASES, make_plan, plan_samples, quintic
from smors_drake.control.references import Reference, setpoint
from smors_drake.diagram import build_diagram
from smors_drake.evaluation.grasp_design import design_grasp
from smors_drake.layout import REFERENCE
from smors_drake.scenario import load_scenario
from smors_drake.simulate import run
from smors_drake.yaml_io import ParameterError

DIAGRAMS = Path(__file__).resolve().parents[1] / "diagrams"
GRASP = DIAGRAMS / "grasp.yaml"
WEIGHT_BALANCE_BOUND = 0.02  # the 2%
SLIP_BOUND_M = 0.005  # the default grasp moves the ball 0.14 mm relative to the hub (measured)
PLACE_BOUND_M = 0.05


@pytest.fixture(scope="module")
def default_run(tmp_path_factory):
    """The default grasp through the command line: its exit code, metrics and run directory."""
    out = tmp_path_factory.mktemp("grasp") / "run"
    code = main(["simulate", str(GRASP), "--out", str(out)])
    return code, json.loads((out / "metrics.json").read_text()), out


def test_the_object_is_a_free_body_after_the_vehicle(tmp_path):
    """The vehicle's coordinates lead the plant's, its state port is its own, and the object's pose is its
    rest on the ground: a consumer reading the whole plant's state would read the object's quaternion."""
    built = build_diagram(load_scenario(GRASP, duration_s=0.002))
    h = built.handles
    plant = h.plant
    assert h.object_body is not None
    assert (h.nq, h.nv) == (31, 30)  # the vehicle alone (the default plant's counts)
    assert (plant.num_positions(), plant.num_velocities()) == (38, 36)
    assert h.state_output_port.size() == 61
    assert h.object_body.floating_positions_start() == 31 and h.object_body.floating_velocities_start_in_v() == 30
    context = plant.CreateDefaultContext()
    X = plant.EvalBodyPoseInWorld(context, h.object_body)
    np.testing.assert_allclose(X.translation(), [0.0, 0.0, 0.11])


def test_the_object_rests_on_the_ground_with_its_weight():
    """Over the first half second (the vehicle hovering 0.5 m above it) the ground carries the ball's weight
    and the vehicle touches nothing: its ground force is zero although the ball's contact is logged."""
    loaded = load_scenario(GRASP, duration_s=0.5)
    result = run(loaded)
    assert result.status == "ok"
    c = result.signals["object_contact"]
    t = result.times
    settled = t > 0.2  # its first millimetre of compliance settles in ~0.1 s
    weight = 0.33 * 9.81
    np.testing.assert_allclose(c[settled, 5].mean(), weight, rtol=0.01)
    assert np.all(c[:, 6] == 0) and np.allclose(c[:, 0:3], 0.0)
    assert np.abs(result.series["ground_force_N"]).max() < 1e-9  # the vehicle's own ground force


def test_the_tendon_feedforward_adds_to_the_impedance_torque(params):
    """tendon_ff [N m] is added to each impedance tendon torque, by the reference law and the compiled one
    alike (a reference without it, zeros, leaves every other run as it was)."""
    from smors_drake.control.gains import ControllerGains
    from smors_drake.model.trim import solve_hover_trim

    trim = solve_hover_trim(params, [0.0, 0.0, 1.0], [1.0, 0.0, 0.0, 0.0])
    gains = ControllerGains(arm_control="impedance")
    law = SmorsControlLaw(params, gains, tendon_hover_Nm=trim.u[6:])
    ref = setpoint([0.0, 0.0, 1.0], np.eye(3), trim.tip_depth_m)
    ff = np.array([0.4, -0.2, 0.1])
    pushed = Reference(**{**ref.__dict__, "tendon_ff": ff})
    x = np.concatenate([trim.state.p_WB, trim.state.quat_WB, trim.state.q_arms, np.zeros(12)])
    u0, u1 = law(reduced_state_from_vector(x), ref), law(reduced_state_from_vector(x), pushed)
    np.testing.assert_allclose(u1[6:] - u0[6:], ff, atol=1e-12)
    np.testing.assert_allclose(law.evaluate(x, pushed.to_vector()), u1, atol=1e-9)
    assert REFERENCE.size == 36 and np.all(ref.to_vector()[REFERENCE.slice("tendon_ff")] == 0)


def test_the_plan_is_smooth_and_its_rates_are_its_derivatives():
    """Minimum-jerk blends: v_d, a_d and the arm rates are the derivatives of p_d and w_d (central
    differences); the tendon feedforward is on from the close to the lower, off before and after."""
    durations = np.linspace(0.5, 1.4, len(PHASES))
    plan = make_plan([0.1, -0.2], [1.3, 0.4], 0.34, 0.84, 0.7, 0.3, 0.24, 0.29, 5.0, durations)
    t = np.linspace(0.0, plan.duration_s, 4001)
    X = plan_samples(plan, t)
    dt = t[1] - t[0]
    # away from the phase boundaries, where the jerk (the second derivative of a_d) jumps
    away = np.min(np.abs(t[:, None] - plan.phase_start_s[None, :]), axis=1) > 2 * dt
    for pos, vel in (("p_d", "v_d"), ("v_d", "a_d"), ("w_end_d", "w_end_dot_d"), ("w_end_dot_d", "w_end_ddot_d")):
        fd = np.gradient(X[REFERENCE.slice(pos)], dt, axis=1)
        exact = X[REFERENCE.slice(vel)]
        np.testing.assert_allclose(fd[:, away], exact[:, away], atol=3e-3 * max(1.0, np.abs(exact).max()))  # O(dt^2)
        np.testing.assert_allclose(fd, exact, atol=0.1 * max(1.0, np.abs(exact).max()))  # continuous throughout
    s, ds, dds = quintic(np.array([0.0, 0.5, 1.0]))
    np.testing.assert_allclose(s, [0.0, 0.5, 1.0])
    np.testing.assert_allclose(ds, [0.0, 1.875, 0.0])
    np.testing.assert_allclose(dds, [0.0, 0.0, 0.0], atol=1e-12)
    ff = X[REFERENCE.slice("tendon_ff")][0]
    for phase, value in (("approach", 0.0), ("settle", 5.0), ("carry", 5.0), ("retreat", 0.0)):
        inside = (t > plan.start_of(phase) + 1e-6) & (t < plan.end_of(phase) - 1e-6)
        np.testing.assert_allclose(ff[inside], value)
    np.testing.assert_allclose(X[REFERENCE.slice("p_d")][:, -1], [1.3, 0.4, 0.34 + 0.3])
    assert plan.phase_at(plan.start_of("carry") + 0.01) == "carry"


def test_the_scenario_values_are_the_designed_grasp():
    """grasp.yaml writes down the design (to load in a second): the design still gives them, and it holds the
    ball between the two ends of its run of torques."""
    loaded = load_scenario(GRASP)
    obj = loaded.scenario.object
    design = design_grasp(loaded.params, obj.radius_m, obj.mass_kg, 9.81)
    assert design.held and design.contact_part == "tip pad"
    lo, hi = design.held_run_Nm
    assert lo < design.close_tendon_Nm < hi <= loaded.params.soft_arm.tendon_torque_max_Nm
    ref = loaded.scenario.reference
    assert design.close_tendon_Nm == pytest.approx(ref.close_tendon_Nm[0], abs=0.05)
    assert design.object_depth_m == pytest.approx(ref.object_depth_m[0], abs=0.005)
    assert design.thrust_max_N < loaded.params.rotor.thrust_max_N


def test_the_default_grasp_picks_carries_and_places(default_run):
    code, m, out = default_run
    assert code == EXIT_CODES["ok"] == 0 and m["status"] == "ok"
    assert m["grasp_success"] and m["object_drops"] == 0 and m["object_released"]
    assert m["object_lift_height_m"] >= 0.5  # the lift
    assert np.linalg.norm(np.subtract(m["object_final_position_m"][:2], [0.0, 0.0])) > 1.0  # carried > 1 m
    assert m["object_slip_max_m"] < SLIP_BOUND_M
    assert m["object_place_error_m"] < PLACE_BOUND_M
    assert m["object_weight_balance_error"] < WEIGHT_BALANCE_BOUND
    # the arms, not the ground, hold it in the steady hold: their vertical force is its weight
    assert m["object_support_ratio"] == pytest.approx(1.0, abs=WEIGHT_BALANCE_BOUND)
    assert m["tendon_at_limit_fraction"] == 0.0
    assert m["rotor_clearance_min_m"] > 0 and m["hub_clearance_min_m"] > 0
    for name in ("grasp.png", "response.png", "replay.html", "report.html"):
        assert (out / name).is_file()
    assert "object" in (out / "replay.html").read_text()  # the ball is drawn in the replay
    assert "Grasp" in (out / "report.html").read_text()


def test_the_weight_balance_sees_a_wrong_force():
    """The balance metric is not a tautology: a vehicle force off by 5% of the weight fails the 2% bound."""
    from types import SimpleNamespace

    from smors_drake.evaluation.grasp import grasp_metrics

    loaded = load_scenario(GRASP, duration_s=0.002)
    built = build_diagram(loaded)
    plan = built.systems["pick_and_place_plan"]
    t = np.arange(0.0, plan.duration_s, 0.01)
    n = len(t)
    weight = 0.33 * 9.81
    state = np.zeros((n, 13))
    state[:, 0] = 1.0
    state[:, 6] = 0.5  # held 0.39 m above the ground, at rest
    contact = np.zeros((n, 8))
    contact[:, 2], contact[:, 6:] = weight, 3
    x = np.zeros((n, built.handles.nx))
    x[:, 0] = 1.0
    x[:, 6] = 0.7
    def metrics(scale):
        c = contact.copy()
        c[:, 2] *= scale
        result = SimpleNamespace(loaded=loaded, built=built, times=t, states=x, status="ok",
                                 signals={"object_state": state, "object_contact": c,
                                          "tendon_torque": np.zeros((n, 3))})
        return grasp_metrics(result, plan, loaded.scenario.reference)

    assert metrics(1.0)["object_weight_balance_error"] < 1e-9
    assert metrics(1.05)["object_weight_balance_error"] == pytest.approx(0.05, rel=1e-6)


def test_an_object_too_large_for_the_closed_arms_is_refused_before_the_run():
    with pytest.raises(ParameterError) as e:
        load_scenario(GRASP, overrides=["object.radius_m=0.2"])
    text = str(e.value)
    assert "grasp.yaml" in text and "'object.radius_m' = 0.2" in text and "a radius the closed arms" in text


def test_an_object_too_heavy_is_refused_with_the_heaviest_ball():
    """The number that rules it out is the heaviest ball held at the closing torque: between the default
    ball's 0.33 kg (held) and the 0.8 kg asked."""
    import re

    with pytest.raises(ParameterError) as e:
        load_scenario(GRASP, overrides=["object.mass_kg=0.8"])
    text = str(e.value)
    assert "'object.mass_kg' = 0.8" in text
    heaviest = float(re.search(r"<= ([0-9.]+) kg, the heaviest ball", text).group(1))
    assert 0.33 < heaviest < 0.8


def test_a_frictionless_ball_is_squeezed_out_and_ends_dropped(tmp_path):
    """Without friction the closing tips push the ball away along the ground instead of lifting it: the run
    ends "dropped" with its exit code, never "ok"."""
    out = tmp_path / "run"
    code = main(["simulate", str(GRASP), "--out", str(out), "--set", "object.static_friction=0",
                 "--set", "object.dynamic_friction=0"])
    m = json.loads((out / "metrics.json").read_text())
    assert code == EXIT_DROPPED == 6 and m["status"] == "dropped"
    assert not m["grasp_success"] and "never held" in m["error"]


def test_the_second_vehicle_says_why_it_cannot_grasp():
    """vehicles/second.yaml has a 3 N m winch and stiffer arms: the given closing torque is beyond its winch,
    and no torque it has cages the ball."""
    second = ["vehicle_file=vehicles/second.yaml"]
    with pytest.raises(ParameterError, match=r"reference.close_tendon_Nm.*tendon limit"):
        load_scenario(GRASP, overrides=second)
    with pytest.raises(ParameterError, match=r"'object.radius_m' = 0.11.*cages none"):
        load_scenario(GRASP, overrides=second + ["reference.close_tendon_Nm=[]", "reference.object_depth_m=[]"])


def test_a_second_grasp_vehicle_grasps_with_its_own_designed_grasp():
    """vehicles/grasp_light.yaml (lighter hub, stronger motors, longer first segments), its closing torque and
    the ball's depth designed for it: it picks, carries and places the same ball."""
    loaded = load_scenario(GRASP, overrides=["vehicle_file=vehicles/grasp_light.yaml", "reference.close_tendon_Nm=[]",
                                             "reference.object_depth_m=[]"])
    from smors_drake.evaluation.metrics import run_metrics

    m = run_metrics(run(loaded))
    assert m["status"] == "ok" and m["grasp_success"], m.get("error")
    default = design_grasp(load_scenario(GRASP).params, 0.11, 0.33, 9.81)
    assert abs(m["grasp_design"]["held_run_Nm"][1] - default.held_run_Nm[1]) > 0.1  # its own design
    assert m["object_lift_height_m"] >= 0.5 and m["object_slip_max_m"] < SLIP_BOUND_M
    assert m["object_place_error_m"] < PLACE_BOUND_M


def test_the_reduced_plant_refuses_an_object():
    with pytest.raises(ParameterError, match=r"'object.shape' = 'sphere'.*!ReducedCoordinates"):
        load_scenario(GRASP, overrides=["plant.kind=!ReducedCoordinates {}"])
