"""The tutorial notebook of the Python API, ``analysis/tutorial.ipynb`` (issue #26): kept output-free in git,
and it runs from start to end, in this interpreter, writing nothing into the repository."""

import json
import os
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
NOTEBOOK = REPO / "analysis" / "tutorial.ipynb"
CELL_TIMEOUT_S = 300


def _code_cells(nb: dict) -> list:
    return [c for c in nb["cells"] if c["cell_type"] == "code"]


def test_the_notebook_in_git_is_output_free():
    cells = _code_cells(json.loads(NOTEBOOK.read_text()))
    assert cells
    dirty = [k for k, c in enumerate(cells) if c.get("outputs") or c.get("execution_count") is not None]
    assert not dirty, (f"{NOTEBOOK.name}: code cells {dirty} carry outputs or an execution count; clear them "
                       "(e.g. jupyter nbconvert --clear-output --inplace analysis/tutorial.ipynb)")


def _listing() -> set:
    """What the notebook could write into by mistake: the repository's top level, analysis/ and diagrams/."""
    return ({p.name for p in REPO.iterdir()} | {str(p.relative_to(REPO)) for p in (REPO / "analysis").rglob("*")}
            | {str(p.relative_to(REPO)) for p in (REPO / "diagrams").rglob("*")}) - {".pytest_cache"}


def _text(cell) -> str:
    return "".join(o.get("text", "") for o in cell["outputs"] if o["output_type"] == "stream")


@pytest.mark.slow  # the whole tutorial: a 6 s simulation at real time, a linearisation, a 3-point sweep (~30-60 s)
def test_the_notebook_runs(tmp_path, monkeypatch):
    import nbformat
    from nbclient import NotebookClient

    # the kernel "python3" (the notebook's) is this interpreter, whatever kernels the machine's user has
    spec = tmp_path / "jupyter" / "kernels" / "python3"
    spec.mkdir(parents=True)
    (spec / "kernel.json").write_text(json.dumps({
        "argv": [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"],
        "display_name": "Python 3 (ipykernel)", "language": "python"}))
    monkeypatch.setenv("JUPYTER_PATH", str(tmp_path / "jupyter"))  # searched before every other kernel folder

    nb = nbformat.read(NOTEBOOK, as_version=4)
    # first, which interpreter and which smors_drake the kernel has (this one, and this checkout)
    nb.cells.insert(0, nbformat.v4.new_code_cell("import sys, smors_drake\nprint(sys.executable)\n"
                                                 "print(smors_drake.__file__)"))
    outputs_root = tmp_path / "tmp"
    outputs_root.mkdir()
    env = dict(os.environ, TMPDIR=str(outputs_root),  # the notebook's outputs (tempfile.mkdtemp) land here
               PYTHONPATH=os.pathsep.join([str(REPO), *filter(None, [os.environ.get("PYTHONPATH")])]))
    env.pop("MPLBACKEND", None)  # the kernel's own inline backend: the figures become outputs, as in Jupyter
    before = _listing()
    client = NotebookClient(nb, timeout=CELL_TIMEOUT_S, kernel_name="python3")
    client.execute(cwd=str(NOTEBOOK.parent), env=env)  # a failing cell raises CellExecutionError

    executable, package = _text(nb.cells[0]).split()
    assert Path(executable).resolve() == Path(sys.executable).resolve(), (executable, sys.executable)
    assert Path(package).resolve() == (REPO / "smors_drake" / "__init__.py").resolve(), package
    errors = [o for c in _code_cells(nb) for o in c["outputs"] if o["output_type"] == "error"]
    assert not errors, errors
    figures = sum("image/png" in o.get("data", {}) for c in _code_cells(nb) for o in c["outputs"])
    assert figures >= 3, f"{figures} figures shown"
    outputs = next(line.split(None, 1)[1] for c in _code_cells(nb) for line in _text(c).splitlines()
                   if line.startswith("outputs:"))
    assert Path(outputs).resolve().is_relative_to(outputs_root.resolve()), outputs
    assert (Path(outputs) / "sweep" / "energy.csv").is_file()
    assert _listing() == before, sorted(_listing() ^ before)
