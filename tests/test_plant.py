"""The augmented-chain plant: kinematics on the manifold, structure, inertia."""

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder

from smors_drake import pcc
from smors_drake.model.manifold import add_chord_reference
from smors_drake.model.plant import PlantSettings, build_plant
from smors_drake.model.reduced import ReducedState, augmented_positions
from smors_drake.pcc import RIGID_ARMS, SOFT_ARMS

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


def _planar_arm(params, q1, q2):
    """Closed-form planar kinematics of one soft arm (root at the origin of its bending plane):
    [(mass, inertia about the bending axis, position (u, w), pitch angle)] of its massive bodies.

    Written out here independently of the plant and of ``pcc``: chord of a PCC segment of
    curvature q and length L is L sin(q/2)/(q/2) long, at angle q/2 to its start tangent.
    """
    sa, r = params.soft_arm, params.rotor
    rb = sa.beam_radius_m
    alpha = r.tilt_rad
    i_perp = r.mass_kg * (3 * r.body_radius_m**2 + r.body_height_m**2) / 12
    i_axial = r.mass_kg * r.body_radius_m**2 / 2
    # the rotor cylinder's axis is R_x(-alpha) e_z = (0, sin a, cos a) in its segment-end frame
    i_rotor = i_perp + (i_axial - i_perp) * np.sin(alpha) ** 2
    bodies, p, phi = [], np.zeros(2), 0.0
    for seg, q, end_mass, end_inertia in ((sa.segment1, q1, r.mass_kg, i_rotor),
                                          (sa.segment2, q2, sa.tip_mass_kg, 0.4 * sa.tip_mass_kg * sa.tip_radius_m**2)):
        L = seg.length_m
        chord = L * np.sin(q / 2) / (q / 2)
        direction = np.array([np.cos(phi + q / 2), np.sin(phi + q / 2)])
        i_mid = seg.mass_kg * (3 * rb**2 + L**2) / 12
        bodies.append((seg.mass_kg, i_mid, p + 0.5 * chord * direction, phi + q / 2))
        p, phi = p + chord * direction, phi + q
        bodies.append((end_mass, end_inertia, p.copy(), phi))
    return bodies


def test_arm_mass_matrix_against_a_hand_calculation(params):
    """The arm block of B_q equals sum m J^T J + I J_phi^T J_phi of the arm's planar bodies.

    The planar Jacobians come from central differences (step 1e-6: ~1e-10 relative) of the
    closed-form positions above, so 1e-7 relative is a deliberate bound; the rotor inertia
    taken about the segment-end axis instead of the tilted propeller axis is 5e-4 off.
    """
    from smors_drake.model.reduced import ReducedPccModel

    model = ReducedPccModel(params)
    rng = np.random.default_rng(4)
    eps = 1e-6
    for _ in range(5):
        q_arms = rng.uniform(0.2, 1.5, 6) * rng.choice([-1, 1], 6)
        model.set_state(ReducedState([0, 0, 0], [1, 0, 0, 0], q_arms))
        B = model.mass_matrix()
        for k in range(3):
            q = q_arms[2 * k: 2 * k + 2]
            hand = np.zeros((2, 2))
            for b in range(4):
                J_p, J_phi = np.zeros((2, 2)), np.zeros(2)
                for c in range(2):
                    dq = np.zeros(2)
                    dq[c] = eps
                    plus, minus = _planar_arm(params, *(q + dq))[b], _planar_arm(params, *(q - dq))[b]
                    J_p[:, c] = (plus[2] - minus[2]) / (2 * eps)
                    J_phi[c] = (plus[3] - minus[3]) / (2 * eps)
                m, inertia = _planar_arm(params, *q)[b][:2]
                hand += m * J_p.T @ J_p + inertia * np.outer(J_phi, J_phi)
            block = B[6 + 2 * k: 8 + 2 * k, 6 + 2 * k: 8 + 2 * k]
            np.testing.assert_allclose(block, hand, rtol=1e-7, atol=1e-7 * np.abs(hand).max())


def test_mass_placement_against_a_hand_sum(params):
    """Total mass from the file's numbers; the centre of mass height at the rest shape from the
    closed-form positions of the arms' point masses (hub and rigid rotors sit at z = 0)."""
    import yaml

    from smors_drake.params import DEFAULT_VEHICLE_FILE

    raw = yaml.safe_load(DEFAULT_VEHICLE_FILE.read_text())
    sa = raw["soft_arm"]
    mass = (raw["hub"]["mass_kg"] + 6 * raw["rotor"]["mass_kg"]
            + 3 * (sa["segment1"]["mass_kg"] + sa["segment2"]["mass_kg"] + sa["tip_mass_kg"]))
    builder = DiagramBuilder()
    handles = build_plant(builder, params)
    plant = handles.plant
    ctx = plant.CreateDefaultContext()
    assert plant.CalcTotalMass(ctx) == pytest.approx(mass, rel=1e-15)
    q_rest = (params.soft_arm.segment1.rest_curvature_rad, params.soft_arm.segment2.rest_curvature_rad)
    z_moment = sum(m * -pos[1] for m, _, pos, _ in _planar_arm(params, *q_rest))  # w is depth: z = -w
    com = plant.CalcCenterOfMassPositionInWorld(ctx)
    assert com[2] == pytest.approx(3 * z_moment / mass, rel=1e-12)
    np.testing.assert_allclose(com[:2], 0.0, atol=1e-15)
