"""Figures of a run: the passive response (hub height, curvatures, PCC residuals) and closed-loop tracking."""

import matplotlib.pyplot as plt
import numpy as np

from smors_drake.evaluation.metrics import hub_position, hub_rotations, segment_series, tracking_errors
from smors_drake.layout import REFERENCE
from smors_drake.model.reduced import ARM_COORDINATE_NAMES
from smors_drake.plots.check import save_figure
from smors_drake.plots.style import legend_above, plain_numbers
from smors_drake.so3 import rpy_from_rotation


def passive_run_figure(result, path) -> None:
    """Hub height, segment curvatures and (on the MultibodyPlant) the PCC residuals against time."""
    handles = result.built.handles
    t, x = result.times, result.states
    p = hub_position(handles, x)
    residuals = result.built.plant.has_manifold_residual
    n = (3 if residuals else 2) if handles.is_soft else 1
    fig, axes = plt.subplots(n, 1, figsize=(8, 2.6 * n), sharex=True, squeeze=False)
    axes = axes[:, 0]
    z0 = float(p[0, 2]) if len(p) else 0.0
    if len(p) and np.ptp(p[:, 2]) < 0.01:  # a hover: its height moves by micrometres, shown as such
        axes[0].plot(t, 1000.0 * (p[:, 2] - z0), color="k")
        axes[0].set_ylabel(f"hub height z - z(0) [mm]\n(z(0) = {z0:.3f} m)")
    else:
        axes[0].plot(t, p[:, 2], color="k")
        axes[0].set_ylabel("hub height z [m]")
    axes[0].set_title(f"{result.loaded.scenario.name}: {result.loaded.scenario.description}", fontsize=9)
    if handles.is_soft:
        seg = segment_series(handles, x)
        for k, name in enumerate(ARM_COORDINATE_NAMES):
            axes[1].plot(t, seg["curvature"][:, k], label=name, ls="-" if k % 2 == 0 else "--")
        axes[1].set_ylabel("curvature q [rad]")
        axes[1].legend(ncol=3, fontsize=7)
    if residuals:
        axes[2].semilogy(t, np.maximum(seg["chord_residual"].max(axis=1), 1e-12), label="max |d - d*| [m]")
        axes[2].semilogy(
            t, np.maximum(seg["coupler_residual"].max(axis=1), 1e-12), label="max |theta1 - theta4| [rad]"
        )
        axes[2].set_ylabel("PCC residual\n(floored at 1e-12)")
        axes[2].legend(fontsize=7)
    axes[-1].set_xlabel("time [s]")
    for ax in axes[:2]:
        plain_numbers(ax)
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.tight_layout()
    save_figure(fig, path)


def closed_loop_figure(result, path) -> None:
    """Tracking (position, attitude, errors) and actuation (thrusts, tendons, curvatures)."""
    handles = result.built.handles
    t, x = result.times, result.states
    ref = result.signals["reference"]
    p = hub_position(handles, x)
    rpy = np.degrees([rpy_from_rotation(R) for R in hub_rotations(handles, x)])
    rpy_d = np.degrees([rpy_from_rotation(R.reshape(3, 3)) for R in REFERENCE.get(ref, "R_d")])
    err = tracking_errors(result)
    u = result.signals["control"]
    thrust = result.signals["thrust"]
    fig, axes = plt.subplots(3, 2, figsize=(12, 8.8), sharex=True, constrained_layout=True)
    colors = ["tab:red", "tab:green", "tab:blue"]
    for k, axis in enumerate("xyz"):
        axes[0, 0].plot(t, p[:, k], color=colors[k], label=f"{axis}")
        axes[0, 0].plot(t, REFERENCE.get(ref, "p_d")[:, k], color=colors[k], ls="--", lw=1)
        axes[0, 1].plot(t, rpy[:, k], color=colors[k], label=["roll", "pitch", "yaw"][k])
        axes[0, 1].plot(t, rpy_d[:, k], color=colors[k], ls="--", lw=1)
    axes[0, 0].set_ylabel("hub position [m]\n(dashed: desired)")
    axes[0, 1].set_ylabel("hub roll/pitch/yaw [deg]\n(dashed: desired)")
    axes[1, 0].plot(err["time_s"], err["position_error_m"], color="k")
    axes[1, 0].set_ylabel("|e_p| [m]")
    axes[1, 1].plot(err["time_s"], err["attitude_error_deg"], color="k")
    axes[1, 1].set_ylabel("attitude error angle [deg]")
    for i in range(6):
        axes[2, 0].plot(t, thrust[:, i], label=f"f{i + 1}", ls="-" if i % 2 == 0 else "--")
    axes[2, 0].axhline(result.loaded.params.rotor.thrust_max_N, color="grey", lw=0.8, ls=":")
    axes[2, 0].axhline(result.loaded.params.rotor.thrust_min_N, color="grey", lw=0.8, ls=":")
    axes[2, 0].set_ylabel("applied thrust [N]\n(dotted: limits)")
    ax2 = axes[2, 1]
    for k in range(3):
        ax2.plot(t, u[:, 6 + k], label=f"tau{k + 1}")
    ax2.set_ylabel("tendon torque [N m]")
    for ax in axes.flat:
        ax.grid(alpha=0.3)
        plain_numbers(ax)
        legend_above(ax)  # above the panel: a legend inside sat on the dashed desired line
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    fig.suptitle(f"{result.loaded.scenario.name}: {result.loaded.scenario.description}", fontsize=9)
    save_figure(fig, path)
