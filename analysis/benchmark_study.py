"""Benchmark: the study engines side by side in one run (prints only, never asserted).

    python analysis/benchmark_study.py [--points 8] [--duration 1.0] [--repeats 3]

One Monte Carlo study (the energy-saving gait, ``--points`` samples of ``--duration`` s each)
runs on a 1-worker process pool, a 2-worker process pool and a 2-worker Dask LocalCluster,
into fresh directories, the order rotated between repeats. Printed per repeat and as medians:
wall times, the speed-ups against one worker, whether results.csv is identical on all
three, and the engine's overhead per point: (workers x wall - sum of the points' own wall
times) / points. The LocalCluster's start-up (its worker processes import pydrake and load the
compiled controller) is timed apart and also reported within its wall time.
"""

import argparse
import csv
import statistics
import tempfile
import time
from pathlib import Path

from smors_drake.jobs.engines import DaskEngine, ProcessPoolEngine
from smors_drake.jobs.study import run_study

GAIT = Path(__file__).resolve().parents[1] / "diagrams" / "jump_efficient.yaml"


def _study_file(tmp: Path, points: int, duration: float) -> Path:
    path = tmp / "bench.yaml"
    path.write_text(f"""name: bench
base_scenario: {GAIT}
overrides: ["duration_s={duration}"]
design: !MonteCarlo
  samples: {points}
  seed: 1
  keys:
    - {{key: true_vehicle.hub.mass_kg, kind: uniform, lo: 0.95, hi: 1.05, relative: true}}
    - {{key: vehicle.contact.dynamic_friction, kind: uniform, lo: 0.15, hi: 0.25,
       also_keys: [vehicle.contact.static_friction]}}
""")
    return path


def _rows(out: Path) -> list[dict]:
    with open(out / "results.csv") as f:
        return [{k: v for k, v in r.items() if k not in ("wall_time_s", "realtime_factor")} for r in csv.DictReader(f)]


def _point_walls(out: Path) -> float:
    with open(out / "results.csv") as f:
        return sum(float(r["wall_time_s"]) for r in csv.DictReader(f))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=8)
    parser.add_argument("--duration", type=float, default=1.0, help="simulated seconds per point")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    import smors_drake.jobs.simulate  # noqa: F401  (what the pool's parent imports once)
    from smors_drake.compiled import cache

    cache.warm_up()
    names = ("pool1", "pool2", "dask2")
    walls = {n: [] for n in names}
    overheads = {n: [] for n in names + ("dask2 once started",)}
    setups = []
    for k in range(args.repeats):
        with tempfile.TemporaryDirectory() as tmp:
            tmp = Path(tmp)
            study = _study_file(tmp, args.points, args.duration)
            order = names[k % 3:] + names[:k % 3]
            for name in order:
                engine = {"pool1": lambda: ProcessPoolEngine(1), "pool2": lambda: ProcessPoolEngine(2),
                          "dask2": lambda: DaskEngine(local_workers=2)}[name]()
                start = time.perf_counter()
                with open("/dev/null", "w") as quiet:
                    run_study(study, tmp / name, engine, progress=quiet)
                wall = time.perf_counter() - start
                workers = 1 if name == "pool1" else 2
                walls[name].append(wall)
                overheads[name].append((workers * wall - _point_walls(tmp / name)) / args.points)
                if name == "dask2":
                    setups.append(engine.setup_s)
                    overheads["dask2 once started"].append(
                        (workers * (wall - engine.setup_s) - _point_walls(tmp / name)) / args.points)
            same = _rows(tmp / "pool1") == _rows(tmp / "pool2") == _rows(tmp / "dask2")
        print(f"repeat {k + 1} (order {', '.join(order)}): " + ", ".join(f"{n} {walls[n][-1]:.1f} s" for n in names)
              + f"; speed-up pool2 {walls['pool1'][-1] / walls['pool2'][-1]:.2f}, dask2 "
              f"{walls['pool1'][-1] / walls['dask2'][-1]:.2f}; LocalCluster start {setups[-1]:.1f} s; "
              f"results.csv identical: {same}")
    med = {n: statistics.median(walls[n]) for n in names}
    ratios2 = [a / b for a, b in zip(walls["pool1"], walls["pool2"], strict=True)]
    ratiosd = [a / b for a, b in zip(walls["pool1"], walls["dask2"], strict=True)]
    ratiosd_run = [a / (b - s) for a, b, s in zip(walls["pool1"], walls["dask2"], setups, strict=True)]
    print(f"{args.points} points of {args.duration:g} s, medians of {args.repeats}: 1 worker {med['pool1']:.1f} s, "
          f"2-worker pool {med['pool2']:.1f} s (speed-up {statistics.median(ratios2):.2f}), 2-worker LocalCluster "
          f"{med['dask2']:.1f} s (speed-up {statistics.median(ratiosd):.2f}; without its "
          f"{statistics.median(setups):.1f} s start {statistics.median(ratiosd_run):.2f})")
    print("engine overhead per point [s], medians: " + ", ".join(
        f"{n} {statistics.median(v):.3f}" for n, v in overheads.items()))


if __name__ == "__main__":
    main()
