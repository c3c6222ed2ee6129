"""The ``smors`` command line: thin wrappers over library functions."""

import argparse
import shutil
import sys

from smors_drake.params import ParameterError
from smors_drake.runs import RunDirectoryError

EXIT_BAD_INPUT = 2
EXIT_DIVERGED = 3


def _simulate(args) -> int:
    from smors_drake.analysis.figures import closed_loop_figure, passive_run_figure
    from smors_drake.analysis.metrics import closed_loop_metrics, passive_metrics
    from smors_drake.analysis.report import write_run_report
    from smors_drake.runs import (
        close_run_log,
        open_run_log,
        prepare_run_dir,
        write_csv_log,
        write_metrics,
        write_state_log,
    )
    from smors_drake.scenario import load_scenario
    from smors_drake.simulate import run

    loaded = load_scenario(args.scenario, duration_s=args.duration, time_step_s=args.time_step)
    out = prepare_run_dir(args.out, args.overwrite)
    log = open_run_log(out)
    try:
        shutil.copyfile(args.scenario, out / "scenario.yaml")
        s = loaded.scenario
        log.info("scenario %s (%s): %s arms, %.3f s at h = %.4g s", s.name, args.scenario, s.arm_model,
                 s.duration_s, loaded.time_step_s)
        result = run(loaded)
        if result.status != "ok":
            log.error("run diverged: %s", result.error)
        write_state_log(out, result)
        controlled = s.controller.enabled
        jumping = controlled and s.controller.reference == "bouncing_ball"
        if jumping:
            from smors_drake.analysis.jump import jump_figure, jump_metrics
            from smors_drake.analysis.replay import write_replay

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
        log.info("results in %s: %s", out, ", ".join(sorted(p.name for p in out.iterdir())))
        return 0 if result.status == "ok" else EXIT_DIVERGED
    finally:
        close_run_log(log)


def _report(args) -> int:
    from pathlib import Path

    from smors_drake.analysis.report import write_run_report

    run_dir = Path(args.run_dir)
    if not (run_dir / "metrics.json").is_file():
        raise RunDirectoryError(f"{run_dir}: no metrics.json here; give a directory written by 'smors simulate'")
    print(write_run_report(run_dir))
    return 0


def make_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="smors", description="SMORS soft hexarotor toolbox (Drake)")
    sub = parser.add_subparsers(dest="command", required=True)
    sim = sub.add_parser("simulate", help="simulate a scenario file and write a run directory")
    sim.add_argument("scenario", help="scenario YAML file, e.g. diagrams/drop.yaml")
    sim.add_argument("--out", required=True, help="run directory to create")
    sim.add_argument("--overwrite", action="store_true", help="replace an existing non-empty run directory")
    sim.add_argument("--duration", type=float, default=None, help="override duration_s [s]")
    sim.add_argument("--time-step", type=float, default=None, help="override time_step_s [s]")
    sim.set_defaults(func=_simulate)
    rep = sub.add_parser("report", help="(re)write DIR/report.html from a run directory")
    rep.add_argument("run_dir", help="a run directory written by 'smors simulate'")
    rep.set_defaults(func=_report)
    return parser


def main(argv=None) -> int:
    args = make_parser().parse_args(argv)
    try:
        return args.func(args)
    except (ParameterError, RunDirectoryError) as e:
        print(f"smors: error: {e}", file=sys.stderr)
        return EXIT_BAD_INPUT


if __name__ == "__main__":
    sys.exit(main())
