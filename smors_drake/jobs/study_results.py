"""A study's table of results and its summary: ``results.csv`` (per point its keys, status and scalar
metrics) and the study's ``metrics.json`` (what ran, how it ended, percentiles over the ok points, the
smallest value of a key that works)."""

import math
from pathlib import Path

import numpy as np

from smors_drake.jobs.engines import Engine
from smors_drake.jobs.points import finished_pairs
from smors_drake.jobs.study_definition import Grid, Study, design_keys, yaml_value
from smors_drake.jobs.worker import Point
from smors_drake.table_io import write_table

# The metrics every results.csv starts with (then every other scalar metric, sorted).
MAIN_METRICS = ("status", "error", "failure_time_s", "sim_time_s", "peak_position_error_m", "peak_attitude_error_deg",
                "peak_position_error_m_contact", "peak_attitude_error_deg_contact", "propeller_energy_J",
                "electrical_energy_J", "distance_travelled_m", "ground_impulse_share", "commands_at_limits_fraction",
                "hub_clearance_min_m", "rotor_clearance_min_m")
SKIPPED_COLUMNS = {"name", "scenario", "arm_model", "controller_kind", "reference_kind", "job", "warnings",
                   "resumed"}


def result_rows(points: list[Point], rows: list[dict]) -> tuple[list[str], list[dict]]:
    """(columns, one row per finished point): name, the point's keys, the main metrics, the other scalars."""
    keys = list(dict.fromkeys(k for p in points for k in getattr(p, "assignment", {})))
    table, others = [], set()
    for p, r in finished_pairs(points, rows):
        row = {"name": p.name}
        for k in keys:
            v = getattr(p, "assignment", {}).get(k)
            row[k] = v if not isinstance(v, list) else yaml_value(v)
        for k, v in r.items():
            if k in SKIPPED_COLUMNS or k in row or isinstance(v, dict):
                continue
            if isinstance(v, list):
                continue
            row[k] = v
            if k not in MAIN_METRICS:
                others.add(k)
        row.setdefault("status", "failed")
        table.append(row)
    columns = ["name", *keys, *MAIN_METRICS, *sorted(others)]
    return columns, table


def write_results_csv(out: Path, columns: list[str], table: list[dict]) -> Path:
    """``results.csv`` (``table_io``): floats in full precision, '' where a point has no value."""
    return write_table(Path(out) / "results.csv", columns, table)


def _floats(table, key) -> np.ndarray:
    return np.array([float(r[key]) for r in table if isinstance(r.get(key), int | float)
                     and not isinstance(r.get(key), bool) and math.isfinite(float(r[key]))])


def smallest_ok(table: list[dict], key: str, keys: list[str]) -> dict:
    """For each combination of the other axes: the smallest value of ``key`` whose point is ok, and the
    statuses along ``key`` ({"key": ..., "groups": [{"others": {...}, "smallest": v or None, "along": [...]}]})."""
    others = [k for k in keys if k != key]
    groups = {}
    for r in table:
        groups.setdefault(tuple(str(r.get(k)) for k in others), []).append(r)
    out = []
    for combo, members in groups.items():
        members = sorted(members, key=lambda r: float(r[key]))
        ok = [float(r[key]) for r in members if r["status"] == "ok"]
        out.append({"others": dict(zip(others, combo, strict=True)), "smallest": min(ok) if ok else None,
                    "along": [[float(r[key]), r["status"], r.get("peak_position_error_m"),
                               r.get("peak_attitude_error_deg")] for r in members]})
    return {"key": key, "groups": out}


def study_metrics(study: Study, points, table, interrupted: bool, wall_s: float, engine: Engine) -> dict:
    """metrics.json of a study: what ran, how it ended, and for each main metric of the ok points its percentiles."""
    statuses = {}
    for r in table:
        statuses[r["status"]] = statuses.get(r["status"], 0) + 1
    ok = [r for r in table if r["status"] == "ok"]
    summary = {}
    for key in ("peak_position_error_m", "peak_attitude_error_deg", "peak_position_error_m_contact",
                "propeller_energy_J", "electrical_energy_J", "ground_impulse_share"):
        v = _floats(ok, key)
        if len(v):
            summary[key] = {"p5": float(np.percentile(v, 5)), "p50": float(np.percentile(v, 50)),
                            "p95": float(np.percentile(v, 95)), "min": float(v.min()), "max": float(v.max())}
    d = study.design
    complete = len(table) == len(points)
    smallest = smallest_ok(table, d.report_smallest_ok, design_keys(study)) if isinstance(d, Grid) and \
        d.report_smallest_ok else None
    return {
        "smallest_ok": smallest,
        "job": "design_study", "study": study.config.name, "scenario": study.config.name,
        "description": study.config.description, "design": type(d).__name__, "keys": design_keys(study),
        "base_scenario": str(study.base), "overrides": list(study.config.overrides),
        "status": "interrupted" if interrupted else ("ok" if complete and "failed" not in statuses else "incomplete"),
        "points": len(points), "points_finished": len(table), "statuses": statuses,
        "success_rate": len(ok) / len(table) if table else None, "ok_summary": summary,
        "wall_time_s": wall_s, "engine": engine.describe(len(points)),
        "points_run_now": engine.points_run,
        "points_wall_time_sum_s": engine.points_wall_s,
        "vehicle_summary": study.base_loaded.params.summary(),
    }
