"""Benchmark: the cost of softness.

Real-time factor of a 6 s drop at h = 2 ms of the soft (PCC) plant and of the
same vehicle with rigid (welded) arms, measured side by side in one run,
interleaved, repeated; medians are printed. Also the cost of one evaluation
of the reduced dynamics. Prints only; nothing here is asserted.

    python analysis/benchmark_plant.py [--repeats 5] [--duration 6]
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


def time_drop(arm_model: str, duration: float) -> float:
    loaded = load_scenario(DROP, duration_s=duration)
    loaded.scenario.arm_model = arm_model
    built = build_diagram(loaded)  # the drop is passive
    context = built.diagram.CreateDefaultContext()
    set_initial_state(built, context, initial_reduced_state(loaded))
    simulator = Simulator(built.diagram, context)
    simulator.Initialize()
    start = time.perf_counter()
    simulator.AdvanceTo(duration)
    return duration / (time.perf_counter() - start)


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
    args = parser.parse_args()
    soft, rigid = [], []
    for _ in range(args.repeats):
        soft.append(time_drop("pcc", args.duration))
        rigid.append(time_drop("rigid", args.duration))
    ratios = [r / s for s, r in zip(soft, rigid, strict=True)]
    print(f"drop {args.duration:g} s at h = 2 ms, {args.repeats} interleaved repeats (medians):")
    print(f"  soft PCC plant   real-time factor {statistics.median(soft):6.2f}   (all: "
          + ", ".join(f"{v:.2f}" for v in soft) + ")")
    print(f"  rigid-arm plant  real-time factor {statistics.median(rigid):6.2f}   (all: "
          + ", ".join(f"{v:.2f}" for v in rigid) + ")")
    print(f"  cost of softness (rigid RTF / soft RTF, per pair) median {statistics.median(ratios):.2f}")
    print(f"reduced dynamics: set_state + forward_dynamics(u) {time_reduced() * 1e6:.0f} us per evaluation")


if __name__ == "__main__":
    main()
