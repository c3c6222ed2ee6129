"""The controller's hold: the command of the state at t_k acts from t_k, at any plant step.

A step counter (a discrete system of period h whose state is the step index k) feeds the
hold of period T = n h; a recorder of period h stores, at every step, the hold output the
step read. With a zero-delay hold the step from t_k reads the counter's value at the last
sample time, n floor(k / n); Drake's ZeroOrderHold gives the value of the sample before
whenever k is a sample index (the delay of one plant step), which the test also shows, so
the comparison can tell the two apart. Steps such as 0.002 / 3 are the case where k T and
(k n) h differ in the last bit.
"""

from pathlib import Path

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import BasicVector, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import LogVectorOutput, ZeroOrderHold

from smors_drake.diagram import build_diagram
from smors_drake.scenario import load_scenario
from smors_drake.systems.sample_hold import SampleHold

DIAGRAMS = Path(__file__).resolve().parents[1] / "diagrams"


H = 0.001
RATIO = 4
# (controller period T, plant step h): T = n h in exact arithmetic; in binary k T and (k n) h differ for
# 0.002 / 3 at 512 of 1500 samples in 3 s
PERIODS = [(0.004, 0.001), (0.002, 0.002 / 3), (0.002, 0.0004), (0.002, 0.0005)]


class _Counter(LeafSystem):
    """x_{k+1} = x_k + 1 every h; output x (the index of the step about to be taken)."""

    def __init__(self, h=H):
        super().__init__()
        self.DeclareDiscreteState(1)
        self.DeclarePeriodicDiscreteUpdateEvent(h, 0.0, self._step)
        self.DeclareVectorOutputPort("k", BasicVector(1), lambda c, o: o.SetFromVector(c.get_discrete_state(0).value()))

    @staticmethod
    def _step(context, discrete_state):
        discrete_state.set_value(0, context.get_discrete_state(0).value() + 1)


class _Recorder(LeafSystem):
    """Stores, at every step t_k, the input that step reads (as a discrete plant does)."""

    def __init__(self, h=H):
        super().__init__()
        self.seen = []
        self._u = self.DeclareVectorInputPort("u", 1)
        self.DeclareDiscreteState(1)
        self.DeclarePeriodicDiscreteUpdateEvent(h, 0.0, self._update)

    def _update(self, context, discrete_state):
        self.seen.append(float(self._u.Eval(context)[0]))
        discrete_state.set_value(0, self._u.Eval(context))


def _read_by_steps(hold_kind: str, steps: int = 20, period=RATIO * H, h=H):
    """(what each step read, what a logger of the hold logged at each step)."""
    builder = DiagramBuilder()
    counter = builder.AddSystem(_Counter(h))
    hold = builder.AddSystem(SampleHold(period, h, 1) if hold_kind == "sample_hold" else ZeroOrderHold(period, 1))
    recorder = builder.AddSystem(_Recorder(h))
    builder.Connect(counter.get_output_port(), hold.get_input_port())
    builder.Connect(hold.get_output_port(), recorder.get_input_port())
    logger = LogVectorOutput(hold.get_output_port(), builder, publish_period=h)
    diagram = builder.Build()
    sim = Simulator(diagram)
    sim.AdvanceTo((steps - 0.5) * h)
    return np.array(recorder.seen), logger.FindLog(sim.get_context()).data()[0]


@pytest.mark.parametrize("period, h", PERIODS)
def test_sample_hold_has_no_delay_and_logs_what_is_applied(period, h):
    """Also the case a state-output hold (sampled in an unrestricted update) gets wrong: the log at
    a sample time must be the sample the step from there applies, not the one before."""
    n = round(period / h)
    seen, logged = _read_by_steps("sample_hold", steps=round(3.0 / h), period=period, h=h)  # 3 s
    k = np.arange(len(seen))
    np.testing.assert_array_equal(seen, n * (k // n))
    np.testing.assert_array_equal(logged[: len(seen)], seen)


def test_sample_hold_refuses_a_period_that_is_not_a_whole_number_of_steps():
    with pytest.raises(ValueError, match="whole multiple"):
        SampleHold(0.002, 0.0003, 1)


def test_zero_order_hold_would_delay_by_one_plant_step():
    """The reason for SampleHold: Drake's ZOH gives the step at a sample time the sample before."""
    seen, _ = _read_by_steps("zoh")
    k = np.arange(len(seen))
    expected = np.where(k % RATIO == 0, RATIO * (k // RATIO - 1), RATIO * (k // RATIO))
    np.testing.assert_array_equal(seen[1:], expected[1:])  # step 0 reads the hold's default (0)
    assert not np.array_equal(seen, RATIO * (k // RATIO))


@pytest.mark.parametrize("h, held", [(0.0005, True), (0.002, False)])
def test_jump_holds_its_command_only_when_the_period_is_longer_than_the_step(h, held):
    loaded = load_scenario(DIAGRAMS / "jump.yaml", time_step_s=h)
    built = build_diagram(loaded)
    assert ("control_hold" in built.systems) == held
    if held:
        hold = built.systems["control_hold"]
        assert isinstance(hold, SampleHold)
        assert hold.period_s == loaded.scenario.controller.period_s


def test_sample_grid_is_exact_to_the_plant_grid():
    from smors_drake.systems.sample_hold import SampleGrid

    grid = SampleGrid(0.002, 0.002 / 3)
    assert grid.n == 3
    assert all(grid.is_sample_time(k * (0.002 / 3)) == (k % 3 == 0) for k in range(4500))
    assert not grid.is_sample_time(0.002 + 0.0001)  # within half a step of a sample, not on the grid


@pytest.mark.parametrize("h", [0.002 / 3, 0.0004, 0.0001])
def test_state_noise_is_redrawn_on_the_plant_grid(h):
    """The state-estimate noise (period 2 ms) at plant steps that do not divide it in binary: a recorder of
    period h sees a new draw exactly one plant step after every n-th step, over 3 s (with events at k T,
    where k T and (k n) h differ in the last bit, some draws are seen a step early)."""
    from pydrake.systems.primitives import ConstantVectorSource

    from smors_drake.systems.disturbance import StateEstimateNoise, StateNoise

    period = 0.002
    n = round(period / h)
    n_state = 10
    layout = [3, 0, 0, 0] + [4, 5, 6, 7, 8, 9] * 4  # nq, _, fq, fv, then (4, 6) segment indices
    builder = DiagramBuilder()
    source = builder.AddSystem(ConstantVectorSource(np.zeros(n_state)))
    noise = builder.AddSystem(StateEstimateNoise(n_state, layout, StateNoise(position_std_m=0.01), period, h, 3))
    recorder = builder.AddSystem(_Recorder(h))
    builder.Connect(source.get_output_port(), noise.get_input_port())
    first = builder.AddSystem(_First(n_state))
    builder.Connect(noise.get_output_port(), first.get_input_port())
    builder.Connect(first.get_output_port(), recorder.get_input_port())
    Simulator(builder.Build()).AdvanceTo(3.0 - 0.5 * h)
    seen = np.array(recorder.seen)
    changed = np.flatnonzero(np.diff(seen) != 0) + 1  # steps whose value differs from the step before
    np.testing.assert_array_equal(changed, np.arange(1, len(seen), n))


class _First(LeafSystem):
    """Element 4 of the state, the hub's noisy x position (after the quaternion at fq = 0)."""

    def __init__(self, n):
        super().__init__()
        self._u = self.DeclareVectorInputPort("u", n)
        self.DeclareVectorOutputPort("y", BasicVector(1), lambda c, o: o.SetFromVector(self._u.Eval(c)[4:5]))
