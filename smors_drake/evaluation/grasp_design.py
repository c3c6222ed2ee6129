"""Which closing torque holds a given ball, and where it then sits: the grasp the loaded caging map designs.

For a ball of radius R and mass m on the hub's axis, the arms closed at tendon torque tau hold it when the
hover trim with its weight on the arms (``loaded_caging.held_trim``, the tendon torque held) cages it
within the vehicle's limits. A hover is within the limits when each rotor keeps ``THRUST_RESERVE`` of its thrust
for the controller. The torques that hold it form a run [tau_lo, tau_hi]; the grasp closes at its
middle (the widest margin to both ends: the ball falls through below tau_lo, the hover needs more thrust
than the rotors give, or the ball no longer fits, above tau_hi), and the ball's centre then rests
``object_depth_m`` below O_B. Nothing here knows the controller: it is the plan a pick-and-place reference
starts from, and the reason it gives when no torque holds the ball.
"""

import dataclasses
import math

import numpy as np

from smors_drake.evaluation.caging import ArmGeometry, cage, cage_profile, full_actuation_q1
from smors_drake.evaluation.loaded_caging import held_trim, hover_equilibrium, largest_held_mass
from smors_drake.model.reduced import ReducedPccModel
from smors_drake.model.trim import TrimInfeasible

COARSE_STEP_NM = 0.25  # N m, the scan of the tendon torques
# The share of each rotor's thrust limit the held hover leaves to the controller (lifting, carrying, a ball off
# the axis): held means within (1 - THRUST_RESERVE) of the limit. Measured: on the grasp vehicle with 9 N
# motors the held hover needed 8.5 N (a 5.5% reserve), and 22 of the grasp's 32 Monte Carlo points lost
# tracking or struck a rotor, their commands at a limit in 8-67% of their steps; three of them, rerun with
# 10 N (a 15% reserve), all held.
THRUST_RESERVE = 0.1
EDGE_TOL_NM = 0.05  # N m, each end of the held run refined to this (each step costs ~0.5 s)


@dataclasses.dataclass
class GraspDesign:
    """A closing torque for a ball and what it gives (or, with ``reason``, why none holds it)."""

    radius_m: float
    mass_kg: float
    close_tendon_Nm: float = math.nan  # the middle of the held run
    held_run_Nm: tuple = (math.nan, math.nan)  # the tendon torques that hold it
    object_depth_m: float = math.nan  # the ball's centre below O_B, held at close_tendon_Nm
    thrust_max_N: float = math.nan  # the largest rotor thrust of that hover
    contact_below_equator_rad: float = math.nan
    contact_part: str = ""
    reason: str = ""  # empty when held; else (key, allowed) of the refusal in ``refusal``
    refusal: tuple = ()

    @property
    def held(self) -> bool:
        """Whether a closing torque holds the ball."""
        return not self.reason

    def summary(self) -> dict:
        """Plain data (metrics.json)."""
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in dataclasses.asdict(self).items()}


def _setup(params, gravity_mps2):
    model = ReducedPccModel(params, gravity_mps2=gravity_mps2)
    return model, ArmGeometry.from_params(params, full_actuation_q1(model))


HELD_TOL_RAD = 1e-7  # rad: the contact iteration stops when q moves less (the map's 1e-9 costs twice the time)


def _held(model, geom, tau, radius_m, mass_kg, memo=None):
    key = round(float(tau), 9)
    if memo is not None and key in memo:
        return memo[key]
    try:
        start = hover_equilibrium(model, tau)
        point = held_trim(model, geom, start, radius_m, mass_kg, hold="tendon", tol_rad=HELD_TOL_RAD)
    except TrimInfeasible:
        point = None
    if memo is not None:
        memo[key] = point
    return point


def design_grasp(params, radius_m: float, mass_kg: float, gravity_mps2: float,
                 close_tendon_Nm: float | None = None) -> GraspDesign:
    """The grasp of a ball of ``radius_m`` [m], ``mass_kg`` [kg] by the vehicle ``params`` (module docstring);
    with ``close_tendon_Nm`` the closing torque is that one (judged, not chosen). Computed once per arguments
    (a scenario's check and its plan ask the same)."""
    tau = None if close_tendon_Nm is None else float(close_tendon_Nm)
    key = (repr(params), float(radius_m), float(mass_kg), float(gravity_mps2), tau)
    if key not in _DESIGNS:
        _DESIGNS[key] = _compute(params, float(radius_m), float(mass_kg), float(gravity_mps2), tau)
    return dataclasses.replace(_DESIGNS[key])


_DESIGNS: dict = {}


def with_reserve(params):
    """``params`` with its rotors' thrust limit lowered by ``THRUST_RESERVE`` (what a held hover may use)."""
    rotor = dataclasses.replace(params.rotor, thrust_max_N=params.rotor.thrust_max_N * (1.0 - THRUST_RESERVE))
    return dataclasses.replace(params, rotor=rotor)


def _compute(params, radius_m, mass_kg, gravity_mps2, close_tendon_Nm) -> GraspDesign:
    params = with_reserve(params)
    model, geom = _setup(params, gravity_mps2)
    limit = params.soft_arm.tendon_torque_max_Nm
    out = GraspDesign(radius_m, mass_kg)
    if close_tendon_Nm is not None:
        taus = np.array([close_tendon_Nm])
    else:
        taus = np.arange(0.0, limit + 1e-9, COARSE_STEP_NM)
    memo = {}
    held = []
    for tau in taus:
        point = _held(model, geom, tau, radius_m, mass_kg, memo)
        held.append(point is not None and point.held)
    held = np.array(held)
    if not held.any():
        return _refuse(out, model, geom, taus, radius_m, mass_kg, params)
    if close_tendon_Nm is None:  # the widest run on the coarse grid, its ends refined by bisection
        best, start = (0, 0, 0), None
        for k, h in enumerate(list(held) + [False]):
            if h and start is None:
                start = k
            elif not h and start is not None:
                best = max(best, (k - start, start, k - 1))
                start = None
        _, a, b = best

        def holds(tau):
            p = _held(model, geom, tau, radius_m, mass_kg, memo)
            return p is not None and p.held

        def edge(inside, outside):
            while abs(outside - inside) > EDGE_TOL_NM:
                mid = 0.5 * (inside + outside)
                inside, outside = (mid, outside) if holds(mid) else (inside, mid)
            return inside

        lo = edge(taus[a], taus[a - 1]) if a > 0 else float(taus[a])
        hi = edge(taus[b], taus[b + 1]) if b + 1 < len(taus) else float(taus[b])
        tau = 0.5 * (lo + hi)
        if not holds(tau):  # a run with a hole at its middle: its best grid point instead
            tau = float(taus[(a + b) // 2])
        out.held_run_Nm = (float(lo), float(hi))
    else:
        tau = float(close_tendon_Nm)
    point = _held(model, geom, tau, radius_m, mass_kg, memo)
    out.close_tendon_Nm = float(tau)
    out.object_depth_m = float(point.cage.depth_m)
    out.thrust_max_N = float(np.max(point.trim.u[:6]))
    out.contact_below_equator_rad = float(point.cage.contact_below_equator_rad)
    out.contact_part = point.cage.contact_part
    return out


def _refuse(out, model, geom, taus, radius_m, mass_kg, params) -> GraspDesign:
    """Why no torque of ``taus`` holds the ball: it is caged at none (its radius), or too heavy (its mass)."""
    caged = [t for t in taus if cage(geom, cage_profile(geom, t), radius_m).caged]
    what = (f"at {taus[0]:g} N m" if len(taus) == 1 else
            f"at any tendon torque up to soft_arm.tendon_torque_max_Nm = {params.soft_arm.tendon_torque_max_Nm:g} N m")
    if not caged:
        radii = np.arange(0.01, 0.5, 0.002)
        band = [r for r in radii if any(cage(geom, cage_profile(geom, t), r).caged for t in taus)]
        shown = f"{1000 * band[0]:.0f}-{1000 * band[-1]:.0f} mm" if band else "none"
        out.reason = "not caged"
        out.refusal = ("object.radius_m", radius_m, f"a radius the closed arms cage {what} (this vehicle cages "
                                                    f"{shown})")
        return out
    heaviest, where = 0.0, caged[0]
    for t in caged:
        try:
            m = largest_held_mass(model, geom, hover_equilibrium(model, t), radius_m, m_hi=5.0, tol_kg=0.005,
                                  hold="tendon")
        except TrimInfeasible:
            continue
        if np.isfinite(m) and m > heaviest:
            heaviest, where = m, t
    if heaviest == 0.0:  # caged without its weight, but no hover holds it there even weightless
        why = _held(model, geom, caged[len(caged) // 2], radius_m, 0.0)
        out.reason = "not held"
        out.refusal = ("object.radius_m", radius_m, f"a radius the closed arms hold in hover {what}: this one is "
                                                    f"caged at {caged[0]:g}-{caged[-1]:g} N m, but there "
                                                    f"{why.reason if why is not None else 'no hover trim'}")
        return out
    out.reason = "too heavy"
    out.refusal = ("object.mass_kg", mass_kg, f"<= {heaviest:.3f} kg, the heaviest ball of this radius the vehicle "
                                              f"holds in hover {what} (at {where:g} N m, within "
                                              f"{100 * (1 - THRUST_RESERVE):.0f}% of the thrust limit: "
                                              f"{params.rotor.thrust_max_N:.3g} N)")
    return out
