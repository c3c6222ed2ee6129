"""The paper's closed-loop control law (section Control), made well posed.

Body errors (eqs. positionError .. attVelError) and the task accelerations

    nu_p = k_p e_p + k_v e_v + a_d,      nu_R = k_R e_R + k_w e_w + wdot_d,
    nu_arm,i = k_p,arm (w_d,i - w_i) + k_d,arm (w_d,i' - w_i') (+ w_d,i''),

with w_i the tip depth of soft arm i (the second component of eq. endeffpos).

**Why not u = G^+ (B_q nu + C_q qdot + g_q) literally.** The paper's nu has 9
entries (6 body + 1 per arm) while B_q is 12 x 12: each arm has two segment
curvatures but one task. We use partial feedback linearisation: the 12
accelerations nu' and the 9 inputs u are solved together from

    B_q nu' + h = G u                    (12 equations of motion)
    T nu' + bias = [nu_p, nu_R, nu_arm]  (9 task equations)

with h = C_q nu + g_q + K (q - q0) + D qdot and T = [I_6 0; J_w]. Eliminating
nu' gives A u = a_task - c with A = T B_q^-1 G (9 x 9) and c = bias - T B_q^-1 h.
A is square, so the paper's Moore-Penrose pseudo-inverse is its inverse
wherever the vehicle is fully actuated (``pinv`` keeps it defined near a
singular A). The three remaining arm motions (q_1 against q_2 at a fixed tip
depth) are the zero dynamics; the arms' elasticity and damping keep them stable.

**Bounded allocation** (the paper's future work): when the exact u leaves
[f_min, f_max]^6 x [-tau_max, tau_max]^3, a QP (Drake MathematicalProgram)
minimises the weighted task error |W^(1/2) (A u + c - a_task)|^2 within the
limits. When no limit is active it returns the pseudo-inverse solution itself.

Two implementations of one law: ``SmorsControlLaw.__call__`` evaluates the model
through Drake (``ReducedPccModel``, any scalar: AutoDiffXd for linearisation), the
reference implementation; ``evaluate`` runs the same law compiled
(``compiled.law``, called through ``compiled.vehicle.CompiledLaw``), the hot path of the controller system.
"""

import numpy as np
from pydrake.solvers import MathematicalProgram, Solve

from smors_drake.control.gains import ALLOCATIONS, ARM_CONTROLS, ContactLaw, ControllerGains
from smors_drake.control.references import Reference
from smors_drake.layout import REDUCED_STATE
from smors_drake.model.reduced import N_BODY, N_INPUTS, ReducedPccModel, ReducedState, generic_solve
from smors_drake.params import STANDARD_GRAVITY_MPS2, VehicleParams
from smors_drake.so3 import attitude_error

REDUCED_STATE_SIZE = REDUCED_STATE.size


def reduced_state_from_vector(x) -> ReducedState:
    """A ``ReducedState`` viewing a flat reduced state (``layout.REDUCED_STATE``)."""
    x = np.asarray(x)
    p, quat, q_arms = (REDUCED_STATE.get(x, k) for k in ("p_WB", "quat_WB", "q_arms"))
    return ReducedState(p, quat, q_arms, x[REDUCED_STATE.start("v_WB"):])


def reduced_state_to_vector(state: ReducedState) -> np.ndarray:
    """The flat reduced state (``layout.REDUCED_STATE``) of a ``ReducedState``."""
    return np.concatenate([state.p_WB, state.quat_WB, state.q_arms, state.nu])


class SmorsControlLaw:
    """The control law as a function (state, reference) -> u; float or AutoDiffXd."""

    def __init__(self, params: VehicleParams, gains: ControllerGains, allocation: str = "pseudoinverse",
                 scalar=float, tendon_hover_Nm=None, gravity_mps2: float = STANDARD_GRAVITY_MPS2,
                 contact_law: ContactLaw | None = None):
        if allocation not in ALLOCATIONS:
            raise ValueError(f"allocation must be one of {ALLOCATIONS}, got {allocation!r}")
        if gains.arm_control not in ARM_CONTROLS:
            raise ValueError(f"arm_control must be one of {ARM_CONTROLS}, got {gains.arm_control!r}")
        # feedforward of the impedance arm: the hover-trim tendon torques
        self.tendon_hover = np.zeros(3) if tendon_hover_Nm is None else np.asarray(tendon_hover_Nm, float)
        self.params, self.gains, self.allocation = params, gains, allocation
        self.contact_law = contact_law or ContactLaw()
        self.gravity_mps2 = gravity_mps2
        self.model = ReducedPccModel(params, scalar, gravity_mps2=gravity_mps2)
        r, a = params.rotor, params.soft_arm
        self.u_min = np.array([r.thrust_min_N] * 6 + [-a.tendon_torque_max_Nm] * 3)
        self.u_max = np.array([r.thrust_max_N] * 6 + [a.tendon_torque_max_Nm] * 3)
        g = gains
        self._kp, self._kv = np.asarray(g.k_p, float), np.asarray(g.k_v, float)
        self._kR, self._kw = np.asarray(g.k_R, float), np.asarray(g.k_w, float)
        wp, wr, wa = g.bounded_task_weights
        self._weights = np.array([wp] * 3 + [wr] * 3 + [wa] * 3)
        self.last_qp_used = False
        self.compiled = None  # the compiled law (``compiled.vehicle.CompiledLaw``), for float only
        if scalar is float:
            from smors_drake.compiled.vehicle import CompiledLaw

            # compiles (first use on a machine) or loads the compiled law now, not inside the first step
            self.compiled = CompiledLaw(self.model, self.config_vector())

    def config_vector(self) -> np.ndarray:
        """The compiled law's configuration (``layout.CONTROL_CONFIG``)."""
        from smors_drake.compiled.vehicle import control_config

        return control_config(self.gains, self.contact_law, self.u_min, self.u_max, self._weights, self.tendon_hover,
                              self.allocation == "bounded", self.gravity_mps2)

    def task_accelerations(self, state: ReducedState, ref: Reference, w, w_dot, phase=0.0):
        """The paper's nu = [nu_p, nu_R, nu_arm] (9), blended with the contact law (``ContactLaw``)
        by the contact phase s = ``phase`` in [0, 1]."""
        R = state.R_WB
        v, w_B = state.nu[0:3], state.nu[3:6]
        e_p = ref.p_d - state.p_WB
        e_v = ref.v_d - v
        e_R = attitude_error(R, ref.R_d)
        e_w = (R.T @ ref.R_d) @ ref.w_d - w_B
        nu_p = self._kp * e_p + self._kv * e_v + ref.a_d
        nu_R = self._kR * e_R + self._kw * e_w + ref.wdot_d
        if phase > 0:
            law = self.contact_law
            contact_p = np.asarray(law.position_feedback_scale) * (self._kp * e_p + self._kv * e_v) + np.asarray(
                law.acceleration_scale) * ref.a_d + np.array([0.0, 0.0, (law.hold_weight_fraction - 1.0)
                                                              * self.gravity_mps2])
            contact_R = law.attitude_feedback_scale * (self._kR * e_R + self._kw * e_w) + ref.wdot_d
            nu_p = (1.0 - phase) * nu_p + phase * contact_p
            nu_R = (1.0 - phase) * nu_R + phase * contact_R
        g = self.gains
        nu_arm = g.k_p_arm * (ref.w_end_d - w) + g.k_d_arm * (ref.w_end_dot_d - w_dot) + ref.w_end_ddot_d
        return np.concatenate([nu_p, nu_R, nu_arm])

    def _model_terms(self, state: ReducedState):
        """(B_q, h, G, w, J_w, bias_w) at ``state``: h = C_q nu + g_q + K (q - q0) + D qdot."""
        m = self.model
        m.set_state(state)
        h = m.coriolis() + m.gravity() + m.elastic() + m.dissipation()
        return (m.mass_matrix(), h, m.input_matrix(), *m.arm_tip_depth_task())

    def allocation_problem(self, state: ReducedState, ref: Reference, phase=0.0):
        """(A, c, a_task): the achieved task accelerations are A u + c."""
        B, h, G, w, J_w, bias_w = self._model_terms(state)
        a_task = self.task_accelerations(state, ref, w, J_w @ state.nu, phase)
        sol = generic_solve(B, np.column_stack([G, h]))  # B^-1 [G h]
        Binv_G, Binv_h = sol[:, :N_INPUTS], sol[:, N_INPUTS]
        A = np.vstack([Binv_G[:N_BODY], J_w @ Binv_G])
        c = np.concatenate([-Binv_h[:N_BODY], bias_w - J_w @ Binv_h])
        return A, c, a_task

    def impedance_allocation(self, state: ReducedState, ref: Reference, phase=0.0):
        """Impedance arms: (A_b, c_b, nu_body, tau): the body accelerations are A_b f + c_b."""
        B, h, G, w, J_w, _ = self._model_terms(state)
        g = self.gains
        tau = self.tendon_hover + ref.tendon_ff + g.k_imp_arm_Nm_per_m * (ref.w_end_d - w) + g.d_imp_arm_Nms_per_m * (
            ref.w_end_dot_d - J_w @ state.nu)
        tau = np.clip(tau, self.u_min[6:], self.u_max[6:])
        nu_body = self.task_accelerations(state, ref, w, J_w @ state.nu, phase)[:N_BODY]
        b, a = slice(0, N_BODY), slice(N_BODY, None)
        rhs = G[:, 6:] @ tau - h
        # arm rows: nu_a' = B_aa^-1 (G_fa f + rhs_a - B_ab nu_b'); body rows then give nu_b'(f)
        Baa_inv = np.linalg.inv(B[a, a])
        S = B[b, b] - B[b, a] @ Baa_inv @ B[a, b]
        Gf = G[b, :6] - B[b, a] @ Baa_inv @ G[a, :6]
        r = rhs[b] - B[b, a] @ Baa_inv @ rhs[a]
        A_b = np.linalg.solve(S, Gf)
        c_b = np.linalg.solve(S, r)
        return A_b, c_b, nu_body, tau

    def __call__(self, state: ReducedState, ref: Reference, phase=0.0) -> np.ndarray:
        """u (9) at ``state`` for ``ref`` and contact phase ``phase`` (the reference implementation)."""
        if self.gains.arm_control == "impedance":
            return self._impedance(state, ref, phase)
        A, c, a_task = self.allocation_problem(state, ref, phase)
        if A.dtype == object:
            u = generic_solve(A, a_task - c)
        else:
            # A is square: its pseudo-inverse is its inverse where the vehicle is fully
            # actuated; pinv (SVD, 5x the cost) only where A is numerically singular.
            try:
                u = np.linalg.solve(A, a_task - c)
            except np.linalg.LinAlgError:
                u = np.linalg.pinv(A) @ (a_task - c)
        self.last_qp_used = False
        if self.allocation == "bounded" and A.dtype != object:
            if np.any(u < self.u_min - 1e-12) or np.any(u > self.u_max + 1e-12):
                u = self._bounded(A, c, a_task)
                self.last_qp_used = True
        return u

    def evaluate(self, x: np.ndarray, ref: np.ndarray, layout=None, phase: float = 0.0) -> np.ndarray:
        """The same law on flat vectors (reduced state 25, reference 36, contact phase), compiled: the hot path.

        With ``layout`` (``systems.state.plant_state_layout``) x is the plant state instead,
        converted to the reduced state inside the same compiled call.

        ``compiled.law.control_law`` computes what ``__call__`` computes (tested equal);
        where its active-set QP does not converge this falls back to MathematicalProgram,
        and where the allocation is singular to the pseudo-inverse of ``__call__``.
        """
        from smors_drake.compiled.vehicle import QP_EXACT, QP_FAILED

        compiled = self.compiled
        if layout is not None:
            try:
                u, status = compiled.at_plant_state(layout, x, ref, phase)
            except np.linalg.LinAlgError:
                u, status = None, None
            if status is None or status == QP_FAILED:  # rare: redo on the reduced state
                return self.evaluate(compiled.reduced_state(layout, x), ref, phase=phase)
            self.last_qp_used = status != QP_EXACT
            return u
        try:
            u, status = compiled(x, ref, phase)
        except np.linalg.LinAlgError:  # singular allocation: the pseudo-inverse of __call__
            return self(reduced_state_from_vector(x), Reference.from_vector(ref), phase)
        self.last_qp_used = status != QP_EXACT
        if status == QP_FAILED:
            A, c, target, _ = compiled.allocation(x, ref, phase)
            n = len(target)
            u[:n] = self._bounded(A, c, target, self._weights[:n], self.u_min[:n], self.u_max[:n])
        return u

    def _impedance(self, state: ReducedState, ref: Reference, phase=0.0) -> np.ndarray:
        A_b, c_b, nu_body, tau = self.impedance_allocation(state, ref, phase)
        f = np.linalg.solve(A_b, nu_body - c_b)
        self.last_qp_used = False
        if self.allocation == "bounded" and (np.any(f < self.u_min[:6] - 1e-12) or np.any(f > self.u_max[:6] + 1e-12)):
            f = self._bounded(A_b, c_b, nu_body, self._weights[:N_BODY], self.u_min[:6], self.u_max[:6])
            self.last_qp_used = True
        return np.concatenate([f, tau])

    def _bounded(self, A, c, a_task, weights=None, u_min=None, u_max=None) -> np.ndarray:
        weights = self._weights if weights is None else weights
        u_min = self.u_min if u_min is None else u_min
        u_max = self.u_max if u_max is None else u_max
        prog = MathematicalProgram()
        u = prog.NewContinuousVariables(len(u_min), "u")
        W = np.diag(weights)
        prog.AddQuadraticCost(2 * A.T @ W @ A, 2 * A.T @ W @ (c - a_task), u, is_convex=True)
        prog.AddBoundingBoxConstraint(u_min, u_max, u)
        result = Solve(prog)
        if not result.is_success():
            raise RuntimeError(f"bounded allocation QP failed: {result.get_solution_result()}")
        return np.clip(result.GetSolution(u), u_min, u_max)
