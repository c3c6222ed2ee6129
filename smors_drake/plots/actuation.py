"""Figures of the full-actuation analysis (``evaluation.actuation``)."""

import matplotlib.pyplot as plt
import numpy as np

from smors_drake.plots.check import save_figure


def actuation_figure(grid: dict, path, rest=None, singular=()) -> None:
    """Heat map of the condition number over (q_1, q_2) and its profile over q_1."""
    fig, (ax, ax1) = plt.subplots(1, 2, figsize=(11, 4.5))
    q1, q2 = grid["q1"], grid["q2"]
    im = ax.pcolormesh(q2, q1, np.log10(grid["condition_number"]), shading="auto", cmap="viridis")
    fig.colorbar(im, ax=ax, label="log10 condition number")
    for q in singular:
        ax.axhline(q, color="red", lw=1.2)
    if rest is not None:
        ax.plot(rest[1], rest[0], "w*", ms=12, label="rest shape")
    ax.set_xlabel("segment 2 curvature q_2 [rad] (all arms)")
    ax.set_ylabel("segment 1 curvature q_1 [rad] (all arms)")
    ax.set_title("6x6 wrench allocation F(q): condition number\n(red: det F = 0, full actuation lost)", fontsize=9)
    if rest is not None:
        ax.legend(loc="lower right", fontsize=8)
    cond_q1 = grid["condition_number"][:, 0]
    ax1.semilogy(q1, cond_q1, color="k")
    for q in singular:
        ax1.axvline(q, color="red", lw=1.2, label=f"singular q_1 = {q:.3f} rad")
    ax1.set_xlabel("segment 1 curvature q_1 [rad] (F does not depend on q_2)")
    ax1.set_ylabel("condition number of F")
    ax1.set_title("profile over q_1 (grid points; the singular lines are exact roots)", fontsize=9)
    ax1.grid(alpha=0.3, which="both")
    if singular:
        ax1.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, path)
