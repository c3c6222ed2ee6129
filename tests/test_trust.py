"""Runs you can trust: reproducible run directories, nothing half-written, a clean Ctrl-C."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from test_study import _results  # a study's results.csv without its timing columns

from smors_drake.cli import main

ROOT = Path(__file__).resolve().parents[1]
SMORS = [sys.executable, "-m", "smors_drake"]
SKIP_KEYS = ("wall_time_s", "realtime_factor")


def _default_sigint():
    """In the child: Ctrl-C's default action, whatever this test run inherited (a suite started in the
    background by a shell, e.g. under nohup, ignores SIGINT, and Python then never raises KeyboardInterrupt)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def test_a_run_reproduces_from_its_own_directory(tmp_path):
    """scenario.yaml + vehicle.yaml of a run (overrides applied, vehicle stored beside it) give the
    same metrics bit for bit, from another directory."""
    first = tmp_path / "first"
    assert main(["simulate", str(ROOT / "diagrams/jump.yaml"), "--out", str(first), "--duration", "0.6",
                 "--set", "reference.gravity_fraction=0.4", "--set", "vehicle.contact.dynamic_friction=0.15"]) == 0
    text = (first / "scenario.yaml").read_text()
    assert "gravity_fraction: 0.4" in text and "vehicle_file: vehicle.yaml" in text
    assert "dynamic_friction: 0.15" in (first / "vehicle.yaml").read_text()
    assert "command-line override: reference.gravity_fraction=0.4" in (first / "scenario_source.yaml").read_text()
    moved = tmp_path / "elsewhere"
    first.rename(moved)  # nothing refers back to the original files
    again = tmp_path / "again"
    assert main(["simulate", str(moved / "scenario.yaml"), "--out", str(again)]) == 0
    a, b = (json.loads((d / "metrics.json").read_text()) for d in (moved, again))
    for m in (a, b):  # where the vehicle file is named differs (the run's own copy), not what it holds
        m["scenario_definition"].pop("vehicle_file")
    # the main job's compared run (compare_with) is a run of its own, not recorded in scenario.yaml
    assert a.pop("comparisons")[0]["name"] == "jump_paper_design" and "comparisons" not in b
    assert a["scenario_definition"].pop("compare_with") == ["jump_paper_design.yaml"]
    assert b["scenario_definition"].pop("compare_with") == []
    for key in a:
        if key not in SKIP_KEYS:
            assert a[key] == b[key], key
    np.testing.assert_array_equal(np.load(moved / "log.npz")["state"], np.load(again / "log.npz")["state"])


def test_failed_start_leaves_nothing_and_overwrite_keeps_old_results(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["simulate", str(ROOT / "diagrams/drop.yaml"), "--out", str(out), "--duration", "0.1"]) == 0
    before = (out / "metrics.json").read_text()
    # an input that fails only when the diagram is built (the start is inside the ground)
    assert main(["simulate", str(ROOT / "diagrams/drop.yaml"), "--out", str(out), "--overwrite",
                 "--set", "initial.hub_position_m=[0, 0, 0.05]"]) == 2
    assert "inside the ground" in capsys.readouterr().err
    assert (out / "metrics.json").read_text() == before  # the earlier results are untouched
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]  # no partial directory left
    fresh = tmp_path / "fresh"
    assert main(["simulate", str(ROOT / "diagrams/drop.yaml"), "--out", str(fresh),
                 "--set", "initial.hub_position_m=[0, 0, 0.05]"]) == 2
    assert not fresh.exists() and sorted(p.name for p in tmp_path.iterdir()) == ["run"]


def test_linearize_overwrite_validates_before_it_replaces(tmp_path):
    out = tmp_path / "lin"
    assert main(["linearize", str(ROOT / "diagrams/hover.yaml"), "--out", str(out), "--no-sweep"]) == 0
    before = (out / "linearization.npz").read_bytes()
    assert main(["linearize", str(ROOT / "diagrams/hover.yaml"), "--out", str(out), "--no-sweep", "--overwrite",
                 "--set", "vehicle.rotor.thrust_max_N=2.0"]) == 2  # no hover within 2 N
    assert (out / "linearization.npz").read_bytes() == before
    settings = (out / "settings.txt").read_text()
    assert "uses:" in settings and "does not use:" in settings


def _children(pgid: int) -> list[int]:
    out = subprocess.run(["ps", "-o", "pid=", "-g", str(pgid)], capture_output=True, text=True).stdout
    return [int(p) for p in out.split()]


def _wait_for(predicate, timeout: float, what: str, explain=None) -> None:
    start = time.monotonic()
    while not predicate():
        if time.monotonic() - start > timeout:
            raise AssertionError(f"timed out waiting for {what}" + (f": {explain()}" if explain else ""))
        time.sleep(0.1)


def test_ctrl_c_on_simulate_keeps_the_run_so_far(tmp_path):
    out = tmp_path / "run"
    # 40 s simulated (8-20 s of wall time): the interrupt lands inside the simulation
    command = ["simulate", str(ROOT / "diagrams/jump.yaml"), "--out", str(out), "--duration", "40"]
    proc = subprocess.Popen(SMORS + command, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            preexec_fn=_default_sigint, start_new_session=True, text=True)
    stage = lambda: [p for p in tmp_path.glob(".run.partial-*") if (p / "run.log").exists()]  # noqa: E731
    _wait_for(lambda: stage() and "simulating" in (stage()[0] / "run.log").read_text(), 120, "the run to start")
    time.sleep(1.5)
    os.killpg(proc.pid, signal.SIGINT)  # as a terminal's Ctrl-C reaches the whole process group
    output, _ = proc.communicate(timeout=120)
    assert proc.returncode == 130, output
    assert "Traceback" not in output
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["status"] == "interrupted" and "interrupted" in metrics["error"]
    log = np.load(out / "log.npz")
    assert 0.0 < log["time_s"][-1] < 40.0
    assert "run interrupted" in (out / "run.log").read_text()


def test_ctrl_c_while_the_outputs_are_written_keeps_the_run(tmp_path, monkeypatch):
    """Ctrl-C after the simulation, while the replay is written: the run directory is kept with the run's log
    and metrics (and what reproduces it), without the half-written replay, run.log says so, the command exits
    130; before log.npz and metrics.json are complete nothing is kept."""
    import smors_drake.reports.replay as replay

    def interrupted(result, path):
        Path(path).write_text("<html>half")  # a half-written file must not be left
        raise KeyboardInterrupt

    monkeypatch.setattr(replay, "write_replay", interrupted)
    out = tmp_path / "run"
    assert main(["simulate", str(ROOT / "diagrams/drop.yaml"), "--out", str(out), "--duration", "0.05"]) == 130
    kept = {p.name for p in out.iterdir()}
    assert {"log.npz", "metrics.json", "scenario.yaml", "run.log", "diagram.dot"} <= kept
    assert not kept & {"replay.html", "report.html", "response.png"}, kept
    assert json.loads((out / "metrics.json").read_text())["status"] == "ok"
    assert "interrupted while writing the outputs" in (out / "run.log").read_text()
    assert not list(tmp_path.glob(".run.partial-*"))

    # a plugin scenario: its plugin file stays beside scenario.yaml, which names it, and the rerun works
    from test_extensions import _blocks

    files = _blocks(tmp_path)
    plugin = tmp_path / "plugin"
    assert main(["simulate", str(files["circle.yaml"]), "--out", str(plugin), "--duration", "0.05"]) == 130
    assert (plugin / "circle_reference.py").is_file()
    assert main(["simulate", str(plugin / "scenario.yaml"), "--out", str(tmp_path / "again"), "--duration", "0.05",
                 "--check"]) == 0

    import smors_drake.jobs.simulate as job

    monkeypatch.setattr(job, "write_state_log", lambda out, result: (_ for _ in ()).throw(KeyboardInterrupt))
    early = tmp_path / "early"
    assert main(["simulate", str(ROOT / "diagrams/drop.yaml"), "--out", str(early), "--duration", "0.05"]) == 130
    assert not early.exists() and not list(tmp_path.glob(".early.partial-*"))


def _small_sweep(tmp_path) -> Path:
    jump = tmp_path / "jump.yaml"
    jump.write_text((ROOT / "diagrams/jump.yaml").read_text().replace(
        "vehicle_file: vehicles/skids.yaml", f"vehicle_file: {ROOT / 'diagrams/vehicles/skids.yaml'}").replace(
        "compare_with: [jump_paper_design.yaml]", "compare_with: []"))
    sweep = tmp_path / "sweep.yaml"
    sweep.write_text("name: ctrl_c\nbase_scenario: jump.yaml\ngravity_fractions: [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, "
                     "0.6, 0.7]\nforward_distance_m: 2.5\n")
    return sweep


@pytest.mark.parametrize("presses", [1, 2])
def test_ctrl_c_on_a_sweep_stops_cleanly_and_resumes(tmp_path, presses):
    """One Ctrl-C: queued points cancelled, workers stopped, partial CSV and report, exit 130, no process
    left; two: out at once, no process left either. A rerun resumes from the finished points."""
    sweep, out = _small_sweep(tmp_path), tmp_path / "out"
    cmd = SMORS + ["sweep", "energy", "--sweep", str(sweep), "--out", str(out), "--workers", "2"]
    proc = subprocess.Popen(cmd, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            preexec_fn=_default_sigint, start_new_session=True, text=True)
    _wait_for(lambda: list((out / "points" / "jump").glob("*/done.json")) if (out / "points").exists() else False,
              180, "a first finished point")
    start = time.monotonic()
    for _ in range(presses):
        os.killpg(proc.pid, signal.SIGINT)
        time.sleep(0.2)
    output, _ = proc.communicate(timeout=60)
    assert time.monotonic() - start < 30, "the sweep did not stop promptly"
    assert proc.returncode != 0 and "Traceback" not in output, output
    _wait_for(lambda: not _children(proc.pid), 30, "every process of the sweep to end", lambda: subprocess.run(
        ["ps", "-o", "pid=,ppid=,stat=,etime=,args=", "-g", str(proc.pid)], capture_output=True, text=True).stdout)
    finished = len(list((out / "points" / "jump").glob("*/done.json")))
    assert 1 <= finished < 8
    if presses == 1:
        assert proc.returncode == 130
        assert json.loads((out / "metrics.json").read_text())["status"] == "interrupted"
        assert len((out / "energy.csv").read_text().splitlines()) == 1 + finished
    rerun = subprocess.run(cmd, cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert rerun.returncode == 0, rerun.stderr
    assert f"{finished} of 8 points already done" in rerun.stderr
    assert len((out / "energy.csv").read_text().splitlines()) == 9


def test_a_limit_met_before_a_divergence_is_what_ends_the_run(monkeypatch):
    """The run is judged on the samples it reached before the solver failed: a ground strike earlier in the
    same check interval is the run's status (with stop, the run ends there), and the failure after it is
    kept in the message. Here the reduced plant's 3 m drop strikes at ~0.773 s and its step is made to
    fail from 0.785 s, in the same 50 ms interval."""
    from smors_drake.model.reduced_plant import ReducedPlant
    from smors_drake.scenario import load_scenario
    from smors_drake.simulate import run

    step = ReducedPlant._update

    def failing(self, context, discrete_state):
        if context.get_time() >= 0.785:
            raise RuntimeError("injected solver failure")
        step(self, context, discrete_state)

    monkeypatch.setattr(ReducedPlant, "_update", failing)
    loaded = load_scenario("diagrams/drop.yaml", time_step_s=0.0005,
                           overrides=["plant.kind=!ReducedCoordinates {}", "initial.hub_position_m=[0, 0, 3]"])
    result = run(loaded)
    assert result.status == "ground_strike", (result.status, result.error)
    assert 0.76 < result.failure_time_s < 0.785
    assert "injected solver failure" in result.error
    assert result.times[-1] <= result.failure_time_s + 1e-12


@pytest.mark.parametrize("command", [["sweep", "energy"],
                                     ["study", str(ROOT / "diagrams/studies/jump_robustness.yaml")],
                                     ["simulate", str(ROOT / "diagrams/hover.yaml")]])
def test_an_output_folder_that_cannot_be_made_is_refused_in_one_line(command, capsys, tmp_path):
    """Issue #27, 1: `--out` where no directory can be made (below a file; /proc where it exists) ends with
    exit 2 and one line naming the folder, for a sweep and a study as for a run (they ended in a traceback)."""
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    places = [blocker / "x"] + ([Path("/proc/x")] if Path("/proc").is_dir() else [])
    for out in places:
        assert main([*command, "--out", str(out)]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and str(out) in err[0] and "Traceback" not in err[0], err


def test_ctrl_c_during_a_compared_run_keeps_this_run_and_stops(tmp_path):
    """Ctrl-C while `compare_with`'s run simulates: the command exits 130 without a traceback, this run is
    written and kept whole (its report says nothing of the comparison), and the compared run stops too."""
    main_file = tmp_path / "main.yaml"
    main_file.write_text(f"base_scenario: {ROOT / 'diagrams/jump.yaml'}\nname: main\nduration_s: 0.2\n"
                         "compare_with: [long.yaml]\n")
    (tmp_path / "long.yaml").write_text(f"base_scenario: {ROOT / 'diagrams/jump.yaml'}\nname: long\n"
                                        "duration_s: 40.0\n")
    out = tmp_path / "run"
    proc = subprocess.Popen(SMORS + ["simulate", str(main_file), "--out", str(out)], cwd=tmp_path,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, preexec_fn=_default_sigint,
                            start_new_session=True, text=True)
    stage = lambda: [p for p in tmp_path.glob(".run.partial-*") if (p / "run.log").exists()]  # noqa: E731
    _wait_for(lambda: stage() and "compared run" in (stage()[0] / "run.log").read_text(), 120,
              "the compared run to start")
    time.sleep(2.0)
    os.killpg(proc.pid, signal.SIGINT)
    output, _ = proc.communicate(timeout=120)
    assert proc.returncode == 130, output
    assert "Traceback" not in output
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["status"] == "ok" and "comparisons" not in metrics
    assert (out / "report.html").exists() and "Compared with" not in (out / "report.html").read_text()
    assert "interrupted during the compared run" in (out / "run.log").read_text()


def test_report_on_a_cut_metrics_json_is_one_line(tmp_path, capsys):
    """Issue #27, 9: half a metrics.json made `smors report DIR` end in a traceback; now exit 2 with one line
    naming the file (the directory is left as it was)."""
    out = tmp_path / "run"
    assert main(["simulate", str(ROOT / "diagrams/hover.yaml"), "--out", str(out), "--duration", "0.02"]) == 0
    text = (out / "metrics.json").read_text()
    (out / "metrics.json").write_text(text[: len(text) // 2])
    capsys.readouterr()
    assert main(["report", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"{out / 'metrics.json'}: not valid JSON" in err[0], err
    (out / "metrics.json").write_text("[1, 2]")
    assert main(["report", str(out)]) == 2 and "not the metrics of a smors run" in capsys.readouterr().err


@pytest.mark.parametrize("command,path,kind,suggests", [
    (["simulate"], "diagrams/studies/paper_design.yaml", "a study file", "smors study"),
    (["simulate"], "diagrams/studies/energy_sweep.yaml", "an energy-sweep file", "smors sweep energy --sweep"),
    (["linearize"], "diagrams/studies/jump_robustness.yaml", "a study file", "smors study"),
    (["study"], "diagrams/jump.yaml", "a scenario file", "smors simulate"),
    (["sweep", "energy", "--sweep"], "diagrams/hover.yaml", "a scenario file", "smors simulate"),
])
def test_the_wrong_kind_of_file_says_what_it_is_and_which_command_takes_it(command, path, kind, suggests, capsys,
                                                                            tmp_path):
    """Issue #27, 10: `smors simulate` on a sweep file said "key 'controller' is required" and `smors study` on a
    scenario printed four unknown-key lines; each now says in one line what the file is and what runs it."""
    assert main([*command, str(ROOT / path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"{kind}, not what smors" in err[0] and suggests in err[0], err
    assert not (tmp_path / "out").exists()


def test_check_refuses_an_out_that_holds_another_sweep(tmp_path, capsys):
    """Issue #27, 10: `smors sweep energy --check` said ok when --out held a different sweep (the real run then
    refused it); it now refuses the same way, and writes nothing."""
    out = tmp_path / "out"
    out.mkdir()
    (out / "sweep.yaml").write_text("name: another\n")
    assert main(["sweep", "energy", "--out", str(out), "--check"]) == 2
    assert "holds other results" in capsys.readouterr().err
    assert main(["study", str(ROOT / "diagrams/studies/jump_robustness.yaml"), "--out", str(out), "--check"]) == 2
    assert sorted(p.name for p in out.iterdir()) == ["sweep.yaml"]


def test_a_second_writer_is_refused_and_a_stale_lock_taken_over(tmp_path, capsys):
    """Issue #27, 9: a second `smors sweep energy` into the --out of a running one wrote into the same folder.
    While a process holds the directory's lock (here: this test's own pid, which is alive), another is refused
    in one line naming it; a lock whose process is gone (kill -9) is stale, said, and taken over; a finished
    run leaves no lock."""
    import subprocess as sp

    from smors_drake.jobs.rundir import LOCK_NAME, definition_copy

    f = ROOT / "diagrams/studies/energy_sweep.yaml"
    out = tmp_path / "sweep"
    out.mkdir()
    (out / "sweep.yaml").write_text(definition_copy(f))  # as the first writer left it: the same sweep resumes
    lock = out / LOCK_NAME
    holder = sp.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        lock.write_text(f"{holder.pid}\n")
        assert main(["sweep", "energy", "--sweep", str(f), "--out", str(out)]) == 2
    finally:
        holder.kill()
        holder.wait()
    err = capsys.readouterr().err
    assert f"is being written by process {holder.pid}" in err and "Traceback" not in err
    assert not (out / "points").exists()
    tiny = tmp_path / "tiny.yaml"  # a short sweep: the gone process's lock is taken over
    tiny.write_text(f"name: tiny\nbase_scenario: {ROOT / 'diagrams/jump.yaml'}\ngravity_fractions: [0.0]\n"
                    "forward_distance_m: 0.25\noverrides: ['compare_with=[]']\n")
    out2 = tmp_path / "tiny"
    out2.mkdir()
    (out2 / "sweep.yaml").write_text(definition_copy(tiny))
    (out2 / LOCK_NAME).write_text(f"{holder.pid}\n")  # its process is gone now
    assert main(["sweep", "energy", "--sweep", str(tiny), "--out", str(out2)]) == 0
    assert f"the lock of process {holder.pid}, which is gone" in capsys.readouterr().err
    assert not (out2 / LOCK_NAME).exists() and (out2 / "energy.csv").exists()


def test_a_full_disk_is_one_line_and_leaves_nothing_half_written(tmp_path, capsys):
    """Issue #27, 9: a full disk while a run writes its outputs ended in a traceback. On a 2 MB tmpfs (where
    this machine lets us mount one) the main job's outputs do not fit: exit 2, one line saying "no space left
    on device", and no half-written run directory to block the rerun."""
    disk = tmp_path / "disk"
    disk.mkdir()
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=2m", "tmpfs", str(disk)], capture_output=True)
    if mounted.returncode != 0:
        pytest.skip(f"cannot mount a small tmpfs here ({mounted.stderr.decode().strip() or 'not root'})")
    try:
        out = disk / "run"
        assert main(["simulate", str(ROOT / "diagrams/jump.yaml"), "--out", str(out), "--set", "compare_with=[]"]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert "no space left on device" in err[-1] and str(out) in err[-1] and "Traceback" not in "".join(err)
        assert list(disk.iterdir()) == []  # the staged directory went with the failure
    finally:
        subprocess.run(["umount", str(disk)], check=True)


def test_kill_9_of_a_sweep_resumes_to_the_uninterrupted_results(tmp_path):
    """Issue #27, fault injection: a sweep killed with SIGKILL (its workers with it) after its first finished
    point. The same command then resumes (taking over the dead process's lock), keeps the finished points,
    takes no half-written file as done, and ends with the CSV of an uninterrupted run, byte for byte."""
    sweep = _small_sweep(tmp_path)
    sweep.write_text("name: kill_9\nbase_scenario: jump.yaml\ngravity_fractions: [0.0, 0.3, 0.6, 1.0]\n"
                     "forward_distance_m: 1.0\n")
    reference = tmp_path / "reference"
    command = ["sweep", "energy", "--sweep", str(sweep), "--workers", "1"]
    assert main([*command, "--out", str(reference)]) == 0
    out = tmp_path / "killed"
    proc = subprocess.Popen(SMORS + [*command, "--out", str(out)], cwd=tmp_path, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    _wait_for(lambda: len(list(out.glob("points/*/*/done.json"))) >= 1, 180, "a first finished point")
    os.killpg(proc.pid, signal.SIGKILL)  # the parent and its workers, at once
    proc.wait(timeout=60)
    _wait_for(lambda: not _children(proc.pid), 30, "the workers to die")
    finished = len(list(out.glob("points/*/*/done.json")))
    assert 1 <= finished < 4 and (out / ".smors.lock").exists()  # the crash left its lock behind
    again = subprocess.run(SMORS + [*command, "--out", str(out)], cwd=tmp_path, capture_output=True, text=True,
                           timeout=300)
    assert again.returncode == 0, again.stderr
    assert "which is gone" in again.stderr and f"{finished} of 4 points already done" in again.stderr
    assert (out / "energy.csv").read_bytes() == (reference / "energy.csv").read_bytes()
    assert not (out / ".smors.lock").exists()


def test_help_shows_defaults_without_argparse_noise(capsys):
    """Issue #26: the help printed "(default: None)" for the required --out and "(default: all cores)
    (default: None)" for --workers; `smors report --help` omitted study directories."""
    for command in (["simulate"], ["sweep", "energy"], ["study"], ["linearize"], ["report"]):
        with pytest.raises(SystemExit):
            main([*command, "--help"])
        text = capsys.readouterr().out
        assert "(default: None)" not in text and "(default: False)" not in text and "(default: [])" not in text
        if command == ["report"]:
            assert "study" in text and "sweep" in text
        if command == ["study"]:
            assert "(default: all cores)" in text and "all cores) (default" not in text
    with pytest.raises(SystemExit):
        main(["sweep", "energy", "--help"])
    assert "(default: diagrams/studies/energy_sweep_efficient.yaml)" in " ".join(capsys.readouterr().out.split())


def test_kill_9_of_a_cma_es_study_resumes_to_the_uninterrupted_results(tmp_path):
    """Issue #27, fault injection: a `!CmaEs` study killed with SIGKILL (its two workers with it) after a first
    finished design. The same command resumes (the dead process's lock taken over), replays the finished
    designs into the optimiser, and ends with the results, the best design and the convergence of an
    uninterrupted run."""
    study = tmp_path / "cma.yaml"
    study.write_text(f"name: kill_9_cma\nbase_scenario: {ROOT / 'diagrams/hover.yaml'}\n"
                     "overrides: ['duration_s=0.4']\ndesign: !CmaEs\n  parameters:\n"
                     "    - {key: vehicle.rotor.tilt_rad, lo: 0.45, hi: 0.9}\n"
                     "    - {key: controller.gains.k_R, lo: 10.0, hi: 100.0}\n"
                     "  objective: propeller_energy_J\n  evaluations: 9\n  population: 3\n  seed: 5\n")
    command = ["study", str(study), "--workers", "2"]
    reference = tmp_path / "reference"
    assert main([*command, "--out", str(reference)]) == 0
    out = tmp_path / "killed"
    proc = subprocess.Popen(SMORS + [*command, "--out", str(out)], cwd=tmp_path, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    _wait_for(lambda: len(list(out.glob("points/*/*/done.json"))) >= 1, 180, "a first finished design")
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait(timeout=60)
    _wait_for(lambda: not _children(proc.pid), 30, "the workers to die")
    finished = len(list(out.glob("points/*/*/done.json")))
    assert 1 <= finished < 9 and (out / ".smors.lock").exists() and not (out / "results.csv").exists()
    again = subprocess.run(SMORS + [*command, "--out", str(out)], cwd=tmp_path, capture_output=True, text=True,
                           timeout=300)
    assert again.returncode == 0 and "Traceback" not in again.stderr, again.stderr
    assert "which is gone" in again.stderr and f"{finished} of " in again.stderr
    assert _results(out / "results.csv") == _results(reference / "results.csv")
    best = [json.loads((d / "metrics.json").read_text())["best"] for d in (out, reference)]
    for b in best:  # the best design's run, without its timing
        b["row"] = {k: v for k, v in b["row"].items() if k not in ("wall_time_s", "realtime_factor", "resumed")}
    assert best[0] == best[1] and best[0]["row"]["status"] == "ok"
    assert not (out / ".smors.lock").exists()


def test_kill_9_of_a_dask_worker_and_of_a_point_process_is_recovered_by_itself(tmp_path):
    """Issue #27, fault injection: during `smors study --dask-local 2`, SIGKILL to one Dask worker (its nanny
    starts a new one, the scheduler gives its point to a worker that lives) and to the other worker's point
    process (the worker forks a new one and runs the point again). Measured: the study completes by itself,
    exit 0, with the results of an uninterrupted run on the process pool, and leaves no process behind."""
    pytest.importorskip("distributed")
    study = tmp_path / "mc.yaml"
    study.write_text(f"name: kill_9_dask\nbase_scenario: {ROOT / 'diagrams/hover.yaml'}\n"
                     "overrides: ['duration_s=1.0']\ndesign: !MonteCarlo\n  samples: 6\n  seed: 3\n  keys:\n"
                     "    - {key: true_vehicle.hub.mass_kg, kind: uniform, lo: 0.9, hi: 1.1, relative: true}\n")
    reference = tmp_path / "reference"
    assert main(["study", str(study), "--workers", "1", "--out", str(reference)]) == 0
    out = tmp_path / "dask"
    proc = subprocess.Popen(SMORS + ["study", str(study), "--dask-local", "2", "--out", str(out)], cwd=tmp_path,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, start_new_session=True, text=True)

    def workers() -> list[int]:  # the LocalCluster's worker processes, each with its kept point process
        ps = subprocess.run(["ps", "-o", "pid=", "--ppid", str(proc.pid)], capture_output=True, text=True).stdout
        return [int(p) for p in ps.split()]

    def point_process(worker: int) -> list[int]:
        ps = subprocess.run(["ps", "-o", "pid=", "--ppid", str(worker)], capture_output=True, text=True).stdout
        return [int(p) for p in ps.split()]

    _wait_for(lambda: len(list(out.glob("points/*/done.json"))) >= 1 and len(workers()) == 2
              and all(point_process(w) for w in workers()), 180, "a first finished point on two warm workers")
    first, second = workers()
    os.kill(first, signal.SIGKILL)
    os.kill(point_process(second)[0], signal.SIGKILL)
    output, _ = proc.communicate(timeout=300)
    assert proc.returncode == 0 and "Traceback" not in output, output
    assert "6 of 6 points, 6 ok" in output
    assert _results(out / "results.csv") == _results(reference / "results.csv")
    _wait_for(lambda: not _children(proc.pid), 30, "every process of the study to end")


CORRUPTIONS = ("cut in half", "emptied", "binary garbage")


def _corrupt(path: Path, how: str) -> None:
    data = path.read_bytes()
    path.write_bytes({"cut in half": data[: len(data) // 2], "emptied": b"",
                      "binary garbage": b"\x00\xff\x13garbage\x00" * 8}[how])


@pytest.fixture(scope="module")
def finished_dirs(tmp_path_factory):
    """A finished run, sweep and study directory (small and quick), copied afresh for each corruption."""
    root = tmp_path_factory.mktemp("finished")
    assert main(["simulate", str(ROOT / "diagrams/hover.yaml"), "--out", str(root / "run"), "--duration", "0.05"]) == 0
    sweep = root / "sweep.yaml"
    sweep.write_text(f"name: corrupt\nbase_scenario: {ROOT / 'diagrams/jump.yaml'}\ngravity_fractions: [0.0, 0.5]\n"
                     "forward_distance_m: 0.25\noverrides: ['compare_with=[]']\n")
    assert main(["sweep", "energy", "--sweep", str(sweep), "--out", str(root / "sweep"), "--workers", "1"]) == 0
    study = root / "study.yaml"
    study.write_text(f"name: corrupt\nbase_scenario: {ROOT / 'diagrams/hover.yaml'}\noverrides: ['duration_s=0.05']\n"
                     "design: !Grid\n  axes:\n    - {key: vehicle.rotor.tilt_rad, values: [0.55, 0.611]}\n")
    assert main(["study", str(study), "--out", str(root / "study"), "--workers", "1"]) == 0
    return root


# (directory, file in it): what a crash, a disk fault or a hand can leave broken
CORRUPTED = [("run", "metrics.json"), ("run", "log.npz"), ("run", "scenario.yaml"), ("run", "vehicle.yaml"),
             ("run", "figures.json"),
             ("sweep", "points/jump/gamma_0.500/done.json"), ("sweep", "sweep.yaml"), ("sweep", "metrics.json"),
             ("sweep", "energy.csv"), ("study", "points/p0001/done.json"), ("study", "study.yaml"),
             ("study", "metrics.json"), ("study", "results.csv")]


@pytest.mark.parametrize("how", CORRUPTIONS)
@pytest.mark.parametrize("kind,name", CORRUPTED)
def test_a_corrupted_file_is_named_or_recomputed_never_a_traceback(kind, name, how, finished_dirs, tmp_path,
                                                                     capsys):
    """Issue #27, fault injection: a file of a finished run, sweep or study directory cut in half, emptied or
    overwritten with garbage. `smors report DIR`, and the command that resumes the directory (a rerun of a
    run's own scenario.yaml; the sweep or study into the same --out), either recompute what is broken and
    exit 0, or exit 2 in one line naming the broken file; never a traceback, never a result taken from it."""
    import shutil

    d = tmp_path / kind
    shutil.copytree(finished_dirs / kind, d)
    _corrupt(d / name, how)
    capsys.readouterr()
    resume = {"run": ["simulate", str(d / "scenario.yaml"), "--out", str(tmp_path / "again")],
              "sweep": ["sweep", "energy", "--sweep", str(finished_dirs / "sweep.yaml"), "--out", str(d),
                        "--workers", "1"],
              "study": ["study", str(finished_dirs / "study.yaml"), "--out", str(d), "--workers", "1"]}[kind]
    for argv in (["report", str(d)], resume):
        try:
            code = main(argv)
        except BaseException as e:  # noqa: BLE001 -- a traceback for the user
            raise AssertionError(f"{argv[0]} after {name} {how}: {type(e).__name__}: {e}") from None
        err = capsys.readouterr().err.strip().splitlines()
        # named (2): what the command reads and cannot rebuild; recomputed (0): a point, a table or the summary
        # that the finished points rebuild, a log the report does not read, a definition copy whose points
        # are each checked by their own fingerprint
        # (the report shows a definition without its end line with a warning, one that is not text it refuses)
        named = ({"metrics.json", "figures.json", "energy.csv", "results.csv"}
                 | ({"scenario.yaml", "sweep.yaml", "study.yaml"} if how == "binary garbage" else set())
                 if argv[0] == "report" else {"scenario.yaml", "vehicle.yaml"})
        expected = 2 if name.split("/")[-1] in named else 0
        assert code == expected, (argv, code, err)
        if argv[0] == "report" and code == 0 and name in ("scenario.yaml", "sweep.yaml", "study.yaml"):
            assert f"{name} lacks its last line" in (d / "report.html").read_text()
        if code == 2:
            assert len(err) == 1 and name.split("/")[-1] in err[0], (argv, err)


def test_a_record_written_before_the_end_line_still_reruns(tmp_path):
    """A run directory written before its records gained their end line (the old header) reruns as before; the
    same text under the new header, which promises the end line, is refused as cut short."""
    from smors_drake.scenario import load_scenario
    from smors_drake.yaml_io import OLD_RECORD_HEADERS, RECORD_HEADERS, read_document

    body = (ROOT / "diagrams/hover.yaml").read_text()
    old = tmp_path / "old.yaml"
    old.write_text(OLD_RECORD_HEADERS[0] + body)
    assert load_scenario(old).scenario.name == "hover"
    new = tmp_path / "new.yaml"
    new.write_text(RECORD_HEADERS["scenario"] + body)
    with pytest.raises(Exception, match="cut short"):
        read_document(new)
