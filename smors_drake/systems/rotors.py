"""The actuators between the allocation and the plant: rotors and tendon winches, with their limits.

Whatever the allocation commands, what reaches the plant is within the vehicle's limits:

* rotors: Drake ``Saturation`` to [f_min, f_max], then, with a motor time constant tau > 0, a
  first-order lag f' = (sat(f_cmd) - f) / tau as a discrete ``LinearSystem`` updated with
  the plant: f_{k+1} = a f_k + (1 - a) u_k, u_k = sat(f_cmd,k), a = exp(-h / tau), the exact
  solution over a step in which the command is held (it is: the discrete plant holds its
  inputs over a step, the controller's hold over its period). What the plant applies over
  step k is the exact response's *mean* over that step, c f_k + (1 - c) u_k with
  c = (tau / h)(1 - a): the output f_k alone would be the value at the step's start, which
  reaches the plant a step late (a delay of h that changed with the plant step);
* tendons: Drake ``Saturation`` to [-tau_max, tau_max].

All C++: no Python runs per plant step. Rotor speed and aerodynamic power are functions of
the applied thrust (``rotor_speed_radps``, ``hover_power_W``), evaluated on the logs.
"""

import dataclasses
import math

import numpy as np
from pydrake.systems.primitives import LinearSystem, Saturation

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


def rotor_speed_radps(thrust_N, params: VehicleParams):
    """w = sqrt(f / c_f) [rad/s] of rotors at thrust f [N]."""
    return np.sqrt(np.maximum(np.asarray(thrust_N, dtype=float), 0.0) / params.rotor.thrust_coefficient_N_s2)


def lag_factor(params: VehicleParams, time_step_s: float) -> float:
    """a = exp(-h / tau) of the discretised motor lag (0 for ideal rotors)."""
    tau = params.rotor.motor_time_constant_s
    return math.exp(-time_step_s / tau) if tau > 0 else 0.0


def lag_mean_factor(params: VehicleParams, time_step_s: float) -> float:
    """c = (tau / h)(1 - exp(-h / tau)): the weight of the step's initial thrust in the exact response's
    mean over the step, c f_k + (1 - c) u_k (0 for ideal rotors; 1 as h / tau -> 0)."""
    tau = params.rotor.motor_time_constant_s
    return (tau / time_step_s) * -math.expm1(-time_step_s / tau) if tau > 0 else 0.0


@dataclasses.dataclass
class Actuators:
    """The actuator systems of a diagram (``add_actuators``)."""

    thrust_command: object  # input port (6, N): commanded thrusts
    tendon_command: object  # input port (3, N m): commanded tendon torques
    thrust: object  # output port (6, N): applied thrusts
    tendon_torque: object  # output port (3, N m): applied tendon torques
    lag: object = None  # the motor-lag LinearSystem (None for ideal rotors)


def add_actuators(builder, params: VehicleParams, time_step_s: float) -> Actuators:
    """Rotor saturation (and lag) and tendon saturation in ``builder`` (module docstring)."""
    r, tau_max = params.rotor, params.soft_arm.tendon_torque_max_Nm
    rotor_limits = builder.AddNamedSystem("rotor_saturation", Saturation(np.full(N_ROTORS, r.thrust_min_N),
                                                                         np.full(N_ROTORS, r.thrust_max_N)))
    thrust, lag = rotor_limits.get_output_port(), None
    if r.motor_time_constant_s > 0:
        a, c = lag_factor(params, time_step_s), lag_mean_factor(params, time_step_s)
        eye = np.eye(N_ROTORS)
        lag = builder.AddNamedSystem("motor_lag", LinearSystem(a * eye, (1.0 - a) * eye, c * eye, (1.0 - c) * eye,
                                                               time_step_s))
        builder.Connect(thrust, lag.get_input_port())
        thrust = lag.get_output_port()
    tendon_limits = builder.AddNamedSystem("tendon_saturation", Saturation(np.full(3, -tau_max), np.full(3, tau_max)))
    return Actuators(rotor_limits.get_input_port(), tendon_limits.get_input_port(), thrust,
                     tendon_limits.get_output_port(), lag)
