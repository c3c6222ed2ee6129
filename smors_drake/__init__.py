"""smors-drake: model, simulate, control and analyse SMORS, the soft fully actuated hexarotor
(Ryll & Katzschmann, ICRA 2022), in Drake.

The Python API (``analysis/tutorial.ipynb`` walks through it)::

    from smors_drake import build_diagram, linearize_hover, load_scenario, simulate_scenario

    loaded = load_scenario("diagrams/step.yaml")      # typed dataclasses: loaded.scenario, loaded.params
    loaded.params.hub.mass_kg = 1.3                   # change the vehicle (or a gain) in Python
    built = build_diagram(loaded)                     # a Drake Diagram: plant, SceneGraph, controller, loggers
    result = simulate_scenario(loaded, built)         # SimResult: status, times, states, series, signals

Each name of ``__all__`` is imported at its first use (``import smors_drake`` imports neither pydrake nor
any module of the package).
"""

# public name -> the module it lives in (imported at the name's first use: tests/test_layering.py counts
# these as the package's imports)
_EXPORTS = {
    "load_scenario": "smors_drake.scenario",
    "LoadedScenario": "smors_drake.scenario",
    "Scenario": "smors_drake.scenario",
    "VehicleParams": "smors_drake.params",
    "build_diagram": "smors_drake.diagram",
    "BuiltDiagram": "smors_drake.diagram",
    "simulate_scenario": "smors_drake.simulate",
    "SimResult": "smors_drake.simulate",
    "run_metrics": "smors_drake.evaluation.metrics",
    "linearize_hover": "smors_drake.evaluation.linearization",
    "HoverLinearization": "smors_drake.evaluation.linearization",
    "run_energy_sweep": "smors_drake.jobs.sweep",
    "ParameterError": "smors_drake.yaml_io",  # a bad file, key or value (a ValueError; names file and key)
}
# a public name that differs from its name in its module (``smors_drake.simulate`` is the module itself)
_RENAMED = {"simulate_scenario": "run"}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    module_name = _EXPORTS.get(name)
    if module_name is None:
        raise AttributeError(f"module 'smors_drake' has no attribute {name!r}")
    import importlib

    value = getattr(importlib.import_module(module_name), _RENAMED.get(name, name))
    globals()[name] = value  # later look-ups do not come here
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))
