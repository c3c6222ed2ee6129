"""Benchmark: the grasp job (diagrams/grasp.yaml) beside the main job, and where the grasp's time goes.

    python analysis/benchmark_grasp.py [--repeats 3]

Interleaved in one run, ``--repeats`` times each: the main job (diagrams/jump.yaml, the reduced plant), the
main job on the MultibodyPlant (its converged 0.5 ms step) and the grasp (the MultibodyPlant at 2 ms, the
ball in hydroelastic contact with the arms). Printed: the real-time factor, the CPU time of the process per
plant step and per simulated second (medians), and, for the grasp, the CPU per plant step in each phase of
its plan (simulated phase by phase with ``Simulator.AdvanceTo``: the free flight against the phases where
the ball touches the arms or the ground). Prints only; nothing here is asserted.
"""

import argparse
import statistics
import time
from pathlib import Path

from smors_drake.scenario import MULTIBODY_PLANT, load_scenario
from smors_drake.simulate import run

DIAGRAMS = Path(__file__).resolve().parents[1] / "diagrams"
CONFIGS = {
    "jump, reduced plant (the main job)": (DIAGRAMS / "jump.yaml", []),
    "jump, MultibodyPlant 0.5 ms": (DIAGRAMS / "jump.yaml", list(MULTIBODY_PLANT)),
    "grasp, MultibodyPlant 2 ms (the grasp job)": (DIAGRAMS / "grasp.yaml", []),
}


def phase_costs(path) -> dict:
    """CPU seconds per plant step in each phase of the grasp's plan (one simulation, advanced phase by phase)."""
    from pydrake.systems.analysis import Simulator

    from smors_drake.control.pick_and_place import PHASES
    from smors_drake.diagram import build_diagram, initial_reduced_state, set_initial_state

    loaded = load_scenario(path)
    built = build_diagram(loaded)
    plan = built.systems["pick_and_place_plan"]
    simulator = Simulator(built.diagram)
    context = simulator.get_mutable_context()
    set_initial_state(built, context, initial_reduced_state(loaded, built.trim))
    simulator.Initialize()
    h = loaded.time_step_s
    out = {}
    for name in PHASES:
        t0, t1 = plan.start_of(name), min(plan.end_of(name), loaded.scenario.duration_s)
        cpu = time.process_time()
        simulator.AdvanceTo(t1)
        out[name] = (time.process_time() - cpu) / max(1.0, round((t1 - t0) / h))
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    import matplotlib

    matplotlib.use("Agg")
    from smors_drake.compiled import cache

    cache.warm_up()
    rtf = {name: [] for name in CONFIGS}
    us_per_step = {name: [] for name in CONFIGS}
    cpu_per_s = {name: [] for name in CONFIGS}
    for k in range(args.repeats):
        names = list(CONFIGS)
        names = names[k % len(names):] + names[:k % len(names)]
        for name in names:
            path, overrides = CONFIGS[name]
            loaded = load_scenario(path, overrides=overrides)
            cpu = time.process_time()
            result = run(loaded)
            cpu = time.process_time() - cpu
            assert result.status == "ok", (name, result.status, result.error)
            steps = round(result.sim_time_s / loaded.time_step_s)
            rtf[name].append(result.realtime_factor)
            us_per_step[name].append(1e6 * cpu / steps)
            cpu_per_s[name].append(cpu / result.sim_time_s)
    print(f"medians of {args.repeats} (interleaved)")
    print(f"{'configuration':46s} {'real time':>10s} {'CPU/step':>10s} {'CPU per sim s':>14s}")
    for name in CONFIGS:
        print(f"{name:46s} {statistics.median(rtf[name]):9.2f}x {statistics.median(us_per_step[name]):8.0f} us "
              f"{statistics.median(cpu_per_s[name]):12.2f} s")
    base = list(CONFIGS)[0]
    for name in list(CONFIGS)[1:]:
        ratios = [a / b for a, b in zip(cpu_per_s[name], cpu_per_s[base], strict=True)]
        print(f"CPU per simulated second, {name} / {base}: {statistics.median(ratios):.2f}")
    phases = [phase_costs(CONFIGS["grasp, MultibodyPlant 2 ms (the grasp job)"][0]) for _ in range(args.repeats)]
    print("grasp, CPU per plant step by phase (medians):")
    for name in phases[0]:
        print(f"  {name:10s} {1e6 * statistics.median(p[name] for p in phases):8.0f} us")


if __name__ == "__main__":
    main()
