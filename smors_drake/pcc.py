"""Piecewise-constant-curvature (PCC) kinematics of the SMORS soft arms.

Implements the paper's equations armKinematics (planar segment transform),
augmentation (the map m(q) from a segment curvature to the four joints of its
augmented revolute-prismatic-prismatic-revolute chain), its Jacobian J_m and
time derivative, and the soft-arm propeller and end-effector poses
(eq. endeffpos).

Every function is exact and smooth through q = 0 (the removable singularities
of sin(x)/x and its derivatives are evaluated by Taylor series for
|x| < ``SERIES_THRESHOLD``), works element-wise on numpy arrays, and is generic
over Drake's scalar types: float, AutoDiffXd and symbolic Expression (where it
builds an ``if_then_else``).

Planar convention: the paper's 2-D transform acts on coordinates (u, w) of the
arm's bending plane with u along the arm and w = -z of the arm frame, so that
its rotation by q is R_y(q) in 3-D, as in the paper's propeller orientation
R_z R_y(q) R_x(-alpha). A positive curvature curls the arm downwards.
"""

import math

import numpy as np
from pydrake.symbolic import Expression, if_then_else

SOFT_ARMS = (1, 3, 5)  # the soft arms' indices i (odd arms, paper Fig. 1)
RIGID_ARMS = (2, 4, 6)

# |x| below which sinc and its derivatives use their Taylor series. At 0.1 the
# series (to x^8 / x^9) are exact to ~1e-17 and the closed forms lose at most
# ~1e-14 to cancellation, so the two branches meet to ~1e-14.
SERIES_THRESHOLD = 0.1

# Taylor coefficients in powers of x^2 (Horner order, lowest first).
SINC_SERIES = (1.0, -1.0 / 6, 1.0 / 120, -1.0 / 5040, 1.0 / 362880)
SINC_D1_SERIES = (-1.0 / 3, 1.0 / 30, -1.0 / 840, 1.0 / 45360, -1.0 / 3991680)  # times x
SINC_D2_SERIES = (-1.0 / 3, 1.0 / 10, -1.0 / 168, 1.0 / 6480, -1.0 / 443520)


def _horner(coeffs, x2):
    acc = coeffs[-1]
    for c in reversed(coeffs[:-1]):
        acc = acc * x2 + c
    return acc


def _sinc_closed(x, sin, cos):
    return sin(x) / x


def _sinc_d1_closed(x, sin, cos):
    return (x * cos(x) - sin(x)) / (x * x)


def _sinc_d2_closed(x, sin, cos):
    return (2.0 * sin(x) - 2.0 * x * cos(x) - x * x * sin(x)) / (x * x * x)


def _series(kind, x):
    x2 = x * x
    if kind is _sinc_closed:
        return _horner(SINC_SERIES, x2)
    if kind is _sinc_d1_closed:
        return x * _horner(SINC_D1_SERIES, x2)
    return _horner(SINC_D2_SERIES, x2)


def _scalar(kind, x):
    """One scalar of any Drake type."""
    if isinstance(x, Expression):
        from pydrake.symbolic import cos, sin

        return if_then_else(abs(x) < SERIES_THRESHOLD, _series(kind, x), kind(x, sin, cos))
    value = x.value() if hasattr(x, "value") else x
    if abs(value) < SERIES_THRESHOLD:
        return _series(kind, x)
    if isinstance(x, float | int | np.floating):
        return kind(x, math.sin, math.cos)
    return kind(x, np.sin, np.cos)


def _elementwise(kind, x):
    if isinstance(x, np.ndarray):
        if x.dtype == object:
            return np.vectorize(lambda e: _scalar(kind, e), otypes=[object])(x)
        small = np.abs(x) < SERIES_THRESHOLD
        safe = np.where(small, 1.0, x)
        return np.where(small, _series(kind, x), kind(safe, np.sin, np.cos))
    return _scalar(kind, x)


def sinc(x):
    """sin(x)/x, with sinc(0) = 1."""
    return _elementwise(_sinc_closed, x)


def sinc_d1(x):
    """d/dx sinc(x) = (x cos x - sin x) / x^2."""
    return _elementwise(_sinc_d1_closed, x)


def sinc_d2(x):
    """d^2/dx^2 sinc(x) = (2 sin x - 2 x cos x - x^2 sin x) / x^3."""
    return _elementwise(_sinc_d2_closed, x)


def sinc_family(x: np.ndarray):
    """(sinc, sinc', sinc'') of a float array in one pass (the hot path of the reduced model)."""
    x = np.asarray(x, dtype=float)
    small = np.abs(x) < SERIES_THRESHOLD
    if not small.any():
        s, c = np.sin(x), np.cos(x)
        x2 = x * x
        return s / x, (x * c - s) / x2, (2.0 * s - 2.0 * x * c - x2 * s) / (x2 * x)
    return sinc(x), sinc_d1(x), sinc_d2(x)


def _sin(x):
    if isinstance(x, Expression):
        from pydrake.symbolic import sin

        return sin(x)
    return np.sin(x)


def _cos(x):
    if isinstance(x, Expression):
        from pydrake.symbolic import cos

        return cos(x)
    return np.cos(x)


def segment_transform(q, L):
    """Planar homogeneous transform of one PCC segment (eq. armKinematics).

    Args:
        q: segment curvature angle [rad] (scalar or array of any Drake scalar).
        L: nominal segment arc length [m].

    Returns:
        Array of shape ``q.shape + (3, 3)``: [[cos q, -sin q, L sin q / q],
        [sin q, cos q, L (1 - cos q) / q], [0, 0, 1]], using
        (1 - cos q)/q = sin(q/2) sinc(q/2) to avoid cancellation.
    """
    q = np.asarray(q) if isinstance(q, np.ndarray) else q
    c, s = _cos(q), _sin(q)
    u = L * sinc(q)
    w = L * _sin(0.5 * q) * sinc(0.5 * q)
    zero = 0.0 * c
    one = zero + 1.0
    rows = [[c, -s, u], [s, c, w], [zero, zero, one]]
    return np.moveaxis(np.array(rows), (0, 1), (-2, -1))


def augmentation(q, L):
    """Augmentation map m(q) of one segment (eq. augmentation).

    Returns the four joint values [theta_1, d_2, d_3, theta_4] =
    [q/2, L sin(q/2)/q, L sin(q/2)/q, q/2] on the last axis.
    """
    half = 0.5 * q
    d = 0.5 * L * sinc(half)
    return np.stack(np.broadcast_arrays(half, d, d, half), axis=-1)


def augmentation_jacobian(q, L):
    """J_m = dm/dq = [1/2, L_c, L_c, 1/2] with L_c = L (q cos(q/2) - 2 sin(q/2)) / (2 q^2)."""
    lc = 0.25 * L * sinc_d1(0.5 * q)
    half = 0.0 * lc + 0.5
    return np.stack(np.broadcast_arrays(half, lc, lc, half), axis=-1)


def augmentation_jacobian_dot(q, qdot, L):
    """d/dt J_m = [0, L_c' qdot, L_c' qdot, 0] with L_c' = (L/8) sinc''(q/2)."""
    lcd = 0.125 * L * sinc_d2(0.5 * q) * qdot
    zero = 0.0 * lcd
    return np.stack(np.broadcast_arrays(zero, lcd, lcd, zero), axis=-1)


def chord_half_length(theta, L):
    """d*(theta) = (L/2) sinc(theta): the prismatic value that keeps a segment
    whose revolute joints are at theta = q/2 on the PCC manifold."""
    return 0.5 * L * sinc(theta)


def rot_x(a):
    """R_x(a), any Drake scalar."""
    c, s = _cos(a), _sin(a)
    return np.array([[1.0 + 0.0 * c, 0.0 * c, 0.0 * c], [0.0 * c, c, -s], [0.0 * c, s, c]])


def rot_y(a):
    """R_y(a), any Drake scalar."""
    c, s = _cos(a), _sin(a)
    return np.array([[c, 0.0 * c, s], [0.0 * c, 1.0 + 0.0 * c, 0.0 * c], [-s, 0.0 * c, c]])


def rot_z(a):
    """R_z(a), any Drake scalar."""
    c, s = _cos(a), _sin(a)
    return np.array([[c, -s, 0.0 * c], [s, c, 0.0 * c], [0.0 * c, 0.0 * c, 1.0 + 0.0 * c]])


def arm_yaw(i: int) -> float:
    """psi_i = (i - 1) pi / 3, the direction of arm i = 1..6 in the body frame."""
    if not 1 <= i <= 6:
        raise ValueError(f"arm index must be 1..6, got {i}")
    return (i - 1) * math.pi / 3


def planar_position_to_arm(T):
    """Position of a planar transform in the 3-D arm frame: (u, w) -> (u, 0, -w)."""
    return np.array([T[0, 2], 0.0 * T[0, 2], -T[1, 2]])


def soft_arm_poses(i: int, q1, q2, L1: float, L2: float, root_offset: float, tilt: float):
    """Body-frame poses of a soft arm's propeller and tip (one arm, scalar q).

    Args:
        i: arm number, odd (1, 3, 5).
        q1, q2: curvatures of segments 1 and 2 [rad].
        L1, L2: segment lengths [m]; root_offset: O_B to arm root [m];
        tilt: alpha [rad].

    Returns:
        (R_BP, p_BP_B, R_BE, p_BE_B): propeller frame P (at the end of segment 1,
        R_z(psi) R_y(q1) R_x(-alpha)) and end-effector frame E (tip, orientation
        R_z(psi) R_y(q1 + q2)), positions measured from O_B in B [m].
    """
    if i % 2 != 1:
        raise ValueError(f"soft arms are the odd arms 1, 3, 5; got {i}")
    R_BA = rot_z(arm_yaw(i))
    p_BA = R_BA @ np.array([root_offset, 0.0, 0.0])
    T1 = segment_transform(q1, L1)
    T12 = T1 @ segment_transform(q2, L2)
    R_BP = R_BA @ rot_y(q1) @ rot_x(-tilt)
    p_BP = p_BA + R_BA @ planar_position_to_arm(T1)
    R_BE = R_BA @ rot_y(q1 + q2)
    p_BE = p_BA + R_BA @ planar_position_to_arm(T12)
    return R_BP, p_BP, R_BE, p_BE


def rigid_arm_pose(i: int, arm_length: float, tilt: float):
    """(R_BP, p_BP_B) of the rigid-arm propeller i = 2, 4, 6 (eq. RSi_def)."""
    if i % 2 != 0:
        raise ValueError(f"rigid arms are the even arms 2, 4, 6; got {i}")
    R_BA = rot_z(arm_yaw(i))
    return R_BA @ rot_x(tilt), R_BA @ np.array([arm_length, 0.0, 0.0])


def end_effector_position(i: int, q1, q2, L1: float, L2: float, root_offset: float):
    """p_end,i of eq. endeffpos: the tip of soft arm i in the body frame [m]."""
    return soft_arm_poses(i, q1, q2, L1, L2, root_offset, tilt=0.0)[3]


def propeller_spin_sign(i: int) -> float:
    """(-1)^(i-1) of eq. propell_drag: neighbouring rotors spin in opposite senses."""
    return 1.0 if i % 2 == 1 else -1.0


def _rot_y(a) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    z, o = np.zeros_like(a), np.ones_like(a)
    return np.stack([np.stack([c, z, s], -1), np.stack([z, o, z], -1), np.stack([-s, z, c], -1)], -2)


def _planar(T) -> np.ndarray:
    """(..., 3) arm-frame position (u, 0, -w) of planar transforms (..., 3, 3)."""
    return np.stack([T[..., 0, 2], np.zeros_like(T[..., 0, 2]), -T[..., 1, 2]], -1)


def body_frame_points(params, q: np.ndarray) -> dict:
    """Propeller frames and tips in the hub frame B for curvatures q (N, 6) of the vehicle ``params``
    (``params.VehicleParams``; this module sits below it and reads its fields only).

    Returns {"p_BP": (N, 6, 3), "z_BP": (N, 6, 3) propeller axes, "p_BT": (N, 3, 3) tips}.
    """
    sa, r = params.soft_arm, params.rotor
    n = len(q)
    p_BP, z_BP, p_BT = np.zeros((n, 6, 3)), np.zeros((n, 6, 3)), np.zeros((n, 3, 3))
    for i in RIGID_ARMS:
        R_BP, p = rigid_arm_pose(i, r.rigid_arm_length_m, r.tilt_rad)
        p_BP[:, i - 1], z_BP[:, i - 1] = p, R_BP[:, 2]
    z_tilted = np.array([0.0, np.sin(r.tilt_rad), np.cos(r.tilt_rad)])  # R_x(-alpha) e_z
    for k, i in enumerate(SOFT_ARMS):
        R_BA = rot_z(arm_yaw(i))
        p_BA = R_BA @ np.array([sa.root_offset_m, 0.0, 0.0])
        q1, q2 = q[:, 2 * k], q[:, 2 * k + 1]
        T1 = segment_transform(q1, sa.segment1.length_m)
        T12 = T1 @ segment_transform(q2, sa.segment2.length_m)
        p_BP[:, i - 1] = p_BA + _planar(T1) @ R_BA.T
        z_BP[:, i - 1] = (R_BA @ _rot_y(q1) @ z_tilted)
        p_BT[:, k] = p_BA + _planar(T12) @ R_BA.T
    return {"p_BP": p_BP, "z_BP": z_BP, "p_BT": p_BT}
