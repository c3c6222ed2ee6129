"""Metrics of a passive-plant run, computed from the logged plant state."""

import numpy as np

from smors_drake import pcc
from smors_drake.model.plant import SmorsPlantHandles


def segment_series(handles: SmorsPlantHandles, states: np.ndarray) -> dict:
    """Per-segment time series from logged plant states (N x nx).

    Returns a dict with arrays of shape (N, 6): ``curvature`` q = theta_1 + theta_4,
    ``chord_residual`` max(|d_2 - d*|, |d_3 - d*|) with d* = (L/2) sinc(q/2),
    and ``coupler_residual`` |theta_1 - theta_4|.
    """
    curv, chord, coupler = [], [], []
    for s in handles.segments:
        th1, d2, d3, th4 = (states[:, k] for k in s.q_indices)
        q = th1 + th4
        d_star = pcc.chord_half_length(0.5 * q, s.length_m)
        curv.append(q)
        chord.append(np.maximum(np.abs(d2 - d_star), np.abs(d3 - d_star)))
        coupler.append(np.abs(th1 - th4))
    return {
        "curvature": np.column_stack(curv),
        "chord_residual": np.column_stack(chord),
        "coupler_residual": np.column_stack(coupler),
    }


def hub_position(handles: SmorsPlantHandles, states: np.ndarray) -> np.ndarray:
    fq = handles.floating_joint.position_start()
    return states[:, fq + 4 : fq + 7]


def passive_metrics(result) -> dict:
    """metrics.json content of a passive (drop) run."""
    handles = result.built.handles
    t, x = result.times, result.states
    p = hub_position(handles, x)
    m = {
        "scenario": result.loaded.scenario.name,
        "status": result.status,
        "error": result.error,
        "arm_model": handles.arm_model,
        "sim_time_s": result.sim_time_s,
        "time_step_s": result.built.time_step_s,
        "wall_time_s": result.wall_time_s,
        "realtime_factor": result.realtime_factor,
        "hub_height_final_m": float(p[-1, 2]),
        "hub_height_min_m": float(p[:, 2].min()),
    }
    last = t >= t[-1] - 0.5
    m["hub_height_range_last_0p5s_m"] = float(np.ptp(p[last, 2]))
    if handles.is_soft:
        seg = segment_series(handles, x)
        m["pcc_residual_max_m"] = float(seg["chord_residual"].max())
        m["coupler_residual_max_rad"] = float(seg["coupler_residual"].max())
        m["curvature_final_rad"] = seg["curvature"][-1].tolist()
    else:
        m["pcc_residual_max_m"] = 0.0
        m["coupler_residual_max_rad"] = 0.0
    return m
