"""Hover linearisation and stability analysis of the soft vehicle.

Open loop: the continuous reduced model ``SmorsReducedSystem`` (24 minimal
states, 9 inputs) linearised by Drake's ``Linearize`` (AutoDiffXd) at the
hover trim. Closed loop: the same model with the paper's controller (PFL arms,
continuous: the 2 ms sampling is analysed afterwards by zero-order-hold
discretisation).
"""

import dataclasses

import numpy as np
from pydrake.systems.framework import DiagramBuilder, InputPortSelection, OutputPortSelection
from pydrake.systems.primitives import ConstantVectorSource, Linearize
from scipy.linalg import expm

from smors_drake.control.controller import SmorsController
from smors_drake.control.gains import ControllerGains
from smors_drake.control.references import Reference, setpoint
from smors_drake.evaluation.actuation import wrench_allocation
from smors_drake.model.reduced_system import INPUT_NAMES, N_STATES, STATE_NAMES, SmorsReducedSystem
from smors_drake.model.trim import Trim, solve_hover_trim
from smors_drake.params import STANDARD_GRAVITY_MPS2, ParameterError, VehicleParams

EQUILIBRIUM_TOLERANCE = 1e-6  # max |xdot| accepted as an equilibrium by Linearize


class NotAnEquilibrium(ParameterError):
    """Linearisation asked at a state that is not an equilibrium."""


@dataclasses.dataclass
class HoverLinearization:
    A: np.ndarray
    B: np.ndarray
    A_closed_loop: np.ndarray
    K: np.ndarray  # u - u0 = K (x - x0) of the controller, linearised
    x0: np.ndarray
    u0: np.ndarray
    trim: Trim
    reference: Reference
    params: VehicleParams
    gravity_mps2: float = STANDARD_GRAVITY_MPS2

    @property
    def eig_open_loop(self):
        return np.linalg.eigvals(self.A)

    @property
    def eig_closed_loop(self):
        return np.linalg.eigvals(self.A_closed_loop)


def _check_equilibrium(system, context, what):
    xdot = system.EvalTimeDerivatives(context).CopyToVector()
    worst = float(np.abs(xdot).max())
    if worst > EQUILIBRIUM_TOLERANCE:
        k = int(np.argmax(np.abs(xdot)))
        raise NotAnEquilibrium(
            f"{what} is not an equilibrium: |xdot| = {worst:.3g} (largest in d/dt {STATE_NAMES[k % N_STATES]}) "
            f"> {EQUILIBRIUM_TOLERANCE:g}; linearise at the hover trim (smors_drake.model.trim)"
        )


def _linearize(system, context, what, **ports):
    """Drake's Linearize; its failed conditions arrive as SystemExit, turned into a clear error."""
    _check_equilibrium(system, context, what)
    try:
        return Linearize(system, context, equilibrium_check_tolerance=EQUILIBRIUM_TOLERANCE, **ports)
    except (SystemExit, RuntimeError) as e:  # Drake's DRAKE_THROW_UNLESS may surface as SystemExit
        raise NotAnEquilibrium(f"Linearize failed for {what}: {e}") from None


def hover_state(trim: Trim) -> np.ndarray:
    """The minimal 24-state x0 (``reduced_system.STATE_NAMES``) of a hover trim."""
    from pydrake.math import RollPitchYaw, RotationMatrix

    x0 = np.zeros(N_STATES)
    x0[0:3] = trim.state.p_WB
    x0[3:6] = RollPitchYaw(RotationMatrix(trim.state.R_WB)).vector()
    x0[6:12] = trim.state.q_arms
    return x0


def linearize_hover(params: VehicleParams, gains: ControllerGains, p_WB=(0.0, 0.0, 1.0), tip_depth_m=None,
                    x_offset=None, gravity_mps2: float = STANDARD_GRAVITY_MPS2) -> HoverLinearization:
    """Trim, then open- and closed-loop linear models at hover (level, at rest), in the 24 minimal states
    ``model.reduced_system.STATE_NAMES`` (``smors linearize`` writes the same with its analyses).

    Example::

        from smors_drake import linearize_hover, load_scenario

        loaded = load_scenario("diagrams/hover.yaml")
        lin = linearize_hover(loaded.params, loaded.scenario.controller.gains, p_WB=(0.0, 0.0, 1.0))
        print(lin.eig_closed_loop.real.max())  # < 0: the continuous closed loop is stable
    """
    trim = solve_hover_trim(params, list(p_WB), [1.0, 0.0, 0.0, 0.0], tip_depth_m, gravity_mps2=gravity_mps2)
    x0 = hover_state(trim)
    if x_offset is not None:
        x0 = x0 + x_offset
    u0 = trim.u
    plant = SmorsReducedSystem(params, gravity_mps2)
    ctx = plant.CreateDefaultContext()
    ctx.SetContinuousState(x0)
    plant.get_input_port(0).FixValue(ctx, u0)
    open_loop = _linearize(plant, ctx, "the open-loop state")
    ref = setpoint(list(p_WB), np.eye(3), trim.tip_depth_m)
    # closed loop
    builder = DiagramBuilder()
    sys_cl = builder.AddSystem(SmorsReducedSystem(params, gravity_mps2))
    controller = builder.AddSystem(SmorsController(params, gains, ref, "pseudoinverse", gravity_mps2=gravity_mps2))
    source = builder.AddSystem(ConstantVectorSource(ref.to_vector()))
    builder.Connect(sys_cl.GetOutputPort("reduced_state"), controller.GetInputPort("state"))
    builder.Connect(source.get_output_port(), controller.GetInputPort("reference"))
    builder.Connect(controller.GetOutputPort("control"), sys_cl.get_input_port(0))
    diagram = builder.Build()
    dctx = diagram.CreateDefaultContext()
    sys_cl.GetMyMutableContextFromRoot(dctx).SetContinuousState(x0)
    closed = _linearize(diagram, dctx, "the closed-loop state", input_port_index=InputPortSelection.kNoInput,
                        output_port_index=OutputPortSelection.kNoOutput)
    # the controller's gain: K = dU/d(reduced state) * d(reduced state)/dx
    cctx = controller.CreateDefaultContext()
    pctx = plant.CreateDefaultContext()
    pctx.SetContinuousState(x0)
    reduced0 = plant.GetOutputPort("reduced_state").Eval(pctx)
    controller.GetInputPort("state").FixValue(cctx, reduced0)
    controller.GetInputPort("reference").FixValue(cctx, ref.to_vector())
    lin_c = Linearize(controller, cctx, input_port_index=controller.GetInputPort("state").get_index(),
                      output_port_index=controller.GetOutputPort("control").get_index())
    plant.get_input_port(0).FixValue(pctx, u0)
    lin_out = Linearize(plant, pctx, input_port_index=InputPortSelection.kNoInput,
                        output_port_index=plant.GetOutputPort("reduced_state").get_index(),
                        equilibrium_check_tolerance=EQUILIBRIUM_TOLERANCE)
    K = lin_c.D() @ lin_out.C()
    return HoverLinearization(open_loop.A(), open_loop.B(), closed.A(), K, x0, u0, trim, ref, params, gravity_mps2)


# ----------------------------------------------------------------------------- analyses
STATE_GROUPS = {
    "body translation": [0, 1, 2, 12, 13, 14],
    "body rotation": [3, 4, 5, 15, 16, 17],
    **{f"arm {i} segment {j}": [6 + 2 * k + (j - 1), 18 + 2 * k + (j - 1)]
       for k, i in enumerate((1, 3, 5)) for j in (1, 2)},
}


def label_modes(A) -> list[dict]:
    """Eigenvalues with the state group that dominates each eigenvector."""
    w, V = np.linalg.eig(A)
    out = []
    for k in np.argsort(-w.real):
        v = np.abs(V[:, k]) ** 2
        share = {g: float(v[idx].sum() / v.sum()) for g, idx in STATE_GROUPS.items()}
        group = max(share, key=share.get)
        out.append({"eigenvalue": complex(w[k]), "label": group, "share": share[group]})
    return out


def controllability(A, B, tol=1e-9):
    """(rank by the PBH test, uncontrollable eigenvalues)."""
    n = A.shape[0]
    bad = []
    for lam in np.unique(np.round(np.linalg.eigvals(A), 9)):
        M = np.hstack([A - lam * np.eye(n), B])
        s = np.linalg.svd(M, compute_uv=False)
        deficiency = int(np.sum(s < tol * s[0]))
        bad += [complex(lam)] * deficiency
    return n - len(bad), bad


def finite_gramian(A, B, T=1.0):
    """W(T) = int_0^T e^{At} B B^T e^{A^T t} dt (Van Loan), for unstable A too."""
    n = A.shape[0]
    M = np.block([[-A, B @ B.T], [np.zeros((n, n)), A.T]]) * T
    E = expm(M)
    return E[n:, n:].T @ E[:n, n:]


def zoh(A, B, h):
    """(Phi, Gamma) of the zero-order-hold discretisation at period h."""
    n, m = B.shape
    E = expm(np.block([[A, B], [np.zeros((m, n + m))]]) * h)
    return E[:n, :n], E[:n, n:]


def sampled_closed_loop_eigenvalues(lin: HoverLinearization, h: float) -> np.ndarray:
    """z of x_{k+1} = (Phi + Gamma K) x_k: the controller sampled every h and held."""
    Phi, Gamma = zoh(lin.A, lin.B, h)
    return np.linalg.eigvals(Phi + Gamma @ lin.K)


def lqr(lin: HoverLinearization):
    """Drake's LinearQuadraticRegulator as a comparison controller.

    Q weighs 1/(1 m)^2 positions, 1/(0.1 rad)^2 angles and curvatures, 1/(1 unit/s)^2
    rates; R weighs 1/(1 N)^2 thrusts and 1/(0.5 N m)^2 tendon torques.
    """
    from pydrake.systems.controllers import LinearQuadraticRegulator

    q = np.ones(N_STATES)
    q[3:12] = 100.0
    r = np.array([1.0] * 6 + [4.0] * 3)
    K, _ = LinearQuadraticRegulator(lin.A, lin.B, np.diag(q), np.diag(r))
    return K, np.linalg.eigvals(lin.A - lin.B @ K)


def allocation_condition_number(lin: HoverLinearization) -> float:
    """2-norm condition number of the 6 x 6 wrench allocation at the trim's arm shape."""
    from smors_drake.model.reduced import ReducedPccModel

    model = ReducedPccModel(lin.params, gravity_mps2=lin.gravity_mps2)
    return float(np.linalg.cond(wrench_allocation(model, lin.trim.state.q_arms)))


def names():
    """(state names (24), input names (9)) of the linear models."""
    return np.array(STATE_NAMES), np.array(INPUT_NAMES)


def sweep(params: VehicleParams, gains: ControllerGains, rest_curvatures, tilts,
          gravity_mps2: float = STANDARD_GRAVITY_MPS2, progress=None) -> dict:
    """Closed-loop max Re(lambda) and allocation condition number over segment-1 rest
    curvature (it sets the trim shape) and rotor tilt alpha. ``progress``: optional
    callable(designs done, designs) after each design."""
    import copy

    re = np.full((len(rest_curvatures), len(tilts)), np.nan)
    cond = np.full(re.shape, np.nan)
    for a, q0 in enumerate(rest_curvatures):
        for b, alpha in enumerate(tilts):
            p = copy.deepcopy(params)
            p.soft_arm.segment1.rest_curvature_rad = float(q0)
            p.rotor.tilt_rad = float(alpha)
            try:
                lin = linearize_hover(p, gains, gravity_mps2=gravity_mps2)
            except (RuntimeError, ParameterError):
                lin = None  # no trim there: left blank (NaN) in the maps
            if lin is not None:
                re[a, b] = lin.eig_closed_loop.real.max()
                cond[a, b] = allocation_condition_number(lin)
            if progress is not None:
                progress(a * len(tilts) + b + 1, len(rest_curvatures) * len(tilts))
    return {"rest_curvature_rad": np.asarray(rest_curvatures), "tilt_rad": np.asarray(tilts),
            "max_real_closed_loop": re, "allocation_condition_number": cond}
