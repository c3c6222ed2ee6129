"""Tip-contact sensing: the ground's normal force on each soft-arm tip, and a smooth contact phase.

A real SMORS can sense when its legs are on the ground (a switch or a load cell in each
tip, or the tendon's strain). ``TipContactSensor`` models that sensor from the ground's force
on each tip (the plant kind's ``tip_contact`` port; on the MultibodyPlant ``TipContactForces`` of
its contact results): every ``period_s`` it takes the normal (world z) force of the ground on
each tip pad, delays it by ``latency_s``, adds Gaussian noise, and thresholds it with
hysteresis (in contact once any tip exceeds ``force_on_N``, out of it once every tip is
below ``force_off_N``). The contact phase s then ramps towards that indicator at
1 / ``blend_time_s`` per second, so a controller blending its contact law by s never
switches its command in one step.
"""

import dataclasses

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.plant import ContactResults
from pydrake.systems.framework import BasicVector, LeafSystem

from smors_drake.pcc import SOFT_ARMS
from smors_drake.yaml_io import spec


@dataclasses.dataclass
class ContactSensorConfig:
    """The tip-contact sensor (scenario: ``controller.contact_sensor``)."""

    period_s: float = spec(0.002, lo=1e-5, hi=0.1)  # sampling period [s] (a whole multiple of the plant step)
    force_on_N: float = spec(2.0, lo=0.01, hi=1000.0)  # N: a tip pushed harder is on the ground (1/3 its share)
    force_off_N: float = spec(0.5, lo=0.0, hi=1000.0)  # N: all tips below this: in the air again (hysteresis)
    blend_time_s: float = spec(0.02, lo=0.0, hi=1.0)  # s: the contact phase ramps between 0 and 1 over this time
    latency_s: float = spec(0.0, lo=0.0, hi=0.1)  # s: delay of the force measurement (rounded to whole periods)
    noise_std_N: float = spec(0.0, lo=0.0, hi=100.0)  # N: standard deviation of Gaussian noise on each force sample


def tip_geometry_ids(handles) -> dict:
    """Collision GeometryId -> tip index (soft arms 1, 3, 5 -> 0, 1, 2)."""
    plant = handles.plant
    ids = {}
    for s in handles.segments:
        if s.j == 2:
            for gid in plant.GetCollisionGeometriesForBody(s.end_body):
                ids[gid] = SOFT_ARMS.index(s.arm)
    return ids


class TipContactSensor(LeafSystem):
    """Sensed tip contact (module docstring).

    Input ports:
        tip_contact (18, N and m): the ground's force on each tip in W, then where it acts (a plant kind's
            ``PlantPart.tip_contact``; on the MultibodyPlant ``TipContactForces`` of its contact results).
    Output ports:
        tip_normal_force (3, N): the sensed (delayed, noisy) normal force of each soft-arm tip.
        contact_phase (1, dimensionless in [0, 1]): 0 in the air, 1 on the ground, ramped.
    """

    def __init__(self, handles, config: ContactSensorConfig, seed: int = 0):
        super().__init__()
        from smors_drake.systems.sample_hold import SampleGrid

        self._config = config
        # sampled every period_s on the plant's own event grid (SampleGrid: bit-equal event times)
        self._grid = SampleGrid(config.period_s, handles.plant.time_step(), "the tip-contact sensor")
        self._delay = max(0, round(config.latency_s / config.period_s))
        self._rng = np.random.default_rng(seed)
        self._step = config.period_s / config.blend_time_s if config.blend_time_s > 0 else np.inf
        self._tip_contact = self.DeclareVectorInputPort("tip_contact", 18)
        n = 3 * (self._delay + 1) + 5  # true force history (newest first), sensed force (3), indicator, phase
        self._state = self.DeclareDiscreteState(BasicVector(np.zeros(n)))
        self.DeclarePeriodicDiscreteUpdateEvent(self._grid.step_s, 0.0, self._update)
        self.DeclareVectorOutputPort("tip_normal_force", 3, self._calc_force,
                                     prerequisites_of_calc={self.xd_ticket()})
        self.DeclareVectorOutputPort("contact_phase", 1, self._calc_phase, prerequisites_of_calc={self.xd_ticket()})

    def _update(self, context, discrete_state):
        if not self._grid.is_sample_time(context.get_time()):
            return  # between samples: the state stays
        x = context.get_discrete_state(self._state).get_value().copy()
        c = self._config
        forces = self._tip_contact.Eval(context)[2:9:3]  # the z components of the three forces
        history = np.concatenate([forces, x[:3 * self._delay]])
        sensed = history[3 * self._delay:3 * self._delay + 3]
        if c.noise_std_N > 0:
            sensed = sensed + self._rng.normal(0.0, c.noise_std_N, 3)
        indicator = x[-2]
        if np.any(sensed > c.force_on_N):
            indicator = 1.0
        elif np.all(sensed < c.force_off_N):
            indicator = 0.0
        phase = x[-1] + float(np.clip(indicator - x[-1], -self._step, self._step))
        x[:3 * (self._delay + 1)] = history
        x[-5:-2], x[-2], x[-1] = sensed, indicator, phase
        discrete_state.get_mutable_vector(self._state).set_value(x)

    def _calc_force(self, context, output):
        output.SetFromVector(context.get_discrete_state(self._state).get_value()[-5:-2])

    def _calc_phase(self, context, output):
        output.SetFromVector([context.get_discrete_state(self._state).get_value()[-1]])


def tip_contact_forces(contact_results, tip_geometries: dict, ignore=frozenset()) -> np.ndarray:
    """(18,) the ground's force on each soft-arm tip [N, in W] (9) and where it acts [m, in W] (9: the
    force-weighted centroid of its contact patches; zero where the tip has none, as its force is).
    Contacts with a geometry in ``ignore`` (a grasped object's) are not the ground's and are left out."""
    force, moment_arm, weight = np.zeros((3, 3)), np.zeros((3, 3)), np.zeros(3)

    def add(tip, f, point):
        force[tip] += f
        w = float(np.linalg.norm(f))
        moment_arm[tip] += w * np.asarray(point)
        weight[tip] += w

    for k in range(contact_results.num_hydroelastic_contacts()):
        info = contact_results.hydroelastic_contact_info(k)
        surface = info.contact_surface()
        f = info.F_Ac_W().translational()  # on the body of geometry M
        if surface.id_M() in ignore or surface.id_N() in ignore:
            continue
        if surface.id_M() in tip_geometries:
            add(tip_geometries[surface.id_M()], f, surface.centroid())
        elif surface.id_N() in tip_geometries:
            add(tip_geometries[surface.id_N()], -f, surface.centroid())
    for k in range(contact_results.num_point_pair_contacts()):
        info = contact_results.point_pair_contact_info(k)
        pair = info.point_pair()
        f = info.contact_force()  # on body B
        if pair.id_A in ignore or pair.id_B in ignore:
            continue
        if pair.id_B in tip_geometries:
            add(tip_geometries[pair.id_B], f, info.contact_point())
        elif pair.id_A in tip_geometries:
            add(tip_geometries[pair.id_A], -f, info.contact_point())
    points = np.zeros((3, 3))
    touched = weight > 0
    points[touched] = moment_arm[touched] / weight[touched, None]
    return np.concatenate([force.ravel(), points.ravel()])


class _TipContactSampler(LeafSystem):
    """Samples its ``tip_contact`` output every ``period_s`` into ``samples`` (the replay's force arrows)."""

    def __init__(self, period_s: float):
        super().__init__()
        self.samples: list[tuple[float, np.ndarray]] = []  # (t [s], tip_contact) of the last run
        self.DeclareInitializationPublishEvent(self._restart)
        self.DeclarePeriodicPublishEvent(period_s, 0.0, self._sample)

    def _restart(self, context):
        self.samples = []

    def _sample(self, context):
        self.samples.append((context.get_time(), self.GetOutputPort("tip_contact").Eval(context).copy()))


class TipContactForces(_TipContactSampler):
    """The ground's force on each soft-arm tip, sampled for the replay's force arrows (every ``period_s``,
    kept in ``samples``: display only, so it costs ~1% of a run, not the ~10% a per-step log cost).

    Input ports:
        contact_results (abstract, Drake ``ContactResults``): the plant's contact results.
    Output ports:
        tip_contact (18, N and m: force on tips 1, 3, 5 in W, then where each acts in W, zero when none).
    """

    def __init__(self, handles, period_s: float = 0.02):
        super().__init__(period_s)
        from smors_drake.model.grasp_object import object_geometry_ids

        self._tips = tip_geometry_ids(handles)
        self._object = frozenset(object_geometry_ids(handles))
        self._results = self.DeclareAbstractInputPort("contact_results", AbstractValue.Make(ContactResults()))
        self.DeclareVectorOutputPort("tip_contact", 18, self._calc)

    def _calc(self, context, output):
        output.SetFromVector(tip_contact_forces(self._results.Eval(context), self._tips, self._object))


OBJECT_CONTACT_SIZE = 8


def object_contact_forces(contact_results, object_ids, ground_ids, tip_ids) -> np.ndarray:
    """(8,) on a grasped object [N, W]: the vehicle's force (3), the ground's (3), the number of the
    vehicle's contact patches on it (1) and how many of them are tip pads' (1)."""
    out = np.zeros(OBJECT_CONTACT_SIZE)

    def add(other, f):
        if other in ground_ids:
            out[3:6] += f
        else:
            out[0:3] += f
            out[6] += 1
            out[7] += other in tip_ids

    for k in range(contact_results.num_hydroelastic_contacts()):
        info = contact_results.hydroelastic_contact_info(k)
        surface = info.contact_surface()
        f = info.F_Ac_W().translational()  # on the body of geometry M
        if surface.id_M() in object_ids:
            add(surface.id_N(), f)
        elif surface.id_N() in object_ids:
            add(surface.id_M(), -f)
    for k in range(contact_results.num_point_pair_contacts()):
        info = contact_results.point_pair_contact_info(k)
        pair = info.point_pair()
        f = info.contact_force()  # on body B
        if pair.id_B in object_ids:
            add(pair.id_A, f)
        elif pair.id_A in object_ids:
            add(pair.id_B, -f)
    return out


class ObjectContactForces(LeafSystem):
    """The contact forces on a grasp scenario's object (``object_contact_forces``), from the plant's results.

    Input ports:
        contact_results (abstract, Drake ``ContactResults``).
    Output ports:
        object_contact (8): vehicle force on the object (N, W), ground force (N, W), vehicle patches, tip patches.
    """

    def __init__(self, handles):
        super().__init__()
        from smors_drake.model.grasp_object import object_geometry_ids

        plant = handles.plant
        self._object = frozenset(object_geometry_ids(handles))
        self._ground = frozenset(plant.GetCollisionGeometriesForBody(plant.world_body()))
        self._tips = frozenset(tip_geometry_ids(handles))
        self._results = self.DeclareAbstractInputPort("contact_results", AbstractValue.Make(ContactResults()))
        self.DeclareVectorOutputPort("object_contact", OBJECT_CONTACT_SIZE, self._calc)

    def _calc(self, context, output):
        output.SetFromVector(object_contact_forces(self._results.Eval(context), self._object, self._ground,
                                                   self._tips))


class TipContactSamples(_TipContactSampler):
    """The same samples of a plant that gives its tips' forces as a vector (the reduced-coordinate plant).

    Input ports:
        tip_contact (18, N and m): as ``TipContactForces``' output.
    Output ports:
        tip_contact (18, N and m): the input.
    """

    def __init__(self, period_s: float = 0.02):
        super().__init__(period_s)
        self._in = self.DeclareVectorInputPort("tip_contact", 18)
        self.DeclareVectorOutputPort("tip_contact", 18, lambda context, output: output.SetFromVector(
            self._in.Eval(context)))
