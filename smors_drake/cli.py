"""The ``smors`` command line: thin wrappers over library functions."""

import argparse
import shutil
import sys

from smors_drake.params import ParameterError
from smors_drake.runs import RunDirectoryError

EXIT_BAD_INPUT = 2
EXIT_DIVERGED = 3


def _simulate(args) -> int:
    from smors_drake.jobs import simulate_to_dir
    from smors_drake.scenario import load_scenario

    loaded = load_scenario(args.scenario, duration_s=args.duration, time_step_s=args.time_step, overrides=args.set)
    text = None
    if args.set:
        text = open(args.scenario).read() + "".join(f"\n# command-line override: {s}" for s in args.set) + "\n"
    metrics = simulate_to_dir(loaded, args.out, args.overwrite, scenario_text=text)
    return 0 if metrics["status"] == "ok" else EXIT_DIVERGED


def _report(args) -> int:
    from pathlib import Path

    from smors_drake.analysis.report import write_run_report

    run_dir = Path(args.run_dir)
    if not (run_dir / "metrics.json").is_file():
        raise RunDirectoryError(f"{run_dir}: no metrics.json here; give a directory written by 'smors simulate'")
    print(write_run_report(run_dir))
    return 0


def _linearize(args) -> int:
    import time

    import numpy as np

    from smors_drake.analysis import linearization as L
    from smors_drake.analysis.report import write_run_report
    from smors_drake.runs import close_run_log, open_run_log, prepare_run_dir, write_metrics
    from smors_drake.scenario import load_scenario

    loaded = load_scenario(args.scenario)
    out = prepare_run_dir(args.out, args.overwrite)
    log = open_run_log(out)
    try:
        shutil.copyfile(args.scenario, out / "scenario.yaml")
        c = loaded.scenario.controller
        if c.gains.arm_control != "pfl":
            raise ParameterError(f"{args.scenario}: key 'controller.gains.arm_control' = "
                                 f"{c.gains.arm_control!r} is out of range; allowed: pfl for linearisation")
        start = time.perf_counter()
        lin = L.linearize_hover(loaded.params, c.gains, c.setpoint.position_m, c.setpoint.arm_tip_depth_m or None)
        elapsed = time.perf_counter() - start
        rank, uncontrollable = L.controllability(lin.A, lin.B)
        W = L.finite_gramian(lin.A, lin.B, 1.0)
        z = L.sampled_closed_loop_eigenvalues(lin, c.period_s)
        K_lqr, eig_lqr = L.lqr(lin)
        state_names, input_names = L.names()
        np.savez(out / "linearization.npz", A=lin.A, B=lin.B, A_closed_loop=lin.A_closed_loop, K=lin.K, x0=lin.x0,
                 u0=lin.u0, eig_open_loop=lin.eig_open_loop, eig_closed_loop=lin.eig_closed_loop,
                 eig_lqr=eig_lqr, K_lqr=K_lqr, z_sampled=z, state_names=state_names, input_names=input_names)
        modes = L.label_modes(lin.A_closed_loop)
        metrics = {
            "scenario": loaded.scenario.name, "status": "ok", "error": "",
            "trim_residual": lin.trim.residual, "n_states": int(lin.A.shape[0]),
            "controllability_rank": rank, "uncontrollable_eigenvalues": [str(e) for e in uncontrollable],
            "gramian_1s_condition_number": float(np.linalg.cond(W)),
            "max_real_open_loop": float(lin.eig_open_loop.real.max()),
            "max_real_closed_loop": float(lin.eig_closed_loop.real.max()),
            "max_real_lqr": float(eig_lqr.real.max()),
            "max_abs_z_sampled": float(np.abs(z).max()), "control_period_s": c.period_s,
            "allocation_condition_number": L.allocation_condition_number(lin),
            "linearize_time_s": elapsed,
            "closed_loop_modes": [f"{m['eigenvalue']:.4g}: {m['label']} ({100 * m['share']:.0f}%)" for m in modes],
        }
        L.pole_map_figure(lin, eig_lqr, z, out / "poles.png")
        if not args.no_sweep:
            res = L.sweep(loaded.params, c.gains, np.linspace(0.0, 1.2, args.sweep_points),
                          np.radians(np.linspace(20.0, 45.0, args.sweep_points)))
            L.sweep_figure(res, out / "sweep.png")
            np.savez(out / "sweep.npz", **res)
            metrics["sweep_max_real_closed_loop_max"] = float(np.nanmax(res["max_real_closed_loop"]))
        write_metrics(out, metrics)
        write_run_report(out)
        log.info("trim residual %.2g; linearised in %.3f s; closed-loop max Re %.4g 1/s; sampled max |z| %.6f; "
                 "controllability rank %d of %d", lin.trim.residual, elapsed, metrics["max_real_closed_loop"],
                 metrics["max_abs_z_sampled"], rank, lin.A.shape[0])
        log.info("results in %s (linearization.npz, metrics.json, poles.png, sweep.png, report.html)", out)
        return 0
    finally:
        close_run_log(log)


def _sweep(args) -> int:
    from pathlib import Path

    from smors_drake.analysis import sweep as S
    from smors_drake.analysis.report import write_run_report
    from smors_drake.runs import write_metrics

    S.load_sweep(args.sweep)  # bad input fails here, before any simulation
    out = Path(args.out)
    previous = out / "sweep.yaml"
    if out.is_dir() and any(out.iterdir()):
        same = previous.is_file() and previous.read_text() == Path(args.sweep).read_text()
        if args.overwrite:
            shutil.rmtree(out)
        elif not same:
            raise RunDirectoryError(
                f"{out} holds other results (not this sweep's {args.sweep}); choose another --out or pass "
                "--overwrite. The same sweep in the same directory resumes: finished points are kept."
            )
    rows = S.run_energy_sweep(args.sweep, out, args.workers)
    S.energy_figure(out)
    metrics = S.sweep_metrics(out, rows)
    write_metrics(out, metrics)
    write_run_report(out)
    failed = [r for r in rows if r["status"] != "ok"]
    for r in failed:
        print(f"smors: point gamma = {r['gravity_fraction']} failed: {r['error']}", file=sys.stderr)
    print(f"energy sweep: {out / 'energy.csv'}, {out / 'energy.png'}, report {out / 'report.html'}")
    return 0 if not failed else EXIT_DIVERGED


def make_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="smors", description="SMORS soft hexarotor toolbox (Drake)")
    sub = parser.add_subparsers(dest="command", required=True)
    sim = sub.add_parser("simulate", help="simulate a scenario file and write a run directory")
    sim.add_argument("scenario", help="scenario YAML file, e.g. diagrams/drop.yaml")
    sim.add_argument("--out", required=True, help="run directory to create")
    sim.add_argument("--overwrite", action="store_true", help="replace an existing non-empty run directory")
    sim.add_argument("--duration", type=float, default=None, help="override duration_s [s]")
    sim.add_argument("--time-step", type=float, default=None, help="override time_step_s [s]")
    sim.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                     help="override a scenario key, e.g. --set controller.bouncing_ball.gravity_fraction=0.5")
    sim.set_defaults(func=_simulate)
    lin = sub.add_parser("linearize", help="trim, linearise and analyse the soft vehicle at hover")
    lin.add_argument("scenario", nargs="?", default="diagrams/hover.yaml")
    lin.add_argument("--out", required=True)
    lin.add_argument("--overwrite", action="store_true")
    lin.add_argument("--sweep-points", type=int, default=7, help="grid points per axis of the sweep")
    lin.add_argument("--no-sweep", action="store_true", help="skip the curvature x tilt sweep")
    lin.set_defaults(func=_linearize)
    sweep = sub.add_parser("sweep", help="parameter sweeps (resumable, parallel)")
    sweep.add_argument("kind", choices=["energy"], help="energy: the paper's Fig. 4 over the gravity fraction")
    sweep.add_argument("--out", required=True)
    sweep.add_argument("--sweep", default="diagrams/energy_sweep.yaml", help="sweep definition file")
    sweep.add_argument("--workers", type=int, default=None, help="processes (default: all cores)")
    sweep.add_argument("--overwrite", action="store_true", help="discard earlier results in --out")
    sweep.set_defaults(func=_sweep)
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
