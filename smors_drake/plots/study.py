"""Figures of a design study (``smors study``): grid responses, Monte Carlo spreads, optimiser convergence.

Every figure reads ``results.csv`` rows (dicts of strings) and marks points that are not ok
apart: they never join a curve or a histogram.
"""

import math

import matplotlib.pyplot as plt
import numpy as np

from smors_drake.plots.check import save_figure

RESPONSES = (("peak_position_error_m", "peak |e_p| [m]"), ("peak_attitude_error_deg", "peak e_R [deg]"),
             ("propeller_energy_J", "rotor energy [J]"))


def _float(value) -> float:
    try:
        return float(value)
    except (TypeError, ValueError):
        return math.nan


def _numeric_key(rows, key) -> bool:
    return all(math.isfinite(_float(r.get(key))) for r in rows)


def grid_figure(rows: list[dict], keys: list[str], path) -> bool:
    """Each response against the first numeric axis, one line per combination of the other axes;
    not-ok points as red crosses at their value. False when no axis is numeric."""
    axis = next((k for k in keys if _numeric_key(rows, k)), None)
    if axis is None:
        return False
    others = [k for k in keys if k != axis]
    groups = {}
    for r in rows:
        groups.setdefault(tuple(r.get(k) for k in others), []).append(r)
    fig, axes = plt.subplots(1, len(RESPONSES), figsize=(4.2 * len(RESPONSES), 3.6), constrained_layout=True)
    bad = [r for r in rows if r["status"] != "ok"]
    for ax, (metric, label) in zip(axes, RESPONSES, strict=True):
        for group, members in groups.items():
            members = sorted(members, key=lambda r: _float(r[axis]))
            ok = [r for r in members if r["status"] == "ok"]
            name = ", ".join(f"{k.rsplit('.', 1)[-1]}={v}" for k, v in zip(others, group, strict=True)) or None
            ax.plot([_float(r[axis]) for r in ok], [_float(r.get(metric)) for r in ok], "o-", label=name)
        if bad:  # on a strip at the top: their metrics (if any) stop where they failed
            ax.plot([_float(r[axis]) for r in bad], [1.02] * len(bad), "x", color="#b00", markersize=9,
                    transform=ax.get_xaxis_transform(), clip_on=False, label="not ok (" + ", ".join(
                        sorted({r["status"] for r in bad})) + ")")
        ax.set_xlabel(axis)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    if any(ax.get_legend_handles_labels()[0] for ax in axes):
        axes[0].legend(fontsize=7)
    fig.suptitle("Grid: the responses of the ok points along the first numeric axis (red x: not ok, stopped "
                 "where it failed)", fontsize=9)
    save_figure(fig, path)
    return True


def monte_carlo_figure(rows: list[dict], path) -> None:
    """Histograms of the responses over the ok points, with their 5/50/95 percentiles."""
    ok = [r for r in rows if r["status"] == "ok"]
    fig, axes = plt.subplots(1, len(RESPONSES), figsize=(4.2 * len(RESPONSES), 3.4), constrained_layout=True)
    for ax, (metric, label) in zip(axes, RESPONSES, strict=True):
        v = np.array([_float(r.get(metric)) for r in ok])
        v = v[np.isfinite(v)]
        if len(v):
            ax.hist(v, bins=min(30, max(5, len(v) // 3)), color="#4878cf", alpha=0.8)
            for q, style in ((5, ":"), (50, "-"), (95, ":")):
                ax.axvline(np.percentile(v, q), color="k", linestyle=style, linewidth=1)
        ax.set_xlabel(label)
        ax.set_ylabel("ok points")
        ax.grid(alpha=0.3)
    fig.suptitle(f"Monte Carlo: {len(ok)} of {len(rows)} points ok; lines at the 5th, 50th and 95th percentiles",
                 fontsize=9)
    save_figure(fig, path)


def sensitivity_figure(rows: list[dict], keys: list[str], path, metric="peak_position_error_m",
                       label="peak |e_p| [m]") -> bool:
    """Each sampled (scalar) key against a response: ok points blue, not-ok red at the top strip."""
    keys = [k for k in keys if _numeric_key(rows, k)]
    if not keys:
        return False
    n = len(keys)
    cols = min(n, 4)
    fig, axes = plt.subplots(math.ceil(n / cols), cols, figsize=(3.6 * cols, 3.0 * math.ceil(n / cols)),
                             constrained_layout=True, squeeze=False)
    ok = [r for r in rows if r["status"] == "ok"]
    bad = [r for r in rows if r["status"] != "ok"]
    top = max([_float(r.get(metric)) for r in ok if math.isfinite(_float(r.get(metric)))] or [1.0]) * 1.1
    for ax, key in zip(axes.flat, keys, strict=False):
        ax.plot([_float(r[key]) for r in ok], [_float(r.get(metric)) for r in ok], ".", color="#4878cf")
        if bad:
            ax.plot([_float(r[key]) for r in bad], [top] * len(bad), "x", color="#b00")
        ax.set_xlabel(key, fontsize=8)
        ax.set_ylabel(label, fontsize=8)
        ax.grid(alpha=0.3)
    for ax in list(axes.flat)[n:]:
        ax.axis("off")
    fig.suptitle(f"Sensitivity: {label} of every ok point against each sampled key (red x on top: not ok)",
                 fontsize=9)
    save_figure(fig, path)
    return True


def convergence_figure(convergence: list[dict], base_objective, objective: str, path) -> None:
    """The optimiser's best-so-far and per-generation best and median of the feasible designs."""
    fig, ax = plt.subplots(figsize=(6.4, 3.8), constrained_layout=True)
    evals = [c["evaluations"] for c in convergence]
    for key, style, label in (("best_so_far", "-", "best so far"), ("best", "o", "generation best"),
                              ("median", ".", "generation median")):
        ys = [c[key] if c[key] is not None else math.nan for c in convergence]
        ax.plot(evals, ys, style, label=label)
    if base_objective is not None:
        ax.axhline(base_objective, color="k", linestyle="--", linewidth=1, label="base design")
    ax.set_xlabel("evaluations")
    ax.set_ylabel(f"{objective} (feasible designs)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("CMA-ES convergence (infeasible designs are left out)", fontsize=9)
    save_figure(fig, path)


def pareto_figure(rows: list[dict], metrics: dict, path) -> bool:
    """The first Pareto metric against the second over every ok design (coloured by the third, if any), the
    feasible ones (constraints met) in colour, the others grey, the front ringed; False if nothing to draw."""
    opt = metrics["optimization"]
    names = opt["pareto"]
    front = {f["name"] for f in metrics.get("pareto_front") or []}

    def feasible(r) -> bool:
        for c in opt["constraints"]:
            v = _float(r.get(c["metric"]))
            if not (math.isfinite(v) and c["min"] <= v <= c["max"]):
                return False
        return True

    ok = [r for r in rows if r.get("status") == "ok" and all(math.isfinite(_float(r.get(n))) for n in names[:2])]
    if not ok:
        return False
    fig, ax = plt.subplots(figsize=(6.4, 4.2), constrained_layout=True)
    grey = [r for r in ok if not feasible(r)]
    good = [r for r in ok if feasible(r)]
    if grey:
        ax.plot([_float(r[names[0]]) for r in grey], [_float(r[names[1]]) for r in grey], ".", color="0.75",
                label="ok, a constraint missed")
    if good:
        x = [_float(r[names[0]]) for r in good]
        y = [_float(r[names[1]]) for r in good]
        if len(names) > 2:
            c = [_float(r.get(names[2])) for r in good]
            sc = ax.scatter(x, y, c=c, s=14, cmap="viridis", label="feasible")
            fig.colorbar(sc, ax=ax, label=names[2])
        else:
            ax.plot(x, y, "o", ms=4, label="feasible")
        on = [r for r in good if r["name"] in front]
        ax.plot([_float(r[names[0]]) for r in on], [_float(r[names[1]]) for r in on], "o", ms=9, mfc="none",
                mec="crimson", label=f"Pareto front ({len(on)})")
    ax.set_xlabel(names[0])
    ax.set_ylabel(names[1])
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    ax.set_title(f"{len(ok)} ok designs of {len(rows)}", fontsize=9)
    save_figure(fig, path)
    return True
