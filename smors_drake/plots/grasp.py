"""The grasp figure (``reference: !PickAndPlace``): heights and paths, forces on the object, slip, tendons."""

import matplotlib.pyplot as plt
import numpy as np

from smors_drake.control.pick_and_place import PHASES
from smors_drake.evaluation.grasp import held_mask, object_series
from smors_drake.layout import REFERENCE
from smors_drake.model.kinematics import hub_pose
from smors_drake.plots.check import save_figure
from smors_drake.plots.style import legend_above, plain_numbers

PHASE_SHADES = ("#f4f4f4", "#ffffff")


def _number(metrics: dict, key: str) -> float:
    """A metric as a float (nan where it is missing or null: a run too short to judge the grasp)."""
    value = metrics.get(key)
    return float("nan") if value is None else float(value)


def _phases(ax, plan, label: bool = False):
    """The plan's phases as alternating shades (``label``: their names along the top, inside the axes)."""
    for k, name in enumerate(PHASES):
        t0, t1 = plan.phase_start_s[k], plan.phase_start_s[k + 1]
        ax.axvspan(t0, t1, color=PHASE_SHADES[k % 2], zorder=0)
        if label:
            ax.text(0.5 * (t0 + t1), 0.98, name, transform=ax.get_xaxis_transform(), ha="center", va="top",
                    fontsize=6.5, rotation=90, color="#555555")


def grasp_figure(result, plan, metrics: dict, path) -> None:
    """Six panels against time, the plan's phases shaded: (a) heights of the hub (and its reference) and of
    the object's bottom; (b) horizontal positions, the target dashed; (c) the vertical contact forces on the
    object against its weight; (d) the object's slip relative to the hub; (e) tendon torques against their
    limit; (f) thrusts against their limits."""
    loaded = result.loaded
    obj, params = loaded.scenario.object, loaded.true_params
    t = result.times
    o = object_series(result)
    p_WB, R_WB = hub_pose(result.built.handles, result.states)
    ref = result.signals["reference"]
    p_d = REFERENCE.get(ref, "p_d")
    held = held_mask(o, obj.radius_m, loaded.scenario.reference.held_height_m)
    fig, axes = plt.subplots(3, 2, figsize=(11, 9), sharex=True)
    ax = axes[0, 0]
    _phases(ax, plan, label=True)
    ax.plot(t, p_WB[:, 2], color="k", label="hub z")
    ax.plot(t, p_d[:, 2], color="k", ls="--", lw=1, label="hub reference")
    ax.plot(t, o["p_WO"][:, 2] - obj.radius_m, color="tab:green", label="object bottom")
    if held.any():  # the held samples as a band along the bottom
        ax.fill_between(t, 0, 1, where=held, transform=ax.get_xaxis_transform(), color="tab:green", alpha=0.08,
                        lw=0, label="held")
    ax.set_ylabel("height [m]")
    ax.set_ylim(top=1.25 * max(float(p_WB[:, 2].max()), float(p_d[:, 2].max())))
    legend_above(ax, fontsize=7)
    ax.set_title("(a) heights", loc="left", fontsize=9, y=1.08)
    ax = axes[0, 1]
    _phases(ax, plan, label=True)
    target = np.asarray(loaded.scenario.reference.target_xy_m, float)
    for k, (axis, color) in enumerate((("x", "tab:blue"), ("y", "tab:orange"))):
        ax.plot(t, p_WB[:, k], color=color, label=f"hub {axis}")
        ax.plot(t, o["p_WO"][:, k], color=color, ls=":", lw=2, label=f"object {axis}")
        ax.axhline(target[k], color=color, ls="--", lw=0.8)
    ax.set_ylabel("horizontal position [m]\n(target dashed)")
    lo, hi = ax.get_ylim()
    ax.set_ylim(lo, hi + 0.35 * (hi - lo))  # room for the phase names
    legend_above(ax, fontsize=7)
    ax.set_title("(b) paths", loc="left", fontsize=9, y=1.08)
    ax = axes[1, 0]
    _phases(ax, plan)
    weight = obj.mass_kg * loaded.scenario.plant.gravity_mps2
    ax.plot(t, o["vehicle_force_N"][:, 2], color="tab:red", lw=0.8, label="from the arms")
    ax.plot(t, o["ground_force_N"][:, 2], color="tab:brown", lw=0.8, label="from the ground")
    ax.axhline(weight, color="k", ls="--", lw=1, label=f"weight {weight:.2f} N")
    ax.set_ylabel("vertical force on the object [N]")
    top = max(4 * weight, 1.0)
    ax.set_ylim(-0.5 * weight, top)
    legend_above(ax, fontsize=7)
    ax.set_title("(c) forces on the object (clipped at 4x its weight)", loc="left", fontsize=9, y=1.08)
    ax = axes[1, 1]
    _phases(ax, plan)
    r_B = np.einsum("nji,nj->ni", R_WB, o["p_WO"] - p_WB)
    window = (t >= plan.start_of("hold")) & (t <= plan.end_of("carry"))
    if window.any():
        k0 = int(np.flatnonzero(window)[0])
        slip = np.linalg.norm(r_B - r_B[k0], axis=1)
        ax.plot(t[window], 1000 * slip[window], color="tab:purple")
    ax.set_ylabel("object motion relative to the hub [mm]\n(from the start of the hold)")
    ax.set_title(f"(d) slip (largest {1000 * _number(metrics, 'object_slip_max_m'):.1f} mm)", loc="left",
                 fontsize=9)
    ax = axes[2, 0]
    _phases(ax, plan)
    tau = result.signals["tendon_torque"]
    limit = params.soft_arm.tendon_torque_max_Nm
    for k in range(3):
        ax.plot(t, tau[:, k], lw=0.8, label=f"tendon {2 * k + 1}")
    ax.axhline(limit, color="k", ls="--", lw=1, label=f"limit {limit:g} N m")
    ax.set_ylabel("tendon torque [N m]")
    ax.set_xlabel("time [s]")
    legend_above(ax, fontsize=7)
    ax.set_title("(e) tendons", loc="left", fontsize=9, y=1.08)
    ax = axes[2, 1]
    _phases(ax, plan)
    f = result.signals["thrust"]
    for k in range(6):
        ax.plot(t, f[:, k], lw=0.6, label=f"f{k + 1}")
    ax.axhline(params.rotor.thrust_max_N, color="k", ls="--", lw=1)
    ax.axhline(params.rotor.thrust_min_N, color="k", ls="--", lw=1)
    ax.set_ylabel("applied thrust [N]\n(limits dashed)")
    ax.set_xlabel("time [s]")
    legend_above(ax, fontsize=7, ncol=6)
    ax.set_title("(f) thrusts", loc="left", fontsize=9, y=1.08)
    for a in axes.ravel():
        a.grid(alpha=0.3)
        plain_numbers(a)
    status = metrics.get("status", result.status)
    success = metrics.get("grasp_success")
    verdict = "not judged (the run ends before the carry)" if success is None else "held" if success else "not held"
    fig.suptitle(f"{loaded.scenario.name}: {status}; grasp {verdict}"
                 f", lift {_number(metrics, 'object_lift_height_m'):.2f} m, place error "
                 f"{1000 * _number(metrics, 'object_place_error_m'):.0f} mm", fontsize=10)
    fig.tight_layout()
    save_figure(fig, path)
