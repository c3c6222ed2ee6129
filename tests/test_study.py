"""Design studies (``smors study``): expansion, validation, engines, resume, the optimiser, and the
physics the robustness study adds (model error, a gust, a noisy state estimate)."""

import csv
import json
import math
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from smors_drake.jobs import study_definition as S
from smors_drake.jobs.engines import Engine
from smors_drake.jobs.study import run_study
from smors_drake.yaml_io import ParameterError

ROOT = Path(__file__).resolve().parents[1]
DIAGRAMS = ROOT / "diagrams"


def _write(tmp_path, name, text) -> Path:
    path = tmp_path / name
    path.write_text(text.replace("BASE", str(DIAGRAMS)))
    return path


GRID = """
name: g
base_scenario: BASE/hover.yaml
overrides: ["duration_s=0.2"]
design: !Grid
  axes:
    - {key: vehicle.rotor.tilt_rad, values: [0.55, 0.611]}
    - {key: controller.gains.k_p, choices: ["[2.25, 2.25, 2.25]", "[4.0, 4.0, 4.0]", "[9.0, 9.0, 9.0]"]}
"""

MC = """
name: mc
base_scenario: BASE/hover.yaml
overrides: ["duration_s=0.2"]
design: !MonteCarlo
  samples: SAMPLES
  seed: 7
  keys:
    - {key: true_vehicle.hub.mass_kg, kind: uniform, lo: 0.9, hi: 1.1, relative: true}
    - {key: true_vehicle.hub.inertia_kgm2, kind: uniform, lo: 0.9, hi: 1.1, relative: true}
    - {key: true_vehicle.hub.com_offset_m, kind: normal, mean: 0.0, std: 0.002, lo: -0.005, hi: 0.005,
       per_element: true}
    - {key: vehicle.contact.dynamic_friction, kind: loguniform, lo: 0.1, hi: 1.0,
       also_keys: [vehicle.contact.static_friction]}
"""


def test_grid_is_the_product_of_its_axes_first_axis_slowest(tmp_path):
    study = S.load_study(_write(tmp_path, "g.yaml", GRID))
    points = S.study_points(study)
    assert [p.name for p in points] == [f"p{i:04d}" for i in range(6)]
    assert [p.assignment["vehicle.rotor.tilt_rad"] for p in points] == [0.55] * 3 + [0.611] * 3
    assert points[1].assignment["controller.gains.k_p"] == "[4.0, 4.0, 4.0]"
    assert "vehicle.rotor.tilt_rad=0.55" in points[0].overrides and "duration_s=0.2" in points[0].overrides


def test_monte_carlo_is_reproducible_and_point_i_depends_only_on_seed_and_i(tmp_path):
    small = S.study_points(S.load_study(_write(tmp_path, "a.yaml", MC.replace("SAMPLES", "3"))))
    large = S.study_points(S.load_study(_write(tmp_path, "b.yaml", MC.replace("SAMPLES", "5"))))
    again = S.study_points(S.load_study(_write(tmp_path, "c.yaml", MC.replace("SAMPLES", "3"))))
    assert [p.overrides for p in small] == [p.overrides for p in again] == [p.overrides for p in large[:3]]
    a = [p.assignment for p in large]
    base_mass, base_inertia = 1.2, [0.012, 0.012, 0.022]  # the packaged vehicle's (data/default_vehicle.yaml)
    for x in a:
        factor = x["true_vehicle.hub.inertia_kgm2"][0] / base_inertia[0]
        assert 0.9 <= x["true_vehicle.hub.mass_kg"] / base_mass <= 1.1
        assert x["true_vehicle.hub.inertia_kgm2"] == pytest.approx([factor * b for b in base_inertia], rel=1e-12)
        assert len(set(x["true_vehicle.hub.com_offset_m"])) == 3  # per element
        assert all(-0.005 <= c <= 0.005 for c in x["true_vehicle.hub.com_offset_m"])
        assert x["vehicle.contact.static_friction"] == x["vehicle.contact.dynamic_friction"]  # also_keys
        assert 0.1 <= x["vehicle.contact.dynamic_friction"] <= 1.0
    assert len({x["true_vehicle.hub.mass_kg"] for x in a}) == 5
    seeds = [next(o for o in p.overrides if o.startswith("random_seed=")) for p in large]
    assert len(set(seeds)) == 5  # each point its own noise realisation


@pytest.mark.parametrize("change,expected", [
    ("key: vehicle.rotor.tilt_rad", "key: vehicle.rotor.tilt_radians"),
    ("values: [0.55, 0.611]", "values: [0.55, 3.0]"),
    ("base_scenario: BASE/hover.yaml", "base_scenario: nowhere.yaml"),
])
def test_bad_studies_are_refused_naming_the_file_and_key(tmp_path, change, expected):
    text = GRID.replace(change, expected)
    path = _write(tmp_path, "bad.yaml", text)
    with pytest.raises(ParameterError) as err:
        S.study_points(S.load_study(path))
    message = str(err.value)
    assert str(path) in message
    assert ("tilt_radians" in message) or ("tilt_rad" in message and "3.0" in message) or "nowhere.yaml" in message


def _results(path) -> list[dict]:
    with open(path) as f:
        return [{k: v for k, v in r.items() if k not in ("wall_time_s", "realtime_factor", "resumed")}
                for r in csv.DictReader(f)]


THREE = """
name: three
base_scenario: BASE/step.yaml
overrides: ["duration_s=0.2", "controller.state_noise={position_std_m: 0.003}"]
design: !MonteCarlo
  samples: 3
  seed: 1
  keys:
    - {key: true_vehicle.hub.mass_kg, kind: uniform, lo: 0.9, hi: 1.1, relative: true}
"""


@pytest.mark.slow
def test_process_pool_and_local_dask_cluster_give_identical_results_and_resume(tmp_path):
    """The same 3-point study on 1 worker, 2 workers and a 2-worker LocalCluster: identical results.csv;
    a point whose result was lost is the only one recomputed on resume."""
    from smors_drake.jobs.engines import DaskEngine, ProcessPoolEngine

    path = _write(tmp_path, "three.yaml", THREE)
    runs = {}
    for name, engine in (("pool1", ProcessPoolEngine(1)), ("pool2", ProcessPoolEngine(2)),
                         ("dask2", DaskEngine(local_workers=2))):
        run_study(path, tmp_path / name, engine)
        runs[name] = _results(tmp_path / name / "results.csv")
    assert runs["pool1"] == runs["pool2"] == runs["dask2"]
    assert [r["status"] for r in runs["pool1"]] == ["ok"] * 3
    (tmp_path / "pool2" / "points" / "p0001" / "done.json").unlink()
    log = tmp_path / "progress.txt"
    with open(log, "w") as progress:
        run_study(path, tmp_path / "pool2", ProcessPoolEngine(2), progress=progress)
    text = log.read_text()
    assert "2 of 3 points already done, 1 to run" in text and "p0001" in text
    assert _results(tmp_path / "pool2" / "results.csv") == runs["pool1"]
    metrics = json.loads((tmp_path / "dask2" / "metrics.json").read_text())
    assert metrics["job"] == "design_study" and metrics["success_rate"] == 1.0
    assert "LocalCluster" in metrics["engine"]
    assert (tmp_path / "dask2" / "report.html").is_file() and (tmp_path / "dask2" / "spread.png").is_file()


class _QuadraticEngine(Engine):
    """An engine that evaluates a closed-form objective instead of simulating (for the optimiser)."""

    def __init__(self, target, span):
        super().__init__()
        self.target, self.span, self.calls = np.asarray(target), np.asarray(span), 0

    def describe(self, n):
        return "closed form"

    def close(self):
        pass

    def run(self, todo, out, done):
        for p in todo:
            self.calls += 1
            x = np.array([np.mean(v) if isinstance(v, list) else v for v in p.assignment.values()])
            f = float(np.sum(((x - self.target) / self.span) ** 2)) + 1.0  # in the box's normalised units
            done({"name": p.name, "status": "ok", "propeller_energy_J": f,
                  "peak_position_error_m": float(abs(x[0] - self.target[0])), "sim_time_s": 1.0, "duration_s": 1.0})
        return False


OPT = """
name: opt
base_scenario: BASE/hover.yaml
design: !CmaEs
  parameters:
    - {key: vehicle.rotor.tilt_rad, lo: 0.45, hi: 0.9}
    - {key: controller.gains.k_R, lo: 10.0, hi: 100.0}
  objective: propeller_energy_J
  constraints: [{metric: peak_position_error_m, max: 0.5}]
  evaluations: 60
  population: 6
  seed: SEED
"""


def test_the_optimiser_is_reproducible_with_a_fixed_seed_and_finds_the_optimum(tmp_path):
    from smors_drake.jobs.optimize import run_optimization

    target = [0.7, 60.0]
    results = []
    for k, seed in enumerate((3, 3, 4)):
        study = S.load_study(_write(tmp_path, f"o{k}.yaml", OPT.replace("SEED", str(seed))))
        engine = _QuadraticEngine(target, [0.45, 90.0])
        points, rows, interrupted, extra = run_optimization(study, tmp_path / f"o{k}", engine)
        assert not interrupted and engine.calls == 61  # the base design and 60 evaluations
        results.append(([p.assignment for p in points], extra))
    assert results[0][0] == results[1][0]  # the same seed asks for the same designs
    assert results[0][0] != results[2][0]
    best = results[0][1]["best"]
    assert best["x"]["vehicle.rotor.tilt_rad"] == pytest.approx(0.7, abs=0.02)
    assert np.mean(best["x"]["controller.gains.k_R"]) == pytest.approx(60.0, abs=2.0)
    conv = results[0][1]["convergence"]
    assert [c["evaluations"] for c in conv] == [6 * (k + 1) for k in range(10)]
    best_so_far = [c["best_so_far"] for c in conv]
    assert all(later <= earlier for earlier, later in zip(best_so_far, best_so_far[1:], strict=False))


class _ChoiceEngine(_QuadraticEngine):
    """The quadratic bowl plus 5 for the pseudoinverse allocation (a categorical parameter), and a second metric
    that falls as the first rises (a trade-off, so the Pareto front has more than one design)."""

    def run(self, todo, out, done):
        for p in todo:
            self.calls += 1
            x = np.array([np.mean(p.assignment[k]) for k in ("vehicle.rotor.tilt_rad", "controller.gains.k_R")])
            f = float(np.sum(((x - self.target) / self.span) ** 2)) + 1.0
            f += 5.0 if p.assignment["controller.allocation"] == "pseudoinverse" else 0.0
            done({"name": p.name, "status": "ok", "propeller_energy_J": f, "thrust_max_N": float(x[0]),
                  "peak_position_error_m": 0.1, "sim_time_s": 1.0, "duration_s": 1.0})
        return False


CHOICE = OPT.replace("    - {key: vehicle.rotor.tilt_rad",
                     "    - {key: controller.allocation, choices: [pseudoinverse, bounded]}\n"
                     "    - {key: vehicle.rotor.tilt_rad").replace(
    "  evaluations: 60", "  pareto: [propeller_energy_J, thrust_max_N]\n  evaluations: 60")


def test_a_categorical_parameter_is_searched_and_the_pareto_front_is_nondominated(tmp_path):
    """A parameter with choices (e.g. the two readings of the paper's R_d) starts at its base choice (hover.yaml:
    pseudoinverse) and the search leaves it for the better one; the Pareto front is exactly the feasible designs
    no other one beats on both metrics (checked by brute force over every design)."""
    from smors_drake.jobs.optimize import run_optimization

    study = S.load_study(_write(tmp_path, "c.yaml", CHOICE.replace("SEED", "3")))
    engine = _ChoiceEngine([0.7, 60.0], [0.45, 90.0])
    points, rows, interrupted, extra = run_optimization(study, tmp_path / "c", engine)
    assert points[0].assignment["controller.allocation"] == "pseudoinverse"  # the base design's choice
    assert {p.assignment["controller.allocation"] for p in points} == {"pseudoinverse", "bounded"}
    assert extra["best"]["x"]["controller.allocation"] == "bounded"
    values = {r["name"]: (r["propeller_energy_J"], r["thrust_max_N"]) for r in rows}
    front = {f["name"] for f in extra["pareto_front"]}
    expected = {n for n, v in values.items()
                if not any(w[0] <= v[0] and w[1] <= v[1] and w != v for w in values.values())}
    assert len(front) >= 2 and front <= expected  # equal duplicates are listed once
    assert {values[n] for n in front} == {values[n] for n in expected}


@pytest.mark.parametrize("where,bad", [("objective: propeller_energy_J", "objective: energy_J"),
                                       ("metric: peak_position_error_m", "metric: peak_position_err")])
def test_an_objective_or_constraint_that_is_not_a_metric_is_refused_before_anything_runs(tmp_path, where, bad):
    """A misspelt metric would score every design alike (issue #27, 2): refused at load, naming the key and the
    nearest metric names; nothing runs."""
    path = _write(tmp_path, "m.yaml", OPT.replace("SEED", "3").replace(where, bad))
    with pytest.raises(ParameterError) as err:
        S.load_study(path)
    message = str(err.value)
    assert str(path) in message and bad.split(": ")[1] in message and "did you mean" in message


class _CaseEngine(_QuadraticEngine):
    """The bowl in case a; case b (its override duration_s=0.5) costs 10 more and is lost for a tilt above 0.85."""

    def run(self, todo, out, done):
        for p in todo:
            self.calls += 1
            x = np.array([np.mean(v) for v in p.assignment.values()])
            f = float(np.sum(((x - self.target) / self.span) ** 2)) + 1.0
            b = "duration_s=0.5" in p.overrides
            lost = b and x[0] > 0.85
            done({"name": p.name, "status": "lost_tracking" if lost else "ok", "error": "too far" if lost else "",
                  "propeller_energy_J": f + (10.0 if b else 0.0), "peak_position_error_m": 0.1,
                  "sim_time_s": 0.5 if b else 1.0, "duration_s": 0.5 if b else 1.0})
        return False


def test_cases_evaluate_every_design_by_several_runs_and_merge_them_into_its_row(tmp_path):
    """design.cases: each design runs once per case (points/gNNN/pKK/<label>, the case's overrides applied);
    its row holds <label>.<metric> for each and is ok only when every case is; the objective names a case."""
    from smors_drake.jobs.optimize import run_optimization

    text = OPT.replace("SEED", "3").replace("objective: propeller_energy_J", "objective: b.propeller_energy_J").replace(
        "  evaluations: 60", "  cases:\n    - {label: a}\n    - {label: b, overrides: ['duration_s=0.5']}\n"
        "  evaluations: 30")
    study = S.load_study(_write(tmp_path, "cases.yaml", text))
    engine = _CaseEngine([0.7, 60.0], [0.45, 90.0])
    points, rows, interrupted, extra = run_optimization(study, tmp_path / "cases", engine)
    assert not interrupted and engine.calls == 2 * 31  # two runs for the base design and each of 30
    assert [p.name for p in points][:2] == ["base", "g000/p00"]
    for r in rows:
        assert r["b.propeller_energy_J"] == pytest.approx(r["a.propeller_energy_J"] + 10.0)
        assert r["propeller_energy_J"] == r["a.propeller_energy_J"]  # the first case's, unprefixed
        assert r["report_dir"] == f"points/{r['name']}/a"
        tilt = points[[p.name for p in points].index(r["name"])].assignment["vehicle.rotor.tilt_rad"]
        assert (r["status"] == "ok") == (tilt <= 0.85), r
        if r["status"] != "ok":
            assert r["error"] == "b: too far" and r["sim_time_s"] == 1.5
    assert extra["best"]["objective"] == pytest.approx(extra["best"]["row"]["a.propeller_energy_J"] + 10.0)
    with pytest.raises(ParameterError, match="did you mean"):  # a case's metric is checked like any other
        S.load_study(_write(tmp_path, "bad.yaml", text.replace("b.propeller_energy_J", "b.propeller_energy")))


def test_infeasible_designs_rank_behind_every_feasible_one():
    from smors_drake.jobs.optimize import penalized

    design = S.CmaEs(constraints=[S.Constraint(metric="peak_position_error_m", max=0.25)])
    feasible = penalized({"status": "ok", "propeller_energy_J": 5e4, "peak_position_error_m": 0.2}, design)
    slightly = penalized({"status": "ok", "propeller_energy_J": 10.0, "peak_position_error_m": 0.26}, design)
    badly = penalized({"status": "ok", "propeller_energy_J": 10.0, "peak_position_error_m": 0.5}, design)
    late = penalized({"status": "lost_tracking", "sim_time_s": 3.0, "duration_s": 4.0}, design)
    early = penalized({"status": "lost_tracking", "sim_time_s": 1.0, "duration_s": 4.0}, design)
    assert feasible[1] and not slightly[1]
    assert feasible[0] < slightly[0] < badly[0] < late[0] < early[0]
    # equally infeasible: the better objective ranks first, and still behind every feasible design
    worse = penalized({"status": "ok", "propeller_energy_J": 20.0, "peak_position_error_m": 0.26}, design)
    assert feasible[0] < slightly[0] < worse[0] < badly[0]


# --- the physics the robustness study adds ---------------------------------------------------

def _run(path, overrides, duration):
    from smors_drake.diagram import build_diagram
    from smors_drake.scenario import load_scenario
    from smors_drake.simulate import run

    loaded = load_scenario(path, duration_s=duration, overrides=overrides)
    built = build_diagram(loaded)
    return loaded, built, run(loaded, built)


def test_a_gust_gives_the_vehicle_its_impulse():
    """Passive, falling from rest high in the air (no contact within the run): after a 1 - cosine gust of
    peak F over T, the centre of mass moves at F T / 2 / M - g t e_z (the arms' motion and the torque of a
    force at O_B do not change linear momentum). (In zero gravity SAP failed to converge the moment any
    applied force began, even 0.01 N, while an initial velocity ran fine: a pydrake 1.51 limitation.)"""
    F, T, t_end = np.array([2.0, -1.0, 0.5]), 0.3, 0.5
    loaded, built, result = _run(DIAGRAMS / "drop.yaml", [
        "initial.hub_position_m=[0, 0, 3.0]",
        f"wind_gust={{force_N: [{F[0]}, {F[1]}, {F[2]}], start_s: 0.1, duration_s: {T}}}"], t_end)
    assert result.status == "ok"
    plant = built.handles.plant
    ctx = plant.CreateDefaultContext()
    plant.SetPositionsAndVelocities(ctx, result.states[-1])
    v_cm = plant.CalcCenterOfMassTranslationalVelocityInWorld(ctx)
    M = loaded.params.total_mass_kg()
    expected = F * T / 2 / M + np.array([0.0, 0.0, -loaded.scenario.plant.gravity_mps2 * t_end])
    assert v_cm == pytest.approx(expected, rel=1e-3, abs=1e-5)


def test_model_error_the_plant_is_heavier_than_the_controller_believes():
    """Hover with the simulated hub 0.12 kg heavier than the controller's model. At steady state the rotors'
    vertical force carries the TRUE weight (the plant is the heavier vehicle: 1e-3), which the controller,
    believing the nominal weight, commands only by sagging below its setpoint (a PD loop, no integral
    action). A rigid hexarotor would sag by g dM / (M k_p) = 0.27 m; measured 0.35 m: the hub's acceleration
    error reaches the tip tasks, which bend the arms and tilt their rotors. The same mass known to the
    controller (vehicle.*) holds the setpoint and its rotors carry that weight too."""
    from smors_drake.params import load_vehicle

    M, g = load_vehicle().total_mass_kg(), 9.80665
    for key, sags in (("true_vehicle", True), ("vehicle", False)):
        _, _, result = _run(DIAGRAMS / "hover.yaml", [f"{key}.hub.mass_kg=1.32"], 10.0)
        z_err = result.states[-1][6] - 1.0  # the floating joint's z (q = [quat, xyz, ...])
        f_z = np.asarray(result.series["rotor_force_N"])[-1][2]
        assert f_z == pytest.approx((M + 0.12) * g, rel=1e-3)
        if sags:
            assert -0.45 < z_err < -g * 0.12 / (M * 2.25)
        else:
            assert abs(z_err) < 1e-3


def test_the_state_estimate_noise_has_its_deviations_and_keeps_the_quaternion_unit():
    from smors_drake.systems.disturbance import noisy_state

    rng = np.random.default_rng(0)
    layout = np.array([13, 12, 0, 0] + list(range(7, 13)) + list(range(7, 13)) + list(range(6, 12))
                      + list(range(6, 12)))
    x = np.zeros(25)
    x[0] = 1.0
    std = np.array([0.01] * 3 + [math.radians(2.0)] * 3 + [0.1] * 3 + [0.05] * 3 + [0.02] * 6)
    samples = np.array([noisy_state(x, rng.normal(0, 1, 18) * std, layout) for _ in range(4000)])
    assert np.allclose(np.linalg.norm(samples[:, :4], axis=1), 1.0, atol=1e-12)
    assert samples[:, 4:7].std(axis=0) == pytest.approx([0.01] * 3, rel=0.05)
    assert samples[:, 13 + 3:13 + 6].std(axis=0) == pytest.approx([0.1] * 3, rel=0.05)
    angle = 2 * np.arccos(np.clip(samples[:, 0], -1, 1))
    assert np.sqrt(np.mean(angle ** 2)) == pytest.approx(math.radians(2.0) * math.sqrt(3), rel=0.05)


def test_robustness_points_know_the_nominal_vehicle_and_simulate_the_true_one(tmp_path):
    """A robustness point's run directory reproduces it: scenario.yaml holds the true-vehicle overrides,
    vehicle.yaml is the controller's (nominal) vehicle."""
    study = S.load_study(DIAGRAMS / "studies" / "jump_robustness.yaml")
    point = S.study_points(study)[0]
    from smors_drake.jobs.worker import load_point

    loaded = load_point(point)
    assert loaded.params.hub.mass_kg == 1.2 and loaded.true_params.hub.mass_kg != 1.2
    assert loaded.true_params.hub.com_offset_m != [0.0, 0.0, 0.0] and loaded.params.hub.com_offset_m == [0.0] * 3
    from smors_drake.yaml_io import scenario_yaml

    text = scenario_yaml(loaded.scenario)
    assert "true_vehicle_overrides" in text and "hub.mass_kg=" in text


@pytest.mark.slow
def test_smors_study_command_line_check_and_run(tmp_path):
    path = _write(tmp_path, "g.yaml", GRID)
    base = [sys.executable, "-m", "smors_drake", "study", str(path), "--out", str(tmp_path / "out")]
    check = subprocess.run(base + ["--check"], capture_output=True, text=True, timeout=300)
    assert check.returncode == 0 and "ok (6 points)" in check.stdout
    assert not (tmp_path / "out").exists()
    run = subprocess.run(base + ["--workers", "2"], capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr[-2000:]
    rows = _results(tmp_path / "out" / "results.csv")
    assert len(rows) == 6 and all(r["status"] == "ok" for r in rows)
    assert (tmp_path / "out" / "grid.png").is_file()
    other = _write(tmp_path, "other.yaml", GRID.replace("name: g", "name: other"))
    refused = subprocess.run([sys.executable, "-m", "smors_drake", "study", str(other), "--out",
                              str(tmp_path / "out")], capture_output=True, text=True, timeout=300)
    assert refused.returncode == 2 and "holds other results" in refused.stderr
    shutil.rmtree(tmp_path / "out")


def test_study_takes_set_on_the_command_line(tmp_path):
    """``smors study --set`` applies after the file's overrides (the grid's 0.2 s becomes 0.1 s at every
    point) and is recorded in the directory's copy of the study file."""
    from smors_drake.cli import main

    path = _write(tmp_path, "g.yaml", GRID)
    out = tmp_path / "out"
    assert main(["study", str(path), "--out", str(out), "--workers", "1", "--set", "duration_s=0.1"]) == 0
    rows = _results(out / "results.csv")
    assert len(rows) == 6 and {float(r["sim_time_s"]) for r in rows} == {0.1}
    assert "--set duration_s=0.1" in (out / "study.yaml").read_text()


def test_a_study_on_a_base_study_keeps_its_design_and_overrides_and_changes_its_scenario(tmp_path):
    """``base_study``: the base's design and overrides (first) with this file's base_scenario (rebased) and
    overrides (after); the recorded definition changes when the base does (so a resume notices); a cycle and
    a missing base are refused."""
    from smors_drake.jobs.rundir import definition_copy

    (tmp_path / "bases").mkdir()
    base = _write(tmp_path / "bases", "base.yaml", MC.replace("SAMPLES", "3"))
    child = _write(tmp_path, "child.yaml", "name: child\nbase_study: bases/base.yaml\nbase_scenario: BASE/step.yaml\n"
                   "overrides: ['vehicle.rotor.tilt_rad=0.55']\n")
    study = S.load_study(child)
    assert study.base == DIAGRAMS / "step.yaml" and study.config.name == "child"
    assert study.config.overrides == ["duration_s=0.2", "vehicle.rotor.tilt_rad=0.55"]
    assert isinstance(study.design, S.MonteCarlo) and study.design.samples == 3
    assert len(S.study_points(study)) == 3
    inherited = _write(tmp_path, "inherits.yaml", "name: inherits\nbase_study: bases/base.yaml\n")
    assert S.load_study(inherited).base.resolve() == DIAGRAMS / "hover.yaml"  # the base's scenario, rebased
    before = definition_copy(child)
    base.write_text(base.read_text().replace("samples: 3", "samples: 4"))
    assert definition_copy(child) != before
    loop = _write(tmp_path / "bases", "base.yaml", "name: loop\nbase_study: ../child.yaml\n")
    with pytest.raises(ParameterError, match="cycle"):
        S.load_study(loop)
    with pytest.raises(ParameterError, match="base_study"):
        S.load_study(_write(tmp_path, "none.yaml", "name: none\nbase_study: nowhere.yaml\n"))


def test_an_optimisation_on_a_base_study_adds_parameters_and_replaces_one_by_its_key(tmp_path):
    base = _write(tmp_path, "base.yaml", OPT.replace("SEED", "3"))
    child = _write(tmp_path, "child.yaml", "name: child\nbase_study: base.yaml\ndesign: !CmaEs\n  parameters:\n"
                   "    - {key: controller.gains.k_R, lo: 20.0, hi: 80.0}\n"
                   "    - {key: vehicle.hub.mass_kg, lo: 1.0, hi: 1.5}\n  objective: peak_position_error_m\n")
    d = S.load_study(child).design
    assert [(p.key, p.lo, p.hi) for p in d.parameters] == [("vehicle.rotor.tilt_rad", 0.45, 0.9),
                                                           ("controller.gains.k_R", 20.0, 80.0),
                                                           ("vehicle.hub.mass_kg", 1.0, 1.5)]
    assert d.objective == "peak_position_error_m" and d.evaluations == 60 and d.seed == 3  # the rest merged
    assert S.load_study(base).design.parameters[1].lo == 10.0


@pytest.mark.parametrize("where", ["command line", "file", "case"])
def test_an_override_of_a_key_the_design_sets_is_refused_naming_the_design(tmp_path, where):
    """Issue #27, 4: a --set (or a file's or a case's override) on a key the design sets for every point had no
    effect and was recorded as if applied; it is refused, naming who sets the key. An optimisation's parameter
    may be overridden in the overrides: that sets where the search starts (tested by the optimiser's test)."""
    if where == "case":
        text = OPT.replace("SEED", "3").replace("  evaluations: 60", "  cases:\n    - {label: a, overrides: "
                                                "['vehicle.rotor.tilt_rad=0.6']}\n  evaluations: 60")
        with pytest.raises(ParameterError, match=r"design.cases\[0\].overrides vehicle.rotor.tilt_rad=0.6: has no"):
            S.load_study(_write(tmp_path, "c.yaml", text))
        return
    in_file = 'overrides: ["duration_s=0.2", "vehicle.rotor={tilt_rad: 0.7}"]'
    text = GRID if where == "command line" else GRID.replace('overrides: ["duration_s=0.2"]', in_file)
    path = _write(tmp_path, "g.yaml", text)
    with pytest.raises(ParameterError, match=r"has no effect: the study's Grid design sets it for every point "
                                             r"\(vehicle.rotor.tilt_rad\)") as err:
        S.load_study(path, ["vehicle.rotor.tilt_rad=0.7"] if where == "command line" else [])
    assert str(path) in str(err.value) and ("--set" if where == "command line" else "overrides") in str(err.value)
    assert S.load_study(_write(tmp_path, "opt.yaml", OPT.replace("SEED", "3")), ["vehicle.rotor.tilt_rad=0.7"])
