"""A grasp run's metrics (``reference: !PickAndPlace``) and its report section.

From the logged object state (``object_state``: the object's q = [quat, p] and v = [w, v], W) and the
contact forces on it (``object_contact``: the vehicle's and the ground's force, N, W; the vehicle's
patches and its tip pads' patches), at the logs' period:

* held: the object at least ``held_height_m`` above the ground, no ground force on it and a vehicle
  contact. ``grasp_success``: held from the start of the hold phase to the end of the carry.
* ``object_lift_height_m``: the largest height of its bottom above the ground while held.
* ``object_slip_max_m``: its largest motion relative to the hub (in the hub's frame) from the start of
  the hold to the end of the carry.
* ``object_place_error_m``: its horizontal distance from the target at the end of the release (a ball
  may roll on afterwards: ``object_drift_after_release_m``, to the end of the run).
* ``object_drops``: held -> not held changes from the end of the lift to the start of the lower.
* ``object_weight_balance_error``: over the second half of the hold (steady hover), |mean vehicle force
  - m (g + mean a)| / (m g), the object's momentum balance; it must be ~0 if the contact forces are right.
* ``tendon_at_limit_fraction``: the share of samples with a tendon torque at its limit.

A run that ends "ok" but has not held the object through the carry becomes "dropped" (its own status and
exit code, ``cli.EXIT_DROPPED``), with the reason in ``error``. A run that ends before the carry does (a
shorter ``--duration``) is not judged: ``grasp_success`` is null, with a warning.
"""

import html

import numpy as np


def object_series(result) -> dict:
    """The object's position (N, 3), velocity (N, 3) and contact signals from a run's logs."""
    x = result.signals["object_state"]
    c = result.signals["object_contact"]
    return {"time_s": result.times, "p_WO": x[:, 4:7], "v_WO": x[:, 10:13], "vehicle_force_N": c[:, 0:3],
            "ground_force_N": c[:, 3:6], "vehicle_patches": c[:, 6], "tip_patches": c[:, 7]}


def held_mask(series: dict, radius_m: float, held_height_m: float) -> np.ndarray:
    """Per sample: the object held (``held_height_m`` above the ground, no ground force, a vehicle contact)."""
    above = series["p_WO"][:, 2] - radius_m >= held_height_m
    free_of_ground = np.linalg.norm(series["ground_force_N"], axis=1) < 1e-6
    return above & free_of_ground & (series["vehicle_patches"] > 0)


def grasp_metrics(result, plan, reference) -> dict:
    """The grasp's metrics (module docstring) of a run of ``plan`` (``control.pick_and_place``) by ``reference``
    (the scenario's ``!PickAndPlace``); "status": "dropped" and the reason when an ok run did not hold it."""
    loaded = result.loaded
    obj = loaded.scenario.object
    g = loaded.scenario.plant.gravity_mps2
    o = object_series(result)
    t = o["time_s"]
    if len(t) < 2:
        return {}
    held = held_mask(o, obj.radius_m, reference.held_height_m)
    hold0, carry1 = plan.start_of("hold"), plan.end_of("carry")
    lift1, lower0 = plan.end_of("lift"), plan.start_of("lower")
    window = (t >= hold0) & (t <= carry1)
    reached = t[-1] >= carry1 - 1e-9
    success = bool(reached and window.any() and held[window].all())
    # drops: held -> not held between the end of the lift and the start of the lower
    span = (t >= lift1) & (t < lower0)
    changes = np.flatnonzero(held[:-1] & ~held[1:] & span[1:])
    height = o["p_WO"][:, 2] - obj.radius_m
    lift = float(height[held].max()) if held.any() else 0.0
    # slip: the object's position in the hub's frame, against its value at the start of the hold
    from smors_drake.model.kinematics import hub_pose

    p_WB, R_WB = hub_pose(result.built.handles, result.states)
    r_B = np.einsum("nji,nj->ni", R_WB, o["p_WO"] - p_WB)
    slip = float(np.linalg.norm(r_B[window] - r_B[window][0], axis=1).max()) if window.any() else float("nan")
    # the weight balance over the second half of the hold (steady hover with the object)
    steady = (t >= 0.5 * (plan.start_of("hold") + plan.end_of("hold"))) & (t <= plan.end_of("hold"))
    balance = float("nan")
    support = float("nan")
    if steady.sum() > 2:
        weight = obj.mass_kg * g
        net = o["vehicle_force_N"][steady] + o["ground_force_N"][steady]
        need = obj.mass_kg * (np.array([0.0, 0.0, g]) + np.column_stack([np.gradient(o["v_WO"][:, k], t)
                                                                          for k in range(3)])[steady])
        balance = float(np.linalg.norm(net.mean(axis=0) - need.mean(axis=0)) / weight)
        support = float(o["vehicle_force_N"][steady, 2].mean() / weight)
    target = np.asarray(reference.target_xy_m, float)
    released = min(int(np.searchsorted(t, plan.end_of("release"))), len(t) - 1)  # where it was put down
    place = float(np.linalg.norm(o["p_WO"][released, :2] - target))
    drift = float(np.linalg.norm(o["p_WO"][-1, :2] - o["p_WO"][released, :2]))
    limit = loaded.true_params.soft_arm.tendon_torque_max_Nm
    tendon = result.signals.get("tendon_torque")
    at_limit = float((np.abs(tendon) >= limit - 1e-9).any(axis=1).mean()) if tendon is not None else float("nan")
    m = {
        "grasp_success": success,
        "object_lift_height_m": lift,
        "object_slip_max_m": slip,
        "object_place_error_m": place,
        "object_drift_after_release_m": drift,
        "object_drops": int(len(changes)),
        "object_weight_balance_error": balance,
        "object_support_ratio": support,
        "object_final_position_m": o["p_WO"][-1].tolist(),
        "object_released": bool(o["vehicle_patches"][-1] == 0),
        "object_tip_contact_fraction_held": float((o["tip_patches"][held] > 0).mean()) if held.any() else 0.0,
        "tendon_at_limit_fraction": at_limit,
        "tendon_torque_close_Nm": float(np.abs(tendon[window]).max()) if tendon is not None and window.any()
        else float("nan"),
    }
    if not reached:  # a run asked to end before the carry's end (e.g. --duration) is not judged as a grasp
        m = {k: (None if isinstance(v, float) and not np.isfinite(v) else v) for k, v in m.items()}
        m["grasp_success"] = None
        m["warnings"] = [f"the run ends at {t[-1]:.3f} s, before the carry's end at {carry1:.3f} s: the grasp is not "
                         "judged (grasp_success null)"]
    elif result.status == "ok" and not success:
        if not held[window].any():
            why = "the object was never held (it stayed on the ground or touched it)"
        else:
            k = int(np.flatnonzero(window & ~held)[0])
            why = (f"the object was not held at t = {t[k]:.3f} s (height {1000 * height[k]:.1f} mm, ground force "
                   f"{np.linalg.norm(o['ground_force_N'][k]):.2f} N, {int(o['vehicle_patches'][k])} vehicle contacts)")
        m["status"] = "dropped"
        m["error"] = f"dropped: {why}"
    return m


def grasp_report_section(metrics: dict) -> str:
    """The report's table of the grasp metrics (HTML; empty for a run without them)."""
    if "grasp_success" not in metrics:
        return ""
    success = metrics["grasp_success"]

    def value(key, scale=1.0, unit="", digits=1):
        v = metrics.get(key)
        return "n/a" if v is None else f"{scale * v:.{digits}f}{unit}"

    rows = [("grasp success (held from the hold to the end of the carry)",
             "not judged (the run ends before the carry)" if success is None else "yes" if success else "<b>no</b>"),
            ("lift height of the object's bottom", value("object_lift_height_m", unit=" m", digits=3)),
            ("largest slip relative to the hub (hold and carry)", value("object_slip_max_m", 1000, " mm")),
            ("place error (horizontal, at the end of the release)", value("object_place_error_m", 1000, " mm")),
            ("its motion after the release, to the end", value("object_drift_after_release_m", 1000, " mm")),
            ("drops", str(metrics["object_drops"])),
            ("weight balance error (steady hold)", value("object_weight_balance_error", 100, "%", 2)),
            ("share of samples with a tendon at its limit", value("tendon_at_limit_fraction", 100, "%")),
            ("released at the end", "yes" if metrics["object_released"] else "no")]
    body = "".join(f"<tr><td>{html.escape(a)}</td><td>{b}</td></tr>" for a, b in rows)
    return f"<h2>Grasp</h2><table>{body}</table>"
