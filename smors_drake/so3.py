"""Rotations, once: quaternion to rotation matrix, roll-pitch-yaw, the paper's attitude error.

Python paths (the Drake-evaluated model, metrics, figures, linearisation) use these; they
wrap Drake's ``RotationMatrix``, ``Quaternion`` and ``RollPitchYaw`` for any scalar type
(float, AutoDiffXd, symbolic Expression). The compiled controller has its own numba copy
of the quaternion formula (``compiled.dynamics``), tested equal to this one.
"""

import numpy as np
from pydrake.autodiffutils import AutoDiffXd
from pydrake.common.eigen_geometry import Quaternion_
from pydrake.math import RollPitchYaw_, RotationMatrix_
from pydrake.symbolic import Expression


def _scalar_type(values):
    for v in np.ravel(np.asarray(values, dtype=object)):
        if isinstance(v, AutoDiffXd):
            return AutoDiffXd
        if isinstance(v, Expression):
            return Expression
    return float


def rotation_from_quaternion(quat_wxyz) -> np.ndarray:
    """R_WB (3 x 3) of a quaternion [w, x, y, z], normalised first (any Drake scalar).

    For symbolic quaternions Drake divides by |q|^2 instead, which is the same on the
    unit sphere that the plant keeps its quaternions on.
    """
    T = _scalar_type(quat_wxyz)
    q = np.asarray(quat_wxyz, dtype=float if T is float else object)
    if T is float:
        q = q / np.sqrt(q @ q)
    elif T is AutoDiffXd:
        q = q / np.sqrt(q @ q)
    return np.asarray(RotationMatrix_[T](Quaternion_[T](*q)).matrix())


def rotations_from_quaternions(quats_wxyz) -> np.ndarray:
    """(N, 3, 3) rotation matrices of (N, 4) float quaternions [w, x, y, z], each normalised first.

    Vectorised over N (a logged run has ~10^4 samples): the standard formula, as Drake's
    ``RotationMatrix(Quaternion)`` and the compiled controller use it (tests hold the three
    equal to 1e-15).
    """
    q = np.asarray(quats_wxyz, dtype=float).reshape(-1, 4)
    # each norm as the dot product q @ q of its row (BLAS' own summation order, as for one quaternion)
    q = q / np.sqrt(np.fromiter((qk @ qk for qk in q), float, len(q)))[:, None]
    w, x, y, z = q.T
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
    ], axis=1)


def quaternion_from_rpy(rpy) -> np.ndarray:
    """[w, x, y, z] of R = R_z(yaw) R_y(pitch) R_x(roll) (any Drake scalar)."""
    T = _scalar_type(rpy)
    return np.asarray(RollPitchYaw_[T](np.asarray(rpy, dtype=float if T is float else object)).ToQuaternion().wxyz())


def rotation_from_rpy_deg(rpy_deg) -> np.ndarray:
    """R of a roll-pitch-yaw given in degrees (float)."""
    return np.asarray(RotationMatrix_[float](RollPitchYaw_[float](np.radians(rpy_deg))).matrix())


def quaternion_from_rpy_deg(rpy_deg) -> np.ndarray:
    """[w, x, y, z] of a roll-pitch-yaw given in degrees (float)."""
    return quaternion_from_rpy(np.radians(np.asarray(rpy_deg, dtype=float)))


def rpy_from_rotation(R) -> np.ndarray:
    """[roll, pitch, yaw] [rad] of a float rotation matrix."""
    return np.asarray(RollPitchYaw_[float](RotationMatrix_[float](np.asarray(R, dtype=float))).vector())


def rpy_rate(rpy, w_B) -> np.ndarray:
    """d/dt [roll, pitch, yaw] from the body angular velocity w_B (singular at cos(pitch) = 0)."""
    T = _scalar_type(list(rpy) + list(w_B))
    dt = float if T is float else object
    return np.asarray(RollPitchYaw_[T](np.asarray(rpy, dtype=dt)).CalcRpyDtFromAngularVelocityInChild(
        np.asarray(w_B, dtype=dt)))


def vee(S) -> np.ndarray:
    """The vector of a skew-symmetric matrix (the paper's []_vee), over the last two axes."""
    S = np.asarray(S)
    return np.stack([S[..., 2, 1], S[..., 0, 2], S[..., 1, 0]], axis=-1)


def attitude_error(R, R_d) -> np.ndarray:
    """The paper's e_R = 1/2 [R^T R_d - R_d^T R]_vee (eq. attitudeError); arrays (..., 3, 3) too."""
    RtRd = np.swapaxes(np.asarray(R), -1, -2) @ np.asarray(R_d)
    return 0.5 * vee(RtRd - np.swapaxes(RtRd, -1, -2))


def rotation_angle_deg(R, R_d) -> np.ndarray:
    """The angle [deg] of the rotation between R and R_d (float arrays (..., 3, 3))."""
    cos = (np.einsum("...ij,...ij->...", np.asarray(R_d, float), np.asarray(R, float)) - 1.0) / 2.0
    return np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))
