"""Speed: microseconds per step of MuJoCo, the Drake soft plant and Drake's reduced-coordinate plant on the
same passive drop."""

import time

from smors_drake.params import STANDARD_GRAVITY_MPS2

from .drake import drake_context, drake_passive_diagram
from .model import MujocoSmors, mujoco


def time_mujoco(params, h, duration, repeats, contact) -> list[float]:
    """Microseconds per mj_step of the drop (hub at 0.3 m, rest shape), ``repeats`` times."""
    ms = MujocoSmors(params, h, contact=contact)
    n = round(duration / h)
    out = []
    for _ in range(repeats):
        ms.set_state(params.per_segment("rest_curvature_rad"))
        start = time.perf_counter()
        mujoco.mj_step(ms.model, ms.data, nstep=n)
        out.append((time.perf_counter() - start) / n * 1e6)
    return out


def time_drake(params, h, duration, repeats) -> list[float]:
    """Microseconds per step of the passive Drake soft plant on the same drop (no loggers)."""
    diagram, handles, _ = drake_passive_diagram(params, h, STANDARD_GRAVITY_MPS2, True, log=False)
    return _us_per_step(lambda: (diagram, drake_context(diagram, handles, params.per_segment("rest_curvature_rad"))),
                        h, duration, repeats)


def _us_per_step(make, h, duration, repeats) -> list[float]:
    """Microseconds per step of ``repeats`` simulations of ``duration`` at step h, each from a fresh
    (diagram, context) = ``make()``."""
    from pydrake.systems.analysis import Simulator

    n = round(duration / h)
    out = []
    for _ in range(repeats):
        diagram, ctx = make()
        sim = Simulator(diagram, ctx)
        sim.Initialize()
        start = time.perf_counter()
        sim.AdvanceTo(n * h)
        out.append((time.perf_counter() - start) / n * 1e6)
    return out


def time_reduced_plant(params, h, duration, repeats) -> list[float]:
    """Microseconds per step of Drake's reduced-coordinate plant (``plant.kind: !ReducedCoordinates``) alone on the
    same drop (no loggers)."""
    from smors_drake.control.law import reduced_state_to_vector
    from smors_drake.model.plant import PlantSettings
    from smors_drake.model.reduced import ReducedState
    from smors_drake.model.reduced_plant import bare_reduced_plant

    x0 = reduced_state_to_vector(ReducedState([0.0, 0.0, 0.3], [1.0, 0.0, 0.0, 0.0],
                                              params.per_segment("rest_curvature_rad")))
    return _us_per_step(lambda: bare_reduced_plant(params, PlantSettings(time_step_s=h), x0)[:2], h, duration,
                        repeats)

