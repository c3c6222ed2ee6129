"""The caging map of the soft arms (``smors_drake.evaluation.caging``, issue #24): closed-form shapes, the
criterion's edges (the throat, a sphere too large), the limits, and the second vehicle's different map."""

import math
from pathlib import Path

import numpy as np
import pytest

from smors_drake.evaluation.caging import (
    ArmGeometry,
    arm_arcs,
    arm_clearance,
    cage,
    cage_profile,
    caging_map,
    caging_study,
    curvatures_for_tau,
    full_actuation_q1,
    recommend_object,
    tau_for_segment1_curvature,
)
from smors_drake.model.reduced import ReducedPccModel
from smors_drake.params import load_vehicle
from smors_drake.pcc import end_effector_position

SECOND = Path(__file__).resolve().parents[1] / "diagrams" / "vehicles" / "second.yaml"
COARSE_TAUS = np.arange(-3.0, 9.31, 0.5)
COARSE_RADII = np.arange(0.01, 0.3, 0.01)


@pytest.fixture(scope="module")
def default():
    params = load_vehicle()
    model = ReducedPccModel(params)
    return params, model, ArmGeometry.from_params(params, full_actuation_q1(model))


def test_a_straight_first_segment_has_its_closed_form_tip(default):
    """tau = -k_1 q0_1 straightens segment 1: the tip is at r0 + L1 + L2 sin(q2)/q2, depth L2 (1 - cos q2)/q2,
    written out by hand; and every shape's tip is pcc's end effector (x, z) of arm 1."""
    _, _, g = default
    tau = -g.stiffness1_Nm_per_rad * g.rest1_rad
    q1, q2 = curvatures_for_tau(g, tau)
    assert q1 == 0.0 and q2 == pytest.approx(0.8 - 3.0 / 8.0)
    tip = arm_arcs(g, q1, q2)[2]
    np.testing.assert_allclose(tip, [0.05 + 0.20 + 0.15 * math.sin(q2) / q2, -0.15 * (1 - math.cos(q2)) / q2],
                               atol=1e-14)
    for tau in (-3.0, 0.0, 2.5, 6.0, 9.0):
        q1, q2 = curvatures_for_tau(g, tau)
        p = end_effector_position(1, q1, q2, g.length1_m, g.length2_m, g.root_offset_m)
        np.testing.assert_allclose(arm_arcs(g, q1, q2)[2], [p[0], p[2]], atol=1e-14)
    assert tau_for_segment1_curvature(g, 0.0) == pytest.approx(-3.0)


def test_the_arm_clearance_is_measured_from_the_arc_not_the_chord(default):
    """Seen from its centre of curvature, segment 1's arc is at its radius L1/q1 (its chord is nearer; a
    straight segment 2 leaves along the tangent, farther away)."""
    _, _, g = default
    q1, q2 = 1.0, 0.0
    rho = g.length1_m / q1
    centre = np.array([g.root_offset_m, -rho])  # below the root: the arc leaves it horizontally
    d, P, part = arm_clearance(g, q1, q2, centre[None])
    assert part[0] == 0
    assert d[0] == pytest.approx(rho - g.beam_radius_m, abs=1e-12)
    assert np.linalg.norm(P[0] - centre) == pytest.approx(rho, abs=1e-12)


def test_the_throat_is_the_tip_ring_and_a_large_sphere_is_refused(default):
    """At 6 N m a sphere caged just above the throat (tips' radius less the pad's) passes it just below; one
    as large as the arms falls past nothing: it does not fit inside them."""
    _, _, g = default
    profile = cage_profile(g, 6.0)
    throat = profile.tip_r_m - g.tip_radius_m
    above, below = cage(g, profile, throat + 1e-4), cage(g, profile, throat - 1e-4)
    assert above.caged and above.contact_part == "tip pad" and above.contact_below_equator_rad > 0
    assert below.reason == "falls through" and not below.caged
    assert above.depth_m > profile.tip_depth_m - (throat + 1e-4) and above.depth_m < profile.tip_depth_m
    huge = cage(g, profile, 0.25)
    assert not huge.caged and huge.reason.startswith("does not fit")


def test_the_default_arms_cage_nothing_within_the_tendon_limit(default):
    """3 N m curls the tips to 216 mm from the axis only: a sphere that does not pass them is pushed into the hub.
    Caging starts above the tendon limit and, on the map, every shape held stays fully actuated."""
    _, _, g = default
    grid = caging_map(g, COARSE_TAUS, COARSE_RADII)
    within = np.abs(grid["tau_Nm"]) <= g.tendon_torque_max_Nm
    assert not grid["caged"][within].any()
    assert grid["caged"][~within].any()
    tau_fa = tau_for_segment1_curvature(g, g.full_actuation_q1_rad)
    assert tau_fa == pytest.approx(6.0 * (2.0507 - 0.5), abs=1e-2)
    rec = recommend_object(g, grid, -3.0, tau_fa - 1e-9)
    assert rec is not None and rec["rest"].fully_actuated and abs(rec["rest"].q1_rad) < g.full_actuation_q1_rad
    assert rec["tau_interval_Nm"][1] <= tau_fa and rec["radius_margin_m"] > 0 and rec["tau_margin_Nm"] > 0
    assert recommend_object(g, grid, -3.0, 3.0) is None
    beyond = cage(g, cage_profile(g, tau_fa + 0.5), 0.03)
    assert not beyond.fully_actuated


def test_the_second_vehicle_has_its_own_map(default):
    """Longer, stiffer first segments (0.28 m, 9 N m/rad) and a 25 deg tilt: its own singular q_1, caging
    starting at a larger torque, and larger spheres at a torque that cages on both."""
    _, model, g = default
    _, grid, summary = caging_study(load_vehicle(SECOND), taus=COARSE_TAUS, radii=COARSE_RADII)
    assert summary["full_actuation_q1_rad"] > g.full_actuation_q1_rad + 0.03
    assert summary["recommended_within_limits"] is None
    first = next(t for t, b in zip(grid["tau_Nm"], grid["bands_m"], strict=True) if b)
    first_default = next(t for t, row in zip(COARSE_TAUS, caging_map(g, COARSE_TAUS, COARSE_RADII)["caged"],
                                             strict=True) if row.any())
    assert first > first_default + 2.0
    band = [b for t, b in zip(grid["tau_Nm"], grid["bands_m"], strict=True) if t == pytest.approx(8.0)][0]
    default_band = caging_map(g, [8.0], COARSE_RADII)["bands_m"][0]
    assert band[0][0] > default_band[0][1]  # its smallest caged sphere is larger than the default's largest
    rec = summary["recommended_beyond_tendon_limit"]
    assert rec is not None and rec["tau_Nm"] <= summary["hover_limit_tau_Nm"]


def test_the_figure_passes_the_layout_check(default, tmp_path, monkeypatch):
    from smors_drake.plots import check
    from smors_drake.plots.caging import caging_figure

    monkeypatch.setattr(check, "STRICT", True)
    _, _, g = default
    grid = caging_map(g, COARSE_TAUS, COARSE_RADII)
    rec = recommend_object(g, grid, -3.0, 9.0)
    caging_figure(g, grid, tmp_path / "caging_map.png", None, rec, hover_tau_Nm=5.5)
    assert (tmp_path / "caging_map.png").stat().st_size > 10_000


# ---------------------------------------------------------------- the loaded map (hover trim, object weight)
GRASP = Path(__file__).resolve().parents[1] / "diagrams" / "vehicles" / "grasp.yaml"


def _loaded():
    from smors_drake.evaluation import loaded_caging

    return loaded_caging


def test_the_hover_shape_without_thrust_or_weight_is_the_unloaded_one(default):
    """With no gravity the hover trim needs no thrust, and its shape is the unloaded map's q0 + tau / k."""
    lc = _loaded()
    params, _, g = default
    weightless = ReducedPccModel(params, gravity_mps2=0.0)
    for tau in (-2.0, 0.0, 3.0, 5.2):
        trim = lc.hover_equilibrium(weightless, tau)
        np.testing.assert_allclose(trim.u[:6], 0.0, atol=1e-9)
        np.testing.assert_allclose(trim.state.q_arms[:2], curvatures_for_tau(g, tau), atol=1e-10)
        np.testing.assert_allclose(trim.state.q_arms, list(curvatures_for_tau(g, tau)) * 3, atol=1e-10)


def test_the_contact_force_at_the_tip_is_the_end_effector_jacobians(default):
    """The planar contact Jacobian at the tip, with the hub level, is ``ReducedPccModel.end_effector_jacobian``."""
    lc = _loaded()
    _, model, g = default
    q = np.array([1.2, 1.3, 1.1, 1.4, 1.25, 1.35])
    model.set_state(lc._state(q))
    F = np.array([0.7, -1.1])
    f = np.concatenate([F[0] * np.array([math.cos(a), math.sin(a), 0.0]) + [0.0, 0.0, F[1]]
                        for a in (0.0, 2 * math.pi / 3, 4 * math.pi / 3)])
    np.testing.assert_allclose(lc.contact_generalized_force(g, q, 2, 1.0, F), model.end_effector_jacobian().T @ f,
                               atol=1e-8)


def test_the_tip_depth_folds_where_the_arms_start_to_cage(default):
    """Along the default vehicle's hover curve the tips first go down, then up: the fold (the tip-depth task
    singular) lies between 4 and 5 N m, and the sphere the unloaded map recommends is caged beyond it only."""
    lc = _loaded()
    _, model, g = default
    curve = lc.hover_curve(model, np.arange(3.5, 6.01, 0.25))
    fold = curve["tau_Nm"][np.argmax(curve["tip_depth_m"])]
    assert 4.0 < fold < 5.0
    assert curve["dw_dtau_m_per_Nm"][0] > 0 > curve["dw_dtau_m_per_Nm"][-1]
    caged = [lc.judge(g, model.params, t, 0.1225).cage.caged for t in curve["trims"]]
    assert any(caged) and all(tau > fold for tau, c in zip(curve["tau_Nm"], caged, strict=True) if c)


def test_the_weight_opens_the_arms_and_adds_thrust(default):
    """A 0.1 kg sphere on the tip pads of the default arms (5.5 N m, hover, tendon held): q_1 falls, the tips
    move out, and the thrusts carry the extra m g (vertical thrust components; the rotors' tilt is fixed)."""
    lc = _loaded()
    _, model, g = default
    start = lc.hover_equilibrium(model, 5.5)
    assert start.u[:6].max() < 9.0
    held = lc.held_trim(model, g, start, 0.12, 0.1, hold="tendon")
    assert held.trim is not None and held.iterations >= 1
    dq1 = held.trim.state.q_arms[0] - start.state.q_arms[0]
    assert dq1 < -0.01  # a sign bug (the weight pulling the arms shut) fails here
    tip0 = arm_arcs(g, *start.state.q_arms[:2])[2]
    tip1 = arm_arcs(g, *held.trim.state.q_arms[:2])[2]
    assert tip1[0] > tip0[0] + 1e-3
    model.set_state(held.trim.state)
    G = model.input_matrix()
    lift = G[2, :6] @ held.trim.u[:6]
    model.set_state(start.state)
    assert lift - model.input_matrix()[2, :6] @ start.u[:6] > 0.3 * 0.1 * 9.81


# The grasp analysis/caging_map.py --loaded recommends (analysis/README.md): R, mass, hover tendon torque.
RECOMMENDED = {"radius_m": 0.11, "mass_kg": 0.327, "hover_tau_Nm": 4.75}


def test_the_grasp_vehicle_holds_the_recommended_object_and_the_default_does_not(default):
    """On the grasp vehicle the recommended sphere, with its weight and the tip depth held, is caged in hover
    inside every limit (thrust, tendon, full actuation) on the tip-depth curve's far branch; on the default
    vehicle (3 N m) the same sphere is held at no hover torque."""
    lc = _loaded()
    params = load_vehicle(GRASP)
    model = ReducedPccModel(params)
    g = ArmGeometry.from_params(params, full_actuation_q1(model))
    R, m = RECOMMENDED["radius_m"], RECOMMENDED["mass_kg"]
    start = lc.hover_equilibrium(model, RECOMMENDED["hover_tau_Nm"])
    point = lc.held_trim(model, g, start, R, m)
    assert point.held, point.reason
    assert point.cage.contact_part == "tip pad" and point.cage.contact_below_equator_rad > math.radians(30)
    np.testing.assert_allclose(point.trim.tip_depth_m, start.tip_depth_m, atol=1e-9)  # the arm task holds it
    assert params.rotor.thrust_min_N < point.trim.u[:6].min() and point.trim.u[:6].max() < params.rotor.thrust_max_N
    assert abs(point.trim.u[6]) < params.soft_arm.tendon_torque_max_Nm
    assert point.cage.rotor_clearance_m > 0.05 and point.cage.hub_clearance_m > 0.05
    assert not lc.held_trim(model, g, start, R, 2.5 * m).held  # the mass has a margin, not an infinite one
    _, default_model, dg = default
    curve = lc.hover_curve(default_model, np.arange(0.0, 6.01, 0.5))
    assert not any(lc.held_trim(default_model, dg, t, R, m).held for t in curve["trims"])
