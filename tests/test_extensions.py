"""The worked examples of control/README.md run as written: a new reference and a new controller,
each one file, chosen by tag in a scenario file, without touching any other file."""

import json
import re
from pathlib import Path

import numpy as np

from smors_drake.cli import main

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "smors_drake" / "control" / "README.md"
MODEL_README = ROOT / "smors_drake" / "model" / "README.md"


def _blocks(tmp_path, readme=README) -> dict:
    """Write every ```lang file=NAME block of ``readme`` to tmp_path; name -> path."""
    out = {}
    for name, body in re.findall(r"```\w+ file=(\S+)\n(.*?)```", readme.read_text(), flags=re.S):
        (tmp_path / name).write_text(body)
        out[name] = tmp_path / name
    return out


def test_readme_reference_runs_from_its_own_file(tmp_path):
    files = _blocks(tmp_path)
    assert {"circle_reference.py", "circle.yaml", "altitude_hold.py"} <= set(files)
    out = tmp_path / "run"
    assert main(["simulate", str(files["circle.yaml"]), "--out", str(out), "--duration", "1.5"]) == 0
    m = json.loads((out / "metrics.json").read_text())
    assert m["status"] == "ok" and m["reference_kind"] == "Circle"
    # it really flies the circle: a quarter turn in 1.5 s, within 2 cm of the radius
    assert m["circle_radius_error_max_m"] < 0.02
    assert m["peak_position_error_m"] < 0.05
    assert (out / "response.png").stat().st_size > 0


def test_readme_controller_holds_the_altitude(tmp_path):
    files = _blocks(tmp_path)
    scenario = tmp_path / "altitude.yaml"
    scenario.write_text("name: altitude\nplugins: [altitude_hold.py]\nplant: {time_step_s: 0.002}\n"
                        "duration_s: 3.0\ninitial: {hub_position_m: [0.0, 0.0, 1.0], start_at_hover_trim: true}\n"
                        "controller: !AltitudeHold {k_p: 4.0, k_d: 4.0}\n"
                        "reference: !Setpoint {position_m: [0.0, 0.0, 1.1]}\n")
    assert files["altitude_hold.py"].exists()
    out = tmp_path / "run"
    assert main(["simulate", str(scenario), "--out", str(out)]) == 0
    m = json.loads((out / "metrics.json").read_text())
    assert m["controller_kind"] == "AltitudeHold" and m["status"] == "ok"
    log = np.load(out / "log.npz")
    z = log["state"][:, list(log["state_names"]).index("hub_floating_z")]
    # critically damped at 2 rad/s: (1 + 2 t) exp(-2 t) of the 0.1 m step is 1.7 mm at 3 s
    assert abs(z[-1] - 1.1) < 0.01 and z.max() < 1.11


def test_a_plugin_kind_without_its_required_method_is_refused_by_name(tmp_path, capsys):
    """A reference kind that leaves add_to_builder undefined is refused when its file is imported, in one
    line naming the file and the method, before anything is built (no traceback)."""
    (tmp_path / "bad.py").write_text(
        "import dataclasses\nfrom smors_drake.scenario import ReferenceVariant, register_reference\n\n\n"
        "@register_reference\n@dataclasses.dataclass\nclass Halfway(ReferenceVariant):\n"
        "    def initial_reference(self, ctx):\n        return None\n")
    scenario = tmp_path / "bad.yaml"
    scenario.write_text("name: bad\nplugins: [bad.py]\ncontroller: !PaperController {}\nreference: !Halfway {}\n")
    assert main(["simulate", str(scenario), "--out", str(tmp_path / "run")]) == 2
    err = capsys.readouterr().err
    assert "bad.py" in err and "must define add_to_builder" in err and "Traceback" not in err
    assert not (tmp_path / "run").exists()


def test_readme_plant_kind_flies_the_step_as_the_multibody_plant_does(tmp_path):
    """model/README.md's third plant kind, !FreeFlight (the exact reduced dynamics in continuous time, one
    file), runs the step of diagrams/step.yaml from its own scenario file written on that base, and flies it
    as the MultibodyPlant does over the first 0.6 s: the hub within 1.5 mm and the segment curvatures within
    5e-3 rad, three times what was measured (0.44 mm and 1.6e-3 rad: the MultibodyPlant's 2 ms step against
    an error-controlled integrator), while the hub moves 0.11 m and the curvatures up to 0.028 rad."""
    files = _blocks(tmp_path, MODEL_README)
    assert {"free_flight.py", "free_flight_step.yaml"} <= set(files)
    for name in ("step.yaml", "hover.yaml"):  # the base and its base, beside the scenario
        (tmp_path / name).write_text((ROOT / "diagrams" / name).read_text())
    out = tmp_path / "run"
    assert main(["simulate", str(files["free_flight_step.yaml"]), "--out", str(out), "--duration", "0.6"]) == 0
    m = json.loads((out / "metrics.json").read_text())
    assert m["status"] == "ok" and m["plant_kind"] == "free_flight" and "pcc_residual_max_m" not in m
    reference = tmp_path / "multibody"
    assert main(["simulate", str(ROOT / "diagrams" / "step.yaml"), "--out", str(reference), "--duration", "0.6"]) == 0
    free, chain = np.load(out / "log.npz"), np.load(reference / "log.npz")
    names = list(free["state_names"])
    assert names == list(chain["state_names"])  # the same plant-state layout on both kinds
    hub = [names.index(f"hub_floating_{axis}") for axis in "xyz"]
    np.testing.assert_allclose(free["state"][:, hub], chain["state"][:, hub], atol=1.5e-3)
    assert np.ptp(chain["state"][:, hub[0]]) > 0.1  # m: the step is under way
    theta1 = [k for k, n in enumerate(names) if n.endswith("_revolute1_q")]
    theta4 = [k for k, n in enumerate(names) if n.endswith("_revolute4_q")]
    assert len(theta1) == len(theta4) == 6

    def curvatures(log):
        return log["state"][:, theta1] + log["state"][:, theta4]

    np.testing.assert_allclose(curvatures(free), curvatures(chain), atol=5e-3)
    assert np.ptp(curvatures(chain), axis=0).max() > 0.02  # rad: the arms move


def test_a_plugin_subclass_of_a_built_in_kind_round_trips_through_the_run_directory(tmp_path):
    """Issue #27, 8: a plugin reference that subclasses !BouncingBall with a field of its own was recorded as
    !BouncingBall without that field, and its rerun silently ran the built-in kind. Now the run's scenario.yaml
    keeps its tag and fields: it reloads to the same kind and the same fingerprint, and reruns bit for bit."""
    from smors_drake.scenario import load_scenario
    from smors_drake.yaml_io import scenario_fingerprint

    (tmp_path / "rp.py").write_text(
        "import dataclasses\nfrom smors_drake.variants.base import register_reference\n"
        "from smors_drake.variants.bouncing_ball import BouncingBall\n\n\n@register_reference\n"
        "@dataclasses.dataclass\nclass ReversedPitchBall(BouncingBall):\n    extra_gain: float = 2.0\n")
    scenario = tmp_path / "s.yaml"
    scenario.write_text(f"base_scenario: {ROOT / 'diagrams/jump.yaml'}\nplugins: [rp.py]\ncompare_with: []\n"
                        "duration_s: 0.3\n"
                        "reference: !ReversedPitchBall {extra_gain: 3.0, attitude: velocity_transposed}\n")
    out, again = tmp_path / "run", tmp_path / "again"
    assert main(["simulate", str(scenario), "--out", str(out)]) == 0
    text = (out / "scenario.yaml").read_text()
    assert "reference: !ReversedPitchBall" in text and "extra_gain: 3.0" in text
    recorded = load_scenario(out / "scenario.yaml")
    assert type(recorded.scenario.reference).__name__ == "ReversedPitchBall"
    assert recorded.scenario.reference.extra_gain == 3.0
    assert scenario_fingerprint(recorded) == scenario_fingerprint(load_scenario(scenario))
    assert main(["simulate", str(out / "scenario.yaml"), "--out", str(again)]) == 0
    first, second = (json.loads((d / "metrics.json").read_text()) for d in (out, again))
    assert first["peak_position_error_m"] == second["peak_position_error_m"]
    assert first["reference_kind"] == second["reference_kind"] == "ReversedPitchBall"
    np.testing.assert_array_equal(np.load(out / "log.npz")["state"], np.load(again / "log.npz")["state"])
