"""The paper's controller as a Drake system (scalar-templated: float and AutoDiffXd)."""

import numpy as np
from pydrake.autodiffutils import AutoDiffXd
from pydrake.systems.framework import LeafSystem_
from pydrake.systems.scalar_conversion import TemplateSystem

from smors_drake.control.gains import ContactLaw, ControllerGains
from smors_drake.control.law import REDUCED_STATE_SIZE, SmorsControlLaw, reduced_state_from_vector
from smors_drake.control.references import REFERENCE_SIZE, Reference
from smors_drake.model.reduced import N_INPUTS
from smors_drake.params import STANDARD_GRAVITY_MPS2, VehicleParams


@TemplateSystem.define("SmorsController_", T_list=(float, AutoDiffXd))
def SmorsController_(T):
    class Impl(LeafSystem_[T]):
        """The paper's controller with partial feedback linearisation.

        Input ports (one of the first two, by construction):
            state (25, layout.REDUCED_STATE: m, quaternion, rad, m/s, rad/s): the reduced state.
            plant_state (nq + nv, the PCC plant's [q; v]: m, rad, quaternion, m/s, rad/s), when
                constructed with ``plant_state_layout``: converted inside the compiled law
                (saves a system and a port evaluation per step).
            reference (36, layout.REFERENCE: m, m/s, m/s^2, rad/s, rad/s^2; optional):
                unconnected = hold the reference given at construction.
            contact_phase (1, dimensionless s in [0, 1]; optional): blends in the contact law
                (``gains.ContactLaw``); unconnected = 0, the flight (paper's) law.
        Output ports:
            control (9, N x 6 and N m x 3): u = [f_1..f_6, tau_1..tau_3], direct feedthrough.
        """

        def _construct(self, params: VehicleParams, gains: ControllerGains, default_reference: Reference,
                       allocation: str = "pseudoinverse", tendon_hover_Nm=None, plant_state_layout=None,
                       gravity_mps2: float = STANDARD_GRAVITY_MPS2, contact_law: ContactLaw | None = None,
                       converter=None):
            LeafSystem_[T].__init__(self, converter)
            self._args = (params, gains, default_reference, allocation, tendon_hover_Nm, plant_state_layout,
                          gravity_mps2, contact_law)
            scalar = float if T is float else "autodiff"
            self.law = SmorsControlLaw(params, gains, allocation if scalar is float else "pseudoinverse", scalar,
                                       tendon_hover_Nm, gravity_mps2, contact_law)
            self._default_vector = default_reference.to_vector()
            self._layout = None if plant_state_layout is None else np.asarray(plant_state_layout, np.int64)
            if self._layout is None:
                self._state_port = self.DeclareVectorInputPort("state", REDUCED_STATE_SIZE)
            else:
                self._state_port = self.DeclareVectorInputPort("plant_state", int(self._layout[0] + self._layout[1]))
            self._reference_port = self.DeclareVectorInputPort("reference", REFERENCE_SIZE)
            self._phase_port = self.DeclareVectorInputPort("contact_phase", 1)
            self.DeclareVectorOutputPort("control", N_INPUTS, self._calc_control)

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, *other._args, converter=converter)

        def _calc_control(self, context, output):
            x = self._state_port.Eval(context)
            if self._reference_port.HasValue(context):
                ref = self._reference_port.Eval(context)
            else:
                ref = self._default_vector
            phase = self._phase_port.Eval(context)[0] if self._phase_port.HasValue(context) else 0.0
            if T is float:
                output.SetFromVector(self.law.evaluate(x, ref, self._layout, float(phase)))
                return
            if self._layout is not None:
                from smors_drake.systems.state import reduced_from_plant

                x = reduced_from_plant(self._layout, x)
            output.SetFromVector(self.law(reduced_state_from_vector(x), Reference.from_vector(ref), phase))

    return Impl


SmorsController = SmorsController_[None]
