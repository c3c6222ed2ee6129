"""Benchmark: one scenario simulated by two (or more) checkouts of the toolbox, side by side in one run.

    python analysis/benchmark_commits.py OLD_CHECKOUT [NEW_CHECKOUT] [--scenario diagrams/jump.yaml]
        [--repeats 5] [--set KEY=VALUE ...]

A checkout is a folder with ``smors_drake/`` (e.g. ``git worktree add /tmp/old faa326e``); without a second
one, this checkout is the new one. Each repeat runs every checkout once, in turn (the order rotates), in
a fresh process with ``PYTHONPATH`` at that checkout. A process first simulates 0.05 s (imports, numba
caches, the first trim), then times the scenario's whole run: its CPU time per plant step and its
real-time factor. Printed: each checkout's medians, and the median over repeats of each one's CPU per
step relative to the first checkout's. The scenario file is the checkout's own (``--scenario`` is relative
to each checkout), so a changed file format is read by the code that knows it. Prints only.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

CHILD = """
import json, sys, time
import matplotlib
matplotlib.use("Agg")
from smors_drake.scenario import load_scenario
from smors_drake.diagram import build_diagram
from smors_drake.simulate import run
path, overrides = sys.argv[1], json.loads(sys.argv[2])
warm = load_scenario(path, duration_s=0.05, overrides=overrides)
run(warm, build_diagram(warm))
loaded = load_scenario(path, overrides=overrides)
built = build_diagram(loaded)
cpu = time.process_time()
result = run(loaded, built)
cpu = time.process_time() - cpu
steps = round(result.sim_time_s / loaded.time_step_s)
print(json.dumps({"us_per_step": 1e6 * cpu / steps, "rtf": result.realtime_factor, "status": result.status}))
"""


def time_once(checkout: Path, scenario: str, overrides: list[str]) -> dict:
    env = dict(os.environ, PYTHONPATH=str(checkout), MPLBACKEND="Agg")
    out = subprocess.run([sys.executable, "-c", CHILD, str(checkout / scenario), json.dumps(overrides)],
                         capture_output=True, text=True, env=env, cwd=checkout, check=False)
    if out.returncode != 0:
        raise SystemExit(f"{checkout}: the run failed:\n{out.stderr[-2000:]}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("checkouts", nargs="+", type=Path, help="folders holding smors_drake/ (the first: reference)")
    parser.add_argument("--scenario", default="diagrams/jump.yaml", help="relative to each checkout")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="override (repeatable)")
    args = parser.parse_args()
    checkouts = [c.resolve() for c in args.checkouts] + ([ROOT] if len(args.checkouts) == 1 else [])
    for c in checkouts:
        if not (c / "smors_drake").is_dir():
            raise SystemExit(f"{c}: no smors_drake/ here")
    runs = {c: [] for c in checkouts}
    for k in range(args.repeats):
        order = checkouts[k % len(checkouts):] + checkouts[:k % len(checkouts)]
        for c in order:
            runs[c].append(time_once(c, args.scenario, args.set))
        print(f"repeat {k + 1}: " + ", ".join(f"{c.name} {runs[c][-1]['us_per_step']:.0f} us/step" for c in checkouts),
              flush=True)
    first = checkouts[0]
    print(f"\n{args.scenario}, medians of {args.repeats} (CPU time per plant step; real-time factor):")
    for c in checkouts:
        ratio = statistics.median(a["us_per_step"] / b["us_per_step"]
                                  for a, b in zip(runs[c], runs[first], strict=True))
        statuses = sorted({r["status"] for r in runs[c]})
        print(f"  {str(c):<40} {statistics.median(r['us_per_step'] for r in runs[c]):7.1f} us per step, "
              f"{statistics.median(r['rtf'] for r in runs[c]):.2f}x real time, {ratio:.3f} of the first; "
              f"status {', '.join(statuses)}")


if __name__ == "__main__":
    main()
