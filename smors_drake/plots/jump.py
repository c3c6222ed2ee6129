"""The paper's Fig. 3 (six panels) for a jumping run."""

import matplotlib.pyplot as plt
import numpy as np

from smors_drake.evaluation.metrics import hub_position, hub_rotations, segment_series, tracking_errors
from smors_drake.layout import REFERENCE
from smors_drake.pcc import SOFT_ARMS
from smors_drake.plots.check import save_figure
from smors_drake.so3 import attitude_error, rpy_from_rotation


def jump_figure(result, metrics: dict, stem) -> list:
    """The paper's six-panel Fig. 3 as ``stem``.png and ``stem``.svg; contacts shaded red."""
    handles = result.built.handles
    t, x = result.times, result.states
    ref = result.signals["reference"]
    p, p_d = hub_position(handles, x), REFERENCE.get(ref, "p_d")
    R = hub_rotations(handles, x)
    R_d = REFERENCE.get(ref, "R_d").reshape(-1, 3, 3)
    rpy = np.degrees([rpy_from_rotation(Rk) for Rk in R])
    rpy_d = np.degrees([rpy_from_rotation(Rk) for Rk in R_d])
    err = tracking_errors(result)
    e_R = attitude_error(R, R_d)
    curv = segment_series(handles, x)["curvature"]
    thrust = result.signals["thrust"]
    fig, axes = plt.subplots(6, 1, figsize=(9, 15), sharex=True)
    c3 = ["tab:red", "tab:green", "tab:blue"]
    for k, name in ((1, "y"), (2, "z")):  # x runs to ~10 m: it has the side view; here the bounces are visible
        axes[0].plot(t, p[:, k], color=c3[k], label=f"{name}")
        axes[0].plot(t, p_d[:, k], color=c3[k], ls="--", lw=1, label=f"{name} desired")
    for k, name in enumerate("xyz"):
        axes[1].plot(t, rpy[:, k], color=c3[k], label=["roll", "pitch", "yaw"][k])
        axes[1].plot(t, rpy_d[:, k], color=c3[k], ls="--", lw=1, label=["roll", "pitch", "yaw"][k] + " desired")
        axes[2].plot(t, (p_d - p)[:, k], color=c3[k], label=f"e_p,{name}")
        axes[3].plot(t, np.degrees(e_R[:, k]), color=c3[k], label=f"e_R,{'xyz'[k]}")
    axes[2].plot(err["time_s"], err["position_error_m"], color="k", lw=1.2, label="|e_p|")
    axes[3].plot(err["time_s"], err["attitude_error_deg"], color="k", lw=1.2, label="angle")
    for k, i in enumerate(SOFT_ARMS):
        axes[4].plot(t, np.degrees(curv[:, 2 * k]), label=f"arm {i}")
    window = max(1, int(round(0.01 / max(np.median(np.diff(t)), 1e-9)))) if len(t) > 1 else 1
    kernel = np.ones(window) / window
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for i in range(6):  # the applied thrusts faint, their 10 ms moving average bold (the raw data is in the log)
        axes[5].plot(t, thrust[:, i], color=colors[i], lw=0.5, alpha=0.25)
        smooth = (np.convolve(thrust[:, i], kernel, mode="same") / np.convolve(np.ones(len(t)), kernel, mode="same")
                  if len(t) >= window else thrust[:, i])  # divided by the window's coverage: no dip at the ends
        axes[5].plot(t, smooth, color=colors[i], lw=1.3, label=f"f{i + 1}", ls="-" if i % 2 == 0 else "--")
    labels = ["a) hub height z and lateral y [m]\n(x: side view)", "b) orientation [deg]", "c) position error [m]",
              "d) attitude error [deg]", "e) segment-1 bending q_1 of each\nsoft arm = its propeller's tilt [deg]",
              "f) propeller forces [N]\n(bold: 10 ms average)"]
    for ax, label in zip(axes, labels, strict=True):
        for start, end in metrics["contact_intervals_s"]:
            ax.axvspan(start, end, color="red", alpha=0.15, lw=0)
        ax.set_ylabel(label, fontsize=8)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6, ncol=6, loc="upper right")
    axes[-1].set_xlabel("time [s]   (red: any soft-arm tip on the ground)")
    ball = result.loaded.scenario.reference
    law = getattr(result.loaded.scenario.controller, "contact_law", None)
    fig.suptitle(f"{result.loaded.scenario.name}: bouncing ball at {100 * ball.gravity_fraction:.0f}% gravity, "
                 f"{ball.forward_speed_mps:g} m/s forward, attitude '{ball.attitude}'"
                 + (", contact law on" if law is not None and law.enabled else ""), fontsize=9)
    fig.tight_layout()
    return save_figure(fig, f"{stem}.png", f"{stem}.svg")


def side_view_figure(result, metrics: dict, path) -> None:
    """The path seen from the side (x against z): the hub, the reference (the ball's centre), the soft-arm
    tips, the ground, and where the tips touched down; the height exaggerated 3x."""
    from smors_drake.model.kinematics import world_points

    handles = result.built.handles
    t, x = result.times, result.states
    p, p_d = hub_position(handles, x), REFERENCE.get(result.signals["reference"], "p_d")
    tips = world_points(handles, x)["p_WT"]
    exaggeration = 3.0  # vertical: the bounces are ~0.2 m over ~10 m
    x_range = max(float(np.ptp(np.concatenate([p[:, 0], p_d[:, 0]]))), 0.5)
    z_range = max(float(np.max(np.concatenate([p[:, 2], p_d[:, 2]]))), 0.2) + 0.05
    height = min(6.0, max(2.4, 9.0 * exaggeration * z_range / x_range + 1.4))
    fig, ax = plt.subplots(figsize=(12, height), constrained_layout=True)
    ax.axhline(0.0, color="0.3", lw=1.5)
    ax.fill_between([min(p[:, 0].min(), p_d[:, 0].min()) - 0.2, max(p[:, 0].max(), p_d[:, 0].max()) + 0.2], -0.05,
                    0.0, color="0.85", lw=0)
    ax.plot(p_d[:, 0], p_d[:, 2], "--", color="tab:blue", lw=1, label="reference (ball centre)")
    ax.plot(p[:, 0], p[:, 2], color="tab:blue", lw=1.6, label="hub")
    for k, arm in enumerate(SOFT_ARMS):
        ax.plot(tips[:, k, 0], tips[:, k, 2], lw=0.7, alpha=0.7, label=f"tip of arm {arm}")
    for start, _ in metrics.get("contact_intervals_s", []):
        k = int(np.searchsorted(t, start))
        if k < len(t):
            ax.plot(p[k, 0], p[k, 2], "v", color="red", markersize=7)
    ax.plot([], [], "v", color="red", label="touch-down (hub)")
    ax.set_aspect(exaggeration)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("z [m]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.set_title(f"Side view (height exaggerated {exaggeration:g}x): the hub against its reference and the soft-arm "
                 "tips (arms 3 and 5 overlap in this view; ground grey)", fontsize=9)
    save_figure(fig, path)
