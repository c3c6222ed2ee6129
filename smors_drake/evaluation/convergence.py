"""The convergence rule of a run in the plant step (or the contact mesh).

A run is converged at its step h when every metric of ``RULE`` is within its tolerance of the
same run at h/4: peak and RMS position and attitude errors and the forward speed lost per
landing within 5%, the propeller energy within 2%. This module computes on results only; the
runs it judges are ``jobs.convergence``'s (``analysis/step_size_study.py`` over steps and tip
meshes, the tests at the scenarios' default steps).
"""

import numpy as np

from smors_drake.evaluation.metrics import run_metrics

# metric -> tolerance (relative change against the run at h/4, or against the finest mesh)
RULE = {"peak_position_error_m": 0.05, "peak_attitude_error_deg": 0.05, "rms_position_error_m": 0.05,
        "rms_attitude_error_deg": 0.05, "speed_lost_per_landing_mps": 0.05, "propeller_energy_J": 0.02}
REPORTED = ("pcc_residual_max_m", "realtime_factor", "status")


def convergence_metrics(result) -> dict:
    """The rule's metrics of one run (with the chord residual, real-time factor and status, reported only)."""
    return metrics_from(run_metrics(result), result.series)


def metrics_from(metrics: dict, series: dict) -> dict:
    """The rule's metrics from a run's metrics (``run_metrics`` or its metrics.json) and its per-plant-step
    series (``result.series``, or log.npz's ``step_*`` arrays without the prefix).

    RMS errors are over every plant step. The speed lost in a landing is the hub's forward (world x)
    speed at touch-down minus at lift-off, averaged over the run's landings; a contact that begins at
    the run's start or still goes on at its last sample is no landing (its touch-down or lift-off is
    not in the run), and a run without one has 0.
    """
    out = {k: metrics.get(k) for k in ("peak_position_error_m", "peak_attitude_error_deg", "propeller_energy_J",
                                       *REPORTED)}
    out["rms_position_error_m"] = float(np.sqrt(np.mean(series["position_error_m"] ** 2)))
    out["rms_attitude_error_deg"] = float(np.sqrt(np.mean(series["attitude_error_deg"] ** 2)))
    t, vx = series["time_s"], series["hub_velocity_mps"][:, 0]
    ended = [(a, b) for a, b in metrics.get("contact_intervals_s", []) if t[0] + 1e-9 < a and b < t[-1] - 1e-9]
    lost = [float(np.interp(a, t, vx) - np.interp(b, t, vx)) for a, b in ended]
    out["landings"] = len(lost)
    out["speed_lost_per_landing_mps"] = float(np.mean(lost)) if lost else 0.0
    return out


def relative_change(a: dict, b: dict) -> dict:
    """|a - b| / |b| for every metric of the rule."""
    return {k: abs(a[k] - b[k]) / max(abs(b[k]), 1e-12) for k in RULE}


def failures(coarse: dict, fine: dict) -> list[str]:
    """What keeps ``coarse`` from passing the rule against ``fine``: each metric outside its tolerance
    ('name: change% > tolerance%'), a different number of landings (the mean speed lost per landing
    would compare different landings), a status that is not ok."""
    change = relative_change(coarse, fine)
    out = [f"{k}: {100 * change[k]:.1f}% > {100 * tol:g}%" for k, tol in RULE.items() if change[k] > tol]
    if coarse["landings"] != fine["landings"]:
        out.append(f"landings: {coarse['landings']} against {fine['landings']}")
    out += [f"status: {m['status']}" for m in (coarse, fine) if m["status"] != "ok"]
    return out


def passes(coarse: dict, fine: dict) -> bool:
    """Whether ``coarse`` passes the rule against ``fine``."""
    return not failures(coarse, fine)

