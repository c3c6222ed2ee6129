"""Hover linearisation: trim, Linearize against references, closed-loop poles, CLI."""

import copy
import json

import numpy as np
import pytest

from smors_drake.evaluation import linearization as L
from smors_drake.model.reduced_system import N_STATES, SmorsReducedSystem
from smors_drake.scenario import load_scenario

HOVER = "diagrams/hover.yaml"


@pytest.fixture(scope="module")
def loaded():
    return load_scenario(HOVER)


@pytest.fixture(scope="module")
def lin(loaded):
    return L.linearize_hover(loaded.params, loaded.scenario.controller.gains)


def test_trim_residual(lin):
    assert lin.trim.residual < 1e-9


def test_linearize_matches_central_differences(lin, loaded):
    """AutoDiff Linearize against central differences of the float time derivatives."""
    plant = SmorsReducedSystem(loaded.params)
    ctx = plant.CreateDefaultContext()

    def f(x, u):
        ctx.SetContinuousState(x)
        plant.get_input_port(0).FixValue(ctx, u)
        return plant.EvalTimeDerivatives(ctx).CopyToVector()

    eps = 1e-6
    A_fd = np.column_stack([(f(lin.x0 + eps * e, lin.u0) - f(lin.x0 - eps * e, lin.u0)) / (2 * eps)
                            for e in np.eye(N_STATES)])
    B_fd = np.column_stack([(f(lin.x0, lin.u0 + eps * e) - f(lin.x0, lin.u0 - eps * e)) / (2 * eps)
                            for e in np.eye(9)])
    # central differences at 1e-6: truncation and rounding ~1e-7 relative to the largest entry
    np.testing.assert_allclose(lin.A, A_fd, atol=1e-6 * np.abs(A_fd).max())
    np.testing.assert_allclose(lin.B, B_fd, atol=1e-6 * np.abs(B_fd).max())


def test_closed_loop_body_poles_are_the_gain_polynomial_roots(lin, loaded):
    """Body eigenvalues = roots of s^2 + k_v s + k_p and s^2 + k_w s + k_R (exact model)."""
    g = loaded.scenario.controller.gains
    expected = []
    for kp, kv in ((g.k_p, g.k_v), (g.k_R, g.k_w)):
        for a, b in zip(kp, kv, strict=True):
            expected += list(np.roots([1.0, b, a]))
    modes = L.label_modes(lin.A_closed_loop)
    body = sorted([m["eigenvalue"] for m in modes if m["label"].startswith("body")], key=lambda z: (z.real, z.imag))
    # double roots split by ~sqrt(rounding) = 1e-7 relative: compare to 1e-5
    np.testing.assert_allclose(sorted(np.real(body)), sorted(np.real(expected)), atol=1e-5)
    assert np.abs(np.imag(body)).max() < 1e-5
    assert lin.eig_closed_loop.real.max() < 0
    np.testing.assert_allclose(lin.A + lin.B @ lin.K, lin.A_closed_loop, atol=1e-8)


def test_rigid_limit_is_the_hovering_hexarotor(loaded):
    """Very stiff, straight arms: the slow (quasi-steady arm) model is the rigid hexarotor.

    Double integrators, +-g coupling of pitch/roll into x/y acceleration, no attitude
    coupling into the rotation, and thrust inputs spanning all six body accelerations.
    The arms' fast states are eliminated by their quasi-steady state (singular
    perturbation); what is left is O(1/k), 1e-9 of g at k x 1e9.
    """
    p = copy.deepcopy(loaded.params)
    for s in p.segments:
        s.rest_curvature_rad = 0.0
        s.bending_stiffness_Nm_per_rad *= 1e9
    lin = L.linearize_hover(p, loaded.scenario.controller.gains)
    slow = list(range(0, 6)) + list(range(12, 18))
    fast = list(range(6, 12)) + list(range(18, 24))
    A, B = lin.A, lin.B
    A22_inv = np.linalg.inv(A[np.ix_(fast, fast)])
    A_s = A[np.ix_(slow, slow)] - A[np.ix_(slow, fast)] @ A22_inv @ A[np.ix_(fast, slow)]
    B_s = B[slow] - A[np.ix_(slow, fast)] @ A22_inv @ B[fast]
    g = lin.gravity_mps2
    A_ref = np.zeros((12, 12))
    A_ref[0:3, 6:9] = np.eye(3)  # p' = v
    A_ref[3:6, 9:12] = np.eye(3)  # rpy' = w at level hover
    A_ref[6, 4] = g  # x'' = +g pitch
    A_ref[7, 3] = -g  # y'' = -g roll
    np.testing.assert_allclose(A_s, A_ref, atol=1e-9 * g)
    assert np.linalg.matrix_rank(B_s[6:12, :6], tol=1e-9) == 6


def test_sampled_data_stability_and_controllability(lin):
    z = L.sampled_closed_loop_eigenvalues(lin, 0.002)
    assert np.abs(z).max() < 1.0
    rank, bad = L.controllability(lin.A, lin.B)
    assert rank == N_STATES and bad == []
    _, eig_lqr = L.lqr(lin)
    assert eig_lqr.real.max() < 0


def test_off_equilibrium_gives_a_clear_error(loaded):
    offset = np.zeros(N_STATES)
    offset[6] = 0.2  # bend one segment off its trim
    with pytest.raises(L.NotAnEquilibrium, match="not an equilibrium"):
        L.linearize_hover(loaded.params, loaded.scenario.controller.gains, x_offset=offset)


def test_cli_linearize_writes_the_documented_files(tmp_path):
    from smors_drake.cli import main

    out = tmp_path / "lin"
    assert main(["linearize", HOVER, "--out", str(out), "--sweep-points", "2"]) == 0
    data = np.load(out / "linearization.npz")
    for key in ("A", "B", "A_closed_loop", "x0", "u0", "eig_open_loop", "eig_closed_loop", "state_names",
                "input_names"):
        assert key in data, key
    assert data["A"].shape == (24, 24) and data["B"].shape == (24, 9) and len(data["state_names"]) == 24
    m = json.loads((out / "metrics.json").read_text())
    for key in ("trim_residual", "controllability_rank", "n_states", "max_real_closed_loop", "max_abs_z_sampled"):
        assert key in m, key
    assert m["linearize_time_s"] < 5.0  # measured 0.3 s
    for name in ("poles.png", "sweep.png", "report.html"):
        assert (out / name).stat().st_size > 0


def test_continuous_and_sampled_verdicts_apart():
    """Summary and report give the continuous law's and the sampled loop's verdicts separately, and say
    when sampling alone makes it stable (the second vehicle's case below)."""
    from smors_drake.jobs.linearize import linearization_summary
    from smors_drake.reports.linearization import summary_section

    base = {"max_real_open_loop": 0.0, "controllability_rank": 24, "n_states": 24, "allocation_condition_number": 6.0,
            "trim_residual": 1e-16, "control_period_s": 0.002}
    only_sampled = base | {"max_real_closed_loop": 27.6, "max_abs_z_sampled": 0.997}
    text = linearization_summary(only_sampled)
    assert "continuous law    UNSTABLE" in text and "sampled 0.002 s   stable" in text
    assert "although the continuous law is not" in summary_section(only_sampled)
    both = base | {"max_real_closed_loop": -1.0, "max_abs_z_sampled": 0.99}
    assert "UNSTABLE" not in linearization_summary(both) and "although" not in summary_section(both)
    too_slow = base | {"max_real_closed_loop": -1.0, "max_abs_z_sampled": 1.2}
    assert "the period is too long" in summary_section(too_slow)


def test_second_vehicle_hover_warning_depends_on_the_plant_step():
    """On the second vehicle the continuous PFL law is unstable at hover and the 2 ms sampled loop stable
    (measured 27.6 1/s and |z| 0.997): a run at h = 2 ms (= the period) is warned to check a shorter step,
    a run at 0.5 ms is not (its plant resolves the mode: it hovers)."""
    from types import SimpleNamespace

    at_period = load_scenario("diagrams/hover.yaml", overrides=["vehicle_file=vehicles/second.yaml"])
    m = at_period.scenario.controller.metrics(SimpleNamespace(loaded=at_period))
    assert m["hover_closed_loop_max_real_1ps"] > 0 and m["hover_sampled_max_abs_eigenvalue"] < 1
    assert any("shorter plant step" in w for w in m["warnings"])
    finer = load_scenario("diagrams/hover.yaml", time_step_s=0.0005, overrides=["vehicle_file=vehicles/second.yaml"])
    assert "warnings" not in finer.scenario.controller.metrics(SimpleNamespace(loaded=finer))
