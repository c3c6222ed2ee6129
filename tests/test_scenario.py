"""Scenarios written on a base (``base_scenario:``): Drake's layering, rebased paths, what is refused."""

import dataclasses
from pathlib import Path

import pytest

from smors_drake.cli import main
from smors_drake.scenario import load_scenario
from smors_drake.yaml_io import ParameterError, scenario_yaml

ROOT = Path(__file__).resolve().parents[1]
JUMP = ROOT / "diagrams" / "jump.yaml"


def _same_but(child, base, **fields):
    """``child``'s scenario YAML with ``fields`` (dotted keys) set from ``base``: equal to ``base``'s?"""
    child = dataclasses.replace(child)
    for key in fields:
        *path, leaf = key.split(".")
        target, source = child, base
        for name in path:
            target, source = getattr(target, name), getattr(source, name)
        setattr(target, leaf, getattr(source, leaf))
    return scenario_yaml(child) == scenario_yaml(base)


def test_the_variants_are_their_base_but_for_the_lines_they_write():
    """jump_level.yaml and jump_efficient.yaml are the main job but for the keys they give (a same-tag variant
    merges key by key: the gains, the ball and the vehicle come from jump.yaml), and step.yaml is hover.yaml
    but for its reference and duration."""
    jump = load_scenario(JUMP).scenario
    level = load_scenario(ROOT / "diagrams/jump_level.yaml").scenario
    assert level.reference.attitude == "velocity_level_in_contact" and level.plant.kind.substeps == 4
    assert _same_but(level, jump, name=0, description=0, compare_with=0, **{
        "reference.attitude": 0, "reference.level_band_m": 0, "plant.kind": 0})
    efficient = load_scenario(ROOT / "diagrams/jump_efficient.yaml").scenario
    assert efficient.controller.contact_law.enabled and efficient.controller.gains.k_p == jump.controller.gains.k_p
    assert _same_but(efficient, jump, name=0, description=0, compare_with=0, **{
        "reference.attitude": 0, "controller.contact_law": 0, "controller.contact_sensor": 0})
    hover = load_scenario(ROOT / "diagrams/hover.yaml").scenario
    step = load_scenario(ROOT / "diagrams/step.yaml").scenario
    assert step.reference.position_m == [0.5, 0.0, 1.0] and step.duration_s == 6.0
    assert _same_but(step, hover, name=0, description=0, duration_s=0, reference=0)
    for name in ("jump_level", "jump_efficient", "step"):  # a few lines each, not copies
        assert len((ROOT / "diagrams" / f"{name}.yaml").read_text().splitlines()) < 40, name


def test_lists_replace_and_another_tag_replaces_the_section(tmp_path):
    child = tmp_path / "child.yaml"
    child.write_text(f"base_scenario: {JUMP}\ninitial: {{hub_position_m: [1.0, 2.0, 0.38]}}\n"
                     "reference: !Setpoint {position_m: [1.0, 2.0, 1.0]}\n")
    s = load_scenario(child).scenario
    jump = load_scenario(JUMP).scenario
    assert s.initial.hub_position_m == [1.0, 2.0, 0.38]  # the list replaced, not merged
    assert s.initial.hub_velocity_mps == jump.initial.hub_velocity_mps  # the rest of the section kept
    assert type(s.reference).__name__ == "Setpoint" and s.reference.rpy_deg == [0.0, 0.0, 0.0]  # its defaults
    assert s.controller == jump.controller and s.plant == jump.plant and s.base_scenario == ""


def test_an_untagged_variant_section_over_a_base_is_refused(tmp_path):
    """Untagged, Drake's loader would read the section as the Union's first kind and reset the base's."""
    child = tmp_path / "child.yaml"
    child.write_text(f"base_scenario: {JUMP}\nreference: {{gravity_fraction: 0.5}}\n")
    with pytest.raises(ParameterError, match="key 'reference' must name its kind .*!BouncingBall") as error:
        load_scenario(child)
    assert str(child) in str(error.value)
    child.write_text(f"base_scenario: {JUMP}\nplant: {{kind: {{substeps: 4}}}}\n")
    with pytest.raises(ParameterError, match="key 'plant.kind' must name its kind .*!ReducedCoordinates"):
        load_scenario(child)
    child.write_text(f"base_scenario: {JUMP}\nreference: !BouncingBall {{gravity_fraction: 0.5}}\n")
    merged = load_scenario(child).scenario.reference
    assert merged.gravity_fraction == 0.5 and merged.ball_radius_m == 0.18  # tagged: on the base's (default 0.25)


def test_a_cycle_of_bases_and_a_missing_base_are_refused(tmp_path):
    a, b = tmp_path / "a.yaml", tmp_path / "b.yaml"
    a.write_text("base_scenario: b.yaml\n")
    b.write_text("base_scenario: a.yaml\ncontroller: !Passive {}\n")
    with pytest.raises(ParameterError, match="the bases form a cycle"):
        load_scenario(a)
    a.write_text("base_scenario: a.yaml\n")
    with pytest.raises(ParameterError, match="cycle"):
        load_scenario(a)
    a.write_text("base_scenario: missing.yaml\n")
    with pytest.raises(ParameterError, match="key 'base_scenario' = 'missing.yaml': no such file"):
        load_scenario(a)
    with pytest.raises(ParameterError, match="'base_scenario' is read from the file only"):
        load_scenario(JUMP, overrides=[f"base_scenario={b}"])


def test_relative_paths_of_a_base_are_rebased_onto_the_child(tmp_path):
    """A base in another folder names its vehicle and plugin files relative to itself; a child two folders
    away gets the same vehicle and the plugin's variant."""
    base_dir, child_dir = tmp_path / "bases", tmp_path / "here" / "deeper"
    (base_dir / "vehicles").mkdir(parents=True)
    child_dir.mkdir(parents=True)
    (base_dir / "vehicles" / "heavy.yaml").write_text("hub: {mass_kg: 1.5}\n")
    (base_dir / "marker.py").write_text(
        "import dataclasses\nfrom smors_drake.variants.base import ControllerVariant, register_controller\n\n\n"
        "@register_controller\n@dataclasses.dataclass\nclass RebasedMarker(ControllerVariant):\n"
        "    needs_reference = False\n\n    def add_to_builder(self, builder, ctx, reference_port):\n"
        "        return None\n")
    (base_dir / "base.yaml").write_text("vehicle_file: vehicles/heavy.yaml\nplugins: [marker.py]\n"
                                        "controller: !RebasedMarker {}\n")
    child = child_dir / "child.yaml"
    child.write_text("base_scenario: ../../bases/base.yaml\nduration_s: 0.5\n")
    loaded = load_scenario(child)
    assert loaded.params.hub.mass_kg == 1.5
    assert loaded.vehicle_path.resolve() == (base_dir / "vehicles" / "heavy.yaml").resolve()
    assert loaded.scenario.plugins == ["../../bases/marker.py"]
    assert type(loaded.scenario.controller).__name__ == "RebasedMarker"
    # a child's own plugins add to the base's (the base's kinds need theirs), and its run reruns
    (child_dir / "other.py").write_text("X = 1\n")
    child.write_text("base_scenario: ../../bases/base.yaml\nduration_s: 0.02\nplugins: [other.py]\n")
    assert load_scenario(child).scenario.plugins == ["../../bases/marker.py", "other.py"]
    out = tmp_path / "run"
    assert main(["simulate", str(child), "--out", str(out)]) == 0
    assert type(load_scenario(out / "scenario.yaml").scenario.controller).__name__ == "RebasedMarker"


def test_a_runs_scenario_yaml_is_the_whole_effective_scenario(tmp_path):
    """The run directory of a child holds every key, on no base: it reruns as the same scenario."""
    child = tmp_path / "child.yaml"
    child.write_text(f"base_scenario: {ROOT / 'diagrams' / 'step.yaml'}\nname: child\nduration_s: 0.02\n")
    out = tmp_path / "run"
    assert main(["simulate", str(child), "--out", str(out)]) == 0
    written = (out / "scenario.yaml").read_text()
    assert "base_scenario: ''" in written and "!Setpoint" in written and "k_R" in written
    rerun = load_scenario(out / "scenario.yaml").scenario
    original = load_scenario(child).scenario
    assert _same_but(rerun, original, vehicle_file=0)


def test_compare_with_runs_the_other_scenario_beside_this_one_and_reports_its_own_numbers(tmp_path):
    """``compare_with``: ``smors simulate`` runs the named file into OUT/compare/<stem>/ and the report tables
    that run's numbers (read from its own metrics.json, which differ from this run's: another attitude); the
    recorded scenario.yaml names none and the fingerprint ignores it; a child of the scenario does not inherit
    it; a missing file is refused before anything runs."""
    import json

    from smors_drake.yaml_io import scenario_fingerprint

    main_file = tmp_path / "main.yaml"
    main_file.write_text(f"base_scenario: {JUMP}\nname: main\nduration_s: 0.4\ncompare_with: [other.yaml]\n")
    (tmp_path / "other.yaml").write_text(f"base_scenario: {JUMP}\nname: other\nduration_s: 0.4\n"
                                         "reference: !BouncingBall {attitude: velocity_transposed}\n")
    out = tmp_path / "run"
    assert main(["simulate", str(main_file), "--out", str(out)]) == 0
    mine = json.loads((out / "metrics.json").read_text())
    theirs = json.loads((out / "compare/other/metrics.json").read_text())
    row = mine["comparisons"][0]
    assert row["run_dir"] == "compare/other" and row["name"] == "other"
    assert row["peak_attitude_error_deg"] == theirs["peak_attitude_error_deg"] != mine["peak_attitude_error_deg"]
    assert f"{theirs['peak_attitude_error_deg']:.1f}" in (out / "report.html").read_text()
    assert "compare_with: []" in (out / "scenario.yaml").read_text()
    assert scenario_fingerprint(load_scenario(main_file)) == scenario_fingerprint(load_scenario(out / "scenario.yaml"))
    child = tmp_path / "child.yaml"
    child.write_text("base_scenario: main.yaml\nname: child\n")
    assert load_scenario(child).scenario.compare_with == []
    main_file.write_text(main_file.read_text().replace("other.yaml", "missing.yaml"))
    with pytest.raises(ParameterError, match=r"compare_with\[0\].*missing.yaml"):
        load_scenario(main_file)


def test_start_at_reference_puts_the_hub_on_the_ball_whatever_the_file_says():
    """initial.start_at_reference: the hub starts at the reference's initial position and velocity, so a wrong
    hub_position_m / hub_velocity_mps changes nothing (bit-identical to the file's exact values), and a lower
    release height moves the start with it; refused without a reference-driven controller."""
    from smors_drake.evaluation.metrics import run_metrics
    from smors_drake.simulate import run

    exact = run_metrics(run(load_scenario(JUMP, duration_s=0.3)))
    moved = load_scenario(JUMP, duration_s=0.3, overrides=["initial.start_at_reference=true",
                                                             "initial.hub_position_m=[0, 0, 1.0]",
                                                             "initial.hub_velocity_mps=[0, 0, 0]"])
    assert run_metrics(run(moved))["peak_position_error_m"] == exact["peak_position_error_m"]
    assert moved.scenario.initial.hub_position_m == [0.0, 0.0, 0.38]
    assert moved.scenario.initial.hub_velocity_mps == [2.5, 0.0, 0.0]
    lower = load_scenario(JUMP, duration_s=0.3, overrides=["initial.start_at_reference=true",
                                                            "reference.release_height_m=0.33"])
    assert run(lower).status == "ok" and lower.scenario.initial.hub_position_m == [0.0, 0.0, 0.33]
    with pytest.raises(ParameterError, match="start_at_reference"):
        load_scenario(ROOT / "diagrams/drop.yaml", overrides=["initial.start_at_reference=true"])


def test_a_reference_under_a_controller_that_tracks_none_is_refused_before_the_run():
    """Issue #27, 5: drop.yaml (!Passive) with a !BouncingBall used to run and then crash writing the metrics
    (KeyError 'ball': the reference was never built); now the input is refused in one line naming the key."""
    with pytest.raises(ParameterError, match=r"key 'reference' = '!BouncingBall'.*!Passive, which tracks no"):
        load_scenario(ROOT / "diagrams/drop.yaml", overrides=["reference=!BouncingBall {}"])


def test_a_command_line_true_vehicle_override_wins_over_the_files(tmp_path):
    """Issue #27, 11: `--set true_vehicle.KEY=VALUE` applies after the file's true_vehicle_overrides (the command
    line wins), and neither changes the vehicle the controller knows."""
    f = tmp_path / "s.yaml"
    f.write_text(f"base_scenario: {ROOT / 'diagrams/hover.yaml'}\ntrue_vehicle_overrides: ['hub.mass_kg=1.3']\n")
    assert load_scenario(f).true_params.hub.mass_kg == 1.3
    loaded = load_scenario(f, overrides=["true_vehicle.hub.mass_kg=1.5"])
    assert loaded.true_params.hub.mass_kg == 1.5 and loaded.params.hub.mass_kg == 1.2
    assert loaded.scenario.true_vehicle_overrides[-1] == "hub.mass_kg=1.5"
