"""The scenario's variant parts: their base classes and the registries of their kinds.

A scenario has three parts chosen by YAML tags, each a dataclass whose tag is its class name:

    plant: {time_step_s: ..., kind: !ReducedCoordinates {substeps: 2}}   # or !MultibodyChain {...}
    controller: !PaperController {allocation: bounded, gains: {...}}    # or !Passive {}
    reference: !BouncingBall {gravity_fraction: 0.3, ...}                # or !Setpoint {...}

A kind is registered with ``register_plant``, ``register_controller`` or ``register_reference``
(a class decorator); it validates itself, adds itself to the diagram and may contribute metrics,
figures and a report section. The abstract methods of ``PlantKind``, ``ControllerVariant`` and
``ReferenceVariant`` are what a kind must define; a class that leaves one undefined is refused when
it is registered. The built-in kinds are the other modules of ``smors_drake.variants``; this module's code imports
none of them (its package's ``__init__`` does, so importing the package registers them: the scenario
loader does that).
``control/README.md`` shows how to add a controller or a reference, ``model/README.md`` a plant kind.
"""

import abc
from collections.abc import Callable
from pathlib import Path
from typing import ClassVar


class Variant:
    """Common base of the scenario's variant parts (a dataclass per kind, its tag its class name)."""

    def validate(self, check, key: str, loaded) -> None:
        """Add range errors of this part to ``check`` (``key``: where it sits, e.g. 'controller')."""

    def metrics(self, result) -> dict:
        """Metrics this part adds to a run's metrics.json (computed from ``result``)."""
        return {}

    def figures(self, result, metrics: dict, out: Path) -> list[tuple[Path, str]]:
        """Figures this part writes into ``out``: (path, caption) pairs."""
        return []

    @classmethod
    def report_section(cls, metrics: dict, run_dir: Path) -> str:
        """HTML this part adds to a run's report (from the run directory alone)."""
        return ""

    @classmethod
    def kind(cls) -> str:
        return cls.__name__


class ControllerVariant(Variant, abc.ABC):
    """A controller kind: ``add_to_builder`` returns the 9-vector command port (or None)."""

    needs_reference = True

    @abc.abstractmethod
    def add_to_builder(self, builder, ctx, reference_port):
        """Add the controller to ``builder``; return its (held) control output port
        u = [f_1..f_6 (N), tau_1..tau_3 (N m)], or None for an unactuated vehicle."""


class ReferenceVariant(Variant, abc.ABC):
    """A reference kind: ``add_to_builder`` returns a port of the 36-vector ``layout.REFERENCE``."""

    @abc.abstractmethod
    def initial_reference(self, ctx):
        """The reference at t = 0 (a ``control.references.Reference``): where the vehicle is
        trimmed and what the arms hold."""

    @abc.abstractmethod
    def add_to_builder(self, builder, ctx):
        """Add the reference to ``builder``; return its output port (the 36-vector ``layout.REFERENCE``)."""

    def replay_marker_radius_m(self) -> float:
        """Radius [m] of the sphere that marks the reference point in the replay."""
        return 0.02


class PlantPart(abc.ABC):
    """What a plant kind put into the diagram, as typed ports (``PlantKind.add_to_builder`` returns one).

    Attributes:
        handles: the vehicle's ``model.plant.SmorsPlantHandles`` (its MultibodyPlant, in the diagram or a
            calculator outside it): the kinematics, layouts, judgement and replay of every kind use it.
        system: the simulated system (the MultibodyPlant, or the kind's own plant system).
        state: output port of the plant state [q; v] in ``handles.plant``'s layout.
        tip_contact: output port (18, N and m, W): the ground's force on each soft-arm tip (9), then where
            it acts (9; zero where a tip has none).
        logged: name -> output port the diagram logs at every plant step, besides the common ones.
        systems: name -> system, kept in the built diagram's ``systems``.
        has_manifold_residual: the plant holds the PCC manifold itself, so the run reports its residual.
    """

    def __init__(self, handles, system, state, tip_contact, has_manifold_residual: bool):
        self.handles = handles
        self.system = system
        self.state = state
        self.tip_contact = tip_contact
        self.has_manifold_residual = has_manifold_residual
        self.logged: dict = {}
        self.systems: dict = {}

    @abc.abstractmethod
    def connect_actuators(self, builder, thrust, tendon_torque) -> None:
        """Apply the rotors' thrusts (6, N) and the tendon torques (3, N m) from these output ports;
        both None for an unactuated vehicle."""

    @abc.abstractmethod
    def connect_hub_force(self, builder, gust) -> None:
        """Apply ``systems.disturbance.HubGust``'s force on the hub."""

    def finish(self, builder) -> None:  # noqa: B027 (optional: a kind with nothing to sum leaves it)
        """Last connections once every part has been added (e.g. the sum of the applied forces)."""

    @abc.abstractmethod
    def set_state(self, context, state) -> None:
        """Put the plant in the root ``context`` at the ``model.reduced.ReducedState`` ``state``."""


class PlantKind(Variant, abc.ABC):
    """A plant kind (``plant.kind``): how the vehicle's dynamics are simulated.

    ``name`` is the run's ``plant_kind`` metric. The kind owns its validation (``validate``), its diagram
    part (``add_to_builder``), its initial state (``PlantPart.set_state``), its integration step and
    whether it has a manifold residual (``PlantPart.has_manifold_residual``).
    """

    name: ClassVar[str] = ""

    def integration_step_s(self, time_step_s: float) -> float:
        """The step [s] the dynamics are integrated with, for the plant step ``time_step_s``."""
        return time_step_s

    def plant_settings(self, time_step_s: float, gravity_mps2: float):
        """The ``model.plant.PlantSettings`` of the vehicle's MultibodyPlant (every kind builds one, in the
        diagram or as a calculator outside it); the chain's numerics at their defaults unless the kind sets them."""
        from smors_drake.model.plant import PlantSettings

        return PlantSettings(time_step_s, gravity_mps2)

    @abc.abstractmethod
    def add_to_builder(self, builder, loaded) -> PlantPart:
        """Add the simulated vehicle of ``loaded`` (a ``scenario.LoadedScenario``) to ``builder``."""


PLANTS: list[type] = []
CONTROLLERS: list[type] = []
REFERENCES: list[type] = []
# Called with no arguments after every registration (the scenario loader rebuilds its Union types).
_LISTENERS: list[Callable[[], None]] = []


def on_register(listener: Callable[[], None]) -> None:
    """Call ``listener`` after every registration from now on (and once now)."""
    _LISTENERS.append(listener)
    listener()


def _register(cls, base: type, registry: list[type]):
    if not (isinstance(cls, type) and issubclass(cls, base)):
        raise TypeError(f"{getattr(cls, '__name__', cls)!r} must be a subclass of {base.__name__}")
    if cls.__abstractmethods__:
        raise TypeError(f"{base.__name__} {cls.__name__} must define {', '.join(sorted(cls.__abstractmethods__))}")
    registry[:] = [c for c in registry if c.__name__ != cls.__name__] + [cls]
    for listener in _LISTENERS:
        listener()
    return cls


def register_plant(cls):
    """Class decorator: make ``cls`` (a dataclass, PlantKind with a ``name``) a ``plant.kind:`` kind."""
    if isinstance(cls, type) and issubclass(cls, PlantKind) and not cls.name:
        raise TypeError(f"PlantKind {cls.__name__} must set name (the runs' plant_kind metric)")
    return _register(cls, PlantKind, PLANTS)


def register_controller(cls):
    """Class decorator: make ``cls`` (a dataclass, ControllerVariant) a ``controller:`` kind."""
    return _register(cls, ControllerVariant, CONTROLLERS)


def register_reference(cls):
    """Class decorator: make ``cls`` (a dataclass, ReferenceVariant) a ``reference:`` kind."""
    return _register(cls, ReferenceVariant, REFERENCES)


def registered(name: str) -> type | None:
    """The registered variant class called ``name`` (any part)."""
    return next((c for c in PLANTS + CONTROLLERS + REFERENCES if c.__name__ == name), None)
