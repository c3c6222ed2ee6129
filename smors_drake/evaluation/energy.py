"""The rotors' energy under three measures, from the applied thrusts at every plant step.

* momentum theory (the headline measure): P_i = f_i^(3/2) / (FM sqrt(2 rho A)), the ideal
  induced power of an actuator disc in hover divided by the figure of merit
  (``systems.rotors.hover_power_W``);
* thrust impulse: sum_i f_i (N, integrated: N s), the measure that ignores how power grows
  with thrust;
* electrical: a DC motor per rotor, P = V I with shaft torque tau = c_f^tau f, speed
  w = sqrt(f / c_f), current I = tau / k_t + I_0 and voltage V = k_e w + R I
  (k_e = k_t = 60 / (2 pi KV) in SI units).

The discrete plant holds each thrust over its step, so the integrals are exact sums
sum_k P(f_k) h over the steps of the run.
"""

import math

import numpy as np

from smors_drake.params import VehicleParams
from smors_drake.systems.rotors import hover_power_W


def motor_constant_V_s_per_rad(params: VehicleParams) -> float:
    """k_e = k_t [V s/rad = N m/A] of the DC motor, from its speed constant KV [rpm/V]."""
    return 60.0 / (2.0 * math.pi * params.rotor.motor_velocity_constant_rpm_per_V)


def electrical_power_W(thrust_N, params: VehicleParams) -> np.ndarray:
    """Electrical power [W] drawn by a rotor at thrust f [N] (element-wise), DC motor model above."""
    r = params.rotor
    f = np.asarray(thrust_N, dtype=float)
    k = motor_constant_V_s_per_rad(params)
    speed = np.sqrt(np.maximum(f, 0.0) / r.thrust_coefficient_N_s2)
    current = r.drag_torque_ratio_m * f / k + r.motor_no_load_current_A
    return (k * speed + r.motor_resistance_ohm * current) * current


def power_series(thrust_N, params: VehicleParams) -> dict:
    """Per-sample totals over the six rotors of applied thrusts (N, 6): power [W] under momentum
    theory and electrical, and the thrust sum [N]."""
    thrust = np.asarray(thrust_N, dtype=float)
    return {"power_W": hover_power_W(thrust, params).sum(axis=1),
            "electrical_power_W": electrical_power_W(thrust, params).sum(axis=1),
            "thrust_sum_N": thrust.sum(axis=1)}


def step_integral(values, h: float, n_steps: int) -> float:
    """sum_k values[k] h over the first ``n_steps`` samples (values held over each plant step)."""
    return float(np.sum(np.asarray(values)[:n_steps]) * h)
