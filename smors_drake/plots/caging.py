"""Figure of the caging map (``evaluation.caging``): caged sphere radii over tendon torque, and a side view."""

import matplotlib.pyplot as plt
import numpy as np

from smors_drake.evaluation.caging import arm_arcs, arm_centreline, curvatures_for_tau, tau_for_segment1_curvature
from smors_drake.pcc import RIGID_ARMS, SOFT_ARMS, arm_yaw, rigid_arm_pose, soft_arm_poses
from smors_drake.plots.check import save_figure


def _discs(geom, q1):
    """(x, z) rims [m] of the six rotor discs projected on the x-z plane of B."""
    a = np.linspace(0.0, 2 * np.pi, 73)
    rim = geom.propeller_radius_m * np.stack([np.cos(a), np.sin(a), 0 * a])
    out = []
    for i in SOFT_ARMS + RIGID_ARMS:
        if i % 2:
            R, p, _, _ = soft_arm_poses(i, q1, 0.0, geom.length1_m, geom.length2_m, geom.root_offset_m, geom.tilt_rad)
        else:
            R, p = rigid_arm_pose(i, geom.rigid_arm_length_m, geom.tilt_rad)
        pts = np.asarray(R, float) @ rim + np.asarray(p, float)[:, None]
        out.append((pts[0], pts[2], i % 2 == 1))
    return out


def _side_view(ax, geom, rec, title):
    res = rec["rest"]
    q1, q2 = res.q1_rad, res.q2_rad
    line = arm_centreline(geom, q1, q2)
    for k, i in enumerate(SOFT_ARMS):
        x = line[:, 0] * np.cos(arm_yaw(i))
        ax.plot(x, line[:, 1], color="tab:blue", lw=2.0 if k == 0 else 1.0,
                label="soft arms (beam centreline)" if k == 0 else None)
        tip = arm_arcs(geom, q1, q2)[2]
        ax.add_patch(plt.Circle((tip[0] * np.cos(arm_yaw(i)), tip[1]), geom.tip_radius_m, color="tab:blue",
                                alpha=0.5))
    for n, (x, z, soft) in enumerate(_discs(geom, q1)):
        ax.plot(x, z, color="tab:orange" if soft else "0.6", lw=0.8,
                label="soft-arm rotor discs" if n == 0 else ("rigid-arm rotor discs" if n == 3 else None))
    h = geom.hub_half_height_m
    ax.add_patch(plt.Rectangle((-0.06, -h), 0.12, 2 * h, color="0.3", alpha=0.6, label="hub"))
    ax.add_patch(plt.Circle((0.0, -res.depth_m), res.radius_m, color="tab:green", alpha=0.35,
                            label=f"sphere R = {1e3 * res.radius_m:.1f} mm"))
    ax.plot([0.0, res.contact_r_m], [-res.depth_m, res.contact_z_m], color="tab:red", lw=1.0,
            label=f"contact normal, {np.degrees(res.contact_below_equator_rad):.0f} deg below the equator")
    ax.set_aspect("equal")
    ax.set_xlim(-0.42, 0.42)
    ax.set_ylim(-0.42, 0.16)
    ax.set_xlabel("x_B [m] (arm 1 to the right; arms 2 and 3 projected at -r/2)")
    ax.set_ylabel("z_B [m]")
    ax.set_title(title, fontsize=9)
    ax.legend(loc="upper center", fontsize=7, ncol=2)
    ax.grid(alpha=0.3)


def caging_figure(geom, grid: dict, path, recommended: dict | None, shown: dict | None,
                  vehicle_name: str = "default vehicle", hover_tau_Nm: float | None = None) -> None:
    """Left: the caged sphere radii over the tendon torque (with the tendon and full-actuation limits and the
    recommended object). Right: the side view of the arms closed around ``shown`` (a ``recommend_object``
    dict); ``hover_tau_Nm``: the torque beyond which hover needs more than the rotors' thrust limit."""
    fig, (ax, ax1) = plt.subplots(1, 2, figsize=(13, 5.8), constrained_layout=True)
    R_mm, tau = 1e3 * grid["radius_m"], grid["tau_Nm"]
    depth = np.where(grid["caged"], grid["depth_m"], np.nan)
    im = ax.pcolormesh(R_mm, tau, 1e3 * depth, shading="nearest", cmap="viridis")
    fig.colorbar(im, ax=ax, label="resting depth of the sphere's centre below O_B [mm] (caged only)")
    tmax = geom.tendon_torque_max_Nm
    tfa = tau_for_segment1_curvature(geom, geom.full_actuation_q1_rad)
    ax.axhline(tmax, color="tab:red", lw=1.2, label=f"tendon limit {tmax:g} N m")
    ax.axhline(-tmax, color="tab:red", lw=1.2)
    ax.axhline(tfa, color="k", ls="--", lw=1.2,
               label=f"full actuation lost: q_1 = {geom.full_actuation_q1_rad:.3f} rad ({tfa:.2f} N m)")
    if hover_tau_Nm is not None and np.isfinite(hover_tau_Nm) and hover_tau_Nm < tfa:
        ax.axhline(hover_tau_Nm, color="tab:purple", ls=":", lw=1.5,
                   label=f"hover needs more than the thrust limit above {hover_tau_Nm:.2f} N m")
    for rec, style, name in ((recommended, "*", "recommended"), (shown, "o", "best with the tendon limit lifted")):
        if rec is None or (rec is shown and recommended is not None):
            continue
        lo, hi = rec["tau_interval_Nm"]
        ax.errorbar(1e3 * rec["radius_m"], rec["tau_Nm"], yerr=[[rec["tau_Nm"] - lo], [hi - rec["tau_Nm"]]],
                    fmt=style, color="white", mec="k", ms=11, ecolor="k", capsize=4,
                    label=f"{name}: R = {1e3 * rec['radius_m']:.1f} mm at {rec['tau_Nm']:.2f} N m")
    ax.set_xlabel("sphere radius R [mm]")
    ax.set_ylabel("tendon torque tau [N m] (all three arms)")
    q1_of = (lambda t: curvatures_for_tau(geom, t)[0], lambda q: tau_for_segment1_curvature(geom, q))
    ax.secondary_yaxis("right", functions=q1_of).set_ylabel("q_1 = q0_1 + tau / k_1 [rad]")
    ax.set_title(f"{vehicle_name}: spheres the soft arms cage (coloured), no gravity sag", fontsize=9)
    ax.set_xlim(R_mm[0], R_mm[-1])
    top = max(tau[-1], tfa)
    ax.set_ylim(tau[0] - 0.02 * (top - tau[0]), top + 0.3 * (top - tau[0]))
    ax.legend(loc="upper right", fontsize=7)
    ax.grid(alpha=0.3)
    if shown is not None:
        what = "recommended object" if recommended is not None else "best object with the tendon limit lifted"
        _side_view(ax1, geom, shown, f"{what}: tau = {shown['tau_Nm']:.2f} N m, depth "
                                     f"{1e3 * shown['rest'].depth_m:.0f} mm")
    else:
        ax1.set_axis_off()
        ax1.text(0.5, 0.5, "no sphere is caged on this map", ha="center", transform=ax1.transAxes)
    save_figure(fig, path)


def loaded_caging_figure(path, panels: list[dict]) -> None:
    """The loaded caging map (``evaluation.loaded_caging``), one row per vehicle. Left: over the sphere radius
    and the hover tendon torque (no object, the hover curve's parameter), the spheres caged on the hover shape
    (grey) and those held with the object's weight inside every limit (coloured by the tip-depth target), with
    the tendon limit, the tip-depth fold and the thrust limit of the hover curve. Right: the side view of the
    held grasp. Each panel: {"name", "geom", "weightless", "loaded", "rec" (``recommend_grasp`` or None),
    "rest" (its ``CageResult`` under load, or None)}."""
    fig, axes = plt.subplots(len(panels), 2, figsize=(13, 5.2 * len(panels)), constrained_layout=True,
                             squeeze=False)
    for (ax, ax1), panel in zip(axes, panels, strict=True):
        geom, w0, wl, rec = panel["geom"], panel["weightless"], panel["loaded"], panel["rec"]
        R_mm, tau = 1e3 * w0["radius_m"], w0["tau_Nm"]
        curve = w0["curve"]
        ax.pcolormesh(R_mm, tau, np.where(w0["caged_hover"], 1.0, np.nan), shading="nearest", cmap="Greys",
                      vmin=0.0, vmax=2.0)
        depth = np.where(wl["held"], curve["tip_depth_m"][:, None] * 1e3 + 0 * R_mm[None], np.nan)
        if wl["held"].any():
            im = ax.pcolormesh(R_mm, tau, depth, shading="nearest", cmap="viridis")
            fig.colorbar(im, ax=ax, label="tip-depth target of the held trims [mm]")
        ax.plot([], [], "s", color="0.5", label="caged on the hover shape, no weight")
        ax.axhline(geom.tendon_torque_max_Nm, color="tab:red", lw=1.2,
                   label=f"tendon limit {geom.tendon_torque_max_Nm:g} N m")
        fold = int(np.argmax(curve["tip_depth_m"]))
        ax.axhline(tau[fold], color="k", ls="--", lw=1.2,
                   label=f"tip-depth fold: w = {1e3 * curve['tip_depth_m'][fold]:.0f} mm at {tau[fold]:.2f} N m")
        over = np.flatnonzero(curve["thrusts_N"].max(axis=1) > panel["thrust_max_N"])
        if len(over):
            ax.axhline(tau[over[0]], color="tab:purple", ls=":", lw=1.5,
                       label=f"hover (no object) above the thrust limit from {tau[over[0]]:.2f} N m")
        if rec is not None:
            ax.plot(1e3 * rec["radius_m"], rec["hover_tau_Nm"], "*", color="white", mec="k", ms=14,
                    label=f"recommended: R = {1e3 * rec['radius_m']:.0f} mm, {rec['mass_kg']:.2f} kg (half the "
                          f"{rec['largest_held_mass_kg']:.2f} kg held there), "
                          f"w = {1e3 * rec['tip_depth_target_m']:.0f} mm")
        ax.set_xlabel("sphere radius R [mm]")
        ax.set_ylabel("hover tendon torque, no object [N m]")
        ax.set_title(f"{panel['name']}: spheres held in hover with {wl['mass_kg']:.2f} kg on the arms "
                     f"(tip depth held)", fontsize=9)
        ax.set_ylim(tau[0] - 0.1, tau[-1] + 0.35 * (tau[-1] - tau[0]))
        ax.legend(loc="upper right", fontsize=7)
        ax.grid(alpha=0.3)
        if rec is not None and panel["rest"] is not None:
            _side_view(ax1, geom, {"rest": panel["rest"]},
                       f"held: tendon {rec['held_tau_Nm']:.2f} N m, thrusts up to {max(rec['thrusts_N']):.2f} N, "
                       f"object centre {1e3 * rec['object_depth_m']:.0f} mm below O_B")
        else:
            ax1.set_axis_off()
            ax1.text(0.5, 0.5, f"{panel['name']}: no sphere of {wl['mass_kg']:.2f} kg is held in hover\n"
                               "within the limits", ha="center", transform=ax1.transAxes)
    save_figure(fig, path)
