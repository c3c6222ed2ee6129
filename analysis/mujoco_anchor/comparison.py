"""The runs compared: the free oscillation (MuJoCo, the Drake plant, the continuous reduced model), the drop
of ``diagrams/drop.yaml`` with the contact calibrated, the static sag, and the mass-matrix check."""

import dataclasses
from pathlib import Path

import numpy as np

from smors_drake import pcc

from .drake import drake_context, drake_passive_diagram, undamped
from .model import (
    ContactChoice,
    MujocoSmors,
    fit_contact_impedance,
    hydroelastic_static_compression,
    mujoco,
    mujoco_contact_shape,
    mujoco_impedance,
)

DROP = Path(__file__).resolve().parents[2] / "diagrams" / "drop.yaml"
FREE_OSCILLATION_S = 1.0  # s, the brief's window: ~5 periods of the slowest arm mode
FREE_KICK_RAD = 0.2  # rad, added to the rest curvature of segment 1 of every soft arm
SETTLE_WINDOW_S = 0.5  # s, the settled hub height is the mean over the last 0.5 s of the drop


def free_initial(params) -> np.ndarray:
    q = np.array(params.per_segment("rest_curvature_rad"))
    q[0::2] += FREE_KICK_RAD
    return q


def mujoco_free(params, h, damped, T):
    """(times, curvatures (N, 6), theta_1 range, max residuals) of the free oscillation in MuJoCo."""
    ms = MujocoSmors(params, h, gravity=0.0, ground=False, damped=damped)
    ms.set_state(free_initial(params), (0.0, 0.0, 0.0))
    n = round(T / h)
    q, th, res = [ms.curvatures().copy()], [], [ms.residuals()]
    for _ in range(n):
        mujoco.mj_step(ms.model, ms.data)
        q.append(ms.curvatures().copy())
        th.append(ms.data.qpos[ms.seg_qadr[:, 0]].copy())
        res.append(ms.residuals())
    return h * np.arange(n + 1), np.array(q), np.array(th), np.array(res).max(axis=0)


def drake_free(params, h, damped, T):
    """(times, curvatures (N, 6)) of the free oscillation of the Drake plant."""
    from pydrake.systems.analysis import Simulator

    from smors_drake.model.kinematics import curvatures

    p = params if damped else undamped(params)
    diagram, handles, logger = drake_passive_diagram(p, h, 0.0, False, log=True)
    ctx = drake_context(diagram, handles, free_initial(params), (0.0, 0.0, 0.0))
    sim = Simulator(diagram, ctx)
    sim.AdvanceTo(T)
    log = logger.FindLog(ctx)
    return log.sample_times(), curvatures(handles, log.data().T)


def reduced_free(params, damped, t_eval):
    """Curvatures (N, 6) of the continuous reduced PCC model (DOP853, rtol 1e-10) at t_eval."""
    from scipy.integrate import solve_ivp

    from smors_drake.model.reduced import ReducedPccModel, ReducedState, configuration_rate

    model = ReducedPccModel(params if damped else undamped(params), gravity_mps2=0.0)

    def rhs(t, x):
        st = ReducedState(x[0:3], x[3:7], x[7:13], x[13:25])
        model.set_state(st)
        dp, dquat, dq = configuration_rate(st)
        return np.concatenate([dp, dquat, dq, model.forward_dynamics()])

    x0 = np.concatenate([np.zeros(3), [1.0, 0, 0, 0], free_initial(params), np.zeros(12)])
    sol = solve_ivp(rhs, (0.0, t_eval[-1]), x0, method="DOP853", rtol=1e-10, atol=1e-12, t_eval=t_eval)
    return sol.y[7:13].T


def modal_frequencies(params) -> np.ndarray:
    """Distinct undamped frequencies [Hz] of the reduced model linearised at rest (no gravity, hub free)."""
    import scipy.linalg

    from smors_drake.model.reduced import ReducedPccModel, ReducedState

    model = ReducedPccModel(params, gravity_mps2=0.0)
    model.set_state(ReducedState(np.zeros(3), [1.0, 0, 0, 0], params.per_segment("rest_curvature_rad")))
    M = model.mass_matrix()
    K = np.zeros((12, 12))
    K[6:, 6:] = np.diag(model.stiffness)
    w2 = scipy.linalg.eigh(K, M, eigvals_only=True)
    f = np.sqrt(np.clip(w2[w2 > 1e-6], 0, None)) / (2 * np.pi)
    return np.unique(np.round(f, 3))


def dominant_frequency(t, y) -> float:
    """Frequency [Hz] of the largest spectral peak of y(t) (mean removed, Hann window, 32x zero padding,
    parabolic interpolation of the log magnitude)."""
    y = (y - y.mean()) * np.hanning(len(y))
    dt = t[1] - t[0]
    n = 32 * len(y)
    spec = np.abs(np.fft.rfft(y, n))
    k = int(np.argmax(spec[1:])) + 1
    a, b, c = np.log(spec[k - 1:k + 2] + 1e-300)
    shift = 0.5 * (a - c) / (a - 2 * b + c)
    return (k + shift) / (n * dt)


# ----------------------------------------------------------------------------- 3. drop
def drake_drop(duration, h=0.002):
    """Series of the Drake drop of ``diagrams/drop.yaml`` (smors_drake.simulate.run) at every step: time,
    hub z, tip clearances (N, 3) [m], ground force z [N], the settled horizontal tip distance from the hub
    axis [m] (mean over the last SETTLE_WINDOW_S), the SimResult."""
    from smors_drake.scenario import load_scenario
    from smors_drake.simulate import run

    result = run(load_scenario(DROP, duration_s=duration, time_step_s=h))
    from smors_drake.model.kinematics import world_points

    s = result.series
    points = world_points(result.built.handles, result.states)  # the written logs (every log_period_s)
    late = result.times >= result.times[-1] - SETTLE_WINDOW_S
    radius = np.linalg.norm(points["p_WT"][late, :, :2] - points["p_WB"][late, None, :2], axis=2)
    return s["time_s"], s["hub_position_m"][:, 2], s["tip_clearance_m"], s["ground_force_N"][:, 2], \
        float(radius.mean()), result


def mujoco_drop(params, h, duration, contact, hub_position_m=(0.0, 0.0, 0.3)) -> dict:
    """The drop in MuJoCo: time, hub z, tip clearances (N, 3) [m], theta_1 (N, 6) [rad], ground force z
    (N,) [N], horizontal tip distances from the hub axis (N, 3) [m], names of the non-tip geometries that
    touched, max manifold residuals (rad, m)."""
    ms = MujocoSmors(params, h, contact=contact)
    ms.set_state(params.per_segment("rest_curvature_rad"), hub_position_m)
    m, d = ms.model, ms.data
    n = round(duration / h)
    R = params.soft_arm.tip_radius_m
    z, tips, th, res, fz, rad, other = [], [], [], [], [], [], set()
    f6 = np.zeros(6)
    for k in range(n + 1):
        # mj_step1: kinematics and contacts of the current state (after a plain mj_step, xpos and the contacts
        # are those of the state before the integration: one step stale); mj_step2: forces and the Euler step.
        mujoco.mj_step1(m, d)
        z.append(d.xpos[ms.hub_body, 2])
        tips.append(d.xpos[ms.tip_bodies, 2] - R)
        rad.append(np.linalg.norm(d.xpos[ms.tip_bodies, :2] - d.xpos[ms.hub_body, :2], axis=1))
        th.append(d.qpos[ms.seg_qadr[:, 0]].copy())
        res.append(ms.residuals())
        for c in range(d.ncon):
            con = d.contact[c]
            if con.geom2 not in ms.tip_geoms and con.geom1 not in ms.tip_geoms and con.dist < 0:
                other.add(m.geom(con.geom2).name)
        if k == n:
            mujoco.mj_forward(m, d)  # the forces of the last state, without stepping past it
        else:
            mujoco.mj_step2(m, d)
        total = 0.0
        for c in range(d.ncon):
            mujoco.mj_contactForce(m, d, c, f6)
            total += abs(d.contact[c].frame.reshape(3, 3).T @ f6[:3])[2]
        fz.append(total)
    return {"t": h * np.arange(n + 1), "z": np.array(z), "tips": np.array(tips), "theta": np.array(th),
            "force_z": np.array(fz), "tip_radius": np.array(rad), "other": sorted(other),
            "residuals": np.array(res).max(axis=0)}


def calibrate_contact(params, h, iterations=4) -> tuple[ContactChoice, float, float]:
    """The ContactChoice (its docstring) whose static tip compression in MuJoCo (mean over the last 0.5 s of
    a 2.5 s drop) is the hydroelastic delta*: at the rest shape K shape(delta) = const, so K is rescaled
    by shape(delta_measured) / shape(delta*). Returns (choice, delta reached [m], solimp shape error [-])."""
    target = hydroelastic_static_compression(params)
    solimp, shape_error = fit_contact_impedance(params)
    c = params.contact.hunt_crossley_dissipation_s_per_m
    ratio = c * float(mujoco_impedance(solimp, target)) * target / solimp[1]  # B / K [s]
    choice = ContactChoice(solimp=solimp, stiffness=1e4, damping=1e4 * ratio)
    delta = float("nan")
    for k in range(iterations + 1):
        run = mujoco_drop(params, h, 2.5, choice)
        delta = float(-run["tips"][run["t"] > 2.0].mean())
        if k < iterations:
            K = choice.stiffness * float(mujoco_contact_shape(solimp, delta) / mujoco_contact_shape(solimp, target))
            choice = dataclasses.replace(choice, stiffness=K, damping=K * ratio)
    return choice, delta, shape_error


def drop_metrics(t, z, tips, force_z) -> dict:
    """First touch [s] (a tip pad reaches the ground), peak tip compression [mm], peak ground force [N],
    min hub height [m] and its time, settled hub height [m] and tip compression [mm] (means over the last
    SETTLE_WINDOW_S) and the hub's height span there [mm]."""
    low = tips.min(axis=1)
    touch = np.flatnonzero(low < 0.0)
    late = t >= t[-1] - SETTLE_WINDOW_S
    k = int(np.argmin(z))
    return {"first touch [s]": float(t[touch[0]]) if len(touch) else float("nan"),
            "peak tip compression [mm]": float(-low.min()) * 1e3,
            "peak ground force z [N]": float(force_z.max()),
            "min hub height [m]": float(z[k]), "time of min hub height [s]": float(t[k]),
            "settled hub height [m]": float(z[late].mean()),
            "settled tip compression [mm]": float(-tips[late].mean()) * 1e3,
            "hub z span, last 0.5 s [mm]": float(np.ptp(z[late])) * 1e3}


def mujoco_static_sag(params, h=0.002, T=4.0) -> np.ndarray:
    """Curvatures (6) [rad] at which the arms come to rest under gravity in MuJoCo, hub welded upright, no
    ground: T = 4 s at h = 2 ms with the vehicle's damping (the slowest arm mode, ~8 Hz at ~10% of critical,
    decays by e^-20) from the rest shape."""
    ms = MujocoSmors(params, h, ground=False, free_hub=False)
    ms.set_state(params.per_segment("rest_curvature_rad"))
    mujoco.mj_step(ms.model, ms.data, nstep=round(T / h))
    return ms.curvatures()


def reduced_static_sag(params) -> np.ndarray:
    """Curvatures (6) [rad] of the reduced model's static equilibrium under gravity with the hub held upright:
    the arm rows of g_q(q) + K (q - q0) = 0 (the hub rows are the holding reaction)."""
    from scipy.optimize import fsolve

    from smors_drake.model.reduced import ReducedPccModel, ReducedState

    model = ReducedPccModel(params)

    def arm_forces(q):
        model.set_state(ReducedState(np.zeros(3), [1.0, 0, 0, 0], q))
        return (model.gravity() + model.elastic())[6:]

    return fsolve(arm_forces, np.array(params.per_segment("rest_curvature_rad")))  # xtol 1.5e-8 relative


def mode_amplitude(t, y, f, t0, t1) -> float:
    """Amplitude of the f [Hz] sinusoid in y over [t0, t1) [s] (least squares, mean removed)."""
    sel = (t >= t0) & (t < t1)
    X = np.column_stack([np.cos(2 * np.pi * f * t[sel]), np.sin(2 * np.pi * f * t[sel]), np.ones(sel.sum())])
    c = np.linalg.lstsq(X, y[sel], rcond=None)[0]
    return float(np.hypot(c[0], c[1]))


# ----------------------------------------------------------------------------- model check
def mass_matrix_check(params) -> tuple[float, float, float]:
    """(MuJoCo total mass, Drake total mass [kg], max |M_mj - M_drake| / max |M|) at the rest shape,
    hub upright: the 30 x 30 mass matrices in the same joint order (MuJoCo's free joint [v_W, w_B],
    Drake's [w_W, v_W], equal at identity orientation)."""
    from pydrake.multibody.plant import MultibodyPlant

    from smors_drake.model.plant import add_smors, finalize
    from smors_drake.model.reduced import ReducedState, augmented_positions

    ms = MujocoSmors(params, 0.002, ground=False)
    q_rest = params.per_segment("rest_curvature_rad")
    ms.set_state(q_rest)
    theta = 0.5 * np.asarray(q_rest)
    exact = 0.5 * ms.lengths * pcc.sinc(theta)
    ms.data.qpos[ms.seg_qadr] = np.column_stack([theta, exact, exact, theta])  # the exact chord, as Drake
    mujoco.mj_forward(ms.model, ms.data)
    M_mj = np.zeros((ms.model.nv, ms.model.nv))
    mujoco.mj_fullM(ms.model, ms.data, M_mj)
    plant = MultibodyPlant(0.0)
    handles = finalize(add_smors(plant, params, "pcc"))
    ctx = plant.CreateDefaultContext()
    plant.SetPositions(ctx, augmented_positions(handles, ReducedState([0, 0, 0.3], [1, 0, 0, 0], q_rest)))
    M_dr = plant.CalcMassMatrix(ctx)
    fv = handles.floating_joint.velocity_start()
    order = np.zeros(ms.model.nv, int)  # Drake velocity index of each MuJoCo dof
    order[0:3] = fv + 3 + np.arange(3)
    order[3:6] = fv + np.arange(3)
    for s, dofs in zip(handles.segments, ms.seg_dofadr, strict=True):
        order[dofs] = s.v_indices
    diff = np.abs(M_mj - M_dr[np.ix_(order, order)]).max() / np.abs(M_dr).max()
    m_drake = sum(plant.get_body(b).default_mass() for b in plant.GetBodyIndices(handles.model_instance))
    return float(ms.model.body_subtreemass[ms.hub_body]), float(m_drake), float(diff)




def landing_damping(params, contact: ContactChoice, delta_landing: float) -> ContactChoice:
    """``contact`` with B raised so that MuJoCo's damping-to-stiffness ratio equals Hunt-Crossley's c at the
    landing's peak compression ``delta_landing`` [m] instead of at rest (the ratio goes as 1 / (d(delta) delta),
    ``ContactChoice``). Hunt-Crossley damping grows with the elastic force, MuJoCo's with d only."""
    ds = hydroelastic_static_compression(params)
    d = mujoco_impedance(contact.solimp, np.array([delta_landing, ds]))
    f = float(d[0] * delta_landing / (d[1] * ds))
    return dataclasses.replace(contact, damping=contact.damping * f)

