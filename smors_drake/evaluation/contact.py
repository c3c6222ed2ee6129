"""Ground contact of a run's soft-arm tips: contact phases, first-touch order, peaks by phase.

Every quantity is computed at every plant step from the tips' clearance (their pad
spheres' lowest point above the ground, ``model.kinematics``).
"""

import numpy as np

from smors_drake.control.trajectories import intervals
from smors_drake.pcc import SOFT_ARMS, arm_yaw

__all__ = ["CONTACT_MARGIN_M", "intervals", "contact_masks", "contact_metrics", "landing_touch_order",
           "landing_first_touches", "back_arms_first"]

CONTACT_MARGIN_M = 1e-4  # a tip within this of touching counts as in contact
# s: contacts apart by less than this are one landing. The main job rocks from one side onto the other
# with every tip in the air for 28-84 ms (measured); its flights between bounces last ~0.7 s (~0.4 s at
# full gravity).
LANDING_GAP_S = 0.15


def contact_masks(result) -> np.ndarray:
    """(N, 3) booleans at every plant step: tip k touches the ground (its pad sphere reaches z = 0)."""
    return result.series["tip_clearance_m"] < CONTACT_MARGIN_M


def contact_metrics(result) -> dict:
    """Contact intervals and first-touch order; with a reference, the error peaks in contact and in flight."""
    s = result.series
    t = s["time_s"]
    masks = contact_masks(result)
    any_contact = masks.any(axis=1)
    m = {}
    if "position_error_m" in s:
        for name, sel in (("contact", any_contact), ("flight", ~any_contact)):
            m[f"peak_position_error_m_{name}"] = float(s["position_error_m"][sel].max()) if sel.any() else 0.0
            m[f"peak_attitude_error_deg_{name}"] = float(s["attitude_error_deg"][sel].max()) if sel.any() else 0.0
    m["contact_intervals_s"] = [list(iv) for iv in intervals(t, any_contact)]
    m["contact_time_fraction"] = float(any_contact.mean())
    first = {}
    for k, i in enumerate(SOFT_ARMS):
        hits = np.flatnonzero(masks[:, k])
        if len(hits):
            first[i] = float(t[hits[0]])
    m["first_touch_order"] = sorted(first, key=first.get)
    m["first_touch_time_s"] = {str(i): first[i] for i in m["first_touch_order"]}
    m["landing_touch_order"] = landing_touch_order(t, masks)
    m.update(back_arms_first_metrics(result, masks))
    return m


def landing_headings_B(result, steps: list[int]) -> list[float]:
    """The azimuth [rad] of the hub's horizontal velocity in the hub frame at the given plant steps (the hub's
    attitude from the nearest logged state)."""
    from smors_drake.model.kinematics import hub_pose

    s = result.series
    if not steps or len(result.times) == 0:
        return []
    rows = np.clip(np.searchsorted(result.times, s["time_s"][steps]), 0, len(result.times) - 1)
    _, R = hub_pose(result.built.handles, result.states[rows])
    v_B = np.einsum("nji,nj->ni", R, s["hub_velocity_mps"][steps])  # R_WB^T v_W
    return [float(np.arctan2(v[1], v[0])) for v in v_B]


def back_arms_first_metrics(result, masks) -> dict:
    """Per landing whether the two back arms touched before the front one (``back_arms_first``), and the
    fraction of landings on which they did (1 for the paper's Fig. 3; None without landings)."""
    firsts = landing_first_touches(result.series["time_s"], masks)
    headings = landing_headings_B(result, [min(f.values()) for f in firsts])
    flags = [back_arms_first(f, h) for f, h in zip(firsts, headings, strict=True)]
    return {"landing_back_arms_first": flags,
            "back_arms_first_fraction": float(np.mean(flags)) if flags else None}


def landing_first_touches(t: np.ndarray, masks: np.ndarray, gap_s: float = None) -> list[dict[int, int]]:
    """Per landing, soft arm -> the plant step at which its tip first touched within it (arms that did not
    touch are absent). A landing is a run of contact intervals (any tip on the ground) apart by less than
    ``gap_s`` (default ``LANDING_GAP_S``): the vehicle may rock from its back arms onto its front arm within
    one landing, lifting every tip for a few tens of milliseconds."""
    gap_s = LANDING_GAP_S if gap_s is None else gap_s
    landings = []
    for start, end in intervals(t, masks.any(axis=1)):
        if landings and start - landings[-1][1] < gap_s:
            landings[-1][1] = end
        else:
            landings.append([start, end])
    out = []
    for start, end in landings:
        inside = (t >= start) & (t <= end)
        out.append({i: int(np.flatnonzero(inside & masks[:, k])[0]) for k, i in enumerate(SOFT_ARMS)
                    if (inside & masks[:, k]).any()})
    return out


def landing_touch_order(t: np.ndarray, masks: np.ndarray, gap_s: float = None) -> list[list[int]]:
    """Per landing (``landing_first_touches``), the soft arms in the order their tips first touched within it;
    arms that touched at the same plant step in arm order."""
    return [sorted(first, key=lambda i: (first[i], i)) for first in landing_first_touches(t, masks, gap_s)]


def front_arm(heading_B_rad: float) -> int:
    """The soft arm that points most nearly along a horizontal heading given in the hub frame [rad]."""
    return max(SOFT_ARMS, key=lambda i: np.cos(arm_yaw(i) - heading_B_rad))


def back_arms_first(first: dict[int, int], heading_B_rad: float) -> bool:
    """The paper's observation for one landing: "the two soft arms in the back first touch the ground before
    the soft arm in front". The front arm is the one along the hub's horizontal velocity (``front_arm``);
    true when both other arms touched strictly before it (or it never touched and they both did)."""
    front = front_arm(heading_B_rad)
    back = [i for i in SOFT_ARMS if i != front]
    if not all(i in first for i in back):
        return False
    return front not in first or first[front] > max(first[i] for i in back)
