"""A sample-and-hold without delay: the controller's command over its period.

A controller sampled every T > h (the plant step) computes its command from the state at
t_k = k T and that command acts from t_k until t_k + T. Drake's ``ZeroOrderHold`` does not
do that here: it updates at t_k together with the discrete plant, and the plant's step from
t_k still reads the hold's previous value, so the command acts from t_k + h. That is a
delay of one *plant* step, which changes with h: a step-size study then changes the
controller along with the integrator (measured on the forward jump: the peak position
error moved 8-14% between the two holds even at h = 0.25-0.0625 ms, and the peaks at
h = 0.5 ms came within 1.4% of h = 0.125 ms with this hold against 6.7% with the ZOH).

``SampleHold`` outputs its input itself at the sample times t_k (direct feedthrough,
evaluated from the same pre-step context the plant's step reads) and the stored sample
in between, so the command of x(t_k) acts from t_k at every plant step, and a logger of its
output logs at every step what that step applies. At h = T that is the same as connecting
the controller directly.
"""

from pydrake.systems.framework import BasicVector, LeafSystem


class SampleHold(LeafSystem):
    """Zero-delay sample-and-hold of a vector signal with period ``period_s`` (offset 0).

    Input port ``u`` (size n): the signal, evaluated at the sample times only.
    Output port ``y`` (size n): u(t_k) for t_k <= t < t_k + period_s.

    Not an unrestricted update with a state output port (which would spare the Python call per
    step): Drake's loggers publish at t_k *before* the updates of t_k, so they would log the
    previous sample at every sample time while the plant applies the new one.
    """

    def __init__(self, period_s: float, size: int):
        super().__init__()
        if not period_s > 0:
            raise ValueError(f"SampleHold: period_s must be > 0, got {period_s!r}")
        self._period = float(period_s)
        self._u = self.DeclareVectorInputPort("u", size)
        self.DeclareDiscreteState(size)
        self.DeclarePeriodicDiscreteUpdateEvent(self._period, 0.0, self._sample)
        self.DeclareVectorOutputPort("y", BasicVector(size), self._output)

    @property
    def period_s(self) -> float:
        return self._period

    def is_sample_time(self, t: float) -> bool:
        """Whether t is one of the sample times k period_s (to 1e-9 s; Drake's event times are k period_s)."""
        return abs(t - round(t / self._period) * self._period) <= 1e-9

    def _sample(self, context, discrete_state):
        discrete_state.set_value(0, self._u.Eval(context))

    def _output(self, context, output):
        if self.is_sample_time(context.get_time()):
            output.SetFromVector(self._u.Eval(context))
        else:
            output.SetFromVector(context.get_discrete_state(0).value())
