"""The constrained discrete plant against the reduced model, same state and inputs.

The discrete SAP plant differs from the exactly constrained dynamics by its
first-order step error (and, negligibly at K_p = 1e8 N/m, by the compliance
of the PD chord constraint). We compare the change of the 12 reduced
velocities over 10 ms of actuated motion (rotor thrusts through Drake's
Propeller, tendon torques through the joint map, gravity, damping) from a
state off equilibrium, normalised by the largest change.

Measured for this state: 0.18 at h = 2 ms (the window holds a ~20 Hz arm
mode that 2 ms resolves coarsely), 0.15 at 0.5 ms, 0.035 at 0.1 ms and 0.0092
at 0.025 ms: first order. The test asserts convergence (error at 0.025 ms below
6%, and at least 2.5 times smaller than at 0.1 ms, where first order gives 4),
which a model error does not show: a non-ideal chord constraint plateaued at
1.2%, a missing reaction or force at more.
"""

from pathlib import Path

import numpy as np
import pytest
from helpers import integrate_reduced, random_state, reduced_from_plant
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from smors_drake.model.manifold import add_chord_reference, connect_generalized_forces
from smors_drake.model.plant import PlantSettings, build_plant
from smors_drake.model.reduced import ReducedPccModel, augmented_positions, velocity_map
from smors_drake.systems.actuation import add_propellers, tendon_force_matrix

T_COMPARE = 0.01
JUMP = Path(__file__).resolve().parents[1] / "diagrams" / "jump.yaml"
U = np.array([4.0, 3.0, 2.0, 3.5, 2.5, 3.0, 0.8, -0.5, 1.2])  # N x 6, N m x 3


def _plant_run(params, state, h):
    builder = DiagramBuilder()
    handles = build_plant(builder, params, settings=PlantSettings(time_step_s=h), ground=False)
    reaction = add_chord_reference(builder, handles)
    propellers = add_propellers(builder, handles)
    from pydrake.systems.primitives import ConstantVectorSource

    tendon = builder.AddSystem(ConstantVectorSource(tendon_force_matrix(handles) @ U[6:]))
    connect_generalized_forces(builder, handles, [reaction.get_output_port(), tendon.get_output_port()])
    diagram = builder.Build()
    ctx = diagram.CreateDefaultContext()
    propellers.get_command_input_port().FixValue(propellers.GetMyMutableContextFromRoot(ctx), U[:6])
    plant = handles.plant
    pc = plant.GetMyMutableContextFromRoot(ctx)
    plant.SetPositions(pc, augmented_positions(handles, state))
    J, _ = velocity_map(handles, state)
    plant.SetVelocities(pc, J @ state.nu)
    Simulator(diagram, ctx).AdvanceTo(T_COMPARE)
    return reduced_from_plant(handles, pc)


@pytest.fixture(scope="module")
def reference(params):
    rng = np.random.default_rng(2)
    state = random_state(rng, q_scale=0.3, v_scale=0.5)
    state.q_arms = state.q_arms + 0.5
    model = ReducedPccModel(params)
    nu_T, q_T = integrate_reduced(model, state, U, T_COMPARE)
    return state, nu_T, q_T


def test_plant_converges_to_reduced_dynamics(params, reference):
    state, nu_T, q_T = reference
    change = np.abs(nu_T - state.nu).max()
    errors, q_errors = [], []
    for h in (1e-4, 2.5e-5):
        q_plant, nu_plant = _plant_run(params, state, h)
        errors.append(np.abs(nu_plant - nu_T).max() / change)
        q_errors.append(np.abs(q_plant - q_T).max())
    assert errors[1] < 0.06, errors
    assert errors[0] / errors[1] > 2.5, errors
    assert q_errors[1] < 1e-3, q_errors  # rad, measured 1.7e-4


def test_plant_within_five_percent_at_the_jump_step(params, reference):
    """At the main job's default step (0.5 ms) the plant is within 5% of the exact reduced model.

    Drake's discrete step sets q_{n+1} = q_n + h N(q_n) v_{n+1}: v_{n+1} is the velocity *over*
    the step, the staggered (half-step) velocity of symplectic Euler, which is to be compared with
    the exact velocity at t_{n+1} - h/2. Measured that way, the 12 reduced velocities after 10 ms
    differ by 2.0% at h = 0.5 ms, 2.0% at 0.25 ms, 1.0% at 0.1 ms and 0.3% at 0.025 ms (not a
    clean order between 0.5 and 0.25 ms; first order below); read as velocities at T, the plant
    lags by h/2, 15% at 0.5 ms. The curvatures, at whole steps, are within 2.5e-3 rad (0.4% of
    their 0.63 rad change).
    """
    from smors_drake.scenario import load_scenario

    state, nu_T, q_T = reference
    h = load_scenario(JUMP).time_step_s
    model = ReducedPccModel(params)
    nu_half, _ = integrate_reduced(model, state, U, T_COMPARE - h / 2)
    change = np.abs(nu_T - state.nu).max()
    q_plant, nu_plant = _plant_run(params, state, h)
    staggered = np.abs(nu_plant - nu_half).max() / change
    at_T = np.abs(nu_plant - nu_T).max() / change
    assert staggered < 0.05, staggered
    assert at_T > 2 * staggered, (at_T, staggered)  # the h/2 lag is the dominant error at T
    assert np.abs(q_plant - q_T).max() < 5e-3, np.abs(q_plant - q_T).max()
