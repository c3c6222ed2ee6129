"""The ``smors`` command line: thin wrappers over library functions."""

import argparse
import errno
import shutil
import sys

from smors_drake.jobs.rundir import RunDirectoryError
from smors_drake.yaml_io import ParameterError

EXIT_BAD_INPUT = 2
EXIT_DIVERGED = 3
EXIT_LOST_TRACKING = 4
EXIT_GROUND_STRIKE = 5
EXIT_DROPPED = 6  # a grasp (reference: !PickAndPlace) did not hold its object through the carry
EXIT_INTERRUPTED = 130
EXIT_CODES = {"ok": 0, "diverged": EXIT_DIVERGED, "lost_tracking": EXIT_LOST_TRACKING,
              "ground_strike": EXIT_GROUND_STRIKE, "interrupted": EXIT_INTERRUPTED, "dropped": EXIT_DROPPED}


# Top-level keys only a scenario file has (a study and a sweep name theirs through base_scenario)
SCENARIO_ONLY_KEYS = ("controller", "reference", "plant", "initial", "vehicle_file", "duration_s", "arm_model",
                      "compare_with", "true_vehicle_overrides")
COMMAND_FOR = {"scenario": "smors simulate FILE --out DIR (or smors linearize FILE --out DIR)",
               "study": "smors study FILE --out DIR",
               "sweep": "smors sweep energy --sweep FILE --out DIR (or smors study FILE --out DIR)"}


def file_kind(path) -> str | None:
    """What a definition file is, from its top-level keys: "sweep", "study", "scenario", or None (unreadable or
    none of them: the loader says what is wrong)."""
    from smors_drake.yaml_io import read_document

    try:
        _, raw = read_document(path)
    except (ParameterError, OSError):
        return None
    if not isinstance(raw, dict):
        return None
    if "gravity_fractions" in raw or "gaits" in raw:
        return "sweep"
    if "design" in raw or "base_study" in raw:
        return "study"
    if any(k in raw for k in SCENARIO_ONLY_KEYS):
        return "scenario"
    return None


def _refuse_wrong_kind(path, wanted: tuple[str, ...], command: str) -> None:
    kind = file_kind(path)
    if kind is not None and kind not in wanted:
        article = "an energy-sweep" if kind == "sweep" else f"a {kind}"
        raise ParameterError(f"{path}: {article} file, not what smors {command} takes; run it with "
                             + COMMAND_FOR[kind].replace("FILE", str(path)))


def _simulate(args) -> int:
    from smors_drake.jobs.simulate import simulate_to_dir
    from smors_drake.scenario import load_scenario

    _refuse_wrong_kind(args.scenario, ("scenario",), "simulate")
    loaded = load_scenario(args.scenario, duration_s=args.duration, time_step_s=args.time_step, overrides=args.set)
    if args.check:
        from smors_drake.diagram import build_diagram
        from smors_drake.jobs.rundir import check_run_dir

        check_run_dir(args.out, args.overwrite)
        build_diagram(loaded)  # the trims and the start are checked here
        print(f"smors: {args.scenario}: ok ({loaded.scenario.name}: {loaded.scenario.duration_s:g} s at h = "
              f"{loaded.time_step_s:g} s); nothing written")
        return 0
    text = None
    if args.set:
        text = open(args.scenario).read() + "".join(f"\n# command-line override: {s}" for s in args.set) + "\n"
    metrics = simulate_to_dir(loaded, args.out, args.overwrite, scenario_text=text, csv=args.csv)
    return EXIT_CODES.get(metrics["status"], EXIT_DIVERGED)


def _report(args) -> int:
    import json
    from pathlib import Path

    from smors_drake.reports import write_report_for

    run_dir = Path(args.run_dir)
    if not (run_dir / "metrics.json").is_file():
        raise RunDirectoryError(f"{run_dir}: no metrics.json here; give a directory written by a smors command")
    try:
        metrics = json.loads((run_dir / "metrics.json").read_text())
    except (ValueError, UnicodeDecodeError) as e:  # cut short or corrupted on the disk (it is written atomically)
        raise RunDirectoryError(f"{run_dir / 'metrics.json'}: not valid JSON ({e}); rerun the command that wrote "
                                "this directory (its scenario.yaml or study file reproduces it)") from None
    if not isinstance(metrics, dict):
        raise RunDirectoryError(f"{run_dir / 'metrics.json'}: not the metrics of a smors run, sweep or study")
    from smors_drake.table_io import TableError

    try:
        print(write_report_for(run_dir))
    except TableError as e:  # its results table broken: the command that wrote it rewrites it from its points
        raise RunDirectoryError(f"{e}; rerun the command that wrote this directory into the same --out: it "
                                "rewrites the table from its finished points") from None
    except ValueError as e:  # a job no writer knows
        raise RunDirectoryError(str(e)) from None
    return 0


def _linearize(args) -> int:
    from smors_drake.jobs.linearize import linearize_to_dir
    from smors_drake.scenario import load_scenario

    _refuse_wrong_kind(args.scenario, ("scenario",), "linearize")
    loaded = load_scenario(args.scenario, overrides=args.set)
    if args.check:
        from smors_drake.jobs.linearize import check_linearization
        from smors_drake.jobs.rundir import check_run_dir

        check_run_dir(args.out, args.overwrite)
        check_linearization(loaded)
        print(f"smors: {args.scenario}: ok for linearisation; nothing written")
        return 0
    linearize_to_dir(loaded, args.out, args.overwrite, None if args.no_sweep else args.sweep_points)
    return 0


def _sweep(args) -> int:
    from pathlib import Path

    from smors_drake.jobs import sweep as S

    _refuse_wrong_kind(args.sweep, ("sweep",), "sweep energy --sweep")
    cfg, gaits = S.load_sweep(args.sweep, args.set)  # bad input fails here, before any simulation
    points = S.sweep_points(cfg, gaits)  # and every point's scenario is loaded and checked
    out = Path(args.out)
    if args.check:
        from smors_drake.jobs.worker import load_point

        for p in points:
            load_point(p)
        _prepare_out(out, args.sweep, args.overwrite, "sweep", "sweep.yaml", args.set, create=False)
        print(f"smors: {args.sweep}: ok ({len(points)} points); nothing written")
        return 0
    from smors_drake.jobs.rundir import writer_lock

    _prepare_out(out, args.sweep, args.overwrite, "sweep", "sweep.yaml", args.set)
    with writer_lock(out):
        engine = _engine(args)
        try:
            rows, interrupted = S.run_energy_sweep(args.sweep, out, engine=engine, overrides=args.set)
        finally:
            engine.close()
        S.write_sweep_outputs(out, args.sweep, interrupted, overrides=args.set)
    for r in rows:
        if r["status"] != "ok":
            print(f"smors: {r['gait']} at gamma = {r['gravity_fraction']}: {r['status']}: {r['error']}",
                  file=sys.stderr)
    if (out / "energy.csv").is_file():
        print(_sweep_table(out / "energy.csv"), file=sys.stderr)
    print(f"energy sweep: {out / 'energy.csv'}, {out / 'energy.png'}, report {out / 'report.html'}")
    if interrupted:
        print("smors: interrupted; rerun the same command to resume", file=sys.stderr)
        return EXIT_INTERRUPTED
    return EXIT_DIVERGED if any(r["status"] == "failed" for r in rows) else 0


def _number(text: str, fmt: str) -> str:
    try:
        return format(float(text), fmt)
    except (TypeError, ValueError):
        return "-"


def _sweep_table(csv_path) -> str:
    """A short table of an energy sweep's points, for the end of ``smors sweep energy``."""
    from smors_drake.table_io import read_table

    rows = read_table(csv_path)
    lines = [f"  {'gait':<24} {'gamma':>5}  {'status':<14} {'E / flight':>10} {'peak |e_p| [m]':>14}"]
    for r in rows:
        energy, error = _number(r.get("energy_normalized"), ".3f"), _number(r.get("peak_position_error_m"), ".3f")
        lines.append(f"  {r['gait'][:24]:<24} {_number(r['gravity_fraction'], '.2f'):>5}  {r['status']:<14} "
                     f"{energy:>10} {error:>14}")
    return "\n".join(lines)


def _study_table(metrics: dict) -> str:
    """The spread of the ok points' main metrics, for the end of ``smors study``."""
    summary = metrics.get("ok_summary") or {}
    if not summary:
        return "  no ok point"
    lines = [f"  {'over the ok points':<34} {'5th pct':>10} {'median':>10} {'95th pct':>10}"]
    for key, v in summary.items():
        lines.append(f"  {key:<34} {v['p5']:>10.4g} {v['p50']:>10.4g} {v['p95']:>10.4g}")
    return "\n".join(lines)


def _engine(args):
    from smors_drake.jobs.engines import engine_from_args

    return engine_from_args(args.workers, args.scheduler, args.dask_local)


def _prepare_out(out, definition, overwrite: bool, what: str, copy_name: str, overrides=(),
                 create: bool = True) -> None:
    """An output directory that holds nothing, or the same definition's results (the same file and
    ``--set``: they resume). ``create=False`` (``--check``): only the checks; nothing is removed or made."""
    from pathlib import Path

    from smors_drake.jobs.rundir import definition_copy

    out, definition = Path(out), Path(definition)
    previous = out / copy_name
    if out.exists() and not out.is_dir():
        raise RunDirectoryError(f"{out} exists and is not a directory")
    if out.is_dir() and any(out.iterdir()):
        expected = definition_copy(definition, overrides)
        try:
            held = previous.read_text() if previous.is_file() else None
        except UnicodeDecodeError:
            held = ""  # not text: as corrupted as a file cut short
        # cut short (a prefix of this definition's copy; emptied too) or not text: resumed, since every finished
        # point is still checked against this definition by its own fingerprint (jobs.points.check_resume)
        corrupted = held is not None and held != expected and expected.startswith(held)
        same = held == expected or corrupted
        if corrupted and not overwrite:
            print(f"smors: {previous} is corrupted (cut short or not text): resuming as this {what}, each finished "
                  f"point checked against it by its own fingerprint; the copy is written again", file=sys.stderr)
        if overwrite:
            if create:
                shutil.rmtree(out)  # only now: the new definition has been read and checked
        elif not same:
            raise RunDirectoryError(
                f"{out} holds other results (not this {what}'s {definition}"
                f"{' with these --set' if overrides else ''}); choose another --out or pass --overwrite. "
                f"The same {what} in the same directory resumes: finished points are kept.")
    if not create:
        from smors_drake.jobs.rundir import check_run_dir

        check_run_dir(out, True)  # a place where no directory can be made, under a file, without permission
        return
    try:  # a place where no directory can be made (e.g. /proc) is refused here, before any point runs
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise RunDirectoryError(f"{out}: cannot create the {what} directory there: {e.strerror or e}") from None


def _study(args) -> int:
    from smors_drake.jobs import study_definition as S

    _refuse_wrong_kind(args.study, ("study", "sweep"), "study")
    if file_kind(args.study) == "sweep":  # an energy-sweep file: the sweep job
        args.sweep = args.study
        return _sweep(args)
    study = S.load_study(args.study, args.set)  # bad input fails here, before any simulation
    if isinstance(study.design, S.CmaEs):
        from smors_drake.jobs.optimize import check_optimization

        check_optimization(study)
        n = f"up to {study.design.evaluations} evaluations"
    else:
        n = f"{len(S.study_points(study))} points"  # every point's scenario is loaded and checked
    if args.check:
        _prepare_out(args.out, args.study, args.overwrite, "study", "study.yaml", args.set, create=False)
        print(f"smors: {args.study}: ok ({n}); nothing written")
        return 0
    from smors_drake.jobs.rundir import writer_lock
    from smors_drake.jobs.study import run_study

    _prepare_out(args.out, args.study, args.overwrite, "study", "study.yaml", args.set)
    with writer_lock(args.out):
        metrics = run_study(args.study, args.out, _engine(args), overrides=args.set)
    print(_study_table(metrics), file=sys.stderr)
    print(f"study {metrics['study']}: {metrics['points_finished']} of {metrics['points']} points, "
          f"{', '.join(f'{v} {k}' for k, v in sorted(metrics['statuses'].items()))}; results "
          f"{args.out}/results.csv, report {args.out}/report.html")
    if metrics["status"] == "interrupted":
        print("smors: interrupted; rerun the same command to resume", file=sys.stderr)
        return EXIT_INTERRUPTED
    return EXIT_DIVERGED if metrics["statuses"].get("failed") else 0


def _engine_arguments(parser) -> None:
    parser.add_argument("--workers", type=_positive_int(1), default=None,
                        help="local worker processes (default: all cores)")
    parser.add_argument("--scheduler", default=None, metavar="tcp://HOST:PORT",
                        help="run the points on this Dask scheduler (needs the [dask] extra; README)")
    parser.add_argument("--dask-local", type=_positive_int(1), default=None, metavar="N",
                        help="start a Dask LocalCluster of N workers on this machine and run there")


EXIT_HELP = """exit codes:
  0    ok (every point of a sweep computed, whatever its status)
  2    bad input: a file, key, value or argument (one line naming it; nothing written)
  3    the run diverged (non-finite state or solver failure), or a sweep point failed to run
  4    lost tracking: the run met its position or attitude error limit (limits:)
  5    ground strike: the hub or a rotor disc touched the ground
  6    dropped: a grasp (reference: !PickAndPlace) did not hold its object from the hold to the end of the carry
  130  interrupted (Ctrl-C); what was finished is kept"""


class _Formatter(argparse.ArgumentDefaultsHelpFormatter, argparse.RawDescriptionHelpFormatter):
    """Defaults shown where there is one to show (not for a required option, a flag, an empty list or an
    option whose help already says its default); the description and epilog (exit codes) as written."""

    def _get_help_string(self, action):
        text = action.help or ""
        if (action.required or action.default in (None, False, [], ()) or "(default" in text
                or action.default is argparse.SUPPRESS):
            return text
        return super()._get_help_string(action)


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (exit 2) and the defaults shown in the help."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", _Formatter)
        super().__init__(*args, **kwargs)

    def error(self, message):
        self.exit(EXIT_BAD_INPUT, f"smors: error: {message} (see '{self.prog} --help')\n")


def _positive_int(minimum: int):
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"{value} is out of range; allowed: >= {minimum}")
        return value

    parse.__name__ = f"integer >= {minimum}"
    return parse


def _set_argument(parser, where: str = "recorded in the run's scenario.yaml and vehicle.yaml") -> None:
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="override a scenario key, e.g. --set reference.gravity_fraction=0.5, or a vehicle key, "
                             f"e.g. --set vehicle.rotor.tilt_rad=0.5 (repeatable; {where})")


def make_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``smors`` command (each subcommand's ``--help``)."""
    from smors_drake.jobs.worker import package_version

    parser = _Parser(prog="smors", description="SMORS soft hexarotor toolbox (Drake): simulate scenarios, "
                     "linearise at hover, sweep the energy of jumping, rewrite reports.", epilog=EXIT_HELP)
    parser.add_argument("--version", action="version", version=f"smors-drake {package_version()}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    sim = sub.add_parser("simulate", help="simulate a scenario file and write a run directory", epilog=EXIT_HELP)
    sim.add_argument("scenario", help="scenario YAML file, e.g. diagrams/jump.yaml")
    sim.add_argument("--out", required=True, help="run directory to create (must not hold results)")
    sim.add_argument("--overwrite", action="store_true", help="replace an existing run directory once the new run "
                     "is complete")
    sim.add_argument("--duration", type=float, default=None, help="override duration_s [s]")
    sim.add_argument("--time-step", type=float, default=None, help="override plant.time_step_s [s]")
    sim.add_argument("--csv", action="store_true", help="also write log.csv (log.npz as text, with a header of "
                     "names [units])")
    _set_argument(sim)
    sim.add_argument("--check", action="store_true", help="check the input (load, validate, build) and exit; "
                     "writes nothing")
    sim.set_defaults(func=_simulate)
    lin = sub.add_parser("linearize", help="trim, linearise and analyse the soft vehicle at hover", epilog=EXIT_HELP)
    lin.add_argument("scenario", nargs="?", default="diagrams/hover.yaml",
                     help="a hover scenario (!PaperController with PFL arms, !Setpoint reference)")
    lin.add_argument("--out", required=True, help="run directory to create (must not hold results)")
    lin.add_argument("--overwrite", action="store_true", help="replace an existing run directory once the new "
                     "results are complete")
    lin.add_argument("--sweep-points", type=_positive_int(2), default=7,
                     help="grid points per axis of the rest-curvature x tilt sweep")
    lin.add_argument("--no-sweep", action="store_true", help="skip the curvature x tilt sweep")
    _set_argument(lin)
    lin.add_argument("--check", action="store_true", help="check the input (load, validate, build) and exit; "
                     "writes nothing")
    lin.set_defaults(func=_linearize)
    sweep = sub.add_parser("sweep", help="energy of jumping versus flying over the gravity fraction (resumable, "
                           "parallel)", epilog=EXIT_HELP)
    sweep.add_argument("kind", choices=["energy"], help="energy: the paper's Fig. 4 over the gravity fraction")
    sweep.add_argument("--out", required=True, help="sweep directory (the same sweep there resumes)")
    sweep.add_argument("--sweep", default="diagrams/studies/energy_sweep_efficient.yaml",
                       help="sweep definition file (see diagrams/studies/); the default runs the paper's gait and "
                       "the energy-saving gait side by side (Fig. 4)")
    _engine_arguments(sweep)
    sweep.add_argument("--overwrite", action="store_true", help="discard earlier results in --out (after the new "
                       "sweep file has been checked)")
    _set_argument(sweep, "every point, after the file's overrides; recorded in sweep.yaml and each point's "
                  "scenario.yaml")
    sweep.add_argument("--check", action="store_true", help="check the input (load, validate, build) and exit; "
                     "writes nothing")
    sweep.set_defaults(func=_sweep)
    study = sub.add_parser("study", help="a design study: a grid, a Monte Carlo or a CMA-ES optimisation over "
                           "scenario and vehicle keys (resumable, parallel, on a process pool or Dask)",
                           epilog=EXIT_HELP)
    study.add_argument("study", help="study file (diagrams/studies/); an energy-sweep file runs the energy sweep")
    study.add_argument("--out", required=True, help="study directory (the same study there resumes)")
    _engine_arguments(study)
    study.add_argument("--overwrite", action="store_true", help="discard earlier results in --out (after the "
                       "new study file has been checked)")
    _set_argument(study, "every point, after the file's overrides; recorded in study.yaml and each point's "
                  "scenario.yaml")
    study.add_argument("--check", action="store_true", help="check the study and every point's scenario and exit; "
                       "writes nothing")
    study.set_defaults(func=_study)
    rep = sub.add_parser("report", help="(re)write DIR/report.html from a run, sweep or study directory")
    rep.add_argument("run_dir", help="a directory written by smors simulate, linearize, sweep energy or study, or "
                                     "by a script of analysis/")
    rep.set_defaults(func=_report)
    return parser


def main(argv=None) -> int:
    """Run the ``smors`` command line; returns its exit code (``EXIT_HELP``)."""
    import matplotlib

    matplotlib.use("Agg")  # the command line writes files; it never opens a window
    args = make_parser().parse_args(argv)
    from smors_drake.jobs.worker import one_blas_thread

    try:
        with one_blas_thread():  # results independent of the core count (jobs.worker); forked workers inherit it
            return args.func(args)
    except (ParameterError, RunDirectoryError) as e:
        print(f"smors: error: {e}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:  # a simulation keeps what it did; a run whose log and metrics are written is kept
        print("smors: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except OSError as e:
        if e.errno not in (errno.ENOSPC, errno.EDQUOT):
            raise
        where = getattr(args, "out", None) or e.filename or "the output directory"
        print(f"smors: error: {where}: no space left on device ({e.strerror}); a run directory is written whole "
              "or not at all, and a sweep or study keeps its finished points: free space and rerun the same "
              "command", file=sys.stderr)
        return EXIT_BAD_INPUT
    except SystemError as e:  # a Ctrl-C inside compiled (numba) code comes out wrapped like this
        if not _caused_by_interrupt(e):
            raise
        print("smors: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED


def _caused_by_interrupt(error: BaseException) -> bool:
    seen = set()
    while error is not None and id(error) not in seen:
        if isinstance(error, KeyboardInterrupt):
            return True
        seen.add(id(error))
        error = error.__cause__ or error.__context__
    return False


if __name__ == "__main__":
    sys.exit(main())
