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
from pathlib import Path

import numpy as np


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
    for handler in handlers:
        handler.setFormatter(fmt)
        logger.addHandler(handler)
    return logger


def close_run_log(logger: logging.Logger) -> None:
    """Close and detach the handlers of a run log."""
    for handler in list(logger.handlers):
        handler.close()
        logger.removeHandler(handler)


def write_metrics(out: Path, metrics: dict) -> None:
    """``metrics.json`` (sorted keys)."""
    (out / "metrics.json").write_text(json.dumps(metrics, indent=2, sort_keys=True) + "\n")


def write_state_log(out: Path, result) -> None:
    """``log.npz``: times [s], plant states, the state names (Drake's, units in ``state_units``) and
    the logged signals at the written logs' period; ``step_*`` the per-plant-step series."""
    plant = result.built.handles.plant
    names = np.array(plant.GetStateNames(False))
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
    names = [f"{n} [{_unit(n)}]" for n in plant.GetStateNames(False)]
    columns = [result.times[:, None], result.states]
    header = ["time [s]"] + names
    units = {"control": ["N"] * 6 + ["N m"] * 3, "thrust": ["N"] * 6}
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
