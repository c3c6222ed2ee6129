"""Benchmark: one hover linearisation of the soft vehicle (trim + open and closed loop).

    python analysis/benchmark_linearize.py [--repeats 5]

Start-up (imports, building the systems once) is excluded by timing repeated calls
after a first one; medians printed. Prints only.
"""

import argparse
import statistics
import time
from pathlib import Path

from smors_drake.evaluation.linearization import linearize_hover
from smors_drake.scenario import load_scenario

HOVER = Path(__file__).resolve().parents[1] / "diagrams" / "hover.yaml"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    loaded = load_scenario(HOVER)
    gains = loaded.scenario.controller.gains
    linearize_hover(loaded.params, gains)  # warm-up
    times = []
    for _ in range(args.repeats):
        start = time.perf_counter()
        linearize_hover(loaded.params, gains)
        times.append(time.perf_counter() - start)
    print(f"hover linearisation (trim + open loop + closed loop + controller gain): median "
          f"{statistics.median(times) * 1e3:.0f} ms over {args.repeats} (all: "
          + ", ".join(f"{t * 1e3:.0f}" for t in times) + " ms)")


if __name__ == "__main__":
    main()
