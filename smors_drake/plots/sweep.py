"""The energy sweep's figure: the paper's Fig. 4."""

import matplotlib.pyplot as plt

from smors_drake.reports.sweep import PAPER_NORMALIZED_AT_100


def energy_figure(rows: list[dict], path, base_scenario: str) -> None:
    """Normalised energy over the gravity fraction (rows of energy.csv; only the ok points are drawn)."""
    rows = [r for r in rows if r["status"] == "ok"]
    g = [float(r["gravity_fraction"]) for r in rows]
    en = [float(r["energy_normalized"]) for r in rows]
    base = f" over {base_scenario}"
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.plot(g, en, "o-", color="tab:blue", label=f"SMORS in Drake (this sweep{base})")
    ax.plot([1.0], [PAPER_NORMALIZED_AT_100], "r*", ms=14, label="paper: about 70% at 100% gravity")
    ax.axhline(1.0, color="grey", lw=0.8, ls=":")
    ax.set_xlabel("gravity fraction gamma of the jumping reference (0: pure forward flight)")
    ax.set_ylabel("propeller energy / energy at gamma = 0")
    ax.set_title("Energy of jumping versus flying over the same distance (paper, Fig. 4)", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
