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
