"""Named layouts of the flat vectors that cross system ports and the compiled law.

One source for every offset: the reduced state, the reference and the compiled law's
configuration are each a list of named fields; Python code reads them by name
(``REFERENCE.get(x, "p_d")``), the compiled kernels through integer constants taken from
the same lists (``compiled.dynamics``, ``compiled.law``, ``compiled.step``), never by hand-written offsets.
"""

import zlib

import numpy as np


class Layout:
    """A flat vector made of named fields of fixed sizes."""

    def __init__(self, name: str, fields, zero_default=()):
        self.name = name
        self.fields = tuple((str(n), int(k)) for n, k in fields)
        # fields ``pack`` fills with zeros when not given (a field added later: what was written before it
        # still packs, to the same meaning)
        self.zero_default = frozenset(zero_default)
        self._start, start = {}, 0
        for field_name, size in self.fields:
            self._start[field_name] = start
            start += size
        self.size = start

    def start(self, name: str) -> int:
        return self._start[name]

    def slice(self, name: str) -> slice:
        s = self._start[name]
        return slice(s, s + dict(self.fields)[name])

    def get(self, x, name: str):
        return np.asarray(x)[..., self.slice(name)]

    def names(self) -> tuple[str, ...]:
        """One name per element: ``p_d[0]``, ... (scalars keep their field name)."""
        return tuple(name if size == 1 else f"{name}[{k}]" for name, size in self.fields for k in range(size))

    def pack(self, **values) -> np.ndarray:
        """The vector from every field's value (scalars or arrays of the field's size; ``zero_default``
        fields may be left out)."""
        missing = set(self._start) - set(values) - self.zero_default
        extra = set(values) - set(self._start)
        if missing or extra:
            raise ValueError(f"{self.name}: missing fields {sorted(missing)}, unknown fields {sorted(extra)}")
        out = np.empty(self.size)
        for name, size in self.fields:
            v = np.ravel(np.asarray(values.get(name, np.zeros(size)), dtype=float))
            if v.size != size:
                raise ValueError(f"{self.name}.{name}: expected {size} values, got {v.size}")
            out[self.slice(name)] = v
        return out

    def signature(self) -> int:
        """A stable checksum of the layout (crc32 of its field list)."""
        return zlib.crc32(repr((self.name, self.fields)).encode())


# The reduced state (25): hub position (m, W), quaternion [w x y z] of R_WB, six segment
# curvatures (rad, arm-major: q_11, q_21, q_13, q_23, q_15, q_25), hub velocity (m/s, W),
# body angular velocity (rad/s, B), curvature rates (rad/s). nu = the last 12.
REDUCED_STATE = Layout("reduced_state", (
    ("p_WB", 3), ("quat_WB", 4), ("q_arms", 6), ("v_WB", 3), ("w_B", 3), ("qdot_arms", 6)))

# The controller's reference (36): p_d (m, W), v_d (m/s, W), a_d (m/s^2, W), R_d (row-major
# rotation world <- desired), w_d (rad/s, desired body frame), wdot_d (rad/s^2), and the arm
# end-effector targets: the tip depth of each soft arm below its root in its bending plane
# (the "second component" of eq. endeffpos) and its first two derivatives (m, m/s, m/s^2), and a
# tendon torque added to each impedance arm's (N m; zero but in a grasp: control.gains, arm_control).
REFERENCE = Layout("reference", (
    ("p_d", 3), ("v_d", 3), ("a_d", 3), ("R_d", 9), ("w_d", 3), ("wdot_d", 3),
    ("w_end_d", 3), ("w_end_dot_d", 3), ("w_end_ddot_d", 3), ("tendon_ff", 3)), zero_default=("tendon_ff",))

# The compiled law's configuration: gains, feedforward, limits, QP weights and modes.
CONTROL_CONFIG = Layout("control_config", (
    ("k_p", 3), ("k_v", 3), ("k_R", 3), ("k_w", 3),  # body gains (1/s^2, 1/s)
    ("k_p_arm", 1), ("k_d_arm", 1),  # PFL tip-depth task gains (1/s^2, 1/s)
    ("k_imp_arm", 1), ("d_imp_arm", 1),  # impedance arms (N m/m, N m s/m)
    ("tendon_hover", 3),  # impedance feedforward: the hover-trim tendon torques (N m)
    ("u_min", 9), ("u_max", 9),  # input limits (N x 6, N m x 3)
    ("weights", 9),  # bounded allocation task weights (position x 3, attitude x 3, arm x 3)
    ("impedance", 1), ("bounded", 1),  # modes: 1.0 or 0.0
    # the contact law (control.gains.ContactLaw), blended in by the contact phase s
    ("contact_position_scale", 3), ("contact_acceleration_scale", 3), ("contact_attitude_scale", 1),
    ("contact_hold_weight", 1), ("gravity", 1),  # -, -, -, -, m/s^2
))
