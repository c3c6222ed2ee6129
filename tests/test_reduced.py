"""Reduced PCC dynamics against the plant it is projected from and against physics."""


import numpy as np
import pytest
from helpers import kkt_accelerations, pcc_constraints, random_state, undamped
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.tree import MultibodyForces

from smors_drake import pcc
from smors_drake.model.reduced import N_BODY, ReducedPccModel, ReducedState, configuration_rate


@pytest.fixture(scope="module")
def model(params):
    return ReducedPccModel(params)


def _states(n=8, seed=0):
    rng = np.random.default_rng(seed)
    states = [random_state(rng, q_scale=2.5) for _ in range(n)]
    states.append(random_state(rng, special=[0.0, 1e-6, -1e-6, 0.0, 0.3, -0.3]))
    return states


def test_mass_matrix_symmetric_positive_definite(model):
    for st in _states():
        model.set_state(st)
        B = model.mass_matrix()
        np.testing.assert_allclose(B, B.T, atol=1e-15)
        eig = np.linalg.eigvalsh(B)
        assert eig.min() > 0, eig
        # Arms couple only through the hub: zero arm-arm blocks (paper, B_q structure).
        for a in range(3):
            for b in range(3):
                if a != b:
                    blk = B[N_BODY + 2 * a : N_BODY + 2 * a + 2, N_BODY + 2 * b : N_BODY + 2 * b + 2]
                    np.testing.assert_array_equal(blk, 0.0)


def test_translational_block_is_total_mass(model, params):
    model.set_state(_states()[0])
    np.testing.assert_allclose(model.mass_matrix()[:3, :3], params.total_mass_kg() * np.eye(3), rtol=1e-14)


def _advance(state: ReducedState, dt: float) -> ReducedState:
    """Configuration moved by dt along nu (first order; the quaternion renormalised)."""
    dp, dquat, dq = configuration_rate(state)
    quat = state.quat_WB + dt * dquat
    return ReducedState(state.p_WB + dt * dp, quat / np.linalg.norm(quat), state.q_arms + dt * dq, state.nu)


def test_bdot_minus_2c_quadratic_form_vanishes(model):
    """nu^T (dB/dt - 2 C) nu = 0 at random states.

    Drake provides the bias vector C_q nu, not a matrix C_q, so this is the part
    of the skew-symmetry of dB/dt - 2 C_q that C_q nu determines (it is what
    makes the energy balance exact). dB/dt by central differences along nu
    (step 1e-6 s: error ~1e-11 relative), so the tolerance is 1e-8 relative.
    """
    for st in _states():
        h = 1e-6
        model.set_state(_advance(st, h))
        Bp = model.mass_matrix()
        model.set_state(_advance(st, -h))
        Bm = model.mass_matrix()
        Bdot = (Bp - Bm) / (2 * h)
        model.set_state(st)
        nu = st.nu
        lhs = nu @ Bdot @ nu
        rhs = 2 * nu @ model.coriolis()
        assert abs(lhs - rhs) <= 1e-8 * max(1.0, abs(lhs)), (lhs, rhs)


def test_elastic_and_damping_match_plant_force_elements(model, params):
    """K (q - q0) and D qdot equal the plant's RevoluteSprings and joint damping projected by J^T."""
    plant, ctx = model.plant, model.context
    for st in _states(4, seed=3):
        model.set_state(st)
        forces = MultibodyForces(plant)
        plant.CalcForceElementsContribution(ctx, forces)
        # force elements = gravity + springs (+ joint damping); take gravity out
        tau = plant.CalcGeneralizedForces(ctx, forces) - plant.CalcGravityGeneralizedForces(ctx)
        proj = -model.J.T @ tau
        np.testing.assert_allclose(proj[N_BODY:], (model.elastic() + model.dissipation())[N_BODY:], atol=1e-12)
        np.testing.assert_allclose(proj[:N_BODY], 0.0, atol=1e-12)


def _plant_forces(model, u, f_tips):
    """The same inputs as plant forces, built body by body (independent of G and J_e)."""
    plant, ctx, h = model.plant, model.context, model.handles
    forces = MultibodyForces(plant)
    plant.CalcForceElementsContribution(ctx, forces)  # gravity, springs (and damping)
    for i in range(1, 7):
        frame = h.propeller_frames[i]
        X_WP = frame.CalcPoseInWorld(ctx)
        z = X_WP.rotation().matrix()[:, 2]
        F = SpatialForce(pcc.propeller_spin_sign(i) * model.drag_ratio * u[i - 1] * z, u[i - 1] * z)
        body = frame.body()
        # AddInForce takes the application point from Bo expressed in the force's frame (W).
        p_BoP_W = X_WP.translation() - body.EvalPoseInWorld(ctx).translation()
        body.AddInForce(ctx, p_BoP_W, F, plant.world_frame(), forces)
    gf = forces.mutable_generalized_forces()
    for k, s in enumerate(h.segments):
        tau = u[6 + k // 2]
        gf[s.v_indices[0]] += tau  # a bending moment on both revolutes of the segment
        gf[s.v_indices[3]] += tau
    for k, i in enumerate((1, 3, 5)):
        h.tip_frames[i].body().AddInForce(ctx, np.zeros(3), SpatialForce(np.zeros(3), f_tips[3 * k : 3 * k + 3]),
                                           plant.world_frame(), forces)
    return plant.CalcGeneralizedForces(ctx, forces)


def test_reduced_dynamics_equal_kkt_of_constrained_plant(model):
    """nu' of the projection equals the Lagrange-multiplier solution of the plant with the
    PCC constraints written by hand, for the same state and forces.

    Both are exact linear algebra on the same M and c (condition number of the
    KKT system ~1e8), so they agree to ~1e-8 relative to the accelerations.
    """
    rng = np.random.default_rng(7)
    plant, ctx = model.plant, model.context
    for st in _states(6, seed=11):
        u = rng.uniform(0, 5, 9)
        u[6:] = rng.uniform(-2, 2, 3)
        f_tips = rng.normal(size=9)
        model.set_state(st)
        nudot = model.forward_dynamics(u, f_tips)
        M = plant.CalcMassMatrix(ctx)
        tau = _plant_forces(model, u, f_tips) - plant.CalcBiasTerm(ctx)
        A, Adot_v = pcc_constraints(model.handles, ctx)
        vdot_kkt = kkt_accelerations(M, tau, A, Adot_v)
        J, Jdot_nu = model.J, model._Jdot_nu
        vdot_reduced = J @ nudot + Jdot_nu
        scale = np.abs(vdot_kkt).max()
        np.testing.assert_allclose(vdot_reduced, vdot_kkt, atol=1e-8 * scale)


def test_passive_free_flight_conserves_energy_and_momentum(params):
    """Gravity-free, undamped, unactuated flight: T + V and the spatial momentum are constant.

    DOP853 at rtol 1e-11 keeps the integration error far below the 1e-6 bound
    over 2 s, so a model error (a wrong C_q or K) is what would break it.
    """
    from scipy.integrate import solve_ivp

    p = undamped(params)
    model = ReducedPccModel(p, gravity_mps2=0.0)
    rng = np.random.default_rng(5)
    st0 = random_state(rng, q_scale=0.8, v_scale=1.0)

    def unpack(x):
        return ReducedState(x[0:3], x[3:7], x[7:13], x[13:25])

    def rhs(t, x):
        st = unpack(x)
        model.set_state(st)
        dp, dquat, dq = configuration_rate(st)
        return np.concatenate([dp, dquat, dq, model.forward_dynamics()])

    def invariants(x):
        model.set_state(unpack(x))
        m = model.spatial_momentum_W()
        return model.kinetic_energy() + model.elastic_energy(), m.translational(), m.rotational()

    x0 = np.concatenate([st0.p_WB, st0.quat_WB, st0.q_arms, st0.nu])
    sol = solve_ivp(rhs, (0, 2.0), x0, method="DOP853", rtol=1e-11, atol=1e-12, t_eval=np.linspace(0, 2, 21))
    assert sol.success
    E0, L0, H0 = invariants(sol.y[:, 0])
    arm_motion = np.ptp(sol.y[7:13], axis=1).max()
    assert arm_motion > 0.1  # the arms really oscillate and exchange energy with the hub
    for k in range(sol.y.shape[1]):
        E, Lm, H = invariants(sol.y[:, k])
        assert abs(E - E0) <= 1e-6 * E0
        np.testing.assert_allclose(Lm, L0, atol=1e-6 * np.linalg.norm(L0))
        np.testing.assert_allclose(H, H0, atol=1e-6 * np.linalg.norm(H0))


def test_autodiff_model_matches_finite_differences(params, model):
    """The AutoDiffXd model (for linearisation) gives values and derivatives of nu'."""
    from pydrake.autodiffutils import ExtractGradient, ExtractValue, InitializeAutoDiff

    ad_model = ReducedPccModel(params, scalar="autodiff")
    st = _states(1, seed=21)[0]
    u = np.array([3.0, 3.1, 2.9, 3.2, 3.0, 2.8, 0.4, -0.2, 0.1])
    x = np.concatenate([st.q_arms, st.nu, u])
    x_ad = InitializeAutoDiff(x).ravel()
    st_ad = ReducedState(st.p_WB, st.quat_WB, x_ad[:6], x_ad[6:18])
    ad_model.set_state(st_ad)
    f_ad = ad_model.forward_dynamics(x_ad[18:])
    value, grad = ExtractValue(f_ad).ravel(), ExtractGradient(f_ad)

    def f(xv):
        model.set_state(ReducedState(st.p_WB, st.quat_WB, xv[:6], xv[6:18]))
        return model.forward_dynamics(xv[18:])

    np.testing.assert_allclose(value, f(x), rtol=1e-12, atol=1e-9)
    eps = 1e-6
    fd = np.column_stack([(f(x + eps * e) - f(x - eps * e)) / (2 * eps) for e in np.eye(len(x))])
    # central differences: truncation ~eps^2 * |f'''| and rounding ~1e-16 |f| / eps ~ 1e-6 relative
    np.testing.assert_allclose(grad, fd, atol=1e-5 * np.abs(fd).max())


def test_closed_form_tip_task_equals_plant_kinematics(params, model):
    """The closed-form tip task (float hot path) against the plant's tip Jacobian and bias."""
    ad_like = ReducedPccModel(params)
    for st in _states(4, seed=31):
        model.set_state(st)
        w, J_w, bias = model.arm_tip_depth_task()
        ad_like.set_state(st)
        ad_like.scalar = "plant"  # force the plant-based branch
        w_p, J_p, bias_p = ad_like.arm_tip_depth_task()
        np.testing.assert_allclose(w, w_p, atol=1e-14)
        np.testing.assert_allclose(J_w, J_p, atol=1e-13)
        np.testing.assert_allclose(bias, bias_p, atol=1e-11 * max(1.0, np.abs(bias_p).max()))
