"""The step-size rule's runs: a scenario simulated at a plant step of choice, and the check of its
default step against a quarter of it.

The rule itself (its metrics, tolerances and verdict) is ``evaluation.convergence``, which only
computes on results; the simulations it judges are run here. ``analysis/step_size_study.py``
runs its steps and tip meshes with ``run_at_step``; the tests check the scenarios' default
steps with ``against_quarter_step``.
"""

import copy

from smors_drake.evaluation.convergence import convergence_metrics, failures
from smors_drake.scenario import load_scenario
from smors_drake.simulate import run


def run_at_step(path, time_step_s: float, overrides=(), forward_speed_offset_mps: float = 0.0):
    """The run (``simulate.run``'s result) of the scenario file ``path`` with ``overrides`` at the plant step
    ``time_step_s``, its initial hub velocity's x raised by ``forward_speed_offset_mps`` (how well posed
    the metrics are: a change under a tiny perturbation as large as the step's means the closed loop, not
    the integrator, sets them)."""
    loaded = load_scenario(path, time_step_s=time_step_s, overrides=list(overrides))
    v0 = loaded.scenario.initial.hub_velocity_mps
    loaded.scenario.initial.hub_velocity_mps = [v0[0] + forward_speed_offset_mps, v0[1], v0[2]]
    return run(loaded)


def against_quarter_step(loaded, coarse: dict | None = None) -> tuple[dict, dict, list[str]]:
    """(metrics at the scenario's step, at a quarter of it, the rule's failures): the convergence check of a
    scenario's default step. ``coarse``: the default step's metrics if already computed."""
    if coarse is None:
        coarse = convergence_metrics(run(loaded))
    fine_loaded = copy.deepcopy(loaded)  # the same scenario, overrides and all, at a quarter of the step
    fine_loaded.scenario.plant.time_step_s = loaded.time_step_s / 4
    fine = convergence_metrics(run(fine_loaded))
    return coarse, fine, failures(coarse, fine)
