"""A reduced-coordinate SMORS plant: the exact PCC dynamics stepped in 12 coordinates, tips in contact.

The MultibodyPlant (``model.plant``) holds the PCC manifold with SAP constraints: couplers and a chord
PD whose reaction on theta_1 comes a step late. Here there is no manifold to hold. The state is the
reduced state (``layout.REDUCED_STATE``: hub pose, six curvatures, nu), and every step is the compiled
semi-implicit Euler step of ``compiled.step`` (its docstring: the scheme and the tips' closed-form
hydroelastic contact). This module is the Drake system around it.
"""

import numpy as np
from pydrake.systems.framework import LeafSystem

from smors_drake.compiled.step import N_TIPS, augmented_plant_state, plant_state_index, plant_step
from smors_drake.compiled.vehicle import compiled_vehicle
from smors_drake.layout import REDUCED_STATE

_P, _QUAT = REDUCED_STATE.start("p_WB"), REDUCED_STATE.start("quat_WB")


class ReducedPlant(LeafSystem):
    """The reduced-coordinate plant as a Drake system, stepped every ``time_step_s`` (module docstring).

    Input ports:
        u (9, N x 6 and N m x 3): the applied rotor thrusts f_1..f_6 and tendon torques tau_1..tau_3,
            held over each step.
        hub_force_W (3, N; optional, zero when not connected): an external force at the hub frame's
            origin, world frame (the wind gust's ``force_W``), held over each step.
    Output ports:
        reduced_state (25, m, quaternion, rad, m/s, rad/s): the discrete state, ``layout.REDUCED_STATE``.
        plant_state (61, m, rad, m/s, rad/s): [q; v] of the same vehicle's MultibodyPlant (``handles``) on
            the PCC manifold, what the controller, the noise and the loggers read from a MultibodyPlant.
        tip_contact (18, N and m): the ground's force on the tips of arms 1, 3, 5 over the last step, then
            where each acted (world; zero where a tip had none), as ``systems.contact_sensor.TipContactForces``
            gives them for the MultibodyPlant.

    Every output is a discrete state, computed (compiled) in the step: no Python runs when one is read.
    The forces are those of the step that led to the current state (the MultibodyPlant's contact
    results at t_k are those of the step from t_k: a difference of one step, h).

    ``handles``: the vehicle's MultibodyPlant handles (``model.plant.build_plant``), for the plant-state
    layout; ``stiction_mps``: friction's regularisation velocity [m/s] (Drake's default stiction
    tolerance); ``gravity_mps2``: along -z_W; ``substeps``: integration steps per step (each h / substeps,
    the inputs held): the dynamics resolved finer while the diagram (controller, loggers, judgement) runs
    at h.
    """

    def __init__(self, params, handles, time_step_s: float, gravity_mps2: float, stiction_mps: float = 1e-4,
                 substeps: int = 1):
        super().__init__()
        if int(substeps) != substeps or substeps < 1:
            raise ValueError(f"substeps must be a whole number >= 1, got {substeps!r}")
        self.substeps = int(substeps)
        self._vehicle = compiled_vehicle(params, gravity_mps2, stiction_mps)
        self._index = plant_state_index(handles)
        self._lengths = np.asarray(handles.segment_lengths, float)
        self.time_step_s = float(time_step_s)
        self._u = self.DeclareVectorInputPort("u", 9)
        self._hub_force = self.DeclareVectorInputPort("hub_force_W", 3)
        self._x = self.DeclareDiscreteState(REDUCED_STATE.size)
        self._contact = self.DeclareDiscreteState(6 * N_TIPS)
        self._plant_state = self.DeclareDiscreteState(int(self._index[0] + self._index[1]))
        self.DeclarePeriodicDiscreteUpdateEvent(self.time_step_s, 0.0, self._update)
        self.DeclareStateOutputPort("reduced_state", self._x)
        self.DeclareStateOutputPort("plant_state", self._plant_state)
        self.DeclareStateOutputPort("tip_contact", self._contact)
        self.retried_steps = 0  # steps retried in finer substeps, summed over this system's runs (a diagnostic)
        self.set_name("reduced_plant")
        # compile (or load from numba's cache) now, not inside the first simulated step
        rest = np.zeros(REDUCED_STATE.size)
        rest[_QUAT], rest[_P + 2] = 1.0, 10.0
        plant_step(*self._vehicle, self._index, self._lengths, rest, np.zeros(12), self.time_step_s, 1)

    def _update(self, context, discrete_state):
        ints, floats, tips, contact = self._vehicle
        # plain writable float arrays: the types the kernels were compiled for in __init__ (Drake hands out
        # read-only views, which numba would compile anew inside the first simulated step)
        x = np.array(context.get_discrete_state(self._x).get_value(), dtype=float)
        u = np.zeros(12)
        u[:9] = self._u.Eval(context)
        if self._hub_force.HasValue(context):
            u[9:] = self._hub_force.Eval(context)
        substeps = self.substeps
        while True:  # a hard impact the step cannot resolve: retry it in finer substeps, up to 16 times finer
            x_next, tip_contact, plant_x, iterations, converged = plant_step(
                ints, floats, tips, contact, self._index, self._lengths, x, u, self.time_step_s, substeps)
            if converged or substeps >= 16 * self.substeps:
                break
            substeps *= 2
            self.retried_steps += 1
        if not converged:  # the Simulator reports it as a failed step (a run: "diverged", its log kept)
            raise RuntimeError(f"reduced plant: the implicit step at t = {context.get_time():.6f} s did not converge "
                               f"in {substeps} substeps ({iterations} Newton iterations); a smaller "
                               "plant.time_step_s or more plant.kind.substeps may resolve the impact")
        discrete_state.get_mutable_vector(self._x).SetFromVector(x_next)
        discrete_state.get_mutable_vector(self._contact).SetFromVector(tip_contact)
        discrete_state.get_mutable_vector(self._plant_state).SetFromVector(plant_x)

    def set_reduced_state(self, context, x) -> None:
        """Set the state (25) in this system's ``context`` (the quaternion normalised), the plant state
        with it, and no contact force."""
        x = np.array(x, float)
        quat = x[_QUAT:_QUAT + 4]
        x[_QUAT:_QUAT + 4] = quat / np.linalg.norm(quat)
        context.SetDiscreteState(int(self._x), x)
        context.SetDiscreteState(int(self._plant_state), augmented_plant_state(self._index, self._lengths, x))
        context.SetDiscreteState(int(self._contact), np.zeros(6 * N_TIPS))


def bare_reduced_plant(params, settings, x0, u=None, substeps: int = 1):
    """(diagram, context, plant): the reduced-coordinate plant alone on constant inputs ``u`` (9: thrusts,
    tendon torques; None: zero, passive), at reduced state ``x0`` (25), with ``settings`` (a
    ``model.plant.PlantSettings``: step, gravity) in ``substeps`` integration steps per plant step. What the
    benchmarks time beside a scenario's diagram."""
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import ConstantVectorSource

    from smors_drake.model.plant import build_plant

    handles = build_plant(None, params, settings=settings)  # the plant-state layout
    builder = DiagramBuilder()
    plant = builder.AddSystem(ReducedPlant(params, handles, settings.time_step_s, settings.gravity_mps2,
                                           substeps=substeps))
    inputs = builder.AddSystem(ConstantVectorSource(np.zeros(9) if u is None else np.asarray(u, float)))
    builder.Connect(inputs.get_output_port(), plant.GetInputPort("u"))
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    plant.set_reduced_state(plant.GetMyMutableContextFromRoot(context), x0)
    return diagram, context, plant

