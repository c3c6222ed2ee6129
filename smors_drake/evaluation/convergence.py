"""The convergence rule of a run in the plant step (or the contact mesh).

A run is converged at its step h when every metric of ``RULE`` is within its tolerance of the
same run at h/4: peak and RMS position and attitude errors and the forward speed lost per
landing within 5%, the propeller energy within 2%. ``analysis/step_size_study.py`` applies it
over steps and tip meshes; the tests apply it to the scenarios' default steps.
"""

import numpy as np

from smors_drake.evaluation.metrics import run_metrics

# metric -> tolerance (relative change against the run at h/4, or against the finest mesh)
RULE = {"peak_position_error_m": 0.05, "peak_attitude_error_deg": 0.05, "rms_position_error_m": 0.05,
        "rms_attitude_error_deg": 0.05, "speed_lost_per_landing_mps": 0.05, "propeller_energy_J": 0.02}
REPORTED = ("pcc_residual_max_m", "realtime_factor", "status")


def convergence_metrics(result) -> dict:
    """The rule's metrics of one run (with the chord residual, real-time factor and status, reported only).

    RMS errors are over every plant step; the speed lost in a landing is the hub's forward (world x)
    speed at touch-down minus at lift-off, averaged over the run's landings (0 without one).
    """
    m = run_metrics(result)
    s = result.series
    out = {k: m[k] for k in ("peak_position_error_m", "peak_attitude_error_deg", "propeller_energy_J", *REPORTED)}
    out["rms_position_error_m"] = float(np.sqrt(np.mean(s["position_error_m"] ** 2)))
    out["rms_attitude_error_deg"] = float(np.sqrt(np.mean(s["attitude_error_deg"] ** 2)))
    t, vx = s["time_s"], s["hub_velocity_mps"][:, 0]
    lost = [float(np.interp(a, t, vx) - np.interp(b, t, vx)) for a, b in m.get("contact_intervals_s", [])]
    out["landings"] = len(lost)
    out["speed_lost_per_landing_mps"] = float(np.mean(lost)) if lost else 0.0
    return out


def relative_change(a: dict, b: dict) -> dict:
    """|a - b| / |b| for every metric of the rule."""
    return {k: abs(a[k] - b[k]) / max(abs(b[k]), 1e-12) for k in RULE}


def passes(change: dict) -> bool:
    """Whether every relative change is within the rule's tolerance."""
    return all(change[k] <= tol for k, tol in RULE.items())


def failures(change: dict) -> list[str]:
    """The metrics outside the rule, as 'name: change% > tolerance%'."""
    return [f"{k}: {100 * change[k]:.1f}% > {100 * tol:g}%" for k, tol in RULE.items() if change[k] > tol]
