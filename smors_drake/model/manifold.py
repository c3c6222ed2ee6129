"""The systems that hold the PCC chord relation d_2 = (L/2) sinc(theta_1) of every segment.

The couplers theta_4 = theta_1 and d_3 = d_2 are SAP constraints inside the plant
(``model.plant``); the nonlinear chord relation is an implicit PD actuator on d_2 whose
target and reaction come from the two ``SymbolicVectorSystem``s here (C++, no Python
in the step loop).
"""

from pydrake.symbolic import Expression, Variable
from pydrake.systems.primitives import Adder, DiscreteTimeDelay, Multiplexer, SymbolicVectorSystem

from smors_drake import pcc
from smors_drake.model.plant import SmorsPlantHandles


def add_chord_reference(builder, handles: SmorsPlantHandles):
    """Hold the chord relation d_2 = f(theta_1) = (L/2) sinc(theta_1) of every segment.

    * ``pcc_chord_reference`` (SymbolicVectorSystem of the plant state, C++):
      the PD actuators' desired state [d*; d*'] with d* = f(theta_1) and
      d*' = f'(theta_1) theta_1'. Connected here.
    * ``pcc_chord_reaction``: makes the PD an *ideal* (workless) constraint.
      The constraint d_2 - f(theta_1) = 0 carries the force lambda [-f', 1] on
      (theta_1, d_2); the PD supplies lambda on d_2 only, so this system adds
      -f'(theta_1) lambda on theta_1, with lambda the PD force that the plant
      applied in the previous step (its net actuation through a one-step
      delay, which also breaks the algebraic loop). Measured over 10 ms of
      free motion against the exactly constrained dynamics: without the
      reaction the velocities are off by 1.2% at any step size and any PD
      gains; with it the error is first order in h. An explicit state-based
      lambda instead was far worse (60% at 2 ms).

    The PD target is the manifold at the predicted end-of-step angle
    theta + h theta' (the implicit PD acts on the end-of-step chord): this
    halved the jump's peak chord residual (5.9e-4 to 4.8e-4 m at 2 ms) and cut
    the 10 ms velocity error of tests/test_plant_vs_reduced.py at h = 2 ms from
    93% to 18%.

    The reaction's output (nv plant generalized forces) must reach the plant's
    applied generalized force input: ``connect_generalized_forces``.

    Returns the reaction system.
    """
    plant = handles.plant
    n, nq = handles.nx, handles.nq  # the vehicle's state (its instance)
    h = plant.time_step()
    x = [Variable(f"x{k}") for k in range(n)]
    n_act = plant.num_actuators(handles.model_instance)
    lam = [Variable(f"u{k}") for k in range(n_act)]
    instance_actuators = sorted(int(a) for a in plant.GetJointActuatorIndices(handles.model_instance))
    pos, vel = [], []
    reaction = [Expression(0.0)] * plant.num_velocities()
    for s, act in zip(handles.segments, handles.chord_actuators, strict=True):
        theta = Expression(x[s.q_indices[0]])
        theta_dot = Expression(x[nq + s.v_indices[0]])
        half_L = 0.5 * s.length_m
        slope = half_L * pcc.sinc_d1(theta)
        # The implicit PD pulls d at the end of the step towards its target: aim at the
        # manifold where theta will be, theta + h theta', not where it was.
        theta_next = theta + h * theta_dot
        pos.append(half_L * pcc.sinc(theta_next))
        vel.append(half_L * pcc.sinc_d1(theta_next) * theta_dot)
        reaction[s.v_indices[0]] = -slope * lam[instance_actuators.index(int(act.index()))]
    reference = builder.AddNamedSystem("pcc_chord_reference", SymbolicVectorSystem(input=x, output=pos + vel))
    builder.Connect(handles.state_output_port, reference.get_input_port())
    builder.Connect(reference.get_output_port(), plant.get_desired_state_input_port(handles.model_instance))

    delay = builder.AddNamedSystem("pcc_chord_force_delay", DiscreteTimeDelay(plant.time_step(), 1, n_act))
    builder.Connect(plant.get_net_actuation_output_port(handles.model_instance), delay.get_input_port())
    mux = builder.AddSystem(Multiplexer([n, n_act]))
    builder.Connect(handles.state_output_port, mux.get_input_port(0))
    builder.Connect(delay.get_output_port(), mux.get_input_port(1))
    react = builder.AddNamedSystem("pcc_chord_reaction", SymbolicVectorSystem(input=x + lam, output=reaction))
    builder.Connect(mux.get_output_port(), react.get_input_port())
    return react


def connect_generalized_forces(builder, handles: SmorsPlantHandles, ports) -> None:
    """Sum output ports of plant generalized forces (nv each) into the plant's applied input."""
    target = handles.plant.get_applied_generalized_force_input_port()
    if len(ports) == 1:
        builder.Connect(ports[0], target)
        return
    adder = builder.AddNamedSystem("generalized_force_sum", Adder(len(ports), handles.plant.num_velocities()))
    for k, port in enumerate(ports):
        builder.Connect(port, adder.get_input_port(k))
    builder.Connect(adder.get_output_port(), target)
