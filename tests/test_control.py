"""Actuation, allocation and the paper's controller in closed loop."""

import copy
from pathlib import Path

import numpy as np
import pytest
from helpers import random_state
from scipy.integrate import solve_ivp

from smors_drake.control.controller import SmorsController
from smors_drake.control.gains import ControllerGains
from smors_drake.control.law import SmorsControlLaw
from smors_drake.control.references import REFERENCE_SIZE, attitude_from_velocity, setpoint
from smors_drake.evaluation.actuation import actuation_grid, singular_segment1_curvatures, wrench_allocation
from smors_drake.evaluation.metrics import closed_loop_metrics, hub_position, tracking_errors
from smors_drake.model.reduced import ReducedPccModel, ReducedState, configuration_rate
from smors_drake.model.trim import solve_hover_trim, tip_depths
from smors_drake.scenario import load_scenario
from smors_drake.simulate import run
from smors_drake.systems.actuation import tendon_force_matrix
from smors_drake.systems.rotors import rotor_speed_radps

HOVER = "diagrams/hover.yaml"
STEP = "diagrams/step.yaml"


@pytest.fixture(scope="module")
def trim(params):
    return solve_hover_trim(params, [0, 0, 1], [1, 0, 0, 0])


def test_hover_trim_is_an_equilibrium(params, trim):
    """At the trim the reduced dynamics give nu' = 0 (residual of the root finding)."""
    assert trim.residual < 1e-9
    model = ReducedPccModel(params)
    model.set_state(trim.state)
    np.testing.assert_allclose(model.forward_dynamics(trim.u), 0.0, atol=1e-9)
    np.testing.assert_allclose(tip_depths(params, trim.state.q_arms), trim.tip_depth_m, atol=1e-12)
    # and the controller commands exactly the trim there
    law = SmorsControlLaw(params, ControllerGains())
    ref = setpoint([0, 0, 1], np.eye(3), trim.tip_depth_m)
    np.testing.assert_allclose(law(trim.state, ref), trim.u, atol=1e-9)


def test_closed_loop_hover_holds_for_5_s():
    r = run(load_scenario(HOVER))
    assert r.status == "ok", r.error
    m = closed_loop_metrics(r)
    assert m["sim_time_s"] == pytest.approx(5.0)
    p = hub_position(r.built.handles, r.states)
    assert np.abs(p - p[0]).max() < 1e-3  # m (measured 6e-5)
    assert tracking_errors(r)["attitude_error_deg"].max() < 0.1  # deg
    assert m["commands_outside_limits_fraction"] == 0.0


def test_tendon_map_is_the_reduced_input_map(params):
    """J^T S tau on the plant equals the tendon columns of G(q) for any shape."""
    model = ReducedPccModel(params)
    S = tendon_force_matrix(model.handles)
    for seed in range(3):
        model.set_state(random_state(np.random.default_rng(seed)))
        np.testing.assert_allclose(model.J.T @ S, model.input_matrix()[:, 6:], atol=1e-12)


def _exact_closed_loop(params, gains, x0_state, ref, T, t_eval):
    """Closed loop of the controller with its own (exact, continuous) model."""
    model = ReducedPccModel(params)
    law = SmorsControlLaw(params, gains)

    def rhs(t, x):
        st = ReducedState(x[0:3], x[3:7], x[7:13], x[13:25])
        u = law(st, ref)
        model.set_state(st)
        dp, dquat, dq = configuration_rate(st)
        return np.concatenate([dp, dquat, dq, model.forward_dynamics(u)])

    x0 = np.concatenate([x0_state.p_WB, x0_state.quat_WB, x0_state.q_arms, x0_state.nu])
    return solve_ivp(rhs, (0, T), x0, method="DOP853", rtol=1e-10, atol=1e-12, t_eval=t_eval)


def test_exact_model_error_follows_second_order_ode(params, trim):
    """With the exact model and no saturation, e_p'' + k_v e_p' + k_p e_p = 0, per axis.

    The closed loop of the controller with its own model is integrated tightly:
    the position error then equals the ODE's solution to integration accuracy
    (1e-7 m here). The attitude error only follows it to first order in e_R
    (the paper's e_R is not the integral of e_w), so a 2 deg step is checked to 2%.
    """
    gains = ControllerGains(k_p=[2.25] * 3, k_v=[3.0] * 3, k_R=[36.0] * 3, k_w=[12.0] * 3)
    roll = np.radians(2.0)
    R_d = attitude_from_velocity([1, 0, 0])  # identity
    c, s = np.cos(roll), np.sin(roll)
    R_d = np.array([[1, 0, 0], [0, c, -s], [0, s, c]]) @ R_d
    e0 = np.array([0.1, -0.05, 0.02])
    ref = setpoint(trim.state.p_WB + e0, R_d, trim.tip_depth_m)
    t = np.linspace(0, 3, 61)
    sol = _exact_closed_loop(params, gains, trim.state, ref, 3.0, t)
    assert sol.success
    w = 1.5  # k_p = w^2, k_v = 2 w: critically damped
    e_ode = np.outer((1 + w * t) * np.exp(-w * t), e0)
    e_sim = ref.p_d - sol.y[0:3].T
    np.testing.assert_allclose(e_sim, e_ode, atol=1e-7)
    # attitude: roll error angle against (1 + 6 t) exp(-6 t) * 2 deg
    from smors_drake.so3 import rotation_from_quaternion

    ang = [np.degrees(np.arccos(np.clip((np.trace(R_d.T @ rotation_from_quaternion(q)) - 1) / 2, -1, 1)))
           for q in sol.y[3:7].T]
    np.testing.assert_allclose(ang, 2.0 * (1 + 6 * t) * np.exp(-6 * t), atol=0.02 * 2.0)


def test_plant_step_response_matches_ode_and_is_decoupled():
    """The discrete plant (h = 2 ms) tracks the 0.5 m + 20 deg step like the ODE predicts.

    Differences come from the plant's step and the PCC constraint (the
    controller's model is the exact reduced one): measured 2 mm of the 0.5 m.
    """
    r = run(load_scenario(STEP))
    assert r.status == "ok", r.error
    m = closed_loop_metrics(r)
    assert m["commands_outside_limits_fraction"] == 0.0
    p = hub_position(r.built.handles, r.states)
    t = r.times
    w = 1.5
    e_x_ode = 0.5 * (1 + w * t) * np.exp(-w * t)
    assert np.abs((0.5 - p[:, 0]) - e_x_ode).max() < 5e-3  # m
    # the roll step does not move y or z (full actuation)
    assert np.abs(p[:, 1]).max() < 1e-3 and np.abs(p[:, 2] - 1.0).max() < 1e-3
    assert m["final_position_error_m"] < 2e-3 and m["final_attitude_error_deg"] < 0.05


def test_pure_roll_step_does_not_translate():
    loaded = load_scenario(STEP, duration_s=3.0)
    loaded.scenario.reference.position_m = [0.0, 0.0, 1.0]
    r = run(loaded)
    assert r.status == "ok"
    p = hub_position(r.built.handles, r.states)
    assert np.abs(p - [0, 0, 1]).max() < 1e-3  # m
    assert tracking_errors(r)["attitude_error_deg"][-1] < 0.1


def test_unreachable_setpoint_gives_bounded_commands_and_a_warning():
    loaded = load_scenario(STEP, duration_s=1.0)
    loaded.scenario.reference.position_m = [3.0, 0.0, 1.0]
    loaded.scenario.controller.gains.k_p = [16.0] * 3
    loaded.scenario.controller.gains.k_v = [8.0] * 3
    loaded.scenario.controller.allocation = "bounded"
    loaded.scenario.limits.max_position_error_m = 10.0  # the 3 m error is the point of this test
    r = run(loaded)
    assert r.status == "ok", r.error
    m = closed_loop_metrics(r)
    params = loaded.params
    u = r.signals["control"]
    assert np.all(u[:, :6] >= params.rotor.thrust_min_N - 1e-9)
    assert np.all(u[:, :6] <= params.rotor.thrust_max_N + 1e-9)
    assert np.all(np.abs(u[:, 6:]) <= params.soft_arm.tendon_torque_max_Nm + 1e-9)
    assert m["commands_at_limits_fraction"] > 0.1
    assert m["warnings"] and "limits" in m["warnings"][0]
    assert m["peak_attitude_error_deg"] < 30  # it stays upright while it saturates


def test_bounded_allocation_equals_pseudoinverse_when_no_limit_is_active(params, trim):
    bounded = SmorsControlLaw(params, ControllerGains(), "bounded")
    pinv = SmorsControlLaw(params, ControllerGains(), "pseudoinverse")
    ref = setpoint([0.05, 0.0, 1.0], np.eye(3), trim.tip_depth_m)
    np.testing.assert_array_equal(bounded(trim.state, ref), pinv(trim.state, ref))
    assert not bounded.last_qp_used
    # and when one is active, the QP stays within the limits
    far = setpoint([3.0, 0.0, 1.0], np.eye(3), trim.tip_depth_m)
    u = bounded(trim.state, far)
    assert bounded.last_qp_used
    assert np.all(u >= bounded.u_min - 1e-9) and np.all(u <= bounded.u_max + 1e-9)
    assert np.any(pinv(trim.state, far) > bounded.u_max)


def _actuators(params, h=0.002):
    from pydrake.systems.framework import DiagramBuilder

    from smors_drake.systems.rotors import add_actuators

    builder = DiagramBuilder()
    act = add_actuators(builder, params, h)
    builder.ExportInput(act.thrust_command, "thrust_command")
    builder.ExportInput(act.tendon_command, "tendon_command")
    builder.ExportOutput(act.thrust, "thrust")
    builder.ExportOutput(act.tendon_torque, "tendon_torque")
    return builder.Build(), act


def test_actuators_saturate_what_reaches_the_plant(params):
    """Whatever the allocation commands: thrusts within [f_min, f_max], tendon torques within +-tau_max."""
    diagram, _ = _actuators(params)
    ctx = diagram.CreateDefaultContext()
    cmd = np.array([-1.0, 0.3, 3.0, 9.0, 20.0, 4.0])
    diagram.GetInputPort("thrust_command").FixValue(ctx, cmd)
    diagram.GetInputPort("tendon_command").FixValue(ctx, [1e28, -5.0, 0.1])
    f = diagram.GetOutputPort("thrust").Eval(ctx)
    np.testing.assert_array_equal(f, np.clip(cmd, params.rotor.thrust_min_N, params.rotor.thrust_max_N))
    tau = params.soft_arm.tendon_torque_max_Nm
    np.testing.assert_array_equal(diagram.GetOutputPort("tendon_torque").Eval(ctx), [tau, -tau, 0.1])
    np.testing.assert_allclose(rotor_speed_radps(f, params) ** 2 * params.rotor.thrust_coefficient_N_s2, f)


def test_motor_lag_is_the_exact_first_order_response(params):
    """A held command f_c from f_0: the thrust the plant gets in step k is the exact response's mean over
    that step, f_c - (f_c - f_0) exp(-k h / tau) c with c = (tau / h)(1 - exp(-h / tau)) (the lag's k-th
    update happens together with the plant's k-th step), and its sum over the steps is the exact impulse:
    no delay of a plant step, at a coarse and a fine step alike."""
    from pydrake.systems.analysis import Simulator

    p = copy.deepcopy(params)
    tau = 0.05
    p.rotor.motor_time_constant_s = tau
    for h in (0.002, 0.0005):
        diagram, act = _actuators(p, h)
        ctx = diagram.CreateDefaultContext()
        act.lag.GetMyMutableContextFromRoot(ctx).SetDiscreteState(np.full(6, 2.0))
        diagram.GetInputPort("thrust_command").FixValue(ctx, np.full(6, 6.0))
        diagram.GetInputPort("tendon_command").FixValue(ctx, np.zeros(3))
        sim = Simulator(diagram, ctx)
        c = (tau / h) * (1 - np.exp(-h / tau))
        impulse = 0.0
        n = round(0.1 / h)
        for k in range(n):
            if k > 0:  # just before t_k, after k updates: the value step k reads (k = 0: the initial one)
                sim.AdvanceTo(k * h - 1e-9)
            f = diagram.GetOutputPort("thrust").Eval(ctx)
            np.testing.assert_allclose(f, 6.0 - 4.0 * np.exp(-k * h / tau) * c, rtol=1e-12)
            impulse += f[0] * h
        exact = 6.0 * 0.1 - 4.0 * tau * (1 - np.exp(-0.1 / tau))  # integral of 6 - 4 exp(-t / tau) over 0.1 s
        assert impulse == pytest.approx(exact, rel=1e-10)
        # a new command acts in the very step it arrives: (1 - c) of it at once, not a step later
        x = diagram.GetOutputPort("thrust").Eval(ctx)  # at t = n h - 1e-9: the value step n reads
        state = (x - (1 - c) * 6.0) / c  # the lag's state f_n
        diagram.GetInputPort("thrust_command").FixValue(ctx, np.full(6, 3.0))
        np.testing.assert_allclose(diagram.GetOutputPort("thrust").Eval(ctx), c * state + (1 - c) * 3.0, rtol=1e-12)


def test_motor_lag_runs_in_closed_loop(tmp_path):
    """The lag in the loop (it crashed inside Drake when it was a continuous state): the step still
    follows, a little later, and the thrust lags the command."""
    vehicle = tmp_path / "lag.yaml"
    vehicle.write_text("rotor: {motor_time_constant_s: 0.03}\n")
    scenario = tmp_path / "step.yaml"  # the step on a base: only the vehicle differs
    scenario.write_text(f"base_scenario: {Path(STEP).resolve()}\nvehicle_file: {vehicle}\n")
    r = run(load_scenario(scenario, duration_s=3.0))
    assert r.status == "ok", r.error
    m = closed_loop_metrics(r)
    assert m["final_position_error_m"] < 0.05
    s = r.series
    # the applied thrust, sampled at the logged commands' times, lags the (saturated) command: not equal to it
    p = load_scenario(scenario).params.rotor
    logged = np.searchsorted(s["time_s"], r.times - 1e-9)
    command = np.clip(r.signals["control"][:, :6], p.thrust_min_N, p.thrust_max_N)
    assert np.abs(s["thrust_N"][logged] - command).max() > 0.1  # N (a 30 ms lag behind a 20 deg step)


def test_systems_convert_to_autodiff_and_optional_input_may_be_unconnected(params, trim):
    ref = setpoint([0, 0, 1], np.eye(3), trim.tip_depth_m)
    controller = SmorsController(params, ControllerGains(), ref)
    ctx = controller.CreateDefaultContext()
    from smors_drake.control.law import reduced_state_to_vector

    controller.GetInputPort("state").FixValue(ctx, reduced_state_to_vector(trim.state))
    # the reference input is left unconnected: the construction-time setpoint is held
    u = controller.GetOutputPort("control").Eval(ctx)
    np.testing.assert_allclose(u, trim.u, atol=1e-9)
    assert controller.GetInputPort("reference").size() == REFERENCE_SIZE
    ad = controller.ToAutoDiffXd()
    ad_ctx = ad.CreateDefaultContext()
    ad.GetInputPort("state").FixValue(ad_ctx, reduced_state_to_vector(trim.state))
    from pydrake.autodiffutils import ExtractValue

    np.testing.assert_allclose(ExtractValue(ad.GetOutputPort("control").Eval(ad_ctx)).ravel(), trim.u, atol=1e-9)
    assert controller.HasDirectFeedthrough(0, 0)


def test_full_actuation_over_arm_configurations(params):
    """The 6x6 wrench allocation has rank 6 for |q_1| < 2.0 rad (all arms alike), any q_2.

    Full actuation is lost exactly where det F = 0: q_1 = +-2.0507 rad (117.5 deg),
    a thin line in the (q_1, q_2) plane (F does not depend on q_2).
    """
    model = ReducedPccModel(params)
    q = np.linspace(-1.95, 1.95, 27)
    grid = actuation_grid(model, q, np.linspace(-2.5, 2.5, 5))
    assert grid["rank"].min() == 6
    assert grid["condition_number"].max() < 150
    singular = singular_segment1_curvatures(model)
    np.testing.assert_allclose(sorted(np.abs(singular)), [2.0507, 2.0507], atol=1e-3)
    for qs in singular:
        s = np.linalg.svd(wrench_allocation(model, [qs, 0.3] * 3), compute_uv=False)
        assert s[-1] < 1e-8 * s[0]


def test_attitude_from_velocity_is_a_proper_rotation():
    rng = np.random.default_rng(0)
    for v in [np.zeros(3), np.array([1.0, 0, 0]), np.array([0, 1.0, 0])] + list(rng.normal(size=(20, 3))):
        R = attitude_from_velocity(v)
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
        assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-12)
        if np.linalg.norm(np.cross(v, [0, 1, 0])) > 1e-6:
            np.testing.assert_allclose(R[:, 0], v / np.linalg.norm(v), atol=1e-12)
    np.testing.assert_allclose(attitude_from_velocity([2.0, 0, 0]), np.eye(3), atol=1e-15)


def test_non_finite_state_stops_with_clear_error_and_keeps_log(tmp_path):
    """A plant made to diverge (segment springs far too stiff for the step: the explicit spring of the
    discrete plant is unstable, a case the scenario check refuses, here bypassed) ends with status
    diverged, the time in the message, and its finite log up to then. The limits do not stop it (with
    stop it is judged lost first: its attitude passes 45 deg before its state goes non-finite)."""
    import json

    from smors_drake.jobs.simulate import simulate_to_dir

    loaded = load_scenario(STEP, duration_s=2.0)
    loaded.params.soft_arm.segment2.bending_stiffness_Nm_per_rad = 1e5
    loaded.scenario.limits.stop = False
    out = tmp_path / "run"
    metrics = simulate_to_dir(loaded, out, console=False)
    assert metrics["status"] == "diverged"
    assert " t = " in metrics["error"]
    assert json.loads((out / "metrics.json").read_text())["status"] == "diverged"
    log = np.load(out / "log.npz")
    assert 0 < log["time_s"][-1] < 2.0 and np.all(np.isfinite(log["state"]))
    assert "run diverged" in (out / "run.log").read_text()


def test_forward_acceleration_range_against_a_linear_program(params, trim):
    """The closed-form interval of feasible a_x equals the LP max / min over (thrusts, a_x)."""
    from scipy.optimize import linprog

    from smors_drake.evaluation.actuation import forward_acceleration_range
    from smors_drake.model.reduced import N_BODY

    model = ReducedPccModel(params)
    r = params.rotor
    for pitch_deg, a_z in ((0.0, 0.0), (15.0, -2.94), (-23.5, -2.94), (30.0, 0.0)):
        lo, hi = forward_acceleration_range(model, trim.state.q_arms, np.radians(pitch_deg), a_z,
                                            r.thrust_min_N, r.thrust_max_N)
        # the model is left at the pitched state: G_b f - B_b[:, 0] a_x = B_b[:, 2] a_z + g_b
        B, g, G = model.mass_matrix(), model.gravity(), model.input_matrix()
        A_eq = np.hstack([G[:N_BODY, :6], -B[:N_BODY, [0]]])
        b_eq = B[:N_BODY, 2] * a_z + g[:N_BODY]
        bounds = [(r.thrust_min_N, r.thrust_max_N)] * 6 + [(None, None)]
        for sign, expected in ((1.0, lo), (-1.0, hi)):
            res = linprog(np.r_[np.zeros(6), sign], A_eq=A_eq, b_eq=b_eq, bounds=bounds, method="highs")
            assert res.status == 0
            assert res.x[6] == pytest.approx(expected, abs=1e-7)
    # hovering level, holding speed is feasible; nose up at the jump's take-off it is not
    lo, hi = forward_acceleration_range(model, trim.state.q_arms, 0.0, 0.0, r.thrust_min_N, r.thrust_max_N)
    assert lo < 0.0 < hi
    lo, hi = forward_acceleration_range(model, trim.state.q_arms, np.radians(-23.5), -2.94,
                                        r.thrust_min_N, r.thrust_max_N)
    assert hi < 0.0


def test_the_actuation_warnings_name_the_run_s_own_allocation():
    """A bounded allocation that plans within the limits of the vehicle it knows, on a weaker simulated one,
    is saturated by the actuators: the warning names that allocation and the model error (it used to name
    the pseudo-inverse whatever the run used); the main job's commands held at their limits say so with it."""
    from smors_drake.evaluation.metrics import run_metrics

    weak = run(load_scenario(STEP, duration_s=0.5, overrides=["controller.allocation=bounded",
                                                             "true_vehicle.rotor.thrust_max_N=4.5"]))
    (warning,) = run_metrics(weak)["warnings"]
    assert "outside the simulated vehicle's limits" in warning and "pseudoinverse" not in warning
    assert "(allocation: bounded; the controller knows another vehicle" in warning
    jump = run(load_scenario("diagrams/jump.yaml", duration_s=0.6))
    (warning,) = run_metrics(jump)["warnings"]
    assert "at their limits" in warning and "(allocation: bounded)" in warning and "tracking pays" in warning
