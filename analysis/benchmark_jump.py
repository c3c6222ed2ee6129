"""Benchmark: the main job (diagrams/jump.yaml at its default step), its plant's contact settings side
by side, and what writing its outputs costs.

    python analysis/benchmark_jump.py [--repeats 3] [--duration 4.0]

Interleaved in one run, ``--repeats`` times each: the jump with the contact settings of before
(``hydroelastic_with_fallback``, the hub and rotor discs paired with the ground), with strict
``hydroelastic`` only, and with today's defaults (strict, tips only: ``plant.body_ground_contact:
auto`` under limits that stop at a ground strike). Printed: real-time factor of the simulation
and CPU time of the process per plant step (medians; the CPU time is less sensitive to other
load on a shared machine), each configuration's CPU-time ratio to the first (median of the
per-repeat ratios), whether their logged states are bit-identical, and, for the defaults, the
wall time of each output the job writes (medians).
Prints only; nothing here is asserted.
"""

import argparse
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from smors_drake.diagram import build_diagram
from smors_drake.evaluation.metrics import run_metrics
from smors_drake.jobs.rundir import write_csv_log, write_metrics, write_state_log
from smors_drake.reports.html import write_figure_list, write_run_report
from smors_drake.reports.replay import write_replay
from smors_drake.scenario import load_scenario
from smors_drake.simulate import run

JUMP = Path(__file__).resolve().parents[1] / "diagrams" / "jump.yaml"
CONFIGS = {
    "fallback, hub+rotors+tips": ["plant.contact_model=hydroelastic_with_fallback", "plant.body_ground_contact=always"],
    "strict, hub+rotors+tips": ["plant.contact_model=hydroelastic", "plant.body_ground_contact=always"],
    "strict, tips only (default)": [],
}


def _outputs(result, out: Path) -> dict:
    """Wall time [s] of each output of ``smors simulate``, written as the job writes them."""
    times = {}

    def timed(name, f):
        start = time.perf_counter()
        value = f()
        times[name] = time.perf_counter() - start
        return value

    timed("log.npz", lambda: write_state_log(out, result))
    metrics = timed("metrics", lambda: {"job": "simulate"} | run_metrics(result))
    write_metrics(out, metrics)
    timed("log.csv", lambda: write_csv_log(out, result))
    timed("diagram.dot", lambda: (out / "diagram.dot").write_text(result.built.diagram.GetGraphvizString(max_depth=1)))
    s = result.loaded.scenario
    source = s.reference if s.reference is not None else s.controller
    figures = timed("figures", lambda: source.figures(result, metrics, out))
    timed("replay.html", lambda: write_replay(result, out / "replay.html"))
    write_figure_list(out, figures)
    timed("report.html", lambda: write_run_report(out))
    return times


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--duration", type=float, default=4.0, help="simulated seconds (the job's: 4)")
    args = parser.parse_args()
    import matplotlib

    matplotlib.use("Agg")
    from smors_drake.control import compiled_law

    compiled_law.warm_up()
    rtf = {name: [] for name in CONFIGS}
    build = {name: [] for name in CONFIGS}
    us_per_step = {name: [] for name in CONFIGS}  # CPU time of the process per plant step (less load-sensitive)
    outputs = []
    states = {}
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
            states[name] = result.states
            if name.endswith("(default)"):
                with tempfile.TemporaryDirectory() as tmp:
                    outputs.append(_outputs(result, Path(tmp)))
        print(f"repeat {k + 1}: " + ", ".join(f"{n} {rtf[n][-1]:.2f}x ({us_per_step[n][-1]:.0f} us CPU per step)"
                                              for n in CONFIGS), flush=True)
    base = next(iter(CONFIGS))
    print(f"\njump.yaml, {args.duration:g} s at its default step, medians of {args.repeats} (real-time factor of the "
          "simulation; build = diagram build):")
    for name in CONFIGS:
        ratio = statistics.median(a / b for a, b in zip(us_per_step[name], us_per_step[base], strict=True))
        same = np.array_equal(states[name], states[base])
        print(f"  {name:<30} {statistics.median(rtf[name]):.2f}x real time, {statistics.median(us_per_step[name]):.0f} "
              f"us CPU per plant step ({ratio:.2f} of the first), build "
              f"{statistics.median(build[name]):.2f} s, states bit-identical to the first: {same}")
    print("outputs of the default configuration [s], medians: " + ", ".join(
        f"{key} {statistics.median(o[key] for o in outputs):.2f}" for key in outputs[0])
          + f"; all {statistics.median(sum(o.values()) for o in outputs):.2f}")


if __name__ == "__main__":
    main()
