"""The package's layering: no import circle, at module level or inside functions, and the floors hold.

Every ``import``/``from ... import`` of ``smors_drake`` is read with ``ast`` (wherever it stands: inside a
function too). Importing ``a.b.c`` also runs the package ``a.b``'s ``__init__``, so that counts as an
import of ``a.b`` (except from inside ``a.b``, which its own ``__init__`` may load). The package's public
names (``smors_drake._EXPORTS``) are imported at their first use, not by its ``__init__``: they are the
imports of a node of their own, ``PUBLIC``, which a module imports by ``from smors_drake import NAME``.
"""

import ast
import subprocess
import sys
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "smors_drake"

# Modules of the bottom floors, which import nothing of the package but each other (README, map).
BOTTOM = ("smors_drake.yaml_io", "smors_drake.params", "smors_drake.paper", "smors_drake.layout", "smors_drake.so3",
          "smors_drake.pcc")
# Packages that compute or draw from results and never run a job or read the command line.
BELOW_JOBS = ("smors_drake.evaluation", "smors_drake.plots", "smors_drake.reports", "smors_drake.model",
              "smors_drake.compiled", "smors_drake.systems", "smors_drake.control", "smors_drake.variants")


def modules() -> dict:
    out = {}
    for file in PACKAGE.rglob("*.py"):
        name = ".".join(file.relative_to(PACKAGE.parent).with_suffix("").parts).removesuffix(".__init__")
        out[name] = file
    return out


PUBLIC = "smors_drake.__all__"  # the package's public names, as one node of the graph


def lazy_exports() -> dict:
    """``smors_drake._EXPORTS`` (public name -> its module), read from the package's ``__init__``."""
    for node in ast.parse((PACKAGE / "__init__.py").read_text()).body:
        if isinstance(node, ast.Assign) and any(getattr(t, "id", None) == "_EXPORTS" for t in node.targets):
            return ast.literal_eval(node.value)
    return {}


def import_graph(mods: dict) -> dict:
    """module -> the package modules it imports (anywhere in its file; the package's lazy exports too)."""

    def resolve(name):
        while name and name not in mods:
            name = name.rpartition(".")[0]
        return name

    exports = lazy_exports()
    graph = {m: set() for m in mods} | {PUBLIC: set(exports.values())}
    for m, file in mods.items():
        for node in ast.walk(ast.parse(file.read_text())):
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                targets = [node.module] + [f"{node.module}.{a.name}" for a in node.names]
                if node.module == "smors_drake" and any(a.name in exports for a in node.names):
                    graph[m].add(PUBLIC)
            else:
                continue
            for target in targets:
                if not target.startswith("smors_drake"):
                    continue
                r = resolve(target)
                if r and r != m:
                    graph[m].add(r)
                package = r.rpartition(".")[0]
                while package and package != "smors_drake":  # the packages whose __init__ runs first
                    if package in mods and not m.startswith(package + "."):
                        graph[m].add(package)
                    package = package.rpartition(".")[0]
    return graph


def circles(graph: dict) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                out.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_no_import_circle():
    graph = import_graph(modules())
    found = circles(graph)
    assert not found, "import circles:\n" + "\n".join(
        " <-> ".join(c) + "\n    " + "; ".join(f"{m} -> {sorted(graph[m] & set(c))}" for m in c) for c in found)


def test_the_bottom_floors_import_only_each_other():
    graph = import_graph(modules())
    for m in BOTTOM:
        assert graph[m] <= set(BOTTOM), (m, sorted(graph[m] - set(BOTTOM)))


def test_nothing_below_the_jobs_runs_a_job_or_reads_the_command_line():
    graph = import_graph(modules())
    for m, targets in graph.items():
        if m.startswith(BELOW_JOBS):
            above = {t for t in targets if t.startswith(("smors_drake.jobs", "smors_drake.cli"))}
            assert not above, (m, sorted(above))


def test_the_checker_sees_a_circle_inside_a_function():
    """The checks can fail: an import inside a function that closes a loop is found."""
    graph = {"a": {"b"}, "b": {"a"}, "c": {"a"}}
    assert circles(graph) == [["a", "b"]]
    mods = modules()
    graph = import_graph(mods)
    assert "smors_drake.variants" in graph["smors_drake.scenario"]  # a module-level import, seen
    assert "smors_drake.model.trim" in graph["smors_drake.variants.bouncing_ball"]  # one inside a method, seen
    assert "smors_drake.simulate" in graph[PUBLIC]  # a lazy export, seen


def test_the_public_names_are_imported_at_their_first_use():
    """``import smors_drake`` loads neither pydrake nor a module of the package; each name of ``__all__`` is
    what its module defines (its own docstring, with an example)."""
    code = "import sys, smors_drake; print(sorted(m for m in sys.modules if m.startswith(('pydrake', 'smors_drake.'))))"
    loaded = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                            cwd=PACKAGE.parent).stdout.strip()
    assert loaded == "[]", loaded
    import importlib

    import smors_drake

    assert set(smors_drake.__all__) == set(lazy_exports())
    for name in smors_drake.__all__:
        obj = getattr(smors_drake, name)
        module = importlib.import_module(lazy_exports()[name])
        assert obj is getattr(module, smors_drake._RENAMED.get(name, name)), name
        if callable(obj) and not isinstance(obj, type):
            assert "Example::" in (obj.__doc__ or ""), f"{name}: no example in its docstring"
    assert smors_drake.simulate_scenario is importlib.import_module("smors_drake.simulate").run
