"""The worked examples of control/README.md run as written: a new reference and a new controller,
each one file, chosen by tag in a scenario file, without touching any other file."""

import json
import re
from pathlib import Path

import numpy as np

from smors_drake.cli import main

README = Path(__file__).resolve().parents[1] / "smors_drake" / "control" / "README.md"


def _blocks(tmp_path) -> dict:
    """Write every ```lang file=NAME block of the README to tmp_path; name -> path."""
    out = {}
    for name, body in re.findall(r"```\w+ file=(\S+)\n(.*?)```", README.read_text(), flags=re.S):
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
