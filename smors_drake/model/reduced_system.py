"""The reduced PCC dynamics as a continuous, scalar-templated Drake system.

For linearisation and stability analysis (a discrete plant with constraints
cannot be linearised). Minimal coordinates, 24 states:

    x = [p_B (3, m, W), rpy (3, rad: roll, pitch, yaw of R_WB = R_z R_y R_x),
         q_arms (6, rad), v_B (3, m/s, W), w_B (3, rad/s, B), qdot_arms (6, rad/s)]

The roll-pitch-yaw chart is singular at pitch = +-90 deg (where rpy' = E(rpy) w_B
is undefined); it is used only here, around hover. The controller itself runs on
the singularity-free quaternion state (output ``reduced_state``).
"""

import numpy as np
from pydrake.autodiffutils import AutoDiffXd
from pydrake.systems.framework import BasicVector_, LeafSystem_
from pydrake.systems.scalar_conversion import TemplateSystem

from smors_drake.layout import REDUCED_STATE
from smors_drake.model.reduced import ARM_COORDINATE_NAMES, N_INPUTS, ReducedPccModel, ReducedState
from smors_drake.params import STANDARD_GRAVITY_MPS2, VehicleParams
from smors_drake.so3 import quaternion_from_rpy, rpy_rate

N_STATES = 24
STATE_NAMES = tuple(
    ["p_x", "p_y", "p_z", "roll", "pitch", "yaw"] + list(ARM_COORDINATE_NAMES)
    + ["v_x", "v_y", "v_z", "w_x", "w_y", "w_z"] + [f"{n}_dot" for n in ARM_COORDINATE_NAMES]
)
INPUT_NAMES = ("f_1", "f_2", "f_3", "f_4", "f_5", "f_6", "tau_1", "tau_2", "tau_3")


def state_to_reduced(x) -> ReducedState:
    """The ``ReducedState`` of a minimal 24-state x (roll-pitch-yaw converted to a quaternion)."""
    x = np.asarray(x)
    return ReducedState(x[0:3], quaternion_from_rpy(x[3:6]), x[6:12], x[12:24])


@TemplateSystem.define("SmorsReducedSystem_", T_list=(float, AutoDiffXd))
def SmorsReducedSystem_(T):
    class Impl(LeafSystem_[T]):
        """Continuous reduced SMORS.

        Input ports:
            u (9, N x 6 and N m x 3): thrusts f_1..f_6, tendon torques tau_1..tau_3.
        Output ports:
            state (24, m, rad, m/s, rad/s): x (``STATE_NAMES``, the module docstring).
            reduced_state (25, layout.REDUCED_STATE: m, quaternion, rad, m/s, rad/s): the controller's input.
        """

        def _construct(self, params: VehicleParams, gravity_mps2: float = STANDARD_GRAVITY_MPS2, converter=None):
            LeafSystem_[T].__init__(self, converter)
            self._params, self._gravity = params, gravity_mps2
            self.model = ReducedPccModel(params, float if T is float else "autodiff", gravity_mps2)
            self._u_port = self.DeclareVectorInputPort("u", N_INPUTS)
            self.DeclareContinuousState(BasicVector_[T](np.zeros(N_STATES)), 12, 12, 0)
            self.DeclareVectorOutputPort("state", N_STATES, self._calc_state, prerequisites_of_calc={self.xc_ticket()})
            self.DeclareVectorOutputPort("reduced_state", REDUCED_STATE.size, self._calc_reduced,
                                         prerequisites_of_calc={self.xc_ticket()})

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other._params, other._gravity, converter=converter)

        def DoCalcTimeDerivatives(self, context, derivatives):
            x = context.get_continuous_state_vector().CopyToVector()
            u = self._u_port.Eval(context)
            state = state_to_reduced(x)
            self.model.set_state(state)
            nudot = self.model.forward_dynamics(u)
            xdot = np.concatenate([x[12:15], rpy_rate(x[3:6], x[15:18]), x[18:24], nudot])
            derivatives.get_mutable_vector().SetFromVector(xdot)

        def _calc_state(self, context, output):
            output.SetFromVector(context.get_continuous_state_vector().CopyToVector())

        def _calc_reduced(self, context, output):
            s = state_to_reduced(context.get_continuous_state_vector().CopyToVector())
            output.SetFromVector(np.concatenate([s.p_WB, s.quat_WB, s.q_arms, s.nu]))

    return Impl


SmorsReducedSystem = SmorsReducedSystem_[None]
