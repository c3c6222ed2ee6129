"""Run a scenario: returns data, writes nothing.

The diagram logs the plant state and the actuator signals at every plant step. Every
``CHECK_INTERVAL_S`` of simulated time the new samples are turned into the per-step
series of ``evaluation.series`` (what the metrics are computed from), judged against the
scenario's limits, and thinned to the written logs' period; so metrics never depend on
``log_period_s`` and memory grows with the written logs, not with the plant steps.

A run ends with status ``ok``, ``lost_tracking`` or ``ground_strike`` (a limit met; with
``limits.stop`` at once), ``diverged`` (non-finite state or a solver failure) or
``interrupted`` (Ctrl-C); in every case the logs up to the end are kept.
"""

import contextlib
import dataclasses
import signal
import threading
import time

import numpy as np
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator

from smors_drake.diagram import BuiltDiagram, build_diagram, initial_reduced_state, set_initial_state
from smors_drake.evaluation.series import first_failure, step_series
from smors_drake.scenario import LoadedScenario

# Simulated time between checks of the state [s]: a diverging or failing run stops within
# this much of its first bad state.
CHECK_INTERVAL_S = 0.05


@dataclasses.dataclass
class SimResult:
    """Time series of one run and how it ended."""

    loaded: LoadedScenario
    built: BuiltDiagram
    times: np.ndarray  # (N,) s, the written logs' samples (every log_period_s, and the last one)
    states: np.ndarray  # (N, nx) plant state [q; v] at ``times``
    wall_time_s: float
    status: str  # evaluation.series.STATUSES
    error: str = ""
    sim_time_s: float = 0.0  # simulated time reached [s]
    signals: dict = dataclasses.field(default_factory=dict)  # logger name -> (N, n) samples at ``times``
    series: dict = dataclasses.field(default_factory=dict)  # per plant step (evaluation.series.step_series)
    failure_time_s: float | None = None  # when a limit was first met

    @property
    def realtime_factor(self) -> float:
        return self.sim_time_s / self.wall_time_s if self.wall_time_s > 0 else float("nan")


def _take(loggers: dict, context) -> tuple[np.ndarray, dict]:
    """(times, name -> (n, k) samples) logged since the last call; the logs are cleared."""
    out, times = {}, None
    for name, logger in loggers.items():
        log = logger.FindLog(context)
        times = log.sample_times().copy() if times is None else times
        out[name] = log.data().T.copy()
        log.Clear()
    n = min([len(times)] + [len(v) for v in out.values()])
    return times[:n], {k: v[:n] for k, v in out.items()}


@contextlib.contextmanager
def _deferred_interrupt():
    """Within the block, a first Ctrl-C only sets the returned flag (the loop stops at its next check,
    never inside Drake or the compiled law, where a KeyboardInterrupt comes out as a ``SystemError``);
    a second one raises at once. Outside the main thread (a Dask worker) nothing is changed."""
    flag = threading.Event()
    if threading.current_thread() is not threading.main_thread() or signal.getsignal(signal.SIGINT) in (
            signal.SIG_IGN, None):
        yield flag
        return

    def handler(signum, frame):
        if flag.is_set():
            raise KeyboardInterrupt
        flag.set()

    previous = signal.signal(signal.SIGINT, handler)
    try:
        yield flag
    finally:
        signal.signal(signal.SIGINT, previous)


def _concatenate(chunks: list[dict]) -> dict:
    if not chunks:
        return {}
    return {k: np.concatenate([c[k] for c in chunks]) for k in chunks[0]}


def run(loaded: LoadedScenario, built: BuiltDiagram | None = None, progress=None) -> SimResult:
    """Simulate ``loaded`` for its duration (see the module docstring for how it ends); writes nothing.

    ``built``: its diagram (``build_diagram``), built here if not given. ``progress``: optional
    callable(t_reached, duration) called at every check. ``smors_drake.simulate_scenario`` is this function.

    Example::

        from smors_drake import load_scenario, simulate_scenario

        result = simulate_scenario(load_scenario("diagrams/step.yaml", duration_s=1.0))
        print(result.status, result.series["position_error_m"].max())
    """
    built = built or build_diagram(loaded)
    with _deferred_interrupt() as interrupt:
        return _run(loaded, built, progress, interrupt)


def _run(loaded: LoadedScenario, built: BuiltDiagram, progress, interrupt: threading.Event) -> SimResult:
    diagram = built.diagram
    context = diagram.CreateDefaultContext()
    set_initial_state(built, context, initial_reduced_state(loaded, built.trim))
    simulator = Simulator(diagram, context)
    ApplySimulatorConfig(loaded.scenario.simulator, simulator)
    simulator.Initialize()
    plant = built.handles.plant
    h = loaded.time_step_s
    stride = max(1, round(loaded.log_period_s / h))
    limits = loaded.scenario.limits
    loggers = {"__state__": built.state_logger, **built.loggers}
    T = loaded.scenario.duration_s
    status, error, failure_time = "ok", "", None
    kept, series_chunks = [], []
    wall = 0.0
    t = 0.0
    done = False
    chunk_index, last_logged = 0, -np.inf
    while not done:
        final = t >= T - 1e-12
        if final:
            if last_logged >= T - 0.5 * h:  # the periodic publish at t = T happened
                break
            diagram.ForcedPublish(context)  # else log the final state (T is not a whole number of steps)
        else:
            chunk_index += 1
            t_next = min(T, chunk_index * CHECK_INTERVAL_S)  # no drift: the last target is T itself
            start = time.perf_counter()
            try:
                simulator.AdvanceTo(t_next)
            except RuntimeError as e:
                status, error = "diverged", f"solver failed between t = {t:.4f} s and {t_next:.4f} s: {e}"
            except KeyboardInterrupt:
                interrupt.set()
            if interrupt.is_set() and status != "diverged":
                earlier = f" (after {status}: {error})" if status != "ok" else ""
                status, error = "interrupted", f"interrupted (Ctrl-C) at t = {context.get_time():.4f} s{earlier}"
            wall += time.perf_counter() - start
        times, data = _take(loggers, context)
        states = data.pop("__state__")
        finite = np.all(np.isfinite(states), axis=1)
        for v in data.values():
            finite &= np.all(np.isfinite(v), axis=1)
        if not finite.all():
            bad = int(np.flatnonzero(~finite)[0])
            names = plant.GetStateNames(False)
            columns = np.flatnonzero(~np.isfinite(states[bad]))
            status = "diverged"
            error = (f"non-finite state at t = {times[bad]:.4f} s: "
                     + (", ".join(names[k] for k in columns[:5]) if len(columns) else "a logged signal"))
            times, states, data = times[:bad], states[:bad], {k: v[:bad] for k, v in data.items()}
        if len(times):
            chunk = step_series(loaded, built, times, states, data)
            # a run that diverged is judged on the samples it reached: with stop, a limit met before the
            # divergence ended the run there (the solver's failure after it is kept in the message)
            judge = status == "ok" or (status == "diverged" and limits.stop)
            failure = first_failure(chunk, limits) if judge else None
            if failure is not None:
                later = f" (then, past the stop: {error})" if status == "diverged" else ""
                status, failure_time, error = failure[0], failure[1], failure[2] + later
                if limits.stop:
                    keep = times <= failure_time + 1e-12
                    times, states = times[keep], states[keep]
                    data = {k: v[keep] for k, v in data.items()}
                    chunk = {k: v[keep] for k, v in chunk.items()}
            series_chunks.append(chunk)
            steps = np.rint(times / h).astype(np.int64)
            thin = (steps % stride) == 0
            kept.append({"times": times[thin], "states": states[thin], **{k: v[thin] for k, v in data.items()},
                         "__last__": (times[-1:], states[-1:], {k: v[-1:] for k, v in data.items()})})
        t_reached = float(times[-1]) if len(times) else t
        last_logged = max(last_logged, t_reached)
        if progress is not None:
            progress(t_reached, T)
        if status in ("diverged", "interrupted") or (status != "ok" and limits.stop):
            t = t_reached
            break
        done = final
        if not final:
            t = t_next
    times = np.concatenate([k["times"] for k in kept]) if kept else np.zeros(0)
    states = np.concatenate([k["states"] for k in kept]) if kept else np.zeros((0, built.handles.nx))
    signals = {name: np.concatenate([k[name] for k in kept]) for name in built.loggers} if kept else {}
    if kept:  # the last sample of the run is always in the written logs
        last_t, last_x, last_sig = kept[-1]["__last__"]
        if not len(times) or times[-1] < last_t[0] - 1e-12:
            times, states = np.concatenate([times, last_t]), np.concatenate([states, last_x])
            signals = {k: np.concatenate([v, last_sig[k]]) for k, v in signals.items()}
    return SimResult(loaded, built, times, states, wall, status, error, sim_time_s=t, signals=signals,
                     series=_concatenate(series_chunks), failure_time_s=failure_time)
