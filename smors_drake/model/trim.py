"""Hover trim: the soft vehicle at rest in the air with given arm tip depths."""

import dataclasses

import numpy as np
from scipy.optimize import least_squares

from smors_drake import pcc
from smors_drake.model.reduced import N_BODY, ReducedPccModel, ReducedState
from smors_drake.params import STANDARD_GRAVITY_MPS2, VehicleParams
from smors_drake.yaml_io import ParameterError


class TrimInfeasible(ParameterError):
    """No hover within the vehicle's limits at the asked pose and tip depths (the message says why)."""


@dataclasses.dataclass
class Trim:
    state: ReducedState  # at rest (nu = 0)
    u: np.ndarray  # 9 inputs: thrusts [N], tendon torques [N m]
    tip_depth_m: np.ndarray  # 3
    residual: float  # max |B nu' | terms: |h(q) - G(q) u| and tip-depth error


def tip_depths(params: VehicleParams, q_arms) -> np.ndarray:
    """Depth of each soft-arm tip below its root (m), closed form (eq. endeffpos)."""
    s1, s2 = params.segments
    out = []
    for k in range(3):
        T = pcc.segment_transform(q_arms[2 * k], s1.length_m) @ pcc.segment_transform(q_arms[2 * k + 1], s2.length_m)
        out.append(T[1, 2])
    return np.array(out)


def rest_tip_depths(params: VehicleParams) -> np.ndarray:
    """Tip depths of the unloaded (rest-curvature) arms [m]: the default arm target."""
    return tip_depths(params, params.per_segment("rest_curvature_rad"))


def solve_hover_trim(params: VehicleParams, p_WB, quat_WB, tip_depth_m=None, model: ReducedPccModel | None = None,
                     tol: float = 1e-12, gravity_mps2: float | None = None, external_force=None,
                     start: Trim | None = None, enforce_limits: bool = True) -> Trim:
    """Arm curvatures q and inputs u with h(q) = G(q) u + Q_ext at rest and the tips at ``tip_depth_m``.

    15 unknowns (6 curvatures, 9 inputs), 15 equations (12 equations of motion
    with nu = nu' = 0, 3 tip depths); default tip depths: those of the rest shape.
    Gravity: that of ``model``, else ``gravity_mps2`` (default: standard gravity).
    ``external_force``: None, or a callable of the model (its state set) returning the 12 generalized
    forces Q_ext [N, N m] of loads on the vehicle (e.g. ``model.end_effector_jacobian().T @ f_tips``: a held
    object's weight at the tips). Solved by Levenberg-Marquardt from ``start`` (a ``Trim``, e.g. on the
    branch wanted where one tip depth has two shapes), else from the rest shape and the static hover thrust.
    ``enforce_limits=False`` returns a trim beyond the thrust and tendon limits (for maps that judge them).
    """
    if model is None:
        model = ReducedPccModel(params, gravity_mps2=STANDARD_GRAVITY_MPS2 if gravity_mps2 is None else gravity_mps2)
    elif gravity_mps2 is not None and gravity_mps2 != model.gravity_mps2:
        raise ValueError(f"gravity_mps2 = {gravity_mps2} differs from the given model's {model.gravity_mps2}")
    q0 = np.array(params.per_segment("rest_curvature_rad"))
    target = rest_tip_depths(params) if tip_depth_m is None else np.asarray(tip_depth_m, float)
    f_hover = params.total_mass_kg() * model.gravity_mps2 / (6 * np.cos(params.rotor.tilt_rad))
    x0 = np.concatenate([q0, np.full(6, f_hover), np.zeros(3)]) if start is None else np.concatenate(
        [np.asarray(start.state.q_arms, float), np.asarray(start.u, float)])
    scale = np.concatenate([np.full(N_BODY, 1.0), np.full(6, 1.0), np.full(3, 10.0)])

    def residual(x):
        model.set_state(ReducedState(p_WB, quat_WB, x[:6]))
        h = model.gravity() + model.elastic()
        eom = h - model.input_matrix() @ x[6:]
        if external_force is not None:
            eom = eom - external_force(model)
        return np.concatenate([eom, tip_depths(params, x[:6]) - target]) * scale

    sol = least_squares(residual, x0, method="lm", xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=2000)
    res = float(np.abs(residual(sol.x) / scale).max())
    depths = ", ".join(f"{d:.3f}" for d in target)
    # The equations of motion balance spring torques k (q - q0): a converged solve leaves ~1e-16 rad of q, so
    # the tolerance scales with the stiffest spring (1e5 N m/rad left 4e-12 N m).
    limit = tol * max(1.0, max(params.per_segment("bending_stiffness_Nm_per_rad")))
    if res > limit or not np.all(np.isfinite(sol.x)):
        raise TrimInfeasible(f"no hover trim with the soft-arm tips at depths [{depths}] m below their roots "
                             f"(the rest shape's: [{', '.join(f'{d:.3f}' for d in rest_tip_depths(params))}] m): "
                             f"the arms cannot hold that shape in the air (residual {res:.3g})")
    u = sol.x[6:]
    if not enforce_limits:
        return Trim(ReducedState(p_WB, quat_WB, sol.x[:6]), u, target, res)
    r, tau_max = params.rotor, params.soft_arm.tendon_torque_max_Nm
    if u[:6].min() < r.thrust_min_N - 1e-9 or u[:6].max() > r.thrust_max_N + 1e-9:
        raise TrimInfeasible(f"hover needs rotor thrusts of {u[:6].min():.3g}-{u[:6].max():.3g} N, outside "
                             f"rotor.thrust_min_N..thrust_max_N = {r.thrust_min_N:g}..{r.thrust_max_N:g} N "
                             f"(the vehicle weighs {params.total_mass_kg() * model.gravity_mps2:.3g} N)")
    if np.abs(u[6:]).max() > tau_max + 1e-9:
        raise TrimInfeasible(f"holding the tips at depths [{depths}] m in hover needs tendon torques up to "
                             f"{np.abs(u[6:]).max():.3g} N m, beyond soft_arm.tendon_torque_max_Nm = {tau_max:g} N m")
    return Trim(ReducedState(p_WB, quat_WB, sol.x[:6]), u, target, res)
