"""What the world does to the vehicle and its controller: a wind gust on the hub, noise on the state estimate.

* ``HubGust``: a "1 - cosine" gust, the force F(t) = F_max (1 - cos(2 pi (t - t_0) / T)) / 2 for
  t_0 <= t <= t_0 + T (world frame, at the hub's frame origin O_B), zero otherwise: the
  discrete-gust shape of the aviation standards; the scenario's ``wind_gust`` section.
* ``StateEstimateNoise``: the plant state the controller sees, with Gaussian noise on the hub
  position, attitude (a random rotation in B), velocities and segment curvatures, drawn anew every
  sampling period and held between (seeded by the scenario's ``random_seed``); the paper's
  controller's ``state_noise`` section.
"""

import dataclasses
import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.systems.framework import BasicVector, LeafSystem

from smors_drake.yaml_io import spec


@dataclasses.dataclass
class WindGust:
    """A 1 - cosine gust on the hub (scenario: ``wind_gust``); a zero duration or force: none."""

    force_N: list[float] = spec(factory=lambda: [0.0, 0.0, 0.0], length=3, lo=-100.0, hi=100.0)  # peak, in W
    start_s: float = spec(0.0, lo=0.0, hi=600.0)  # t_0 [s]
    duration_s: float = spec(0.0, lo=0.0, hi=60.0)  # T [s]

    @property
    def active(self) -> bool:
        return self.duration_s > 0 and any(f != 0 for f in self.force_N)

    def force_at(self, t: float) -> np.ndarray:
        """F(t) [N] in W."""
        if not self.active or not self.start_s <= t <= self.start_s + self.duration_s:
            return np.zeros(3)
        return np.asarray(self.force_N, float) * 0.5 * (1.0 - math.cos(2 * math.pi * (t - self.start_s)
                                                                       / self.duration_s))

    def impulse_Ns(self) -> np.ndarray:
        """The gust's impulse [N s]: F_max T / 2."""
        return np.asarray(self.force_N, float) * self.duration_s / 2


class HubGust(LeafSystem):
    """The gust as a spatial force on the hub body (module docstring).

    Output ports:
        spatial_forces (abstract, list of ExternallyAppliedSpatialForce: N at O_B, in W): for the
        plant's applied_spatial_force input (through a multiplexer beside the propellers).
        force_W (3, N at O_B, in W): the same force as a vector, for the reduced-coordinate plant's
        ``hub_force_W`` input.
    """

    def __init__(self, hub_body_index, gust: WindGust):
        super().__init__()
        self._gust, self._body = gust, hub_body_index
        self.DeclareAbstractOutputPort("spatial_forces", lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]),
                                       self._calc)
        self.DeclareVectorOutputPort("force_W", 3, lambda context, out: out.SetFromVector(
            self._gust.force_at(context.get_time())))

    def _calc(self, context, output):
        f = ExternallyAppliedSpatialForce()
        f.body_index = self._body
        f.p_BoBq_B = np.zeros(3)
        f.F_Bq_W = SpatialForce(np.zeros(3), self._gust.force_at(context.get_time()))
        output.set_value([f])


@dataclasses.dataclass
class StateNoise:
    """Gaussian noise on the state the controller sees (``controller.state_noise``); all zero: none."""

    position_std_m: float = spec(0.0, lo=0.0, hi=1.0)
    attitude_std_deg: float = spec(0.0, lo=0.0, hi=30.0)  # per body axis, a rotation applied in B
    velocity_std_mps: float = spec(0.0, lo=0.0, hi=10.0)
    angular_velocity_std_radps: float = spec(0.0, lo=0.0, hi=10.0)
    curvature_std_rad: float = spec(0.0, lo=0.0, hi=1.0)  # per segment (on theta_1 of its chain)

    @property
    def active(self) -> bool:
        return any(v > 0 for v in dataclasses.asdict(self).values())


def _quat_multiply(a, b) -> np.ndarray:
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return np.array([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2])


def noisy_state(x: np.ndarray, noise: np.ndarray, layout) -> np.ndarray:
    """The plant state x [q; v] with one noise sample (16: position 3, rotation vector 3 in B, velocity 3,
    angular velocity 3 in W, and 6 curvatures, in the layout of ``systems.state.plant_state_layout``)."""
    nq, _, fq, fv = (int(k) for k in layout[:4])
    seg = np.asarray(layout[4:], dtype=int).reshape(4, 6)
    y = np.array(x, float)
    y[fq + 4:fq + 7] += noise[0:3]
    angle = float(np.linalg.norm(noise[3:6]))
    if angle > 0:
        axis = noise[3:6] / angle
        dq = np.concatenate([[math.cos(angle / 2)], math.sin(angle / 2) * axis])
        q = _quat_multiply(y[fq:fq + 4], dq)
        y[fq:fq + 4] = q / np.linalg.norm(q)
    y[nq + fv + 3:nq + fv + 6] += noise[6:9]
    y[nq + fv:nq + fv + 3] += noise[9:12]
    y[seg[0]] += noise[12:18]
    return y


class StateEstimateNoise(LeafSystem):
    """The controller's view of the plant state (module docstring).

    Input ports:
        plant_state (nq + nv, the plant's [q; v]: m, rad, m/s, rad/s): the true state.
    Output ports:
        estimated_state (nq + nv, [q; v] as plant_state: m, rad, m/s, rad/s): the state with the held noise
        sample.
    """

    def __init__(self, n_state: int, layout, noise: StateNoise, period_s: float, step_s: float, seed: int = 0):
        super().__init__()
        from smors_drake.systems.sample_hold import SampleGrid

        # redrawn every period_s on the plant's own event grid of step_s (the plant step)
        self._grid = SampleGrid(period_s, step_s, "the state-estimate noise")
        self._layout = np.asarray(layout)
        self._rng = np.random.default_rng([seed, 7919])  # its own stream beside the contact sensor's
        self._std = np.concatenate([np.full(3, noise.position_std_m), np.full(3, math.radians(noise.attitude_std_deg)),
                                    np.full(3, noise.velocity_std_mps), np.full(3, noise.angular_velocity_std_radps),
                                    np.full(6, noise.curvature_std_rad)])
        self._x = self.DeclareVectorInputPort("plant_state", n_state)
        self._noise = self.DeclareDiscreteState(BasicVector(np.zeros(18)))
        self.DeclarePeriodicDiscreteUpdateEvent(self._grid.step_s, 0.0, self._update)
        self.DeclareVectorOutputPort("estimated_state", n_state, self._calc,
                                     prerequisites_of_calc={self.xd_ticket(), self.all_input_ports_ticket()})

    def _update(self, context, discrete_state):
        if self._grid.is_sample_time(context.get_time()):
            discrete_state.get_mutable_vector(self._noise).set_value(self._rng.normal(0.0, 1.0, 18) * self._std)

    def _calc(self, context, output):
        noise = context.get_discrete_state(self._noise).get_value()
        output.SetFromVector(noisy_state(self._x.Eval(context), noise, self._layout))
