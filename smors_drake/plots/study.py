"""Figures of a design study (``smors study``): grid responses, Monte Carlo spreads, optimiser convergence.

Every figure reads ``results.csv`` rows (dicts of strings) and marks points that are not ok
apart: they never join a curve or a histogram.
"""

import math
import re
import textwrap

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.lines import Line2D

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


# The marker of a point that is not ok, by its status (the rest: a square)
_NOT_OK = {"lost_tracking": "x", "ground_strike": "v", "diverged": "*", "refused": "s", "failed": "D"}
_STYLES = (("-", "o"), ("--", "s"), (":", "^"), ("-.", "D"))


def primary_axis(rows: list[dict], keys: list[str]) -> str | None:
    """The grid axis a figure puts on x: the numeric key with the most values, the first declared of
    equals (None when no key is numeric)."""
    numeric = [k for k in keys if _numeric_key(rows, k)]
    if not numeric:
        return None
    return max(numeric, key=lambda k: (len({_float(r[k]) for r in rows}), -keys.index(k)))


def _ordered(rows, key) -> list:
    """The values of ``key`` in ``rows``: ascending if numeric, else in the order they first appear."""
    values = list(dict.fromkeys(r.get(key) for r in rows))
    return sorted(values, key=_float) if _numeric_key(rows, key) else values


def _name(key) -> str:
    return key.rsplit(".", 1)[-1]


def _short(value) -> str:
    """A grid value as a label: a list of equal entries as the one entry ("[36.0, 36.0, 36.0]" -> "36.0")."""
    return re.sub(r"\[([^\[\],]+)(?:, \1)+\]", r"\1", str(value))


def grid_figure(rows: list[dict], keys: list[str], path) -> bool:
    """Each response of the ok points against the primary axis (``primary_axis``), one line per combination
    of the other axes: colour (a sequential colormap) over the other axis with the most values, line style
    over the rest. A response no ok point has is left out; with none at all, the figure maps each point's
    status instead. Not-ok points are marked on a strip at the top. False when no axis is numeric."""
    axis = primary_axis(rows, keys)
    if axis is None:
        return False
    others = [k for k in keys if k != axis]
    colour_key = max(others, key=lambda k: (len(_ordered(rows, k)), -others.index(k))) if others else None
    style_keys = [k for k in others if k != colour_key]
    colour_values = _ordered(rows, colour_key) if colour_key else [None]
    shades = plt.get_cmap("viridis")(np.linspace(0.0, 0.85, len(colour_values)) if len(colour_values) > 1
                                     else [0.35])
    style_values = list(dict.fromkeys(tuple(r.get(k) for k in style_keys) for r in rows))
    style_values.sort(key=lambda v: [_float(x) if _numeric_key(rows, k) else _ordered(rows, k).index(x)
                                     for k, x in zip(style_keys, v, strict=True)])

    def look(r) -> dict:
        c = colour_values.index(r.get(colour_key)) if colour_key else 0
        ls, marker = _STYLES[style_values.index(tuple(r.get(k) for k in style_keys)) % len(_STYLES)]
        return {"color": shades[c], "ls": ls, "marker": marker}

    groups = {}
    for r in rows:
        groups.setdefault(tuple(r.get(k) for k in others), []).append(r)
    ok = [r for r in rows if r["status"] == "ok"]
    bad = [r for r in rows if r["status"] != "ok"]
    panels = [(m, label) for m, label in RESPONSES if any(math.isfinite(_float(r.get(m))) for r in ok)]
    fig, axes = plt.subplots(1, max(1, len(panels)), figsize=(4.0 * len(panels) + 3.6 if panels else 9.0,
                                                              3.8 if panels else 1.2 + 0.45 * len(groups)),
                             constrained_layout=True, squeeze=False)
    axes = axes[0]
    if panels:
        for ax, (metric, label) in zip(axes, panels, strict=True):
            for members in groups.values():
                members = sorted((r for r in members if r["status"] == "ok"), key=lambda r: _float(r[axis]))
                if members:
                    ax.plot([_float(r[axis]) for r in members], [_float(r.get(metric)) for r in members],
                            ms=5, lw=1.4, **look(members[0]))
            for status in sorted({r["status"] for r in bad}):  # their metrics stop where they failed
                ax.plot([_float(r[axis]) for r in bad if r["status"] == status],
                        [0.955] * sum(r["status"] == status for r in bad), _NOT_OK.get(status, "s"), color="#b00",
                        ms=7, mfc="none" if status != "lost_tracking" else "#b00",
                        transform=ax.get_xaxis_transform())
            ax.set_ymargin(0.16)  # room for the not-ok strip inside the top of the axes
            ax.set_ylabel(label)
        title = f"Grid: the responses of the ok points along {_name(axis)}"
    else:  # nothing ok: where each point stopped, one row per combination of the other axes
        ax = axes[0]
        series = sorted(groups, key=lambda g: (colour_values.index(g[others.index(colour_key)]) if colour_key
                                               else 0, style_values.index(tuple(g[others.index(k)]
                                                                                for k in style_keys))))
        for y, group in enumerate(series):
            for r in groups[group]:
                ax.plot(_float(r[axis]), y, _NOT_OK.get(r["status"], "s"), ms=9, color="#b00", mew=1.6,
                        mfc="none" if r["status"] != "lost_tracking" else "#b00")
        ax.set_yticks(range(len(series)), ["\n".join(f"{_name(k)} = {_short(v)}" for k, v in
                                                      zip(others, g, strict=True)) for g in series], fontsize=7)
        ax.set_ylim(len(series) - 0.5, -0.5)
        ax.set_title("no point ok, so no response to plot: how each point ended", fontsize=9)
        title = f"Grid: {len(bad)} of {len(rows)} points not ok, along {_name(axis)}"
    for ax in axes:
        ax.set_xlabel(axis)
        ax.set_xmargin(0.08)
        ax.grid(alpha=0.3)
    handles = []
    if panels:
        for value, shade in zip(colour_values, shades, strict=True):
            if colour_key:
                handles.append(Line2D([], [], color=shade, lw=2.5, label=f"{_name(colour_key)} = {_short(value)}"))
        for value in style_values:
            if style_keys:
                ls, marker = _STYLES[style_values.index(value) % len(_STYLES)]
                label = ", ".join(f"{_name(k)} = {_short(v)}" for k, v in zip(style_keys, value, strict=True))
                handles.append(Line2D([], [], color="0.3", ls=ls, marker=marker, ms=5, label=label))
    for status in sorted({r["status"] for r in bad}):
        handles.append(Line2D([], [], ls="none", marker=_NOT_OK.get(status, "s"), color="#b00", ms=7,
                              mfc="none" if status != "lost_tracking" else "#b00",
                              label=f"not ok: {status.replace('_', ' ')}" + (" (strip at the top)" if panels
                                                                              else "")))
    if handles:  # beside the panels: inside, 15 entries hid the first panel and its y label
        fig.legend(handles=handles, loc="outside right upper", fontsize=8, frameon=False, handlelength=2.2)
    fig.suptitle(title + " (the axis with the most values)", fontsize=9)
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
    title = f"Sensitivity: {label} of every ok point against each sampled key (red x on top: not ok)"
    fig.suptitle("\n".join(textwrap.wrap(title, width=int(14 * 3.6 * cols))), fontsize=9)  # ~14 chars per inch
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
