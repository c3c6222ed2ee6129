"""Which spheres the three soft arms cage, and at which tendon torque (issue #24, "Kinematics first").

The object is a sphere of radius R centred on the hub axis at a depth d below O_B. The three soft arms
are alike (one tendon torque tau on each) and 120 deg apart, so each meets the sphere in its own bending
plane, where the arm is two circular arcs (PCC) of a beam of radius ``beam_radius_m`` ending in the tip
pad, a sphere of radius ``tip_radius_m``. Everything is computed in that plane, coordinates
(r, z): r the distance from the hub axis along the arm's direction, z along z_B.

**A tendon torque gives one shape.** tau acts equally on q_1 and q_2 (the input matrix G of
``model.reduced``), so without gravity and contact the static shape is q_i = q0_i + tau / k_i: a
one-parameter family, and the map is over tau. ``loaded_curvatures`` gives the shape with gravity and
given rotor thrusts (the hub held level), to check the kinematic answer under load.

**The caging criterion.** For a shape, let g(d) be the radius of the largest sphere centred on the axis
at depth d that penetrates nothing: min of its distance to the arm bodies (arcs less the beam radius,
the tip pads less their radius), to the hub's bottom face, and to the six rotor discs (cylinders of
``propeller_radius_m`` and ``disc_thickness_m``). A sphere of radius R fits wherever g(d) >= R. It is
**caged** when

1. the depths where it fits include a bounded interval [a, b] (it cannot move down the axis past b:
   below b it would penetrate something, so the arms close under it; and a sphere smaller than the
   throat, the narrowest g below it, has no such b and falls through between the tips);
2. what stops it at b is a soft arm (arc or tip pad), not a rotor disc; it rests there, at depth b;
3. at b the contact lies below the sphere's centre. This follows from 1 (g falls through R there, and
   dg/dd = (z_c - z_p) / |c - p| < 0 means the contact p is below the centre c); it is reported as the
   angle beta of the contact normal below the equator.

With the three contacts below the equator (0 < beta < 90 deg) no motion of the sphere that does not
raise it is free: a horizontal or downward move v penetrates the arm k with the largest v_h . e_k,
which is > 0 for three directions e_k 120 deg apart. So under gravity the sphere sits in a well
(frictionless caging). The escape along the axis is the widest one by symmetry, and the throat on the
axis is the tip ring's circumradius less the pad radius. Friction adds force closure: the contacts
also resist an upward pull (a descent faster than g, a gust on the object) once the friction
coefficient reaches tan(beta) (``CageResult.friction_for_closure``).

The sphere's top must also clear the hub (it is in g), and the rotors' clearance at b is reported.
Not modelled: the rigid arm tubes (at z = 0, always above the hub's bottom face, which is stricter on
the axis), the motor bodies inside the discs, and the arms' deflection by the object's weight (the
grasp's statics, the next part of issue #24).
"""

import math
from dataclasses import dataclass

import numpy as np

from smors_drake.pcc import RIGID_ARMS, SOFT_ARMS, rigid_arm_pose, soft_arm_poses

__all__ = ["ArmGeometry", "CageProfile", "CageResult", "curvatures_for_tau", "tau_for_segment1_curvature",
           "arm_arcs", "arm_centreline", "arm_clearance", "rotor_clearance", "cage_profile", "cage",
           "band_at_tau", "caging_map", "recommend_object", "full_actuation_q1", "closing_rotor_clearance",
           "hover_thrusts", "hover_limit_tau", "loaded_curvatures", "first_caging_torque", "caging_study",
           "true_runs", "widest_run"]

ARM_PARTS = ("segment 1", "segment 2", "tip pad", "hub", "rotor disc")
DEPTH_STEP_M = 2.5e-4  # m, the depth grid of a profile; the resting depth is then refined by Brent's method
_STRAIGHT = 1e-9  # rad, |q| below which a segment is a straight line


@dataclass(frozen=True)
class ArmGeometry:
    """The numbers of the vehicle that caging needs (from ``params.VehicleParams``: ``from_params``).

    Lengths in m, curvatures in rad, stiffnesses in N m/rad, torques in N m.
    """

    root_offset_m: float
    length1_m: float
    length2_m: float
    rest1_rad: float
    rest2_rad: float
    stiffness1_Nm_per_rad: float
    stiffness2_Nm_per_rad: float
    beam_radius_m: float
    tip_radius_m: float
    tendon_torque_max_Nm: float
    hub_half_height_m: float
    rigid_arm_length_m: float
    tilt_rad: float
    propeller_radius_m: float
    disc_thickness_m: float
    full_actuation_q1_rad: float  # |q_1| where the wrench map loses rank (``full_actuation_q1``)

    @classmethod
    def from_params(cls, params, full_actuation_q1_rad: float) -> "ArmGeometry":
        """From a ``VehicleParams``; the full-actuation limit comes from ``full_actuation_q1(model)``."""
        sa, r = params.soft_arm, params.rotor
        return cls(sa.root_offset_m, sa.segment1.length_m, sa.segment2.length_m, sa.segment1.rest_curvature_rad,
                   sa.segment2.rest_curvature_rad, sa.segment1.bending_stiffness_Nm_per_rad,
                   sa.segment2.bending_stiffness_Nm_per_rad, sa.beam_radius_m, sa.tip_radius_m,
                   sa.tendon_torque_max_Nm, 0.5 * params.hub.height_m, r.rigid_arm_length_m, r.tilt_rad,
                   r.propeller_radius_m, r.disc_thickness_m, float(full_actuation_q1_rad))


def full_actuation_q1(model) -> float:
    """|q_1| [rad] nearest the rest shape where det F = 0 (all arms alike) for a ``ReducedPccModel``."""
    from smors_drake.evaluation.actuation import singular_segment1_curvatures

    return float(min(abs(q) for q in singular_segment1_curvatures(model)))


def curvatures_for_tau(geom: ArmGeometry, tau):
    """(q_1, q_2) [rad] of the static arm under tendon torque tau [N m], no gravity, no contact:
    q_i = q0_i + tau / k_i."""
    return geom.rest1_rad + tau / geom.stiffness1_Nm_per_rad, geom.rest2_rad + tau / geom.stiffness2_Nm_per_rad


def tau_for_segment1_curvature(geom: ArmGeometry, q1) -> float:
    """The tendon torque [N m] whose static shape has segment-1 curvature q1 [rad]."""
    return (q1 - geom.rest1_rad) * geom.stiffness1_Nm_per_rad


def arm_arcs(geom: ArmGeometry, q1: float, q2: float) -> list[tuple]:
    """The two arcs in the bending plane: (start (r, z) [m], start heading [rad], q [rad], L [m]) each,
    the heading measured down from the arm's outward direction; and the tip (r, z) last."""
    start, heading, arcs = np.array([geom.root_offset_m, 0.0]), 0.0, []
    for q, L in ((q1, geom.length1_m), (q2, geom.length2_m)):
        arcs.append((start, heading, q, L))
        start = _arc_point(start, heading, q, L, 1.0)
        heading += q
    return arcs + [start]


def _arc_point(start, heading, q, L, s):
    """Point at the fraction s (array) of an arc's length."""
    s = np.asarray(s, dtype=float)
    if abs(q) < _STRAIGHT:
        return start + np.multiply.outer(L * s, [math.cos(heading), -math.sin(heading)])
    rho = L / q
    centre = start + rho * np.array([-math.sin(heading), -math.cos(heading)])
    phi = heading + q * s
    return centre + rho * np.stack([np.sin(phi), np.cos(phi)], axis=-1)


def arm_centreline(geom: ArmGeometry, q1: float, q2: float, n: int = 60) -> np.ndarray:
    """(2n, 2) points (r, z) [m] along the centreline, root to tip (for drawing)."""
    arcs = arm_arcs(geom, q1, q2)
    s = np.linspace(0.0, 1.0, n)
    return np.concatenate([_arc_point(*arc, s) for arc in arcs[:2]])


def _distance_to_arc(X, start, heading, q, L):
    """Distance [m] of points X (N, 2) to an arc's centreline, and the nearest points (N, 2)."""
    if abs(q) < _STRAIGHT:
        t = np.array([math.cos(heading), -math.sin(heading)])
        s = np.clip((X - start) @ t, 0.0, L)
        P = start + np.multiply.outer(s, t)
        return np.linalg.norm(X - P, axis=1), P
    rho = L / q
    centre = start + rho * np.array([-math.sin(heading), -math.cos(heading)])
    v = X - centre
    sign = math.copysign(1.0, rho)
    phi = np.arctan2(sign * v[:, 0], sign * v[:, 1])  # angle of the circle's point nearest X
    delta = np.mod(sign * (phi - heading), 2 * math.pi)  # how far along the arc, in |angle|
    inside = delta <= abs(q)
    end = _arc_point(start, heading, q, L, 1.0)
    d_start, d_end = np.linalg.norm(X - start, axis=1), np.linalg.norm(X - end, axis=1)
    d_in = np.abs(np.linalg.norm(v, axis=1) - abs(rho))
    P_in = centre + rho * np.stack([np.sin(phi), np.cos(phi)], axis=-1)
    dist = np.where(inside, d_in, np.minimum(d_start, d_end))
    P = np.where(inside[:, None], P_in, np.where((d_start <= d_end)[:, None], start, end))
    return dist, P


def arm_clearance(geom: ArmGeometry, q1: float, q2: float, X) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Distance [m] from points X (N, 2) of the bending plane to the arm's surface (the beam along the arcs,
    the tip pad), the nearest centreline point (N, 2) and the part (0 segment 1, 1 segment 2, 2 tip pad)."""
    X = np.atleast_2d(np.asarray(X, dtype=float))
    arcs = arm_arcs(geom, q1, q2)
    d1, P1 = _distance_to_arc(X, *arcs[0])
    d2, P2 = _distance_to_arc(X, *arcs[1])
    tip = arcs[2]
    candidates = np.stack([d1 - geom.beam_radius_m, d2 - geom.beam_radius_m,
                           np.linalg.norm(X - tip, axis=1) - geom.tip_radius_m])
    part = np.argmin(candidates, axis=0)
    P = np.stack([P1, P2, np.broadcast_to(tip, X.shape)])[part, np.arange(len(X))]
    return candidates[part, np.arange(len(X))], P, part


def _rotor_discs(geom: ArmGeometry, q1: float):
    """(centres (6, 3), unit axes (6, 3)) of the rotor discs in B [m]."""
    centres, axes = [], []
    for i in SOFT_ARMS:
        R_BP, p_BP, _, _ = soft_arm_poses(i, q1, 0.0, geom.length1_m, geom.length2_m, geom.root_offset_m,
                                          geom.tilt_rad)
        centres.append(p_BP)
        axes.append(R_BP[:, 2])
    for i in RIGID_ARMS:
        R_BP, p_BP = rigid_arm_pose(i, geom.rigid_arm_length_m, geom.tilt_rad)
        centres.append(p_BP)
        axes.append(R_BP[:, 2])
    return np.array(centres, dtype=float), np.array(axes, dtype=float)


def rotor_clearance(geom: ArmGeometry, q1: float, depth_m) -> np.ndarray:
    """Distance [m] from the axis points at ``depth_m`` (N) below O_B to the nearest rotor disc, each disc
    a cylinder of ``propeller_radius_m`` and ``disc_thickness_m`` about its propeller axis."""
    depth = np.atleast_1d(np.asarray(depth_m, dtype=float))
    centres, axes = _rotor_discs(geom, q1)
    c = np.stack([np.zeros_like(depth), np.zeros_like(depth), -depth], axis=-1)  # (N, 3)
    w = c[:, None, :] - centres[None]  # (N, 6, 3)
    h = np.einsum("nkj,kj->nk", w, axes)
    radial = np.linalg.norm(w - h[..., None] * axes[None], axis=-1)
    dh = np.maximum(np.abs(h) - 0.5 * geom.disc_thickness_m, 0.0)
    dr = np.maximum(radial - geom.propeller_radius_m, 0.0)
    return np.hypot(dh, dr).min(axis=1)


@dataclass
class CageProfile:
    """The room on the hub axis for one arm shape: g(d) = min over the parts of their clearances [m]."""

    tau_Nm: float
    q1_rad: float
    q2_rad: float
    depth_m: np.ndarray  # (N,) the grid, from the hub's bottom face to below the lowest part
    arm_m: np.ndarray  # (N,) clearance to the soft arms
    hub_m: np.ndarray  # (N,) to the hub's bottom face
    rotor_m: np.ndarray  # (N,) to the rotor discs
    tip_r_m: float  # the tips' distance from the axis
    tip_depth_m: float  # the tips' depth below O_B

    @property
    def room_m(self) -> np.ndarray:
        """g(d): the largest sphere radius that fits at each depth."""
        return np.minimum(np.minimum(self.arm_m, self.hub_m), self.rotor_m)


def _clearances(geom, q1, q2, depth):
    X = np.stack([np.zeros_like(depth), -depth], axis=-1)
    arm, _, _ = arm_clearance(geom, q1, q2, X)
    return arm, depth - geom.hub_half_height_m, rotor_clearance(geom, q1, depth)


def cage_profile(geom: ArmGeometry, tau_Nm: float, q=None) -> CageProfile:
    """The profile of the static shape under ``tau_Nm`` (or of the shape ``q`` = (q_1, q_2) if given)."""
    q1, q2 = curvatures_for_tau(geom, tau_Nm) if q is None else q
    tip = arm_arcs(geom, q1, q2)[2]
    centres, _ = _rotor_discs(geom, q1)
    lowest = max(-tip[1] + geom.tip_radius_m, float(-centres[:, 2].min()) + geom.propeller_radius_m,
                 geom.length1_m + geom.length2_m)
    depth = np.arange(geom.hub_half_height_m, lowest + DEPTH_STEP_M, DEPTH_STEP_M)
    arm, hub, rotor = _clearances(geom, q1, q2, depth)
    return CageProfile(float(tau_Nm), float(q1), float(q2), depth, arm, hub, rotor, float(tip[0]), float(-tip[1]))


@dataclass
class CageResult:
    """Whether a sphere of ``radius_m`` is caged by one arm shape, and how (``cage``)."""

    radius_m: float
    tau_Nm: float
    q1_rad: float
    q2_rad: float
    caged: bool
    # "caged", "falls through", "does not fit", "does not fit inside the arms", "held by a rotor disc",
    # "rests above the equator"
    reason: str
    depth_m: float = math.nan  # the resting depth of the sphere's centre below O_B
    contact_part: str = ""  # the part it rests on: segment 1, segment 2 or tip pad
    contact_r_m: float = math.nan  # the contact's nearest centreline point (r, z) in the bending plane
    contact_z_m: float = math.nan
    contact_below_equator_rad: float = math.nan  # beta, of the contact normal
    rotor_clearance_m: float = math.nan  # of the sphere at rest to the nearest rotor disc
    hub_clearance_m: float = math.nan  # of its top to the hub's bottom face
    tip_r_m: float = math.nan
    tip_depth_m: float = math.nan
    within_tendon_limit: bool = False  # |tau| <= tendon_torque_max_Nm
    fully_actuated: bool = False  # |q_1| < full_actuation_q1_rad

    @property
    def friction_for_closure(self) -> float:
        """tan(beta): the friction coefficient from which the contacts also resist an upward pull."""
        return math.tan(self.contact_below_equator_rad)


def cage(geom: ArmGeometry, profile: CageProfile, radius_m: float) -> CageResult:
    """Judge a sphere of ``radius_m`` [m] on the axis against one arm shape (the criterion: module doc)."""
    out = CageResult(float(radius_m), profile.tau_Nm, profile.q1_rad, profile.q2_rad, False, "does not fit",
                     tip_r_m=profile.tip_r_m, tip_depth_m=profile.tip_depth_m,
                     within_tendon_limit=abs(profile.tau_Nm) <= geom.tendon_torque_max_Nm + 1e-12,
                     fully_actuated=abs(profile.q1_rad) < geom.full_actuation_q1_rad)
    fits = profile.room_m >= radius_m
    if not fits.any():
        return out
    ends = np.flatnonzero(fits[:-1] & ~fits[1:])  # last fitting index of each bounded interval
    if len(ends) == 0:  # it fits somewhere but nothing holds it: inside the arms it passes the throat
        above_tips = profile.depth_m < profile.tip_depth_m
        out.reason = "falls through" if (fits & above_tips).any() else "does not fit inside the arms"
        return out
    j = ends[-1]
    d0, d1 = profile.depth_m[j], profile.depth_m[j + 1]

    def excess(d):
        return min(c[0] for c in _clearances(geom, profile.q1_rad, profile.q2_rad, np.array([d]))) - radius_m

    from scipy.optimize import brentq

    b = brentq(excess, d0, d1, xtol=1e-10) if excess(d0) * excess(d1) < 0 else d0
    arm, hub, rotor = (c[0] for c in _clearances(geom, profile.q1_rad, profile.q2_rad, np.array([b])))
    out.depth_m, out.rotor_clearance_m, out.hub_clearance_m = float(b), float(rotor - radius_m), float(hub - radius_m)
    if rotor < arm:
        out.reason = "held by a rotor disc"
        return out
    _, P, part = arm_clearance(geom, profile.q1_rad, profile.q2_rad, np.array([[0.0, -b]]))
    out.contact_part = ARM_PARTS[int(part[0])]
    out.contact_r_m, out.contact_z_m = float(P[0, 0]), float(P[0, 1])
    out.contact_below_equator_rad = float(math.atan2(-(P[0, 1] + b), P[0, 0]))
    out.caged, out.reason = out.contact_below_equator_rad > 0.0, "caged"
    if not out.caged:
        out.reason = "rests above the equator"
    return out


def band_at_tau(geom: ArmGeometry, profile: CageProfile, radii, caged=None) -> list[tuple[float, float]]:
    """The intervals [R_lo, R_hi] [m] of caged radii for one shape, their ends refined by bisection to 1e-6 m
    from the grid ``radii`` (``caged``: the verdicts on that grid, if known)."""
    radii = np.asarray(radii, dtype=float)
    if caged is None:
        caged = np.array([cage(geom, profile, R).caged for R in radii])

    def edge(lo, hi):  # caged(lo) != caged(hi)
        c_lo = cage(geom, profile, lo).caged
        while hi - lo > 1e-6:
            mid = 0.5 * (lo + hi)
            if cage(geom, profile, mid).caged == c_lo:
                lo = mid
            else:
                hi = mid
        return lo if c_lo else hi

    out = []
    for start, k in true_runs(caged):
        lo = edge(radii[start - 1], radii[start]) if start > 0 else radii[start]
        hi = edge(radii[k], radii[k + 1]) if k + 1 < len(radii) else radii[k]
        out.append((float(lo), float(hi)))
    return out


def widest_run(mask, taus) -> tuple[int, int, int] | None:
    """(column, first row, last row) of the widest run of True down a column of ``mask`` (n_tau, n_R), its width
    measured in ``taus`` (the first of equal widths); None if ``mask`` has no True."""
    best = None
    for b in range(mask.shape[1]):
        for start, stop in true_runs(mask[:, b]):
            width = taus[stop] - taus[start]
            if best is None or width > best[0] + 1e-12:
                best = (width, b, start, stop)
    return None if best is None else best[1:]


def true_runs(mask) -> list[tuple[int, int]]:
    """(first, last) index of each run of True in ``mask``, in order."""
    runs, k = [], 0
    while k < len(mask):
        if not mask[k]:
            k += 1
            continue
        start = k
        while k + 1 < len(mask) and mask[k + 1]:
            k += 1
        runs.append((start, k))
        k += 1
    return runs


def caging_map(geom: ArmGeometry, taus, radii) -> dict:
    """The map over tendon torque and sphere radius: caged (n_tau, n_R), resting depth [m] (NaN where not
    caged), the rotor clearance [m], the contact angle beta [rad], the shapes' q_1, q_2 [rad], and per torque
    the bands of caged radii with refined ends ("bands_m", ``band_at_tau``)."""
    taus, radii = np.asarray(taus, dtype=float), np.asarray(radii, dtype=float)
    shape = (len(taus), len(radii))
    caged, depth, rotor, beta = np.zeros(shape, bool), np.full(shape, np.nan), np.full(shape, np.nan), np.full(
        shape, np.nan)
    q1, q2 = curvatures_for_tau(geom, taus)
    bands = []
    for a, tau in enumerate(taus):
        profile = cage_profile(geom, tau)
        for b, R in enumerate(radii):
            res = cage(geom, profile, R)
            if res.caged:
                caged[a, b], depth[a, b] = True, res.depth_m
                rotor[a, b], beta[a, b] = res.rotor_clearance_m, res.contact_below_equator_rad
        bands.append(band_at_tau(geom, profile, radii, caged[a]))
    return {"tau_Nm": taus, "radius_m": radii, "q1_rad": q1, "q2_rad": q2, "caged": caged, "depth_m": depth,
            "rotor_clearance_m": rotor, "contact_below_equator_rad": beta, "bands_m": bands}


def recommend_object(geom: ArmGeometry, grid: dict, tau_lo: float, tau_hi: float) -> dict | None:
    """The sphere radius with the widest interval of caging tendon torques inside [tau_lo, tau_hi] [N m]
    (the torque range a vehicle may use), held at the middle of that interval.

    The interval's ends are refined by bisection in tau to 1e-4 N m. Returns None if no radius of the grid
    is caged inside the range; else the radius, the torque, its margins (to the ends of the interval, to the
    tendon limit, to the full-actuation limit in q_1, and in R to the ends of the band at that torque)
    and the ``CageResult`` at rest, as a dict.
    """
    taus, radii, caged = grid["tau_Nm"], grid["radius_m"], grid["caged"]
    inside = (taus >= tau_lo) & (taus <= tau_hi)
    best = widest_run(caged & inside[:, None], taus)
    if best is None:
        return None
    b, start, stop = best
    R = float(radii[b])

    def caged_at(tau):
        return tau_lo <= tau <= tau_hi and cage(geom, cage_profile(geom, tau), R).caged

    def edge(inner, outer):
        while abs(outer - inner) > 1e-4:
            mid = 0.5 * (inner + outer)
            inner, outer = (mid, outer) if caged_at(mid) else (inner, mid)
        return inner

    lo = edge(taus[start], taus[start - 1]) if start > 0 else taus[start]
    hi = edge(taus[stop], taus[stop + 1]) if stop + 1 < len(taus) else taus[stop]
    tau = 0.5 * (lo + hi)
    profile = cage_profile(geom, tau)
    res = cage(geom, profile, R)
    spacing = float(radii[1] - radii[0]) if len(radii) > 1 else 0.01
    band = [iv for iv in band_at_tau(geom, profile, np.arange(0.5 * spacing, radii[-1] + spacing, 0.25 * spacing))
            if iv[0] <= R <= iv[1]]
    R_lo, R_hi = band[0] if band else (math.nan, math.nan)
    return {"radius_m": R, "tau_Nm": float(tau), "tau_interval_Nm": [float(lo), float(hi)],
            "tau_margin_Nm": float(0.5 * (hi - lo)), "tendon_margin_Nm": float(geom.tendon_torque_max_Nm - abs(tau)),
            "q1_margin_to_full_actuation_rad": float(geom.full_actuation_q1_rad - abs(res.q1_rad)),
            "band_at_tau_m": [R_lo, R_hi], "radius_margin_m": float(min(R - R_lo, R_hi - R)), "rest": res}


def closing_rotor_clearance(geom: ArmGeometry, result: CageResult, tau_open_Nm: float = 0.0, n: int = 61) -> float:
    """Smallest clearance [m] between the sphere (at its resting depth) and the rotor discs while the arms
    close from ``tau_open_Nm`` to the caging torque: the discs ride on the arms and sweep towards it."""
    taus = np.linspace(tau_open_Nm, result.tau_Nm, n)
    q1, _ = curvatures_for_tau(geom, taus)
    return float(min(rotor_clearance(geom, q, result.depth_m)[0] for q in q1) - result.radius_m)


def hover_thrusts(model, q1: float, q2: float, gravity_mps2: float | None = None) -> np.ndarray:
    """The six thrusts [N] that hold the vehicle (no object) level in hover with all arms at (q1, q2):
    F f = [0, 0, m g, 0, 0, 0] with the 6 x 6 wrench map F (``evaluation.actuation``); the arms' centre of
    mass stays on the hub axis by symmetry, so gravity has no moment about O_B."""
    from smors_drake.evaluation.actuation import wrench_allocation

    F = wrench_allocation(model, [q1, q2] * 3)
    g = model.gravity_mps2 if gravity_mps2 is None else gravity_mps2
    mass = model.plant.CalcTotalMass(model.context)
    return np.linalg.solve(F, np.array([0.0, 0.0, mass * g, 0.0, 0.0, 0.0]))


def hover_limit_tau(model, params, geom: ArmGeometry, tau_hi: float) -> float:
    """The largest tendon torque [N m] up to ``tau_hi``, from the rest shape (tau = 0) up, at which the vehicle
    (no object) still hovers with every thrust inside [thrust_min_N, thrust_max_N] (``hover_thrusts``); the
    curled soft arms turn their rotors sideways, so the thrusts grow with q_1. Bisection to 1e-4 N m."""
    r = params.rotor

    def feasible(tau):
        f = hover_thrusts(model, *curvatures_for_tau(geom, tau))
        return bool(np.all(f >= r.thrust_min_N) and np.all(f <= r.thrust_max_N))

    if feasible(tau_hi):
        return float(tau_hi)
    if not feasible(0.0):
        return math.nan
    lo, hi = 0.0, float(tau_hi)
    while hi - lo > 1e-4:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if feasible(mid) else (lo, mid)
    return lo


def loaded_curvatures(model, tau_Nm: float, soft_thrust_N: float = 0.0, q_start=None) -> tuple[float, float]:
    """(q_1, q_2) [rad] of an arm at rest under tendon torque ``tau_Nm``, gravity (the model's) and a thrust
    ``soft_thrust_N`` [N] on each soft-arm rotor, the hub level and held: K (q - q0) + g_q(q) = G(q) u on
    the arm rows of a ``model.reduced.ReducedPccModel`` (all arms alike; no object)."""
    from scipy.optimize import fsolve

    from smors_drake.model.reduced import N_BODY, ReducedState

    u = np.zeros(9)
    u[[0, 2, 4]] = soft_thrust_N
    u[6:] = tau_Nm
    q0 = model.rest_curvature[:2]
    k = model.stiffness[:2]

    def residual(q):
        model.set_state(ReducedState(np.zeros(3), [1.0, 0.0, 0.0, 0.0], list(q) * 3))
        rhs = model.input_matrix() @ u - model.gravity()
        return (k * (q - q0) - rhs[N_BODY:N_BODY + 2])

    start = q0 + tau_Nm / k if q_start is None else np.asarray(q_start, dtype=float)
    q = fsolve(residual, start, xtol=1e-12)
    return float(q[0]), float(q[1])


def first_caging_torque(geom: ArmGeometry, grid: dict) -> float:
    """The smallest tendon torque [N m] of the map at which any sphere is caged, refined by bisection to
    1e-4 N m between grid torques (NaN if none)."""
    rows = np.flatnonzero(grid["caged"].any(axis=1))
    if len(rows) == 0:
        return math.nan
    a = rows[0]
    if a == 0:
        return float(grid["tau_Nm"][0])
    radii = grid["radius_m"]
    fine = np.arange(radii[0], radii[-1], 0.1 * (radii[1] - radii[0]))

    def any_caged(tau):
        profile = cage_profile(geom, tau)
        return any(cage(geom, profile, R).caged for R in fine)

    lo, hi = float(grid["tau_Nm"][a - 1]), float(grid["tau_Nm"][a])
    while hi - lo > 1e-4:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if any_caged(mid) else (mid, hi)
    return hi


def _result_dict(res: CageResult) -> dict:
    out = {k: v for k, v in vars(res).items()}
    out["friction_for_closure"] = res.friction_for_closure if res.caged else math.nan
    return out


def _recommendation_dict(geom, model, rec) -> dict:
    """A ``recommend_object`` result made plain, with the checks under load and in hover."""
    res = rec["rest"]
    out = {k: v for k, v in rec.items() if k != "rest"} | {"rest": _result_dict(res)}
    out["closing_rotor_clearance_m"] = closing_rotor_clearance(geom, res)
    thrusts = hover_thrusts(model, res.q1_rad, res.q2_rad)
    out["hover_thrusts_N"] = [float(f) for f in thrusts]
    for name, soft in (("gravity", 0.0), ("hover", float(np.mean(thrusts[[0, 2, 4]])))):
        q = loaded_curvatures(model, res.tau_Nm, soft_thrust_N=soft)
        loaded = cage(geom, cage_profile(geom, res.tau_Nm, q=q), res.radius_m)
        out[f"under_{name}"] = {"q1_rad": q[0], "q2_rad": q[1], "soft_thrust_N": soft, "caged": loaded.caged,
                                "reason": loaded.reason, "depth_m": loaded.depth_m}
    return out


def caging_study(params, taus=None, radii=None, model=None) -> tuple[ArmGeometry, dict, dict]:
    """The caging map of a vehicle and what it recommends: (geometry, map, summary).

    ``taus`` [N m] default: -tau_max to the full-actuation torque in 0.1 N m steps; ``radii`` [m]: 5 to 300 mm
    in 2.5 mm steps. The summary (plain numbers, for ``caging_map.json``): the limits; the caged radius range
    inside the limits (tendon, full actuation, hover thrusts: ``hover_limit_tau``), inside hover and full
    actuation, and inside full actuation alone; the smallest torque that cages anything; the recommended
    object inside the limits (None if the band is empty there) and the best one with the tendon limit lifted
    (``recommend_object``), each checked under gravity and hover thrust (``loaded_curvatures``), in hover
    (``hover_thrusts``) and while closing (``closing_rotor_clearance``).
    """
    from smors_drake.model.reduced import ReducedPccModel

    model = ReducedPccModel(params) if model is None else model
    geom = ArmGeometry.from_params(params, full_actuation_q1(model))
    tmax = geom.tendon_torque_max_Nm
    tau_fa = tau_for_segment1_curvature(geom, geom.full_actuation_q1_rad)
    taus = np.arange(-tmax, tau_fa + 1e-9, 0.1) if taus is None else np.asarray(taus, dtype=float)
    radii = np.arange(0.005, 0.3 + 1e-9, 0.0025) if radii is None else np.asarray(radii, dtype=float)
    grid = caging_map(geom, taus, radii)

    def radius_range(lo, hi):
        ivs = [iv for t, b in zip(taus, grid["bands_m"], strict=True) if lo <= t <= hi for iv in b]
        return [min(iv[0] for iv in ivs), max(iv[1] for iv in ivs)] if ivs else None

    # the torques a vehicle may use: inside full actuation (q_1 short of the singular value) and with a
    # feasible hover; inside the tendon limit too, or beyond it (what a stronger winch would give)
    tau_hover = hover_limit_tau(model, params, geom, tau_fa - 1e-9)
    actuated = (-tmax, tau_fa - 1e-9)
    usable = (-tmax, min(tau_hover, tau_fa - 1e-9))
    tendon = (-tmax, min(tmax, usable[1]))
    summary = {
        "tendon_torque_max_Nm": tmax, "full_actuation_q1_rad": geom.full_actuation_q1_rad,
        "full_actuation_tau_Nm": tau_fa, "hover_limit_tau_Nm": tau_hover,
        "hover_limit_q1_rad": float(curvatures_for_tau(geom, tau_hover)[0]),
        "rest_curvatures_rad": [geom.rest1_rad, geom.rest2_rad],
        "stiffnesses_Nm_per_rad": [geom.stiffness1_Nm_per_rad, geom.stiffness2_Nm_per_rad],
        "grid": {"tau_Nm": [float(taus[0]), float(taus[-1]), len(taus)],
                 "radius_m": [float(radii[0]), float(radii[-1]), len(radii)]},
        "cageable_radius_m_within_limits": radius_range(*tendon),
        "cageable_radius_m_within_hover_and_full_actuation": radius_range(*usable),
        "cageable_radius_m_within_full_actuation": radius_range(*actuated),
        "first_caging_tau_Nm": first_caging_torque(geom, grid),
        "bands": [{"tau_Nm": float(t), "q1_rad": float(q1), "q2_rad": float(q2), "radius_m": b}
                  for t, q1, q2, b in zip(taus, grid["q1_rad"], grid["q2_rad"], grid["bands_m"], strict=True)],
    }
    for name, (lo, hi) in (("within_limits", tendon), ("beyond_tendon_limit", usable)):
        rec = recommend_object(geom, grid, lo, hi)
        summary[f"recommended_{name}"] = None if rec is None else _recommendation_dict(geom, model, rec)
    return geom, grid, summary
