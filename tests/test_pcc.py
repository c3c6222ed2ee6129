"""PCC kinematics against independent references (arc integration, AutoDiff, FD)."""

import math

import numpy as np
import pytest
from pydrake.autodiffutils import AutoDiffXd
from pydrake.symbolic import Expression, Variable

from smors_drake import pcc

# Curvatures that exercise both branches, the threshold and q = 0.
SPECIAL_Q = [0.0, 1e-6, -1e-6, 1e-3, -0.05, pcc.SERIES_THRESHOLD * 2, -pcc.SERIES_THRESHOLD * 2,
             pcc.SERIES_THRESHOLD * 2 * (1 + 1e-9), 0.3, -1.0, 2.5, -3.0]


def arc_endpoint(q, L):
    """Tip of a constant-curvature arc by quadrature of its unit tangent (independent of pcc).

    40-point Gauss-Legendre integrates these entire functions (|q| <= 3) to machine precision.
    """
    x, wts = np.polynomial.legendre.leggauss(40)
    s = 0.5 * L * (x + 1.0)
    u = 0.5 * L * np.sum(wts * np.cos(q * s / L))
    w = 0.5 * L * np.sum(wts * np.sin(q * s / L))
    return float(u), float(w)


@pytest.mark.parametrize("q", SPECIAL_Q)
def test_segment_transform_matches_arc_integration(q):
    L = 0.2
    T = pcc.segment_transform(q, L)
    u, w = arc_endpoint(q, L)
    # the quadrature is good to ~1e-16 m on a 0.2 m arc; 1e-14 m is far below any physical length.
    np.testing.assert_allclose(T[:2, 2], [u, w], atol=1e-14)
    np.testing.assert_allclose(T[:2, :2], [[math.cos(q), -math.sin(q)], [math.sin(q), math.cos(q)]], atol=1e-15)
    np.testing.assert_array_equal(T[2], [0, 0, 1])


def test_segment_transform_vectorised():
    q = np.array(SPECIAL_Q)
    T = pcc.segment_transform(q, 0.1)
    assert T.shape == (len(q), 3, 3)
    for k, qk in enumerate(q):
        np.testing.assert_allclose(T[k], pcc.segment_transform(float(qk), 0.1), atol=0, rtol=0)


@pytest.mark.parametrize("fn", [pcc.sinc, pcc.sinc_d1, pcc.sinc_d2])
def test_series_branch_joins_closed_form(fn):
    """Both branches at the threshold agree to 1e-13 (the closed forms' cancellation error)."""
    from smors_drake.pcc import _series, _sinc_closed, _sinc_d1_closed, _sinc_d2_closed

    kind = {pcc.sinc: _sinc_closed, pcc.sinc_d1: _sinc_d1_closed, pcc.sinc_d2: _sinc_d2_closed}[fn]
    for x in (pcc.SERIES_THRESHOLD, -pcc.SERIES_THRESHOLD, 0.7 * pcc.SERIES_THRESHOLD):
        assert abs(_series(kind, x) - kind(x, math.sin, math.cos)) < 1e-13
    # Across the switch the function moves by no more than its slope times the step.
    x0 = pcc.SERIES_THRESHOLD
    assert abs(fn(x0 * (1 - 1e-12)) - fn(x0 * (1 + 1e-12))) < 1e-13


def test_sinc_values_at_zero():
    assert pcc.sinc(0.0) == 1.0
    assert pcc.sinc_d1(0.0) == 0.0
    assert pcc.sinc_d2(0.0) == pytest.approx(-1.0 / 3, abs=1e-16)


@pytest.mark.parametrize("q", SPECIAL_Q)
def test_augmentation_jacobian_equals_autodiff(q):
    L = 0.2
    q_ad = AutoDiffXd(q, np.array([1.0]))
    m = pcc.augmentation(q_ad, L)
    dm = np.array([e.derivatives()[0] for e in m])
    # AutoDiff of the same smooth expressions: agreement to rounding (1e-13).
    np.testing.assert_allclose(pcc.augmentation_jacobian(q, L), dm, atol=1e-13)
    # and the paper's closed form of L_c away from 0
    if abs(q) > 0.2:
        Lc = L * (q * math.cos(q / 2) - 2 * math.sin(q / 2)) / (2 * q * q)
        np.testing.assert_allclose(pcc.augmentation_jacobian(q, L), [0.5, Lc, Lc, 0.5], atol=1e-14)


@pytest.mark.parametrize("q", SPECIAL_Q)
def test_augmentation_jacobian_dot_equals_central_differences(q):
    L, qdot, eps = 0.2, 0.7, 1e-5
    fd = (pcc.augmentation_jacobian(q + eps, L) - pcc.augmentation_jacobian(q - eps, L)) / (2 * eps) * qdot
    # Central differences: truncation ~ eps^2 |J'''| ~ 1e-11, rounding ~ 1e-16/eps ~ 1e-11.
    np.testing.assert_allclose(pcc.augmentation_jacobian_dot(q, qdot, L), fd, atol=1e-9)


def test_augmentation_reproduces_chord():
    """m(q) puts the chord 2 d = 2 (L/q) sin(q/2) at angle q/2: the arc's endpoint."""
    for q in SPECIAL_Q:
        theta, d2, d3, theta4 = pcc.augmentation(q, 0.2)
        assert theta == theta4 == 0.5 * q
        u, w = arc_endpoint(q, 0.2)
        np.testing.assert_allclose([(d2 + d3) * math.cos(theta), (d2 + d3) * math.sin(theta)], [u, w], atol=1e-14)


def test_symbolic_and_float_agree():
    x = Variable("x")
    expr = pcc.sinc(Expression(x))
    for v in (0.0, 1e-7, 0.05, 0.3, -2.0):
        assert expr.Evaluate({x: v}) == pytest.approx(float(pcc.sinc(v)), abs=1e-16)
    expr_d1 = pcc.sinc_d1(Expression(x))
    assert expr_d1.Evaluate({x: 0.3}) == pytest.approx(float(pcc.sinc_d1(0.3)), abs=1e-16)


def test_end_effector_matches_two_arcs():
    """eq. endeffpos against composing the two integrated arcs by hand."""
    L1, L2, r0 = 0.2, 0.1, 0.05
    for q1, q2 in [(0.0, 0.0), (0.5, 0.5), (1e-6, -0.3), (-1.2, 2.0)]:
        u1, w1 = arc_endpoint(q1, L1)
        u2, w2 = arc_endpoint(q2, L2)
        u = u1 + math.cos(q1) * u2 - math.sin(q1) * w2
        w = w1 + math.sin(q1) * u2 + math.cos(q1) * w2
        for i in (1, 3, 5):
            psi = (i - 1) * math.pi / 3
            expected = np.array([(r0 + u) * math.cos(psi), (r0 + u) * math.sin(psi), -w])
            np.testing.assert_allclose(pcc.end_effector_position(i, q1, q2, L1, L2, r0), expected, atol=1e-14)


def test_poses_are_generic_over_autodiff():
    """soft_arm_poses with AutoDiffXd curvatures: same values, derivatives equal to FD."""
    from pydrake.autodiffutils import ExtractGradient, ExtractValue, InitializeAutoDiff

    q = np.array([0.4, 1e-7])
    q_ad = InitializeAutoDiff(q).ravel()
    poses = pcc.soft_arm_poses(3, q_ad[0], q_ad[1], 0.2, 0.1, 0.05, 0.35)
    values = pcc.soft_arm_poses(3, q[0], q[1], 0.2, 0.1, 0.05, 0.35)
    for pa, pv in zip(poses, values, strict=True):
        np.testing.assert_allclose(ExtractValue(pa).reshape(pv.shape), pv, atol=1e-15)
    p_tip = poses[3]
    eps = 1e-6
    for k in range(2):
        dq = np.eye(2)[k] * eps
        fd = (pcc.soft_arm_poses(3, *(q + dq), 0.2, 0.1, 0.05, 0.35)[3]
              - pcc.soft_arm_poses(3, *(q - dq), 0.2, 0.1, 0.05, 0.35)[3]) / (2 * eps)
        np.testing.assert_allclose(ExtractGradient(p_tip)[:, k], fd, atol=1e-9)
