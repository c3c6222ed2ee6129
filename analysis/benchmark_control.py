"""Benchmark: the cost of the closed loop.

Real-time factor of 6 s of the closed-loop step response (diagrams/step.yaml)
at h = 2 ms, and of the bare plant (the same vehicle and diagram, the
controller replaced by the constant hover-trim inputs), interleaved in one run,
repeated; medians printed. Also the control law's own cost per call, compiled (what the
controller system runs) and Drake-evaluated (its reference implementation).
Prints only; nothing here is asserted.

    python analysis/benchmark_control.py [--repeats 5] [--duration 6] [--scenario FILE] [--time-step H]
                                         [--set KEY=VALUE ...]

``--time-step 0`` runs at the scenario's own step (the jump's converged 0.5 ms) instead of 2 ms.
``--set`` overrides scenario keys in every run, e.g. ``plant.kind=!ReducedCoordinates {}`` (the bare plant is then the
reduced-coordinate plant on the same constant trim inputs).
"""

import argparse
import statistics
import time
from pathlib import Path

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from smors_drake.control.law import SmorsControlLaw, reduced_state_to_vector
from smors_drake.diagram import BuildContext, build_diagram, initial_reduced_state, set_initial_state
from smors_drake.model.manifold import add_chord_reference, connect_generalized_forces
from smors_drake.model.plant import build_plant
from smors_drake.model.trim import solve_hover_trim
from smors_drake.scenario import load_scenario
from smors_drake.systems.actuation import add_propellers, tendon_force_matrix

STEP = Path(__file__).resolve().parents[1] / "diagrams" / "step.yaml"
H = 0.002  # s: the issues' benchmark step, whatever the scenario's own default (the jump's is 0.5 ms)


def _time(diagram, context, duration):
    simulator = Simulator(diagram, context)
    simulator.Initialize()
    start = time.perf_counter()
    simulator.AdvanceTo(duration)
    return duration / (time.perf_counter() - start)


def closed_loop_rtf(duration, scenario=STEP, constant_law=False, h=H, overrides=()):
    """The closed loop; with ``constant_law`` the same diagram whose law returns the hover trim
    (every system, port and logger still runs: the difference to the full loop is the law)."""
    loaded = load_scenario(scenario, duration_s=duration, time_step_s=h, overrides=list(overrides))
    built = build_diagram(loaded)
    if constant_law:
        u_trim = built.trim.u if built.trim is not None else solve_hover_trim(
            loaded.params, [0, 0, 1], [1, 0, 0, 0]).u
        built.systems["controller"].law.evaluate = lambda x, ref, layout=None, phase=0.0: u_trim
    context = built.diagram.CreateDefaultContext()
    set_initial_state(built, context, initial_reduced_state(loaded, built.trim))
    return _time(built.diagram, context, duration)


def bare_plant_rtf(duration, scenario=STEP, h=H, overrides=()):
    """The scenario's vehicle, hovering on constant trim inputs (no controller, no contact)."""
    loaded = load_scenario(scenario, duration_s=duration, time_step_s=h, overrides=list(overrides))
    trim = solve_hover_trim(loaded.params, [0, 0, 1], [1, 0, 0, 0])
    plant = loaded.scenario.plant
    if plant.kind.name == "reduced":
        from smors_drake.model.reduced_plant import bare_reduced_plant

        diagram, context, _ = bare_reduced_plant(loaded.params, plant.settings(), reduced_state_to_vector(trim.state),
                                                 trim.u, substeps=plant.kind.substeps)
        return _time(diagram, context, duration)
    builder = DiagramBuilder()
    handles = build_plant(builder, loaded.params, settings=plant.settings())
    reaction = add_chord_reference(builder, handles)
    propellers = add_propellers(builder, handles)
    thrust = builder.AddSystem(ConstantVectorSource(trim.u[:6]))
    builder.Connect(thrust.get_output_port(), propellers.get_command_input_port())
    tendon = builder.AddSystem(ConstantVectorSource(tendon_force_matrix(handles) @ trim.u[6:]))
    connect_generalized_forces(builder, handles, [reaction.get_output_port(), tendon.get_output_port()])
    from pydrake.systems.primitives import LogVectorOutput

    LogVectorOutput(handles.plant.get_state_output_port(), builder, publish_period=loaded.time_step_s)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    from smors_drake.diagram import BuiltDiagram

    set_initial_state(BuiltDiagram(diagram, handles, None, loaded.time_step_s), context, trim.state)
    return _time(diagram, context, duration)


def controller_cost(n=2000):
    """(compiled, Drake-evaluated) seconds per control-law call, outside the loop."""
    loaded = load_scenario(STEP)
    trim = solve_hover_trim(loaded.params, [0, 0, 1], [1, 0, 0, 0])
    law = SmorsControlLaw(loaded.params, loaded.scenario.controller.gains,
                          gravity_mps2=loaded.scenario.plant.gravity_mps2)
    ref = loaded.scenario.reference.initial_reference(BuildContext(loaded, None, {}))
    state = trim.state
    state.nu = np.linspace(-0.1, 0.1, 12)
    x, ref_vector = reduced_state_to_vector(state), ref.to_vector()
    start = time.perf_counter()
    for _ in range(n):
        law.evaluate(x, ref_vector)
    compiled = (time.perf_counter() - start) / n
    start = time.perf_counter()
    for _ in range(n):
        law(state, ref)
    return compiled, (time.perf_counter() - start) / n


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--duration", type=float, default=6.0)
    parser.add_argument("--profile", action="store_true", help="also print a cProfile of one closed-loop run")
    parser.add_argument("--scenario", default=str(STEP), help="closed-loop scenario (default: the step)")
    parser.add_argument("--time-step", type=float, default=H,
                        help="plant step [s] (default: 2 ms, the issues' benchmark step; 0: the scenario's own)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="scenario override for every run, e.g. 'plant.kind=!ReducedCoordinates {}' (repeatable)")
    args = parser.parse_args()
    h = args.time_step or load_scenario(args.scenario, overrides=args.set).time_step_s
    closed, bare, infra = [], [], []
    for _ in range(args.repeats):
        closed.append(closed_loop_rtf(args.duration, args.scenario, h=h, overrides=args.set))
        bare.append(bare_plant_rtf(args.duration, args.scenario, h=h, overrides=args.set))
        infra.append(closed_loop_rtf(args.duration, args.scenario, constant_law=True, h=h, overrides=args.set))
    ratio = [b / c for c, b in zip(closed, bare, strict=True)]
    print(f"{args.duration:g} s at h = {h * 1e3:g} ms, {args.repeats} interleaved repeats (medians)"
          + (f", with {' '.join(args.set)}" if args.set else "") + ":")
    name = Path(args.scenario).stem
    print(f"  closed loop ({name:>5})       real-time factor {statistics.median(closed):6.2f}  (all: "
          + ", ".join(f"{v:.2f}" for v in closed) + ")")
    print(f"  bare plant (trim inputs)   real-time factor {statistics.median(bare):6.2f}  (all: "
          + ", ".join(f"{v:.2f}" for v in bare) + ")")
    print(f"  closed-loop cost / bare-plant cost, per pair: median {statistics.median(ratio):.2f}")
    def us(rtf):
        return h / statistics.median(rtf) * 1e6

    print(f"  per {h * 1e3:g} ms step (medians): bare plant {us(bare):.0f} us; closed-loop diagram with a constant law "
          f"{us(infra):.0f} us (+{us(infra) - us(bare):.0f}: rotors, tendons, controller call, loggers); "
          f"full loop {us(closed):.0f} us (+{us(closed) - us(infra):.0f}: the law in the loop)")
    compiled, drake = controller_cost()
    period = getattr(load_scenario(args.scenario).scenario.controller, "period_s", h)
    print(f"  control law per call (one per {period * 1e3:g} ms control period): compiled {compiled * 1e6:.0f} us "
          f"(used in the loop), Drake-evaluated reference {drake * 1e6:.0f} us")
    if args.profile:
        import cProfile
        import pstats

        cProfile.runctx("closed_loop_rtf(d, s, h=h)", globals(), {"d": args.duration, "s": args.scenario, "h": h},
                        "/tmp/smors_control.prof")
        pstats.Stats("/tmp/smors_control.prof").sort_stats("tottime").print_stats(15)


if __name__ == "__main__":
    main()
