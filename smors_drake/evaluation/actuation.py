"""Full actuation of the body: the 6 x 6 wrench allocation over arm configurations, and the
forward-acceleration authority of a pitched vehicle."""

import numpy as np

from smors_drake.model.reduced import N_BODY, ReducedPccModel, ReducedState


def wrench_allocation(model: ReducedPccModel, q_arms) -> np.ndarray:
    """F (6 x 6): generalized body force [f_W (N); tau_B (N m)] per unit thrust of each rotor,
    at the hub pose identity, arms at ``q_arms`` (rows: the body rows of G(q))."""
    model.set_state(ReducedState(np.zeros(3), [1.0, 0, 0, 0], q_arms))
    return model.input_matrix()[:N_BODY, :6]


def actuation_grid(model: ReducedPccModel, q1_values, q2_values) -> dict:
    """Rank and 2-norm condition number of F on a grid, all three arms alike."""
    rank = np.zeros((len(q1_values), len(q2_values)), dtype=int)
    cond = np.zeros(rank.shape)
    for a, q1 in enumerate(q1_values):
        for b, q2 in enumerate(q2_values):
            F = wrench_allocation(model, [q1, q2] * 3)
            s = np.linalg.svd(F, compute_uv=False)
            rank[a, b] = int(np.sum(s > 1e-9 * s[0]))
            cond[a, b] = s[0] / s[-1] if s[-1] > 0 else np.inf
    return {"q1": np.asarray(q1_values), "q2": np.asarray(q2_values), "rank": rank, "condition_number": cond}


def singular_segment1_curvatures(model: ReducedPccModel, q_min=-3.0, q_max=3.0, n=601) -> list[float]:
    """Segment-1 curvatures (all arms alike) where det F = 0: full actuation is lost there.

    F depends on q_1 only (the soft-arm propellers sit at the end of segment 1);
    sign changes of det F on a grid are refined by Brent's method.
    """
    from scipy.optimize import brentq

    def det(q1):
        return np.linalg.det(wrench_allocation(model, [q1, 0.0] * 3))

    grid = np.linspace(q_min, q_max, n)
    d = np.array([det(q) for q in grid])
    roots = []
    for k in np.flatnonzero(np.sign(d[:-1]) != np.sign(d[1:])):
        roots.append(float(brentq(det, grid[k], grid[k + 1], xtol=1e-12)))
    return roots


def forward_acceleration_range(model: ReducedPccModel, q_arms, pitch_rad: float, a_z: float,
                               f_min: float, f_max: float) -> tuple[float, float]:
    """The forward accelerations a_x [m/s^2] the six thrusts can give the pitched body at rest.

    Quasi-static: hub pitched by ``pitch_rad`` about y (roll, yaw 0), arms held at ``q_arms``
    (the tendons take the arm rows), zero velocity and zero angular acceleration, world
    acceleration a = [a_x, 0, a_z]. The six body rows of the reduced dynamics then give the
    thrusts, G_b f = B_b[:, :3] a + g_b, linear in a_x: f = f_0 + a_x d. Returns the interval
    of a_x with f_min <= f <= f_max ((nan, nan) where none is feasible).
    """
    from pydrake.math import RollPitchYaw, RotationMatrix

    quat = RotationMatrix(RollPitchYaw(0.0, pitch_rad, 0.0)).ToQuaternion().wxyz()
    model.set_state(ReducedState(np.zeros(3), quat, q_arms))
    B, g, G = model.mass_matrix(), model.gravity(), model.input_matrix()
    Gb = G[:N_BODY, :6]
    f0 = np.linalg.solve(Gb, B[:N_BODY, 2] * a_z + g[:N_BODY])
    d = np.linalg.solve(Gb, B[:N_BODY, 0])
    lo, hi = -np.inf, np.inf
    for fk, dk in zip(f0, d, strict=True):
        if abs(dk) < 1e-15:
            if not (f_min <= fk <= f_max):
                return float("nan"), float("nan")
            continue
        a, b = (f_min - fk) / dk, (f_max - fk) / dk
        lo, hi = max(lo, min(a, b)), min(hi, max(a, b))
    return (float(lo), float(hi)) if lo <= hi else (float("nan"), float("nan"))


def landing_pitch_authority(loaded, model=None, trim=None) -> dict:
    """What the paper's velocity-aligned attitude asks of a jump scenario's vehicle.

    The pitch at touch-down and take-off is atan(impact speed / forward speed) of the
    scenario's ball; returns it, the forward accelerations [m/s^2] the thrusts can give the
    vehicle pitched nose-up by it in the ball's flight (``forward_acceleration_range``, arms
    at the hover trim), and the band of pitches in which the vehicle can hold its speed there.
    ``model``, ``trim``: the vehicle's reduced model and its hover trim at 1 m, if the caller has them.
    """
    from smors_drake.control.trajectories import DeformableBall
    from smors_drake.model.trim import solve_hover_trim

    params, g = loaded.params, loaded.scenario.plant.gravity_mps2
    ball = DeformableBall(loaded.scenario.reference, g)
    model = ReducedPccModel(params, gravity_mps2=g) if model is None else model
    trim = solve_hover_trim(params, [0.0, 0.0, 1.0], [1.0, 0.0, 0.0, 0.0], model=model) if trim is None else trim
    r = params.rotor
    pitch = float(np.arctan2(ball.impact_speed(), ball.c.forward_speed_mps))
    lo, hi = forward_acceleration_range(model, trim.state.q_arms, -pitch, -ball.g, r.thrust_min_N, r.thrust_max_N)
    pitches = np.radians(np.arange(-HOLD_PITCHES_DEG, HOLD_PITCHES_DEG + 0.01, 0.5))
    holds = []
    for p in pitches:
        a, b = forward_acceleration_range(model, trim.state.q_arms, p, -ball.g, r.thrust_min_N, r.thrust_max_N)
        holds.append(bool(np.isfinite(a) and a <= 0.0 <= b))
    band = np.degrees(pitches[np.array(holds)])
    return {"gravity_fraction": ball.c.gravity_fraction, "landing_pitch_deg": float(np.degrees(pitch)),
            # None: no thrusts within their limits balance the weight at that pitch (see the texts below)
            "takeoff_forward_acceleration_range_mps2": [lo, hi] if np.isfinite(lo) else None,
            "hold_speed_pitch_band_deg": [float(band.min()), float(band.max())] if len(band) else None}


HOLD_PITCHES_DEG = 40.0  # the pitches searched for the hold band: -40..40 deg in 0.5 deg steps


def acceleration_range_text(r) -> str:
    """``takeoff_forward_acceleration_range_mps2`` in words (a range, or why there is none)."""
    if r is None or not all(np.isfinite(r)):
        return ("no forward acceleration at all: within their limits the thrusts cannot even balance the weight "
                "at that pitch")
    return f"only forward accelerations in [{r[0]:.2f}, {r[1]:.2f}] m/s^2"


def hold_band_text(band) -> str:
    """``hold_speed_pitch_band_deg`` in words (a band, or why there is none)."""
    if band is None or not all(np.isfinite(band)):
        return f"for no pitch within +-{HOLD_PITCHES_DEG:.0f} deg"
    return f"for pitches within {band[0]:.1f}..{band[1]:.1f} deg"
