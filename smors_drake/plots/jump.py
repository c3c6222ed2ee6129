"""The paper's Fig. 3 (six panels, the propeller forces split over two axes) and the side view of a jumping run."""

import matplotlib.pyplot as plt
import numpy as np

from smors_drake.evaluation.metrics import hub_position, hub_rotations, segment_series, tracking_errors
from smors_drake.layout import REFERENCE
from smors_drake.pcc import SOFT_ARMS
from smors_drake.plots.check import save_figure
from smors_drake.plots.style import legend_above
from smors_drake.so3 import attitude_error, rpy_from_rotation

# One colour per rotor i (and its arm), the same in every panel
ROTOR_COLORS = {1: "tab:blue", 3: "tab:orange", 5: "tab:green", 2: "tab:red", 4: "tab:purple", 6: "tab:brown"}


def moving_window(v: np.ndarray, window: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(mean, min, max) of ``v`` over a centred window of ``window`` samples, shrunk at the ends (no dip)."""
    if window <= 1 or len(v) < window:
        return v, v, v
    from numpy.lib.stride_tricks import sliding_window_view

    half = window // 2
    padded = np.concatenate([np.full(half, np.nan), v, np.full(window - 1 - half, np.nan)])
    w = sliding_window_view(padded, window)
    return np.nanmean(w, axis=1), np.nanmin(w, axis=1), np.nanmax(w, axis=1)


def jump_figure(result, metrics: dict, stem) -> list:
    """The paper's six-panel Fig. 3 as ``stem``.png and ``stem``.svg (panel f on two axes: the soft and the
    rigid arms' rotors); contacts shaded red."""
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
    fig, axes = plt.subplots(7, 1, figsize=(10, 17), sharex=True, constrained_layout=True)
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
        axes[4].plot(t, np.degrees(curv[:, 2 * k]), color=ROTOR_COLORS[i], label=f"arm {i}")
    # f) one panel for the soft arms' rotors, one for the rigid arms': per rotor its 10 ms average as a
    # line and the range it swept in those 10 ms as a band of the same colour (the thrust chatters
    # between its limits in contact; twelve raw and averaged lines in one panel were a tangle)
    window = max(1, int(round(0.01 / max(np.median(np.diff(t)), 1e-9)))) if len(t) > 1 else 1
    for ax, arms in ((axes[5], SOFT_ARMS), (axes[6], tuple(i for i in range(1, 7) if i not in SOFT_ARMS))):
        for i in arms:
            mean, low, high = moving_window(thrust[:, i - 1], window)
            ax.fill_between(t, low, high, color=ROTOR_COLORS[i], alpha=0.18, lw=0)
            ax.plot(t, mean, color=ROTOR_COLORS[i], lw=1.4, label=f"f{i}")
    labels = ["a) hub height z and lateral y [m]\n(x: side view)", "b) orientation [deg]", "c) position error [m]",
              "d) attitude error [deg]", "e) segment-1 bending q_1 of each\nsoft arm = its propeller's tilt [deg]",
              "f) propeller forces, soft arms [N]\n(line: 10 ms mean; band: range)",
              "f) propeller forces, rigid arms [N]\n(line: 10 ms mean; band: range)"]
    for ax, label in zip(axes, labels, strict=True):
        for start, end in metrics["contact_intervals_s"]:
            ax.axvspan(start, end, color="red", alpha=0.15, lw=0)
        ax.set_ylabel(label, fontsize=8)
        ax.grid(alpha=0.3)
        legend_above(ax)  # above the panel, off the data
    axes[-1].set_xlabel("time [s]   (red: any soft-arm tip on the ground)")
    ball = result.loaded.scenario.reference
    law = getattr(result.loaded.scenario.controller, "contact_law", None)
    fig.suptitle(f"{result.loaded.scenario.name}: bouncing ball at {100 * ball.gravity_fraction:.0f}% gravity, "
                 f"{ball.forward_speed_mps:g} m/s forward, attitude '{ball.attitude}'"
                 + (", contact law on" if law is not None and law.enabled else ""), fontsize=9)
    return save_figure(fig, f"{stem}.png", f"{stem}.svg")


def side_view_figure(result, metrics: dict, path) -> None:
    """The path seen from the side (x against z): the hub, the reference (the ball's centre), the soft-arm
    tips, the ground, and where the tips touched down; the height exaggerated (3x at least, more when the
    path is long) so the plot is no thin strip."""
    from smors_drake.model.kinematics import world_points

    handles = result.built.handles
    t, x = result.times, result.states
    p, p_d = hub_position(handles, x), REFERENCE.get(result.signals["reference"], "p_d")
    tips = world_points(handles, x)["p_WT"]
    x_range = max(float(np.ptp(np.concatenate([p[:, 0], p_d[:, 0]]))), 0.5) + 0.4
    z_range = max(float(np.max(np.concatenate([p[:, 2], p_d[:, 2]]))), 0.2) + 0.1
    # the smallest of these that makes the plot at least a quarter as high as it is wide
    exaggeration = next((e for e in (3, 4, 5, 6, 8, 10) if e * z_range >= 0.25 * x_range), 10)
    fig, ax = plt.subplots(figsize=(12, 1.4 + 10.4 * min(exaggeration * z_range / x_range, 0.5)),
                           constrained_layout=True)
    ax.axhline(0.0, color="0.3", lw=1.5)
    ax.fill_between([min(p[:, 0].min(), p_d[:, 0].min()) - 0.2, max(p[:, 0].max(), p_d[:, 0].max()) + 0.2], -0.05,
                    0.0, color="0.85", lw=0)
    ax.plot(p_d[:, 0], p_d[:, 2], "--", color="tab:blue", lw=1.2, label="reference (ball centre)")
    ax.plot(p[:, 0], p[:, 2], color="tab:blue", lw=2.0, label="hub")
    for k, arm in enumerate(SOFT_ARMS):
        ax.plot(tips[:, k, 0], tips[:, k, 2], lw=1.0, alpha=0.8, color=ROTOR_COLORS[arm], label=f"tip of arm {arm}")
    for start, _ in metrics.get("contact_intervals_s", []):
        k = int(np.searchsorted(t, start))
        if k < len(t):
            ax.plot(p[k, 0], p[k, 2], "v", color="red", markersize=8)
    ax.plot([], [], "v", color="red", label="touch-down (hub)")
    ax.set_aspect(exaggeration)
    ax.set_xlabel("x [m]", fontsize=11)
    ax.set_ylabel("z [m]", fontsize=11)
    ax.tick_params(labelsize=10)
    ax.grid(alpha=0.3)
    fig.legend(loc="outside lower center", ncol=6, fontsize=10, frameon=False)
    ax.set_title(f"Side view, height exaggerated {exaggeration:g}x: the hub against its reference and the "
                 "soft-arm tips\n(arms 3 and 5 overlap in this view; ground grey)", fontsize=11)
    save_figure(fig, path)
