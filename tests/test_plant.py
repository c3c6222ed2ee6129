"""The augmented-chain plant: kinematics on the manifold, structure, inertia."""

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder

from smors_drake import pcc
from smors_drake.model.manifold import add_chord_reference
from smors_drake.model.plant import RIGID_ARMS, SOFT_ARMS, PlantSettings, build_plant
from smors_drake.model.reduced import ReducedState, augmented_positions

SPECIAL = [0.0, 1e-6, -1e-6]


@pytest.fixture(scope="module")
def discrete(params):
    builder = DiagramBuilder()
    handles = build_plant(builder, params)
    add_chord_reference(builder, handles)
    diagram = builder.Build()
    return handles, diagram


def test_structure(discrete, params):
    handles, _ = discrete
    plant = handles.plant
    assert plant.num_positions() == 31 and plant.num_velocities() == 30
    assert plant.num_actuators() == 6  # one chord PD actuator per segment
    assert plant.num_constraints() == 12  # two couplers per segment
    assert plant.time_step() == PlantSettings().time_step_s
    assert set(handles.propeller_frames) == set(range(1, 7))


def _arm_samples(rng):
    samples = [np.zeros(6), np.full(6, 1e-6), np.full(6, -1e-6), np.array([0, 1e-6, -1e-6, 0.5, -2.5, 2.5])]
    samples += [rng.uniform(-2.5, 2.5, 6) for _ in range(6)]
    return samples


def test_plant_kinematics_match_closed_form(discrete, params):
    """Joints at m(q): tip and propeller poses equal eq. armKinematics / endeffpos to 1e-12 m."""
    handles, _ = discrete
    plant = handles.plant
    ctx = plant.CreateDefaultContext()
    rng = np.random.default_rng(1)
    sa, r = params.soft_arm, params.rotor
    for q_arms in _arm_samples(rng):
        state = ReducedState([0.1, -0.2, 0.3], [1, 0, 0, 0], q_arms)
        plant.SetPositions(ctx, augmented_positions(handles, state))
        hub = handles.hub.body_frame()
        for k, i in enumerate(SOFT_ARMS):
            q1, q2 = q_arms[2 * k], q_arms[2 * k + 1]
            R_BP, p_BP, R_BE, p_BE = pcc.soft_arm_poses(
                i, q1, q2, sa.segment1.length_m, sa.segment2.length_m, sa.root_offset_m, r.tilt_rad
            )
            X_BP = handles.propeller_frames[i].CalcPose(ctx, hub)
            X_BE = handles.tip_frames[i].CalcPose(ctx, hub)
            np.testing.assert_allclose(X_BP.translation(), p_BP, atol=1e-12)
            np.testing.assert_allclose(X_BP.rotation().matrix(), R_BP, atol=1e-12)
            np.testing.assert_allclose(X_BE.translation(), p_BE, atol=1e-12)
            np.testing.assert_allclose(X_BE.rotation().matrix(), R_BE, atol=1e-12)
        for i in RIGID_ARMS:
            R_BP, p_BP = pcc.rigid_arm_pose(i, r.rigid_arm_length_m, r.tilt_rad)
            X_BP = handles.propeller_frames[i].CalcPose(ctx, hub)
            np.testing.assert_allclose(X_BP.translation(), p_BP, atol=1e-12)
            np.testing.assert_allclose(X_BP.rotation().matrix(), R_BP, atol=1e-12)


def test_total_mass_and_com(discrete, params):
    """Plant mass equals the parameter sum; at q = 0 the CoM lies on the hub axis (3-fold symmetry)."""
    handles, _ = discrete
    plant = handles.plant
    ctx = plant.CreateDefaultContext()
    plant.SetPositions(ctx, augmented_positions(handles, ReducedState([0, 0, 0], [1, 0, 0, 0], np.zeros(6))))
    assert plant.CalcTotalMass(ctx) == pytest.approx(params.total_mass_kg(), rel=1e-14)
    com = plant.CalcCenterOfMassPositionInWorld(ctx)
    np.testing.assert_allclose(com[:2], 0.0, atol=1e-15)


def test_default_state_is_on_manifold_at_rest(discrete, params):
    handles, _ = discrete
    ctx = handles.plant.CreateDefaultContext()
    q = handles.plant.GetPositions(ctx)
    for s in handles.segments:
        q0 = (params.segments[s.j - 1]).rest_curvature_rad
        np.testing.assert_allclose(q[s.q_indices], pcc.augmentation(q0, s.length_m), atol=1e-15)
