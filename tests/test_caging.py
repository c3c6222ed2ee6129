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
