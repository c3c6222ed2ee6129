"""Bad input never shows a traceback (property-based, hypothesis).

Valid vehicle, scenario, sweep and study files (a !Grid, a !MonteCarlo and a !CmaEs with every part
of their schema) are mutated (a key dropped, a wrong type, null, NaN or inf, a wrong list length, an
unknown key, a section replaced by a scalar, a value far out of range, garbage or empty YAML) and fed
to the command line with ``--check`` (load, validate and build, write nothing); random command lines
too, and random ``--set`` on sweeps and studies. Every case must exit 0 or 2, and a 2 must be one line
naming the file or the argument; a mutation that makes the input invalid must never be accepted; an
earlier run directory is never touched. Deterministic (``derandomize``), ~60 s on 2 cores.
"""

import copy
import hashlib
import math
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from pydrake.common.yaml import yaml_dump, yaml_load_data

from smors_drake.cli import main

ROOT = Path(__file__).resolve().parents[1]
SETTINGS = dict(deadline=None, derandomize=True, suppress_health_check=list(HealthCheck), database=None)
STATS = {"cases": 0, "clear_errors": 0, "accepted": 0, "tracebacks": 0, "silent_acceptances": 0}

# mutations that make any file invalid, and those that may leave it valid (a dropped key keeps its default)
MUST_FAIL = ("wrong_type_string", "wrong_type_list", "wrong_type_mapping", "null", "nan", "inf", "unknown_key",
             "huge_negative")
MAY_PASS = ("drop_key", "scale")


def _paths(node, prefix=()):
    """Every (path, value) of a raw YAML document (mapping keys and list indices)."""
    if isinstance(node, dict):
        for k, v in node.items():
            if k == "_tag":
                continue
            yield prefix + (k,), v
            yield from _paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield prefix + (i,), v
            yield from _paths(v, prefix + (i,))


def _mutate(doc, path, kind):
    doc = copy.deepcopy(doc)
    parent = doc
    for k in path[:-1]:
        parent = parent[k]
    leaf = path[-1]
    value = parent[leaf]
    if kind == "drop_key":
        if isinstance(parent, dict):
            del parent[leaf]
            return doc, False
        vector = len(parent) in (2, 3) and all(isinstance(v, int | float) for v in parent)
        parent.pop(leaf)  # from a fixed-size vector: a wrong length; from a list of points or gaits: fewer
        return doc, vector
    if kind == "unknown_key":
        target = value if isinstance(value, dict) else parent if isinstance(parent, dict) else None
        if target is None:
            return doc, False
        target["no_such_key"] = 1.0
        return doc, True
    numeric = isinstance(value, int | float) and not isinstance(value, bool)
    replacement = {"wrong_type_string": "heavy", "wrong_type_list": [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0],
                   "wrong_type_mapping": {"a": 1.0}, "null": None, "nan": math.nan, "inf": math.inf,
                   "huge_negative": -1e9, "scale": value * 1.5 if numeric else value}[kind]
    if kind in ("nan", "inf", "huge_negative", "scale") and not numeric:
        return doc, False  # only numbers get these
    if isinstance(value, str) and kind == "wrong_type_string":
        return doc, False  # a string replaced by a string: not a type error
    if kind == "null" and (isinstance(value, list) and not value):
        return doc, False
    parent[leaf] = replacement
    invalid = kind in MUST_FAIL
    if kind == "huge_negative" and any(str(k).startswith(("initial", "position", "start", "hub_position"))
                                       for k in path):
        invalid = False  # a coordinate may be negative (the start or setpoint then fails on its own checks)
    return doc, invalid


def _run(argv, capsys):
    """(exit code, stderr) of the CLI, asserting no traceback and one line on errors."""
    STATS["cases"] += 1
    try:
        code = main(argv)
    except SystemExit as e:  # argparse
        code = e.code
    except BaseException as e:  # anything else escaping main is a traceback for the user
        STATS["tracebacks"] += 1
        raise AssertionError(f"{argv}: {type(e).__name__}: {e}") from None
    err = capsys.readouterr().err.strip()
    assert code in (0, 2), (argv, code, err)
    if code == 2:
        lines = [line for line in err.splitlines() if line.strip()]
        STATS["clear_errors"] += 1
        assert lines and all(line.startswith("smors: error:") or ": key '" in line or ": unknown" in line
                             for line in lines), err
        assert "Traceback" not in err
    else:
        STATS["accepted"] += 1
    return code, err


@pytest.fixture(scope="module")
def earlier_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("earlier") / "run"
    assert main(["simulate", str(ROOT / "diagrams/drop.yaml"), "--out", str(out), "--duration", "0.02"]) == 0
    yield out
    digest = {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in out.iterdir()}
    assert digest == EARLIER_DIGEST, "an earlier run was touched"


EARLIER_DIGEST = {}


def _remember(out: Path) -> None:
    if not EARLIER_DIGEST:
        EARLIER_DIGEST.update({p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in out.iterdir()})


def _case(data, path):
    doc = yaml_load_data(path.read_text())
    paths = [p for p, _ in _paths(doc)]
    target = data.draw(st.sampled_from(paths))
    kind = data.draw(st.sampled_from(MUST_FAIL + MAY_PASS))
    return _mutate(doc, target, kind) + (target, kind)


SCENARIOS = ("hover.yaml", "step.yaml", "jump.yaml", "jump_efficient.yaml", "drop.yaml")


@settings(max_examples=120, **SETTINGS)
@given(data=st.data())
def test_mutated_scenarios(data, tmp_path_factory, capsys, earlier_run):
    _remember(earlier_run)
    source = ROOT / "diagrams" / data.draw(st.sampled_from(SCENARIOS))
    doc, invalid, target, kind = _case(data, source)
    folder = tmp_path_factory.mktemp("scenario")
    for other in (ROOT / "diagrams").glob("*.yaml"):  # the bases a scenario names
        (folder / other.name).write_text(other.read_text())
    (folder / "vehicles").mkdir()
    (folder / "vehicles" / "skids.yaml").write_text((ROOT / "diagrams/vehicles/skids.yaml").read_text())
    f = folder / source.name
    f.write_text(yaml_dump(doc))
    code, err = _run(["simulate", str(f), "--out", str(earlier_run), "--check", "--overwrite"], capsys)
    if code == 2:
        assert str(f) in err or "smors: error:" in err
    if invalid:
        if code == 0:
            STATS["silent_acceptances"] += 1
        assert code == 2, (source.name, target, kind, "accepted")


@settings(max_examples=120, **SETTINGS)
@given(data=st.data())
def test_mutated_vehicles(data, tmp_path_factory, capsys):
    from smors_drake.params import DEFAULT_VEHICLE_FILE

    doc, invalid, target, kind = _case(data, DEFAULT_VEHICLE_FILE)
    folder = tmp_path_factory.mktemp("vehicle")
    (folder / "vehicle.yaml").write_text(yaml_dump(doc))
    f = folder / "hover.yaml"
    f.write_text((ROOT / "diagrams/hover.yaml").read_text().replace('vehicle_file: ""', "vehicle_file: vehicle.yaml"))
    code, err = _run(["simulate", str(f), "--out", str(folder / "run"), "--check"], capsys)
    if code == 2:
        assert "vehicle.yaml" in err or str(f) in err
    if invalid:
        if code == 0:
            STATS["silent_acceptances"] += 1
        assert code == 2, (target, kind, "accepted")
    assert not (folder / "run").exists()


@settings(max_examples=40, **SETTINGS)
@given(data=st.data())
def test_mutated_sweeps(data, tmp_path_factory, capsys):
    source = ROOT / "diagrams/studies/energy_sweep_efficient.yaml"
    doc, invalid, target, kind = _case(data, source)
    folder = tmp_path_factory.mktemp("sweep") / "studies"
    folder.mkdir()
    for name in ("jump.yaml", "jump_efficient.yaml"):
        (folder.parent / name).write_text((ROOT / "diagrams" / name).read_text())
    (folder.parent / "vehicles").mkdir()
    (folder.parent / "vehicles" / "skids.yaml").write_text((ROOT / "diagrams/vehicles/skids.yaml").read_text())
    f = folder / "sweep.yaml"
    f.write_text(yaml_dump(doc))
    code, _ = _run(["sweep", "energy", "--sweep", str(f), "--out", str(folder / "out"), "--check"], capsys)
    if invalid and target[-1] not in ("label", "name"):
        if code == 0:
            STATS["silent_acceptances"] += 1
        assert code == 2, (target, kind, "accepted")


# Small studies of every design kind, on the hover scenario (quick to validate), with every part of the schema:
# Grid axes of values and choices and report_smallest_ok; Monte Carlo kinds, relative, per_element, also_keys;
# CMA-ES parameters with choices, cases, constraints, a Pareto front, normalize_by.
STUDIES = {
    "grid.yaml": """name: fuzz_grid
description: a grid
base_scenario: ../hover.yaml
overrides: ["duration_s=0.2"]
design: !Grid
  axes:
    - {key: vehicle.rotor.tilt_rad, values: [0.55, 0.611]}
    - key: controller.gains
      choices: ["{k_R: [36.0, 36.0, 36.0]}", "{k_R: [144.0, 144.0, 144.0]}"]
  report_smallest_ok: vehicle.rotor.tilt_rad
""",
    "monte_carlo.yaml": """name: fuzz_mc
base_scenario: ../hover.yaml
overrides: ["duration_s=0.2", "wind_gust.duration_s=0.1"]
design: !MonteCarlo
  samples: 3
  seed: 7
  keys:
    - {key: true_vehicle.hub.mass_kg, kind: uniform, lo: 0.9, hi: 1.1, relative: true}
    - {key: true_vehicle.hub.com_offset_m, kind: normal, mean: 0.0, std: 0.002, lo: -0.005, hi: 0.005,
       per_element: true}
    - {key: vehicle.contact.dynamic_friction, kind: loguniform, lo: 0.1, hi: 1.0,
       also_keys: [vehicle.contact.static_friction]}
""",
    "cma_es.yaml": """name: fuzz_cma
base_scenario: ../hover.yaml
overrides: ["duration_s=0.2"]
forward_distance_m: 0.0
design: !CmaEs
  parameters:
    - {key: vehicle.rotor.tilt_rad, lo: 0.45, hi: 0.9}
    - {key: controller.gains.k_R, lo: 10.0, hi: 100.0}
    - {key: controller.allocation, choices: [pseudoinverse, bounded]}
  cases:
    - {label: light, overrides: ["true_vehicle.hub.mass_kg=1.1"]}
    - {label: heavy, overrides: ["true_vehicle.hub.mass_kg=1.3"]}
  objective: heavy.propeller_energy_J
  constraints: [{metric: light.peak_position_error_m, max: 0.5}, {metric: heavy.peak_position_error_m, max: 0.5}]
  pareto: [heavy.propeller_energy_J, light.peak_position_error_m]
  evaluations: 12
  population: 4
  sigma0: 0.2
  seed: 3
  normalize_by: ["true_vehicle.hub.mass_kg=1.2"]
""",
}


@pytest.fixture(scope="module")
def study_folder(tmp_path_factory):
    """A copy of diagrams/ (the bases a study names) with the small studies in its studies/ folder."""
    import shutil

    folder = tmp_path_factory.mktemp("studies") / "diagrams"
    shutil.copytree(ROOT / "diagrams", folder)
    for name, text in STUDIES.items():
        (folder / "studies" / name).write_text(text)
    return folder / "studies"


def test_the_small_studies_are_valid(study_folder, capsys):
    """The fuzz below mutates valid studies: each is accepted as written."""
    for name in STUDIES:
        assert _run(["study", str(study_folder / name), "--out", str(study_folder / "out"), "--check"], capsys)[0] == 0


@settings(max_examples=60, **SETTINGS)
@given(data=st.data())
def test_mutated_studies(data, study_folder, capsys):
    name = data.draw(st.sampled_from(sorted(STUDIES)))
    doc, invalid, target, kind = _case(data, study_folder / name)
    f = study_folder / f"mutated_{name}"
    f.write_text(yaml_dump(doc))
    out = study_folder / "out"
    code, err = _run(["study", str(f), "--out", str(out), "--check"], capsys)
    if code == 2:
        assert str(f) in err or "smors: error:" in err
    if invalid and target[-1] not in ("name", "description", "label"):
        if code == 0:
            STATS["silent_acceptances"] += 1
        assert code == 2, (name, target, kind, "accepted")
    assert not out.exists()


# --set on sweeps and studies: valid ones, and ones that must be refused (no such key, out of range, a wrong
# type, a key the design itself sets: the gravity fraction of a sweep, a grid axis, a CMA-ES case's key)
GOOD_SETS = ["vehicle.hub.mass_kg=1.25", "controller.gains.k_p=[5.0, 5.0, 5.0]", "wind_gust.duration_s=0.1"]
BAD_SETS = ["vehicle.hub.mass_kg=heavy", "vehicle.hub.mass_kg=-1", "no_such_key=1", "vehicle.rotor.tilt_rad=3.5",
            "controller=!NoSuchController {}", "duration_s=nan", "controller.gains.k_p=[1.0]"]
DESIGN_SETS = {"sweep": "reference.gravity_fraction=0.5", "grid.yaml": "vehicle.rotor.tilt_rad=0.7",
               "monte_carlo.yaml": "true_vehicle.hub.mass_kg=1.0", "cma_es.yaml": "true_vehicle.hub.mass_kg=1.0"}


@settings(max_examples=30, **SETTINGS)
@given(target=st.sampled_from(["sweep", *sorted(STUDIES)]),
       sets=st.lists(st.sampled_from(GOOD_SETS + BAD_SETS + ["DESIGN"]), min_size=1, max_size=3))
def test_random_sets_on_sweeps_and_studies(target, sets, study_folder, capsys):
    sets = [DESIGN_SETS[target] if s == "DESIGN" else s for s in sets]
    out = study_folder / "set_out"
    if target == "sweep":
        argv = ["sweep", "energy", "--sweep", str(ROOT / "diagrams/studies/energy_sweep.yaml")]
    else:
        argv = ["study", str(study_folder / target)]
    argv += ["--out", str(out), "--check"]
    for s in sets:
        argv += ["--set", s]
    code, err = _run(argv, capsys)
    # a later --set of the same key replaces an earlier one (the last wins, as in a scenario's overrides)
    last = {s.split("=", 1)[0]: s for s in sets}.values()
    bad = [s for s in last if s in BAD_SETS or s == DESIGN_SETS[target]]
    if bad:
        if code == 0:
            STATS["silent_acceptances"] += 1
        assert code == 2, (target, sets, "accepted")
    else:
        assert code == 0, (target, sets, err)
    assert not out.exists()


GARBAGE = st.sampled_from(["", "   \n", "{", "a: [1, 2", ": - :", "\t\tbad", "- 1\n- 2\n", "42", "null",
                           "controller: !NoSuchKind {}\n", "controller: !Passive 5\n", "hub:\n", "initial: 5\n",
                           "reference: [1, 2]\ncontroller: !Passive {}\n", "\x00\x01binary", "name: [unclosed"])


@settings(max_examples=16, **SETTINGS)
@given(text=GARBAGE)
def test_garbage_files(text, tmp_path_factory, capsys):
    folder = tmp_path_factory.mktemp("garbage")
    for name, argv in (("s.yaml", ["simulate", None, "--out", str(folder / "o"), "--check"]),
                       ("v.yaml", None), ("w.yaml", ["sweep", "energy", "--sweep", None, "--out", str(folder / "o"),
                                                      "--check"])):
        f = folder / name
        f.write_text(text)
        if argv is None:  # a garbage vehicle file named by a valid scenario
            scenario = folder / "uses_v.yaml"
            scenario.write_text("controller: !Passive {}\nvehicle_file: v.yaml\n")
            argv = ["simulate", str(scenario), "--out", str(folder / "o"), "--check"]
        else:
            argv = [str(f) if a is None else a for a in argv]
        code, _ = _run(argv, capsys)
        if text.strip() not in ("", "null") or name != "v.yaml":  # an empty vehicle file = the defaults
            assert code == 2, (name, text)


ARGS = st.lists(st.sampled_from(["simulate", "linearize", "sweep", "energy", "report", "--out", "--overwrite",
                                 "--duration", "-1", "0", "1e9", "nan", "--time-step", "--set", "x=1",
                                 "duration_s=-3", "vehicle.hub.mass_kg=heavy", "reference=!Nope {}", "--workers",
                                 "-2", "--sweep-points", "--sweep", "--check", "diagrams/drop.yaml",
                                 "diagrams/hover.yaml", "no/such/file.yaml", "/dev/null", "README.md",
                                 "--no-sweep", "--help-me"]), min_size=0, max_size=7)


@settings(max_examples=120, **SETTINGS)
@given(argv=ARGS)
def test_random_command_lines(argv, tmp_path_factory, capsys, monkeypatch):
    folder = tmp_path_factory.mktemp("args")
    monkeypatch.chdir(ROOT)
    argv = [str(folder / "out") if a == "--out-dir" else a for a in argv]
    if "--check" not in argv and argv[:1] in (["simulate"], ["linearize"], ["sweep"]):
        argv.append("--check")  # never start a long job
    if "--out" in argv:
        i = argv.index("--out")
        argv.insert(i + 1, str(folder / "out"))
    _run(argv, capsys)


def test_report_counts():
    """The counts the trust issue asks for (printed with -s; asserted: no traceback, no silent acceptance)."""
    if STATS["cases"] == 0:
        pytest.skip("counts the cases of the fuzz tests above: run the whole file")
    print(f"fuzz: {STATS}")
    assert STATS["tracebacks"] == 0 and STATS["silent_acceptances"] == 0
    assert STATS["cases"] >= 400
