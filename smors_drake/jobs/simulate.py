"""The simulate job: run a loaded scenario into a run directory (log, metrics, figures, report)."""

from pathlib import Path

from smors_drake.jobs.rundir import (
    close_run_log,
    open_run_log,
    prepare_run_dir,
    write_csv_log,
    write_metrics,
    write_state_log,
)


def simulate_to_dir(loaded, out, overwrite: bool = False, replay: bool = True, scenario_text: str | None = None,
                    console: bool = True) -> dict:
    """Simulate ``loaded`` and write everything a person opens into ``out``; returns the metrics.

    A divergence still writes the log up to the failure, the metrics (status
    "diverged", the error) and the figures.
    """
    from smors_drake.diagram import build_diagram
    from smors_drake.evaluation.metrics import run_metrics
    from smors_drake.reports.html import write_figure_list, write_run_report
    from smors_drake.simulate import run

    out = prepare_run_dir(out, overwrite)
    log = open_run_log(out, console=console)
    try:
        if scenario_text is not None:
            (out / "scenario.yaml").write_text(scenario_text)
        elif loaded.path is not None:
            (out / "scenario.yaml").write_text(Path(loaded.path).read_text())
        s = loaded.scenario
        log.info("scenario %s (%s): %s arms, %.3f s at h = %.4g s", s.name, loaded.path, s.arm_model,
                 s.duration_s, loaded.time_step_s)
        built = build_diagram(loaded)
        if s.meshcat:
            log.info("Meshcat (live): %s", built.systems["meshcat"].web_url())
        result = run(loaded, built)
        if result.status != "ok":
            log.error("run diverged: %s", result.error)
        write_state_log(out, result)
        metrics = {"job": "simulate"} | run_metrics(result)
        write_metrics(out, metrics)
        for warning in metrics.get("warnings", []):
            log.warning(warning)
        write_csv_log(out, result)
        (out / "diagram.dot").write_text(result.built.diagram.GetGraphvizString(max_depth=1))
        source = s.reference if s.reference is not None else s.controller
        figures = source.figures(result, metrics, out)
        if replay:
            from smors_drake.reports.replay import write_replay

            write_replay(result, out / "replay.html")
            log.info("Meshcat replay: %s", out / "replay.html")
        write_figure_list(out, figures)
        write_run_report(out)
        log.info("report: %s", out / "report.html")
        log.info("simulated %.3f s in %.2f s wall (real-time factor %.2f); PCC residual max %.3g m",
                 metrics["sim_time_s"], metrics["wall_time_s"], metrics["realtime_factor"],
                 metrics["pcc_residual_max_m"])
        log.info("results in %s: %s", out, ", ".join(sorted(p.name for p in Path(out).iterdir())))
        return metrics
    finally:
        close_run_log(log)
