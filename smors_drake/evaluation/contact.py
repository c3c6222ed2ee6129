"""Ground contact of a run: tip heights, contact phases, first-touch order, peaks by phase."""

import numpy as np

from smors_drake.control.trajectories import intervals
from smors_drake.model.plant import SOFT_ARMS

__all__ = ["intervals", "tip_heights", "contact_masks", "contact_metrics"]

CONTACT_MARGIN_M = 1e-4  # a tip within this of touching counts as in contact


def tip_heights(result) -> np.ndarray:
    """(N, 3) world height of each soft-arm tip centre [m] at every logged sample."""
    handles = result.built.handles
    plant = handles.plant
    ctx = plant.CreateDefaultContext()
    nq = plant.num_positions()
    out = np.zeros((len(result.times), 3))
    for n, x in enumerate(result.states):
        plant.SetPositions(ctx, x[:nq])
        for k, i in enumerate(SOFT_ARMS):
            out[n, k] = handles.tip_frames[i].CalcPoseInWorld(ctx).translation()[2]
    return out


def contact_masks(result) -> np.ndarray:
    """(N, 3) booleans: tip k touches the ground (its pad sphere reaches z = 0)."""
    r = result.loaded.params.soft_arm.tip_radius_m
    return tip_heights(result) < r + CONTACT_MARGIN_M


def contact_metrics(result, errors: dict | None) -> dict:
    """Contact intervals and first-touch order; with tracking ``errors``, their peaks in contact and in flight."""
    t = result.times
    masks = contact_masks(result)
    any_contact = masks.any(axis=1)
    m = {}
    if errors is not None:
        for name, sel in (("contact", any_contact), ("flight", ~any_contact)):
            m[f"peak_position_error_m_{name}"] = float(errors["position_error_m"][sel].max()) if sel.any() else 0.0
            m[f"peak_attitude_error_deg_{name}"] = (float(errors["attitude_error_deg"][sel].max()) if sel.any()
                                                    else 0.0)
    m["contact_intervals_s"] = [list(iv) for iv in intervals(t, any_contact)]
    first = {}
    for k, i in enumerate(SOFT_ARMS):
        hits = np.flatnonzero(masks[:, k])
        if len(hits):
            first[i] = float(t[hits[0]])
    m["first_touch_order"] = sorted(first, key=first.get)
    m["first_touch_time_s"] = {str(i): first[i] for i in m["first_touch_order"]}
    return m
