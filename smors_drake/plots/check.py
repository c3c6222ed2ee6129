"""Layout checks of a finished figure, measured with matplotlib's own extents (issue #26).

``figure_problems(fig)`` lists, in words, every text or legend whose window extent leaves the
figure, every legend over a title, an axis label or tick labels, and every legend that hides
more than a small share of its axes' data (or of one of its lines). ``save_figure``,
the one function every figure of the package is written by, runs it when ``STRICT`` is set (the
tests set it; a problem is then a ``FigureDefect``) or ``SMORS_CHECK_FIGURES=1`` (a problem is
logged); a plain run skips it, since it costs a second draw (see ``save_figure``).
"""

import logging

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.collections import PathCollection
from matplotlib.legend import Legend

STRICT = False  # True: save_figure raises FigureDefect instead of logging (tests/test_figures.py)
MAX_COVERED = 0.05  # a legend may hide at most this share of its axes' plotted data
MAX_COVERED_LINE = 0.10  # and at most this share of any one line (a desired line under its own legend)
_TOLERANCE_PX = 1.0  # anti-aliasing: an extent may poke out of the figure by one pixel
_STEP_PX = 2.0  # a drawn line is sampled every 2 px, so a long straight segment counts by its length

log = logging.getLogger(__name__)


class FigureDefect(RuntimeError):
    """A figure whose text leaves it or whose legend covers its data."""


def _outside(bbox, fig_bbox) -> bool:
    return (bbox.x0 < fig_bbox.x0 - _TOLERANCE_PX or bbox.y0 < fig_bbox.y0 - _TOLERANCE_PX
            or bbox.x1 > fig_bbox.x1 + _TOLERANCE_PX or bbox.y1 > fig_bbox.y1 + _TOLERANCE_PX)


def _texts(fig):
    """(what, window extent) of every drawn text: titles, axis labels with their tick labels, free
    texts and legends, of the figure and each of its axes."""
    for text in fig.texts:
        yield f"figure text {text.get_text()!r}", text
    for legend in fig.legends:
        yield "figure legend", legend
    for i, ax in enumerate(fig.axes):
        name = f"axes {i} ({ax.get_title() or ax.get_ylabel() or ax.get_label()!s})"
        yield f"{name} title {ax.title.get_text()!r}", ax.title
        for which, axis in (("x", ax.xaxis), ("y", ax.yaxis)):
            yield f"{name} {which} axis (tick labels, label {axis.label.get_text()!r})", axis
        for text in ax.texts:
            yield f"{name} text {text.get_text()!r}", text
        if ax.get_legend() is not None:
            yield f"{name} legend", ax.get_legend()


def _densified(xy: np.ndarray) -> np.ndarray:
    """The points of a polyline every ``_STEP_PX`` along each finite segment (a NaN breaks the line)."""
    a, b = xy[:-1], xy[1:]
    ok = np.all(np.isfinite(a), axis=1) & np.all(np.isfinite(b), axis=1)
    a, b = a[ok], b[ok]
    if not len(a):
        return xy
    n = np.maximum(1, np.ceil(np.linalg.norm(b - a, axis=1) / _STEP_PX)).astype(int)
    seg = np.repeat(np.arange(len(a)), n)
    frac = (np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n)) / np.repeat(n, n)
    return np.vstack([a[seg] + (b[seg] - a[seg]) * frac[:, None], b[-1:]])


def _inside(xy: np.ndarray, box) -> np.ndarray:
    return (np.all(np.isfinite(xy), axis=1) & (xy[:, 0] >= box.x0) & (xy[:, 0] <= box.x1)
            & (xy[:, 1] >= box.y0) & (xy[:, 1] <= box.y1))


def _drawn_points(ax) -> list[tuple[str, np.ndarray]]:
    """(label, display coordinates N x 2) of the data an axes draws, inside the axes: its lines (sampled
    along each drawn segment; marker-only lines by their markers) and its scatter offsets."""
    parts = []
    for line in ax.lines:
        if not line.get_visible() or not len(line.get_xydata()):
            continue
        xy = line.get_transform().transform(np.asarray(line.get_xydata(), float))
        drawn = line.get_linestyle() not in ("None", "none", " ", "") and len(xy) > 1
        parts.append((line.get_label(), _densified(xy) if drawn else xy))
    for coll in ax.collections:
        if isinstance(coll, PathCollection) and coll.get_visible() and len(coll.get_offsets()):
            xy = coll.get_offset_transform().transform(np.asarray(coll.get_offsets(), float))
            parts.append((coll.get_label(), xy))
    box = ax.get_window_extent()
    return [(label, xy[_inside(xy, box)]) for label, xy in parts]


def _covered(ax, box) -> tuple[float, str, float]:
    """(share of all of ``ax``'s drawn data inside ``box``, the line most covered, its share)."""
    parts = [(label, xy) for label, xy in _drawn_points(ax) if len(xy)]
    if not parts:
        return 0.0, "", 0.0
    under = [(label, _inside(xy, box)) for label, xy in parts]
    worst = max(under, key=lambda u: u[1].mean())
    return float(np.concatenate([u for _, u in under]).mean()), worst[0], float(worst[1].mean())


def covered_fraction(ax, legend: Legend) -> float:
    """The share of ``ax``'s drawn data (line length, scatter points) inside ``legend``'s window extent;
    call after ``fig.canvas.draw()``."""
    return _covered(ax, legend.get_window_extent())[0]


def figure_problems(fig, max_covered: float = MAX_COVERED) -> list[str]:
    """Each layout defect of ``fig`` in words (empty: none): a text, axis or legend whose window extent
    leaves the figure; a legend over a title, an axis label or tick labels; a legend over more than
    ``max_covered`` of its axes' drawn data or ``MAX_COVERED_LINE`` of one line (a figure legend is held
    against every axes)."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    fig_bbox = fig.bbox
    problems = []
    for what, artist in _texts(fig):
        if not artist.get_visible() or (hasattr(artist, "get_text") and not artist.get_text()):
            continue
        bbox = (artist.get_tightbbox(renderer) if not hasattr(artist, "get_text")
                else artist.get_window_extent(renderer))
        if bbox is not None and bbox.width > 0 and _outside(bbox, fig_bbox):
            problems.append(f"{what} leaves the figure: extent {_fmt(bbox)} px, figure {_fmt(fig_bbox)} px")
    legends = [(f"axes {i} legend", ax.get_legend()) for i, ax in enumerate(fig.axes) if ax.get_legend()]
    legends += [("figure legend", legend) for legend in fig.legends]
    labels = [(what, artist) for what, artist in _texts(fig) if not isinstance(artist, Legend)]
    for name, legend in legends:
        if not legend.get_visible():
            continue
        box = legend.get_window_extent(renderer)
        for what, artist in labels:  # axis labels with their tick labels, titles, free texts
            if artist.get_visible() and (not hasattr(artist, "get_text") or artist.get_text()):
                other = artist.get_tightbbox(renderer)
                if other is not None and other.width > 0 and box.overlaps(other):
                    problems.append(f"{name} covers the {what}")
        for i, ax in enumerate(fig.axes):
            if legend.axes is not None and legend.axes is not ax:
                continue  # an axes legend against its own axes' data; a figure legend against every axes
            share, line, line_share = _covered(ax, box)
            if share > max_covered or line_share > MAX_COVERED_LINE:
                problems.append(f"{name} covers {100 * share:.0f}% of the data of axes {i} "
                                f"({ax.get_title() or ax.get_ylabel()!s}) and {100 * line_share:.0f}% of its "
                                f"line {line!r} (allowed {100 * max_covered:.0f}% and "
                                f"{100 * MAX_COVERED_LINE:.0f}%)")
    return problems


def _fmt(bbox) -> str:
    return f"[{bbox.x0:.0f}, {bbox.y0:.0f}, {bbox.x1:.0f}, {bbox.y1:.0f}]"


def save_figure(fig, *paths, dpi: int = 110) -> list:
    """Write ``fig`` to each path and close it; the paths written. With ``STRICT`` (the tests) or the
    environment's ``SMORS_CHECK_FIGURES=1`` it is checked first (``figure_problems``). Measured, the check
    is a second draw and costs ~1.4 s for the jump's seven-panel figure (a 1 s jump's run directory took
    7.9 s with it and 5.9 s without), so a run does not pay it: ``tests/test_figures.py`` runs every
    plotting function strict, on data like a run's."""
    import os

    if not (STRICT or os.environ.get("SMORS_CHECK_FIGURES") == "1"):
        for path in paths:
            fig.savefig(path, dpi=dpi)
        plt.close(fig)
        return list(paths)
    problems = figure_problems(fig)
    if problems:
        message = f"figure {paths[0]}: " + "; ".join(problems)
        if STRICT:
            plt.close(fig)
            raise FigureDefect(message)
        log.warning("%s", message)
    for path in paths:
        fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return list(paths)
