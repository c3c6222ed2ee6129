"""Energy of jumping versus flying: the paper's Fig. 4 as a parallel, resumable sweep.

Each gravity fraction gamma is one run of the jump scenario (same forward speed
and duration, so the same forward distance), in its own process and its own
run directory (``DIR/points/gamma_0.300`` for gamma = 0.3). A point is done when its
``done.json`` exists, written atomically after everything else; a rerun computes only the
missing points; a failed point is reported with its error and loses no other.
Every point is a deterministic, independent simulation, so the results do not
depend on the number of workers.
"""

import csv
import dataclasses
import json
import os
import sys
import time
import traceback
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

from smors_drake.reports.sweep import PAPER_NORMALIZED_AT_100
from smors_drake.yaml_io import ParameterError, load_typed

# "fork" after importing the heavy modules here: the workers inherit pydrake, matplotlib and
# the compiled controller (~2.3 s of imports per process, as long as a short point) instead
# of importing them again.
# The parent has built no Drake system and started no threads when it forks.
_START_METHOD = "fork"


@dataclasses.dataclass
class EnergySweepConfig:
    """An energy sweep over the gravity fraction of the jump's reference."""

    name: str = "energy_sweep"
    base_scenario: str = "jump.yaml"  # relative to this file
    gravity_fractions: list[float] = dataclasses.field(default_factory=lambda: [k / 10 for k in range(11)])
    forward_distance_m: float = 10.0  # the same for every point: duration = distance / forward speed
    write_replays: bool = False  # Meshcat replays per point (2.5 MB each)


def load_sweep(path) -> tuple[EnergySweepConfig, Path]:
    """(config, base scenario path) of a sweep file, checked; errors name the file and key."""
    path = Path(path)
    cfg = load_typed(path, EnergySweepConfig)
    errors = []
    if not cfg.gravity_fractions or not all(0.0 <= g <= 1.0 for g in cfg.gravity_fractions):
        errors.append(f"{path}: key 'gravity_fractions' = {cfg.gravity_fractions!r} is out of range; allowed: "
                      "a non-empty list of values in [0, 1]")
    if 0.0 not in cfg.gravity_fractions:
        errors.append(f"{path}: key 'gravity_fractions' must contain 0.0 (the energies are normalised to it)")
    if not (0 < cfg.forward_distance_m <= 100):
        errors.append(f"{path}: key 'forward_distance_m' = {cfg.forward_distance_m!r} is out of range; "
                      "allowed: 0 < d <= 100 m")
    base = path.parent / cfg.base_scenario
    if not base.is_file():
        errors.append(f"{path}: key 'base_scenario' = {cfg.base_scenario!r}: file {base} not found")
    if errors:
        raise ParameterError("\n".join(errors))
    return cfg, base


def point_dir(out: Path, gamma: float) -> Path:
    """The run directory of the point at gravity fraction ``gamma``."""
    return out / "points" / f"gamma_{gamma:.3f}"


def _point_loaded(base: Path, gamma: float, distance: float):
    from smors_drake.scenario import load_scenario

    loaded = load_scenario(base)
    ball = loaded.scenario.reference
    if not hasattr(ball, "gravity_fraction"):
        raise ParameterError(f"{base}: the energy sweep needs a !BouncingBall reference")
    if ball.forward_speed_mps <= 0:
        raise ParameterError(f"{base}: the energy sweep needs reference.forward_speed_mps > 0")
    loaded.scenario.duration_s = distance / ball.forward_speed_mps
    ball.gravity_fraction = gamma
    loaded.scenario.name = f"jump_gamma_{gamma:.3f}"
    return loaded


def run_point(base: str, gamma: float, distance: float, out: str, replay: bool) -> dict:
    """One sweep point in this process: the jump at gamma into its run directory."""
    from smors_drake.jobs.simulate import simulate_to_dir

    target = point_dir(Path(out), gamma)
    start = time.perf_counter()
    try:
        loaded = _point_loaded(Path(base), gamma, distance)
        text = Path(base).read_text() + (f"\n# energy sweep point: reference.gravity_fraction = "
                                         f"{gamma}, duration_s = {loaded.scenario.duration_s}\n")
        metrics = simulate_to_dir(loaded, target, overwrite=True, replay=replay, scenario_text=text, console=False)
        row = _row(gamma, metrics, time.perf_counter() - start)
        if row["status"] == "ok":  # the completion marker, last and atomic (rename)
            tmp = target / "done.json.tmp"
            tmp.write_text(json.dumps(row, sort_keys=True))
            tmp.replace(target / "done.json")
        return row
    except Exception as e:  # a failed point is reported, the sweep goes on
        target.mkdir(parents=True, exist_ok=True)
        (target / "error.txt").write_text(traceback.format_exc())
        return {"gravity_fraction": gamma, "status": "failed", "error": f"{type(e).__name__}: {e}",
                "wall_time_s": time.perf_counter() - start}


def _finished(out: Path, gamma: float) -> dict | None:
    done = point_dir(out, gamma) / "done.json"
    return json.loads(done.read_text()) if done.is_file() else None


def _row(gamma: float, m: dict, wall_time_s: float) -> dict:
    """One CSV row of a finished point from its metrics."""
    return {"gravity_fraction": gamma, "status": m["status"], "error": m.get("error", ""),
            "energy_J": m["propeller_energy_J"], "duration_s": m["sim_time_s"],
            "peak_position_error_m": m["peak_position_error_m"],
            "peak_attitude_error_deg": m["peak_attitude_error_deg"],
            "n_contacts": len(m["contact_intervals_s"]), "wall_time_s": wall_time_s}


def run_energy_sweep(sweep_file, out, workers: int | None = None, progress=None) -> list[dict]:
    """Run (or resume) the sweep; returns one row per gravity fraction, sorted."""
    progress = progress or sys.stderr
    cfg, base = load_sweep(sweep_file)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "sweep.yaml").write_text(Path(sweep_file).read_text())
    workers = workers or os.cpu_count() or 1
    rows, todo = {}, []
    for g in sorted(set(cfg.gravity_fractions)):
        done = _finished(out, g)
        if done is not None and done["status"] == "ok":
            rows[g] = done | {"resumed": True}
        else:
            todo.append(g)
    n = len(cfg.gravity_fractions)
    print(f"energy sweep: {len(rows)} of {n} points already done, {len(todo)} to run on {workers} worker(s)",
          file=progress)
    if todo:
        import multiprocessing

        import smors_drake.jobs.simulate  # noqa: F401  (imported once, inherited by the workers)
        import smors_drake.plots.jump  # noqa: F401
        import smors_drake.plots.run  # noqa: F401
        from smors_drake.control import compiled_law

        compiled_law.warm_up()  # the compiled controller too (numba import and cache load, ~1 s per process)

        with ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context(_START_METHOD)) as pool:
            # Longest first (more gravity, more contact, more solver work): balances the workers.
            futures = {pool.submit(run_point, str(base), g, cfg.forward_distance_m, str(out), cfg.write_replays): g
                       for g in sorted(todo, reverse=True)}
            for fut in as_completed(futures):
                row = fut.result()
                rows[row["gravity_fraction"]] = row
                bar = "#" * int(30 * (len(rows)) / n)
                print(f"[{bar:<30}] {len(rows)}/{n}  gamma = {row['gravity_fraction']:.2f}  {row['status']}"
                      f"  ({row['wall_time_s']:.1f} s){'  ' + row['error'] if row['status'] != 'ok' else ''}",
                      file=progress)
    ordered = [rows[g] for g in sorted(rows)]
    write_energy_csv(out, ordered)
    return ordered


def write_energy_csv(out: Path, rows: list[dict]) -> None:
    """``energy.csv``: one row per point (energies normalised to gamma = 0)."""
    ref = next((r for r in rows if r["gravity_fraction"] == 0.0 and r["status"] == "ok"), None)
    fields = ["gravity_fraction", "energy_J", "energy_normalized", "status", "duration_s", "peak_position_error_m",
              "peak_attitude_error_deg", "n_contacts", "error"]
    with open(out / "energy.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(fields)
        for r in rows:
            ok = r["status"] == "ok"
            e = repr(float(r["energy_J"])) if ok else ""
            en = repr(float(r["energy_J"]) / float(ref["energy_J"])) if ok and ref else ""
            w.writerow([repr(float(r["gravity_fraction"])), e, en, r["status"],
                        repr(float(r["duration_s"])) if ok else "",
                        repr(float(r["peak_position_error_m"])) if ok else "",
                        repr(float(r["peak_attitude_error_deg"])) if ok else "",
                        r.get("n_contacts", "") if ok else "", r.get("error", "")])


def read_energy_csv(path) -> list[dict]:
    """The rows of an ``energy.csv`` as dicts of strings."""
    with open(path) as f:
        return list(csv.DictReader(f))


def sweep_metrics(out: Path, rows: list[dict]) -> dict:
    """metrics.json content of a sweep: points, failures, the normalised energy at full gravity."""
    ok = [r for r in rows if r["status"] == "ok"]
    ref = next((r for r in ok if r["gravity_fraction"] == 0.0), None)
    at1 = next((r for r in ok if r["gravity_fraction"] == 1.0), None)
    return {
        "job": "sweep", "scenario": "energy_sweep", "status": "ok" if len(ok) == len(rows) else "incomplete",
        "error": "; ".join(f"gamma {r['gravity_fraction']}: {r['error']}" for r in rows if r["status"] != "ok"),
        "points": len(rows), "points_ok": len(ok),
        "energy_gamma0_J": ref["energy_J"] if ref else None,
        "energy_normalized_at_gamma1": (at1["energy_J"] / ref["energy_J"]) if (ref and at1) else None,
        "paper_energy_normalized_at_gamma1": PAPER_NORMALIZED_AT_100,
        "min_energy_normalized": min(r["energy_J"] for r in ok) / ref["energy_J"] if ref else None,
    }


def write_sweep_outputs(out: Path, rows: list[dict]) -> dict:
    """energy.png, metrics.json and report.html of a finished (or partial) sweep; returns its metrics."""
    from smors_drake.jobs.rundir import write_metrics
    from smors_drake.plots.sweep import energy_figure
    from smors_drake.reports.html import write_figure_list
    from smors_drake.reports.sweep import write_sweep_report

    cfg = load_typed(out / "sweep.yaml", EnergySweepConfig)
    energy_figure(read_energy_csv(out / "energy.csv"), out / "energy.png", cfg.base_scenario)
    write_figure_list(out, [(out / "energy.png", "Propeller energy of each point over the same forward distance, "
                                                 "normalised by the pure forward flight (gravity fraction 0); the "
                                                 "star is the paper's 70% at full gravity.")])
    metrics = sweep_metrics(out, rows)
    write_metrics(out, metrics)
    write_sweep_report(out)
    return metrics
