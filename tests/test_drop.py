"""Drop of the passive plant onto the ground: manifold, contact, rest on three tips."""

import json

import numpy as np
import pytest

from smors_drake.cli import main
from smors_drake.evaluation.metrics import passive_metrics
from smors_drake.scenario import load_scenario
from smors_drake.simulate import run

DROP = "diagrams/drop.yaml"


@pytest.fixture(scope="module")
def drop_result():
    loaded = load_scenario(DROP)
    assert loaded.scenario.duration_s == 3.0 and loaded.time_step_s == 0.002
    return run(loaded)


def test_drop_stays_on_manifold_and_settles_on_tips(drop_result):
    r = drop_result
    assert r.status == "ok", r.error
    m = passive_metrics(r)
    assert m["sim_time_s"] == pytest.approx(3.0)
    assert m["pcc_residual_max_m"] <= 5e-4  # max |d - d*|, measured 2.1e-4
    assert m["coupler_residual_max_rad"] <= 1e-4  # max |theta_1 - theta_4|, measured 4.3e-5
    assert m["hub_height_range_last_0p5s_m"] <= 1e-3  # at rest
    # It really fell and landed: from 0.3 m to a stance held up by the arms.
    assert 0.05 < m["hub_height_final_m"] < 0.2


def test_drop_rests_on_exactly_the_three_tips(drop_result):
    r = drop_result
    built = r.built
    diagram = built.diagram
    ctx = diagram.CreateDefaultContext()
    plant = built.handles.plant
    pc = plant.GetMyMutableContextFromRoot(ctx)
    plant.SetPositionsAndVelocities(pc, r.states[-1])
    contacts = plant.get_contact_results_output_port().Eval(pc)
    inspector = built.handles.scene_graph.model_inspector()
    touching = set()
    for k in range(contacts.num_hydroelastic_contacts()):
        surface = contacts.hydroelastic_contact_info(k).contact_surface()
        names = {inspector.GetName(surface.id_M()), inspector.GetName(surface.id_N())}
        touching |= names - {"ground_collision"}
    assert contacts.num_point_pair_contacts() == 0
    assert touching == {"smors::tip1_collision", "smors::tip3_collision", "smors::tip5_collision"}


def test_drop_is_three_fold_symmetric(drop_result):
    """The default vehicle and drop are symmetric under 120 deg yaw: the arms stay alike."""
    from smors_drake.evaluation.metrics import segment_series

    q = segment_series(drop_result.built.handles, drop_result.states)["curvature"]
    np.testing.assert_allclose(q[:, [2, 4]], q[:, [0, 0]], atol=1e-6)
    np.testing.assert_allclose(q[:, [3, 5]], q[:, [1, 1]], atol=1e-6)


def test_rigid_arm_baseline_runs():
    loaded = load_scenario(DROP, duration_s=0.5)
    loaded.scenario.arm_model = "rigid"
    r = run(loaded)
    assert r.status == "ok"
    assert r.states.shape[1] == 13  # the floating hub alone


def test_cli_writes_run_directory_and_refuses_to_overwrite(tmp_path, capsys):
    out = tmp_path / "drop"
    assert main(["simulate", DROP, "--out", str(out), "--duration", "0.2"]) == 0
    for name in ("metrics.json", "log.npz", "run.log", "response.png", "report.html", "scenario.yaml"):
        assert (out / name).stat().st_size > 0, name
    metrics = json.loads((out / "metrics.json").read_text())
    for key in ("realtime_factor", "pcc_residual_max_m", "sim_time_s", "time_step_s"):
        assert np.isfinite(metrics[key]), key
    assert metrics["sim_time_s"] == pytest.approx(0.2)
    log = np.load(out / "log.npz")
    assert log["state"].shape == (len(log["time_s"]), 61)
    assert "hub_floating_z" in list(log["state_names"])
    assert "http" not in (out / "report.html").read_text()
    before = (out / "metrics.json").read_text()
    assert main(["simulate", DROP, "--out", str(out), "--duration", "0.1"]) == 2
    assert "--overwrite" in capsys.readouterr().err
    assert (out / "metrics.json").read_text() == before
    assert main(["simulate", DROP, "--out", str(out), "--duration", "0.1", "--overwrite"]) == 0


def test_every_scenario_file_smoke_runs(tmp_path):
    from pathlib import Path

    scenarios = sorted(Path("diagrams").glob("*.yaml"))  # sweeps and studies are in diagrams/studies/
    assert len(scenarios) >= 4
    for k, scenario in enumerate(scenarios):
        assert main(["simulate", str(scenario), "--out", str(tmp_path / str(k)), "--duration", "0.05"]) == 0


def test_optional_live_meshcat_builds_and_runs():
    loaded = load_scenario(DROP, duration_s=0.05)
    loaded.scenario.meshcat = True
    r = run(loaded)
    assert r.status == "ok"
    assert r.built.systems["meshcat"].web_url().startswith("http://localhost")


def test_a_plant_that_leaves_the_pcc_manifold_says_so():
    """Issue #27, 6: dropped from -2 rad on every segment the MultibodyPlant's chord residual reaches 15 mm
    (10% of the 150 mm segment; the baseline drop: 0.21 mm) and the run warns that it left the model; the
    baseline drop does not warn."""
    from smors_drake.evaluation.metrics import run_metrics
    from smors_drake.scenario import load_scenario
    from smors_drake.simulate import run

    def warnings(overrides):
        m = run_metrics(run(load_scenario("diagrams/drop.yaml", duration_s=1.0, overrides=overrides)))
        return m["pcc_residual_max_m"], [w for w in m.get("warnings", []) if "left the PCC manifold" in w]

    residual, said = warnings(["initial.arm_curvature_rad=[-2, -2, -2, -2, -2, -2]"])
    assert residual > 0.0015 and len(said) == 1 and f"{1000 * residual:.1f} mm" in said[0]
    residual, said = warnings([])
    assert residual < 0.0015 and not said


@pytest.mark.parametrize("kind", ["!MultibodyChain {}", "!ReducedCoordinates {}"])
def test_a_strike_of_rotor_disc_1_alone_is_a_ground_strike(kind):
    """Issue #27, 11: the ground-strike judgement covers every rotor disc, the first too. The hub rolled 90 deg
    and pitched 65 deg puts rotor 1's disc lowest, 17 mm below any other part (from the kinematics, checked
    here); moving down at 1 m/s from 2 mm above the ground it strikes at 2 ms, with every tip 16 mm up."""
    import numpy as np

    from smors_drake.model.kinematics import clearances
    from smors_drake.params import load_vehicle
    from smors_drake.pcc import body_frame_points
    from smors_drake.scenario import load_scenario
    from smors_drake.simulate import run
    from smors_drake.so3 import rotation_from_rpy_deg

    params = load_vehicle()
    b = body_frame_points(params, np.asarray(params.per_segment("rest_curvature_rad"), float)[None, :])
    R, p = rotation_from_rpy_deg([90, 65, 0])[None], np.array([[0.0, 0.0, 1.0]])
    c = clearances(params, {"p_WB": p, "R_WB": R, "p_WP": p[:, None] + np.einsum("nij,nkj->nki", R, b["p_BP"]),
                            "z_WP": np.einsum("nij,nkj->nki", R, b["z_BP"]),
                            "p_WT": p[:, None] + np.einsum("nij,nkj->nki", R, b["p_BT"])})
    rotors = c["rotors"][0]
    others = min(c["hub"].min(), rotors[1:].min(), c["tips"][0].min())
    assert others - rotors[0] > 0.015  # rotor 1 alone is lowest
    z = float(1.0 - rotors[0] + 0.002)
    loaded = load_scenario("diagrams/drop.yaml", duration_s=0.01, overrides=[
        "initial.hub_rpy_deg=[90, 65, 0]", f"initial.hub_position_m=[0, 0, {z!r}]",
        "initial.hub_velocity_mps=[0, 0, -1]", f"plant.kind={kind}"])
    result = run(loaded)
    assert result.status == "ground_strike" and "rotor disc" in result.error, result.error
    assert result.failure_time_s == pytest.approx(0.002, abs=0.001)
    assert result.series["tip_clearance_m"].min() > 0.01
