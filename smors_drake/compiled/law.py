"""The paper's control law, compiled (numba): the law kernels (tasks, allocation and the bounded QP).

Computes what ``control.law.SmorsControlLaw.__call__`` computes (tests hold the two equal
to 1e-9) on the compiled reduced model (``compiled.dynamics.model_terms``), one call per
control step. The bounded allocation is a box-constrained QP solved by a primal
active-set method (exact and finite for the strictly convex QPs of a fully actuated
vehicle); where it reaches no KKT point the caller falls back to Drake's
MathematicalProgram (``compiled.vehicle.CompiledLaw`` packs the inputs and calls these).

Vectors are read through ``layout.CONTROL_CONFIG``, ``layout.REFERENCE`` and
``layout.REDUCED_STATE`` (integer constants below); ``compiled.cache`` recompiles the cached
machine code if any of them changed since it was compiled.
"""

import numpy as np
from numba import njit

from smors_drake.compiled.dynamics import model_terms, reduced_from_plant
from smors_drake.layout import CONTROL_CONFIG, REDUCED_STATE, REFERENCE

QP_EXACT, QP_SOLVED, QP_FAILED = 0, 1, 2
CONFIG_SIZE = CONTROL_CONFIG.size

_P, _V, _W = REDUCED_STATE.start("p_WB"), REDUCED_STATE.start("v_WB"), REDUCED_STATE.start("w_B")
_P_D, _V_D, _A_D = REFERENCE.start("p_d"), REFERENCE.start("v_d"), REFERENCE.start("a_d")
_R_D, _W_D, _WDOT_D = REFERENCE.start("R_d"), REFERENCE.start("w_d"), REFERENCE.start("wdot_d")
_WE_D, _WE_DOT_D = REFERENCE.start("w_end_d"), REFERENCE.start("w_end_dot_d")
_WE_DDOT_D = REFERENCE.start("w_end_ddot_d")
_TENDON_FF = REFERENCE.start("tendon_ff")
_KP, _KV, _KR, _KW = (CONTROL_CONFIG.start(k) for k in ("k_p", "k_v", "k_R", "k_w"))
_KP_ARM, _KD_ARM = CONTROL_CONFIG.start("k_p_arm"), CONTROL_CONFIG.start("k_d_arm")
_K_IMP, _D_IMP = CONTROL_CONFIG.start("k_imp_arm"), CONTROL_CONFIG.start("d_imp_arm")
_TENDON_HOVER = CONTROL_CONFIG.start("tendon_hover")
_U_MIN, _U_MAX, _WEIGHTS = CONTROL_CONFIG.start("u_min"), CONTROL_CONFIG.start("u_max"), CONTROL_CONFIG.start("weights")
_IMPEDANCE, _BOUNDED = CONTROL_CONFIG.start("impedance"), CONTROL_CONFIG.start("bounded")
_C_POS, _C_ACC = CONTROL_CONFIG.start("contact_position_scale"), CONTROL_CONFIG.start("contact_acceleration_scale")
_C_ATT, _C_HOLD = CONTROL_CONFIG.start("contact_attitude_scale"), CONTROL_CONFIG.start("contact_hold_weight")
_GRAVITY = CONTROL_CONFIG.start("gravity")


@njit(cache=True)
def small_solve(A, B):
    """X = A^-1 B by Gaussian elimination with partial pivoting (small n, no LAPACK call).

    B is (n,) or (n, m). Raises np.linalg.LinAlgError where a pivot vanishes
    (A singular to working precision), like np.linalg.solve.
    """
    n = A.shape[0]
    M = A.copy()
    X = B.copy().reshape(n, -1)
    m = X.shape[1]
    scale = np.max(np.abs(M))
    for k in range(n):
        p = k
        for i in range(k + 1, n):
            if abs(M[i, k]) > abs(M[p, k]):
                p = i
        if abs(M[p, k]) <= 1e-14 * scale:
            raise np.linalg.LinAlgError("Matrix is singular to machine precision.")
        if p != k:
            for j in range(n):
                M[k, j], M[p, j] = M[p, j], M[k, j]
            for j in range(m):
                X[k, j], X[p, j] = X[p, j], X[k, j]
        inv = 1.0 / M[k, k]
        for i in range(k + 1, n):
            f = M[i, k] * inv
            if f != 0.0:
                for j in range(k + 1, n):
                    M[i, j] -= f * M[k, j]
                for j in range(m):
                    X[i, j] -= f * X[k, j]
    for k in range(n - 1, -1, -1):
        inv = 1.0 / M[k, k]
        for j in range(m):
            acc = X[k, j]
            for i in range(k + 1, n):
                acc -= M[k, i] * X[i, j]
            X[k, j] = acc * inv
    return X


@njit(cache=True)
def task_accelerations(x, ref, R_WB, w, w_dot, config, phase):
    """The paper's nu = [nu_p, nu_R, nu_arm], blended with the contact law by ``phase``
    (``SmorsControlLaw.task_accelerations``)."""
    R_d = ref[_R_D:_R_D + 9].copy().reshape(3, 3)
    RtRd = np.ascontiguousarray(R_WB.T) @ R_d
    S = RtRd - RtRd.T
    e_R = 0.5 * np.array([S[2, 1], S[0, 2], S[1, 0]])
    e_w = RtRd @ ref[_W_D:_W_D + 3] - x[_W:_W + 3]
    kp, kv = config[_KP:_KP + 3], config[_KV:_KV + 3]
    kR, kw = config[_KR:_KR + 3], config[_KW:_KW + 3]
    out = np.empty(9)
    out[0:3] = kp * (ref[_P_D:_P_D + 3] - x[_P:_P + 3]) + kv * (ref[_V_D:_V_D + 3] - x[_V:_V + 3]) \
        + ref[_A_D:_A_D + 3]
    out[3:6] = kR * e_R + kw * e_w + ref[_WDOT_D:_WDOT_D + 3]
    out[6:9] = config[_KP_ARM] * (ref[_WE_D:_WE_D + 3] - w) + config[_KD_ARM] * (ref[_WE_DOT_D:_WE_DOT_D + 3]
                                                                                 - w_dot) \
        + ref[_WE_DDOT_D:_WE_DDOT_D + 3]
    if phase > 0.0:
        fb_p = kp * (ref[_P_D:_P_D + 3] - x[_P:_P + 3]) + kv * (ref[_V_D:_V_D + 3] - x[_V:_V + 3])
        contact_p = config[_C_POS:_C_POS + 3] * fb_p + config[_C_ACC:_C_ACC + 3] * ref[_A_D:_A_D + 3]
        contact_p[2] += (config[_C_HOLD] - 1.0) * config[_GRAVITY]
        contact_R = config[_C_ATT] * (kR * e_R + kw * e_w) + ref[_WDOT_D:_WDOT_D + 3]
        out[0:3] = (1.0 - phase) * out[0:3] + phase * contact_p
        out[3:6] = (1.0 - phase) * out[3:6] + phase * contact_R
    return out


@njit(cache=True)
def _solve_free(H, g, u, fixed):
    """u with its free entries minimising 1/2 u'Hu + g'u, the fixed ones held."""
    n = g.shape[0]
    free = np.where(~fixed)[0]
    nf = free.shape[0]
    out = u.copy()
    if nf == 0:
        return out
    Hff = np.empty((nf, nf))
    rhs = np.empty(nf)
    for a in range(nf):
        rhs[a] = -g[free[a]]
        for k in range(n):
            if fixed[k]:
                rhs[a] -= H[free[a], k] * u[k]
        for b in range(nf):
            Hff[a, b] = H[free[a], free[b]]
    uf = small_solve(Hff, rhs)[:, 0]
    for a in range(nf):
        out[free[a]] = uf[a]
    return out


@njit(cache=True)
def box_qp(H, g, lo, hi):
    """min 1/2 u'Hu + g'u on lo <= u <= hi (H SPD): primal active-set method.

    From the clipped unconstrained minimiser, each iteration solves for the free
    entries with the working set held at its bounds, steps as far as feasibility
    allows (adding the blocking bound), and at a stationary point releases the
    bound whose multiplier has the wrong sign. Finite for strictly convex H.
    Returns (u, ok); ok is False if no KKT point was reached in 10 n iterations.
    """
    n = g.shape[0]
    u = small_solve(H, -g)[:, 0].copy()
    fixed = np.zeros(n, dtype=np.bool_)
    for i in range(n):
        if u[i] <= lo[i]:
            u[i], fixed[i] = lo[i], True
        elif u[i] >= hi[i]:
            u[i], fixed[i] = hi[i], True
    tol = 1e-10 * (1.0 + np.max(np.abs(g)) + np.max(np.abs(H)) * np.max(np.abs(u)))
    for _ in range(10 * n + 10):
        target = _solve_free(H, g, u, fixed)
        step = target - u
        if np.max(np.abs(step)) <= 1e-13 * (1.0 + np.max(np.abs(u))):
            grad = H @ u + g
            worst, release = tol, -1
            for i in range(n):
                if fixed[i]:
                    # at a lower bound the gradient must be >= 0, at an upper bound <= 0
                    wrong = -grad[i] if u[i] <= lo[i] else grad[i]
                    if wrong > worst:
                        worst, release = wrong, i
            if release < 0:
                return u, True
            fixed[release] = False
            continue
        alpha, block = 1.0, -1
        for i in range(n):
            if not fixed[i]:
                if step[i] < 0.0 and u[i] + step[i] < lo[i]:
                    a = (lo[i] - u[i]) / step[i]
                    if a < alpha:
                        alpha, block = a, i
                elif step[i] > 0.0 and u[i] + step[i] > hi[i]:
                    a = (hi[i] - u[i]) / step[i]
                    if a < alpha:
                        alpha, block = a, i
        u = u + alpha * step
        if block >= 0:
            u[block] = lo[block] if step[block] < 0.0 else hi[block]
            fixed[block] = True
    return u, False


@njit(cache=True)
def allocation(ints, floats, config, x, ref, phase):
    """(A, c, a_task, tau): the achieved task accelerations are A u' + c (``SmorsControlLaw``).

    config: ``layout.CONTROL_CONFIG``. PFL arms: u' = u (9 x 9 system); impedance arms:
    u' = the six thrusts, and tau are the impedance tendon torques.
    """
    u_min, u_max = config[_U_MIN:_U_MIN + 9], config[_U_MAX:_U_MAX + 9]
    B, h, G, w, J_w, bias_w, R_WB = model_terms(ints, floats, x)
    w_dot = J_w @ x[_V:_V + 12]
    a_task = task_accelerations(x, ref, R_WB, w, w_dot, config, phase)
    tau = np.zeros(3)
    if config[_IMPEDANCE] != 0.0:
        for k in range(3):
            t = config[_TENDON_HOVER + k] + ref[_TENDON_FF + k] + config[_K_IMP] * (ref[_WE_D + k] - w[k]) \
                + config[_D_IMP] * (ref[_WE_DOT_D + k] - w_dot[k])
            tau[k] = min(max(t, u_min[6 + k]), u_max[6 + k])
        rhs = np.ascontiguousarray(G[:, 6:]) @ tau - h
        # arm rows: nu_a' = B_aa^-1 (G_af f + rhs_a - B_ab nu_b'); the body rows then give nu_b'(f)
        X = small_solve(np.ascontiguousarray(B[6:, 6:]),
                            np.hstack((B[6:, :6], G[6:, :6], rhs[6:].copy().reshape(6, 1))))
        Bba = np.ascontiguousarray(B[:6, 6:])
        S = B[:6, :6] - Bba @ np.ascontiguousarray(X[:, 0:6])
        Gf = G[:6, :6] - Bba @ np.ascontiguousarray(X[:, 6:12])
        r = rhs[:6] - Bba @ np.ascontiguousarray(X[:, 12])
        sol = small_solve(S, np.hstack((Gf, r.reshape(6, 1))))
        return np.ascontiguousarray(sol[:, :6]), np.ascontiguousarray(sol[:, 6]), a_task[:6].copy(), tau
    sol = small_solve(B, np.hstack((G, h.reshape(12, 1))))
    Binv_G = np.ascontiguousarray(sol[:, :9])
    Binv_h = np.ascontiguousarray(sol[:, 9])
    A = np.vstack((Binv_G[:6], J_w @ Binv_G))
    c = np.concatenate((-Binv_h[:6], bias_w - J_w @ Binv_h))
    return A, c, a_task, tau


@njit(cache=True)
def control_law(ints, floats, config, x, ref, phase):
    """(u (9), status): ``SmorsControlLaw`` with the status QP_EXACT, QP_SOLVED or QP_FAILED.

    QP_FAILED (the active-set QP reached no KKT point) leaves the clipped exact solution
    in u; the caller then solves the QP another way from ``allocation``.
    """
    A, c, target, tau = allocation(ints, floats, config, x, ref, phase)
    n = target.shape[0]
    lo, hi, weights = config[_U_MIN:_U_MIN + n], config[_U_MAX:_U_MAX + n], config[_WEIGHTS:_WEIGHTS + n]
    u = np.empty(9)
    u[6:] = tau
    exact = small_solve(A, target - c)[:, 0]
    status = QP_EXACT
    if config[_BOUNDED] != 0.0:
        outside = False
        for i in range(n):
            if exact[i] < lo[i] - 1e-12 or exact[i] > hi[i] + 1e-12:
                outside = True
        if outside:
            # the weighted task error |W^(1/2) (A u + c - a)|^2 = u'Hu + 2 g'u + const
            H = np.zeros((n, n))
            g = np.zeros(n)
            for k in range(A.shape[0]):
                for i in range(n):
                    wa = weights[k] * A[k, i]
                    g[i] += wa * (c[k] - target[k])
                    for j in range(n):
                        H[i, j] += wa * A[k, j]
            exact, ok = box_qp(H, g, lo, hi)
            status = QP_SOLVED if ok else QP_FAILED
    u[:n] = exact
    return u, status


@njit(cache=True)
def control_law_from_plant(ints, floats, config, layout, plant_x, ref, phase):
    """``control_law`` at the reduced state of a plant state (one compiled call per step)."""
    return control_law(ints, floats, config, reduced_from_plant(layout, plant_x), ref, phase)

