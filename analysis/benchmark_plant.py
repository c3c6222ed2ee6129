"""Benchmark: the cost of softness.

Real-time factor of a 6 s drop at h = 2 ms of the soft (PCC) plant, of the
same vehicle with rigid (welded) arms, and of the reduced-coordinate plant
(``model.reduced_plant``: the same vehicle in its 12 PCC coordinates, the tips'
hydroelastic spheres in closed form), measured side by side in one run,
interleaved, repeated; medians are printed. Also the cost of one evaluation
of the reduced dynamics. Prints only; nothing here is asserted.

    python analysis/benchmark_plant.py [--repeats 5] [--duration 6] [--time-step H]
"""

import argparse
import statistics
import time
from pathlib import Path

import numpy as np
from pydrake.systems.analysis import Simulator

from smors_drake.diagram import build_diagram, initial_reduced_state, set_initial_state
from smors_drake.model.reduced import ReducedPccModel
from smors_drake.scenario import load_scenario

DROP = Path(__file__).resolve().parents[1] / "diagrams" / "drop.yaml"


def time_drop(arm_model: str, duration: float, h: float) -> float:
    loaded = load_scenario(DROP, duration_s=duration, time_step_s=h)
    loaded.scenario.arm_model = arm_model
    built = build_diagram(loaded)  # the drop is passive
    context = built.diagram.CreateDefaultContext()
    set_initial_state(built, context, initial_reduced_state(loaded))
    simulator = Simulator(built.diagram, context)
    simulator.Initialize()
    start = time.perf_counter()
    simulator.AdvanceTo(duration)
    return duration / (time.perf_counter() - start)


def time_reduced_plant_drop(duration: float, h: float) -> tuple[float, float]:
    """(real-time factor, final hub height [m]) of the drop on the reduced-coordinate plant."""
    from smors_drake.control.law import reduced_state_to_vector
    from smors_drake.model.reduced_plant import bare_reduced_plant

    loaded = load_scenario(DROP, duration_s=duration, time_step_s=h)
    diagram, context, plant = bare_reduced_plant(loaded.true_params, loaded.scenario.plant.settings(),
                                                 reduced_state_to_vector(initial_reduced_state(loaded)))
    pc = plant.GetMyContextFromRoot(context)
    simulator = Simulator(diagram, context)
    simulator.Initialize()
    start = time.perf_counter()
    simulator.AdvanceTo(duration)
    rtf = duration / (time.perf_counter() - start)
    return rtf, float(plant.GetOutputPort("reduced_state").Eval(pc)[2])


def time_reduced(n: int = 2000) -> float:
    loaded = load_scenario(DROP)
    model = ReducedPccModel(loaded.params)
    state = initial_reduced_state(loaded)
    state.nu = np.linspace(-1, 1, 12)
    u = np.full(9, 1.0)
    start = time.perf_counter()
    for _ in range(n):
        model.set_state(state)
        model.forward_dynamics(u)
    return (time.perf_counter() - start) / n


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--duration", type=float, default=6.0)
    parser.add_argument("--time-step", type=float, default=0.002, help="plant step [s] (default: 2 ms)")
    args = parser.parse_args()
    h = args.time_step
    time_reduced_plant_drop(0.01, h)  # compile (numba caches) outside the timing
    soft, rigid, reduced = [], [], []
    for _ in range(args.repeats):
        soft.append(time_drop("pcc", args.duration, h))
        rigid.append(time_drop("rigid", args.duration, h))
        reduced.append(time_reduced_plant_drop(args.duration, h)[0])
    ratios = [r / s for s, r in zip(soft, rigid, strict=True)]
    print(f"drop {args.duration:g} s at h = {h * 1e3:g} ms, {args.repeats} interleaved repeats (medians):")

    def row(name, values):
        every = ", ".join(f"{v:.2f}" for v in values)
        print(f"  {name:<26} real-time factor {statistics.median(values):7.2f}  "
              f"({h / statistics.median(values) * 1e6:6.0f} us per step; all: {every})")

    row("soft PCC plant (SAP)", soft)
    row("rigid-arm plant (SAP)", rigid)
    row("reduced-coordinate plant", reduced)
    print(f"  cost of softness (rigid RTF / soft RTF, per pair) median {statistics.median(ratios):.2f}")
    print(f"  reduced-coordinate plant / soft PCC plant (RTF, per pair) median "
          f"{statistics.median([r / s for s, r in zip(soft, reduced, strict=True)]):.1f}")
    print(f"reduced dynamics: set_state + forward_dynamics(u) {time_reduced() * 1e6:.0f} us per evaluation")


if __name__ == "__main__":
    main()
