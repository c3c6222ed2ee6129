"""The paper's Fig. 3 (six panels) for a jumping run."""

import matplotlib.pyplot as plt
import numpy as np

from smors_drake.evaluation.metrics import hub_position, hub_rotations, segment_series, tracking_errors
from smors_drake.layout import REFERENCE
from smors_drake.model.plant import SOFT_ARMS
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
    for k, name in enumerate("xyz"):
        axes[0].plot(t, p[:, k], color=c3[k], label=f"{name}")
        axes[0].plot(t, p_d[:, k], color=c3[k], ls="--", lw=1, label=f"{name} desired")
        axes[1].plot(t, rpy[:, k], color=c3[k], label=["roll", "pitch", "yaw"][k])
        axes[1].plot(t, rpy_d[:, k], color=c3[k], ls="--", lw=1, label=["roll", "pitch", "yaw"][k] + " desired")
        axes[2].plot(t, (p_d - p)[:, k], color=c3[k], label=f"e_p,{name}")
        axes[3].plot(t, np.degrees(e_R[:, k]), color=c3[k], label=f"e_R,{'xyz'[k]}")
    axes[2].plot(err["time_s"], err["position_error_m"], color="k", lw=1.2, label="|e_p|")
    axes[3].plot(err["time_s"], err["attitude_error_deg"], color="k", lw=1.2, label="angle")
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
    ball = result.loaded.scenario.reference
    law = getattr(result.loaded.scenario.controller, "contact_law", None)
    fig.suptitle(f"{result.loaded.scenario.name}: bouncing ball at {100 * ball.gravity_fraction:.0f}% gravity, "
                 f"{ball.forward_speed_mps:g} m/s forward, attitude '{ball.attitude}'"
                 + (", contact law on" if law is not None and law.enabled else ""), fontsize=9)
    fig.tight_layout()
    paths = []
    for ext in ("png", "svg"):
        path = f"{stem}.{ext}"
        fig.savefig(path, dpi=110)
        paths.append(path)
    plt.close(fig)
    return paths
