"""Documentation is part of the interface (in the spirit of python-control's docstring test).

Every public function and class of the package has a docstring, and every Drake system the
package defines documents each of its ports in its class docstring as ``name (size...)``
with the size it really has and a unit (``[unit]``, a unit in the parentheses, or the
``layout`` whose fields carry their units). Every repository path that a README (any ``*.md``) or a
comment of a file under ``diagrams/`` cites exists.
"""

import importlib
import inspect
import pkgutil
import re
from pathlib import Path

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder

import smors_drake

MODULES = sorted(m.name for m in pkgutil.walk_packages(smors_drake.__path__, "smors_drake.")
                 if not m.name.endswith("__main__"))
# a unit among the port's parenthesised size and units: "(6, N)", "(25, layout.REDUCED_STATE: m, ...)"
UNIT = re.compile(r"\b(N|m|rad|s|W|kg|Hz|m/s|rad/s|N m|dimensionless|abstract)\b")


@pytest.mark.parametrize("name", MODULES)
def test_public_functions_and_classes_have_docstrings(name):
    module = importlib.import_module(name)
    assert module.__doc__ and module.__doc__.strip(), f"{name}: module docstring"
    missing = []
    for attr, obj in vars(module).items():
        if attr.startswith("_") or getattr(obj, "__module__", None) != name:
            continue
        if inspect.isfunction(obj) or inspect.isclass(obj):
            if not (obj.__doc__ and obj.__doc__.strip()):
                missing.append(attr)
    assert not missing, f"{name}: no docstring for {missing}"


def _systems(params):
    from smors_drake.control.controller import SmorsController
    from smors_drake.control.gains import ControllerGains
    from smors_drake.control.references import setpoint
    from smors_drake.model.plant import PlantSettings, build_plant
    from smors_drake.model.reduced_plant import ReducedPlant
    from smors_drake.model.reduced_system import SmorsReducedSystem
    from smors_drake.model.trim import rest_tip_depths
    from smors_drake.systems.contact_sensor import ContactSensorConfig, TipContactSensor
    from smors_drake.systems.disturbance import HubGust, StateEstimateNoise, StateNoise, WindGust
    from smors_drake.systems.state import plant_state_layout

    handles = build_plant(DiagramBuilder(), params, settings=PlantSettings())
    ref = setpoint([0, 0, 1], np.eye(3), rest_tip_depths(params))
    n = handles.plant.num_multibody_states()
    return [SmorsController(params, ControllerGains(), ref), SmorsReducedSystem(params),
            TipContactSensor(handles, ContactSensorConfig()), HubGust(handles.hub.index(), WindGust()),
            StateEstimateNoise(n, plant_state_layout(handles), StateNoise(position_std_m=0.01), 0.002, 0.002),
            ReducedPlant(params, handles, 0.0005, 9.81)]


def _parenthesis(text: str, start: int) -> str:
    """The text inside the parenthesis that opens at ``text[start]`` (nested ones included)."""
    depth = 0
    for k in range(start, len(text)):
        depth += {"(": 1, ")": -1}.get(text[k], 0)
        if depth == 0:
            return text[start + 1:k]
    return text[start + 1:]


def _port_lines(doc: str, port: str) -> list[str]:
    return [line for line in doc.splitlines() if re.search(rf"(^|\s){re.escape(port)} \(", line)]


def test_every_system_documents_its_ports(params):
    """Name, size and unit of each port, in the docstring of the system's class."""
    problems = []
    for system in _systems(params):
        doc = type(system).__doc__ or ""
        ports = [system.get_input_port(k) for k in range(system.num_input_ports())]
        ports += [system.get_output_port(k) for k in range(system.num_output_ports())]
        for port in ports:
            lines = _port_lines(doc, port.get_name())
            if not lines:
                problems.append(f"{type(system).__name__}: port '{port.get_name()}' is not documented")
                continue
            head = _parenthesis(lines[0], lines[0].index(port.get_name() + " (") + len(port.get_name()) + 1)
            size, _, units = head.partition(",")
            size = size.strip()
            if size.isdigit() and int(size) != port.size():
                problems.append(f"{type(system).__name__}.{port.get_name()}: documented size {size}, "
                                f"real {port.size()}")
            if size == "abstract":  # an abstract-valued port: its type is its documentation
                continue
            if not UNIT.search(units):
                problems.append(f"{type(system).__name__}.{port.get_name()}: no unit in '({head})'")
    assert not problems, "\n".join(problems)


# --- every repository path a README or a scenario comment cites exists ---------------------------------

REPO = Path(__file__).resolve().parents[1]
# a token naming a file of the repository: a path with at least one slash, ending in a known extension
CITED = re.compile(r"(?<![\w./-])((?:\.\.?/)*[\w.-]+(?:/[\w.-]+)+\.(?:py|yaml|md|json|html|png|npz))(?![\w/])")
# what runs write, not files of the repository: run directories (runs/, test-artifacts/), the files every run
# writes, and placeholders: a first component in capitals (DIR/, OUT/, POINT/, RUN/) or a part in <angle brackets>
RUN_OUTPUT_DIRS = ("runs/", "test-artifacts/")
RUN_OUTPUT_FILES = {"metrics.json", "report.html", "replay.html", "log.npz", "linearization.npz",
                    "scenario.yaml", "vehicle.yaml", "sweep.yaml", "study.yaml", "done.json"}
SKIP_DIRS = {"runs", "test-artifacts", "build", "node_modules"}


def _is_run_output(token: str) -> bool:
    first = token.split("/", 1)[0]
    return (token.startswith(RUN_OUTPUT_DIRS) or first.isupper() or "<" in token
            or token.rsplit("/", 1)[-1] in RUN_OUTPUT_FILES)


def _documents():
    """Every README (*.md) of the repository, and every scenario file under diagrams/ (its comments)."""
    for path in sorted(REPO.rglob("*")):
        parts = path.relative_to(REPO).parts
        if any(p.startswith(".") or p in SKIP_DIRS or p.endswith(".egg-info") for p in parts[:-1]):
            continue
        if path.suffix == ".md" or (path.suffix == ".yaml" and parts[0] == "diagrams"):
            yield path


def _cited_text(path: Path) -> str:
    """A README whole; of a YAML file only its comments (values are checked by the loader)."""
    text = path.read_text()
    if path.suffix == ".md":
        return text
    return "\n".join(m.group(1) for line in text.splitlines() if (m := re.search(r"(?:^|\s)#(.*)$", line)))


def _exists(token: str, citing: Path, repo: Path) -> bool:
    """Relative to the citing file's folder, the repository, the package, or diagrams/ (scenario paths)."""
    return any((base / token).exists() for base in (citing.parent, repo, repo / "smors_drake", repo / "diagrams"))


def cited_paths_missing(paths, repo: Path = REPO) -> list[str]:
    """'citing file: missing path' for every cited repository path that does not exist."""
    missing = []
    for path in paths:
        for token in dict.fromkeys(CITED.findall(_cited_text(path))):
            if not _is_run_output(token) and not _exists(token, path, repo):
                missing.append(f"{path.relative_to(repo)}: {token}")
    return missing


def test_every_path_cited_in_a_readme_or_scenario_comment_exists():
    documents = list(_documents())
    assert REPO / "README.md" in documents and REPO / "diagrams" / "jump.yaml" in documents
    missing = cited_paths_missing(documents)
    assert not missing, "cited paths that do not exist:\n" + "\n".join(missing)


def test_a_stale_cited_path_is_caught(tmp_path):
    """The check can fail: a README citing a missing file, a comment citing one, and what is not a citation."""
    readme = tmp_path / "README.md"
    readme.write_text("See `smors_drake/model/plant.py` and `analysis/gone.py`; runs/jump/report.html and "
                      "DIR/metrics.json are outputs.\n")
    (tmp_path / "smors_drake" / "model").mkdir(parents=True)
    (tmp_path / "smors_drake" / "model" / "plant.py").write_text("")
    scenario = tmp_path / "diagrams" / "x.yaml"
    scenario.parent.mkdir()
    scenario.write_text("vehicle_file: vehicles/absent.yaml   # see model/plant.py and model/old.py\n")
    assert cited_paths_missing([readme, scenario], tmp_path) == ["README.md: analysis/gone.py",
                                                                 "diagrams/x.yaml: model/old.py"]
