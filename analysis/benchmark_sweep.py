"""Benchmark: speed-up of a 4-point energy sweep with 2 workers against 1, in one run.

    python analysis/benchmark_sweep.py [--distance 5] [--repeats 3]

Both sweeps run the same points into fresh temporary directories, one after the
other (alternating which goes first), repeated after one-time imports; the
speed-up is the ratio of their wall times per pair, median printed. Prints only.
"""

import argparse
import statistics
import tempfile
import time
from pathlib import Path

from smors_drake.jobs.sweep import run_energy_sweep

JUMP = Path(__file__).resolve().parents[1] / "diagrams" / "jump.yaml"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--distance", type=float, default=5.0, help="forward distance per point [m]")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    # what the sweep imports and compiles once per parent process, before any timing
    import smors_drake.jobs.simulate  # noqa: F401
    from smors_drake.compiled import cache

    cache.warm_up()
    ratios = []
    for k in range(args.repeats):
        with tempfile.TemporaryDirectory() as tmp:
            sweep = Path(tmp) / "sweep.yaml"
            sweep.write_text(f"name: energy_sweep\nbase_scenario: {JUMP}\ngravity_fractions: [0.0, 0.3, 0.6, 1.0]\n"
                             f"forward_distance_m: {args.distance}\n")
            walls = {}
            for workers in ((1, 2) if k % 2 == 0 else (2, 1)):  # alternate which runs first
                start = time.perf_counter()
                run_energy_sweep(sweep, Path(tmp) / f"w{workers}", workers, progress=open("/dev/null", "w"))
                walls[workers] = time.perf_counter() - start
            same = (Path(tmp) / "w1" / "energy.csv").read_text() == (Path(tmp) / "w2" / "energy.csv").read_text()
        ratios.append(walls[1] / walls[2])
        print(f"4-point energy sweep, {args.distance:g} m per point: 1 worker {walls[1]:.1f} s, 2 workers "
              f"{walls[2]:.1f} s, speed-up {ratios[-1]:.2f} (energy.csv identical: {same})")
    print(f"speed-up, median of {args.repeats}: {statistics.median(ratios):.2f}")


if __name__ == "__main__":
    main()
