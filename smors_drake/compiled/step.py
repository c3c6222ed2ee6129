"""The reduced plant's step, compiled (numba): the exact PCC dynamics stepped in 12 coordinates, tips in contact.

The MultibodyPlant (``model.plant``) holds the PCC manifold with SAP constraints: couplers and a chord
PD whose reaction on theta_1 comes a step late. Here there is no manifold to hold. The state is the
reduced state (``layout.REDUCED_STATE``: hub pose, six curvatures, nu), and every step solves

    B(q_n) (nu' - nu_n) = h [G(q_n) u - h(q_n, nu_n) - D (qdot' - qdot_n) + sum_tips J_C^T f_C(nu')]
    q' = q_n + h N(q_n) nu'

(semi-implicit Euler, the scheme of Drake's discrete plant: velocities implicit in damping and
contact, positions from the new velocities; the hub quaternion by the exact rotation exp(h w_B')).
B, h, G are the compiled reduced model's (``compiled.dynamics``), which tests hold to Drake's multibody
algorithms, so this plant and the MultibodyPlant model the same vehicle. The Drake system stepping with
these kernels is ``model.reduced_plant.ReducedPlant``; ``compiled.vehicle.compiled_vehicle`` packs their
vehicle arguments.

Contact: each tip pad is the same compliant hydroelastic sphere (radius R, modulus E, Hunt-Crossley
dissipation d, friction mu) against the rigid ground z = 0 as in ``model.geometry``, integrated in
closed form instead of on a tetrahedral mesh. The pressure field of a compliant sphere is
p = E (1 - r / R); on the contact disc z = 0 at depth delta the elastic normal force is

    F_e(delta) = 2 pi E (R^2/6 - c^2/2 + c^3/(3R)) = pi E delta^2 (1 - 2 delta / (3 R)),   c = R - delta,

the limit of the meshed field as its resolution goes to zero. It acts at the disc's centre (below the
sphere's centre), scaled by Hunt-Crossley (1 - d v_z) >= 0; friction is Coulomb's mu F_n, regularised
below ``stiction_mps``: f_t = -mu F_n v_t / sqrt(|v_t|^2 + v_s^2). Both are implicit in nu' (the depth
too: delta' = delta_n - h v_z'), solved by Newton's method with a backtracking line search. Only the
tips touch the ground: the hub and rotor discs are judged against it (``evaluation``), not in contact.
"""

import math

import numpy as np
from numba import njit

from smors_drake.compiled.dynamics import body_kinematics, quaternion_rotation, sinc_family, unpack_tree
from smors_drake.layout import REDUCED_STATE

_P, _QUAT, _Q_ARMS = REDUCED_STATE.start("p_WB"), REDUCED_STATE.start("quat_WB"), REDUCED_STATE.start("q_arms")
_NU = REDUCED_STATE.start("v_WB")
N_TIPS = 3
MAX_NEWTON_ITERATIONS = 30
NEWTON_TOLERANCE = 1e-8  # on a full Newton step [m/s, rad/s]: moves a position by < 1e-10 m per step


@njit(cache=True)
def sphere_plane_force(depth, radius, modulus):
    """(F_e [N], dF_e / d depth [N/m]) of a compliant hydroelastic sphere pressed ``depth`` into a rigid
    plane (module docstring); zero out of contact, and at most the force at depth = radius."""
    if depth <= 0.0:
        return 0.0, 0.0
    if depth > radius:
        depth = radius
    fe = math.pi * modulus * depth * depth * (1.0 - 2.0 * depth / (3.0 * radius))
    return fe, math.pi * modulus * (2.0 * depth - 2.0 * depth * depth / radius)


def sphere_plane_force_N(depth_m, radius_m, modulus_Pa) -> float:
    """Elastic normal force [N] of the compliant sphere pressed ``depth_m`` into the ground."""
    return sphere_plane_force(float(depth_m), float(radius_m), float(modulus_Pa))[0]


@njit(cache=True)
def _contact(v_c, depth0, h, radius, modulus, dissipation, mu, v_s):
    """(f (3), df/dv (3 x 3)) of one tip at contact-point velocity v_c (world), depth0 at the step's start;
    the depth at the step's end is depth0 - h v_z."""
    f = np.zeros(3)
    dfdv = np.zeros((3, 3))
    depth = depth0 - h * v_c[2]
    if depth <= 0.0:
        return f, dfdv
    fe, dfe = sphere_plane_force(depth, radius, modulus)
    hc = 1.0 - dissipation * v_c[2]
    if hc <= 0.0:
        return f, dfdv
    fn = fe * hc
    dfn = -h * dfe * hc - dissipation * fe  # dF_n / dv_z
    s = math.sqrt(v_c[0] * v_c[0] + v_c[1] * v_c[1] + v_s * v_s)
    for i in range(2):
        f[i] = -mu * fn * v_c[i] / s
        for k in range(2):
            dfdv[i, k] = -mu * fn * ((1.0 if i == k else 0.0) / s - v_c[i] * v_c[k] / (s * s * s))
        dfdv[i, 2] = -mu * v_c[i] / s * dfn
    f[2] = fn
    dfdv[2, 2] = dfn
    return f, dfdv


@njit(cache=True)
def step_residual(nu, nu0, B, rhs, damping, h, p_tip, Jv, Jw, depth0, contact, forces, jac):
    """Residual B (nu - nu0) + h D (qdot - qdot0) - h rhs - h sum J_C^T f_C(nu); its Jacobian into ``jac``,
    the tip forces into ``forces`` (3, 3)."""
    radius, modulus, dissipation, mu, v_s = contact[0], contact[1], contact[2], contact[3], contact[4]
    r = B @ (nu - nu0) - h * rhs
    jac[:, :] = B
    for s in range(6):
        r[6 + s] += h * damping[s] * (nu[6 + s] - nu0[6 + s])
        jac[6 + s, 6 + s] += h * damping[s]
    JC = np.empty((3, 12))
    for k in range(N_TIPS):
        forces[k, :] = 0.0
        # contact point C on the ground below the centre: r_C = (0, 0, -z_c), v_C = v_c + w x r_C
        zc = p_tip[k, 2]
        for c in range(12):
            JC[0, c] = Jv[k, 0, c] - zc * Jw[k, 1, c]
            JC[1, c] = Jv[k, 1, c] + zc * Jw[k, 0, c]
            JC[2, c] = Jv[k, 2, c]
        v_c = JC @ nu
        f, dfdv = _contact(v_c, depth0[k], h, radius, modulus, dissipation, mu, v_s)
        forces[k, :] = f
        r -= h * (JC.T @ f)
        jac -= h * (JC.T @ (dfdv @ JC))
    return r


@njit(cache=True)
def _quaternion_step(quat, w_B, h):
    """quat exp(h w_B / 2) (w, x, y, z): the exact rotation at constant body rate over the step."""
    angle = h * math.sqrt(w_B[0] * w_B[0] + w_B[1] * w_B[1] + w_B[2] * w_B[2])
    if angle < 1e-12:
        dq = np.array([1.0, 0.5 * h * w_B[0], 0.5 * h * w_B[1], 0.5 * h * w_B[2]])
    else:
        k = math.sin(0.5 * angle) / angle * h
        dq = np.array([math.cos(0.5 * angle), k * w_B[0], k * w_B[1], k * w_B[2]])
    a, b = quat, dq
    out = np.array([
        a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
        a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
        a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
        a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
    ])
    return out / math.sqrt(out @ out)


@njit(cache=True)
def reduced_plant_step(ints, floats, tips, contact, x, u, h):
    """(x', tip forces (3, 3) world [N], Newton iterations, converged, the tip spheres' centres at x (3, 3),
    world [m]: the forces act below them) of one step h from reduced state x
    with inputs u (6 thrusts [N], 3 tendon torques [N m], optionally then a force [N] at the hub frame's
    origin, world frame: its generalized force is itself on v_B), as the module docstring. ``tips``: tree indices
    of the three tip bodies; ``contact``: [R, E, d, mu, v_s]. Converged: a full Newton step (no line
    search) smaller than NEWTON_TOLERANCE."""
    damping = unpack_tree(ints, floats)[20]
    B, hh, G, p_tip, Jv, Jw = body_kinematics(ints, floats, x, tips)
    nu0 = x[_NU:_NU + 12].copy()
    rhs = G @ u[:9] - hh  # hh holds D qdot_n: the implicit damping term adds D (qdot' - qdot_n)
    if u.shape[0] > 9:  # a force at O_B in W: v_B is O_B's velocity in W, so J^T F = [F; 0]
        for i in range(3):
            rhs[i] += u[9 + i]
    depth0 = np.empty(N_TIPS)
    for k in range(N_TIPS):
        depth0[k] = contact[0] - p_tip[k, 2]
    forces = np.zeros((N_TIPS, 3))
    # Free motion, (B + h D)(nu' - nu_n) = h rhs: if no tip ends the step below the ground with it, the
    # contact forces are zero there and it solves the whole step exactly (most steps of a flight)
    A = B.copy()
    for s in range(6):
        A[6 + s, 6 + s] += h * damping[s]
    nu_free = nu0 + np.linalg.solve(A, h * rhs)
    free = True
    for k in range(N_TIPS):
        v_z = 0.0
        for c in range(12):
            v_z += Jv[k, 2, c] * nu_free[c]
        if depth0[k] - h * v_z > 0.0:
            free = False
    if free:
        return _advance(x, nu_free, h), forces, 1, True, p_tip
    trial_forces = np.zeros((N_TIPS, 3))
    jac = np.empty((12, 12))
    trial_jac = np.empty((12, 12))
    nu = nu0.copy()  # the step's initial velocity: at rest and in slow contact it is nearly the answer
    r = step_residual(nu, nu0, B, rhs, damping, h, p_tip, Jv, Jw, depth0, contact, forces, jac)
    iterations = 0
    converged = False
    for it in range(MAX_NEWTON_ITERATIONS):
        iterations = it + 1
        dnu = -np.linalg.solve(jac, r)
        if np.max(np.abs(dnu)) < NEWTON_TOLERANCE:  # the full Newton step is negligible: converged
            nu = nu + dnu
            r = step_residual(nu, nu0, B, rhs, damping, h, p_tip, Jv, Jw, depth0, contact, forces, jac)
            converged = True
            break
        norm0 = math.sqrt(r @ r)
        alpha = 1.0
        for _ in range(40):  # backtracking on |r|: regularised friction near stiction is strongly curved
            trial = nu + alpha * dnu
            r_trial = step_residual(trial, nu0, B, rhs, damping, h, p_tip, Jv, Jw, depth0, contact, trial_forces,
                                    trial_jac)
            if math.sqrt(r_trial @ r_trial) <= (1.0 - 1e-4 * alpha) * norm0 or alpha < 1e-9:
                break
            alpha *= 0.5
        nu, r = trial, r_trial
        forces[:, :] = trial_forces
        jac[:, :] = trial_jac
    return _advance(x, nu, h), forces, iterations, converged, p_tip


@njit(cache=True)
def _advance(x, nu, h):
    """The state after a step h with the new velocities nu: q' = q + h N(q) nu'."""
    out = x.copy()
    out[_NU:_NU + 12] = nu
    for i in range(3):
        out[_P + i] = x[_P + i] + h * nu[i]
    out[_QUAT:_QUAT + 4] = _quaternion_step(x[_QUAT:_QUAT + 4], nu[3:6], h)
    for s in range(6):
        out[_Q_ARMS + s] = x[_Q_ARMS + s] + h * nu[6 + s]
    return out


@njit(cache=True)
def plant_step(ints, floats, tips, contact, index, lengths, x, u, h, substeps):
    """``substeps`` steps of ``reduced_plant_step``, h / substeps each, the inputs held, and what the system
    outputs after them: (x', tip contact (18: the tip forces averaged over the substeps, i.e. their impulse
    over h, then where each acted in the last substep it touched, zero where none), plant state [q; v] on the manifold
    (``augmented_plant_state``), Newton iterations, converged)."""
    dt = h / substeps
    mean = np.zeros((N_TIPS, 3))
    iterations = 0
    converged = True
    centres = np.zeros((N_TIPS, 3))
    forces = np.zeros((N_TIPS, 3))
    touched = np.zeros(N_TIPS, dtype=np.bool_)
    for _ in range(substeps):
        x, forces, n, ok, step_centres = reduced_plant_step(ints, floats, tips, contact, x, u, dt)
        iterations += n
        converged = converged and ok
        mean += forces / substeps
        for k in range(N_TIPS):
            if forces[k, 2] > 0.0:  # where the tip last touched within the step
                touched[k] = True
                centres[k] = step_centres[k]
    tip_contact = np.zeros(6 * N_TIPS)
    for k in range(N_TIPS):
        for i in range(3):
            tip_contact[3 * k + i] = mean[k, i]
        if touched[k]:  # the disc's centre, below the sphere's, on the ground
            tip_contact[9 + 3 * k] = centres[k, 0]
            tip_contact[9 + 3 * k + 1] = centres[k, 1]
    return x, tip_contact, augmented_plant_state(index, lengths, x), iterations, converged


@njit(cache=True)
def augmented_plant_state(index, lengths, x):
    """The MultibodyPlant state [q; v] (``index``: ``plant_state_index``) on the PCC manifold at reduced
    state x: ``model.reduced.augmented_positions`` and ``velocity_map`` compiled (tested equal)."""
    nq, nv, fq, fv = index[0], index[1], index[2], index[3]
    qi = index[4:28].reshape(6, 4)
    vi = index[28:52].reshape(6, 4)
    out = np.zeros(nq + nv)
    quat = x[_QUAT:_QUAT + 4]
    quat = quat / math.sqrt(quat @ quat)
    out[fq:fq + 4] = quat
    out[fq + 4:fq + 7] = x[_P:_P + 3]
    R = quaternion_rotation(quat)
    w_B = x[_NU + 3:_NU + 6]
    for i in range(3):
        out[nq + fv + i] = R[i, 0] * w_B[0] + R[i, 1] * w_B[1] + R[i, 2] * w_B[2]
        out[nq + fv + 3 + i] = x[_NU + i]
    for s in range(6):
        half = 0.5 * x[_Q_ARMS + s]
        qd = x[_NU + 6 + s]
        s0, s1, _ = sinc_family(half)
        L = lengths[s]
        out[qi[s, 0]] = out[qi[s, 3]] = half
        out[qi[s, 1]] = out[qi[s, 2]] = 0.5 * L * s0
        out[nq + vi[s, 0]] = out[nq + vi[s, 3]] = 0.5 * qd
        out[nq + vi[s, 1]] = out[nq + vi[s, 2]] = 0.25 * L * s1 * qd
    return out


def plant_state_index(handles) -> np.ndarray:
    """[nq, nv, floating position start, its velocity start, the (6, 4) position and (6, 4) velocity
    indices of [theta_1, d_2, d_3, theta_4] per segment] of a PCC MultibodyPlant (int64)."""
    fj = handles.floating_joint
    return np.concatenate([[handles.nq, handles.nv, fj.position_start(), fj.velocity_start()],
                           np.ravel(handles.segment_q_indices), np.ravel(handles.segment_v_indices)]).astype(np.int64)
