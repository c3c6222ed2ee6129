"""The reduced SMORS model and the paper's control law, compiled (numba).

Why a second implementation: the controller runs once per 2 ms plant step, and
the Drake-evaluated ``ReducedPccModel`` costs ~0.2-0.4 ms per call in numpy and
pybind11 overhead alone (a 12 x 12 model from ~15 Drake calls and ~100 small
numpy operations), 2-3 times the whole plant step. Here the same terms are one
compiled function: ~10-15 us per law call.

What is computed is exactly ``ReducedPccModel``'s projection, built from the
same Drake plant: the tree (parents, joint frames and axes, body inertias,
propeller frames) is read once from that plant by ``CompiledTree``, and per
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

The bounded allocation is a box-constrained QP; here it is solved by a
primal active-set method (exact, finite for the strictly convex QPs of a fully
actuated vehicle); if it does not reach a KKT point the caller falls back to
Drake's MathematicalProgram.
"""

import numpy as np
from numba import njit

from smors_drake.model.plant import SOFT_ARMS
from smors_drake.pcc import SERIES_THRESHOLD, propeller_spin_sign

REVOLUTE, PRISMATIC = 1, 2
QP_EXACT, QP_SOLVED, QP_FAILED = 0, 1, 2
CONFIG_SIZE = 48  # control_law's config vector


def control_config(kp, kv, kR, kw, k_arm, tendon_hover, u_min, u_max, weights, impedance, bounded) -> np.ndarray:
    """The config vector of ``control_law`` (layout in ``allocation``)."""
    config = np.concatenate([kp, kv, kR, kw, k_arm, tendon_hover, u_min, u_max, weights,
                             [float(impedance), float(bounded)]]).astype(float)
    assert config.shape == (CONFIG_SIZE,)
    return config


class CompiledTree:
    """The reduced model's multibody tree as flat arrays (read once from its Drake plant)."""

    def __init__(self, model):
        """``model``: a float ``ReducedPccModel`` (its plant, handles and parameters)."""
        from pydrake.multibody.tree import BodyIndex, JointIndex

        plant, handles = model.plant, model.handles
        nb = plant.num_bodies() - 1  # without the world; tree body k = Drake body k + 1
        hub_index = int(handles.hub.index())
        if hub_index != 1:
            raise ValueError("expected the hub to be the first body after the world")
        seg_v = handles.segment_v_indices  # (6, 4) velocity index of each segment's four joints
        slot_of_v = {int(v): (s, j) for s in range(seg_v.shape[0]) for j, v in enumerate(seg_v[s])}
        self.parent = np.full(nb, -1, dtype=np.int64)
        self.jtype = np.zeros(nb, dtype=np.int64)
        self.segment = np.zeros(nb, dtype=np.int64)
        self.slot = np.zeros(nb, dtype=np.int64)
        self.axis = np.zeros((nb, 3))
        self.R_PF = np.tile(np.eye(3), (nb, 1, 1))
        self.p_PF = np.zeros((nb, 3))
        self.R_MB = np.tile(np.eye(3), (nb, 1, 1))
        self.p_MB = np.zeros((nb, 3))
        for j in range(plant.num_joints()):
            joint = plant.get_joint(JointIndex(j))
            b = int(joint.child_body().index()) - 1
            if joint is handles.floating_joint or joint.type_name() == "quaternion_floating":
                continue
            self.parent[b] = int(joint.parent_body().index()) - 1
            X_PF = joint.frame_on_parent().GetFixedPoseInBodyFrame()
            X_BM = joint.frame_on_child().GetFixedPoseInBodyFrame()
            X_MB = X_BM.inverse()
            self.R_PF[b], self.p_PF[b] = X_PF.rotation().matrix(), X_PF.translation()
            self.R_MB[b], self.p_MB[b] = X_MB.rotation().matrix(), X_MB.translation()
            if joint.type_name() == "revolute":
                self.jtype[b], self.axis[b] = REVOLUTE, joint.revolute_axis()
            elif joint.type_name() == "prismatic":
                self.jtype[b], self.axis[b] = PRISMATIC, joint.translation_axis()
            else:
                raise ValueError(f"unexpected joint type {joint.type_name()} of {joint.name()}")
            self.segment[b], self.slot[b] = slot_of_v[joint.velocity_start()]
        if np.any(self.parent[1:] >= np.arange(1, nb)) or np.any(self.parent[1:] < 0):
            raise ValueError("the tree must list parents before children")
        self.mass = np.zeros(nb)
        self.com = np.zeros((nb, 3))
        self.inertia_com = np.zeros((nb, 3, 3))
        for b in range(nb):
            M = plant.get_body(BodyIndex(b + 1)).default_spatial_inertia()
            self.mass[b] = M.get_mass()
            self.com[b] = M.get_com()
            self.inertia_com[b] = M.Shift(M.get_com()).CalcRotationalInertia().CopyToFullMatrix3()
        self.prop_body = np.zeros(6, dtype=np.int64)
        self.R_BP = np.zeros((6, 3, 3))
        self.p_BP = np.zeros((6, 3))
        for i, frame in enumerate(model._propeller_frames):
            X = frame.GetFixedPoseInBodyFrame()
            self.prop_body[i] = int(frame.body().index()) - 1
            self.R_BP[i], self.p_BP[i] = X.rotation().matrix(), X.translation()
        self.spin = np.array([propeller_spin_sign(i) for i in range(1, 7)])
        self.drag_ratio = float(model.drag_ratio)
        self.gravity = np.asarray(plant.gravity_field().gravity_vector(), float)
        self.lengths = np.asarray(handles.segment_lengths, float)
        self.stiffness = np.asarray(model.stiffness, float)
        self.damping = np.asarray(model.damping, float)
        self.rest_curvature = np.asarray(model.rest_curvature, float)
        if len(SOFT_ARMS) != 3 or len(self.lengths) != 6:
            raise ValueError("the compiled model assumes three soft arms of two segments each")

    def packed(self):
        """(ints, floats): the tree as two flat arrays (``_unpack`` reads them back as views).

        Two arguments instead of twenty-two: numba unboxes every array argument on
        every call (~0.3 us each), which at one call per plant step is worth saving.
        """
        ints = np.concatenate([[len(self.parent)], self.parent, self.jtype, self.segment, self.slot,
                               self.prop_body]).astype(np.int64)
        floats = np.concatenate([np.ravel(a) for a in (
            self.axis, self.R_PF, self.p_PF, self.R_MB, self.p_MB, self.mass, self.com, self.inertia_com,
            self.R_BP[:, :, 2], self.p_BP, self.spin, [self.drag_ratio], self.gravity, self.lengths,
            self.stiffness, self.damping, self.rest_curvature)]).astype(float)
        return ints, floats


@njit(cache=True)
def _unpack(ints, floats):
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
def _sinc_family(x):
    """(sinc, sinc', sinc'') at a scalar x; the Taylor series of ``pcc`` below its threshold."""
    if abs(x) < SERIES_THRESHOLD:
        x2 = x * x
        s0 = 1.0 + x2 * (-1.0 / 6 + x2 * (1.0 / 120 + x2 * (-1.0 / 5040 + x2 / 362880)))
        s1 = x * (-1.0 / 3 + x2 * (1.0 / 30 + x2 * (-1.0 / 840 + x2 * (1.0 / 45360 - x2 / 3991680))))
        s2 = -1.0 / 3 + x2 * (1.0 / 10 + x2 * (-1.0 / 168 + x2 * (1.0 / 6480 - x2 / 443520)))
        return s0, s1, s2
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
    (parent, jtype, segment, slot, axis, R_PF, p_PF, R_MB, p_MB, mass, com, inertia_com, prop_body, z_BP, p_BP,
     spin, drag_ratio, gravity, lengths, stiffness, damping, rest) = _unpack(ints, floats)
    nb = parent.shape[0]
    R_WB = quaternion_rotation(x[3:7])
    q = x[7:13]
    nu = x[13:25]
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
        s0[s], s1[s], s2[s] = _sinc_family(half[s])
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
    P[0] = x[0:3]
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
    return B, h, G, w, J_w, bias_w, R_WB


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
def task_accelerations(x, ref, R_WB, w, w_dot, kp, kv, kR, kw, k_arm):
    """The paper's nu = [nu_p, nu_R, nu_arm] (``SmorsControlLaw.task_accelerations``)."""
    R_d = ref[9:18].copy().reshape(3, 3)
    RtRd = np.ascontiguousarray(R_WB.T) @ R_d
    S = RtRd - RtRd.T
    e_R = 0.5 * np.array([S[2, 1], S[0, 2], S[1, 0]])
    e_w = RtRd @ ref[18:21] - x[16:19]
    out = np.empty(9)
    out[0:3] = kp * (ref[0:3] - x[0:3]) + kv * (ref[3:6] - x[13:16]) + ref[6:9]
    out[3:6] = kR * e_R + kw * e_w + ref[21:24]
    out[6:9] = k_arm[0] * (ref[24:27] - w) + k_arm[1] * (ref[27:30] - w_dot) + ref[30:33]
    return out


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
def allocation(ints, floats, config, x, ref):
    """(A, c, a_task, tau): the achieved task accelerations are A u' + c (``SmorsControlLaw``).

    config (``CONFIG_SIZE``): k_p, k_v, k_R, k_w (3 each), [k_p_arm, k_d_arm, k_imp, d_imp],
    the impedance arm's hover tendon torques (3), u_min, u_max, the QP task weights (9 each),
    then the flags impedance and bounded (1.0 or 0.0). PFL arms: u' = u (9 x 9 system);
    impedance arms: u' = the six thrusts, and tau are the impedance tendon torques.
    """
    kp, kv, kR, kw = config[0:3], config[3:6], config[6:9], config[9:12]
    k_arm, tendon_hover = config[12:16], config[16:19]
    u_min, u_max = config[19:28], config[28:37]
    B, h, G, w, J_w, bias_w, R_WB = model_terms(ints, floats, x)
    w_dot = J_w @ x[13:25]
    a_task = task_accelerations(x, ref, R_WB, w, w_dot, kp, kv, kR, kw, k_arm)
    tau = np.zeros(3)
    if config[46] != 0.0:
        for k in range(3):
            t = tendon_hover[k] + k_arm[2] * (ref[24 + k] - w[k]) + k_arm[3] * (ref[27 + k] - w_dot[k])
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
def control_law(ints, floats, config, x, ref):
    """(u (9), status): ``SmorsControlLaw`` with the status QP_EXACT, QP_SOLVED or QP_FAILED.

    QP_FAILED (the active-set QP reached no KKT point) leaves the clipped exact solution
    in u; the caller then solves the QP another way from ``allocation``.
    """
    A, c, target, tau = allocation(ints, floats, config, x, ref)
    n = target.shape[0]
    lo, hi, weights = config[19:19 + n], config[28:28 + n], config[37:37 + n]
    u = np.empty(9)
    u[6:] = tau
    exact = small_solve(A, target - c)[:, 0]
    status = QP_EXACT
    if config[47] != 0.0:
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
def reduced_from_plant(layout, plant_x):
    """The reduced state (25) of a plant state [q; v] (``systems.state.plant_state_layout``).

    [p_WB, quat_WB, q_arms = theta_1 + theta_4, v_B (world), w_B = R_WB^T w_WB, qdot_arms].
    """
    nq, fq, fv = layout[0], layout[2], layout[3]
    x = np.empty(25)
    q, v = plant_x[:nq], plant_x[nq:]
    x[0:3] = q[fq + 4:fq + 7]
    x[3:7] = q[fq:fq + 4]
    R = quaternion_rotation(q[fq:fq + 4])
    for s in range(6):
        x[7 + s] = q[layout[4 + s]] + q[layout[10 + s]]
        x[19 + s] = v[layout[16 + s]] + v[layout[22 + s]]
    x[13:16] = v[fv + 3:fv + 6]
    for k in range(3):
        x[16 + k] = R[0, k] * v[fv] + R[1, k] * v[fv + 1] + R[2, k] * v[fv + 2]
    return x


@njit(cache=True)
def control_law_from_plant(ints, floats, config, layout, plant_x, ref):
    """``control_law`` at the reduced state of a plant state (one compiled call per step)."""
    return control_law(ints, floats, config, reduced_from_plant(layout, plant_x), ref)


def warm_up() -> None:
    """Compile, or load from numba's cache, the entry points for the argument types the
    controller passes (C-contiguous 1-D int64/float64 arrays), without calling them.

    A process that forks workers (the energy sweep) calls this first, so that the workers
    inherit the machine code instead of each importing numba and loading the cache again.
    """
    from numba import types

    f1, i1 = types.float64[::1], types.int64[::1]
    control_law.compile((i1, f1, f1, f1, f1))
    control_law_from_plant.compile((i1, f1, f1, i1, f1, f1))
    allocation.compile((i1, f1, f1, f1, f1))
    reduced_from_plant.compile((i1, f1))
