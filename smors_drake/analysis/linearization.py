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

from smors_drake.analysis.actuation import wrench_allocation
from smors_drake.model.reduced_system import INPUT_NAMES, N_STATES, STATE_NAMES, SmorsReducedSystem
from smors_drake.model.trim import Trim, solve_hover_trim
from smors_drake.params import ParameterError, VehicleParams
from smors_drake.systems.controller import ControllerGains, SmorsController
from smors_drake.systems.references import Reference, setpoint

EQUILIBRIUM_TOLERANCE = 1e-6  # max |xdot| accepted as an equilibrium by Linearize


class NotAnEquilibrium(ParameterError):
    pass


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
    from pydrake.math import RollPitchYaw, RotationMatrix

    x0 = np.zeros(N_STATES)
    x0[0:3] = trim.state.p_WB
    x0[3:6] = RollPitchYaw(RotationMatrix(trim.state.R_WB)).vector()
    x0[6:12] = trim.state.q_arms
    return x0


def linearize_hover(params: VehicleParams, gains: ControllerGains, p_WB=(0.0, 0.0, 1.0), tip_depth_m=None,
                    x_offset=None) -> HoverLinearization:
    """Trim, then open- and closed-loop linear models at hover (level, at rest)."""
    trim = solve_hover_trim(params, list(p_WB), [1.0, 0.0, 0.0, 0.0], tip_depth_m)
    x0 = hover_state(trim)
    if x_offset is not None:
        x0 = x0 + x_offset
    u0 = trim.u
    plant = SmorsReducedSystem(params)
    ctx = plant.CreateDefaultContext()
    ctx.SetContinuousState(x0)
    plant.get_input_port(0).FixValue(ctx, u0)
    open_loop = _linearize(plant, ctx, "the open-loop state")
    ref = setpoint(list(p_WB), np.eye(3), trim.tip_depth_m)
    # closed loop
    builder = DiagramBuilder()
    sys_cl = builder.AddSystem(SmorsReducedSystem(params))
    controller = builder.AddSystem(SmorsController(params, gains, ref, "pseudoinverse"))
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
    return HoverLinearization(open_loop.A(), open_loop.B(), closed.A(), K, x0, u0, trim, ref, params)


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
    from smors_drake.model.reduced import ReducedPccModel

    return float(np.linalg.cond(wrench_allocation(ReducedPccModel(lin.params), lin.trim.state.q_arms)))


def names():
    return np.array(STATE_NAMES), np.array(INPUT_NAMES)


def sweep(params: VehicleParams, gains: ControllerGains, rest_curvatures, tilts) -> dict:
    """Closed-loop max Re(lambda) and allocation condition number over segment-1 rest
    curvature (it sets the trim shape) and rotor tilt alpha."""
    import copy

    re = np.full((len(rest_curvatures), len(tilts)), np.nan)
    cond = np.full(re.shape, np.nan)
    for a, q0 in enumerate(rest_curvatures):
        for b, alpha in enumerate(tilts):
            p = copy.deepcopy(params)
            p.soft_arm.segment1.rest_curvature_rad = float(q0)
            p.rotor.tilt_rad = float(alpha)
            try:
                lin = linearize_hover(p, gains)
            except (RuntimeError, ParameterError):
                continue  # no trim there: left blank (NaN) in the maps
            re[a, b] = lin.eig_closed_loop.real.max()
            cond[a, b] = allocation_condition_number(lin)
    return {"rest_curvature_rad": np.asarray(rest_curvatures), "tilt_rad": np.asarray(tilts),
            "max_real_closed_loop": re, "allocation_condition_number": cond}


def pole_map_figure(lin: HoverLinearization, lqr_eigs, z_sampled, path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(12, 5))
    ol, cl = lin.eig_open_loop, lin.eig_closed_loop
    ax.plot(ol.real, ol.imag, "x", color="grey", label="open loop (trim inputs held)")
    ax.plot(cl.real, cl.imag, "o", mfc="none", color="tab:blue", label="paper's controller (PFL)")
    ax.plot(lqr_eigs.real, lqr_eigs.imag, "+", color="tab:green", label="LQR comparison")
    ax.axvline(0, color="k", lw=0.8)
    ax.set_xscale("symlog", linthresh=1.0)
    ax.set_xlabel("Re(lambda) [1/s] (symlog)")
    ax.set_ylabel("Im(lambda) [rad/s]")
    ax.set_title("Continuous poles at hover", fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    th = np.linspace(0, 2 * np.pi, 400)
    ax2.plot(np.cos(th), np.sin(th), "k", lw=0.8)
    ax2.plot(z_sampled.real, z_sampled.imag, "o", mfc="none", color="tab:red")
    ax2.set_aspect("equal")
    zmax = np.abs(z_sampled).max()
    ax2.set_title(f"Sampled closed loop (ZOH, 2 ms): max |z| = {zmax:.4f}", fontsize=9)
    ax2.set_xlabel("Re(z)")
    ax2.set_ylabel("Im(z)")
    ax2.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def sweep_figure(result: dict, path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(12, 4.6))
    x = np.degrees(result["tilt_rad"])
    y = result["rest_curvature_rad"]
    for ax, key, title, cmap in (
        (axes[0], "max_real_closed_loop", "closed-loop max Re(lambda) [1/s] (symlog; red: unstable)", "coolwarm"),
        (axes[1], "allocation_condition_number", "log10 condition number of the wrench allocation", "viridis"),
    ):
        data = result[key] if key == "max_real_closed_loop" else np.log10(result[key])
        if key == "max_real_closed_loop":
            from matplotlib.colors import SymLogNorm

            lim = max(np.nanmax(np.abs(data)), 10.0)
            im = ax.pcolormesh(x, y, data, shading="auto", cmap=cmap,
                               norm=SymLogNorm(linthresh=1.0, vmin=-lim, vmax=lim))
            for a, yy in enumerate(y):
                for b, xx in enumerate(x):
                    if np.isfinite(data[a, b]):
                        ax.text(xx, yy, f"{data[a, b]:.3g}", ha="center", va="center", fontsize=6)
        else:
            im = ax.pcolormesh(x, y, data, shading="auto", cmap=cmap)
        fig.colorbar(im, ax=ax)
        ax.set_xlabel("rotor tilt alpha [deg]")
        ax.set_ylabel("segment-1 rest curvature q0_1 [rad]")
        ax.set_title(title + "\n(blank: no hover trim)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
