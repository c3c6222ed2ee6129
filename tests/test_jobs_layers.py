"""The floors of ``jobs/`` (its ``__init__`` lists them) and of the result formats: each module imports
only the modules above it, at module level or inside a function; ``reports/`` never imports ``jobs/``."""

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "smors_drake"
# jobs/, top floor first (smors_drake/jobs/__init__.py); modules on one line import none of each other
JOBS_FLOORS = [["rundir"], ["simulate"], ["linearize", "convergence"], ["worker"], ["engines"], ["points"],
               ["study_definition"], ["optimize", "study_results", "sweep"], ["study"]]


def _imports(path: Path) -> set[str]:
    """Every smors_drake module ``path`` imports (``from a import b`` counts a and a.b)."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            out |= {node.module} | {f"{node.module}.{a.name}" for a in node.names}
    return {m for m in out if m.startswith("smors_drake")}


def test_every_module_of_jobs_is_on_its_floor_and_imports_only_the_floors_above():
    listed = {m for floor in JOBS_FLOORS for m in floor}
    present = {p.stem for p in (PACKAGE / "jobs").glob("*.py")} - {"__init__"}
    assert present == listed, "a module of jobs/ is missing from JOBS_FLOORS (and the docstring of jobs/__init__)"
    floor_of = {m: k for k, floor in enumerate(JOBS_FLOORS) for m in floor}
    for module, k in floor_of.items():
        for target in _imports(PACKAGE / "jobs" / f"{module}.py"):
            parts = target.split(".")
            if parts[:2] == ["smors_drake", "jobs"] and len(parts) > 2 and parts[2] in floor_of:
                assert floor_of[parts[2]] < k, f"jobs.{module} imports {target}, which is not on a floor above it"


def test_reports_and_the_formats_never_import_jobs():
    for path in [*(PACKAGE / "reports").glob("*.py"), PACKAGE / "table_io.py", PACKAGE / "yaml_io.py",
                 *(PACKAGE / "evaluation").glob("*.py")]:
        jobs = {t for t in _imports(path) if t.startswith("smors_drake.jobs")}
        assert not jobs, f"{path.relative_to(PACKAGE)} imports {sorted(jobs)}: jobs/ sits below it"
