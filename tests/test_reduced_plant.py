"""The reduced-coordinate plant against independent references: the exact reduced dynamics, the
pressure integral of the hydroelastic sphere, Drake's meshed hydroelastic contact, and statics."""


from pathlib import Path

import numpy as np
import pytest
from helpers import integrate_reduced, random_state, undamped
from pydrake.multibody.tree import BodyIndex
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from smors_drake.compiled.step import reduced_plant_step, sphere_plane_force_N
from smors_drake.compiled.vehicle import compiled_vehicle
from smors_drake.control.law import reduced_state_to_vector
from smors_drake.layout import REDUCED_STATE
from smors_drake.model.reduced import ReducedPccModel, ReducedState
from smors_drake.model.reduced_plant import ReducedPlant
from smors_drake.params import STANDARD_GRAVITY_MPS2

U = np.array([4.0, 3.0, 2.0, 3.5, 2.5, 3.0, 0.8, -0.5, 1.2])  # N x 6, N m x 3 (as test_plant_vs_reduced)
T_COMPARE = 0.01
ON_REDUCED = "plant.kind=!ReducedCoordinates {}"  # --set: a scenario on the reduced-coordinate plant


def _run_kernel(params, x, u, h, T, gravity=STANDARD_GRAVITY_MPS2):
    ints, floats, tips, contact = compiled_vehicle(params, gravity, 1e-4)
    for _ in range(round(T / h)):
        x, forces, _, converged, _ = reduced_plant_step(ints, floats, tips, contact, x, u, h)
        assert converged
    return x, forces


def test_sphere_force_is_the_pressure_integral(params):
    """The closed form against a numerical integral of p = E (1 - r/R) over the contact disc."""
    from scipy.integrate import quad

    R, E = params.soft_arm.tip_radius_m, params.contact.tip_hydroelastic_modulus_Pa
    for depth in (1e-4, 1e-3, 4e-3, 0.5 * R):
        c = R - depth
        a = np.sqrt(R**2 - c**2)
        integral, _ = quad(lambda rho, c=c: E * (1 - np.hypot(rho, c) / R) * 2 * np.pi * rho, 0, a,
                           epsabs=0, epsrel=1e-12)
        assert sphere_plane_force_N(depth, R, E) == pytest.approx(integral, rel=1e-9)
    assert sphere_plane_force_N(-1e-3, R, E) == 0.0


def test_sphere_force_matches_drakes_meshed_hydroelastic_contact(params):
    """The same compliant sphere on a tetrahedral mesh (Drake's hydroelastic contact) at the depths of a
    landing: the closed form is the mesh's limit, so the finest mesh is closest."""
    from pydrake.geometry import (
        AddCompliantHydroelasticProperties,
        AddRigidHydroelasticProperties,
        HalfSpace,
        ProximityProperties,
        Sphere,
    )
    from pydrake.math import RigidTransform
    from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
    from pydrake.multibody.tree import SpatialInertia

    R, E = params.soft_arm.tip_radius_m, params.contact.tip_hydroelastic_modulus_Pa

    def meshed_force(depth, resolution):
        builder = DiagramBuilder()
        plant, _ = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.0, contact_model="hydroelastic"), builder)
        ground = ProximityProperties()
        AddRigidHydroelasticProperties(ground)
        plant.RegisterCollisionGeometry(plant.world_body(), RigidTransform(), HalfSpace(), "ground", ground)
        body = plant.AddRigidBody("pad", SpatialInertia.SolidSphereWithMass(0.01, R))
        pad = ProximityProperties()
        AddCompliantHydroelasticProperties(resolution, E, pad)
        plant.RegisterCollisionGeometry(body, RigidTransform(), Sphere(R), "pad", pad)
        plant.Finalize()
        diagram = builder.Build()
        context = diagram.CreateDefaultContext()
        pc = plant.GetMyMutableContextFromRoot(context)
        plant.SetFreeBodyPose(pc, body, RigidTransform([0.0, 0.0, R - depth]))
        results = plant.get_contact_results_output_port().Eval(pc)
        assert results.num_hydroelastic_contacts() == 1
        return abs(results.hydroelastic_contact_info(0).F_Ac_W().translational()[2])

    for depth in (2e-3, 5e-3):  # m: resting and landing depths
        exact = sphere_plane_force_N(depth, R, E)
        # measured: 0.66, 0.91, 0.976 of the limit at R/2, R/4 (the default 3.75 mm), R/8 at 2 mm;
        # 0.84, 0.955, 0.989 at 5 mm
        ratios = [meshed_force(depth, res) / exact for res in (R / 2, R / 4, R / 8)]
        assert ratios[0] < ratios[1] < ratios[2] < 1.0, ratios  # the meshed field converges from below
        assert ratios[2] > 0.97, ratios


def test_converges_to_the_exact_reduced_dynamics(params):
    """Off the ground, the plant is the reduced model stepped by semi-implicit Euler: after 10 ms of
    actuated motion its velocities approach the exact (DOP853) ones at first order. Read at t - h/2, as
    the MultibodyPlant's in test_plant_vs_reduced, its velocities are within 5% at the jump's 0.5 ms
    step, with no chord constraint to lag.

    Measured: at T 11.3% (0.5 ms) and 3.1% (0.125 ms); read at t - h/2 1.9% and 0.19% (the
    MultibodyPlant: 2.0% at 0.5 ms); curvatures 5.7e-3 and 1.5e-3 rad of a 0.63 rad change."""
    rng = np.random.default_rng(2)
    state = random_state(rng, q_scale=0.3, v_scale=0.5)
    state.q_arms = state.q_arms + 0.5
    state.p_WB = np.array([0.0, 0.0, 5.0])  # far above the ground
    model = ReducedPccModel(params)
    nu_T, q_T = integrate_reduced(model, state, U, T_COMPARE)
    change = np.abs(nu_T - state.nu).max()
    errors, q_errors = [], []
    for h in (5e-4, 1.25e-4):
        x, _ = _run_kernel(params, reduced_state_to_vector(state), U, h, T_COMPARE)
        errors.append(np.abs(x[REDUCED_STATE.start("v_WB"):] - nu_T).max() / change)
        q_errors.append(np.abs(REDUCED_STATE.get(x, "q_arms") - q_T).max())
    assert errors[0] / errors[1] > 3.0, errors  # first order: 4
    assert q_errors[0] / q_errors[1] > 3.0, q_errors
    assert q_errors[0] < 1e-2, q_errors
    nu_half, _ = integrate_reduced(model, state, U, T_COMPARE - 5e-4 / 2)
    x, _ = _run_kernel(params, reduced_state_to_vector(state), U, 5e-4, T_COMPARE)
    staggered = np.abs(x[REDUCED_STATE.start("v_WB"):] - nu_half).max() / change
    assert staggered < 0.05, staggered


def test_passive_undamped_flight_keeps_its_energy(params):
    """No gravity, damping, input or contact, the arms swinging +-0.3 rad about their rest shape: T + V
    (Drake's multibody algorithms, ``ReducedPccModel``) stays within 10% at h = 0.5 ms, and both its
    oscillation and its slow drift shrink with h.

    Measured over 2 s, every step: within 8.5% at h = 0.5 ms (the staggered velocities of semi-implicit
    Euler read as end-of-step velocities, at the 110 Hz arm mode's omega h = 0.35), 5.2% at 0.25 ms,
    2.9% at 0.125 ms; the mean of the last half second is 3.1%, 2.1% and 1.2% below that of the first
    (a numerical dissipation of semi-implicit Euler with configuration-dependent inertia). The
    velocity-product terms are explicit, as in Drake's discrete plant: flapping of +-0.8 rad at hundreds
    of rad/s gains energy at O(h^2), far from anything the jump does."""
    p = undamped(params)
    model = ReducedPccModel(p, gravity_mps2=0.0)
    rng = np.random.default_rng(5)
    state = random_state(rng, q_scale=0.3, v_scale=0.0)
    state.q_arms = state.q_arms + np.array(p.per_segment("rest_curvature_rad"))
    state.nu[:6] = 0.2 * rng.normal(size=6)  # the hub moves and turns too
    state.p_WB = np.array([0.0, 0.0, 5.0])
    ints, floats, tips, contact = compiled_vehicle(p, 0.0, 1e-4)

    def energy(x):
        model.set_state(ReducedState(x[0:3], x[3:7], x[7:13], x[13:25]))
        return model.kinetic_energy() + model.elastic_energy()

    spreads, drifts = [], []
    for h in (5e-4, 2.5e-4, 1.25e-4):
        x = reduced_state_to_vector(state)
        E0 = energy(x)
        trace = []
        for _ in range(round(2.0 / h)):
            x, _, _, _, _ = reduced_plant_step(ints, floats, tips, contact, x, np.zeros(9), h)
            trace.append(energy(x) / E0 - 1)
        trace = np.array(trace)
        quarter = len(trace) // 4
        spreads.append(np.abs(trace).max())
        drifts.append(abs(trace[-quarter:].mean() - trace[:quarter].mean()))
    assert spreads[0] < 0.1 and drifts[0] < 0.05, (spreads, drifts)
    assert spreads[1] / spreads[2] > 1.6 and drifts[1] / drifts[2] > 1.4, (spreads, drifts)


def test_resting_vehicle_carries_its_weight_on_the_tips(params):
    """A passive drop settles with the normal forces summing to m g, each tip at the depth where the
    sphere's force equals its share, and no drift of the hub."""
    from smors_drake.diagram import initial_reduced_state
    from smors_drake.model.plant import PlantSettings, build_plant
    from smors_drake.scenario import load_scenario

    loaded = load_scenario("diagrams/drop.yaml")
    h = 5e-4
    builder = DiagramBuilder()
    handles = build_plant(DiagramBuilder(), params, settings=PlantSettings(time_step_s=h))
    plant = builder.AddSystem(ReducedPlant(params, handles, h, STANDARD_GRAVITY_MPS2))
    zero = builder.AddSystem(ConstantVectorSource(np.zeros(9)))
    builder.Connect(zero.get_output_port(), plant.GetInputPort("u"))
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    pc = plant.GetMyMutableContextFromRoot(context)
    plant.set_reduced_state(pc, reduced_state_to_vector(initial_reduced_state(loaded)))
    simulator = Simulator(diagram, context)
    simulator.AdvanceTo(2.0)
    p_before = plant.GetOutputPort("reduced_state").Eval(pc)[:3].copy()
    simulator.AdvanceTo(3.0)
    contact = plant.GetOutputPort("tip_contact").Eval(pc)
    forces = contact[:9].reshape(3, 3)
    mass = params.total_mass_kg()  # the parameter file's hand sum (tests/test_plant.py checks the plant against it)
    # the symmetric vehicle: each tip carries a third of the weight
    np.testing.assert_allclose(forces[:, 2], mass * STANDARD_GRAVITY_MPS2 / 3, rtol=1e-4)
    x = plant.GetOutputPort("reduced_state").Eval(pc)
    assert np.abs(x[REDUCED_STATE.start("v_WB"):]).max() < 1e-3
    # m over the last second: at rest but for the creep of regularised friction, ~v_s f_t / (mu F_n) ~ 1e-5 m/s
    assert np.abs(x[:3] - p_before).max() < 5e-5
    from smors_drake.compiled.dynamics import body_kinematics

    ints, floats, tips, _ = compiled_vehicle(params, STANDARD_GRAVITY_MPS2, 1e-4)
    _, _, _, p_tip, _, _ = body_kinematics(ints, floats, x, tips)
    R, E = params.soft_arm.tip_radius_m, params.contact.tip_hydroelastic_modulus_Pa
    for k in range(3):
        assert forces[k, 2] == pytest.approx(sphere_plane_force_N(R - p_tip[k, 2], R, E), rel=1e-3)
        np.testing.assert_allclose(contact[9 + 3 * k:12 + 3 * k], [p_tip[k, 0], p_tip[k, 1], 0.0], atol=1e-4)


def _sliding_contact_state(params):
    """A state with all three tips 2-4 mm deep, the hub moving and turning, the arms bending."""
    from smors_drake.diagram import initial_reduced_state
    from smors_drake.scenario import load_scenario

    state = initial_reduced_state(load_scenario("diagrams/drop.yaml"))
    x = reduced_state_to_vector(state)
    rng = np.random.default_rng(3)
    x[REDUCED_STATE.start("v_WB"):] = np.concatenate([[0.3, -0.2, -0.4], [0.5, -0.3, 0.8], rng.normal(size=6)])
    ints, floats, tips, contact = compiled_vehicle(params, STANDARD_GRAVITY_MPS2, 1e-4)
    from smors_drake.compiled.dynamics import body_kinematics

    x[2] -= body_kinematics(ints, floats, x, tips)[3][:, 2].min() - contact[0] + 0.003  # deepest tip 3 mm in
    return x, (ints, floats, tips, contact)


def test_residual_jacobian_is_its_derivative(params):
    """The Newton matrix against central differences of the residual, with the tips in contact and
    sliding (an inconsistent term, e.g. an approximate friction or depth derivative, shows here even
    where the solution still converges)."""
    from smors_drake.compiled.dynamics import body_kinematics, unpack_tree
    from smors_drake.compiled.step import step_residual

    x, (ints, floats, tips, contact) = _sliding_contact_state(params)
    h = 5e-4
    B, hh, G, p_tip, Jv, Jw = body_kinematics(ints, floats, x, tips)
    depth0 = contact[0] - p_tip[:, 2]
    assert (depth0 > 1e-3).all()
    nu0 = x[REDUCED_STATE.start("v_WB"):].copy()
    rhs = G @ U - hh
    damping = unpack_tree(ints, floats)[20]
    forces, jac = np.zeros((3, 3)), np.empty((12, 12))
    nu = nu0 + 0.01 * np.random.default_rng(4).normal(size=12)
    step_residual(nu, nu0, B, rhs, damping, h, p_tip, Jv, Jw, depth0, contact, forces, jac)
    assert np.linalg.norm(forces[:, :2], axis=1).min() > 0.1  # N: friction acts
    numeric = np.empty((12, 12))
    eps = 1e-7
    for k in range(12):
        d = np.zeros(12)
        d[k] = eps
        rp = step_residual(nu + d, nu0, B, rhs, damping, h, p_tip, Jv, Jw, depth0, contact, np.zeros((3, 3)),
                       np.empty((12, 12)))
        rm = step_residual(nu - d, nu0, B, rhs, damping, h, p_tip, Jv, Jw, depth0, contact, np.zeros((3, 3)),
                       np.empty((12, 12)))
        numeric[:, k] = (rp - rm) / (2 * eps)
    np.testing.assert_allclose(jac, numeric, rtol=0, atol=1e-6 * np.abs(jac).max())


def test_contact_force_law_and_where_it_acts(params):
    """Each tip's force: the sphere's elastic force at the end-of-step depth, times Hunt-Crossley's
    (1 - d v_z), at the disc's centre below the sphere; friction mu F_n against the velocity of that
    point (computed here from the hub and arm rates by a cross product), not of the sphere's centre."""
    from smors_drake.compiled.dynamics import body_kinematics

    x, (ints, floats, tips, contact) = _sliding_contact_state(params)
    R, E, d, mu, v_s = contact
    h = 5e-4
    x_next, forces, _, converged, _ = reduced_plant_step(ints, floats, tips, contact, x, U, h)
    assert converged
    nu = x_next[REDUCED_STATE.start("v_WB"):]
    _, _, _, p_tip, Jv, Jw = body_kinematics(ints, floats, x, tips)  # contact is linearised at the step start
    for k in range(3):
        v_centre, w = Jv[k] @ nu, Jw[k] @ nu
        v_point = v_centre + np.cross(w, [0.0, 0.0, -p_tip[k, 2]])
        depth = R - p_tip[k, 2] - h * v_point[2]
        f_n = sphere_plane_force_N(depth, R, E) * (1 - d * v_point[2])
        assert forces[k, 2] == pytest.approx(f_n, rel=1e-9)
        slip = v_point[:2]
        np.testing.assert_allclose(forces[k, :2], -mu * f_n * slip / np.sqrt(slip @ slip + v_s**2), rtol=1e-9)
        # the sphere's centre moves differently from its contact point here (the tips roll and turn)
        assert np.linalg.norm(v_centre[:2] - slip) > 0.05 * np.linalg.norm(slip)


def test_plant_state_output_is_the_manifold_map(params):
    """The plant's ``plant_state`` output (compiled) against ``augmented_positions`` / ``velocity_map`` (the
    Python PCC kinematics), through q = 0 where the sinc series takes over."""
    from smors_drake.model.plant import PlantSettings, build_plant
    from smors_drake.model.reduced import augmented_positions, velocity_map

    handles = build_plant(DiagramBuilder(), params, settings=PlantSettings())
    system = ReducedPlant(params, handles, 5e-4, STANDARD_GRAVITY_MPS2)
    context = system.CreateDefaultContext()
    rng = np.random.default_rng(7)
    for k in range(6):
        state = random_state(rng, special=[0.0, 1e-7, -0.4, 1.1, 2.0, -2.5] if k == 0 else None)
        system.set_reduced_state(context, reduced_state_to_vector(state))
        J, _ = velocity_map(handles, state)
        expected = np.concatenate([augmented_positions(handles, state), J @ state.nu])
        np.testing.assert_allclose(system.GetOutputPort("plant_state").Eval(context), expected, rtol=0, atol=1e-14)


def test_hover_trim_is_an_equilibrium_of_the_reduced_plant(params):
    """The hover trim (``model.trim``, solved on the Drake-evaluated reduced model) held by its own inputs:
    the plant does not move (a wrong G, h or update would)."""
    from smors_drake.model.trim import solve_hover_trim

    trim = solve_hover_trim(params, [0.0, 0.0, 1.0], [1.0, 0.0, 0.0, 0.0])
    x0 = reduced_state_to_vector(trim.state)
    x, forces = _run_kernel(params, x0, trim.u, 5e-4, 1.0)
    assert np.abs(forces).max() == 0.0  # 1 m up: no contact
    np.testing.assert_allclose(x[:3], x0[:3], atol=1e-9)  # m after 1 s
    np.testing.assert_allclose(x[7:13], x0[7:13], atol=1e-9)  # rad
    assert np.abs(x[REDUCED_STATE.start("v_WB"):]).max() < 1e-9


def test_a_gust_on_the_hub_gives_the_vehicle_its_impulse():
    """The passive vehicle in the air, tilted, with a 1 - cosine gust on the hub that has a vertical part:
    the vehicle's momentum (from the logged plant state, through the MultibodyPlant's own momentum)
    changes by the gust's impulse F T / 2 plus the weight's, on the reduced plant (its ``hub_force_W``
    input) and on the MultibodyPlant (a spatial force), and the two plants' states agree. A force taken
    in the hub's frame instead of the world's would miss both. Measured: within 8.5e-8 N s of the impulses;
    hub positions 1.2e-8 m apart after 0.5 s."""
    from smors_drake.scenario import MULTIBODY_PLANT, load_scenario
    from smors_drake.simulate import run

    force = np.array([3.0, -2.0, 4.0])  # N, in W
    common = ["initial.hub_position_m=[0.0, 0.0, 5.0]", "initial.hub_rpy_deg=[30.0, 20.0, 40.0]",
              "plant.time_step_s=0.0005", f"wind_gust.force_N={force.tolist()}", "wind_gust.start_s=0.05",
              "wind_gust.duration_s=0.3"]
    runs = {kind: run(load_scenario("diagrams/drop.yaml", duration_s=0.5, overrides=common + plant))
            for kind, plant in (("reduced", [ON_REDUCED]), ("multibody", list(MULTIBODY_PLANT)))}
    for kind, r in runs.items():
        assert r.status == "ok", (kind, r.error)
        handles = r.built.handles
        ctx = handles.plant.CreateDefaultContext()

        def momentum(x, plant=handles.plant, ctx=ctx):
            plant.SetPositionsAndVelocities(ctx, x)
            return plant.CalcSpatialMomentumInWorldAboutPoint(ctx, np.zeros(3)).translational()

        weight = r.loaded.params.total_mass_kg() * r.loaded.scenario.plant.gravity_mps2
        expected = force * 0.3 / 2 + np.array([0.0, 0.0, -weight * r.sim_time_s])
        np.testing.assert_allclose(momentum(r.states[-1]) - momentum(r.states[0]), expected, atol=2e-6)
    reduced, multibody = runs["reduced"].states[-1], runs["multibody"].states[-1]
    assert reduced[4] > 0.01  # m: the hub moved with it (x of p_WB)
    np.testing.assert_allclose(reduced[4:7], multibody[4:7], atol=1e-6)


def test_its_scene_graph_draws_the_state_it_simulates():
    """On the reduced plant the diagram holds the vehicle's SceneGraph with its poses from the plant_state
    output, so live Meshcat draws it: after 0.3 s of the main job (landed), every body's geometry sits where
    the MultibodyPlant's kinematics of that state put the body (1e-12 m)."""
    from pydrake.geometry import Role
    from pydrake.systems.analysis import Simulator

    from smors_drake.diagram import build_diagram, initial_reduced_state, set_initial_state
    from smors_drake.scenario import load_scenario

    loaded = load_scenario("diagrams/jump.yaml", duration_s=0.3)
    loaded.scenario.meshcat = True
    built = build_diagram(loaded)
    assert built.systems["meshcat"].web_url().startswith("http://localhost")
    context = built.diagram.CreateDefaultContext()
    set_initial_state(built, context, initial_reduced_state(loaded, built.trim))
    Simulator(built.diagram, context).AdvanceTo(0.3)
    handles = built.handles
    scene_graph = handles.scene_graph
    query = scene_graph.get_query_output_port().Eval(scene_graph.GetMyContextFromRoot(context))
    x = built.plant.system.GetOutputPort("plant_state").Eval(built.plant.system.GetMyContextFromRoot(context))
    assert x[6] < 0.3  # m: the hub has come down from its 0.38 m release
    plant_context = handles.plant.CreateDefaultContext()
    handles.plant.SetPositionsAndVelocities(plant_context, x)
    inspector = query.inspector()
    checked = 0
    for body_index in range(handles.plant.num_bodies()):
        body = handles.plant.get_body(BodyIndex(body_index))
        for geometry in handles.plant.GetCollisionGeometriesForBody(body):
            X_WG = query.GetPoseInWorld(geometry)
            X_WB = handles.plant.EvalBodyPoseInWorld(plant_context, body)
            X_BG = inspector.GetPoseInFrame(geometry)
            np.testing.assert_allclose(X_WG.GetAsMatrix4(), (X_WB @ X_BG).GetAsMatrix4(), atol=1e-12)
            checked += 1
    assert checked >= 10 and inspector.NumGeometriesWithRole(Role.kIllustration) > 0
    # and the tips are drawn where the reduced plant's own kinematics (the compiled tree, not the
    # MultibodyPlant's state map) put the spheres whose contact it computes
    from smors_drake.compiled.dynamics import body_kinematics

    ints, floats, tips, _ = built.plant.system._vehicle
    x_reduced = built.plant.system.GetOutputPort("reduced_state").Eval(
        built.plant.system.GetMyContextFromRoot(context))
    centres = body_kinematics(ints, floats, np.array(x_reduced), tips)[3]
    drawn = {inspector.GetName(g).rsplit("::", 1)[-1]: query.GetPoseInWorld(g).translation()
             for g in inspector.GetAllGeometryIds(Role.kProximity)}
    for k, arm in enumerate((1, 3, 5)):
        np.testing.assert_allclose(drawn[f"tip{arm}_collision"], centres[k], atol=1e-12)


@pytest.mark.parametrize("override", [["limits.stop=false"], ["limits.ground_strike=false"]])
def test_reduced_plant_kind_refuses_what_it_does_not_model(override):
    """What the reduced plant does not model is refused in one line naming the file, the key and the kind,
    before anything runs (the hub and discs are not in contact, so a run must stop at a ground strike)."""
    from smors_drake.scenario import MULTIBODY_PLANT, load_scenario
    from smors_drake.yaml_io import ParameterError

    assert load_scenario("diagrams/jump.yaml").scenario.plant.kind.name == "reduced"  # the main job's plant
    with pytest.raises(ParameterError, match="'limits.stop'") as error:
        load_scenario("diagrams/jump.yaml", overrides=override)
    message = str(error.value)
    assert "plant.kind: !ReducedCoordinates" in message and "diagrams/jump.yaml" in message
    assert "\n" not in message.strip()
    load_scenario("diagrams/jump.yaml", overrides=[*MULTIBODY_PLANT, *override])  # the MultibodyPlant takes it


def test_a_key_of_the_other_plant_kind_does_not_exist():
    """The MultibodyPlant's own keys are not keys of the reduced plant's section, and the reduced plant's
    substeps not of the MultibodyPlant's: unknown keys, named with the kind's allowed keys."""
    from smors_drake.scenario import MULTIBODY_PLANT, load_scenario
    from smors_drake.yaml_io import ParameterError

    with pytest.raises(ParameterError, match="unknown key 'plant.kind.body_ground_contact'; allowed here: substeps"):
        load_scenario("diagrams/jump.yaml", overrides=["plant.kind.body_ground_contact=always"])
    with pytest.raises(ParameterError, match="unknown key 'plant.kind.substeps'; allowed here: contact_model"):
        load_scenario("diagrams/drop.yaml", overrides=["plant.kind.substeps=2"])
    on_multibody = load_scenario("diagrams/jump.yaml",
                                 overrides=[*MULTIBODY_PLANT, "plant.kind.body_ground_contact=always"])
    assert on_multibody.scenario.plant.kind.body_ground_contact == "always"
    assert on_multibody.scenario.plant.integration_step_s == 0.0005  # no substeps on the MultibodyPlant
    assert load_scenario("diagrams/jump.yaml").scenario.plant.integration_step_s == 0.00025


def test_substeps_are_steps_of_a_fraction_of_h(params):
    """``plant_step`` with n substeps is n kernel steps of h / n with the inputs held (bit-equal), and its
    tip forces are their mean (the impulse over h divided by h)."""
    from smors_drake.compiled.step import plant_state_index, plant_step
    from smors_drake.model.plant import PlantSettings, build_plant

    x, (ints, floats, tips, contact) = _sliding_contact_state(params)
    handles = build_plant(DiagramBuilder(), params, settings=PlantSettings())
    index, lengths = plant_state_index(handles), np.asarray(handles.segment_lengths, float)
    h = 5e-4
    x_sub, tip_contact, plant_x, _, converged = plant_step(ints, floats, tips, contact, index, lengths, x, U, h, 2)
    assert converged
    x_half, f1, _, _, _ = reduced_plant_step(ints, floats, tips, contact, x, U, h / 2)
    x_two, f2, _, _, _ = reduced_plant_step(ints, floats, tips, contact, x_half, U, h / 2)
    np.testing.assert_array_equal(x_sub, x_two)
    np.testing.assert_allclose(tip_contact[:9], (0.5 * (f1 + f2)).ravel(), rtol=1e-15)
    assert np.abs(f1 - f2).max() > 0.01  # N: the two substeps' forces differ, so the mean is tested
    one, *_ = plant_step(ints, floats, tips, contact, index, lengths, x, U, h, 1)
    assert np.abs(one - x_sub).max() > 1e-9  # and the substeps change the step


@pytest.mark.parametrize("override, written", [
    ("plant.kind=reduced", "!ReducedCoordinates {substeps: N}"),
    ("plant.kind=multibody", "!MultibodyChain {}"),
    ("plant.reduced_substeps=2", "!ReducedCoordinates {substeps: N}"),
    ("plant.contact_model=point", "!MultibodyChain {contact_model: ...}"),
    ("plant.body_ground_contact=always", "!MultibodyChain {body_ground_contact: ...}"),
])
def test_the_earlier_plant_keys_say_what_to_write_instead(tmp_path, override, written):
    """The plant kind was a string (``kind: reduced``, ``reduced_substeps``, the chain's keys beside them):
    on the command line and in a file, one line that says what to write instead."""
    from smors_drake.scenario import load_scenario
    from smors_drake.yaml_io import ParameterError

    with pytest.raises(ParameterError) as error:
        load_scenario("diagrams/drop.yaml", overrides=[override])
    assert written in str(error.value) and "\n" not in str(error.value)
    key, value = override.split("=")
    old = tmp_path / "old.yaml"
    old.write_text(f"base_scenario: {Path('diagrams/drop.yaml').resolve()}\nplant: {{{key.split('.')[1]}: {value}}}\n")
    with pytest.raises(ParameterError) as error:
        load_scenario(old)
    assert written in str(error.value) and str(old) in str(error.value)
    with pytest.raises(ParameterError, match="unknown kind !Bogus; allowed: !MultibodyChain, !ReducedCoordinates"):
        load_scenario("diagrams/drop.yaml", overrides=["plant.kind=!Bogus {}"])
    with pytest.raises(ParameterError, match="expected a tagged section .!MultibodyChain, !ReducedCoordinates"):
        load_scenario("diagrams/drop.yaml", overrides=["plant.kind=MultibodyChain"])  # the tag's ! forgotten


@pytest.mark.parametrize("override, key", [("plant.kind={}", "plant.kind"), ("plant.kind={substeps: 3}", "plant.kind"),
                                           ("plant={kind: {}}", "plant.kind")])
def test_an_untagged_kind_on_the_command_line_is_refused(override, key):
    """Untagged, Drake's loader would read the section as the first kind's defaults: the reduced main job
    would silently run on the MultibodyPlant."""
    from smors_drake.scenario import load_scenario
    from smors_drake.yaml_io import ParameterError

    with pytest.raises(ParameterError, match=f"key '{key}' must name its kind .a tag such as !ReducedCoordinates"):
        load_scenario("diagrams/jump.yaml", overrides=[override])
    assert load_scenario("diagrams/jump.yaml", overrides=["plant.kind.substeps=3"]).scenario.plant.kind.substeps == 3


def test_a_hard_impact_is_retried_in_finer_substeps_and_judged():
    """A 3 m drop at 2 ms: the landing step does not converge at 2 ms (the tip travels a pad radius per
    step), is retried in finer substeps, and the run ends as the MultibodyPlant's does, with a ground
    strike at ~0.775 s, not a divergence."""
    from smors_drake.diagram import build_diagram
    from smors_drake.scenario import load_scenario
    from smors_drake.simulate import run

    loaded = load_scenario("diagrams/drop.yaml", overrides=[ON_REDUCED, "initial.hub_position_m=[0, 0, 3]"])
    built = build_diagram(loaded)
    result = run(loaded, built)
    assert result.status == "ground_strike", (result.status, result.error)
    assert 0.76 < result.failure_time_s < 0.79
    assert built.plant.system.retried_steps > 0
