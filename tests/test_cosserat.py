"""The Cosserat-rod reference of the PCC arm (analysis/cosserat_rod.py, issue #25): the rod against its closed
forms, the mapping of the vehicle's parameters, and one PCC comparison, at coarse but converged cells."""

import math

import numpy as np
import pytest

pytest.importorskip("elastica", reason="pyelastica (the bench/test extra) is not installed")

from analysis import cosserat_rod as cr  # noqa: E402
from smors_drake.params import load_vehicle  # noqa: E402

PARAMS = load_vehicle()
S1, S2 = PARAMS.segments
L = S1.length_m + S2.length_m
EI = S1.bending_stiffness_Nm_per_rad * S1.length_m
RHO_A = S1.mass_kg / S1.length_m
R = PARAMS.soft_arm.beam_radius_m


def test_tip_load_matches_the_cantilever_closed_form():
    # measured 0.21% at 20 cells (0.26% at 40: the Timoshenko shear term, ~0.27% here, is left in the rod)
    check = cr.tip_load_check(20, L, R, EI, RHO_A, P=0.05)
    assert check["relative_error"] < 0.01, check
    assert check["residual_speed_mps"] < 1e-6


def test_first_mode_matches_the_cantilever_closed_form():
    # measured 0.84% low at 20 cells, 0.42% at 40
    check = cr.first_mode_check(20, L, R, EI, RHO_A)
    assert check["closed_form_Hz"] == pytest.approx(9.136, abs=1e-3)
    assert check["relative_error"] < 0.02, check


def test_the_arm_rod_carries_the_arm_mapping():
    spec = cr.arm_spec(PARAMS, 10)
    assert spec.n_cells == 35
    # EI_i = k_i L_i, kappa0_i = q0_i / L_i per segment
    assert spec.EI_Nm2[0] == pytest.approx(6.0 * 0.20) and spec.EI_Nm2[-1] == pytest.approx(8.0 * 0.15)
    assert spec.rest_kappa_per_m[19] == pytest.approx(0.5 / 0.20) and spec.rest_kappa_per_m[20] == pytest.approx(
        0.8 / 0.15)
    rod = cr.build_rod(spec)
    moving = rod.mass[1:].sum()  # the clamped first node is not part of the arm
    assert moving == pytest.approx(S1.mass_kg + S2.mass_kg + PARAMS.rotor.mass_kg + PARAMS.soft_arm.tip_mass_kg)


def test_the_unloaded_rod_holds_the_pcc_rest_shape():
    p_pcc, phi_pcc = cr.pcc_tip(PARAMS, S1.rest_curvature_rad, S2.rest_curvature_rad)
    p_rod, phi_rod = cr.rod_rest_tip(PARAMS, 4)
    assert phi_rod == pytest.approx(phi_pcc, abs=1e-9)  # the cells' rest curvatures sum to q0_1 + q0_2 exactly
    assert np.linalg.norm(p_rod - p_pcc) / L < 1e-3  # the polygon of 14 cells against the exact arcs


def test_gravity_on_the_level_hub_pcc_against_the_rod():
    # The script's case "gravity, hub level" at 14 cells (it runs 35 and 70: PCC's tip displacement 6.58 mm
    # against the rod's 7.15 mm, 9.1% off, rotation 3.8% off).
    case = cr.gravity_case(PARAMS, 0.0, 4)
    pcc, rod, err = case["pcc"], case["continuum"], case["relative_error"]
    assert rod["residual_speed_mps"] < 1e-3 and rod["max_axial_strain"] < 1e-4  # settled, nearly inextensible
    assert rod["tip_displacement_m"] == pytest.approx(7.15e-3, rel=0.02)
    assert err["tip_position_per_arm_length"] < 0.005
    assert 0.07 < err["tip_displacement"] < 0.11  # PCC's sag is short of the rod's by ~9% (8.9% at 14 cells)
    assert pcc["tip_displacement_m"] < rod["tip_displacement_m"]
    assert err["tip_rotation"] < 0.1
    assert math.isclose(case["pcc"]["q1_rad"] + case["pcc"]["q2_rad"], math.radians(pcc["tip_angle_deg"]))


def test_the_pcc_chain_of_two_segments_is_the_reduced_models_statics():
    # pcc_chain_static is written apart from the reduced model (its own hand sum of the segment masses at their
    # chord midpoints, the rotor and the tip pad): for the model's two segments it must give pcc_static.
    for pitch, force, tau in ((0.0, None, 0.0), (0.5, [0.0, 0.0, 20.0], 0.0), (-0.3, None, 2.0)):
        q = cr.pcc_static(PARAMS, pitch, tip_force_A=force, tendon_Nm=tau)
        chain = cr.pcc_chain_static(PARAMS, [S1.length_m, S2.length_m], pitch, tip_force_A=force, tendon_Nm=tau)
        assert chain["converged"]
        np.testing.assert_allclose(chain["q_rad"], q, atol=1e-6)
    with pytest.raises(ValueError, match="rotor"):
        cr.pcc_chain_static(PARAMS, [0.175, 0.175])  # no segment ends at the rotor


def test_the_tendon_curls_the_rod_as_pcc_predicts():
    # The tendon's moment tau along the whole arm (the rod's rest curvature shifted by tau / EI): each segment's
    # bend grows by tau / k_i, which PCC represents exactly up to gravity (measured 0.5% on the tip displacement
    # at 35 cells).
    rest = cr.rod_rest_tip(PARAMS, 4)
    case = cr.gravity_case(PARAMS, 0.0, 4, rod_rest=rest, tendon_Nm=2.0, duration_s=0.5)
    pcc, rod = case["pcc"], case["continuum"]
    assert rod["tip_rotation_deg"] > 30.0  # curled downwards (a sign error would straighten it)
    assert rod["q1_rad"] == pytest.approx(pcc["q1_rad"], abs=0.01) and rod["q2_rad"] == pytest.approx(
        pcc["q2_rad"], abs=0.01)
    assert case["relative_error"]["tip_displacement"] < 0.02


def test_the_sinusoid_fit_recovers_known_frequencies():
    t = np.arange(0.0, 1.0, 2.5e-4)
    y = np.column_stack([np.cos(2 * np.pi * 6.9 * t) + 0.05 * np.sin(2 * np.pi * 33.1 * t),
                         0.1 * np.cos(2 * np.pi * 6.9 * t) - 0.2 * np.sin(2 * np.pi * 33.1 * t)])
    peaks = cr.spectrum_peaks(t, y, 2)
    np.testing.assert_allclose(peaks, [6.9, 33.1], atol=0.5)  # the spectrum's grid: 1 / (8 T)
    freqs, amp = cr._sinusoid_fit(t, y, peaks)
    np.testing.assert_allclose(freqs, [6.9, 33.1], rtol=1e-6)
    np.testing.assert_allclose(amp[:, 1], [0.1, 0.2j], atol=1e-6)


def test_the_modes_of_pcc_against_the_rod():
    # The script's 35 cells: rod 6.94 / 33.0 Hz, PCC 7.39 / 57.4 Hz. Here 14 cells (6.91 / 32.3 Hz).
    f_pcc, v_pcc = cr.pcc_modes(PARAMS)
    rod = cr.rod_modes(PARAMS, 4, duration_s=1.0)
    f_rod = rod["frequencies_Hz"]
    assert f_rod[0] == pytest.approx(6.94, rel=0.01) and f_rod[1] == pytest.approx(33.0, rel=0.03)
    # PCC constrains the arm to two shapes, so (like a Ritz model) its frequencies lie above the continuum's
    assert f_pcc[0] > f_rod[0] and f_pcc[1] > f_rod[1]
    assert cr.modal_assurance(v_pcc[:, 0], rod["shapes"][:, 0]) > 0.99
    assert rod["imaginary_part_max"] < 1e-3  # a real normal mode: both segments in phase


def test_a_landing_pulse_on_both_arms():
    # Both models start in their own static equilibrium: with no force they stay there, so what moves them is
    # the force (a half-sine pulse of 30 N over 40 ms, like the jump's landing).
    t = np.arange(0.0, 0.12, 5e-4)

    def pulse(tt):
        return np.array([0.0, 0.0, 30.0 * math.sin(math.pi * tt / 0.04) if 0.0 <= tt <= 0.04 else 0.0])

    quiet = cr.landing_case(PARAMS, 4, t[:40], lambda tt: np.zeros(3), 9.81)
    assert np.abs(quiet["rod_tip"] - quiet["rod_tip"][0]).max() < 2e-4
    assert np.abs(quiet["pcc_tip"] - quiet["pcc_tip"][0]).max() < 1e-9
    land = cr.landing_case(PARAMS, 4, t, pulse, 9.81)
    d_rod = np.linalg.norm(land["rod_tip"] - land["rod_tip"][0], axis=1).max()
    d_pcc = np.linalg.norm(land["pcc_tip"] - land["pcc_tip"][0], axis=1).max()
    assert d_rod > 0.05  # the pulse lifts the tip by centimetres
    assert d_pcc == pytest.approx(d_rod, rel=0.1)


def test_hover_thrust_bends_the_rod_out_of_the_plane_pcc_keeps():
    # The tilted thrust's part along y of A, f sin(alpha), at s = L_1: a straight cantilever of length L_1 would
    # move by F_y L_1^3 / (3 EI) there (5.4 mm for the default arm); the pre-curved arm also twists under it
    # (measured 6.3 mm at 14 and at 35 cells). In its plane the rod keeps PCC's curvature within 0.2%.
    case = cr.hover_case(PARAMS, 4)
    pcc, rod, err = case["pcc"], case["continuum"], case["relative_error"]
    f_y = pcc["thrust_N"] * math.sin(PARAMS.rotor.tilt_rad)
    straight = f_y * S1.length_m**3 / (3 * EI)
    assert pcc["rotor_m"][1] == 0.0  # PCC is planar
    assert straight < rod["rotor_out_of_plane_m"] < 1.3 * straight
    assert rod["q1_rad"] == pytest.approx(pcc["q1_rad"], rel=0.01)
    assert 1.0 < err["thrust_axis_angle_deg"] < 2.5
