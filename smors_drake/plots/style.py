"""Small layout habits shared by the figures: legends outside the data, plain tick numbers."""

from matplotlib.ticker import ScalarFormatter


def legend_above(ax, ncol: int | None = None, fontsize: float = 8, **kw):
    """``ax``'s legend in one row (or ``ncol`` columns) just above its top-right corner, outside the
    data; the caller's layout engine (constrained or tight) makes room for it."""
    handles, labels = ax.get_legend_handles_labels()
    if not handles:
        return None
    return ax.legend(loc="lower right", bbox_to_anchor=(1.0, 1.0), ncol=ncol or len(handles), fontsize=fontsize,
                     frameon=False, borderaxespad=0.2, handlelength=1.8, columnspacing=1.2, **kw)


def plain_numbers(ax, axis: str = "y") -> None:
    """Tick labels as the values themselves: no '1e-5+1' offset that turns 1 m +- 78 um into 0-8."""
    for a in ((ax.xaxis, ax.yaxis) if axis == "both" else (ax.xaxis,) if axis == "x" else (ax.yaxis,)):
        formatter = ScalarFormatter(useOffset=False)
        formatter.set_scientific(False)
        a.set_major_formatter(formatter)
