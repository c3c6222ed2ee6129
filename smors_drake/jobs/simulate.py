"""The simulate job: run a loaded scenario into a run directory (log, metrics, figures, report).

The run directory reproduces the run: ``scenario.yaml`` is the effective scenario (every
key, command-line overrides applied in its body) naming ``vehicle.yaml`` beside it (every
vehicle parameter), and the scenario's plugin files are copied beside them, so
``smors simulate RUN/scenario.yaml --out NEW`` gives the same metrics bit for bit. The file
as written by the user is kept as ``scenario_source.yaml``.
"""

import copy
import os
import shutil
import sys
from pathlib import Path

from smors_drake.jobs.rundir import (
    ConsoleProgress,
    close_run_log,
    open_run_log,
    staged_run_dir,
    summary_table,
    write_csv_log,
    write_metrics,
    write_state_log,
)


def stored_vehicle_text(out: Path) -> str | None:
    """The vehicle YAML a run directory's vehicle.yaml holds (its header line removed), None without one."""
    from smors_drake.yaml_io import record_body

    path = Path(out) / "vehicle.yaml"
    if not path.is_file():
        return None
    return record_body(path.read_text(errors="replace"))


def write_effective_scenario(out: Path, loaded, source_text: str | None = None) -> None:
    """scenario.yaml (effective), vehicle.yaml, the plugin files and scenario_source.yaml in ``out``."""
    from smors_drake.yaml_io import record_text, scenario_yaml, vehicle_yaml

    scenario = copy.deepcopy(loaded.scenario)
    scenario.vehicle_file = "vehicle.yaml"
    scenario.compare_with = []  # the compared runs are runs of their own, in compare/, each with its scenario.yaml
    plugins = []
    for name in scenario.plugins:
        src = (Path(loaded.path).parent / name) if loaded.path is not None else Path(name)
        shutil.copyfile(src, out / src.name)
        plugins.append(src.name)
    scenario.plugins = plugins
    (out / "scenario.yaml").write_text(record_text("scenario", scenario_yaml(scenario)))
    (out / "vehicle.yaml").write_text(record_text("vehicle", vehicle_yaml(loaded.params)))
    if source_text is None and loaded.path is not None:
        source_text = Path(loaded.path).read_text()
    if source_text is not None:
        (out / "scenario_source.yaml").write_text(source_text)


def write_run_outputs(out: Path, result, replay: bool = True, csv: bool = False, log=None,
                      timings: dict | None = None, comparisons: list | None = None) -> dict:
    """Write a finished run's outputs into ``out`` (log.npz, metrics.json, diagram.dot, the figures, the
    replay, report.html; log.csv only with ``csv``) and return its metrics.

    ``timings``: if given, filled with the wall time [s] of each output (``analysis/benchmark_jump.py``).
    """
    import time

    from smors_drake.evaluation.metrics import run_metrics
    from smors_drake.reports.html import write_figure_list, write_run_report

    def timed(name, f):
        start = time.perf_counter()
        value = f()
        if timings is not None:
            timings[name] = time.perf_counter() - start
        return value

    timed("log.npz", lambda: write_state_log(out, result))
    metrics = timed("metrics", lambda: {"job": "simulate"} | run_metrics(result))
    if comparisons:
        metrics["comparisons"] = comparisons
    timed("metrics.json", lambda: write_metrics(out, metrics))
    if log is not None:
        for warning in metrics.get("warnings", []):
            log.warning(warning)
    if csv:
        timed("log.csv", lambda: write_csv_log(out, result))
    timed("diagram.dot", lambda: (out / "diagram.dot").write_text(result.built.diagram.GetGraphvizString(max_depth=1)))
    from smors_drake.diagram import overview_dot

    timed("diagram_overview.dot", lambda: (out / "diagram_overview.dot").write_text(overview_dot(result.built.diagram)))
    s = result.loaded.scenario
    source = s.reference if s.reference is not None else s.controller
    figures = timed("figures", lambda: source.figures(result, metrics, out))
    if replay:
        from smors_drake.reports.replay import write_replay

        timed("replay.html", lambda: write_replay(result, out / "replay.html"))
    write_figure_list(out, figures)
    timed("report.html", lambda: write_run_report(out))
    return metrics


# What the report's comparison shows of each compared run (its metrics.json keys)
COMPARED_METRICS = ("status", "peak_position_error_m", "peak_attitude_error_deg", "peak_position_error_m_contact",
                    "peak_attitude_error_deg_contact", "back_arms_first_fraction", "paper_fig3_error_ratio",
                    "propeller_energy_J", "distance_travelled_m", "commands_at_limits_fraction", "thrust_max_N")


def compared_runs(loaded, stage: Path, log) -> tuple[list[dict], bool]:
    """Run the scenario's ``compare_with`` files into ``stage/compare/<stem>`` (no replay; their own
    compare_with not followed); returns (what the report shows of each, with its folder and scenario;
    whether Ctrl-C stopped them: this run is kept either way)."""
    from smors_drake.scenario import load_scenario

    out = []
    here = Path(loaded.path).parent if loaded.path is not None else Path(".")
    for name in loaded.scenario.compare_with:
        path = here / name
        other = load_scenario(path)
        other.scenario.compare_with = []
        target = stage / "compare" / path.stem
        log.info("compared run: %s into compare/%s", path, path.stem)
        try:
            m = simulate_to_dir(other, target, replay=False, console=False)
        except KeyboardInterrupt:
            m = {"status": "interrupted"}
        if m.get("status") == "interrupted":  # Ctrl-C: stop here (this run is written and kept)
            log.warning("interrupted during the compared run %s: this run is kept, the comparison is not", path)
            return out, True
        out.append({"scenario": name, "path": os.path.relpath(path), "name": other.scenario.name,
                    "description": other.scenario.description,
                    "run_dir": f"compare/{path.stem}", **{k: m.get(k) for k in COMPARED_METRICS}})
    return out, False


def simulate_to_dir(loaded, out, overwrite: bool = False, replay: bool = True, scenario_text: str | None = None,
                    console: bool = True, csv: bool = False) -> dict:
    """Simulate ``loaded`` and write everything a person opens into ``out``; returns the metrics.

    A run that fails (diverged, lost tracking, ground strike, interrupted) still writes its log
    up to the end, its metrics (status, error) and figures. The directory appears only when all
    of it is written (``jobs.rundir.staged_run_dir``). ``csv``: also write log.csv (the same data
    as log.npz, as text).
    """
    from smors_drake.diagram import build_diagram
    from smors_drake.simulate import run

    out = Path(out)
    interrupted = False
    with staged_run_dir(out, overwrite) as stage:
        log = open_run_log(stage, console=console, name=out)
        try:
            write_effective_scenario(stage, loaded, scenario_text)
            s = loaded.scenario
            log.info("scenario %s (%s): %s arms, %s plant, %.3f s at h = %.4g s", s.name, loaded.path, s.arm_model,
                     s.plant.kind.name, s.duration_s, loaded.time_step_s)
            built = build_diagram(loaded)
            log.info("diagram built; simulating")
            if s.meshcat:
                log.info("Meshcat (live): %s", built.systems["meshcat"].web_url())
            progress = ConsoleProgress(f"{s.name}:") if console else None
            try:
                result = run(loaded, built, progress=progress)
            finally:
                if progress is not None:
                    progress.done()
            if result.status != "ok":
                log.error("run %s: %s", result.status.replace("_", " "), result.error)
            comparisons, stopped = None, False
            if console and result.status != "interrupted":  # Ctrl-C in the run: stop, compare nothing
                comparisons, stopped = compared_runs(loaded, stage, log)
            written = {}  # output -> wall time [s], filled as each output is complete
            try:
                metrics = write_run_outputs(stage, result, replay=replay, csv=csv, log=log, timings=written,
                                            comparisons=comparisons)
            except KeyboardInterrupt:
                if "metrics.json" not in written:
                    raise  # the run's log and metrics are not written yet: the staged directory goes
                _keep_the_run(stage, written, log, out, loaded.scenario.plugins)
                interrupted = True
            interrupted = interrupted or stopped
            if not interrupted:
                if replay:
                    log.info("Meshcat replay: %s", out / "replay.html")
                log.info("report: %s", out / "report.html")
                residual = metrics.get("pcc_residual_max_m")
                log.info("simulated %.3f s in %.2f s wall (real-time factor %.2f) on the %s plant; %s; status %s",
                         metrics["sim_time_s"], metrics["wall_time_s"], metrics["realtime_factor"],
                         metrics["plant_kind"], f"PCC residual max {residual:.3g} m" if residual is not None
                         else "on the PCC manifold exactly", metrics["status"])
                log.info("results in %s: %s", out, ", ".join(sorted(p.name for p in stage.iterdir())))
                if console:
                    print(f"{s.name}:\n{summary_table(metrics)}", file=sys.stderr)
        finally:
            close_run_log(log)
    if interrupted:
        raise KeyboardInterrupt  # the command exits 130 ("smors: interrupted"); the run directory is kept
    return metrics


# What a run directory keeps when Ctrl-C stops the writing of its figures, replay or report: the run
# itself (its log and metrics) and what reproduces it.
KEPT_ON_INTERRUPT = frozenset({"scenario.yaml", "vehicle.yaml", "scenario_source.yaml", "run.log", "log.npz",
                               "metrics.json"})


def _keep_the_run(stage: Path, written: dict, log, out: Path, plugins=()) -> None:
    """Ctrl-C while the outputs were written, after log.npz and metrics.json: remove what is not complete
    (a half-written figure or replay) and say in run.log what is kept and how to get the rest.
    ``plugins``: the scenario's plugin files (copied beside scenario.yaml, which names them)."""
    keep = (KEPT_ON_INTERRUPT | {name for name in ("log.csv", "diagram.dot", "diagram_overview.dot") if name in written}
            | {Path(name).name for name in plugins})  # scenario.yaml names them: the rerun needs them
    for path in stage.iterdir():
        if path.name not in keep:
            shutil.rmtree(path) if path.is_dir() else path.unlink()
    log.error("interrupted while writing the outputs; kept %s. The figures, the replay and the report are not kept "
              "(one may be half-written): `smors simulate %s --out NEW` reruns the run (bit-identical)",
              ", ".join(sorted(p.name for p in stage.iterdir())), out / "scenario.yaml")
