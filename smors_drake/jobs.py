"""User jobs: run a loaded scenario into a run directory (log, metrics, figures, report)."""

import shutil
from pathlib import Path

from smors_drake.runs import close_run_log, open_run_log, prepare_run_dir, write_csv_log, write_metrics, write_state_log


def simulate_to_dir(loaded, out, overwrite: bool = False, replay: bool = True, scenario_text: str | None = None,
                    console: bool = True) -> dict:
    """Simulate ``loaded`` and write everything a person opens into ``out``; returns the metrics.

    A divergence still writes the log up to the failure, the metrics (status
    "diverged", the error) and the figures.
    """
    from smors_drake.analysis.figures import closed_loop_figure, passive_run_figure
    from smors_drake.analysis.metrics import closed_loop_metrics, passive_metrics
    from smors_drake.analysis.report import write_run_report
    from smors_drake.simulate import run

    out = prepare_run_dir(out, overwrite)
    log = open_run_log(out, console=console)
    try:
        if scenario_text is not None:
            (out / "scenario.yaml").write_text(scenario_text)
        elif loaded.path is not None:
            shutil.copyfile(loaded.path, out / "scenario.yaml")
        s = loaded.scenario
        log.info("scenario %s (%s): %s arms, %.3f s at h = %.4g s", s.name, loaded.path, s.arm_model,
                 s.duration_s, loaded.time_step_s)
        built = None
        if s.meshcat:
            from smors_drake.diagram import build_diagram

            built = build_diagram(loaded)
            log.info("Meshcat (live): %s", built.systems["meshcat"].web_url())
        result = run(loaded, built)
        if result.status != "ok":
            log.error("run diverged: %s", result.error)
        write_state_log(out, result)
        controlled = s.controller.enabled
        jumping = controlled and s.controller.reference == "bouncing_ball"
        if jumping:
            from smors_drake.analysis.jump import jump_figure, jump_metrics

            metrics = jump_metrics(result)
        else:
            metrics = closed_loop_metrics(result) if controlled else passive_metrics(result)
        write_metrics(out, metrics)
        for warning in metrics.get("warnings", []):
            log.warning(warning)
        write_csv_log(out, result)
        (out / "diagram.dot").write_text(result.built.diagram.GetGraphvizString(max_depth=1))
        if jumping:
            jump_figure(result, metrics, out / "jump")
            if replay:
                from smors_drake.analysis.replay import write_replay

                write_replay(result, out / "replay.html")
                log.info("Meshcat replay: %s", out / "replay.html")
        elif controlled:
            closed_loop_figure(result, out / "response.png")
            passive_run_figure(result, out / "arms.png")
        else:
            passive_run_figure(result, out / "response.png")
        write_run_report(out)
        log.info("report: %s", out / "report.html")
        log.info("simulated %.3f s in %.2f s wall (real-time factor %.2f); PCC residual max %.3g m",
                 metrics["sim_time_s"], metrics["wall_time_s"], metrics["realtime_factor"],
                 metrics["pcc_residual_max_m"])
        log.info("results in %s: %s", out, ", ".join(sorted(p.name for p in Path(out).iterdir())))
        return metrics
    finally:
        close_run_log(log)
