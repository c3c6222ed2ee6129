"""A sample-and-hold without delay: the controller's command over its period.

A controller sampled every T > h (the plant step) computes its command from the state at
t_k = k T and that command acts from t_k until t_k + T. Drake's ``ZeroOrderHold`` does not
do that here: it updates at t_k together with the discrete plant, and the plant's step from
t_k still reads the hold's previous value, so the command acts from t_k + h. That is a
delay of one *plant* step, which changes with h: a step-size study then changes the
controller along with the integrator (measured on the forward jump: the peak position
error moved 8-14% between the two holds even at h = 0.25-0.0625 ms).

``SampleHold`` outputs its input itself at the sample times t_k (direct feedthrough,
evaluated from the same pre-step context the plant's step reads) and the stored sample
in between, so the command of x(t_k) acts from t_k at every plant step, and a logger of its
output logs at every step what that step applies. At h = T that is the same as connecting
the controller directly.
"""

from pydrake.systems.framework import BasicVector, LeafSystem


class SampleGrid:
    """Sample times of period ``period_s`` = n ``step_s`` on the discrete plant's own event grid.

    A system sampled every T = n h declares its event with period h (the plant's) and acts at every
    n-th: an event of period T would fall at k T, which for most decimal steps is not bit-equal to the
    plant's (k n) h (9 x 0.002 != 27 x (0.002 / 3) in binary), and Drake merges events only at equal
    times, so the plant would step first and the system sample the state after it.
    """

    def __init__(self, period_s: float, step_s: float, who: str = "a sampled system"):
        n = round(period_s / step_s) if step_s > 0 else 0
        if not (n >= 1 and abs(n * step_s - period_s) <= 1e-9 * period_s):
            raise ValueError(f"{who}: period_s = {period_s!r} must be a whole multiple of the plant step {step_s!r}")
        self.period_s, self.step_s, self.n = float(period_s), float(step_s), n

    def is_sample_time(self, t: float) -> bool:
        """Whether t is a sample time: on the plant's grid (to 1e-9 s) at a step index that is a multiple of n."""
        k = round(t / self.step_s)
        return k % self.n == 0 and abs(t - k * self.step_s) <= 1e-9


class SampleHold(LeafSystem):
    """Zero-delay sample-and-hold of a vector signal: period ``period_s`` = n ``step_s`` (n >= 1), offset 0.

    Input port ``u`` (size n): the signal, evaluated at the sample times only.
    Output port ``y`` (size n): u(t_k) for t_k <= t < t_k + period_s.

    Its events run on the plant's own grid (``SampleGrid``). It relies on the plant reading its
    inputs in its discrete update (Drake's ``use_sampled_output_ports=False``,
    ``model.plant.make_plant_config``): with sampled output ports the plant steps in an
    unrestricted update, before this hold's discrete update.

    Not an unrestricted update with a state output port (which would spare the Python call per
    step): Drake's loggers publish at t_k *before* the updates of t_k, so they would log the
    previous sample at every sample time while the plant applies the new one.
    """

    def __init__(self, period_s: float, step_s: float, size: int):
        super().__init__()
        self._grid = SampleGrid(period_s, step_s, "SampleHold")
        self._u = self.DeclareVectorInputPort("u", size)
        self.DeclareDiscreteState(size)
        self.DeclarePeriodicDiscreteUpdateEvent(self._grid.step_s, 0.0, self._update)
        self.DeclareVectorOutputPort("y", BasicVector(size), self._output)

    @property
    def period_s(self) -> float:
        return self._grid.period_s

    def is_sample_time(self, t: float) -> bool:
        """Whether t is a sample time (``SampleGrid.is_sample_time``)."""
        return self._grid.is_sample_time(t)

    def _update(self, context, discrete_state):
        if self.is_sample_time(context.get_time()):
            discrete_state.set_value(0, self._u.Eval(context))

    def _output(self, context, output):
        if self.is_sample_time(context.get_time()):
            output.SetFromVector(self._u.Eval(context))
        else:
            output.SetFromVector(context.get_discrete_state(0).value())
