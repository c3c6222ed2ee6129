"""References for the controller: one sample of the reference vector and constant sources.

The reference vector has the layout ``layout.REFERENCE`` (36): p_d, v_d, a_d
(m, m/s, m/s^2, world), R_d (row-major rotation world <- desired), w_d and wdot_d (rad/s,
rad/s^2, desired body frame), the soft-arm tip-depth targets w_end_d, w_end_dot_d,
w_end_ddot_d (m, m/s, m/s^2; the depth of each tip below its arm root, the "second
component" of eq. endeffpos) and tendon_ff (N m), a tendon torque the impedance arms add to
their hover feedforward (a grasp's squeeze; zero in every other reference).
"""

import dataclasses

import numpy as np
from pydrake.systems.primitives import ConstantVectorSource

from smors_drake.layout import REFERENCE

REFERENCE_SIZE = REFERENCE.size
REFERENCE_NAMES = REFERENCE.names()
_FIELDS = REFERENCE.fields


@dataclasses.dataclass
class Reference:
    """One reference sample (numpy arrays; any Drake scalar)."""

    p_d: np.ndarray
    v_d: np.ndarray
    a_d: np.ndarray
    R_d: np.ndarray  # 3 x 3
    w_d: np.ndarray
    wdot_d: np.ndarray
    w_end_d: np.ndarray
    w_end_dot_d: np.ndarray
    w_end_ddot_d: np.ndarray
    tendon_ff: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(3))

    @staticmethod
    def from_vector(x) -> "Reference":
        x = np.asarray(x)
        parts = {name: x[REFERENCE.slice(name)] for name, _ in _FIELDS}
        parts["R_d"] = parts["R_d"].reshape(3, 3)
        return Reference(**parts)

    def to_vector(self) -> np.ndarray:
        return np.concatenate([np.ravel(getattr(self, name)) for name, _ in _FIELDS])


def setpoint(p_d, R_d, w_end_d) -> Reference:
    """A constant reference: hub position p_d [m], attitude R_d, tip depths w_end_d [m]; rates zero."""
    z = np.zeros(3)
    return Reference(np.asarray(p_d, float), z, z, np.asarray(R_d, float), z, z, np.asarray(w_end_d, float), z, z)


def add_setpoint_source(builder, reference: Reference, name: str = "setpoint_reference"):
    """A ``ConstantVectorSource`` of ``reference`` (36) in ``builder``."""
    source = builder.AddNamedSystem(name, ConstantVectorSource(reference.to_vector()))
    return source


def attitude_from_velocity(v_d, y_ref=(0.0, 1.0, 0.0), speed_min=1e-6) -> np.ndarray:
    """The paper's R_d = [x_d y_d z_d] with x_d = v_d / |v_d| (section Experiments).

    The paper prints z_d = x_d x y and y_d = x_d x z_d, which gives det R_d = -1
    (for v_d along x: R_d = diag(1, -1, 1)). We keep z_d = x_d x y (normalised)
    and take y_d = z_d x x_d, the proper rotation with the same x_d and z_d.
    Below ``speed_min`` [m/s], and where v_d is parallel to y (x_d x y = 0),
    the heading is undefined and R_d = I (level, facing +x) is returned.
    """
    return attitudes_from_velocities(np.asarray(v_d, dtype=float)[None, :], y_ref, speed_min)[0]


def attitudes_from_velocities(v_d, y_ref=(0.0, 1.0, 0.0), speed_min=1e-6) -> np.ndarray:
    """``attitude_from_velocity`` of each row of v_d (N, 3): (N, 3, 3), the same operations per row."""
    v = np.asarray(v_d, dtype=float)
    speed = np.sqrt(np.fromiter((vk @ vk for vk in v), float, len(v)))  # np.linalg.norm's own v @ v
    out = np.tile(np.eye(3), (len(v), 1, 1))
    moving = speed >= speed_min
    x = v[moving] / speed[moving, None]
    z = np.cross(x, np.asarray(y_ref, dtype=float))
    nz = np.sqrt(np.fromiter((zk @ zk for zk in z), float, len(z)))
    ok = nz >= 1e-9
    x, z = x[ok], z[ok] / nz[ok, None]
    y = np.cross(z, x)
    rows = np.flatnonzero(moving)[ok]
    out[rows] = np.stack([x, y, z], axis=-1)
    return out
