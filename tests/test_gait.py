"""The energy-saving gait: energy measures, impulse balance, tip-contact sensing, the contact law."""

import copy
import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from smors_drake.control.gains import ContactLaw, ControllerGains
from smors_drake.control.law import SmorsControlLaw, reduced_state_to_vector
from smors_drake.control.references import setpoint
from smors_drake.evaluation.energy import electrical_power_W, motor_constant_V_s_per_rad, power_series
from smors_drake.evaluation.metrics import run_metrics
from smors_drake.model.manifold import add_chord_reference
from smors_drake.model.plant import PlantSettings, build_plant
from smors_drake.model.reduced import ReducedState, augmented_positions, velocity_map
from smors_drake.model.trim import solve_hover_trim
from smors_drake.scenario import MULTIBODY_PLANT, load_scenario
from smors_drake.simulate import run
from smors_drake.systems.contact_sensor import (
    ContactSensorConfig,
    TipContactForces,
    TipContactSensor,
    tip_contact_forces,
)
from smors_drake.systems.rotors import hover_power_W

EFFICIENT = "diagrams/jump_efficient.yaml"


def test_three_energy_measures_against_closed_forms_for_constant_thrust(params):
    """Six rotors at a constant thrust f for T: 6 P(f) T under momentum theory, 6 f T of thrust impulse,
    6 V I T electrical with the DC motor's closed form."""
    f, T, h = 3.2, 2.0, 0.001
    thrust = np.full((round(T / h) + 1, 6), f)
    s = power_series(thrust, params)
    r = params.rotor
    area = math.pi * r.propeller_radius_m ** 2
    p_mt = f ** 1.5 / (r.figure_of_merit * math.sqrt(2 * r.air_density_kg_m3 * area))
    k = 60.0 / (2 * math.pi * r.motor_velocity_constant_rpm_per_V)
    current = r.drag_torque_ratio_m * f / k + r.motor_no_load_current_A
    p_el = (k * math.sqrt(f / r.thrust_coefficient_N_s2) + r.motor_resistance_ohm * current) * current
    n = len(thrust) - 1  # the last sample ends the run
    assert np.sum(s["power_W"][:n]) * h == pytest.approx(6 * p_mt * T, rel=1e-12)
    assert np.sum(s["thrust_sum_N"][:n]) * h == pytest.approx(6 * f * T, rel=1e-12)
    assert np.sum(s["electrical_power_W"][:n]) * h == pytest.approx(6 * p_el * T, rel=1e-12)
    assert motor_constant_V_s_per_rad(params) == pytest.approx(k)
    # the electrical model: at least the shaft power tau w plus the copper loss, and zero thrust draws I_0^2 R
    w = math.sqrt(f / r.thrust_coefficient_N_s2)
    assert p_el > r.drag_torque_ratio_m * f * w + r.motor_resistance_ohm * current ** 2 - 1e-12
    assert electrical_power_W(0.0, params) == pytest.approx(r.motor_resistance_ohm * r.motor_no_load_current_A ** 2)
    assert hover_power_W(f, params) == pytest.approx(p_mt)


@pytest.fixture(scope="module", params=[(), MULTIBODY_PLANT], ids=["reduced", "multibody"])
def efficient_run(request):
    """The energy-saving gait over its first two landings, on its reduced plant and on the MultibodyPlant."""
    loaded = load_scenario(EFFICIENT, duration_s=1.6, overrides=list(request.param))
    return run(loaded)


def test_rotor_and_ground_impulse_balance_the_momentum(efficient_run):
    """Rotors + ground - weight = change of the vehicle's vertical momentum, to 1% of the weight's impulse.

    The three sides are measured independently: the rotor force from the applied thrusts and the
    propeller axes of the closed-form kinematics, the ground force from the plant's contact output (the
    MultibodyPlant's generalized contact forces; the reduced plant's tip forces), the momentum from the
    logged plant state through the MultibodyPlant's own algorithm (internal forces, the PCC constraints
    and the tendons, cancel). On both plants.
    """
    r = efficient_run
    assert r.status == "ok", r.error
    m = run_metrics(r)
    plant = r.built.handles.plant
    ctx = plant.CreateDefaultContext()

    def momentum_z(x):
        plant.SetPositionsAndVelocities(ctx, x)
        return plant.CalcSpatialMomentumInWorldAboutPoint(ctx, np.zeros(3)).translational()[2]

    dp = momentum_z(r.states[-1]) - momentum_z(r.states[0])
    balance = m["rotor_vertical_impulse_Ns"] + m["ground_vertical_impulse_Ns"] - m["weight_impulse_Ns"]
    assert abs(balance - dp) < 1e-4 * m["weight_impulse_Ns"], (balance, dp)  # measured 2e-6
    assert m["ground_vertical_impulse_Ns"] > 0.1 * m["weight_impulse_Ns"]  # the legs did carry part of it
    flight, contact = m["rotor_vertical_impulse_flight_Ns"], m["rotor_vertical_impulse_contact_Ns"]
    assert flight + contact == pytest.approx(m["rotor_vertical_impulse_Ns"], rel=1e-12)


def test_contact_law_lets_the_legs_carry_the_landing(efficient_run):
    """In contact the rotors hold about the weight, not the ball's deceleration (w_b^2 times its
    compression, ~3.4 M g at the bottom), while the ground takes the landing (its force peaks well
    above the weight). Measured: median rotor force 0.87 M g (the allocation also compensates the
    bent arms' elastic forces on the hub), ground peak 2.2 M g."""
    r = efficient_run
    s = r.series
    assert s["contact_phase"].max() == 1.0 and s["contact_phase"].min() == 0.0
    weight = r.loaded.params.total_mass_kg() * r.loaded.scenario.plant.gravity_mps2
    full = s["contact_phase"] == 1.0
    assert full.sum() > 50
    rotor_z = s["rotor_force_N"][full, 2]
    assert 0.7 * weight < np.median(rotor_z) < 1.1 * weight and rotor_z.max() < 1.5 * weight
    assert s["ground_force_N"][full, 2].max() > 1.5 * weight
    # the bounded allocation keeps every command within its limits through the landings (issue #27, 11: an
    # out-of-limits check that ignored rotor 6 let 0.6% of the commands out, caught only by a tolerance)
    assert not s["command_outside_limits"].any()


def _drop_with_sensor(params, config, seed=0, duration=2.5):
    builder = DiagramBuilder()
    handles = build_plant(builder, params, settings=PlantSettings(time_step_s=0.002))
    from smors_drake.model.manifold import connect_generalized_forces

    connect_generalized_forces(builder, handles, [add_chord_reference(builder, handles).get_output_port()])
    sensor = builder.AddSystem(TipContactSensor(handles, config, seed))
    tips = builder.AddSystem(TipContactForces(handles))  # the MultibodyChain kind's tip_contact port
    builder.Connect(handles.plant.get_contact_results_output_port(), tips.get_input_port())
    builder.Connect(tips.GetOutputPort("tip_contact"), sensor.GetInputPort("tip_contact"))
    force_log = LogVectorOutput(sensor.GetOutputPort("tip_normal_force"), builder, publish_period=config.period_s)
    phase_log = LogVectorOutput(sensor.GetOutputPort("contact_phase"), builder, publish_period=config.period_s)
    diagram = builder.Build()
    ctx = diagram.CreateDefaultContext()
    pc = handles.plant.GetMyMutableContextFromRoot(ctx)
    state = ReducedState([0, 0, 0.3], [1, 0, 0, 0], params.per_segment("rest_curvature_rad"))
    handles.plant.SetPositions(pc, augmented_positions(handles, state))
    handles.plant.SetVelocities(pc, velocity_map(handles, state)[0] @ state.nu)
    Simulator(diagram, ctx).AdvanceTo(duration)
    f = force_log.FindLog(ctx)
    return handles, ctx, pc, f.sample_times(), f.data().T, phase_log.FindLog(ctx).data().T[:, 0]


def test_sensor_against_the_plant_contact_results(params):
    """At rest on its tips the three sensed forces are equal (3-fold symmetry), sum to the weight
    and to the plant's total ground force; in the air they are zero and the phase ramps as configured."""
    config = ContactSensorConfig(period_s=0.002, blend_time_s=0.02)
    handles, ctx, pc, t, forces, phase = _drop_with_sensor(params, config)
    plant = handles.plant
    weight = params.total_mass_kg() * PlantSettings().gravity_mps2
    np.testing.assert_allclose(forces[-1], forces[-1].mean(), rtol=1e-6)
    assert forces[-1].sum() == pytest.approx(weight, rel=2e-3)  # at rest, within the arms' last sway
    total = plant.get_generalized_contact_forces_output_port(handles.model_instance).Eval(pc)
    fv = handles.floating_joint.velocity_start()
    now = tip_contact_forces(plant.get_contact_results_output_port().Eval(pc), {
        gid: k for k, s in enumerate([s for s in handles.segments if s.j == 2])
        for gid in plant.GetCollisionGeometriesForBody(s.end_body)})[2:9:3]  # the z of each tip's force
    assert now.sum() == pytest.approx(total[fv + 5], rel=1e-9)  # the same plant, through another port
    assert np.all(forces[:10] == 0.0) and np.all(phase[:10] == 0.0)  # falling
    touch = int(np.flatnonzero(forces.max(axis=1) > config.force_on_N)[0])
    # after touch-down the phase rises by period / blend_time per sample (here 0.1), no jump
    np.testing.assert_allclose(np.diff(phase[touch:touch + 12])[:9], 0.1, atol=1e-12)
    assert phase[-1] == 1.0


def test_sensor_latency_and_noise(params):
    """Latency delays the sensed forces by whole periods; noise has the configured deviation and is
    reproducible with the seed."""
    base = _drop_with_sensor(params, ContactSensorConfig(), duration=1.0)[4]
    late = _drop_with_sensor(params, ContactSensorConfig(latency_s=0.01), duration=1.0)[4]
    np.testing.assert_allclose(late[5:], base[:-5], atol=0)  # 10 ms = 5 periods of 2 ms
    noisy = _drop_with_sensor(params, ContactSensorConfig(noise_std_N=0.5), seed=3, duration=1.0)[4]
    again = _drop_with_sensor(params, ContactSensorConfig(noise_std_N=0.5), seed=3, duration=1.0)[4]
    np.testing.assert_array_equal(noisy, again)
    residual = (noisy - base)[1:]
    assert np.std(residual) == pytest.approx(0.5, rel=0.1)  # ~1500 samples


def test_contact_law_at_zero_gains_is_gravity_compensation(params):
    """In full contact with every feedback and acceleration scale at zero and the rotors holding the whole
    weight, the law commands the hover trim whatever the tracking errors: both implementations."""
    trim = solve_hover_trim(params, [0, 0, 0.4], [1, 0, 0, 0])
    law = ContactLaw(enabled=True, hold_weight_fraction=1.0, position_feedback_scale=[0.0] * 3,
                     acceleration_scale=[0.0] * 3, attitude_feedback_scale=0.0)
    for arm_control in ("pfl", "impedance"):
        gains = ControllerGains(arm_control=arm_control)
        c = SmorsControlLaw(params, gains, tendon_hover_Nm=trim.u[6:], contact_law=law)
        rng = np.random.default_rng(1)
        for _ in range(3):  # far from the reference: errors of 0.5 m, 20 deg, a reference acceleration
            ref = setpoint(trim.state.p_WB + rng.normal(0, 0.3, 3), np.eye(3), trim.tip_depth_m)
            ref.a_d = rng.normal(0, 3.0, 3)
            x = reduced_state_to_vector(trim.state)
            np.testing.assert_allclose(c.evaluate(x, ref.to_vector(), phase=1.0), trim.u, atol=1e-9)
            np.testing.assert_allclose(c(trim.state, ref, 1.0), trim.u, atol=1e-9)
        # and half-way in, the command is half-way between the flight law's and the trim
        flight = c.evaluate(x, ref.to_vector(), phase=0.0)
        np.testing.assert_allclose(c.evaluate(x, ref.to_vector(), phase=0.5)[:6], 0.5 * (flight[:6] + trim.u[:6]),
                                   rtol=1e-9, atol=1e-9)


@pytest.mark.slow  # full 4 s jumps at h and h/4
def test_efficient_gait_meets_the_convergence_rule():
    """jump_efficient.yaml's default step (0.5 ms in two substeps on the reduced plant) passes the
    convergence rule against h/4 = 0.125 ms (evaluation.convergence, run by jobs.convergence: each metric
    within 5%, the energy within 2%; measured 1.6, 0.8, 1.2, 0.7, 1.1 and 0.2%)."""
    from smors_drake.jobs.convergence import against_quarter_step

    default = load_scenario(EFFICIENT)
    assert default.time_step_s == 0.0005 and default.scenario.plant.kind.name == "reduced"
    coarse, fine, failed = against_quarter_step(default)
    assert not failed, (failed, coarse, fine)


def test_metrics_do_not_depend_on_the_log_period():
    """Every integral and peak is taken at the plant step: logging every 0.1 s or every 1 ms gives the
    same numbers (the written logs only are thinner)."""
    a = load_scenario(EFFICIENT, duration_s=0.8)
    b = copy.deepcopy(a)
    b.scenario.log_period_s = 0.1
    ma, mb = run_metrics(run(a)), run_metrics(run(b))
    for key, value in ma.items():
        if key in ("wall_time_s", "realtime_factor", "log_period_s", "parameter_hash", "scenario_definition"):
            continue
        assert mb[key] == value, key


def test_second_vehicle_file_loads_and_lands():
    """diagrams/vehicles/second.yaml (the README's second vehicle) is what it says beside the keys it
    changes, and the efficient gait's first landing on it ends ok with the legs carrying weight:
    the gait is not tuned to the default vehicle only."""
    loaded = load_scenario(EFFICIENT, duration_s=0.8, overrides=["vehicle_file=vehicles/second.yaml"])
    p = loaded.params
    assert p.hub.mass_kg == 2.0 and p.rotor.tilt_rad == 0.436 and p.soft_arm.segment1.length_m == 0.28
    assert p.contact.static_friction == 0.2
    default = load_scenario(EFFICIENT).params
    assert p.rotor.thrust_max_N == default.rotor.thrust_max_N  # the keys it does not name stay the default's
    m = run_metrics(run(loaded))
    assert m["status"] == "ok", m["error"]
    assert m["ground_impulse_share"] > 0.15 and m["peak_position_error_m"] < 0.3  # measured 0.26 and 0.22 m


def test_landing_touch_order_groups_a_rocking_landing():
    """Contacts apart by less than LANDING_GAP_S are one landing (the vehicle rocks from its back arms onto its
    front one); a longer flight starts the next; simultaneous touches keep the arm order."""
    from smors_drake.evaluation.contact import LANDING_GAP_S, landing_touch_order

    dt = 0.001
    t = np.arange(0.0, 2.0, dt)
    masks = np.zeros((len(t), 3), bool)

    def touch(k, start, end):
        masks[(t >= start) & (t < end), k] = True

    touch(1, 0.30, 0.40)  # arm 3, then arm 5 a step later, then 40 ms in the air, then arm 1
    touch(2, 0.301, 0.40)
    touch(0, 0.44, 0.50)
    touch(0, 1.20, 1.30)  # the next landing, 0.7 s later: arms 1 and 5 at the same step
    touch(2, 1.20, 1.25)
    assert 0.04 < LANDING_GAP_S < 0.7
    assert landing_touch_order(t, masks) == [[3, 5, 1], [1, 5]]
    assert landing_touch_order(t, masks, gap_s=0.01) == [[3, 5], [1], [1, 5]]


def test_back_arms_first_follows_the_heading_not_the_arm_numbers():
    """The front arm is the one along the hub's horizontal velocity in the hub frame, so the same touch order
    is "back arms first" flying along +x (front arm 1) and not flying along -x rotated by 120 deg (front arm
    3 or 5); a landing on which a back arm never touched, or touched with the front one, does not count."""
    import math

    from smors_drake.evaluation.contact import back_arms_first, front_arm

    assert front_arm(0.0) == 1 and front_arm(math.radians(120)) == 3 and front_arm(math.radians(-120)) == 5
    assert front_arm(math.radians(100)) == 3  # the nearest arm, not an exact match
    order = {3: 10, 5: 12, 1: 40}
    assert back_arms_first(order, 0.0)
    assert not back_arms_first(order, math.radians(120))  # arm 3 is in front and touched first
    assert not back_arms_first({3: 10, 1: 40}, 0.0)  # arm 5 never touched
    assert back_arms_first({3: 10, 5: 12}, 0.0)  # the front arm never touched
    assert not back_arms_first({3: 10, 5: 12, 1: 12}, 0.0)  # front and back at the same step: not before it


def test_the_sensed_contact_lasts_while_any_tip_carries_load():
    """Issue #27, 11: the release condition is "every tip below force_off_N". A landing with one tip unloaded
    while two carry the weight stays in contact (a release on "any tip below" would end it), and the phase
    falls only once all three are unloaded."""
    import types

    config = ContactSensorConfig(period_s=0.002, force_on_N=2.0, force_off_N=0.5, blend_time_s=0.0)
    stub = types.SimpleNamespace(plant=types.SimpleNamespace(time_step=lambda: 0.002))
    sensor = TipContactSensor(stub, config)
    context = sensor.CreateDefaultContext()
    port = sensor.GetInputPort("tip_contact")
    simulator = Simulator(sensor, context)

    def phase_after(z_forces, t):
        contact = np.zeros(18)
        contact[2:9:3] = z_forces
        port.FixValue(context, contact)
        simulator.AdvanceTo(t)
        return sensor.GetOutputPort("contact_phase").Eval(context)[0]

    assert phase_after([0.0, 0.0, 0.0], 0.01) == 0.0
    assert phase_after([10.0, 10.0, 10.0], 0.02) == 1.0  # landed on all three
    assert phase_after([0.0, 13.0, 13.0], 0.04) == 1.0  # one tip lifts, two carry the weight: still landed
    # one tip lifts and the other two unload into the hysteresis band (between force_off_N and force_on_N,
    # as when the rotors carry most of the weight): still landed until every tip is below force_off_N
    assert phase_after([0.0, 1.5, 1.5], 0.06) == 1.0
    assert phase_after([0.3, 0.2, 0.4], 0.08) == 0.0  # every tip below force_off_N: in the air
