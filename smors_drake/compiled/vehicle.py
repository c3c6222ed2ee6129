"""The Python side of the compiled twin: one vehicle's packed inputs for the kernels, and the calls.

``CompiledLaw`` is the control law's (its vehicle's tree and its ``layout.CONTROL_CONFIG`` vector, packed
by ``control_config``); ``compiled_vehicle`` gives the reduced plant's step arguments. Both check numba's
cache first (``compiled.cache``), so whichever is built first in a process recompiles a stale one.
"""

import numpy as np

from smors_drake.compiled import cache, dynamics, law
from smors_drake.compiled.tree import CompiledTree
from smors_drake.layout import CONTROL_CONFIG

QP_EXACT, QP_SOLVED, QP_FAILED = law.QP_EXACT, law.QP_SOLVED, law.QP_FAILED


def control_config(gains, contact_law, u_min, u_max, weights, tendon_hover, bounded: bool,
                   gravity_mps2: float) -> np.ndarray:
    """The compiled law's configuration (``layout.CONTROL_CONFIG``): ``gains`` (``control.gains.ControllerGains``),
    ``contact_law`` (``control.gains.ContactLaw``), the input limits (9), the bounded allocation's task weights
    (9), the impedance arms' feedforward tendon torques (3), whether the allocation is bounded, and gravity."""
    g = gains
    return CONTROL_CONFIG.pack(
        k_p=np.asarray(g.k_p, float), k_v=np.asarray(g.k_v, float), k_R=np.asarray(g.k_R, float),
        k_w=np.asarray(g.k_w, float), k_p_arm=g.k_p_arm, k_d_arm=g.k_d_arm, k_imp_arm=g.k_imp_arm_Nm_per_m,
        d_imp_arm=g.d_imp_arm_Nms_per_m, tendon_hover=tendon_hover, u_min=u_min, u_max=u_max, weights=weights,
        impedance=float(g.arm_control == "impedance"), bounded=float(bounded),
        contact_position_scale=contact_law.position_feedback_scale,
        contact_acceleration_scale=contact_law.acceleration_scale,
        contact_attitude_scale=contact_law.attitude_feedback_scale,
        contact_hold_weight=contact_law.hold_weight_fraction, gravity=gravity_mps2)


class CompiledLaw:
    """The compiled control law of one vehicle and configuration: the packed tree of ``model`` (a float
    ``ReducedPccModel``) and ``config`` (``control_config``), and the kernels called with them.

    Building one compiles (first use on a machine: the README's quick start gives the time) or loads the
    law (~0.5 s): before the first simulated step, where it would count as simulation time."""

    def __init__(self, model, config: np.ndarray):
        self.ints, self.floats = CompiledTree(model).packed()
        self.config = config
        cache.warm_up()

    def __call__(self, x, ref, phase):
        """(u (9), status: QP_EXACT, QP_SOLVED or QP_FAILED) at reduced state x (``law.control_law``)."""
        return law.control_law(self.ints, self.floats, self.config, x, ref, phase)

    def at_plant_state(self, layout, plant_x, ref, phase):
        """(u, status) at a plant state [q; v] (``layout``: ``systems.state.plant_state_layout``), converted
        to the reduced state inside the same compiled call."""
        return law.control_law_from_plant(self.ints, self.floats, self.config, layout, plant_x, ref, phase)

    def allocation(self, x, ref, phase):
        """(A, c, a_task, tau) at reduced state x (``law.allocation``)."""
        return law.allocation(self.ints, self.floats, self.config, x, ref, phase)

    @staticmethod
    def reduced_state(layout, plant_x):
        """The reduced state of a plant state (``dynamics.reduced_from_plant``)."""
        return dynamics.reduced_from_plant(layout, plant_x)


def compiled_vehicle(params, gravity_mps2: float, stiction_mps: float):
    """(ints, floats, tips, contact): the compiled tree of ``params`` at ``gravity_mps2`` and its tip contact,
    the vehicle arguments of ``compiled.step``'s kernels. Checks numba's cache first, also when no controller
    (whose warm-up checks it) is built."""
    from smors_drake.model.reduced import ReducedPccModel

    cache.recompile_if_stale()
    model = ReducedPccModel(params, gravity_mps2=gravity_mps2)
    ints, floats = CompiledTree(model).packed()
    tips = np.array([int(s.end_body.index()) - 1 for s in model.handles.segments if s.j == 2], dtype=np.int64)
    c = params.contact
    contact = np.array([params.soft_arm.tip_radius_m, c.tip_hydroelastic_modulus_Pa,
                        c.hunt_crossley_dissipation_s_per_m, c.dynamic_friction, stiction_mps])
    return ints, floats, tips, contact
