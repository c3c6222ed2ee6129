"""Figures of simulation results (matplotlib, Agg backend)."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from smors_drake.analysis.metrics import hub_position, segment_series  # noqa: E402
from smors_drake.model.reduced import ARM_COORDINATE_NAMES  # noqa: E402


def passive_run_figure(result, path) -> None:
    """Hub height, segment curvatures and PCC residuals against time."""
    handles = result.built.handles
    t, x = result.times, result.states
    p = hub_position(handles, x)
    n = 3 if handles.is_soft else 1
    fig, axes = plt.subplots(n, 1, figsize=(8, 2.6 * n), sharex=True, squeeze=False)
    axes = axes[:, 0]
    axes[0].plot(t, p[:, 2], color="k")
    axes[0].set_ylabel("hub height z [m]")
    axes[0].set_title(f"{result.loaded.scenario.name}: {result.loaded.scenario.description}", fontsize=9)
    if handles.is_soft:
        seg = segment_series(handles, x)
        for k, name in enumerate(ARM_COORDINATE_NAMES):
            axes[1].plot(t, seg["curvature"][:, k], label=name, ls="-" if k % 2 == 0 else "--")
        axes[1].set_ylabel("curvature q [rad]")
        axes[1].legend(ncol=3, fontsize=7)
        axes[2].semilogy(t, np.maximum(seg["chord_residual"].max(axis=1), 1e-12), label="max |d - d*| [m]")
        axes[2].semilogy(
            t, np.maximum(seg["coupler_residual"].max(axis=1), 1e-12), label="max |theta1 - theta4| [rad]"
        )
        axes[2].set_ylabel("PCC residual")
        axes[2].legend(fontsize=7)
    axes[-1].set_xlabel("time [s]")
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
