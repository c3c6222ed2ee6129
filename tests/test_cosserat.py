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
