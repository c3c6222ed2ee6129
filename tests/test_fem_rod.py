"""The Drake deformable-FEM reference of the soft arm (analysis/fem_rod.py, issue #25): the mesh, and the clamped
cantilever under its own weight against its closed form at a coarse but passing resolution."""

import math

import numpy as np
import pytest

pytest.importorskip("pydrake.multibody.fem", reason="pydrake with deformable FEM is not installed")
pytest.importorskip("scipy.sparse.linalg", reason="scipy is not installed")

from analysis import fem_rod as fr  # noqa: E402
from smors_drake.params import load_vehicle  # noqa: E402

PARAMS = load_vehicle()


def test_the_mesh_is_positive_symmetric_and_carries_the_arm_mapping():
    spec = fr.arm_spec(PARAMS, 10, 4)
    verts, tets, arc = fr.beam_mesh(spec)
    a, b, c, d = (verts[tets[:, r]] for r in range(4))
    vol = np.einsum("ij,ij->i", b - a, np.cross(c - a, d - a)) / 6.0
    assert vol.min() > 0
    # the square section of the circle's second moment; line density and EI those of the segments
    r = PARAMS.soft_arm.beam_radius_m
    assert spec.second_moment_m4 == pytest.approx(math.pi * r ** 4 / 4)
    assert vol.sum() * spec.density_kg_m3 == pytest.approx(sum(s.mass_kg for s in PARAMS.segments), rel=1e-3)
    assert spec.youngs_modulus_Pa * spec.second_moment_m4 == pytest.approx(1.2)
    # the rest centre line is the PCC rest arcs: the tip-face centroid at PCC's rest tip
    from smors_drake import pcc

    s1, s2 = PARAMS.segments
    T = pcc.segment_transform(s1.rest_curvature_rad, s1.length_m) @ pcc.segment_transform(
        s2.rest_curvature_rad, s2.length_m)
    assert verts[arc == spec.n_along].mean(axis=0) == pytest.approx(np.asarray(pcc.planar_position_to_arm(T)),
                                                                    abs=1e-9)
    # mirrored halves: symmetric about y = 0
    assert np.sort(verts[:, 1]) == pytest.approx(-np.sort(verts[:, 1])[::-1], abs=1e-12)


def test_clamped_cantilever_under_its_own_weight_matches_the_closed_form():
    # 140 cells along x 16 through the depth x 2 across: measured -2.44% against w L^4 / (8 EI) in ~11 s (linear
    # tetrahedra are too stiff in bending until fine: -9.8% at 70 x 8); Drake's settled state equals a direct
    # static solve of the same mesh to 1e-4.
    spec = fr.uniform_cantilever(PARAMS, 140, 16)
    res = fr.settle(spec)
    w = spec.line_density_kg_per_m * 9.81
    closed = w * spec.length_m ** 4 / (8 * spec.EI_Nm2)
    deflection = -(res.tip_m[2] - res.rest_tip_m[2])
    assert abs(deflection - closed) / closed < 0.03, (deflection, closed)
    direct = -fr.linear_static_tip(spec)[2]
    assert deflection == pytest.approx(direct, rel=1e-3)
    assert abs(res.tip_m[1]) < 1e-9  # no sideways drift on the symmetric mesh
