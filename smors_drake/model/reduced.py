"""Reduced PCC dynamics of SMORS by dynamically consistent projection.

The 12 reduced coordinates follow the paper, q = [p_B, eta, q_{1,1}, q_{2,1},
q_{1,3}, q_{2,3}, q_{1,5}, q_{2,5}] (arm-major, segment-minor). The generalized
velocity is the quasi-velocity

    nu = [v_B (world, m/s), w_B (body angular velocity, rad/s), qdot_arms (rad/s)],

which has no singularity anywhere on SO(3): the orientation is carried by a unit
quaternion (or R_B) and integrated with R_B' = R_B [w_B]x. A minimal chart
(roll-pitch-yaw, singular at pitch = +-90 deg) is used only where a 12-state
linear model is asked for (hover linearisation), never in the controller.

With the augmented plant velocities v = J(q) nu (J is 30 x 12: the quaternion
joint's world angular velocity R_B w_B, the hub velocity, and J_m(q) qdot per
segment), the Euler-Lagrange terms are

    B_q = J^T M J,   C_q nu = J^T (M Jdot nu + c(x)),   g_q = -J^T tau_g,

plus the bending elasticity K (q - q0) and damping D qdot, and the input map
G(q) for u = [f_1..f_6, tau_1, tau_2, tau_3]:

    G[:, i]     = J_Pi^T [(-1)^(i-1) c_f^tau z_Pi ; z_Pi]   (eqs. propell_force/_drag)
    G[:, 6 + k] = 1 on both segment coordinates of soft arm k (tendon torque).

All of it is computed from an unconstrained continuous copy of the same plant
(``add_smors`` with the same parameters), so one parameter set gives both views.
"""

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable

from smors_drake import pcc
from smors_drake.model.plant import SmorsPlantHandles, add_smors, finalize
from smors_drake.params import STANDARD_GRAVITY_MPS2, VehicleParams
from smors_drake.pcc import SOFT_ARMS
from smors_drake.so3 import rotation_from_quaternion

N_BODY = 6
N_ARM = 6
N_REDUCED = N_BODY + N_ARM
N_INPUTS = 9  # six thrusts, three tendon torques
ARM_COORDINATE_NAMES = tuple(f"q_{j}_{i}" for i in SOFT_ARMS for j in (1, 2))


def _dtype(*arrays):
    return object if any(np.asarray(a).dtype == object for a in arrays) else float


def generic_solve(A, b):
    """Solve A x = b for float or AutoDiffXd arrays.

    For AutoDiffXd the solve runs on the values and the derivatives are carried
    by hand, dx = A^-1 (db - dA x) (np.linalg.solve rejects object arrays).
    """
    A, b = np.asarray(A), np.asarray(b)
    if A.dtype != object and b.dtype != object:
        return np.linalg.solve(A, b)
    from pydrake.autodiffutils import AutoDiffXd, ExtractGradient, ExtractValue, InitializeAutoDiff

    A = np.vectorize(lambda e: e if isinstance(e, AutoDiffXd) else AutoDiffXd(float(e)), otypes=[object])(A)
    b = np.vectorize(lambda e: e if isinstance(e, AutoDiffXd) else AutoDiffXd(float(e)), otypes=[object])(b)
    vector = b.ndim == 1
    B = b.reshape(len(b), -1)
    Av, Bv = ExtractValue(A), ExtractValue(B)
    X = np.linalg.solve(Av, Bv)
    nd = max([len(e.derivatives()) for e in A.flat] + [len(e.derivatives()) for e in B.flat])
    if nd == 0:
        return X.ravel() if vector else X
    dA = _padded_gradient(A, nd, ExtractGradient)  # (n*n, nd), column-major
    dB = _padded_gradient(B, nd, ExtractGradient)
    n, m = B.shape
    dX = np.zeros((n * m, nd))
    for k in range(nd):
        dAk = dA[:, k].reshape(n, n, order="F")
        dBk = dB[:, k].reshape(n, m, order="F")
        dX[:, k] = np.linalg.solve(Av, dBk - dAk @ X).ravel(order="F")
    out = InitializeAutoDiff(X, dX)
    return out.ravel() if vector else out


def _padded_gradient(M, nd, extract):
    from pydrake.autodiffutils import AutoDiffXd

    padded = np.vectorize(
        lambda e: e if len(e.derivatives()) == nd else AutoDiffXd(e.value(), np.zeros(nd)), otypes=[object]
    )(M)
    return extract(padded)


def quaternion_rate(quat_wxyz, w_B) -> np.ndarray:
    """d/dt quat = 1/2 quat (x) [0, w_B] for a body-frame angular velocity."""
    w, x, y, z = quat_wxyz
    p, q, r = w_B
    return 0.5 * np.array(
        [-x * p - y * q - z * r, w * p + y * r - z * q, w * q + z * p - x * r, w * r + x * q - y * p]
    )


class ReducedState:
    """A reduced state: p_WB [m], quat_WB [w x y z], q_arms [rad], nu (12)."""

    __slots__ = ("p_WB", "quat_WB", "q_arms", "nu")

    def __init__(self, p_WB, quat_WB, q_arms, nu=None):
        dt = _dtype(p_WB, quat_WB, q_arms, np.zeros(0) if nu is None else nu)
        self.p_WB = np.asarray(p_WB, dtype=dt)
        self.quat_WB = np.asarray(quat_WB, dtype=dt)
        self.q_arms = np.asarray(q_arms, dtype=dt)
        self.nu = np.zeros(N_REDUCED) if nu is None else np.asarray(nu, dtype=dt)

    @property
    def R_WB(self) -> np.ndarray:
        return rotation_from_quaternion(self.quat_WB)


def augmented_positions(handles: SmorsPlantHandles, state: ReducedState) -> np.ndarray:
    """Plant positions xi = m(q) for a reduced configuration (any SMORS PCC plant)."""
    q = np.zeros(handles.nq, dtype=_dtype(state.quat_WB, state.q_arms, state.p_WB))
    fq = handles.floating_joint.position_start()
    q[fq : fq + 4] = state.quat_WB / np.sqrt(state.quat_WB @ state.quat_WB)
    q[fq + 4 : fq + 7] = state.p_WB
    q[handles.segment_q_indices] = pcc.augmentation(state.q_arms, handles.segment_lengths)
    return q


def velocity_map(handles: SmorsPlantHandles, state: ReducedState):
    """(J, Jdot_nu): plant velocities v = J nu and the bias Jdot nu (30 and 30 x 12)."""
    nv = handles.nv
    dt = _dtype(state.quat_WB, state.q_arms, state.nu)
    J = np.zeros((nv, N_REDUCED), dtype=dt)
    Jdot_nu = np.zeros(nv, dtype=dt)
    fv = handles.floating_joint.velocity_start()
    J[fv : fv + 3, 3:6] = state.R_WB  # w_WB_W = R_WB w_B (and d/dt adds R [w]x w = 0)
    J[fv + 3 : fv + 6, 0:3] = np.eye(3)
    qdot = state.nu[N_BODY:]
    rows, lengths = handles.segment_v_indices, handles.segment_lengths
    cols = N_BODY + np.arange(N_ARM)[:, None]
    J[rows, cols] = pcc.augmentation_jacobian(state.q_arms, lengths)
    Jdot_nu[rows] = pcc.augmentation_jacobian_dot(state.q_arms, qdot, lengths) * qdot[:, None]
    return J, Jdot_nu


class ReducedPccModel:
    """Reduced SMORS dynamics B_q nu' + C_q nu + g_q + K (q-q0) + D qdot = G u + J_e^T f_e.

    Construct once per parameter set; ``set_state`` then evaluates the plant
    once and each accessor returns the terms at that state. One full set of
    terms costs ~0.1-0.2 ms (Drake's O(n) multibody algorithms plus 30 x 12
    numpy products).
    """

    def __init__(self, params: VehicleParams, scalar=float, gravity_mps2: float = STANDARD_GRAVITY_MPS2):
        """``scalar``: float, or "autodiff" for AutoDiffXd derivatives (e.g. linearisation);
        ``gravity_mps2``: the scenario's gravity (along -z_W)."""
        if scalar not in (float, "autodiff"):
            raise ValueError(f"scalar must be float or 'autodiff', got {scalar!r}")
        self.params = params
        self.gravity_mps2 = gravity_mps2
        plant = MultibodyPlant(0.0)
        plant.mutable_gravity_field().set_gravity_vector([0, 0, -gravity_mps2])
        self.handles = finalize(add_smors(plant, params, "pcc"))
        if scalar is not float:
            plant = plant.ToAutoDiffXd()
        self.scalar = scalar
        self.plant = plant
        self.context = plant.CreateDefaultContext()
        h = self.handles
        self._propeller_frames = [plant.get_frame(h.propeller_frames[i].index()) for i in range(1, 7)]
        self._tip_frames = [plant.get_frame(h.tip_frames[i].index()) for i in SOFT_ARMS]
        self._hub_frame = plant.get_frame(h.hub.body_frame().index())
        self.stiffness = np.array(params.per_segment("bending_stiffness_Nm_per_rad"))
        self.damping = np.array(params.per_segment("bending_damping_Nms_per_rad"))
        self.rest_curvature = np.array(params.per_segment("rest_curvature_rad"))
        r = params.rotor
        self.spin = np.array([pcc.propeller_spin_sign(i) for i in range(1, 7)])
        self.drag_ratio = r.drag_torque_ratio_m
        self.state = None
        self._J = None
        self._Jdot_nu = None
        self._mass = None

    # ------------------------------------------------------------------ state
    def set_state(self, state: ReducedState) -> None:
        self.state = state
        self._J, self._Jdot_nu = velocity_map(self.handles, state)
        self.plant.SetPositions(self.context, augmented_positions(self.handles, state))
        self.plant.SetVelocities(self.context, self._J @ state.nu)
        self._mass = None

    @property
    def J(self) -> np.ndarray:
        """v_plant = J nu, 30 x 12."""
        return self._J

    # ------------------------------------------------------------------ terms
    def plant_mass_matrix(self) -> np.ndarray:
        if self._mass is None:
            self._mass = self.plant.CalcMassMatrix(self.context)
        return self._mass

    def mass_matrix(self) -> np.ndarray:
        """B_q = J^T M J (12 x 12, symmetric positive definite)."""
        J = self._J
        return J.T @ self.plant_mass_matrix() @ J

    def coriolis(self) -> np.ndarray:
        """C_q(q, nu) nu = J^T (M Jdot nu + c) [N, N m]."""
        c = self.plant.CalcBiasTerm(self.context)
        return self._J.T @ (self.plant_mass_matrix() @ self._Jdot_nu + c)

    def gravity(self) -> np.ndarray:
        """g_q = -J^T tau_g (left-hand side convention)."""
        return -self._J.T @ self.plant.CalcGravityGeneralizedForces(self.context)

    def elastic(self) -> np.ndarray:
        """K (q - q0) on the arm coordinates, zero on the body (12)."""
        out = np.zeros(N_REDUCED, dtype=self.state.q_arms.dtype)
        out[N_BODY:] = self.stiffness * (self.state.q_arms - self.rest_curvature)
        return out

    def dissipation(self) -> np.ndarray:
        """D qdot on the arm coordinates (12)."""
        out = np.zeros(N_REDUCED, dtype=self.state.nu.dtype)
        out[N_BODY:] = self.damping * self.state.nu[N_BODY:]
        return out

    def elastic_energy(self) -> float:
        return 0.5 * float(np.sum(self.stiffness * (self.state.q_arms - self.rest_curvature) ** 2))

    def kinetic_energy(self) -> float:
        nu = self.state.nu
        return 0.5 * float(nu @ self.mass_matrix() @ nu)

    def propeller_jacobian(self, i: int) -> np.ndarray:
        """6 x 12 spatial-velocity Jacobian [w; v] (world) of propeller frame P_i w.r.t. nu."""
        frame = self._propeller_frames[i - 1]
        w = self.plant.world_frame()
        Jv = self.plant.CalcJacobianSpatialVelocity(self.context, JacobianWrtVariable.kV, frame, np.zeros(3), w, w)
        return Jv @ self._J

    def input_matrix(self) -> np.ndarray:
        """G(q), 12 x 9: generalized force of u = [f_1..f_6 (N), tau_1..tau_3 (N m)].

        The rotor wrench is constant in its propeller frame P, [(-1)^(i-1) c_f^tau e_3; e_3],
        so its generalized force is J_P^T of that wrench with J_P expressed in P: only the
        rows of w_z and v_z are needed.
        """
        plant, ctx, kV = self.plant, self.context, JacobianWrtVariable.kV
        w = plant.world_frame()
        rows = []
        for i, frame in enumerate(self._propeller_frames):
            Jv = plant.CalcJacobianSpatialVelocity(ctx, kV, frame, np.zeros(3), w, frame)
            rows.append(self.spin[i] * self.drag_ratio * Jv[2] + Jv[5])
        G_rot = np.array(rows) @ self._J  # 6 x 12
        G = np.zeros((N_REDUCED, N_INPUTS), dtype=G_rot.dtype)
        G[:, :6] = G_rot.T
        for k in range(3):
            G[N_BODY + 2 * k : N_BODY + 2 * k + 2, 6 + k] = 1.0
        return G

    def end_effector_jacobian(self) -> np.ndarray:
        """J_e, 9 x 12: stacked translational Jacobians (world) of the three tips."""
        w = self.plant.world_frame()
        rows = []
        for frame in self._tip_frames:
            Jt = self.plant.CalcJacobianTranslationalVelocity(
                self.context, JacobianWrtVariable.kV, frame, np.zeros(3), w, w
            )
            rows.append(Jt @ self._J)
        return np.vstack(rows)

    def arm_tip_depth_task(self):
        """(w, J_w, bias): depth of each soft-arm tip below its root in its bending
        plane, w_i = -z_B of the tip [m] (the "second component" of eq. endeffpos),
        its Jacobian w.r.t. nu (3 x 12) and the bias w'' - J_w nu' (3), from the plant
        (tip Jacobian and bias relative to the hub)."""
        plant, ctx, hub = self.plant, self.context, self._hub_frame
        w, rows, bias = [], [], []
        for frame in self._tip_frames:
            w.append(-frame.CalcPose(ctx, hub).translation()[2])
            Jt = plant.CalcJacobianTranslationalVelocity(ctx, JacobianWrtVariable.kV, frame, np.zeros(3), hub, hub)
            a = plant.CalcBiasTranslationalAcceleration(ctx, JacobianWrtVariable.kV, frame, np.zeros(3), hub, hub)
            rows.append(-Jt[2] @ self._J)
            bias.append(-(a[2, 0] if np.ndim(a) == 2 else a[2]) - Jt[2] @ self._Jdot_nu)
        return np.array(w), np.vstack(rows), np.array(bias)

    def forward_dynamics(self, u=None, f_tips=None) -> np.ndarray:
        """nu' for inputs u (9) and world tip forces f_tips (9), at the set state."""
        rhs = -self.coriolis() - self.gravity() - self.elastic() - self.dissipation()
        if u is not None:
            rhs = rhs + self.input_matrix() @ u
        if f_tips is not None:
            rhs = rhs + self.end_effector_jacobian().T @ f_tips
        return generic_solve(self.mass_matrix(), rhs)

    def spatial_momentum_W(self):
        """Total spatial momentum about the world origin (SpatialMomentum)."""
        return self.plant.CalcSpatialMomentumInWorldAboutPoint(self.context, np.zeros(3))


def configuration_rate(state: ReducedState) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(p_WB', quat_WB', q_arms') from nu."""
    nu = state.nu
    return nu[0:3], quaternion_rate(state.quat_WB, nu[3:6]), nu[N_BODY:]

