"""Energy sweep: energy accounting, parallel = serial, resume, failures."""

import json
from pathlib import Path

import numpy as np
import pytest

from smors_drake.cli import main
from smors_drake.evaluation.metrics import propeller_energy_J, rotor_power_W
from smors_drake.jobs import sweep as S
from smors_drake.model.trim import solve_hover_trim
from smors_drake.scenario import load_scenario
from smors_drake.simulate import run
from smors_drake.systems.rotors import hover_power_W
from smors_drake.table_io import read_table

ROOT = Path(__file__).resolve().parents[1]


def test_hover_energy_is_hover_power_times_time():
    """Closed-loop hover for T s costs the analytic hover power of the trim thrusts times T."""
    T = 2.0
    loaded = load_scenario("diagrams/hover.yaml", duration_s=T)
    r = run(loaded)
    trim = solve_hover_trim(loaded.params, [0, 0, 1], [1, 0, 0, 0])
    P = sum(hover_power_W(f, loaded.params) for f in trim.u[:6])
    # the plant settles 1e-5 off the trim in the first 0.3 s (PCC constraint), so 1e-4 relative
    assert propeller_energy_J(r) == pytest.approx(P * r.times[-1], rel=1e-4)
    # ~264 W for the 2 kg vehicle (133 W/kg): more than six even shares of m g / cos(alpha)
    # (240 W) since the soft-arm rotors are tilted further by the arms' curvature.
    p = loaded.params
    f_even = p.total_mass_kg() * loaded.scenario.plant.gravity_mps2 / (6 * np.cos(p.rotor.tilt_rad))
    assert 6 * hover_power_W(f_even, p) < P < 1.2 * 6 * hover_power_W(f_even, p)


def test_energy_integral_uses_the_rotor_power_model(params):
    """rotor_power_W at every plant step = the sum of hover_power_W of that step's applied thrusts;
    the energy is their sum over the steps, each held for one step h."""
    r = run(load_scenario("diagrams/jump.yaml", duration_s=0.6))
    power = rotor_power_W(r)
    h = r.loaded.time_step_s
    assert len(power) == round(0.6 / h) + 1  # one sample per plant step, and the end
    for k in range(0, len(power), 37):
        assert sum(hover_power_W(f, params) for f in r.series["thrust_N"][k]) == pytest.approx(power[k], rel=1e-12)
    assert propeller_energy_J(r) == pytest.approx(np.sum(power[:-1]) * h, rel=1e-15)


def _sweep_file(tmp_path, gammas, name="sweep.yaml", limits=""):
    f = tmp_path / name
    jump = tmp_path / "jump.yaml"
    jump.write_text(open("diagrams/jump.yaml").read().replace(
        "vehicle_file: vehicles/skids.yaml", "vehicle_file: " + str(Path("diagrams/vehicles/skids.yaml").resolve()))
        .replace("compare_with: [jump_paper_design.yaml]", "compare_with: []"))
    f.write_text(f"name: energy_sweep\nbase_scenario: jump.yaml\ngravity_fractions: {gammas}\n"
                 f"forward_distance_m: 1.25\n{limits}")
    return f


def test_parallel_sweep_equals_serial_and_resumes(tmp_path, capsys):
    f = _sweep_file(tmp_path, [0.0, 0.5, 1.0])
    assert main(["sweep", "energy", "--sweep", str(f), "--out", str(tmp_path / "one"), "--workers", "1"]) == 0
    assert main(["sweep", "energy", "--sweep", str(f), "--out", str(tmp_path / "two"), "--workers", "2"]) == 0
    one = (tmp_path / "one" / "energy.csv").read_text()
    assert one == (tmp_path / "two" / "energy.csv").read_text()  # bit-identical
    rows = read_table(tmp_path / "one" / "energy.csv")
    assert [float(r["gravity_fraction"]) for r in rows] == [0.0, 0.5, 1.0]
    assert float(rows[0]["energy_normalized"]) == 1.0
    # the paper's attitude at full gravity strikes the ground with a rotor disc (judged, not ok, no energy)
    assert rows[2]["status"] == "ground_strike" and rows[2]["energy_normalized"] == ""
    for name in ("energy.png", "impulse.png", "report.html", "metrics.json"):
        assert (tmp_path / "two" / name).stat().st_size > 0
    points = tmp_path / "two" / "points" / "jump"
    assert (points / "gamma_0.500" / "report.html").exists()
    assert "points/jump/gamma_0.500/report.html" in (tmp_path / "two" / "report.html").read_text()
    # interrupted: a point killed before its completion marker (here, the marker removed),
    # rerun -> only that point is computed, the others are kept untouched
    (points / "gamma_1.000" / "done.json").unlink()
    kept = (points / "gamma_0.500" / "metrics.json").stat().st_mtime_ns
    capsys.readouterr()
    assert main(["sweep", "energy", "--sweep", str(f), "--out", str(tmp_path / "two"), "--workers", "2"]) == 0
    err = capsys.readouterr().err
    assert "2 of 3 points already done, 1 to run" in err
    assert (points / "gamma_0.500" / "metrics.json").stat().st_mtime_ns == kept
    assert (tmp_path / "two" / "energy.csv").read_text() == one
    # a different sweep into the same directory is refused
    g = _sweep_file(tmp_path, [0.0, 0.2], name="other.yaml")
    assert main(["sweep", "energy", "--sweep", str(g), "--out", str(tmp_path / "two")]) == 2


def test_resume_refuses_points_of_another_vehicle(tmp_path, capsys):
    """A finished point stores the hashes of its scenario and vehicle; changing the vehicle file and
    resuming is refused, naming the point and what changed; --overwrite recomputes."""
    f = _sweep_file(tmp_path, [0.0])
    vehicle = tmp_path / "vehicle.yaml"
    vehicle.write_text("contact: {static_friction: 0.2, dynamic_friction: 0.2}\n")
    jump = tmp_path / "jump.yaml"
    jump.write_text(jump.read_text().replace(str(Path("diagrams/vehicles/skids.yaml").resolve()), "vehicle.yaml"))
    out = tmp_path / "out"
    assert main(["sweep", "energy", "--sweep", str(f), "--out", str(out), "--workers", "1"]) == 0
    vehicle.write_text("contact: {static_friction: 0.3, dynamic_friction: 0.3}\n")
    capsys.readouterr()
    assert main(["sweep", "energy", "--sweep", str(f), "--out", str(out), "--workers", "1"]) == 2
    err = capsys.readouterr().err
    assert "jump/gamma_0.000 (vehicle)" in err and "--overwrite" in err


def test_a_lost_point_is_never_ok(tmp_path):
    """Judged by the sweep file's limits: beyond them a point is lost_tracking, stops there, and has no
    normalised energy; its peak error is at the limit it met."""
    f = _sweep_file(tmp_path, [0.0, 0.3], limits="limits: {max_position_error_m: 0.05, max_attitude_error_deg: 30.0}\n")
    out = tmp_path / "out"
    assert main(["sweep", "energy", "--sweep", str(f), "--out", str(out), "--workers", "2"]) == 0
    rows = read_table(out / "energy.csv")
    lost = rows[1]
    assert lost["status"] == "lost_tracking" and lost["energy_normalized"] == ""
    assert float(lost["peak_position_error_m"]) > 0.05 and float(lost["duration_s"]) < 1.25 / 2.5
    assert "position error" in lost["error"]
    summary = json.loads((out / "metrics.json").read_text())["gaits"]["jump"]
    assert summary["points_ok"] == 1 and summary["statuses"] == {"lost_tracking": 1, "ok": 1}


def test_refused_and_failed_points_are_reported_and_lose_nothing(tmp_path, monkeypatch):
    """A point whose input is refused (a ParameterError: here its file is missing) is 'refused' with the
    message; one whose run raises anything else is 'failed' with its traceback in error.txt."""
    import smors_drake.jobs.simulate
    from smors_drake.jobs.worker import Point, run_point

    row = run_point(Point("jump/gamma_0.300", str(tmp_path / "missing.yaml")), str(tmp_path / "out"))
    assert row["status"] == "refused" and "missing.yaml" in row["error"]
    assert "missing.yaml" in (tmp_path / "out" / "points" / "jump" / "gamma_0.300" / "refused.txt").read_text()

    def broken(*args, **kwargs):
        raise RuntimeError("a bug")

    monkeypatch.setattr(smors_drake.jobs.simulate, "simulate_to_dir", broken)
    row = run_point(Point("jump/gamma_0.400", str(ROOT / "diagrams" / "hover.yaml")), str(tmp_path / "out"))
    assert row["status"] == "failed" and row["error"] == "RuntimeError: a bug"
    assert "a bug" in (tmp_path / "out" / "points" / "jump" / "gamma_0.400" / "error.txt").read_text()


def test_bad_sweep_file(tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text("gravity_fractions: [0.5, 1.5]\n")
    with pytest.raises(Exception, match="gravity_fractions"):
        S.load_sweep(f)


def test_energy_curve_breaks_at_points_that_are_not_ok():
    """The Fig. 4 line never joins two ok points across a lost one (it would read as an energy there)."""
    from smors_drake.plots.sweep import curve

    rows = [{"gravity_fraction": "0.3", "status": "ok", "energy_normalized": "1.0"},
            {"gravity_fraction": "0.1", "status": "ok", "energy_normalized": "1.04"},
            {"gravity_fraction": "0.2", "status": "lost_tracking", "energy_normalized": ""}]
    gammas, values = curve(rows, "energy_normalized")
    assert gammas == [0.1, 0.2, 0.3]
    assert values[0] == 1.04 and np.isnan(values[1]) and values[2] == 1.0


def test_sweep_overrides_apply_to_every_point(tmp_path):
    """A sweep file's ``overrides`` reach every point (here: the MultibodyPlant instead of the jump's reduced
    plant, and the second vehicle), are checked before anything runs, are recorded in each point's
    scenario, and the report's vehicle is the overridden one (25 deg tilt, 2.735 kg: not the default's
    35 deg and 1.935 kg)."""
    second = Path("diagrams/vehicles/second.yaml").resolve()
    f = _sweep_file(tmp_path, [0.0, 0.5], limits=f"overrides: ['plant.kind=!MultibodyChain {{}}', "
                                                  f"vehicle_file={second}]\n")
    assert main(["sweep", "energy", "--sweep", str(f), "--out", str(tmp_path / "out"), "--workers", "1"]) == 0
    for key in ("gamma_0.000", "gamma_0.500"):
        point = tmp_path / "out" / "points" / "jump" / key
        assert json.loads((point / "metrics.json").read_text())["plant_kind"] == "multibody"
        assert "body_ground_contact: auto" in (point / "scenario.yaml").read_text()  # the chain's own key
    vehicle = json.loads((tmp_path / "out" / "metrics.json").read_text())["vehicle"]
    assert vehicle["tilt_deg"] == pytest.approx(24.98, abs=0.01) and vehicle["total_mass_kg"] == pytest.approx(2.735)
    bad = _sweep_file(tmp_path, [0.0], name="bad.yaml",
                      limits="overrides: [plant.kind.body_ground_contact=always]\n")
    assert main(["sweep", "energy", "--sweep", str(bad), "--out", str(tmp_path / "bad")]) == 2
    assert not (tmp_path / "bad").exists()


def test_sweep_takes_set_on_the_command_line(tmp_path, capsys):
    """``--set`` reaches every point after the file's overrides, is recorded in the directory's copy of the
    sweep file, resumes there with the same --set and is refused with another (or none)."""
    f = _sweep_file(tmp_path, [0.0])
    out = tmp_path / "out"
    args = ["sweep", "energy", "--sweep", str(f), "--out", str(out), "--workers", "1"]
    on_multibody = ["--set", "plant.kind=!MultibodyChain {}"]
    assert main(args + on_multibody) == 0
    point = out / "points" / "jump" / "gamma_0.000"
    assert json.loads((point / "metrics.json").read_text())["plant_kind"] == "multibody"
    assert "--set plant.kind=!MultibodyChain {}" in (out / "sweep.yaml").read_text()
    capsys.readouterr()
    assert main(args + on_multibody) == 0  # the same command: resumes, nothing to run
    assert "1 of 1 points already done" in capsys.readouterr().err
    assert main(args) == 2  # the file without the --set: other results
    assert "holds other results" in capsys.readouterr().err
    assert main(args[:-4] + ["--out", str(tmp_path / "bad"), "--set", "plant.kind=!Bogus {}"]) == 2  # checked first
    assert "plant.kind" in capsys.readouterr().err and not (tmp_path / "bad").exists()


def test_a_changed_point_names_what_changed(tmp_path):
    """The fingerprint of a finished point (its metrics' parameter_hash) decides; the point's own
    vehicle.yaml tells a changed scenario from a changed vehicle (no simulation here)."""
    from smors_drake.jobs.points import changed_inputs
    from smors_drake.jobs.worker import VERSION_KEY, package_version
    from smors_drake.yaml_io import record_text, scenario_fingerprint, vehicle_yaml

    hover = ROOT / "diagrams" / "hover.yaml"
    before = load_scenario(hover)
    (tmp_path / "vehicle.yaml").write_text(record_text("vehicle", vehicle_yaml(before.params)))
    done = {"parameter_hash": scenario_fingerprint(before), VERSION_KEY: package_version()}
    assert changed_inputs(done, load_scenario(hover), tmp_path) == []
    assert changed_inputs(done, load_scenario(hover, overrides=["duration_s=0.5"]), tmp_path) == ["scenario"]
    assert changed_inputs(done, load_scenario(hover, overrides=["vehicle.hub.mass_kg=1.3"]), tmp_path) == [
        "vehicle"]
    assert changed_inputs(done, load_scenario(hover, overrides=["true_vehicle.hub.mass_kg=1.3"]), tmp_path) == [
        "scenario"]  # the simulated vehicle's overrides are the scenario's
    heavier = load_scenario(hover)
    heavier.params.hub.mass_kg = 1.3  # as a changed vehicle file gives it
    assert changed_inputs(done, heavier, tmp_path) == ["vehicle"]
    assert changed_inputs(done | {VERSION_KEY: "0.0"}, load_scenario(hover), tmp_path) == [VERSION_KEY]
    (tmp_path / "vehicle.yaml").unlink()
    assert changed_inputs(done, heavier, tmp_path) == ["scenario or vehicle"]


def test_the_default_sweep_runs_both_gaits_side_by_side():
    """Fig. 4 out of the box: the default --sweep is the file with the energy-saving gait beside the paper's."""
    from smors_drake.cli import make_parser
    from smors_drake.jobs.sweep import load_sweep

    args = make_parser().parse_args(["sweep", "energy", "--out", "runs/x"])
    assert Path(args.sweep) == Path("diagrams/studies/energy_sweep_efficient.yaml")
    _, gaits = load_sweep(Path(args.sweep))
    assert [Path(path).name for _, path in gaits] == ["jump_efficient.yaml", "jump.yaml"]


@pytest.mark.slow  # 22 points of 10 m
def test_the_paper_design_reproduces_fig4_with_the_papers_own_gait(tmp_path):
    """studies/energy_sweep_paper_design.yaml: on the identified paper design the paper's gait is ok at every
    gamma from 0 to 1 and its energy falls to <= 0.75 of flight at full gravity (measured 0.718; the paper:
    about 0.70), rising by at most 0.03 between neighbours (measured at most +0.005); the energy-saving gait
    beside it is ok everywhere too."""
    sweep = ROOT / "diagrams/studies/energy_sweep_paper_design.yaml"
    assert main(["sweep", "energy", "--sweep", str(sweep), "--out", str(tmp_path / "fig4")]) == 0
    rows = read_table(tmp_path / "fig4" / "energy.csv")
    for gait in ("paper", "efficient"):
        mine = sorted((r for r in rows if r["gait"] == gait), key=lambda r: float(r["gravity_fraction"]))
        assert [float(r["gravity_fraction"]) for r in mine] == pytest.approx([k / 10 for k in range(11)])
        assert all(r["status"] == "ok" for r in mine), [(r["gravity_fraction"], r["status"]) for r in mine]
        energy = [float(r["energy_normalized"]) for r in mine]
        assert energy[-1] <= 0.75 and max(np.diff(energy)) <= 0.03, energy
        if gait == "paper":
            assert energy[-1] == pytest.approx(0.718, abs=0.01)


def test_a_cut_done_json_is_run_again_not_a_traceback(tmp_path, capsys):
    """Issue #27, 3: a resumed sweep whose points/*/done.json is cut in half (a disk fault: it is written
    atomically) says which file in one line and runs that point again, to the same results."""
    f = _sweep_file(tmp_path, [0.0, 0.5])
    out = tmp_path / "s"
    assert main(["sweep", "energy", "--sweep", str(f), "--out", str(out), "--workers", "1"]) == 0
    before = (out / "energy.csv").read_text()
    done = out / "points" / "jump" / "gamma_0.500" / "done.json"
    done.write_text(done.read_text()[: len(done.read_text()) // 2])
    capsys.readouterr()
    assert main(["sweep", "energy", "--sweep", str(f), "--out", str(out), "--workers", "1"]) == 0
    err = capsys.readouterr().err
    assert f"{done} is not valid JSON" in err and "1 of 2 points already done, 1 to run" in err
    assert "Traceback" not in err and (out / "energy.csv").read_text() == before


def test_a_set_on_a_key_the_sweep_sets_is_refused(tmp_path, capsys):
    """Issue #27, 4: `smors sweep energy --set reference.gravity_fraction=0.5` had no effect (every point sets
    its own gamma) and was recorded as applied; now exit 2 with one line naming who sets the key."""
    f = _sweep_file(tmp_path, [0.0, 0.5])
    for item in ("reference.gravity_fraction=0.5", "duration_s=1.0", "reference={gravity_fraction: 0.2}"):
        assert main(["sweep", "energy", "--sweep", str(f), "--out", str(tmp_path / "s"), "--set", item]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and "has no effect: the sweep sets it for every point" in err[0], err
    assert not (tmp_path / "s").exists()


def test_the_energy_integrates_the_applied_thrusts_not_the_commanded_ones():
    """Issue #27, 11: with a 40 ms motor lag and motors weaker than the controller knows (7.5 N against 9 N:
    the step's commands reach 8.9 N and saturate them), the applied thrusts differ from the commands (by up
    to 2.2 N); the rotor energy is the integral of P = f^1.5 / (FM sqrt(2 rho
    A)) over the applied ones, computed here by hand from the logged thrusts (h = 2 ms, logged every step), and
    differs from the same integral over the commands."""
    result = run(load_scenario("diagrams/step.yaml", duration_s=1.0, overrides=[
        "true_vehicle.rotor.motor_time_constant_s=0.04", "true_vehicle.rotor.thrust_max_N=7.5",
        "log_period_s=0.002"]))
    r = result.loaded.true_params.rotor
    h = result.loaded.time_step_s
    applied, commanded = result.signals["thrust"], result.signals["control"][:, :6]
    assert h == 0.002 and len(applied) == round(1.0 / h) + 1
    assert result.status == "ok" and np.abs(applied - commanded).max() > 0.5  # the lag shows
    assert abs(applied.max() - 7.5) < 1e-5 and commanded.max() > 8.0  # and the saturation

    def by_hand(f):  # held over each step: the samples at t_0 .. t_{N-1}
        return float(np.sum(np.maximum(f[:-1], 0.0) ** 1.5) * h
                     / (r.figure_of_merit * np.sqrt(2 * r.air_density_kg_m3 * np.pi * r.propeller_radius_m ** 2)))

    energy = propeller_energy_J(result)
    assert energy == pytest.approx(by_hand(applied), rel=1e-9)
    assert abs(by_hand(commanded) / energy - 1) > 0.01
