"""The compiled reduced model and control law against the Drake-evaluated ones.

``compiled.dynamics`` is a second implementation (a Newton-Euler pass over the tree
read from the plant) of what ``ReducedPccModel`` gets from Drake's multibody
algorithms, so each checks the other. Both evaluate the same quantities in
double precision by different operation orders: measured agreement is ~1e-16
relative, and 1e-11 leaves room for the conditioning of other states while
catching any missing term (a dropped Coriolis or gyroscopic term is > 1e-3).
"""

import numpy as np
import pytest
from helpers import random_state
from pydrake.solvers import MathematicalProgram, Solve

from smors_drake.compiled import dynamics as compiled
from smors_drake.compiled import law as compiled_law
from smors_drake.compiled.tree import CompiledTree
from smors_drake.control.gains import ControllerGains
from smors_drake.control.law import SmorsControlLaw, reduced_state_to_vector
from smors_drake.control.references import Reference, setpoint
from smors_drake.model.reduced import ReducedPccModel, ReducedState
from smors_drake.model.trim import solve_hover_trim

REL = 1e-11


@pytest.fixture(scope="module")
def model(params):
    return ReducedPccModel(params)


@pytest.fixture(scope="module")
def packed(model):
    return CompiledTree(model).packed()


@pytest.fixture(scope="module")
def trim(params):
    return solve_hover_trim(params, [0, 0, 1], [1, 0, 0, 0])


def _states():
    rng = np.random.default_rng(7)
    states = [random_state(rng, q_scale=2.0, v_scale=2.0) for _ in range(6)]
    # straight arms (the sinc series branch), both sides of the series threshold, one arm curled hard
    for special in ([0.0] * 6, [1e-6, -1e-6, 0.1999, 0.2001, -0.2001, 0.0], [2.5, -2.5, 1.0, 0.0, -0.7, 3.0]):
        states.append(random_state(rng, special=special))
    return states


def _drake_terms(model, state):
    model.set_state(state)
    h = model.coriolis() + model.gravity() + model.elastic() + model.dissipation()
    return (model.mass_matrix(), h, model.input_matrix(), *model.arm_tip_depth_task())


@pytest.mark.parametrize("k", range(len(_states())))
def test_compiled_model_terms_equal_drake(model, packed, k):
    state = _states()[k]
    B, h, G, w, J_w, bias_w, R_WB = compiled.model_terms(*packed, reduced_state_to_vector(state))
    Bd, hd, Gd, wd, J_wd, bias_wd = _drake_terms(model, state)
    for name, ours, ref in (("B_q", B, Bd), ("h", h, hd), ("G", G, Gd), ("w", w, wd), ("J_w", J_w, J_wd),
                            ("bias_w", bias_w, bias_wd), ("R_WB", R_WB, state.R_WB)):
        scale = max(1.0, np.abs(ref).max())
        assert np.abs(ours - ref).max() <= REL * scale, name
    np.testing.assert_array_equal(B, B.T)


def test_compiled_model_is_exact_at_an_unnormalised_quaternion(model, packed):
    """The state's quaternion is normalised inside, as in ReducedPccModel."""
    s = _states()[0]
    scaled = ReducedState(s.p_WB, 3.0 * s.quat_WB, s.q_arms, s.nu)
    a = compiled.model_terms(*packed, reduced_state_to_vector(scaled))
    b = compiled.model_terms(*packed, reduced_state_to_vector(s))
    for x, y in zip(a, b, strict=True):
        np.testing.assert_allclose(x, y, rtol=0, atol=1e-12)


def _reference(rng, trim):
    ref = setpoint([0, 0, 1], np.eye(3), trim.tip_depth_m).to_vector()
    ref += 0.05 * rng.normal(size=ref.size)
    quat = np.array([1.0, 0, 0, 0]) + 0.1 * rng.normal(size=4)
    ref[9:18] = ReducedState(np.zeros(3), quat, np.zeros(6)).R_WB.ravel()
    return ref


def _near_hover(rng, trim):
    quat = np.array([1.0, 0, 0, 0]) + 0.1 * rng.normal(size=4)
    quat /= np.linalg.norm(quat)
    return ReducedState([0, 0, 1] + 0.1 * rng.normal(size=3), quat, trim.state.q_arms + 0.1 * rng.normal(size=6),
                        0.3 * rng.normal(size=12))


@pytest.mark.parametrize("arm_control", ["pfl", "impedance"])
def test_compiled_law_equals_the_python_law(params, trim, arm_control):
    """Without limits the two laws solve the same square systems: equal to 1e-9 relative."""
    law = SmorsControlLaw(params, ControllerGains(arm_control=arm_control), tendon_hover_Nm=trim.u[6:])
    rng = np.random.default_rng(3)
    for _ in range(20):
        state, ref = _near_hover(rng, trim), _reference(rng, trim)
        u_py = law(state, Reference.from_vector(ref))
        u_c = law.evaluate(reduced_state_to_vector(state), ref)
        np.testing.assert_allclose(u_c, u_py, rtol=1e-9, atol=1e-9 * np.abs(u_py).max())
        assert not law.last_qp_used
    # at the trim both give the trim inputs
    ref0 = setpoint([0, 0, 1], np.eye(3), trim.tip_depth_m).to_vector()
    np.testing.assert_allclose(law.evaluate(reduced_state_to_vector(trim.state), ref0), trim.u, atol=1e-9)


def _objective(A, c, target, weights, u):
    r = A @ u + c - target
    return float(r @ (weights * r))


@pytest.mark.parametrize("arm_control", ["pfl", "impedance"])
def test_compiled_bounded_allocation_is_the_qp_optimum(params, trim, arm_control):
    """Where limits bind: within the limits, KKT, and no worse than Drake's Clarabel solution."""
    law = SmorsControlLaw(params, ControllerGains(arm_control=arm_control), "bounded", tendon_hover_Nm=trim.u[6:])
    rng = np.random.default_rng(5)
    used = 0
    for _ in range(20):
        state = _near_hover(rng, trim)
        ref = _reference(rng, trim)
        ref[0:3] += rng.normal(size=3) * 2.0  # far targets: the limits bind
        x = reduced_state_to_vector(state)
        u = law.evaluate(x, ref)
        used_compiled = law.last_qp_used
        law(state, Reference.from_vector(ref))
        assert law.last_qp_used == used_compiled  # both see the same limits bind
        assert np.all(u >= law.u_min - 1e-12) and np.all(u <= law.u_max + 1e-12)
        if not used_compiled:
            continue
        used += 1
        A, c, target, _ = law.compiled.allocation(x, ref, 0.0)
        n = len(target)
        w, lo, hi = law._weights[:n], law.u_min[:n], law.u_max[:n]
        u_mp = law._bounded(A, c, target, w, lo, hi)
        assert _objective(A, c, target, w, u[:n]) <= _objective(A, c, target, w, u_mp) * (1 + 1e-9) + 1e-12
        grad = A.T @ (w * (A @ u[:n] + c - target))
        tol = 1e-8 * max(1.0, np.abs(A.T @ (w * target)).max())
        free = (u[:n] > lo + 1e-12) & (u[:n] < hi - 1e-12)
        assert np.all(np.abs(grad[free]) <= tol)
        assert np.all(grad[u[:n] <= lo + 1e-12] >= -tol) and np.all(grad[u[:n] >= hi - 1e-12] <= tol)
    assert used >= 10


def test_box_qp_against_clarabel():
    """Random strictly convex box QPs (n = 6 and 9, condition up to ~1e4): objective within 1e-12."""
    rng = np.random.default_rng(0)
    for t in range(200):
        n = 9 if t % 2 else 6
        A = rng.normal(size=(n, n))
        H = A.T * rng.uniform(0.5, 100, n) @ A
        g = 10 * rng.normal(size=n)
        lo, hi = -rng.uniform(0.1, 1, n), rng.uniform(0.1, 1, n)
        u, ok = compiled_law.box_qp(H, g, lo, hi)
        assert ok
        assert np.all(u >= lo) and np.all(u <= hi)
        prog = MathematicalProgram()
        x = prog.NewContinuousVariables(n)
        prog.AddQuadraticCost(H, g, x, is_convex=True)
        prog.AddBoundingBoxConstraint(lo, hi, x)
        ref = np.clip(Solve(prog).GetSolution(x), lo, hi)

        def f(v, H=H, g=g):
            return 0.5 * v @ H @ v + g @ v

        assert f(u) <= f(ref) + 1e-12 * (1 + abs(f(ref)))
    # an interior optimum is the unconstrained solve itself
    H, g = np.diag([2.0, 3.0]), np.array([0.1, -0.2])
    u, ok = compiled_law.box_qp(H, g, np.array([-1.0, -1.0]), np.array([1.0, 1.0]))
    assert ok
    np.testing.assert_allclose(u, np.linalg.solve(H, -g), rtol=1e-15)


def test_failed_compiled_qp_falls_back_to_mathematical_program(params, trim, monkeypatch):
    """If the active set reports no KKT point, evaluate() solves the QP with MathematicalProgram."""
    law = SmorsControlLaw(params, ControllerGains(), "bounded")
    x = reduced_state_to_vector(trim.state)
    ref = setpoint([3.0, 0, 1], np.eye(3), trim.tip_depth_m).to_vector()
    u_ok = law.evaluate(x, ref)
    real = compiled_law.control_law

    def failing(*args):
        u, _ = real(*args)
        return np.zeros_like(u), compiled_law.QP_FAILED

    monkeypatch.setattr(compiled_law, "control_law", failing)
    u_fallback = law.evaluate(x, ref)
    assert law.last_qp_used
    np.testing.assert_allclose(u_fallback, u_ok, atol=1e-4)  # Clarabel's accuracy


def test_plant_state_conversion_three_ways(params, trim):
    """The compiled plant -> reduced map equals the SymbolicVectorSystem and the generic one (1e-14),
    and a controller reading the plant state commands what one reading the reduced state does."""
    from pydrake.autodiffutils import ExtractValue
    from pydrake.systems.framework import DiagramBuilder

    from smors_drake.control.controller import SmorsController
    from smors_drake.model.plant import PlantSettings, build_plant
    from smors_drake.model.reduced import augmented_positions, velocity_map
    from smors_drake.systems.state import add_reduced_state, plant_state_layout, reduced_from_plant

    builder = DiagramBuilder()
    handles = build_plant(builder, params, settings=PlantSettings(time_step_s=0.002))
    symbolic = add_reduced_state(builder, handles)
    layout = plant_state_layout(handles)
    sym_ctx = symbolic.CreateDefaultContext()
    rng = np.random.default_rng(11)
    for k in range(5):
        state = random_state(rng) if k else trim.state
        J, _ = velocity_map(handles, state)
        plant_x = np.concatenate([augmented_positions(handles, state), J @ state.nu])
        symbolic.get_input_port().FixValue(sym_ctx, plant_x)
        expected = symbolic.get_output_port().Eval(sym_ctx)
        np.testing.assert_allclose(compiled.reduced_from_plant(layout, plant_x), expected, rtol=0, atol=1e-14)
        np.testing.assert_allclose(reduced_from_plant(layout, plant_x), expected, rtol=0, atol=1e-14)
        np.testing.assert_allclose(expected, reduced_state_to_vector(state), rtol=0, atol=1e-12)
    ref = setpoint([0.2, 0, 1], np.eye(3), trim.tip_depth_m)
    by_plant = SmorsController(params, ControllerGains(), ref, plant_state_layout=layout)
    by_reduced = SmorsController(params, ControllerGains(), ref)
    assert by_plant.GetInputPort("plant_state").size() == handles.plant.num_multibody_states()
    ctx_p, ctx_r = by_plant.CreateDefaultContext(), by_reduced.CreateDefaultContext()
    by_plant.GetInputPort("plant_state").FixValue(ctx_p, plant_x)
    by_reduced.GetInputPort("state").FixValue(ctx_r, reduced_state_to_vector(state))
    u = by_plant.GetOutputPort("control").Eval(ctx_p)
    np.testing.assert_allclose(u, by_reduced.GetOutputPort("control").Eval(ctx_r), rtol=1e-12, atol=1e-12)
    ad = by_plant.ToAutoDiffXd()
    ad_ctx = ad.CreateDefaultContext()
    ad.GetInputPort("plant_state").FixValue(ad_ctx, plant_x)
    np.testing.assert_allclose(ExtractValue(ad.GetOutputPort("control").Eval(ad_ctx)).ravel(), u, rtol=1e-9, atol=1e-9)


def test_small_solve_matches_numpy_and_rejects_singular_matrices():
    rng = np.random.default_rng(2)
    for n, m in ((6, 1), (9, 1), (12, 10)):
        A = rng.normal(size=(n, n))
        B = rng.normal(size=(n, m))
        np.testing.assert_allclose(compiled_law.small_solve(A, B), np.linalg.solve(A, B), rtol=1e-10, atol=1e-12)
    with pytest.raises(np.linalg.LinAlgError):
        compiled_law.small_solve(np.array([[1.0, 2.0], [2.0, 4.0]]), np.array([1.0, 1.0]))


def _record_recompiles(monkeypatch) -> list:
    """Every kernel's ``recompile`` replaced by a record of its call (the recompiles recorded, not run)."""
    from smors_drake.compiled import cache

    recompiled = []
    for module, name in cache.KERNELS:
        monkeypatch.setattr(getattr(module, name), "recompile", lambda name=name: recompiled.append(name))
    return recompiled


def _all_kernels() -> set:
    from smors_drake.compiled import cache

    names = {name for _, name in cache.KERNELS}
    # the list is found, not written: it holds each kernel module's kernels and the signature
    assert {"model_terms", "body_kinematics", "reduced_from_plant", "control_law", "box_qp", "small_solve",
            "reduced_plant_step", "step_residual", "plant_step", "compiled_layout_signature"} <= names
    return names


def test_stale_compiled_layout_is_recompiled(monkeypatch):
    """numba freezes the layout offsets (and the code of other files) into its cached machine code; the
    controller's warm-up compares the signature the machine code was built with against the current one
    and recompiles every kernel on a mismatch (here simulated)."""
    from smors_drake.compiled import cache

    # the cache in use was built for the current layouts
    assert cache.compiled_layout_signature() == cache.LAYOUT_SIGNATURE
    recompiled = _record_recompiles(monkeypatch)
    cache.warm_up()
    assert recompiled == []
    monkeypatch.setattr(cache, "LAYOUT_SIGNATURE", cache.LAYOUT_SIGNATURE + 1)
    cache.warm_up()
    assert set(recompiled) == _all_kernels()


def test_stale_reduced_plant_kernels_are_recompiled(monkeypatch, params):
    """The reduced plant's kernels carry the compiled model's code: building the plant's vehicle checks the
    one signature too (there may be no controller to warm up) and recompiles every kernel of a stale cache
    (the recompile calls recorded, not run)."""
    from smors_drake.compiled import cache
    from smors_drake.compiled.vehicle import compiled_vehicle

    recompiled = _record_recompiles(monkeypatch)
    compiled_vehicle(params, 9.81, 1e-4)
    assert recompiled == []
    monkeypatch.setattr(cache, "LAYOUT_SIGNATURE", cache.LAYOUT_SIGNATURE + 1)
    compiled_vehicle(params, 9.81, 1e-4)
    assert set(recompiled) == _all_kernels()
