"""Metrics and the paper's Fig. 3 for a jumping (bouncing-ball) run."""

import dataclasses
import hashlib
import json

import numpy as np

from smors_drake.analysis.metrics import closed_loop_metrics, segment_series, tracking_errors
from smors_drake.model.plant import SOFT_ARMS
from smors_drake.systems.trajectories import _intervals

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


def parameter_hash(loaded) -> str:
    """sha256 of the scenario and vehicle parameters as loaded (after overrides)."""
    blob = json.dumps({"scenario": dataclasses.asdict(loaded.scenario), "vehicle": dataclasses.asdict(loaded.params)},
                      sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()


def jump_metrics(result) -> dict:
    """closed_loop_metrics plus contact phases, first touch order and the paper's peaks."""
    m = closed_loop_metrics(result)
    t = result.times
    masks = contact_masks(result)
    any_contact = masks.any(axis=1)
    err = tracking_errors(result)
    for name, sel in (("contact", any_contact), ("flight", ~any_contact)):
        m[f"peak_position_error_m_{name}"] = float(err["position_error_m"][sel].max()) if sel.any() else 0.0
        m[f"peak_attitude_error_deg_{name}"] = float(err["attitude_error_deg"][sel].max()) if sel.any() else 0.0
    m["contact_intervals_s"] = [list(iv) for iv in _intervals(t, any_contact)]
    first = {}
    for k, i in enumerate(SOFT_ARMS):
        hits = np.flatnonzero(masks[:, k])
        if len(hits):
            first[i] = float(t[hits[0]])
    m["first_touch_order"] = sorted(first, key=first.get)
    m["first_touch_time_s"] = {str(i): first[i] for i in m["first_touch_order"]}
    ball = result.built.systems.get("ball")
    if ball is not None:
        m["reference_contact_intervals_s"] = [list(iv) for iv in ball.contact_intervals(result.sim_time_s)]
        m["gravity_fraction"] = ball.c.gravity_fraction
        m["forward_distance_m"] = float(ball.c.forward_speed_mps * result.sim_time_s)
    m["parameter_hash"] = parameter_hash(result.loaded)
    m["scenario_definition"] = dataclasses.asdict(result.loaded.scenario)
    return m


def jump_figure(result, metrics: dict, stem) -> list:
    """The paper's six-panel Fig. 3 as ``stem``.png and ``stem``.svg; contacts shaded red."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from pydrake.math import RollPitchYaw, RotationMatrix

    from smors_drake.analysis.metrics import hub_position, hub_rotations
    from smors_drake.systems.references import SLICES

    handles = result.built.handles
    t, x = result.times, result.states
    ref = result.signals["reference"]
    p, p_d = hub_position(handles, x), ref[:, SLICES["p_d"]]
    rpy = np.degrees([RollPitchYaw(RotationMatrix(R)).vector() for R in hub_rotations(handles, x)])
    rpy_d = np.degrees([RollPitchYaw(RotationMatrix(R.reshape(3, 3))).vector() for R in ref[:, SLICES["R_d"]]])
    err = tracking_errors(result)
    R = hub_rotations(handles, x)
    R_d = ref[:, SLICES["R_d"]].reshape(-1, 3, 3)
    RtRd = np.einsum("nji,njk->nik", R, R_d)
    S = RtRd - np.transpose(RtRd, (0, 2, 1))
    e_R = 0.5 * np.stack([S[:, 2, 1], S[:, 0, 2], S[:, 1, 0]], 1)
    curv = segment_series(handles, x)["curvature"]
    thrust = result.signals["thrust"]
    fig, axes = plt.subplots(6, 1, figsize=(9, 15), sharex=True)
    c3 = ["tab:red", "tab:green", "tab:blue"]
    for k, name in enumerate("xyz"):
        axes[0].plot(t, p[:, k], color=c3[k], label=f"{name}")
        axes[0].plot(t, p_d[:, k], color=c3[k], ls="--", lw=1, label=f"{name} desired")
        axes[1].plot(t, rpy[:, k], color=c3[k], label=["roll", "pitch", "yaw"][k])
        axes[1].plot(t, rpy_d[:, k], color=c3[k], ls="--", lw=1, label=["roll", "pitch", "yaw"][k] + " desired")
        axes[2].plot(t, (p_d - p)[:, k], color=c3[k], label=f"e_p,{name}")
        axes[3].plot(t, np.degrees(e_R[:, k]), color=c3[k], label=f"e_R,{'xyz'[k]}")
    axes[2].plot(t, err["position_error_m"], color="k", lw=1.2, label="|e_p|")
    axes[3].plot(t, err["attitude_error_deg"], color="k", lw=1.2, label="angle")
    for k, i in enumerate(SOFT_ARMS):
        axes[4].plot(t, np.degrees(curv[:, 2 * k]), label=f"arm {i}")
    for i in range(6):
        axes[5].plot(t, thrust[:, i], label=f"f{i + 1}", ls="-" if i % 2 == 0 else "--")
    labels = ["a) position [m]", "b) orientation [deg]", "c) position error [m]", "d) attitude error [deg]",
              "e) propeller tilt by arm bending\nq_1 of each soft arm [deg]", "f) propeller forces [N]"]
    for ax, label in zip(axes, labels, strict=True):
        for start, end in metrics["contact_intervals_s"]:
            ax.axvspan(start, end, color="red", alpha=0.15, lw=0)
        ax.set_ylabel(label, fontsize=8)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6, ncol=6, loc="upper right")
    axes[-1].set_xlabel("time [s]   (red: any soft-arm tip on the ground)")
    fig.suptitle(f"{result.loaded.scenario.name}: {result.loaded.scenario.description}", fontsize=9)
    fig.tight_layout()
    paths = []
    for ext in ("png", "svg"):
        path = f"{stem}.{ext}"
        fig.savefig(path, dpi=110)
        paths.append(path)
    plt.close(fig)
    return paths
