"""Run directories: one folder per user command, never silently overwritten, never half-written.

A job writes into a temporary sibling (``.NAME.partial-PID``) and ``staged_run_dir`` moves it
into place only when it is complete; a failed start leaves nothing behind, and
``--overwrite`` replaces earlier results only after the new ones exist.
"""

import contextlib
import json
import logging
import os
import shutil
import sys
from pathlib import Path

import numpy as np

from smors_drake.yaml_io import RECORD_END


class RunDirectoryError(RuntimeError):
    """A run directory cannot be used (it holds results, or is not a directory)."""


def check_run_dir(out, overwrite: bool) -> Path:
    """Refuse an unusable ``out`` before any work: a file, results without ``overwrite``, or a place
    where no directory can be made (under a file, no permission)."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise RunDirectoryError(f"{out} exists and is not a directory; choose another --out")
    if out.is_dir() and any(out.iterdir()) and not overwrite:
        raise RunDirectoryError(f"{out} already holds results; choose another --out or pass --overwrite to "
                                "replace them")
    parent = out.resolve().parent
    for above in [parent, *parent.parents]:
        if above.exists():
            if not above.is_dir():
                raise RunDirectoryError(f"{out}: {above} is a file, so no directory can be made below it")
            if not os.access(above, os.W_OK | os.X_OK):
                raise RunDirectoryError(f"{out}: no permission to write in {above}")
            break
    return out


@contextlib.contextmanager
def staged_run_dir(out, overwrite: bool):
    """Yield a temporary directory beside ``out``; on success move it to ``out`` (replacing earlier
    results only now), on an exception remove it and re-raise."""
    out = check_run_dir(out, overwrite)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        stage = out.parent / f".{out.name}.partial-{os.getpid()}"
        if stage.exists():
            shutil.rmtree(stage)
        stage.mkdir()
    except OSError as e:
        raise RunDirectoryError(f"{out}: cannot create a run directory there: {e.strerror or e}") from None
    try:
        yield stage
    except BaseException:
        shutil.rmtree(stage, ignore_errors=True)
        raise
    old = None
    if out.exists():
        old = out.parent / f".{out.name}.replaced-{os.getpid()}"
        out.rename(old)
    stage.rename(out)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


def _base_study(path) -> Path | None:
    """The file a study's ``base_study`` names, if it names one that exists."""
    from smors_drake.yaml_io import ParameterError, read_document

    try:
        _, raw = read_document(path)
    except ParameterError:
        return None
    base = raw.get("base_study") if isinstance(raw, dict) else None
    found = Path(path).parent / base if isinstance(base, str) and base else None
    return found if found is not None and found.is_file() and found.resolve() != Path(path).resolve() else None


def definition_copy(path, overrides=()) -> str:
    """The text a sweep or study directory keeps of its definition file: the file, and the command line's
    ``--set`` overrides (which apply after the file's ``overrides:``) in a closing comment, so that the
    same command resumes there and another is refused."""
    text = Path(path).read_text()
    base = _base_study(path)
    if base is not None:  # a study on a base study: a change to the base is a different study too
        text += f"\n# base_study {base.name}:\n" + "".join(f"#   {line}\n" for line in
                                                          definition_copy(base).splitlines())
    if overrides:
        text += ("\n# smors --set, after the file's overrides (rerun with the same --set to resume):\n"
                 + "".join(f"#   --set {item}\n" for item in overrides))
    return text + ("" if text.endswith("\n") else "\n") + RECORD_END


LOCK_NAME = ".smors.lock"  # in a sweep's or study's directory while a process writes it: that process's pid


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # it exists, as another user's
        return True
    return True


@contextlib.contextmanager
def writer_lock(out):
    """Hold ``out/.smors.lock`` (this process's pid) while a sweep or study writes ``out``. A second writer is
    refused in one line naming the process that holds it; a lock whose process is gone (a crash, kill -9) is
    stale: it is said and taken over."""
    lock = Path(out) / LOCK_NAME
    for _ in range(2):
        try:
            fd = os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
        except FileExistsError:
            try:
                pid = int(lock.read_text().split()[0])
            except (OSError, ValueError, IndexError):
                pid = -1
            if pid > 0 and pid != os.getpid() and _alive(pid):
                raise RunDirectoryError(f"{out} is being written by process {pid} (its lock {lock}); wait for it "
                                        "to finish or stop it, or choose another --out") from None
            logging.getLogger(__name__).warning("%s: a stale lock of process %s (gone) is taken over", out, pid)
            print(f"smors: {out}: the lock of process {pid}, which is gone (a crash?), is taken over",
                  file=sys.stderr)
            lock.unlink(missing_ok=True)
            continue
        with os.fdopen(fd, "w") as f:
            f.write(f"{os.getpid()}\n")
        break
    try:
        yield lock
    finally:
        lock.unlink(missing_ok=True)


def prepare_run_dir(out, overwrite: bool) -> Path:
    """Create ``out`` in place (the analysis scripts; jobs use ``staged_run_dir``); an existing
    non-empty folder is refused unless ``overwrite``."""
    out = check_run_dir(out, overwrite)
    try:
        if out.is_dir() and any(out.iterdir()):
            shutil.rmtree(out)
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise RunDirectoryError(f"{out}: cannot create a run directory there: {e.strerror or e}") from None
    return out


def open_run_log(out: Path, console: bool = True, name=None) -> logging.Logger:
    """A logger writing to ``out/run.log`` and (unless ``console`` is False) the console
    (``name``: the run directory it is for, when ``out`` is its staging directory)."""
    logger = logging.getLogger(f"smors.run.{Path(name or out).resolve()}")
    logger.setLevel(logging.INFO)
    logger.propagate = False
    fmt = logging.Formatter("%(asctime)s %(levelname)s %(message)s")
    handlers = [logging.FileHandler(out / "run.log")] + ([logging.StreamHandler()] if console else [])
    drake = logging.getLogger("drake")  # pydrake's own lines (e.g. "Meshcat listening ...") in the same format
    drake.propagate = False
    for handler in handlers:
        handler.setFormatter(fmt)
        logger.addHandler(handler)
        drake.addHandler(handler)
    return logger


def close_run_log(logger: logging.Logger) -> None:
    """Close and detach the handlers of a run log (and from pydrake's logger)."""
    drake = logging.getLogger("drake")
    for handler in list(logger.handlers):
        handler.close()
        logger.removeHandler(handler)
        drake.removeHandler(handler)
    if not drake.handlers:
        drake.propagate = True


def write_metrics(out: Path, metrics: dict) -> None:
    """``metrics.json`` (sorted keys)."""
    (out / "metrics.json").write_text(json.dumps(metrics, indent=2, sort_keys=True) + "\n")


def write_state_log(out: Path, result) -> None:
    """``log.npz``: times [s], plant states, the state names (Drake's, units in ``state_units``) and
    the logged signals at the written logs' period; ``step_*`` the per-plant-step series."""
    plant = result.built.handles.plant
    names = np.array(plant.GetStateNames(result.built.handles.model_instance, False))
    units = np.array([_unit(n) for n in names])
    signals = {f"signal_{k}": v for k, v in result.signals.items()}
    steps = {f"step_{k}": v for k, v in result.series.items()}  # every plant step (evaluation.series)
    np.savez_compressed(out / "log.npz", time_s=result.times, state=result.states, state_names=names,
                        state_units=units, **signals, **steps)


_UNITS = {"qw": "1", "qx": "1", "qy": "1", "qz": "1", "x": "m", "y": "m", "z": "m", "q": "rad",
          "wx": "rad/s", "wy": "rad/s", "wz": "rad/s", "vx": "m/s", "vy": "m/s", "vz": "m/s",
          "w": "rad/s", "v": "m/s"}


def _unit(name: str) -> str:
    """Unit of a Drake state name such as ``hub_floating_vx`` or ``arm1_seg1_revolute1_q``."""
    return _UNITS.get(name.rsplit("_", 1)[-1], "")


def write_csv_log(out: Path, result) -> None:
    """``log.csv``: time, plant state and logged signals, with a header of names [units]."""
    plant = result.built.handles.plant
    names = [f"{n} [{_unit(n)}]" for n in plant.GetStateNames(result.built.handles.model_instance, False)]
    columns = [result.times[:, None], result.states]
    header = ["time [s]"] + names
    units = {"control": ["N"] * 6 + ["N m"] * 3, "thrust": ["N"] * 6, "tip_contact": ["N"] * 9 + ["m"] * 9}
    for key, values in result.signals.items():
        if key == "contact_force":  # generalized forces on all 30 velocities: in log.npz only
            continue
        if key == "reference":
            from smors_drake.layout import REFERENCE

            header += [f"reference.{n}" for n in REFERENCE.names()]
        else:
            u = units.get(key, [""] * values.shape[1])
            header += [f"{key}[{k}] [{u[k]}]" for k in range(values.shape[1])]
        columns.append(values)
    np.savetxt(out / "log.csv", np.hstack(columns), delimiter=",", header=",".join(header), comments="",
               fmt="%.9g")


class ConsoleProgress:
    """A progress bar with ETA on stderr for a run longer than ``after_s`` of wall time: one line
    rewritten in place on a terminal, a line per quarter otherwise (batch logs stay short)."""

    def __init__(self, label: str, after_s: float = 2.0, stream=None, unit: str = "s simulated"):
        import sys
        import time

        self.label, self.after_s, self.unit = label, after_s, unit
        self.stream = stream or sys.stderr
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.start = time.perf_counter()
        self.shown, self.quarter = False, 0

    def __call__(self, t: float, total: float) -> None:
        import time

        elapsed = time.perf_counter() - self.start
        if elapsed < self.after_s or total <= 0:
            return
        frac = min(1.0, t / total)
        eta = elapsed * (1 - frac) / frac if frac > 0 else float("nan")
        bar = "#" * int(30 * frac)
        done = f"{t:.2f}/{total:.2f}" if self.unit.startswith("s ") else f"{t:.0f}/{total:.0f}"
        text = f"{self.label} [{bar:<30}] {done} {self.unit}, {elapsed:.0f} s, ~{eta:.0f} s left"
        if self.tty:
            self.stream.write("\r" + text + ("\n" if frac >= 1.0 else ""))
            self.stream.flush()
        elif int(4 * frac) > self.quarter or (frac >= 1.0 and self.quarter < 4):
            self.quarter = int(4 * frac)
            print(text, file=self.stream, flush=True)
        self.shown = True

    def done(self) -> None:
        """End the in-place line (if one was drawn) before other output."""
        if self.shown and self.tty:
            self.stream.write("\n")
            self.stream.flush()
            self.shown = False


SUMMARY_ROWS = (("status", "status", "{}"), ("peak |e_p| [m]", "peak_position_error_m", "{:.3f}"),
                ("peak e_R [deg]", "peak_attitude_error_deg", "{:.1f}"),
                ("rotor energy [J]", "propeller_energy_J", "{:.1f}"),
                ("distance travelled [m]", "distance_travelled_m", "{:.2f}"),
                ("ground impulse share", "ground_impulse_share", "{:.2f}"),
                ("lowest hub / rotor [mm]", None, None),
                ("real-time factor", "realtime_factor", "{:.2f}"))


def summary_table(metrics: dict) -> str:
    """A short table of a run's main results, for the end of ``smors simulate``."""
    lines = []
    for label, key, fmt in SUMMARY_ROWS:
        if key is None:
            hub, rotor = metrics.get("hub_clearance_min_m"), metrics.get("rotor_clearance_min_m")
            if hub is None or rotor is None:
                continue
            text = f"{1000 * hub:.0f} / {1000 * rotor:.0f}"
        else:
            value = metrics.get(key)
            if value is None:
                continue
            text = fmt.format(value)
        lines.append(f"  {label:<24} {text}")
    return "\n".join(lines)
