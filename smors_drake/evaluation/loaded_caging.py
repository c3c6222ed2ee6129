"""Which spheres the soft arms cage in hover, with the object's weight on them (issue #24, the loaded map).

The unloaded map (``evaluation.caging``) judges the shapes q_i = q0_i + tau / k_i. In hover the soft-arm
rotors' thrust unbends segment 1, and a held object's weight pushes on the arms. Here the same caging
criterion (``caging.cage``) is applied to the shapes of the **hover trim** instead: the hub level and in
static equilibrium, h(q) = G(q) u + Q_obj, all three arms alike.

**The hover curve.** With the arms alike, the hover trims of a vehicle (no object) form one curve, best
parameterised by the tendon torque tau, which grows monotonically along it (``hover_curve``: 12 unknowns,
the 6 curvatures and 6 thrusts, from 12 equations of motion). The controller's arm task holds the tips'
depth w below their roots instead. w(tau) is **not** monotonic: curling the arms first lowers the tips, then
(once the tips are inward of the segments that turn them) raises them again. Beyond the fold (dw/dtau = 0)
one tip depth has two shapes; at the fold the tip-depth task is singular (``solve_hover_trim``'s 15 x 15
Jacobian loses rank). The map therefore runs over tau and reports for each point the tip-depth target that
holds it, its branch and dw/dtau.

**The object's weight.** A sphere of mass m rests on the three arms at the contacts that ``cage`` finds,
each a distance beta below its equator. The contacts are taken frictionless: each pushes on its arm along
the contact normal, outwards and down, with N = m g / (3 sin beta) (its vertical parts carry m g, its radial
parts cancel over the three arms). This equilibrium exists for any friction; with friction the split is
indeterminate, and a purely vertical force (the other bound, ``contact="vertical"``) needs a friction
coefficient of at least 1 / tan(beta) on the contact. The force acts at the contact's nearest point on the
arm's centreline (for a tip pad: its centre, through which the normal passes), as the generalized force
Q = J_c^T F (``contact_generalized_force``: the point's Jacobian in the bending plane, the hub level;
equal to ``ReducedPccModel.end_effector_jacobian`` for the tip). The contacts depend on the shape and the
shape on the force, so the two are iterated to a fixed point (``held_trim``), with the tip depth held (the
controller's arm task: the tendon takes the load) or the tendon torque held (an open tendon loop).

A point (R, target) is **held** when the sphere is caged on the loaded shape and the trim is inside every
limit: thrusts in [thrust_min_N, thrust_max_N], |tau| <= tendon_torque_max_Nm, |q_1| below the
full-actuation limit. Not modelled: the object's inertia (a lift or a carry that accelerates it adds to
m g: the recommended mass keeps a factor of two, ``recommend_grasp``), off-axis objects and the contacts'
compliance.
"""

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from smors_drake.evaluation.caging import (
    ARM_PARTS,
    ArmGeometry,
    CageResult,
    _arc_point,
    arm_arcs,
    cage,
    cage_profile,
    full_actuation_q1,
    rotor_clearance,
    widest_run,
)
from smors_drake.model.reduced import N_BODY, ReducedPccModel, ReducedState
from smors_drake.model.trim import Trim, TrimInfeasible, solve_hover_trim, tip_depths
from smors_drake.pcc import SOFT_ARMS, arm_yaw

__all__ = ["HeldPoint", "hover_curve", "hover_equilibrium", "contact_forces", "contact_generalized_force",
           "held_trim", "judge", "loaded_caging_map", "largest_held_mass", "recommend_grasp", "loaded_study"]

P_WB = np.zeros(3)
LEVEL = np.array([1.0, 0.0, 0.0, 0.0])
# relative residual of a loaded trim (times the stiffest spring, N m): an arc contact's Jacobian is taken by
# central differences, whose rounding (~1e-10 N m) the default 1e-12 of ``solve_hover_trim`` does not admit
TRIM_TOL = 1e-9


def _state(q_arms):
    return ReducedState(P_WB, LEVEL, np.asarray(q_arms, dtype=float))


def hover_equilibrium(model: ReducedPccModel, tau_Nm: float, external_force=None, start: Trim | None = None) -> Trim:
    """The hover trim (hub level, at rest) with tendon torque ``tau_Nm`` [N m] on all three arms: the 6 curvatures
    and 6 thrusts from the 12 equations of motion h(q) = G(q) u + Q_ext (``external_force`` as in
    ``solve_hover_trim``). Limits are not judged here. Raises ``TrimInfeasible`` if it does not converge."""
    params = model.params
    q0 = model.rest_curvature
    if start is None:
        f0 = params.total_mass_kg() * model.gravity_mps2 / (6 * math.cos(params.rotor.tilt_rad))
        x0 = np.concatenate([q0 + tau_Nm / model.stiffness, np.full(6, f0)])
    else:
        x0 = np.concatenate([np.asarray(start.state.q_arms, float), np.asarray(start.u[:6], float)])

    def residual(x):
        model.set_state(_state(x[:6]))
        u = np.concatenate([x[6:], np.full(3, tau_Nm)])
        eom = model.gravity() + model.elastic() - model.input_matrix() @ u
        return eom if external_force is None else eom - external_force(model)

    sol = least_squares(residual, x0, method="lm", xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=2000)
    res = float(np.abs(residual(sol.x)).max())
    if res > TRIM_TOL * max(1.0, float(model.stiffness.max())) or not np.all(np.isfinite(sol.x)):
        raise TrimInfeasible(f"no level hover with tendon torque {tau_Nm:g} N m (residual {res:.3g})")
    q = sol.x[:6]
    return Trim(_state(q), np.concatenate([sol.x[6:], np.full(3, tau_Nm)]), tip_depths(params, q), res)


def hover_curve(model: ReducedPccModel, taus) -> dict:
    """The hover trims (no object) over tendon torques ``taus`` [N m] (increasing), each solve started from the
    previous one: trims, q_1, q_2 [rad], thrusts (n, 6) [N], tip depth w [m] and dw/dtau [m/(N m)]."""
    taus = np.asarray(taus, dtype=float)
    trims, prev = [], None
    for tau in taus:
        prev = hover_equilibrium(model, tau, start=prev)
        trims.append(prev)
    q = np.array([t.state.q_arms[:2] for t in trims])
    w = np.array([t.tip_depth_m[0] for t in trims])
    return {"tau_Nm": taus, "trims": trims, "q1_rad": q[:, 0], "q2_rad": q[:, 1],
            "thrusts_N": np.array([t.u[:6] for t in trims]), "tip_depth_m": w,
            "dw_dtau_m_per_Nm": np.gradient(w, taus) if len(taus) > 1 else np.full(len(taus), np.nan)}


def _contact_point(geom: ArmGeometry, q1: float, q2: float, part: int, s: float) -> np.ndarray:
    """(r, z) [m] of the material point at fraction ``s`` of segment ``part`` (0, 1), or the tip (part 2)."""
    arcs = arm_arcs(geom, q1, q2)
    return arcs[2] if part == 2 else _arc_point(*arcs[part], s)


def _arc_fraction(geom: ArmGeometry, q1: float, q2: float, part: int, point) -> float:
    """The fraction s of segment ``part`` whose centreline point is nearest ``point`` (r, z) [m]."""
    if part == 2:
        return 1.0
    s = np.linspace(0.0, 1.0, 4001)
    pts = _arc_point(*arm_arcs(geom, q1, q2)[part], s)
    return float(s[np.argmin(np.linalg.norm(pts - np.asarray(point), axis=1))])


def contact_forces(result: CageResult, mass_kg: float, gravity_mps2: float, contact: str = "normal") -> np.ndarray:
    """(F_r, F_z) [N] of the object on each arm in its bending plane: ``"normal"``, along the contact normal,
    N = m g / (3 sin beta) (frictionless); ``"vertical"``, m g / 3 straight down (needs friction >= 1/tan beta)."""
    w = mass_kg * gravity_mps2 / 3.0
    if contact == "vertical":
        return np.array([0.0, -w])
    if contact != "normal":
        raise ValueError(f"contact must be 'normal' or 'vertical', got {contact!r}")
    beta = result.contact_below_equator_rad
    return np.array([w / math.tan(beta), -w])


def contact_generalized_force(geom: ArmGeometry, q_arms, part: int, s: float, F_rz) -> np.ndarray:
    """Q = sum_k J_c,k^T F_k (12) [N, N m] of a force ``F_rz`` = (F_r, F_z) [N] on each soft arm at the material
    point (``part``, ``s``), the hub level: the body rows [F; p x F] (p from O_B, in B = W), the arm rows
    F . dp/dq_j (central differences, 1e-6 rad)."""
    Q = np.zeros(N_BODY + 6)
    F_r, F_z = F_rz
    h = 1e-6
    for k, i in enumerate(SOFT_ARMS):
        q1, q2 = q_arms[2 * k], q_arms[2 * k + 1]
        e_r = np.array([math.cos(arm_yaw(i)), math.sin(arm_yaw(i)), 0.0])
        r, z = _contact_point(geom, q1, q2, part, s)
        p, F = r * e_r + np.array([0.0, 0.0, z]), F_r * e_r + np.array([0.0, 0.0, F_z])
        Q[:3] += F
        Q[3:6] += np.cross(p, F)
        for j in range(2):
            dq = np.zeros(2)
            dq[j] = h
            d = (_contact_point(geom, q1 + dq[0], q2 + dq[1], part, s)
                 - _contact_point(geom, q1 - dq[0], q2 - dq[1], part, s)) / (2 * h)
            Q[N_BODY + 2 * k + j] = F_r * d[0] + F_z * d[1]
    return Q


@dataclass
class HeldPoint:
    """One trim judged: the sphere on its loaded shape and the limits (``judge``, ``held_trim``)."""

    trim: Trim | None
    cage: CageResult | None
    iterations: int = 0
    reason: str = ""  # "held", or why not (the cage's reason, a limit, or a trim that does not converge)

    @property
    def held(self) -> bool:
        return self.reason == "held"


def judge(geom: ArmGeometry, params, trim: Trim, radius_m: float) -> HeldPoint:
    """The sphere on the trim's shape (``cage``) and the trim against the limits; the first failure names it."""
    q1, q2 = float(trim.state.q_arms[0]), float(trim.state.q_arms[1])
    tau = float(trim.u[6])
    res = cage(geom, cage_profile(geom, tau, q=(q1, q2)), radius_m)
    r = params.rotor
    f = np.asarray(trim.u[:6])
    if not res.caged:
        reason = res.reason
    elif f.max() > r.thrust_max_N + 1e-9:
        reason = "thrust above thrust_max_N"
    elif f.min() < r.thrust_min_N - 1e-9:
        reason = "thrust below thrust_min_N"
    elif abs(tau) > geom.tendon_torque_max_Nm + 1e-9:
        reason = "tendon torque above its limit"
    elif abs(q1) >= geom.full_actuation_q1_rad:
        reason = "full actuation lost"
    else:
        reason = "held"
    return HeldPoint(trim, res, 0, reason)


def held_trim(model: ReducedPccModel, geom: ArmGeometry, start: Trim, radius_m: float, mass_kg: float,
              hold: str = "depth", contact: str = "normal", tol_rad: float = 1e-9, max_iter: int = 30) -> HeldPoint:
    """The hover trim holding a sphere of ``radius_m`` [m] and ``mass_kg`` [kg], from the trim ``start`` (no
    object) on the branch wanted: ``hold="depth"`` keeps the start's tip depth (the controller's arm task,
    ``solve_hover_trim`` with the object's load), ``"tendon"`` its tendon torque (``hover_equilibrium``). The
    contacts (``cage`` on the current shape) and the shape are iterated until q moves less than ``tol_rad``."""
    params = model.params
    trim, point = start, judge(geom, params, start, radius_m)
    if mass_kg == 0.0 or not point.cage.caged:
        return point
    for n in range(1, max_iter + 1):
        res = point.cage
        q1, q2 = float(trim.state.q_arms[0]), float(trim.state.q_arms[1])
        part = ARM_PARTS.index(res.contact_part)
        s = _arc_fraction(geom, q1, q2, part, (res.contact_r_m, res.contact_z_m))
        F = contact_forces(res, mass_kg, model.gravity_mps2, contact)

        if part == 2:  # a tip pad: the normal passes through its centre, the tip frame's origin
            f_tips = np.concatenate([F[0] * np.array([math.cos(arm_yaw(i)), math.sin(arm_yaw(i)), 0.0])
                                     + np.array([0.0, 0.0, F[1]]) for i in SOFT_ARMS])

            def load(m, f_tips=f_tips):
                return m.end_effector_jacobian().T @ f_tips
        else:
            def load(m, part=part, s=s, F=F):
                return contact_generalized_force(geom, m.state.q_arms, part, s, F)

        try:
            if hold == "depth":
                new = solve_hover_trim(params, P_WB, LEVEL, tip_depth_m=start.tip_depth_m, model=model, tol=TRIM_TOL,
                                       external_force=load, start=trim, enforce_limits=False)
            elif hold == "tendon":
                new = hover_equilibrium(model, float(start.u[6]), external_force=load, start=trim)
            else:
                raise ValueError(f"hold must be 'depth' or 'tendon', got {hold!r}")
        except TrimInfeasible:
            return HeldPoint(None, res, n, "no trim holds the load")
        step = float(np.abs(new.state.q_arms - trim.state.q_arms).max())
        trim, point = new, judge(geom, params, new, radius_m)
        point.iterations = n
        if not point.cage.caged or step < tol_rad:
            return point
    point.reason = "contact iteration did not settle"
    return point


def loaded_caging_map(model: ReducedPccModel, geom: ArmGeometry, taus, radii, mass_kg: float = 0.0,
                      hold: str = "depth") -> dict:
    """The map over the hover curve's tendon torques ``taus`` [N m] (no object: the branch parameter) and radii
    [m]: ``caged_hover`` (n_tau, n_R), the sphere caged on the hover shape without its weight; ``held`` (and
    the held trims' tendon torque [N m], max thrust [N] and resting depth [m], NaN elsewhere) with its weight
    ``mass_kg`` through ``held_trim``, inside every limit; and the curve itself (``hover_curve``)."""
    radii = np.asarray(radii, dtype=float)
    curve = hover_curve(model, taus)
    n, m = len(curve["tau_Nm"]), len(radii)
    caged = np.zeros((n, m), bool)
    held = np.zeros((n, m), bool)
    tau_held, f_max, depth = np.full((n, m), np.nan), np.full((n, m), np.nan), np.full((n, m), np.nan)
    reasons = np.full((n, m), "", dtype=object)
    for a, trim in enumerate(curve["trims"]):
        q = (float(trim.state.q_arms[0]), float(trim.state.q_arms[1]))
        profile = cage_profile(geom, float(trim.u[6]), q=q)
        for b, R in enumerate(radii):
            res = cage(geom, profile, R)
            caged[a, b] = res.caged
            if not res.caged:
                reasons[a, b] = res.reason
                continue
            if mass_kg > 0 and trim.u[:6].max() > model.params.rotor.thrust_max_N:  # the weight only adds thrust
                reasons[a, b] = "thrust above thrust_max_N"
                continue
            point = held_trim(model, geom, trim, R, mass_kg, hold=hold)
            reasons[a, b] = point.reason
            if point.trim is not None and point.cage.caged:
                tau_held[a, b], f_max[a, b] = point.trim.u[6], point.trim.u[:6].max()
                depth[a, b] = point.cage.depth_m
            held[a, b] = point.held
    return {"tau_Nm": curve["tau_Nm"], "radius_m": radii, "mass_kg": float(mass_kg), "hold": hold, "curve": curve,
            "caged_hover": caged, "held": held, "held_tau_Nm": tau_held, "held_thrust_max_N": f_max,
            "held_depth_m": depth, "reasons": reasons, "model": model}


def largest_held_mass(model, geom, start: Trim, radius_m: float, m_hi: float = 5.0, tol_kg: float = 1e-3,
                      hold: str = "depth") -> float:
    """The largest object mass [kg] (to ``tol_kg``, up to ``m_hi``) that ``held_trim`` holds from ``start``:
    held is taken as monotone in the mass (a heavier object opens the arms and needs more thrust)."""

    def ok(m):
        return held_trim(model, geom, start, radius_m, m, hold=hold).held

    if not ok(0.0):
        return math.nan
    if ok(m_hi):
        return m_hi
    lo, hi = 0.0, m_hi
    while hi - lo > tol_kg:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if ok(mid) else (lo, mid)
    return lo


def recommend_grasp(model, geom, grid: dict, load_factor: float = 2.0) -> dict | None:
    """The grasp the map recommends: the radius with the widest run of hover tendon torques where it is
    held (``grid["held"]``, at the grid's mass), held at the run's middle grid torque; there its trim (tip
    depth target, tendon torque, thrusts), margins (tendon, thrust, full actuation, the run in tau and in tip
    depth, the band of radii held on that hover shape, the clearances to the rotor discs and the hub, also
    while the arms close along the hover curve) and the mass: the largest held mass there divided by
    ``load_factor`` (2: the lift and carry may accelerate the object by up to 1 g). None if nothing is held."""
    held, taus, radii = grid["held"], grid["tau_Nm"], grid["radius_m"]
    best = widest_run(held, taus)
    if best is None:
        return None
    b, start, stop = best
    R, a = float(radii[b]), (start + stop) // 2
    curve = grid["curve"]
    trim0 = curve["trims"][a]
    m_max = largest_held_mass(model, geom, trim0, R, hold=grid["hold"])
    mass = m_max / load_factor
    point = held_trim(model, geom, trim0, R, mass, hold=grid["hold"])
    t, res, p = point.trim, point.cage, model.params
    # the band of radii held at this hover shape, with the recommended mass, refined to 0.1 mm
    def held_R(r):
        return held_trim(model, geom, trim0, r, mass, hold=grid["hold"]).held

    def edge(inner, outer):
        while abs(outer - inner) > 1e-4:
            mid = 0.5 * (inner + outer)
            inner, outer = (mid, outer) if held_R(mid) else (inner, mid)
        return inner

    step = float(radii[1] - radii[0]) if len(radii) > 1 else 0.01
    R_lo, R_hi = edge(R, R - 4 * step), edge(R, R + 4 * step)
    while held_R(R_lo - step) and R_lo - step > 0:  # a band wider than the bracket
        R_lo = edge(R_lo - step, R_lo - 2 * step)
    while held_R(R_hi + step):
        R_hi = edge(R_hi + step, R_hi + 2 * step)
    closing = min(float(rotor_clearance(geom, q1, res.depth_m)[0]) for q1 in curve["q1_rad"][: a + 1]) - R
    f = np.asarray(t.u[:6])
    return {
        "radius_m": R, "mass_kg": float(mass), "largest_held_mass_kg": float(m_max), "load_factor": load_factor,
        "hover_tau_Nm": float(taus[a]), "hover_tau_run_Nm": [float(taus[start]), float(taus[stop])],
        "tip_depth_target_m": float(trim0.tip_depth_m[0]),
        "tip_depth_run_m": [float(curve["tip_depth_m"][start : stop + 1].min()),
                            float(curve["tip_depth_m"][start : stop + 1].max())],
        "dw_dtau_m_per_Nm": float(curve["dw_dtau_m_per_Nm"][a]),
        "held_tau_Nm": float(t.u[6]), "q_rad": [float(t.state.q_arms[0]), float(t.state.q_arms[1])],
        "thrusts_N": [float(x) for x in f], "object_depth_m": float(res.depth_m),
        "contact_part": res.contact_part, "contact_below_equator_rad": float(res.contact_below_equator_rad),
        "friction_for_closure": float(res.friction_for_closure),
        "friction_for_vertical_contact": float(1.0 / math.tan(res.contact_below_equator_rad)),
        "tip_r_m": float(res.tip_r_m),
        "tendon_margin_Nm": float(geom.tendon_torque_max_Nm - abs(t.u[6])),
        "thrust_margin_max_N": float(p.rotor.thrust_max_N - f.max()),
        "thrust_margin_min_N": float(f.min() - p.rotor.thrust_min_N),
        "q1_margin_to_full_actuation_rad": float(geom.full_actuation_q1_rad - abs(t.state.q_arms[0])),
        "radius_band_m": [float(R_lo), float(R_hi)], "radius_margin_m": float(min(R - R_lo, R_hi - R)),
        "rotor_clearance_m": float(res.rotor_clearance_m), "hub_clearance_m": float(res.hub_clearance_m),
        "closing_rotor_clearance_m": float(closing), "iterations": point.iterations,
    }


def _plain_grid(grid, geom) -> dict:
    curve = grid["curve"]
    rows = []
    for a, tau in enumerate(grid["tau_Nm"]):
        held = [float(R) for R, h in zip(grid["radius_m"], grid["held"][a], strict=True) if h]
        caged = [float(R) for R, c in zip(grid["radius_m"], grid["caged_hover"][a], strict=True) if c]
        rows.append({"hover_tau_Nm": float(tau), "q1_rad": float(curve["q1_rad"][a]),
                     "q2_rad": float(curve["q2_rad"][a]), "tip_depth_m": float(curve["tip_depth_m"][a]),
                     "dw_dtau_m_per_Nm": float(curve["dw_dtau_m_per_Nm"][a]),
                     "thrust_max_N": float(curve["thrusts_N"][a].max()),
                     "caged_radius_m": [caged[0], caged[-1]] if caged else None,
                     "held_radius_m": [held[0], held[-1]] if held else None})
    return rows


def loaded_study(params, taus=None, radii=None, model=None, mass_kg: float | None = None) -> tuple:
    """The loaded map of a vehicle and the grasp it recommends: (geometry, map without weight, map with weight,
    summary). ``taus`` [N m] default: 0 to the full-actuation torque in 0.25 N m steps (beyond the tendon limit:
    the map says which limit fails); ``radii`` [m]: 50 to 250 mm in 5 mm steps. The mass: ``mass_kg``, else
    the largest held mass at the weightless map's recommended point over the load factor 2."""
    model = ReducedPccModel(params) if model is None else model
    geom = ArmGeometry.from_params(params, full_actuation_q1(model))
    tau_fa = (geom.full_actuation_q1_rad - geom.rest1_rad) * geom.stiffness1_Nm_per_rad
    taus = np.arange(0.0, tau_fa - 0.05, 0.25) if taus is None else np.asarray(taus, dtype=float)
    radii = np.arange(0.05, 0.25 + 1e-9, 0.005) if radii is None else np.asarray(radii, dtype=float)
    weightless = loaded_caging_map(model, geom, taus, radii, 0.0)
    first = recommend_grasp(model, geom, weightless)
    if mass_kg is None:
        mass_kg = first["mass_kg"] if first is not None else 0.0
    loaded = loaded_caging_map(model, geom, taus, radii, mass_kg) if mass_kg > 0 else weightless
    rec = recommend_grasp(model, geom, loaded) if mass_kg > 0 else first
    w = weightless["curve"]["tip_depth_m"]
    fold = int(np.argmax(w))
    summary = {
        "tendon_torque_max_Nm": geom.tendon_torque_max_Nm, "full_actuation_q1_rad": geom.full_actuation_q1_rad,
        "thrust_limits_N": [params.rotor.thrust_min_N, params.rotor.thrust_max_N],
        "fold": {"hover_tau_Nm": float(taus[fold]), "tip_depth_m": float(w[fold]),
                 "q1_rad": float(weightless["curve"]["q1_rad"][fold])},
        "first_caging_hover_tau_Nm": _first(taus, weightless["caged_hover"]),
        "first_held_hover_tau_Nm_without_weight": _first(taus, weightless["held"]),
        "first_held_hover_tau_Nm_with_weight": _first(taus, loaded["held"]),
        "held_radius_m_without_weight": _span(radii, weightless["held"]),
        "held_radius_m_with_weight": _span(radii, loaded["held"]),
        "caged_radius_m_in_hover_ignoring_limits": _span(radii, weightless["caged_hover"]),
        "mass_kg": float(mass_kg), "recommended_without_weight": first, "recommended": rec,
        "rows": _plain_grid(loaded, geom),
    }
    return geom, weightless, loaded, summary


def _first(taus, mask):
    rows = np.flatnonzero(mask.any(axis=1))
    return float(taus[rows[0]]) if len(rows) else math.nan


def _span(radii, mask):
    cols = np.flatnonzero(mask.any(axis=0))
    return [float(radii[cols[0]]), float(radii[cols[-1]])] if len(cols) else None

