"""The forward-jumping experiment: reference, scenario, outputs, contact stability."""

import json
import math

import numpy as np
import pytest

from smors_drake.cli import main
from smors_drake.control.trajectories import BouncingBallConfig, DeformableBall, bouncing_ball_reference
from smors_drake.layout import REFERENCE
from smors_drake.scenario import MULTIBODY_PLANT, load_scenario
from smors_drake.simulate import run

JUMP = "diagrams/jump.yaml"
DOCUMENTED_KEYS = (
    "peak_position_error_m", "peak_attitude_error_deg", "peak_position_error_m_contact",
    "peak_attitude_error_deg_contact", "peak_position_error_m_flight", "peak_attitude_error_deg_flight",
    "contact_intervals_s", "first_touch_order", "propeller_energy_J", "realtime_factor", "plant_kind",
    "integration_step_s", "scenario", "scenario_definition", "parameter_hash",
)
ON_MULTIBODY = [a for o in MULTIBODY_PLANT for a in ("--set", o)]  # the main job on the MultibodyPlant


def test_ball_apex_period_and_energy_match_closed_forms():
    ball = DeformableBall(BouncingBallConfig())
    dt = 1e-5
    t = np.arange(0.0, 4.0, dt)
    z, zd, zdd, _ = ball.vertical(t)
    c = ball.c
    # apex: every flight returns to the release height (elastic ball)
    second_flight = (t > ball.fall_time() + ball.contact_duration()) & (t < ball.bounce_period() + ball.fall_time())
    assert z[second_flight].max() == pytest.approx(c.release_height_m, abs=1e-9)
    # period: successive touchdowns are one closed-form period apart
    starts = [a for a, _ in ball.contact_intervals(4.0, dt)]
    np.testing.assert_allclose(np.diff(starts), ball.bounce_period(), atol=2 * dt)
    assert starts[0] == pytest.approx(math.sqrt(2 * (c.release_height_m - c.ball_radius_m) / ball.g), abs=2 * dt)
    # energy: flight + elastic energy per mass is constant
    E = ball.energy_per_mass(z, zd)
    assert np.ptp(E) < 1e-9 * E.max()
    # the lowest point: static compression plus the dynamic amplitude
    assert c.ball_radius_m - z.min() == pytest.approx(ball.max_compression(), abs=1e-6)
    # velocity and acceleration are the derivatives of position
    np.testing.assert_allclose(np.gradient(z, dt)[10:-10], zd[10:-10], atol=1e-4)
    np.testing.assert_allclose(np.gradient(zd, dt)[10:-10][np.abs(np.diff(zdd))[10:-9] < 1e-3],
                               zdd[10:-10][np.abs(np.diff(zdd))[10:-9] < 1e-3], atol=1e-3)


def test_closed_form_matches_integrated_ball():
    ball = DeformableBall(BouncingBallConfig())
    t = np.linspace(0, 3, 3001)
    z_c, zd_c, _, _ = ball.vertical(t)
    z_i, zd_i, _, _ = ball._vertical_integrated(t)
    np.testing.assert_allclose(z_i, z_c, atol=1e-6)  # rtol 1e-10 integration, contact kinks
    np.testing.assert_allclose(zd_i, zd_c, atol=1e-4)


@pytest.mark.parametrize("gamma", [0.0, 0.3, 1.0])
def test_reference_attitude_is_a_proper_rotation_at_every_sample(gamma):
    ball = DeformableBall(BouncingBallConfig(gravity_fraction=gamma))
    pp = bouncing_ball_reference(ball, [0, 0, 0.38], 3.0, [0.16] * 3, sample_dt=0.01)
    for t in np.arange(0.0, 3.0, 0.01):
        R = pp.value(t)[REFERENCE.slice("R_d")].reshape(3, 3)
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-9)  # FOH between samples: ~1e-5, samples exact
        assert np.linalg.det(R) > 0
    for t in pp.get_segment_times():
        R = pp.value(t)[REFERENCE.slice("R_d")].reshape(3, 3)
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
        assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-12)
    if gamma == 0.0:
        vals = np.array([pp.value(t).ravel() for t in (0.0, 1.0, 2.0)])
        np.testing.assert_allclose(vals[:, REFERENCE.slice("p_d")][:, 2], 0.38)  # pure forward translation
        np.testing.assert_allclose(vals[:, REFERENCE.slice("R_d")], np.tile(np.eye(3).ravel(), (3, 1)), atol=1e-15)


def test_level_in_contact_attitude():
    """R_d proper everywhere, level in contact, the paper's above the band, w_d = d(pitch)/dt."""
    from smors_drake.control.references import attitude_from_velocity

    cfg = BouncingBallConfig(release_height_m=0.38, ball_radius_m=0.18, contact_frequency_radps=20.0,
                             attitude="velocity_level_in_contact", level_band_m=0.05)
    ball = DeformableBall(cfg)
    dt = 1e-4
    pp = bouncing_ball_reference(ball, [0, 0, 0.38], 2.0, [0.16] * 3, sample_dt=dt)
    t = pp.get_segment_times()
    X = np.array([pp.value(tk).ravel() for tk in t])
    z, zd, _, _ = ball.vertical(np.asarray(t))
    R = X[:, REFERENCE.slice("R_d")].reshape(-1, 3, 3)
    np.testing.assert_allclose(np.einsum("nji,njk->nik", R, R), np.tile(np.eye(3), (len(t), 1, 1)), atol=1e-12)
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-12)
    contact = z < cfg.ball_radius_m
    assert contact.any()
    np.testing.assert_allclose(R[contact], np.tile(np.eye(3), (contact.sum(), 1, 1)), atol=1e-15)
    high = z > cfg.ball_radius_m + cfg.level_band_m
    for k in np.flatnonzero(high)[::200]:
        np.testing.assert_allclose(R[k], attitude_from_velocity([cfg.forward_speed_mps, 0.0, zd[k]]), atol=1e-12)
    # the body rate and acceleration are the derivatives of the pitch (R_d = R_y(pitch)), also in the band
    pitch = np.arctan2(R[:, 0, 2], R[:, 0, 0])
    w_y, wdot_y = X[:, REFERENCE.slice("w_d")][:, 1], X[:, REFERENCE.slice("wdot_d")][:, 1]
    np.testing.assert_allclose(np.gradient(pitch, dt)[5:-5], w_y[5:-5], atol=2e-3)  # rad/s; peak ~5 rad/s
    # a central difference is good to the local change of the derivative: wdot is continuous but
    # steep where the pitch starts to return on leaving contact (~20 rad/s^2 within one sample)
    local = np.abs(np.roll(wdot_y, -1) - np.roll(wdot_y, 1))
    assert np.all((np.abs(np.gradient(w_y, dt) - wdot_y) <= 0.05 + local)[5:-5])


def test_transposed_attitude_is_the_transpose_and_its_rates_are_the_pitch_derivatives():
    """attitude: velocity_transposed is R_d^T of the paper's velocity-aligned R_d at every sample (a pitch
    by minus its angle, nose up while descending), proper, and its w_d and wdot_d are the time derivatives
    of its pitch (central differences), opposite to the velocity reading's."""
    cfg = dict(release_height_m=0.38, ball_radius_m=0.18, contact_frequency_radps=20.0, forward_speed_mps=2.5)
    dt = 1e-4
    runs = {}
    for attitude in ("velocity", "velocity_transposed"):
        ball = DeformableBall(BouncingBallConfig(attitude=attitude, **cfg))
        pp = bouncing_ball_reference(ball, [0, 0, 0.38], 2.0, [0.16] * 3, sample_dt=dt)
        runs[attitude] = np.array([pp.value(tk).ravel() for tk in pp.get_segment_times()])
    R = runs["velocity"][:, REFERENCE.slice("R_d")].reshape(-1, 3, 3)
    Rt = runs["velocity_transposed"][:, REFERENCE.slice("R_d")].reshape(-1, 3, 3)
    np.testing.assert_array_equal(Rt, np.transpose(R, (0, 2, 1)))
    np.testing.assert_allclose(np.linalg.det(Rt), 1.0, atol=1e-12)
    pitch = np.arctan2(Rt[:, 0, 2], Rt[:, 0, 0])  # R_y(pitch)
    _, zd, _, _ = DeformableBall(BouncingBallConfig(**cfg)).vertical(np.arange(len(pitch)) * dt)
    np.testing.assert_allclose(pitch, np.arctan2(zd, 2.5), atol=1e-12)  # nose up (pitch > 0) while descending
    X = runs["velocity_transposed"]
    w_y, wdot_y = X[:, REFERENCE.slice("w_d")][:, 1], X[:, REFERENCE.slice("wdot_d")][:, 1]
    assert np.abs(w_y).max() > 5.0  # rad/s: the landings' pitch swing, so the comparison means something
    # a central difference is good to the local change of the derivative: the rate is continuous, with a
    # kink where the ball leaves the ground (z''' jumps), which costs the difference up to 2.2e-3 rad/s there
    local_w = np.abs(np.roll(w_y, -1) - np.roll(w_y, 1))
    assert np.all((np.abs(np.gradient(pitch, dt) - w_y) <= 1e-3 + local_w)[5:-5])
    local = np.abs(np.roll(wdot_y, -1) - np.roll(wdot_y, 1))  # as for the level-in-contact attitude
    assert np.all((np.abs(np.gradient(w_y, dt) - wdot_y) <= 0.05 + local)[5:-5])
    np.testing.assert_array_equal(w_y, -runs["velocity"][:, REFERENCE.slice("w_d")][:, 1])
    np.testing.assert_array_equal(X[:, REFERENCE.slice("w_d")][:, [0, 2]], 0.0)  # a pitch only


@pytest.mark.slow  # a full 4 s jump, and the main job's
def test_the_transposed_attitude_lands_on_the_back_arms_first(jump_run):
    """The paper reports the two back arms touching first. With the transposed reading of its R_d the back
    arms (3, 5) touch before the front arm (1) at every landing of the main job; with the velocity reading
    (the main job itself) the front arm touches first at every one (both measured: five landings each)."""
    from smors_drake.evaluation.contact import contact_metrics

    result = run(load_scenario(JUMP, overrides=["reference.attitude=velocity_transposed"]))
    assert result.status == "ok", result.error
    transposed = contact_metrics(result)
    velocity = json.loads((jump_run / "metrics.json").read_text())
    orders = transposed["landing_touch_order"], velocity["landing_touch_order"]
    assert len(orders[0]) >= 4 and len(orders[1]) >= 4, orders
    assert all(set(order[:2]) == {3, 5} for order in orders[0]), orders
    assert all(order[0] == 1 for order in orders[1]), orders
    # the metric a study constrains (the heading is +x, so arm 1 is the front arm)
    assert transposed["back_arms_first_fraction"] == 1.0 and velocity["back_arms_first_fraction"] == 0.0


@pytest.fixture(scope="module")
def jump_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("jump") / "run"
    assert main(["simulate", JUMP, "--out", str(out)]) == 0
    return out


@pytest.fixture(scope="module")
def multibody_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("jump") / "multibody"
    assert main(["simulate", JUMP, "--out", str(out), *ON_MULTIBODY]) == 0
    return out


@pytest.mark.slow  # a full 4 s jump
@pytest.mark.parametrize("kind", ["reduced", "multibody"])
def test_default_jump_metrics(kind, request):
    run_dir = request.getfixturevalue("jump_run" if kind == "reduced" else "multibody_run")
    m = json.loads((run_dir / "metrics.json").read_text())
    for key in DOCUMENTED_KEYS:
        assert key in m, key
    assert m["status"] == "ok" and m["plant_kind"] == kind
    for key in DOCUMENTED_KEYS:
        if isinstance(m[key], float):
            assert np.isfinite(m[key]), key
    assert len(m["contact_intervals_s"]) >= 3  # it lands on every bounce
    assert sorted(m["first_touch_order"]) == [1, 3, 5]
    if kind == "multibody":
        assert m["pcc_residual_max_m"] < 1e-4  # measured 2.0e-5 m at the default 0.5 ms, 4.4e-4 m at 2 ms
        assert m["integration_step_s"] == 0.0005
    else:
        assert "pcc_residual_max_m" not in m  # no manifold to hold: nothing measured, nothing reported
        assert m["integration_step_s"] == 0.00025  # 0.5 ms in two substeps
    assert m["commands_outside_limits_fraction"] == 0.0  # bounded allocation
    assert 0.0 < m["peak_position_error_m_contact"] < 1.0 and m["peak_attitude_error_deg"] < 45


@pytest.mark.slow  # a full 4 s jump
def test_jump_outputs_exist_and_report_is_offline(jump_run):
    for name in ("jump.png", "jump.svg", "replay.html", "report.html", "log.npz", "run.log", "diagram.dot"):
        assert (jump_run / name).stat().st_size > 0, name
    assert not (jump_run / "log.csv").exists()  # on request only (--csv)
    report = (jump_run / "report.html").read_text()
    assert "http:" not in report and "https:" not in report and 'src="//' not in report
    assert "paper" in report and "replay.html" in report
    replay = (jump_run / "replay.html").read_text()
    assert "<script" in replay and 'src="http' not in replay


def test_csv_log_on_request(tmp_path):
    """--csv adds log.csv: the logged time, plant state and signals of log.npz, with names and units."""
    out = tmp_path / "run"
    assert main(["simulate", JUMP, "--out", str(out), "--duration", "0.02", "--csv"]) == 0
    header = (out / "log.csv").open().readline()
    assert header.startswith("time [s],hub_floating_qw [1]") and "thrust[0] [N]" in header
    rows = np.loadtxt(out / "log.csv", delimiter=",", skiprows=1)
    logged = np.load(out / "log.npz")
    # written with 9 significant digits
    np.testing.assert_allclose(rows[:, 0], logged["time_s"], rtol=1e-8, atol=0)
    np.testing.assert_allclose(rows[:, 1 : 1 + logged["state"].shape[1]], logged["state"], rtol=1e-8, atol=0)


@pytest.mark.slow  # a full 4 s jump
def test_report_command_rewrites_report(jump_run):
    (jump_run / "report.html").unlink()
    assert main(["report", str(jump_run)]) == 0
    assert (jump_run / "report.html").stat().st_size > 0
    assert main(["report", str(jump_run / "nothing")]) == 2


@pytest.mark.parametrize("h", [0.0005, 0.001, 0.002])
@pytest.mark.parametrize("plant", [(), MULTIBODY_PLANT], ids=["reduced", "multibody"])
def test_contact_is_stable_for_step_sizes(h, plant):
    """Through the first landing (0.8 s) at each step: no solver failure, no energy blow-up."""
    loaded = load_scenario(JUMP, duration_s=0.8, time_step_s=h, overrides=list(plant))
    r = run(loaded)
    assert r.status == "ok", r.error
    v = r.states[:, r.built.handles.plant.num_positions():]
    fv = r.built.handles.floating_joint.velocity_start()
    assert np.abs(v[:, fv + 3 : fv + 6]).max() < 5.0  # hub speed stays near the 2.5 m/s forward speed
    from smors_drake.evaluation.contact import contact_masks

    assert contact_masks(r).any()  # it did land


def test_replay_draws_the_arcs():
    """The replay's bead chain of each segment ends where eq. armKinematics puts the segment end."""
    from smors_drake import pcc
    from smors_drake.reports.replay import arc_points

    for q in (0.0, 1e-7, 0.5, -1.2, 2.5):
        P = arc_points(q, 0.15)
        T = pcc.segment_transform(q, 0.15)
        np.testing.assert_allclose(P[-1], [T[0, 2], 0.0, -T[1, 2]], atol=1e-15)
        np.testing.assert_allclose(P[0], 0.0, atol=0)
        # equally spaced along the arc: consecutive chords are equal
        steps = np.linalg.norm(np.diff(P, axis=0), axis=1)
        np.testing.assert_allclose(steps, steps[0], rtol=1e-12)


@pytest.mark.slow  # full 4 s jumps at h and h/4
def test_default_jump_meets_the_convergence_rule(jump_run):
    """The main job's default step (0.5 ms in two substeps on the reduced plant) passes the convergence
    rule against h/4 = 0.125 ms (two substeps): peak and RMS position and attitude errors and the speed
    lost per landing within 5%, energy within 2%, the same landings (measured 1.1, 0.2, 2.9, 4.9, 2.6 and
    0.7%). Without the substeps it does not (peak position error 24% off). The default run is the CLI's
    (its log.npz)."""
    default = load_scenario(JUMP)
    plant = default.scenario.plant
    assert (plant.kind.name, plant.time_step_s, plant.kind.substeps) == ("reduced", 0.0005, 2)
    _passes_the_convergence_rule(default, jump_run)


def _passes_the_convergence_rule(loaded, run_dir):
    """The run in ``run_dir`` (``loaded`` at its step) against ``loaded`` at a quarter of the step."""
    from smors_drake.evaluation.convergence import metrics_from
    from smors_drake.jobs.convergence import against_quarter_step

    log = np.load(run_dir / "log.npz")
    series = {k[len("step_"):]: log[k] for k in log.files if k.startswith("step_")}
    coarse = metrics_from(json.loads((run_dir / "metrics.json").read_text()), series)
    coarse, fine, failed = against_quarter_step(loaded, coarse)
    assert coarse["landings"] >= 3
    assert not failed, (failed, coarse, fine)


@pytest.mark.slow  # full 4 s jumps at h and h/4
def test_multibody_plant_meets_the_convergence_rule_at_the_same_step(multibody_run):
    """The MultibodyPlant passes the rule at 0.5 ms too (measured 1.6, 0.1, 4.0, 3.2, 2.9 and 0.2% against
    0.125 ms); at the paper's 2 ms its peak position error is 24% low."""
    loaded = load_scenario(JUMP, overrides=list(MULTIBODY_PLANT))
    assert loaded.time_step_s == 0.0005
    _passes_the_convergence_rule(loaded, multibody_run)


@pytest.mark.slow  # a full 4 s jump
def test_the_main_job_on_both_plants_agrees(jump_run, multibody_run):
    """The main job on the reduced-coordinate plant (its default) and on the MultibodyPlant, at the same
    0.5 ms step: both ok, landing as often, and within a few percent (two implementations of the model:
    exact PCC dynamics with the spheres in closed form, and the augmented chain with Drake's meshed
    hydroelastic contact). Measured: peak position error 0.430 m against 0.408 (5.5%), peak attitude
    15.4 against 15.4 deg, energy 1063 against 1060 J."""
    multibody = json.loads((multibody_run / "metrics.json").read_text())
    reduced = json.loads((jump_run / "metrics.json").read_text())
    assert reduced["status"] == multibody["status"] == "ok"
    assert (reduced["plant_kind"], multibody["plant_kind"]) == ("reduced", "multibody")
    assert len(reduced["contact_intervals_s"]) == len(multibody["contact_intervals_s"])
    for key, tolerance in (("peak_position_error_m", 0.10), ("peak_attitude_error_deg", 0.05),
                           ("propeller_energy_J", 0.02)):
        assert abs(reduced[key] / multibody[key] - 1) < tolerance, (key, reduced[key], multibody[key])


# --- the identified paper design (issue #23): the paper's controller meets Fig. 3 ---------------------------

PAPER_DESIGN = "diagrams/jump_paper_design.yaml"


@pytest.fixture(scope="module")
def paper_design_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper_design") / "run"
    assert main(["simulate", PAPER_DESIGN, "--out", str(out)]) == 0
    return out


@pytest.mark.slow  # a full 4 s jump, and its run at h/4
def test_the_paper_design_meets_the_papers_fig3_and_is_converged(paper_design_run):
    """jump_paper_design.yaml: the paper's controller with R_d read transposed on the identified vehicle meets
    the issue's targets (overall peak |e_p| <= 0.10 m and e_R <= 9 deg, the two back arms before the front one
    at every landing, converged by the rule) and is held to its measured numbers within the rule's tolerances
    (0.0576 m, 7.30 deg, 2355 J; against h/4 they change by 0.1, 0.3 and 0.0%). Its peak attitude error
    occurs as a contact ends, as the paper says of its own ("occurring during contact")."""
    m = json.loads((paper_design_run / "metrics.json").read_text())
    assert m["status"] == "ok"
    assert m["peak_position_error_m"] <= 0.10 and m["peak_attitude_error_deg"] <= 9.0
    assert len(m["landing_back_arms_first"]) >= 4 and m["back_arms_first_fraction"] == 1.0
    assert m["paper_fig3_error_ratio"] <= 1.0  # the paper's own 0.09 m and 8 deg, with margin
    # the largest error comes at the end of a contact (7.295 deg in contact, 7.297 a step after take-off)
    assert m["peak_attitude_error_deg_contact"] >= 0.99 * m["peak_attitude_error_deg"]
    assert m["peak_position_error_m"] == pytest.approx(0.0576, rel=0.05)
    assert m["peak_attitude_error_deg"] == pytest.approx(7.30, rel=0.05)
    assert m["propeller_energy_J"] == pytest.approx(2355.0, rel=0.02)
    assert m["commands_outside_limits_fraction"] == 0.0
    _passes_the_convergence_rule(load_scenario(PAPER_DESIGN), paper_design_run)


@pytest.mark.slow  # the main job runs the paper design beside itself
def test_the_main_job_shows_the_paper_design_first(jump_run):
    """The main job's report opens with the paper design's run (compare_with), its numbers read from that run's
    own metrics, and says what it took (its thrust limit against the default vehicle's)."""
    m = json.loads((jump_run / "metrics.json").read_text())
    theirs = json.loads((jump_run / "compare/jump_paper_design/metrics.json").read_text())
    (row,) = m["comparisons"]
    assert row["peak_attitude_error_deg"] == theirs["peak_attitude_error_deg"] <= 9.0
    assert row["back_arms_first_fraction"] == 1.0 and m["back_arms_first_fraction"] == 0.0
    report = (jump_run / "report.html").read_text()
    assert report.index("Compared with") < report.index("Against the paper") < report.index("What it takes")
    assert f"{theirs['peak_position_error_m']:.3f} m and {theirs['peak_attitude_error_deg']:.1f} deg" in report
    assert f"{theirs['thrust_max_N']:.1f} N per rotor against this run's {m['thrust_max_N']:.1f} N" in report
