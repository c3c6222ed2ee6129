"""Documentation is part of the interface (in the spirit of python-control's docstring test).

Every public function and class of the package has a docstring, and every Drake system the
package defines documents each of its ports in its class docstring as ``name (size...)``
with the size it really has and a unit (``[unit]``, a unit in the parentheses, or the
``layout`` whose fields carry their units).
"""

import importlib
import inspect
import pkgutil
import re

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
