"""The pick-and-place reference (issue #24): phases of the hub pose and the arms' targets, in closed form.

A grasp is a sequence of phases, each switching by time:

    approach  hover above the object, arms open (their hover tip depth)
    descend   the hub down to the grasp height, where the closed arms hold the object's centre
              ``object_depth_m`` below O_B
    close     the tendons' extra torque ramps up to the closing torque, the tip-depth target to that of
              the closed (unloaded) arms
    settle    held on the ground: the squeeze builds
    lift      the hub up by ``lift_m``
    hold      hover with the object (a steady window: its weight on the arms)
    carry     the hub sideways to the target
    lower     the hub down to the grasp height at the target (the object back on the ground)
    release   the tendons' extra torque ramps back to zero, the tip depth to the open arms'
    retreat   the hub up by ``retreat_m``

Every move is a quintic (minimum-jerk) blend between two values, so the position, velocity and
acceleration references are continuous and the blend's own derivatives are fed forward. The arm targets are
the impedance arms' (``control.gains``: ``arm_control: impedance``): each tendon's torque is its hover
torque plus ``tendon_ff`` plus the spring on the tip depth. The tip-depth target alone cannot close the
arms around an object: the tip depth folds (it is deepest at ~4.5 N m on the grasp vehicle and rises
again as the arms curl on), so the depth cannot say which side of the fold is meant; the feedforward
torque does, and the tip-depth target is the depth of the closed arms at that torque, so the spring
holds that shape. The controller knows the vehicle only: the targets come from the vehicle's model, not
from the object.
"""

import dataclasses

import numpy as np
from pydrake.trajectories import PiecewisePolynomial

from smors_drake.control.references import REFERENCE_SIZE
from smors_drake.layout import REFERENCE

PHASES = ("approach", "descend", "close", "settle", "lift", "hold", "carry", "lower", "release", "retreat")


def quintic(u):
    """The minimum-jerk blend s(u) = 10 u^3 - 15 u^4 + 6 u^5 on u in [0, 1] (clipped), with ds/du, d2s/du2."""
    u = np.clip(np.asarray(u, dtype=float), 0.0, 1.0)
    return u**3 * (10 - 15 * u + 6 * u * u), 30 * u * u * (1 - u) ** 2, 60 * u * (1 - u) * (1 - 2 * u)


@dataclasses.dataclass
class PickAndPlacePlan:
    """The plan in numbers: phase start times (s), hub waypoints (m, W) and arm targets per phase."""

    phase_start_s: np.ndarray  # (len(PHASES) + 1,): the start of each phase, then the end of the last
    hub_m: np.ndarray  # (len(PHASES) + 1, 3): the hub's position at each phase boundary
    tip_depth_m: np.ndarray  # (len(PHASES) + 1,): the tip-depth target at each boundary
    tendon_ff_Nm: np.ndarray  # (len(PHASES) + 1,): the extra tendon torque at each boundary
    design: object = None  # what the plan was made from (``evaluation.grasp_design.GraspDesign``), if given

    def phase_at(self, t: float) -> str:
        """The phase at time ``t`` [s] (the last one after the plan's end)."""
        k = int(np.searchsorted(self.phase_start_s, t, side="right")) - 1
        return PHASES[min(max(k, 0), len(PHASES) - 1)]

    def start_of(self, phase: str) -> float:
        """When ``phase`` starts [s]."""
        return float(self.phase_start_s[PHASES.index(phase)])

    def end_of(self, phase: str) -> float:
        """When ``phase`` ends [s]."""
        return float(self.phase_start_s[PHASES.index(phase) + 1])

    @property
    def duration_s(self) -> float:
        """The plan's length [s]."""
        return float(self.phase_start_s[-1])


def make_plan(object_xy, target_xy, grasp_height_m: float, approach_height_m: float, lift_m: float,
              retreat_m: float, open_depth_m: float, closed_depth_m: float, close_ff_Nm: float,
              durations_s) -> PickAndPlacePlan:
    """The waypoints of ``PHASES`` (``durations_s``: one per phase, s)."""
    durations_s = np.asarray(durations_s, dtype=float)
    if durations_s.shape != (len(PHASES),) or np.any(durations_s <= 0):
        raise ValueError(f"durations_s must be {len(PHASES)} positive durations, got {durations_s}")
    ox, oy = (float(v) for v in object_xy)
    tx, ty = (float(v) for v in target_xy)
    above, grasp = approach_height_m, grasp_height_m
    lifted = grasp + lift_m
    # the hub at the end of each phase (the first row: the start)
    hub = np.array([
        [ox, oy, above],  # start
        [ox, oy, above],  # approach: hold
        [ox, oy, grasp],  # descend
        [ox, oy, grasp],  # close
        [ox, oy, grasp],  # settle
        [ox, oy, lifted],  # lift
        [ox, oy, lifted],  # hold
        [tx, ty, lifted],  # carry
        [tx, ty, grasp],  # lower
        [tx, ty, grasp],  # release
        [tx, ty, grasp + retreat_m],  # retreat
    ])
    w_open, w_closed, ff = open_depth_m, closed_depth_m, close_ff_Nm
    closed = 6  # close, settle, lift, hold, carry, lower
    depth = np.array([w_open] * 3 + [w_closed] * closed + [w_open] * 2)
    tendon = np.array([0.0] * 3 + [ff] * closed + [0.0] * 2)
    starts = np.concatenate([[0.0], np.cumsum(durations_s)])
    return PickAndPlacePlan(starts, hub, depth, tendon)


def plan_samples(plan: PickAndPlacePlan, t) -> np.ndarray:
    """The reference (``layout.REFERENCE``, level attitude, no rates) at times ``t``: (REFERENCE_SIZE, len(t))."""
    t = np.asarray(t, dtype=float)
    X = np.zeros((REFERENCE_SIZE, len(t)))
    X[REFERENCE.slice("R_d")] = np.eye(3).ravel()[:, None]
    k = np.clip(np.searchsorted(plan.phase_start_s, t, side="right") - 1, 0, len(PHASES) - 1)
    t0, t1 = plan.phase_start_s[k], plan.phase_start_s[k + 1]
    T = t1 - t0
    s, ds, dds = quintic((t - t0) / T)
    a, b = plan.hub_m[k], plan.hub_m[k + 1]
    X[REFERENCE.slice("p_d")] = (a + s[:, None] * (b - a)).T
    X[REFERENCE.slice("v_d")] = ((ds / T)[:, None] * (b - a)).T
    X[REFERENCE.slice("a_d")] = ((dds / T**2)[:, None] * (b - a)).T
    wa, wb = plan.tip_depth_m[k], plan.tip_depth_m[k + 1]
    X[REFERENCE.slice("w_end_d")] = np.tile(wa + s * (wb - wa), (3, 1))
    X[REFERENCE.slice("w_end_dot_d")] = np.tile(ds / T * (wb - wa), (3, 1))
    X[REFERENCE.slice("w_end_ddot_d")] = np.tile(dds / T**2 * (wb - wa), (3, 1))
    fa, fb = plan.tendon_ff_Nm[k], plan.tendon_ff_Nm[k + 1]
    X[REFERENCE.slice("tendon_ff")] = np.tile(fa + s * (fb - fa), (3, 1))
    return X


def pick_and_place_reference(plan: PickAndPlacePlan, duration_s: float, sample_dt: float = 1e-3):
    """A ``PiecewisePolynomial`` (first-order hold at ``sample_dt``) of the plan's reference."""
    t = np.arange(0.0, duration_s + sample_dt, sample_dt)
    return PiecewisePolynomial.FirstOrderHold(t, plan_samples(plan, t))
