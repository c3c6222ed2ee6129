"""Reports read like a paper: every metric a run writes is catalogued (group, unit, meaning), and the
report shows them grouped."""

from pathlib import Path

import pytest

from smors_drake.reports.catalog import GROUPS, METRICS, grouped_tables

DIAGRAMS = Path(__file__).resolve().parents[1] / "diagrams"


@pytest.mark.parametrize("scenario,duration", [("step.yaml", 0.2), ("drop.yaml", 0.3),
                                               ("jump_efficient.yaml", 0.5), ("jump.yaml", 0.3)])
def test_every_metric_of_a_run_is_catalogued(scenario, duration):
    from smors_drake.diagram import build_diagram
    from smors_drake.evaluation.metrics import run_metrics
    from smors_drake.scenario import load_scenario
    from smors_drake.simulate import run

    loaded = load_scenario(DIAGRAMS / scenario, duration_s=duration)
    metrics = {"job": "simulate"} | run_metrics(run(loaded, build_diagram(loaded)))
    missing = sorted(set(metrics) - set(METRICS) - {"job", "scenario_definition"})
    assert not missing, f"metrics without a catalogue entry (reports/catalog.py): {missing}"
    html = grouped_tables(metrics)
    assert "<h3>Tracking</h3>" in html or scenario == "drop.yaml"
    assert "<h3>Other</h3>" not in html


def test_catalogue_groups_and_units():
    assert all(group in GROUPS for group, _, _ in METRICS.values())
    for key, (_, unit, meaning) in METRICS.items():
        assert meaning, key
        for suffix, expected in (("_m", "m"), ("_deg", "deg"), ("_J", "J"), ("_Ns", "N s"), ("_s", "s")):
            if key.endswith(suffix) and not key.endswith("_radps"):
                assert unit == expected, (key, unit)
                break
    html = grouped_tables({"peak_position_error_m": 0.123456789, "new_metric": [1.0] * 20})
    assert "0.123457 m" in html and "<h3>Other</h3>" in html and "(20 in all)" in html


def test_a_complete_sweep_of_lost_points_does_not_read_as_ok():
    """The report header of a sweep or study says how many points are not ok beside its job status."""
    from smors_drake.reports.html import points_judgement

    sweep = {"status": "ok", "points": 4, "gaits": {"a": {"statuses": {"ok": 1, "lost_tracking": 1}},
                                                    "b": {"statuses": {"ground_strike": 2}}}}
    assert "3 of 4 points are not ok" in points_judgement(sweep)
    study = {"status": "incomplete", "points": 4, "points_finished": 3, "statuses": {"ok": 3}}
    assert "3 of 4 points ran" in points_judgement(study) and "all 3 points are ok" in points_judgement(study)
    failed = {"status": "incomplete", "points": 2, "points_finished": 2, "statuses": {"ok": 1, "failed": 1}}
    assert "every point ran; 1 of 2 points are not ok" in points_judgement(failed)
    assert points_judgement({"status": "ok"}) == ""  # a single run: its status says it all


def test_the_diagram_overview_collapses_every_system_into_one_block(tmp_path):
    """Issue #26: the report's diagram was the full graph in a 450 px box, readable only in fragments. The
    overview collapses the subsystems into blocks: every system of the diagram sits in exactly one block
    (none lost, none twice), the closed loop's signals name its edges, and the report shows the overview
    with the full graph one click away (diagram.svg)."""
    import re
    import shutil

    from smors_drake.cli import main
    from smors_drake.diagram import build_diagram, overview_dot
    from smors_drake.scenario import load_scenario

    root = Path(__file__).resolve().parents[1]
    built = build_diagram(load_scenario(root / "diagrams/hover.yaml"))
    dot = overview_dot(built.diagram)
    nodes = dict(re.findall(r'^  "([^"]+)" \[label=<<b>[^<]+</b><br/><font [^>]+>([^<]*)</font>>\];$', dot, re.M))
    assert set(nodes) == {"plant", "reference", "controller", "actuators", "sensing", "loggers"}, nodes
    def count(members: str) -> int:  # "a, b, c, d +2 more" lists 6 systems
        more = re.search(r" \+(\d+) more$", members)
        return len(members.split(", ")) + (int(more.group(1)) if more else 0)

    assert sum(count(m) for m in nodes.values()) == len(built.diagram.GetSystems())
    edges = set(re.findall(r'^  "([^"]+)" -> "([^"]+)" \[label="([^"]*)"', dot, re.M))
    labels = {(a, b): label for a, b, label in edges}
    assert "state" in labels[("plant", "controller")] and labels[("reference", "controller")] == "reference"
    assert any(a == "actuators" and b == "plant" for a, b, _ in edges)
    if shutil.which("dot") is None:
        pytest.skip("Graphviz is not installed: the report's picture is not drawn")
    out = tmp_path / "run"
    assert main(["simulate", str(root / "diagrams/hover.yaml"), "--out", str(out), "--duration", "0.02"]) == 0
    report = (out / "report.html").read_text()
    assert 'alt="diagram overview"' in report and 'href="diagram.svg"' in report
    assert (out / "diagram.svg").read_bytes().startswith(b"<?xml")


def test_structured_metrics_are_tables_or_sentences_and_nan_is_none():
    """Issue #26: a study report ended with `smallest_ok` as ~20 lines of raw nested lists, a sweep report
    showed `hold_speed_pitch_band_deg: [nan, nan]`. A flat mapping is a sentence, anything nested a table,
    NaN and None are "none"; the authority's texts say why there is none."""
    from smors_drake.evaluation.actuation import acceleration_range_text, hold_band_text
    from smors_drake.reports.catalog import value_html

    assert value_html({"ok": 3, "lost_tracking": 1}) == "ok: 3; lost_tracking: 1"
    assert value_html([float("nan"), None, 1.5]) == "[none, none, 1.5]"
    nested = value_html({"groups": [{"others": {"k": "a"}, "along": [[0.55, "ok", 1e-5], [0.6, "ok", 2e-5]]}]})
    assert nested.startswith("<table") and "[[" not in nested and "<td>0.55</td><td>ok</td>" in nested
    assert "nan" not in grouped_tables({"authority": {"jump": {"at_full_gravity": {
        "hold_speed_pitch_band_deg": None, "takeoff_forward_acceleration_range_mps2": [float("nan")] * 2}}}})
    assert hold_band_text(None) == "for no pitch within +-40 deg"
    assert hold_band_text([-19.0, 26.5]) == "for pitches within -19.0..26.5 deg"
    assert "cannot even balance the weight" in acceleration_range_text(None)
    assert acceleration_range_text([-7.9, -0.51]) == "only forward accelerations in [-7.90, -0.51] m/s^2"


def test_a_design_dict_is_split_into_columns():
    """Issue #26: a gains choice ("{k_R: [36.0, 36.0, 36.0], k_w: [12.0, 12.0, 12.0]}") wrapped over four lines
    in each row of a study's points table; it is one column per entry, a list of equal elements one value."""
    from smors_drake.reports.study import design_columns

    gains = "controller.gains"
    rows = [{gains: "{k_R: [36.0, 36.0, 36.0], k_w: [12.0, 12.0, 12.0]}", "vehicle.rotor.tilt_rad": "0.45"},
            {gains: "{k_R: [144.0, 144.0, 144.0], k_w: [24.0, 24.0, 24.0]}", "vehicle.rotor.tilt_rad": "0.8"}]
    columns = design_columns(rows, ["controller.gains", "vehicle.rotor.tilt_rad"])
    assert [c for c, _ in columns] == ["controller.gains.k_R", "controller.gains.k_w", "vehicle.rotor.tilt_rad"]
    assert [[cell(r) for _, cell in columns] for r in rows] == [["36", "12", "0.45"], ["144", "24", "0.8"]]
