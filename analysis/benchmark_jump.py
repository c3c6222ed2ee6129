"""Benchmark: the main job (diagrams/jump.yaml) at its default, against the MultibodyPlant and the old
default, and what writing its outputs costs.

    python analysis/benchmark_jump.py [--repeats 3] [--duration 4.0]

Interleaved in one run, ``--repeats`` times each: the jump on the MultibodyPlant as it was simulated
before issue #12's convergence work (h = 0.25 ms, 7.5 mm tip mesh) and at its converged step (h = 0.5
ms, 3.75 mm tip mesh: analysis/step_size_study.py), and on the reduced-coordinate plant (the default,
``plant.kind: !ReducedCoordinates``) at 0.5 ms in two integration substeps (the default: converged by the rule), at
0.25 ms (converged) and at 0.5 ms without substeps (not converged); all with the zero-delay control
hold. Printed: real-time factor of the simulation, CPU time of the process per plant step and per
simulated second (medians; the CPU time is less sensitive to other load on a shared machine), each
configuration's CPU per simulated second relative to the first (median of the per-repeat ratios),
and, for the default, the wall time of each output the job writes (``jobs.simulate.write_run_outputs``
with its timing dict: the job's own code, log.csv included as ``--csv`` writes it), medians.
Prints only; nothing here is asserted.
"""

import argparse
import statistics
import tempfile
import time
from pathlib import Path

from smors_drake.diagram import build_diagram
from smors_drake.jobs.simulate import write_run_outputs
from smors_drake.scenario import MULTIBODY_PLANT, load_scenario
from smors_drake.simulate import run

JUMP = Path(__file__).resolve().parents[1] / "diagrams" / "jump.yaml"
OLD_MESH = "vehicle.contact.tip_mesh_resolution_m=0.0075"
CONFIGS = {
    "MultibodyPlant, h 0.25 ms, 7.5 mm tips (before)": [*MULTIBODY_PLANT, "plant.time_step_s=0.00025", OLD_MESH],
    "MultibodyPlant, h 0.5 ms, 3.75 mm tips (converged)": list(MULTIBODY_PLANT),
    "reduced plant, h 0.5 ms, 2 substeps (default)": [],
    "reduced plant, h 0.25 ms (converged)": ["plant.kind.substeps=1", "plant.time_step_s=0.00025"],
    "reduced plant, h 0.5 ms (not converged)": ["plant.kind.substeps=1"],
}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--duration", type=float, default=4.0, help="simulated seconds (the job's: 4)")
    args = parser.parse_args()
    import matplotlib

    matplotlib.use("Agg")
    from smors_drake.compiled import cache

    cache.warm_up()
    rtf = {name: [] for name in CONFIGS}
    build = {name: [] for name in CONFIGS}
    us_per_step = {name: [] for name in CONFIGS}  # CPU time of the process per plant step (less load-sensitive)
    cpu_per_s = {name: [] for name in CONFIGS}  # CPU time per simulated second
    outputs = []
    for k in range(args.repeats):
        names = list(CONFIGS)
        names = names[k % len(names):] + names[:k % len(names)]
        for name in names:
            loaded = load_scenario(JUMP, duration_s=args.duration, overrides=CONFIGS[name])
            start = time.perf_counter()
            built = build_diagram(loaded)
            build[name].append(time.perf_counter() - start)
            cpu = time.process_time()
            result = run(loaded, built)
            cpu = time.process_time() - cpu
            rtf[name].append(result.realtime_factor)
            us_per_step[name].append(1e6 * cpu / round(result.sim_time_s / loaded.time_step_s))
            cpu_per_s[name].append(cpu / result.sim_time_s)
            if name.endswith("(default)"):
                with tempfile.TemporaryDirectory() as tmp:
                    timings = {}
                    write_run_outputs(Path(tmp), result, csv=True, timings=timings)
                    outputs.append(timings)
        print(f"repeat {k + 1}: " + ", ".join(f"{n} {rtf[n][-1]:.2f}x ({us_per_step[n][-1]:.0f} us CPU per step)"
                                              for n in CONFIGS), flush=True)
    base = next(iter(CONFIGS))
    print(f"\njump.yaml, {args.duration:g} s, medians of {args.repeats} (real-time factor of the simulation; "
          "build = diagram build):")
    for name in CONFIGS:
        ratio = statistics.median(a / b for a, b in zip(cpu_per_s[name], cpu_per_s[base], strict=True))
        print(f"  {name:<52} {statistics.median(rtf[name]):.2f}x real time, {statistics.median(us_per_step[name]):.0f} "
              f"us CPU per plant step, {statistics.median(cpu_per_s[name]):.2f} s CPU per simulated s "
              f"({ratio:.2f} of the first), build {statistics.median(build[name]):.2f} s")
    print("outputs of the default configuration [s], medians: " + ", ".join(
        f"{key} {statistics.median(o[key] for o in outputs):.2f}" for key in outputs[0])
          + f"; all {statistics.median(sum(o.values()) for o in outputs):.2f}")


if __name__ == "__main__":
    main()
