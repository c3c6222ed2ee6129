"""The six rotors: saturation, optional motor lag, speed and aerodynamic power."""

import math

import numpy as np
from pydrake.autodiffutils import AutoDiffXd
from pydrake.systems.framework import BasicVector_, LeafSystem_
from pydrake.systems.scalar_conversion import TemplateSystem

from smors_drake.params import VehicleParams

N_ROTORS = 6


def hover_power_W(thrust_N, params: VehicleParams):
    """Aerodynamic power of one rotor at thrust f [N] (momentum theory with a figure of merit).

    P = f^(3/2) / (FM sqrt(2 rho A)), A = pi r^2: ideal induced power of an actuator
    disc in hover (Leishman, Principles of Helicopter Aerodynamics, eq. 2.14),
    divided by the figure of merit for profile and non-ideal losses. Valid for
    hover and slow flight (the paper's jumps); it ignores climb and forward speed.
    """
    r = params.rotor
    area = math.pi * r.propeller_radius_m**2
    return np.sqrt(thrust_N) ** 3 / (r.figure_of_merit * math.sqrt(2.0 * r.air_density_kg_m3 * area))


def _clamp(x, lo, hi):
    return lo if x < lo else (hi if x > hi else x)


@TemplateSystem.define("RotorSystem_", T_list=(float, AutoDiffXd))
def RotorSystem_(T):
    class Impl(LeafSystem_[T]):
        """Six rotors between the allocation and Drake's ``Propeller``.

        Input ports:
            thrust_command (6, N): commanded thrusts f_1..f_6.
        Output ports:
            thrust (6, N): applied thrusts, saturated to [f_min, f_max] and, if
                rotor.motor_time_constant_s > 0, lagged by first-order motor
                dynamics f' = (sat(f_cmd) - f) / tau (continuous state).
            rotor_speed (6, rad/s): w_i = sqrt(f_i / c_f).
            power (6, W): aerodynamic power of each rotor (``hover_power_W``).
            total_power (1, W): their sum.
        Direct feedthrough from thrust_command only when tau = 0.
        """

        def _construct(self, params: VehicleParams, converter=None):
            LeafSystem_[T].__init__(self, converter)
            self._params = params
            r = params.rotor
            self._f_min, self._f_max = r.thrust_min_N, r.thrust_max_N
            self._tau = r.motor_time_constant_s
            self._c_f = r.thrust_coefficient_N_s2
            self._power_gain = 1.0 / (r.figure_of_merit * math.sqrt(2 * r.air_density_kg_m3 * math.pi
                                                                     * r.propeller_radius_m**2))
            self._command_port = self.DeclareVectorInputPort("thrust_command", N_ROTORS)
            if self._tau > 0:
                hover = np.full(N_ROTORS, 9.81 * params.total_mass_kg() / 6)
                self.DeclareContinuousState(BasicVector_[T](hover))
                prereq = {self.xc_ticket()}
            else:
                prereq = {self.all_input_ports_ticket()}
            self._thrust_port = self.DeclareVectorOutputPort("thrust", N_ROTORS, self._calc_thrust,
                                                             prerequisites_of_calc=prereq)
            self.DeclareVectorOutputPort("rotor_speed", N_ROTORS, self._calc_speed, prerequisites_of_calc=prereq)
            self.DeclareVectorOutputPort("power", N_ROTORS, self._calc_power, prerequisites_of_calc=prereq)
            self.DeclareVectorOutputPort("total_power", 1, self._calc_total_power, prerequisites_of_calc=prereq)

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other._params, converter=converter)

        def _saturated_command(self, context):
            cmd = self._command_port.Eval(context)
            if T is float:
                return np.minimum(np.maximum(cmd, self._f_min), self._f_max)
            return np.array([_clamp(c, self._f_min, self._f_max) for c in cmd])

        def thrust(self, context):
            if self._tau > 0:
                return context.get_continuous_state_vector().CopyToVector()
            return self._saturated_command(context)

        def DoCalcTimeDerivatives(self, context, derivatives):
            f = context.get_continuous_state_vector().CopyToVector()
            derivatives.get_mutable_vector().SetFromVector((self._saturated_command(context) - f) / self._tau)

        def _calc_thrust(self, context, output):
            output.SetFromVector(self.thrust(context))

        def _calc_speed(self, context, output):
            output.SetFromVector(np.sqrt(self.thrust(context) / self._c_f))

        def _calc_power(self, context, output):
            output.SetFromVector(self._power_gain * np.sqrt(self.thrust(context)) ** 3)

        def _calc_total_power(self, context, output):
            output.SetFromVector([np.sum(self._power_gain * np.sqrt(self.thrust(context)) ** 3)])

    return Impl


RotorSystem = RotorSystem_[None]
