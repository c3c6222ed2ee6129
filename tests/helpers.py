"""Shared test helpers: random reduced states and an independent KKT reference."""

import numpy as np

from smors_drake import pcc
from smors_drake.model.reduced import ReducedState


def undamped(params):
    """A copy of ``params`` with no bending damping (the passive model then conserves energy)."""
    import copy

    p = copy.deepcopy(params)
    for seg in p.segments:
        seg.bending_damping_Nms_per_rad = 0.0
    return p


def random_state(rng, q_scale=1.0, v_scale=1.0, special=None) -> ReducedState:
    quat = rng.normal(size=4)
    quat /= np.linalg.norm(quat)
    q_arms = rng.uniform(-q_scale, q_scale, 6) if special is None else np.asarray(special, float)
    return ReducedState(rng.normal(size=3), quat, q_arms, v_scale * rng.normal(size=12))


def pcc_constraints(handles, plant_context):
    """Velocity-level constraint Jacobian A (18 x nv) and the bias Adot v of the PCC manifold.

    Written out by hand per segment, independently of the projection J_m:
    theta_1 - theta_4 = 0, d_2 - d_3 = 0, d_2 - (L/2) sinc(theta_1) = 0.
    """
    plant = handles.plant
    q = plant.GetPositions(plant_context)
    v = plant.GetVelocities(plant_context)
    rows, bias = [], []
    for s in handles.segments:
        a, b, c, d = s.v_indices
        th = q[s.q_indices[0]]
        L = s.length_m
        r1 = np.zeros(plant.num_velocities())
        r1[a], r1[d] = 1.0, -1.0
        r2 = np.zeros(plant.num_velocities())
        r2[b], r2[c] = 1.0, -1.0
        r3 = np.zeros(plant.num_velocities())
        r3[b] = 1.0
        r3[a] = -0.5 * L * pcc.sinc_d1(th)
        rows += [r1, r2, r3]
        bias += [0.0, 0.0, -0.5 * L * pcc.sinc_d2(th) * v[a] ** 2]
    return np.array(rows), np.array(bias)


def kkt_accelerations(M, tau, A, Adot_v):
    """Solve M vdot = tau + A^T lambda, A vdot = -Adot_v."""
    n, m = M.shape[0], A.shape[0]
    K = np.block([[M, A.T], [A, np.zeros((m, m))]])
    sol = np.linalg.solve(K, np.concatenate([tau, -Adot_v]))
    return sol[:n]


def integrate_reduced(model, state, u, T, f_tips=None):
    """nu(T), q_arms(T) of the reduced model from ``state`` with constant inputs (DOP853, tight)."""
    from scipy.integrate import solve_ivp

    from smors_drake.model.reduced import ReducedState, configuration_rate

    def rhs(t, x):
        st = ReducedState(x[0:3], x[3:7], x[7:13], x[13:25])
        model.set_state(st)
        dp, dquat, dq = configuration_rate(st)
        return np.concatenate([dp, dquat, dq, model.forward_dynamics(u, f_tips)])

    x0 = np.concatenate([state.p_WB, state.quat_WB, state.q_arms, state.nu])
    sol = solve_ivp(rhs, (0, T), x0, method="DOP853", rtol=1e-11, atol=1e-12)
    assert sol.success
    return sol.y[13:25, -1], sol.y[7:13, -1]


def reduced_from_plant(handles, plant_context):
    """(q_arms, nu) of a PCC plant state: q = theta_1 + theta_4, w_B = R^T w_W."""
    from smors_drake.layout import REDUCED_STATE
    from smors_drake.systems.state import plant_state_layout
    from smors_drake.systems.state import reduced_from_plant as reduced

    x = reduced(plant_state_layout(handles), handles.plant.GetPositionsAndVelocities(plant_context))
    return REDUCED_STATE.get(x, "q_arms"), x[REDUCED_STATE.start("v_WB"):]
