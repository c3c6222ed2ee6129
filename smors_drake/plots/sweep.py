"""The energy sweep's figures: the paper's Fig. 4 for each gait, and the vertical impulse split."""

import matplotlib.pyplot as plt
import numpy as np

from smors_drake.paper import ENERGY_NORMALIZED_AT_FULL_GRAVITY as PAPER_NORMALIZED_AT_100
from smors_drake.plots.check import save_figure

_COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:purple", "tab:brown")
_MARKERS = {"lost_tracking": ("X", "lost tracking"), "ground_strike": ("v", "ground strike"),
            "diverged": ("*", "diverged"), "interrupted": ("s", "interrupted"), "failed": ("s", "failed")}


def _value(row, key):
    try:
        return float(row[key])
    except (TypeError, ValueError, KeyError):
        return np.nan


def curve(rows: list[dict], key: str) -> tuple[list, list]:
    """(gravity fractions, values of ``key``) of one gait's rows in gamma order, NaN at the points that are
    not ok: a line drawn through them breaks there, so no segment spans a failed point."""
    mine = sorted(rows, key=lambda r: _value(r, "gravity_fraction"))
    return ([_value(r, "gravity_fraction") for r in mine],
            [_value(r, key) if r["status"] == "ok" else np.nan for r in mine])


def energy_figure(rows: list[dict], path, gaits: list[str]) -> None:
    """Normalised energy over the gravity fraction, one curve per gait (rows of energy.csv).

    Left: momentum theory (the headline), with the paper's 70% at full gravity. Right: the three
    measures per gait. Points that are not ok are drawn as their status's marker, never joined.
    """
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(12, 4.8), gridspec_kw={"width_ratios": [1.3, 1]})
    shown = set()
    for k, gait in enumerate(gaits):
        color = _COLORS[k % len(_COLORS)]
        mine = [r for r in rows if r["gait"] == gait]
        for axis, key, style, label in ((ax, "energy_normalized", "o-", f"{gait} (momentum theory)"),
                                        (ax2, "energy_normalized", "o-", f"{gait}: momentum theory"),
                                        (ax2, "electrical_energy_normalized", "s--", f"{gait}: electrical"),
                                        (ax2, "thrust_impulse_normalized", "^:", f"{gait}: thrust impulse")):
            axis.plot(*curve(mine, key), style, color=color, ms=5, lw=1.5, label=label)
        for r in mine:  # not ok: stopped where it failed, so its energy is not comparable: marked on a strip
            if r["status"] == "ok":
                continue
            marker, what = _MARKERS.get(r["status"], ("s", r["status"]))
            label = f"{what} (not ok: no energy on the curve)" if r["status"] not in shown else None
            shown.add(r["status"])
            ax.plot([_value(r, "gravity_fraction")], [0.96 - 0.05 * k], marker, color=color, mec="red", mew=1.5,
                    ms=9, ls="none", label=label, transform=ax.get_xaxis_transform(), clip_on=False)
    ax.plot([1.0], [PAPER_NORMALIZED_AT_100], "r*", ms=15, label="paper: about 70% at 100% gravity")
    for axis in (ax, ax2):
        axis.axhline(1.0, color="grey", lw=0.8, ls=":")
        axis.set_xlabel("gravity fraction gamma of the bouncing ball (0: pure forward flight)")
        axis.grid(alpha=0.3)
        axis.legend(fontsize=7)
    ax.set_ylabel("energy / energy of the same gait at gamma = 0")
    ax.set_title("Energy of jumping versus flying over the same distance (paper, Fig. 4)", fontsize=9)
    ax2.set_title("The three measures (same normalisation; ok points only)", fontsize=9)
    fig.tight_layout()
    save_figure(fig, path)


def impulse_figure(rows: list[dict], path, gaits: list[str]) -> None:
    """Stacked shares of the weight's impulse M g T per point: rotors in flight, rotors in contact,
    ground; one panel per gait (points that are not ok are hatched)."""
    fig, axes = plt.subplots(1, len(gaits), figsize=(5.5 * len(gaits) + 0.8, 4.6), squeeze=False, sharey=True,
                             constrained_layout=True)
    parts = (("rotor_impulse_flight_share", "rotors in flight", "tab:blue"),
             ("rotor_impulse_contact_share", "rotors in contact", "tab:orange"),
             ("ground_impulse_share", "ground", "tab:green"))
    for ax, gait in zip(axes[0], gaits, strict=True):
        mine = [r for r in rows if r["gait"] == gait]
        g = np.array([_value(r, "gravity_fraction") for r in mine])
        bottom = np.zeros(len(mine))
        for key, label, color in parts:
            v = np.nan_to_num(np.array([_value(r, key) for r in mine]))
            hatch = ["//" if r["status"] != "ok" else "" for r in mine]
            bars = ax.bar(g, v, width=0.07, bottom=bottom, color=color, label=label)
            for bar, hh in zip(bars, hatch, strict=True):
                bar.set_hatch(hh)
            bottom += v
        ax.plot(g, g, "k--", lw=1, label="ideal ball: ground share = gamma")
        ax.axhline(1.0, color="grey", lw=0.8, ls=":")
        ax.set_title(f"{gait}: vertical impulse / (M g T)  (hatched: not ok)", fontsize=9)
        ax.set_xlabel("gravity fraction gamma")
        ax.grid(alpha=0.3, axis="y")
    axes[0, 0].set_ylabel("share of the weight's impulse")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    # below the panels, in as many columns as fit their width (four in one row clipped "ground" of one gait)
    fig.legend(handles, labels, fontsize=8, loc="outside lower center", ncol=2 if len(gaits) == 1 else 4,
               frameon=False)
    save_figure(fig, path)
