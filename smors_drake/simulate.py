"""Run a scenario: returns data, writes nothing."""

import dataclasses
import time

import numpy as np
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator

from smors_drake.diagram import BuiltDiagram, build_diagram, initial_reduced_state, set_initial_state
from smors_drake.scenario import LoadedScenario

# Simulated time between finiteness checks of the state [s]: a diverging run
# stops within this much of the first non-finite state.
CHECK_INTERVAL_S = 0.05


class SimulationDiverged(RuntimeError):
    """The state became non-finite or the solver failed; the log up to then is kept."""


@dataclasses.dataclass
class SimResult:
    """Time series of one run and how it ended."""

    loaded: LoadedScenario
    built: BuiltDiagram
    times: np.ndarray  # (N,) s
    states: np.ndarray  # (N, nx) plant state [q; v]
    wall_time_s: float
    status: str  # "ok" or "diverged"
    error: str = ""
    sim_time_s: float = 0.0  # simulated time reached [s]
    signals: dict = dataclasses.field(default_factory=dict)  # logger name -> (N, n) samples at ``times``

    @property
    def realtime_factor(self) -> float:
        return self.sim_time_s / self.wall_time_s if self.wall_time_s > 0 else float("nan")


def run(loaded: LoadedScenario, built: BuiltDiagram | None = None) -> SimResult:
    """Simulate ``loaded`` for its duration; a divergence returns status "diverged"."""
    built = built or build_diagram(loaded)
    diagram = built.diagram
    context = diagram.CreateDefaultContext()
    set_initial_state(built, context, initial_reduced_state(loaded, built.trim))
    simulator = Simulator(diagram, context)
    ApplySimulatorConfig(loaded.scenario.simulator, simulator)
    simulator.Initialize()
    plant = built.handles.plant
    plant_context = plant.GetMyContextFromRoot(context)
    T = loaded.scenario.duration_s
    status, error = "ok", ""
    wall = 0.0
    t = 0.0
    while t < T - 1e-12:
        t_next = min(T, t + CHECK_INTERVAL_S)
        start = time.perf_counter()
        try:
            simulator.AdvanceTo(t_next)
        except RuntimeError as e:
            wall += time.perf_counter() - start
            status, error = "diverged", f"solver failed between t = {t:.4f} s and {t_next:.4f} s: {e}"
            break
        wall += time.perf_counter() - start
        x = plant.GetPositionsAndVelocities(plant_context)
        if not np.all(np.isfinite(x)):
            bad = np.flatnonzero(~np.isfinite(x))
            names = plant.GetStateNames(False)
            status = "diverged"
            error = (
                f"non-finite state at t <= {t_next:.4f} s (last finite check at t = {t:.4f} s): "
                + ", ".join(names[k] for k in bad[:5])
            )
            break
        t = t_next
    log = built.state_logger.FindLog(context)
    times, states = log.sample_times(), log.data().T
    signals = {name: lg.FindLog(context).data().T for name, lg in built.loggers.items()}
    n = min([len(times)] + [len(v) for v in signals.values()])
    times, states = times[:n], states[:n]
    signals = {k: v[:n] for k, v in signals.items()}
    if status != "ok":
        finite = np.all(np.isfinite(states), axis=1)
        times, states = times[finite], states[finite]
        signals = {k: v[finite] for k, v in signals.items()}
    return SimResult(loaded, built, times, states, wall, status, error, sim_time_s=t, signals=signals)
