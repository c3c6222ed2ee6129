"""The reduced SMORS model, compiled (numba): the model kernels of the controller's and the reduced plant's hot path.

Why a second implementation: the controller runs once per 2 ms plant step, and
the Drake-evaluated ``ReducedPccModel`` costs ~0.2 ms per call in numpy and
pybind11 overhead alone (a 12 x 12 model from ~15 Drake calls and ~100 small
numpy operations), about the whole plant step. Here the same terms are one
compiled function (~10 us).

What is computed is exactly ``ReducedPccModel``'s projection, built from the
same Drake plant: the tree (parents, joint frames and axes, body inertias,
propeller frames) is read once from that plant by ``compiled.tree.CompiledTree``, and per
call a forward pass over its 25 bodies gives each body's pose, its spatial
Jacobian with respect to nu and its velocity-product acceleration (nu' = 0), and

    B_q  = sum_b  m_b Jv_b^T Jv_b + Jw_b^T I_b Jw_b              (at the COM)
    h    = sum_b  Jv_b^T m_b (a_b - g) + Jw_b^T (I_b alpha_b + w_b x I_b w_b)
           + K (q - q0) + D qdot
    G    = [J_P^T (z_P, (-1)^(i-1) c_f^tau z_P) per rotor, tendon columns]

(Newton-Euler per body, projected: this is J^T (M Jdot nu + c) + g_q of the
reduced model). Tests compare every term with ``ReducedPccModel`` (Drake's
multibody algorithms) on random states, so the two implementations check
each other. AutoDiffXd (linearisation) keeps using ``ReducedPccModel``.
The control law built on these terms is ``compiled.law``, the reduced plant's step ``compiled.step``.

Offsets into the reduced state come from ``layout.REDUCED_STATE`` and the
sinc series from ``pcc``: numba freezes such globals into its cached machine code,
so ``compiled.cache.LAYOUT_SIGNATURE`` records them and ``compiled.cache.recompile_if_stale``
recompiles a cache built for another layout.
"""

import numpy as np
from numba import njit

from smors_drake.compiled.tree import REVOLUTE
from smors_drake.layout import REDUCED_STATE
from smors_drake.pcc import SERIES_THRESHOLD, SINC_D1_SERIES, SINC_D2_SERIES, SINC_SERIES

_P, _QUAT, _Q_ARMS = REDUCED_STATE.start("p_WB"), REDUCED_STATE.start("quat_WB"), REDUCED_STATE.start("q_arms")
_V, _W, _QDOT = REDUCED_STATE.start("v_WB"), REDUCED_STATE.start("w_B"), REDUCED_STATE.start("qdot_arms")
_NU = _V  # nu = [v_WB, w_B, qdot_arms], contiguous
_STATE_SIZE = REDUCED_STATE.size
assert (_W, _QDOT, _STATE_SIZE) == (_NU + 3, _NU + 6, _NU + 12), "nu must be the contiguous tail of the state"


@njit(cache=True)
def unpack_tree(ints, floats):
    """The 22 arrays of a packed tree (``CompiledTree.packed``), as views: parent, jtype, segment, slot, axis,
    R_PF, p_PF, R_MB, p_MB, mass, com, inertia_com, prop_body, z_BP, p_BP, spin, drag_ratio, gravity, lengths,
    stiffness, damping (index 20), rest."""
    nb = ints[0]
    parent, jtype, segment, slot = ints[1:1 + nb], ints[1 + nb:1 + 2 * nb], ints[1 + 2 * nb:1 + 3 * nb], \
        ints[1 + 3 * nb:1 + 4 * nb]
    prop_body = ints[1 + 4 * nb:7 + 4 * nb]
    o = 0
    axis = floats[o:o + 3 * nb].reshape(nb, 3)
    o += 3 * nb
    R_PF = floats[o:o + 9 * nb].reshape(nb, 3, 3)
    o += 9 * nb
    p_PF = floats[o:o + 3 * nb].reshape(nb, 3)
    o += 3 * nb
    R_MB = floats[o:o + 9 * nb].reshape(nb, 3, 3)
    o += 9 * nb
    p_MB = floats[o:o + 3 * nb].reshape(nb, 3)
    o += 3 * nb
    mass = floats[o:o + nb]
    o += nb
    com = floats[o:o + 3 * nb].reshape(nb, 3)
    o += 3 * nb
    inertia_com = floats[o:o + 9 * nb].reshape(nb, 3, 3)
    o += 9 * nb
    z_BP = floats[o:o + 18].reshape(6, 3)
    p_BP = floats[o + 18:o + 36].reshape(6, 3)
    spin = floats[o + 36:o + 42]
    drag_ratio = floats[o + 42]
    gravity = floats[o + 43:o + 46]
    lengths = floats[o + 46:o + 52]
    stiffness = floats[o + 52:o + 58]
    damping = floats[o + 58:o + 64]
    rest = floats[o + 64:o + 70]
    return (parent, jtype, segment, slot, axis, R_PF, p_PF, R_MB, p_MB, mass, com, inertia_com, prop_body, z_BP,
            p_BP, spin, drag_ratio, gravity, lengths, stiffness, damping, rest)


# ---------------------------------------------------------------- kernels
@njit(cache=True)
def _horner(coeffs, x2):
    """sum_k coeffs[k] x2^k in ``pcc._horner``'s order (the same rounding)."""
    acc = coeffs[len(coeffs) - 1]
    for k in range(len(coeffs) - 2, -1, -1):
        acc = acc * x2 + coeffs[k]
    return acc


@njit(cache=True)
def sinc_family(x):
    """(sinc, sinc', sinc'') at a scalar x; ``pcc``'s Taylor series below its threshold."""
    if abs(x) < SERIES_THRESHOLD:
        x2 = x * x
        return _horner(SINC_SERIES, x2), x * _horner(SINC_D1_SERIES, x2), _horner(SINC_D2_SERIES, x2)
    s, c = np.sin(x), np.cos(x)
    x2 = x * x
    return s / x, (x * c - s) / x2, (2.0 * s - 2.0 * x * c - x2 * s) / (x2 * x)


@njit(cache=True)
def quaternion_rotation(quat):
    n = quat / np.sqrt(quat @ quat)
    w, x, y, z = n[0], n[1], n[2], n[3]
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


@njit(cache=True)
def _mm(A, B, out):
    """out = A @ B for 3 x 3 matrices (loops: no BLAS call, no allocation)."""
    for i in range(3):
        for j in range(3):
            out[i, j] = A[i, 0] * B[0, j] + A[i, 1] * B[1, j] + A[i, 2] * B[2, j]


@njit(cache=True)
def _mv(A, v, out):
    for i in range(3):
        out[i] = A[i, 0] * v[0] + A[i, 1] * v[1] + A[i, 2] * v[2]


@njit(cache=True)
def _cx(a, b, out):
    """out = a x b (out must not alias a or b)."""
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]


N_LOCAL = 8  # a body's Jacobian columns: the six body velocities and its own arm's two segments


@njit(cache=True)
def model_terms(ints, floats, x):
    """(B_q, h, G, w, J_w, bias_w, R_WB) at reduced state x (25: p, quat, q_arms, nu).

    h = C_q nu + g_q + K (q - q0) + D qdot (left-hand side), G the 12 x 9 input map;
    w, J_w, bias_w: the soft-arm tip depths, their Jacobian and w'' - J_w nu'.
    A body's Jacobian has at most eight non-zero columns (nu_0..5 and its arm's two
    curvatures), so each body carries 3 x 8 blocks and a map to the 12 columns.
    """
    B, h, G, w, J_w, bias_w, R_WB, _, _, _, _ = _terms_and_kinematics(ints, floats, x)
    return B, h, G, w, J_w, bias_w, R_WB


@njit(cache=True)
def body_kinematics(ints, floats, x, bodies):
    """(B_q, h, G, p_W, Jv, Jw) at reduced state x: ``model_terms``' B_q, h, G, and for each tree body
    index in ``bodies`` its origin's position p_W (n, 3) and its origin's translational and the body's
    angular velocity Jacobians with respect to nu, Jv and Jw (n, 3, 12), all in the world frame."""
    B, h, G, _, _, _, _, P, Jv_local, Jw_local, cols = _terms_and_kinematics(ints, floats, x)
    n = bodies.shape[0]
    p_W = np.empty((n, 3))
    Jv = np.zeros((n, 3, 12))
    Jw = np.zeros((n, 3, 12))
    for k in range(n):
        b = bodies[k]
        for i in range(3):
            p_W[k, i] = P[b, i]
            for c in range(N_LOCAL):
                Jv[k, i, cols[b, c]] += Jv_local[b, i, c]
                Jw[k, i, cols[b, c]] += Jw_local[b, i, c]
    return B, h, G, p_W, Jv, Jw


@njit(cache=True)
def _terms_and_kinematics(ints, floats, x):
    """``model_terms``' seven terms, then every body's origin position P (nb, 3), its local Jacobian
    blocks Jv, Jw (nb, 3, N_LOCAL) and their columns in nu (nb, N_LOCAL)."""
    (parent, jtype, segment, slot, axis, R_PF, p_PF, R_MB, p_MB, mass, com, inertia_com, prop_body, z_BP, p_BP,
     spin, drag_ratio, gravity, lengths, stiffness, damping, rest) = unpack_tree(ints, floats)
    nb = parent.shape[0]
    R_WB = quaternion_rotation(x[_QUAT:_QUAT + 4])
    q = x[_Q_ARMS:_Q_ARMS + 6]
    nu = x[_NU:_NU + 12]
    qd = nu[6:12]
    # joint value, d(joint)/d(q_s) and bias rate of every segment slot (eq. augmentation)
    half = np.empty(6)
    s0 = np.empty(6)
    s1 = np.empty(6)
    s2 = np.empty(6)
    val = np.empty((6, 4))
    coef = np.empty((6, 4))
    bias_rate = np.zeros((6, 4))
    for s in range(6):
        half[s] = 0.5 * q[s]
        s0[s], s1[s], s2[s] = sinc_family(half[s])
        L = lengths[s]
        val[s, 0] = val[s, 3] = half[s]
        val[s, 1] = val[s, 2] = 0.5 * L * s0[s]
        coef[s, 0] = coef[s, 3] = 0.5
        coef[s, 1] = coef[s, 2] = 0.25 * L * s1[s]
        bias_rate[s, 1] = bias_rate[s, 2] = 0.125 * L * s2[s] * qd[s] * qd[s]
    R = np.empty((nb, 3, 3))
    P = np.empty((nb, 3))
    Jw = np.zeros((nb, 3, N_LOCAL))
    Jv = np.zeros((nb, 3, N_LOCAL))
    cols = np.empty((nb, N_LOCAL), dtype=np.int64)
    om = np.zeros((nb, 3))
    al = np.zeros((nb, 3))
    ac = np.zeros((nb, 3))
    R[0] = R_WB
    P[0] = x[_P:_P + 3]
    for k in range(3):
        for i in range(3):
            Jw[0, i, 3 + k] = R_WB[i, k]
        Jv[0, k, k] = 1.0
    _mv(R_WB, nu[3:6], om[0])
    for c in range(N_LOCAL):
        cols[0, c] = c  # the hub has no arm columns (they stay zero)
    R_WF = np.empty((3, 3))
    R_WM = np.empty((3, 3))
    Rj = np.empty((3, 3))
    p_WF = np.empty(3)
    p_WM = np.empty(3)
    e = np.empty(3)
    r = np.empty(3)
    sJ = np.empty(3)
    ud = np.empty(3)
    u = np.empty(3)
    udot = np.empty(3)
    t1 = np.empty(3)
    t2 = np.empty(3)
    t3 = np.empty(3)
    for b in range(1, nb):
        pa = parent[b]
        s, j = segment[b], slot[b]
        arm = s // 2
        for c in range(6):
            cols[b, c] = c
        cols[b, 6], cols[b, 7] = 6 + 2 * arm, 7 + 2 * arm
        _mm(R[pa], R_PF[b], R_WF)
        _mv(R[pa], p_PF[b], t1)
        for i in range(3):
            p_WF[i] = P[pa, i] + t1[i]
        _mv(R_WF, axis[b], e)
        rate = coef[s, j] * qd[s]
        acc = bias_rate[s, j]
        v = val[s, j]
        if jtype[b] == REVOLUTE:
            a = axis[b]
            sv, cv = np.sin(v), np.cos(v)
            for i in range(3):
                for k in range(3):
                    Rj[i, k] = cv * (1.0 if i == k else 0.0) + (1.0 - cv) * a[i] * a[k]
            Rj[0, 1] -= sv * a[2]
            Rj[0, 2] += sv * a[1]
            Rj[1, 0] += sv * a[2]
            Rj[1, 2] -= sv * a[0]
            Rj[2, 0] -= sv * a[1]
            Rj[2, 1] += sv * a[0]
            _mm(R_WF, Rj, R_WM)
            for i in range(3):
                p_WM[i] = p_WF[i]
        else:
            for i in range(3):
                for k in range(3):
                    R_WM[i, k] = R_WF[i, k]
                p_WM[i] = p_WF[i] + e[i] * v
        _mm(R_WM, R_MB[b], R[b])
        _mv(R_WM, p_MB[b], t1)
        for i in range(3):
            P[b, i] = p_WM[i] + t1[i]
            r[i] = P[b, i] - P[pa, i]
        # Jacobians: Jw = Jw_parent (+ e), Jv = Jv_parent - r x Jw_parent (+ joint column)
        for c in range(N_LOCAL):
            w0, w1, w2 = Jw[pa, 0, c], Jw[pa, 1, c], Jw[pa, 2, c]
            Jw[b, 0, c], Jw[b, 1, c], Jw[b, 2, c] = w0, w1, w2
            Jv[b, 0, c] = Jv[pa, 0, c] + w1 * r[2] - w2 * r[1]
            Jv[b, 1, c] = Jv[pa, 1, c] + w2 * r[0] - w0 * r[2]
            Jv[b, 2, c] = Jv[pa, 2, c] + w0 * r[1] - w1 * r[0]
        col = 6 + s % 2
        k_c = coef[s, j]
        # velocity-product accelerations: a_b = a_p + al_p x r + w_p x (w_p x r + u) + u'
        if jtype[b] == REVOLUTE:
            for i in range(3):
                sJ[i] = P[b, i] - p_WF[i]
            _cx(e, sJ, ud)
            for i in range(3):
                Jw[b, i, col] += e[i] * k_c
                Jv[b, i, col] += ud[i] * k_c
                om[b, i] = om[pa, i] + e[i] * rate
                u[i] = ud[i] * rate
            _cx(om[pa], e, t1)
            _cx(e, ud, t2)  # e x (e x sJ)
            for i in range(3):
                al[b, i] = al[pa, i] + t1[i] * rate + e[i] * acc
            _cx(om[pa], u, t3)
            for i in range(3):
                udot[i] = t3[i] + ud[i] * acc + t2[i] * rate * rate
        else:
            for i in range(3):
                Jv[b, i, col] += e[i] * k_c
                om[b, i] = om[pa, i]
                al[b, i] = al[pa, i]
                u[i] = e[i] * rate
            _cx(om[pa], u, t3)
            for i in range(3):
                udot[i] = t3[i] + e[i] * acc
        _cx(om[pa], r, t1)
        for i in range(3):
            t1[i] += u[i]
        _cx(om[pa], t1, t2)
        _cx(al[pa], r, t3)
        for i in range(3):
            ac[b, i] = ac[pa, i] + t3[i] + t2[i] + udot[i]
    B = np.zeros((12, 12))
    h = np.zeros(12)
    Jvc = np.empty((3, N_LOCAL))
    IJ = np.empty((3, N_LOCAL))
    I_W = np.empty((3, 3))
    tmp = np.empty((3, 3))
    c_W = np.empty(3)
    f = np.empty(3)
    tau = np.empty(3)
    Iw = np.empty(3)
    for b in range(nb):
        m = mass[b]
        if m == 0.0:
            continue
        _mv(R[b], com[b], c_W)
        for c in range(N_LOCAL):
            w0, w1, w2 = Jw[b, 0, c], Jw[b, 1, c], Jw[b, 2, c]
            Jvc[0, c] = Jv[b, 0, c] + w1 * c_W[2] - w2 * c_W[1]
            Jvc[1, c] = Jv[b, 1, c] + w2 * c_W[0] - w0 * c_W[2]
            Jvc[2, c] = Jv[b, 2, c] + w0 * c_W[1] - w1 * c_W[0]
        _mm(R[b], inertia_com[b], tmp)
        for i in range(3):
            for k in range(3):
                I_W[i, k] = tmp[i, 0] * R[b, k, 0] + tmp[i, 1] * R[b, k, 1] + tmp[i, 2] * R[b, k, 2]
        for i in range(3):
            for c in range(N_LOCAL):
                IJ[i, c] = I_W[i, 0] * Jw[b, 0, c] + I_W[i, 1] * Jw[b, 1, c] + I_W[i, 2] * Jw[b, 2, c]
        for c1 in range(N_LOCAL):
            g1 = cols[b, c1]
            for c2 in range(c1, N_LOCAL):
                val_b = 0.0
                for i in range(3):
                    val_b += m * Jvc[i, c1] * Jvc[i, c2] + Jw[b, i, c1] * IJ[i, c2]
                B[g1, cols[b, c2]] += val_b
        # Newton-Euler of the body with nu' = 0: force m (a_com - g), torque I al + w x I w
        _cx(al[b], c_W, t1)
        _cx(om[b], c_W, t2)
        _cx(om[b], t2, t3)
        _mv(I_W, om[b], Iw)
        _cx(om[b], Iw, t2)
        _mv(I_W, al[b], tau)
        for i in range(3):
            f[i] = m * (ac[b, i] + t1[i] + t3[i] - gravity[i])
            tau[i] += t2[i]
        for c in range(N_LOCAL):
            h[cols[b, c]] += (Jvc[0, c] * f[0] + Jvc[1, c] * f[1] + Jvc[2, c] * f[2]
                              + Jw[b, 0, c] * tau[0] + Jw[b, 1, c] * tau[1] + Jw[b, 2, c] * tau[2])
    for i in range(12):  # the loops above filled the upper triangle (the hub's local columns map in order)
        for k in range(i):
            B[i, k] = B[k, i]
    for s in range(6):
        h[6 + s] += stiffness[s] * (q[s] - rest[s]) + damping[s] * qd[s]
    G = np.zeros((12, 9))
    z = np.empty(3)
    pP = np.empty(3)
    for i in range(6):
        b = prop_body[i]
        _mv(R[b], z_BP[i], z)
        _mv(R[b], p_BP[i], pP)
        for c in range(N_LOCAL):
            w0, w1, w2 = Jw[b, 0, c], Jw[b, 1, c], Jw[b, 2, c]
            v0 = Jv[b, 0, c] + w1 * pP[2] - w2 * pP[1]
            v1 = Jv[b, 1, c] + w2 * pP[0] - w0 * pP[2]
            v2 = Jv[b, 2, c] + w0 * pP[1] - w1 * pP[0]
            G[cols[b, c], i] += (v0 * z[0] + v1 * z[1] + v2 * z[2]
                                 + spin[i] * drag_ratio * (w0 * z[0] + w1 * z[1] + w2 * z[2]))
    for k in range(3):
        G[6 + 2 * k, 6 + k] = 1.0
        G[7 + 2 * k, 6 + k] = 1.0
    w, J_w, bias_w = _tip_depth_task(half, s0, s1, s2, lengths, qd)
    return B, h, G, w, J_w, bias_w, R_WB, P, Jv, Jw, cols


@njit(cache=True)
def _tip_depth_task(x, s0, s1, s2, L, qd):
    """Tip depth w_i of each soft arm below its root (chord form, ``ReducedPccModel``)."""
    c, sn = np.cos(x), np.sin(x)
    Pu, Pw = L * s0 * c, L * s0 * sn
    dPu, dPw = 0.5 * L * (s1 * c - s0 * sn), 0.5 * L * (s1 * sn + s0 * c)
    ddPu = 0.25 * L * (s2 * c - 2.0 * s1 * sn - s0 * c)
    ddPw = 0.25 * L * (s2 * sn + 2.0 * s1 * c - s0 * sn)
    w = np.empty(3)
    J_w = np.zeros((3, 12))
    bias = np.empty(3)
    for k in range(3):
        a, b = 2 * k, 2 * k + 1
        c1 = c[a] * c[a] - sn[a] * sn[a]
        sq1 = 2.0 * sn[a] * c[a]
        rot_p2 = sq1 * Pu[b] + c1 * Pw[b]
        w[k] = Pw[a] + rot_p2
        g1 = dPw[a] + c1 * Pu[b] - sq1 * Pw[b]
        g2 = sq1 * dPu[b] + c1 * dPw[b]
        h11 = ddPw[a] - rot_p2
        h12 = c1 * dPu[b] - sq1 * dPw[b]
        h22 = sq1 * ddPu[b] + c1 * ddPw[b]
        J_w[k, 6 + a] = g1
        J_w[k, 6 + b] = g2
        bias[k] = h11 * qd[a] * qd[a] + 2.0 * h12 * qd[a] * qd[b] + h22 * qd[b] * qd[b]
    return w, J_w, bias


@njit(cache=True)
def reduced_from_plant(layout, plant_x):
    """The reduced state (``REDUCED_STATE``) of a plant state [q; v] (``systems.state.plant_state_layout``).

    [p_WB, quat_WB, q_arms = theta_1 + theta_4, v_WB (world), w_B = R_WB^T w_WB, qdot_arms].
    """
    nq, fq, fv = layout[0], layout[2], layout[3]
    x = np.empty(_STATE_SIZE)
    q, v = plant_x[:nq], plant_x[nq:]
    x[_P:_P + 3] = q[fq + 4:fq + 7]
    x[_QUAT:_QUAT + 4] = q[fq:fq + 4]
    R = quaternion_rotation(q[fq:fq + 4])
    for s in range(6):
        x[_Q_ARMS + s] = q[layout[4 + s]] + q[layout[10 + s]]
        x[_QDOT + s] = v[layout[16 + s]] + v[layout[22 + s]]
    x[_V:_V + 3] = v[fv + 3:fv + 6]
    for k in range(3):
        x[_W + k] = R[0, k] * v[fv] + R[1, k] * v[fv + 1] + R[2, k] * v[fv + 2]
    return x

