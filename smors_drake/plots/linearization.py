"""Figures of the hover linearisation (``evaluation.linearization``): pole maps and the design sweep."""

import matplotlib.pyplot as plt
import numpy as np

from smors_drake.evaluation.linearization import HoverLinearization
from smors_drake.plots.check import save_figure


def pole_map_figure(lin: HoverLinearization, lqr_eigs, z_sampled, path) -> None:
    """Continuous poles (open loop, paper's controller, LQR) and the sampled closed loop, to ``path``."""
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(12, 5))
    ol, cl = lin.eig_open_loop, lin.eig_closed_loop
    ax.plot(ol.real, ol.imag, "x", color="grey", label="open loop (trim inputs held)")
    ax.plot(cl.real, cl.imag, "o", mfc="none", color="tab:blue", label="paper's controller (PFL)")
    ax.plot(lqr_eigs.real, lqr_eigs.imag, "+", color="tab:green", label="LQR comparison")
    ax.axvline(0, color="k", lw=0.8)
    ax.set_xscale("symlog", linthresh=1.0)
    _pad(ax, np.concatenate([ol, cl, lqr_eigs]))
    ax.set_xlabel("Re(lambda) [1/s] (symlog)")
    ax.set_ylabel("Im(lambda) [rad/s]")
    ax.set_title("Continuous poles at hover", fontsize=9)
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=3, frameon=False)  # off the poles
    ax.grid(alpha=0.3)
    th = np.linspace(0, 2 * np.pi, 400)
    ax2.plot(np.cos(th), np.sin(th), "k", lw=0.8)
    ax2.plot(z_sampled.real, z_sampled.imag, "o", mfc="none", color="tab:red")
    ax2.set_aspect("equal")
    zmax = np.abs(z_sampled).max()
    ax2.set_title(f"Sampled closed loop (ZOH, 2 ms): max |z| = {zmax:.4f}", fontsize=9)
    ax2.set_xlabel("Re(z)")
    ax2.set_ylabel("Im(z)")
    ax2.grid(alpha=0.3)
    fig.tight_layout()
    save_figure(fig, path)


def _pad(ax, z, frac: float = 0.06) -> None:
    """Limits holding every point ``z`` (complex) with ``frac`` of the span to spare on each side, measured
    on the axes' own (symlog) scale: the default margins left the fastest LQR pole on the border."""
    for axis, values, setter in ((ax.xaxis, np.real(z), ax.set_xlim), (ax.yaxis, np.imag(z), ax.set_ylim)):
        values = values[np.isfinite(values)]
        if not len(values):
            continue
        scale = axis.get_transform()
        lo, hi = scale.transform(np.array([min(values.min(), 0.0), max(values.max(), 0.0)]))
        pad = frac * max(hi - lo, 1.0)
        setter(*scale.inverted().transform(np.array([lo - pad, hi + pad])))


def sweep_figure(result: dict, path) -> None:
    """Closed-loop max Re(lambda) and allocation conditioning over rest curvature and tilt, to ``path``."""
    fig, axes = plt.subplots(1, 2, figsize=(13, 5.2))
    x = np.degrees(result["tilt_rad"])
    y = result["rest_curvature_rad"]
    for ax, key, title, cmap in (
        (axes[0], "max_real_closed_loop", "closed-loop max Re(lambda) [1/s] (symlog; red: unstable)", "coolwarm"),
        (axes[1], "allocation_condition_number", "log10 condition number of the wrench allocation", "viridis"),
    ):
        data = result[key] if key == "max_real_closed_loop" else np.log10(result[key])
        if key == "max_real_closed_loop":
            from matplotlib.colors import SymLogNorm

            lim = max(np.nanmax(np.abs(data)), 10.0)
            im = ax.pcolormesh(x, y, data, shading="auto", cmap=cmap,
                               norm=SymLogNorm(linthresh=1.0, vmin=-lim, vmax=lim))
            size = float(np.clip(9.0 * 7 / max(len(x), len(y), 1), 6.5, 10.0))  # 9 pt in the default 7x7 cells
            for a, yy in enumerate(y):
                for b, xx in enumerate(x):
                    if np.isfinite(data[a, b]):  # white on the dark cells
                        r, g, bl, _ = im.cmap(im.norm(data[a, b]))
                        ink = "white" if 0.299 * r + 0.587 * g + 0.114 * bl < 0.5 else "black"
                        ax.text(xx, yy, f"{data[a, b]:.3g}".replace("e+0", "e").replace("e-0", "e-"), ha="center",
                                va="center", fontsize=size, color=ink)  # 2.24e4: fits its cell
        else:
            im = ax.pcolormesh(x, y, data, shading="auto", cmap=cmap)
        fig.colorbar(im, ax=ax)
        ax.set_xlabel("rotor tilt alpha [deg]")
        ax.set_ylabel("segment-1 rest curvature q0_1 [rad]")
        ax.set_title(title + "\n(blank: no hover trim)", fontsize=9)
    fig.tight_layout()
    save_figure(fig, path)
