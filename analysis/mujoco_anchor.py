"""A second physics engine as an anchor: the augmented rigid chain of SMORS in MuJoCo.

The MuJoCo model is generated here (an MJCF string) from the same vehicle parameters as the
Drake plant (``smors_drake.params``, the packaged default vehicle) and has the same tree:

* hub: a free body (``freejoint``), its inertia the hub's plus the three rigid-arm rotors';
* each soft arm i = 1, 3, 5 and segment j = 1, 2: body ``mid`` (joints hinge theta_1 about y,
  then slide d_2 along the rotated chord x; the segment mass as a cylinder along the chord)
  and body ``end`` (joints slide d_3, then hinge theta_4; the rotor after segment 1, the tip
  pad after segment 2), as ``model.plant`` builds them;
* bodies are defined at the rest shape (joint refs theta_0 = q0/2, d_0 = (L/2) sinc(theta_0)): MuJoCo
  scales its constraints with inverse weights computed at qpos0, and at an all-zero qpos0 (a collapsed
  chain) it made the chord constraint 20% soft;
* the PCC manifold by joint equalities: theta_4 = theta_1 and d_3 = d_2 (polycoef 0 1 0 0 0)
  and the chord d_2 = (L/2) sinc(theta_1) as a quartic in theta_1 - theta_0 (MuJoCo's polycoef is a
  quartic about the refs; ``chord_polycoef``), stiff: impedance 0.9999 and a time constant of two steps;
* bending springs 2k on each hinge at springref q0/2 and damping 2d on each, which on the
  manifold is exactly k (q - q0) and d qdot per segment (as in the Drake plant); Euler with its
  implicit damping off (``eulerdamp``, see ``build_mjcf``);
* contact: tip spheres (and hub, rotor discs) against a ground plane, MuJoCo soft contact with a
  direct stiffness-damping solref and a depth-dependent impedance fitted to the hydroelastic tip pad
  (``ContactChoice``), friction 0.8 on elliptic cones.

One run prints side by side: the cost of a step (MuJoCo at 2 ms and 0.25 ms against the Drake
soft plant and Drake's reduced-coordinate plant), a free oscillation (no gravity, no ground, hub
free in space) against the Drake plant and the continuous reduced PCC model, and the passive drop
of ``diagrams/drop.yaml``.
Nothing is asserted here (``tests/test_mujoco_anchor.py`` checks the model).

    python analysis/mujoco_anchor.py [--duration 3.0] [--repeats 5]

Needs MuJoCo: ``pip install 'smors-drake[bench]'``.
"""

import argparse
import dataclasses
import statistics
import sys
import time
from pathlib import Path

import numpy as np

try:
    import mujoco
except ImportError:  # the script says so in one line (main); the test skips
    mujoco = None

from smors_drake import pcc
from smors_drake.params import STANDARD_GRAVITY_MPS2, VehicleParams, load_vehicle
from smors_drake.pcc import RIGID_ARMS, SOFT_ARMS

DROP = Path(__file__).resolve().parents[1] / "diagrams" / "drop.yaml"
STEPS_S = (0.002, 0.00025)  # s, the paper's 2 ms and a step 8x finer
# rad, half-curvature range theta_1 = q/2 of the chord fit: q in [-0.6, 1.8] rad covers the rest shapes
# (0.5, 0.8), the free oscillation (0.7 +- 0.2) and the landing (q_2 reaches ~1.1) with margin; the fit
# error is printed over the range the runs actually reach.
CHORD_FIT_THETA_RAD = (-0.3, 0.9)
# -, impedance of the manifold equalities, MuJoCo's largest: 1 - d = 1e-4 of the constraint is soft
# (MuJoCo's regularisation R = (1 - d)/d A_hat); residuals are printed.
EQUALITY_IMPEDANCE = 0.9999
FREE_OSCILLATION_S = 1.0  # s, the brief's window: ~5 periods of the slowest arm mode
FREE_KICK_RAD = 0.2  # rad, added to the rest curvature of segment 1 of every soft arm
SETTLE_WINDOW_S = 0.5  # s, the settled hub height is the mean over the last 0.5 s of the drop


# ----------------------------------------------------------------------------- model
def chord_polycoef(L: float, theta0: float, fit=CHORD_FIT_THETA_RAD) -> np.ndarray:
    """MuJoCo polycoef [a0..a4] of the chord d_2 = (L/2) sinc(theta_1) [m] about the joints' reference
    (MuJoCo: d_2 - d_0 = sum a_k (theta_1 - theta_0)^k, d_0 = (L/2) sinc(theta_0)): a quartic fitted by
    least squares on Chebyshev nodes of ``fit`` [rad] (close to the minimax quartic)."""
    lo, hi = fit
    theta = 0.5 * (lo + hi) + 0.5 * (hi - lo) * np.cos(np.pi * (np.arange(400) + 0.5) / 400)
    x = theta - theta0
    A = np.column_stack([x**k for k in range(5)])
    return np.linalg.lstsq(A, 0.5 * L * (pcc.sinc(theta) - pcc.sinc(theta0)), rcond=None)[0]


def chord_poly(coef, theta, theta0: float, L: float):
    """The MuJoCo chord d_2(theta_1) [m] of ``chord_polycoef``."""
    return 0.5 * L * pcc.sinc(theta0) + np.polyval(np.asarray(coef)[::-1], np.asarray(theta) - theta0)


def chord_poly_error(L: float, theta0: float, theta_lo: float, theta_hi: float) -> float:
    """max |poly(theta) - (L/2) sinc(theta)| [m] over [theta_lo, theta_hi] [rad]."""
    x = np.linspace(theta_lo, theta_hi, 2001)
    return float(np.abs(chord_poly(chord_polycoef(L, theta0), x, theta0, L) - 0.5 * L * pcc.sinc(x)).max())


def _cylinder_inertia(m, r, length, axis) -> np.ndarray:
    """Solid cylinder of mass m [kg], radius r and length [m] along unit ``axis``, about its centre [kg m^2]."""
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    aa = np.outer(a, a)
    return m * ((3 * r * r + length * length) / 12 * (np.eye(3) - aa) + 0.5 * r * r * aa)


def hub_inertia(params: VehicleParams):
    """(mass [kg], com in B [m], inertia about the com in B [kg m^2]) of the hub body: the hub and the
    three rigid-arm rotors (cylinders about their tilted propeller axes), as ``model.plant``'s hub."""
    r = params.rotor
    parts = [(params.hub.mass_kg, np.asarray(params.hub.com_offset_m, float), np.diag(params.hub.inertia_kgm2))]
    for i in RIGID_ARMS:
        R_BP, p_BP = pcc.rigid_arm_pose(i, r.rigid_arm_length_m, r.tilt_rad)
        parts.append((r.mass_kg, p_BP, _cylinder_inertia(r.mass_kg, r.body_radius_m, r.body_height_m, R_BP[:, 2])))
    m = sum(p[0] for p in parts)
    c = sum(p[0] * p[1] for p in parts) / m
    inertia = sum(I + mi * (np.dot(p - c, p - c) * np.eye(3) - np.outer(p - c, p - c)) for mi, p, I in parts)
    return m, c, inertia


def _v(x) -> str:
    return " ".join(f"{float(e):.17g}" for e in np.ravel(x))


def _quat(R) -> str:
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.asarray(R, float).ravel())
    return _v(q)


def _inertial(m, I, pos=(0.0, 0.0, 0.0)) -> str:
    full = [I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]]
    return f'<inertial pos="{_v(pos)}" mass="{m:.17g}" fullinertia="{_v(full)}"/>'


def hydroelastic_tip_force(params: VehicleParams, delta):
    """Normal force [N] of the compliant hydroelastic tip sphere (radius R, modulus E) pressed delta [m]
    into a rigid half-space: its pressure field E (1 - r/R) integrated over the flat contact disc,
    F = E [pi (R^2 - h^2) - 2 pi (R^3 - h^3) / (3 R)], h = R - delta (= E pi delta^2 to leading order).
    The continuous field; Drake uses it on a tessellation of the sphere (its mesh resolution)."""
    R, E = params.soft_arm.tip_radius_m, params.contact.tip_hydroelastic_modulus_Pa
    h = R - np.asarray(delta, float)
    return E * (np.pi * (R * R - h * h) - 2.0 * np.pi * (R**3 - h**3) / (3.0 * R))


def hydroelastic_static_compression(params: VehicleParams, gravity=STANDARD_GRAVITY_MPS2) -> float:
    """delta* [m] of a tip pad carrying a third of the vehicle's weight (``hydroelastic_tip_force``)."""
    from scipy.optimize import brentq

    W = params.total_mass_kg() * gravity
    return float(brentq(lambda x: hydroelastic_tip_force(params, x) - W / 3, 1e-9, params.soft_arm.tip_radius_m))


def mujoco_impedance(solimp, r):
    """MuJoCo's impedance d(r) of solimp = (dmin, dmax, width, midpoint, power) at violation r [m]."""
    dmin, dmax, width, mid, power = solimp
    x = np.clip(np.asarray(r, float) / width, 0.0, 1.0)
    y = np.where(x <= mid, x**power / mid ** (power - 1), 1.0 - (1.0 - x) ** power / (1.0 - mid) ** (power - 1))
    return dmin + y * (dmax - dmin)


def mujoco_contact_shape(solimp, r):
    """MuJoCo's static normal force at penetration r [m] up to a constant: with solref = (-K, -B) the
    reference acceleration is -B/dmax v - K/dmax^2 d r and the regulariser R = (1 - d)/d A_hat, so at rest
    f = aref / R = K / (dmax^2 A_hat) d^2 / (1 - d) r (A_hat: MuJoCo's inverse-mass estimate of the contact,
    computed once at qpos0, a constant)."""
    d = mujoco_impedance(solimp, r)
    return d * d / (1.0 - d) * np.asarray(r, float)


# m, the penetration range over which MuJoCo's force law is fitted to the hydroelastic one: from a
# quarter of the static 2 mm to beyond the ~6 mm a 2 m/s landing reaches (measured in Drake: 5.7 mm).
CONTACT_FIT_RANGE_M = (5e-4, 8e-3)


def fit_contact_impedance(params: VehicleParams) -> tuple[tuple, float]:
    """solimp whose force law ``mujoco_contact_shape`` has the shape (up to a constant: K) of the
    hydroelastic tip's over CONTACT_FIT_RANGE_M, least squares in log force; and the max relative error
    of that shape, both normalised at the static compression delta*. A constant impedance gives a linear
    spring, ~3x softer than the hydroelastic pad at a landing's 6 mm when matched at rest (measured:
    15.6 mm peak compression against Drake's 5.7 mm)."""
    from scipy.optimize import least_squares

    delta_star = hydroelastic_static_compression(params)
    r = np.linspace(*CONTACT_FIT_RANGE_M, 200)
    target = np.log(hydroelastic_tip_force(params, r) / hydroelastic_tip_force(params, delta_star))

    def residual(x):
        shape = mujoco_contact_shape(x, r) / mujoco_contact_shape(x, delta_star)
        return np.log(shape) - target

    best = None
    for x0 in ([0.3, 0.9, 0.02, 0.5, 2.0], [0.1, 0.95, 0.01, 0.3, 3.0], [0.05, 0.5, 0.05, 0.5, 1.5]):
        fit = least_squares(residual, x0, bounds=([1e-4, 0.05, 1e-3, 0.05, 1.0], [0.9, 0.9999, 0.1, 0.95, 6.0]))
        if best is None or fit.cost < best.cost:
            best = fit
    return tuple(float(v) for v in best.x), float(np.expm1(np.abs(residual(best.x)).max()))


@dataclasses.dataclass
class ContactChoice:
    """MuJoCo soft contact of the tip pads against the ground: solref = (-K, -B) (MuJoCo's direct
    stiffness and damping, mass-normalised) and a depth-dependent impedance solimp.

    * solimp (``fit_contact_impedance``): the shape of MuJoCo's force-penetration law is fitted to the
      hydroelastic pad's (F ~ E pi delta^2: stiffening with depth), so that the tips are as stiff as
      Drake's both at rest and at the landing;
    * K (``calibrate_contact``): the static compression of the tips under the vehicle's weight in MuJoCo
      equals the hydroelastic pad's delta* at W/3 (``hydroelastic_static_compression``); a priori
      numbers of the vehicle file only, nothing taken from the Drake runs;
    * B = K c d(delta*) delta* / dmax: MuJoCo's damping-to-stiffness force ratio at delta* equals
      Hunt-Crossley's, F = F_e (1 + c delta'), c = contact.hunt_crossley_dissipation_s_per_m.
    """

    solimp: tuple = (0.95, 0.95, 0.001, 0.5, 2.0)
    stiffness: float = 1.0e4  # 1/s^2 (MuJoCo's K, mass-normalised), calibrated
    damping: float = 1.0e2  # 1/s (MuJoCo's B)

    def solref_str(self, scale: float = 1.0) -> str:
        return _v([-scale * self.stiffness, -scale * self.damping])

    def solimp_str(self) -> str:
        return _v(self.solimp)


def build_mjcf(params: VehicleParams, h: float, gravity: float = STANDARD_GRAVITY_MPS2, ground: bool = True,
               damped: bool = True, free_hub: bool = True, contact: ContactChoice | None = None,
               hub_position_m=(0.0, 0.0, 0.3)) -> str:
    """The MJCF of one SMORS (module docstring) at step h [s], gravity [m/s^2] along -z, optional ground
    plane, bending damping on/off, hub free or welded at ``hub_position_m`` [m]."""
    contact = contact or ContactChoice()
    sa, r, c = params.soft_arm, params.rotor, params.contact
    m_hub, c_hub, I_hub = hub_inertia(params)
    eq_solref = _v([2.0 * h, 1.0])  # s, -: MuJoCo's smallest safe time constant, two steps; critical damping
    eq_solimp = _v([EQUALITY_IMPEDANCE, EQUALITY_IMPEDANCE, 0.001, 0.5, 2.0])
    rotor_I = _cylinder_inertia(r.mass_kg, r.body_radius_m, r.body_height_m,
                                pcc.rot_x(-r.tilt_rad)[:, 2])  # about its propeller axis R_x(-alpha) e_z
    tip_I = 0.4 * sa.tip_mass_kg * sa.tip_radius_m**2 * np.eye(3)
    disc = f'type="cylinder" size="{r.propeller_radius_m:.17g} {0.5 * r.disc_thickness_m:.17g}"'
    geoms, body, equalities = [], [], []
    body.append(f'<body name="hub" pos="{_v(hub_position_m)}">')
    if free_hub:
        body.append('<freejoint name="hub_free"/>')
    body.append(_inertial(m_hub, I_hub, c_hub))
    hub_size = _v([params.hub.radius_m, 0.5 * params.hub.height_m])
    body.append(f'<geom name="hub_collision" type="cylinder" size="{hub_size}"/>')
    geoms.append("hub_collision")
    for i in RIGID_ARMS:
        R_BP, p_BP = pcc.rigid_arm_pose(i, r.rigid_arm_length_m, r.tilt_rad)
        body.append(f'<geom name="rotor{i}_collision" {disc} pos="{_v(p_BP)}" quat="{_quat(R_BP)}"/>')
        geoms.append(f"rotor{i}_collision")
    for i in SOFT_ARMS:
        psi = pcc.arm_yaw(i)
        pos = pcc.rot_z(psi) @ np.array([sa.root_offset_m, 0.0, 0.0])
        opened = 0
        for j, seg in enumerate(params.segments, start=1):
            pre = f"arm{i}_seg{j}"
            k_rev = 2.0 * seg.bending_stiffness_Nm_per_rad
            d_rev = 2.0 * seg.bending_damping_Nms_per_rad if damped else 0.0
            spring = f'stiffness="{k_rev:.17g}" springref="{0.5 * seg.rest_curvature_rad:.17g}" damping="{d_rev:.17g}"'
            # Bodies are defined at the rest shape (joint refs theta_0 = q0/2, d_0 = (L/2) sinc(theta_0), so
            # MuJoCo's qpos0, where it computes the constraint scaling, is a real arm shape, not a collapsed chain).
            th0 = 0.5 * seg.rest_curvature_rad
            d0 = float(pcc.chord_half_length(th0, seg.length_m))
            R_mid = (pcc.rot_z(psi) if j == 1 else np.eye(3)) @ pcc.rot_y(th0)
            p_mid = (pos if j == 1 else np.zeros(3)) + R_mid @ np.array([d0, 0.0, 0.0])
            frame = f'pos="{_v(p_mid)}" quat="{_quat(R_mid)}"'
            I_mid = _cylinder_inertia(seg.mass_kg, sa.beam_radius_m, seg.length_m, [1.0, 0.0, 0.0])
            body.append(f'<body name="{pre}_mid" {frame}>')
            body.append(f'<joint name="{pre}_revolute1" type="hinge" pos="{-d0:.17g} 0 0" axis="0 1 0" '
                        f'ref="{th0:.17g}" {spring}/>')
            body.append(f'<joint name="{pre}_prismatic2" type="slide" axis="1 0 0" ref="{d0:.17g}"/>')
            body.append(_inertial(seg.mass_kg, I_mid))
            body.append(f'<body name="{pre}_end" pos="{d0:.17g} 0 0" quat="{_quat(pcc.rot_y(th0))}">')
            body.append(f'<joint name="{pre}_prismatic3" type="slide" axis="{_v(pcc.rot_y(th0).T[:, 0])}" '
                        f'ref="{d0:.17g}"/>')
            body.append(f'<joint name="{pre}_revolute4" type="hinge" axis="0 1 0" ref="{th0:.17g}" {spring}/>')
            if j == 1:
                body.append(_inertial(r.mass_kg, rotor_I))
                body.append(f'<geom name="rotor{i}_collision" {disc} quat="{_quat(pcc.rot_x(-r.tilt_rad))}"/>')
                geoms.append(f"rotor{i}_collision")
            else:
                body.append(_inertial(sa.tip_mass_kg, tip_I))
                body.append(f'<geom name="tip{i}_collision" type="sphere" size="{sa.tip_radius_m:.17g}"/>')
                geoms.append(f"tip{i}_collision")
            opened += 2
            poly = _v(chord_polycoef(seg.length_m, th0))
            for a, b, coef in ((f"{pre}_revolute4", f"{pre}_revolute1", "0 1 0 0 0"),
                               (f"{pre}_prismatic3", f"{pre}_prismatic2", "0 1 0 0 0"),
                               (f"{pre}_prismatic2", f"{pre}_revolute1", poly)):
                equalities.append(f'<joint joint1="{a}" joint2="{b}" polycoef="{coef}" solref="{eq_solref}" '
                                  f'solimp="{eq_solimp}"/>')
        body.extend(["</body>"] * opened)
    body.append("</body>")
    pairs = []
    if ground:
        mu = c.dynamic_friction
        for g in geoms:
            # hub and discs: 20x stiffer (E_body / E_tip = 20), the same damping time; they should never touch
            sr = contact.solref_str(1.0 if g.startswith("tip") else 20.0)
            pairs.append(f'<pair geom1="ground" geom2="{g}" condim="3" friction="{mu} {mu} 0.005 0.0001 0.0001" '
                         f'solref="{sr}" solimp="{contact.solimp_str()}"/>')
    ground_geom = '<geom name="ground" type="plane" size="0 0 1"/>' if ground else ""
    # eulerdamp off: Euler's implicit joint damping is applied after the constraint solve, (M + h D)^-1 M qacc,
    # which breaks the manifold equalities where h D exceeds the unconstrained chain's tiny inertias
    # (h 2d = 1.6e-4 N m s vs ~1e-5 kg m^2: measured coupler residuals of 0.13 rad at 2 ms, divergence at
    # 0.5 ms); explicit damping on the constrained arm is stable (modal inertia >> h D).
    nl = "\n    "
    return f"""<mujoco model="smors">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="{h:.17g}" gravity="0 0 {-gravity:.17g}" integrator="Euler" cone="elliptic" solver="Newton">
    <flag eulerdamp="disable"/>
  </option>
  <default><geom contype="0" conaffinity="0"/></default>
  <worldbody>
    {ground_geom}
    {nl.join(body)}
  </worldbody>
  <equality>
    {nl.join(equalities)}
  </equality>
  <contact>
    {nl.join(pairs)}
  </contact>
</mujoco>
"""


class MujocoSmors:
    """A compiled MuJoCo SMORS and the addresses of its joints (segment order of ``model.plant``)."""

    def __init__(self, params: VehicleParams, h: float, **kwargs):
        self.params = params
        self.xml = build_mjcf(params, h, **kwargs)
        self.model = mujoco.MjModel.from_xml_string(self.xml)
        self.data = mujoco.MjData(self.model)
        m = self.model
        self.seg_qadr = np.array([[m.jnt_qposadr[m.joint(f"arm{i}_seg{j}_{n}").id]
                                   for n in ("revolute1", "prismatic2", "prismatic3", "revolute4")]
                                  for i in SOFT_ARMS for j in (1, 2)])
        self.seg_dofadr = np.array([[m.jnt_dofadr[m.joint(f"arm{i}_seg{j}_{n}").id]
                                     for n in ("revolute1", "prismatic2", "prismatic3", "revolute4")]
                                    for i in SOFT_ARMS for j in (1, 2)])
        self.lengths = np.array([s.length_m for _ in SOFT_ARMS for s in params.segments])
        self.rest_theta = 0.5 * np.array(params.per_segment("rest_curvature_rad"))
        self.tip_bodies = [m.body(f"arm{i}_seg2_end").id for i in SOFT_ARMS]
        self.hub_body = m.body("hub").id
        self.tip_geoms = {m.geom(f"tip{i}_collision").id for i in SOFT_ARMS}

    def set_state(self, q_arms, hub_position_m=(0.0, 0.0, 0.3)) -> None:
        """At rest, on the MuJoCo manifold (its quartic chord) at curvatures q_arms (6) [rad]."""
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        if m.nq > 24:
            d.qpos[0:7] = [*hub_position_m, 1.0, 0.0, 0.0, 0.0]
        theta = 0.5 * np.asarray(q_arms, float)
        chord = np.array([chord_poly(chord_polycoef(L, t0), t, t0, L)
                          for L, t0, t in zip(self.lengths, self.rest_theta, theta, strict=True)])
        d.qpos[self.seg_qadr] = np.column_stack([theta, chord, chord, theta])
        mujoco.mj_forward(m, d)

    def curvatures(self) -> np.ndarray:
        return self.data.qpos[self.seg_qadr[:, 0]] + self.data.qpos[self.seg_qadr[:, 3]]

    def residuals(self) -> tuple[float, float]:
        """(max coupler |theta_1 - theta_4| [rad], max chord |d - (L/2) sinc(theta_1)| [m]) now."""
        q = self.data.qpos[self.seg_qadr]
        exact = 0.5 * self.lengths * pcc.sinc(q[:, 0])
        return (float(np.abs(q[:, 0] - q[:, 3]).max()),
                float(np.maximum(np.abs(q[:, 1] - exact), np.abs(q[:, 2] - exact)).max()))


# ----------------------------------------------------------------------------- Drake
def drake_passive_diagram(params: VehicleParams, h: float, gravity: float, ground: bool, log: bool):
    """The Drake soft plant, passive: plant + SceneGraph + the chord reference and reaction (no controller);
    optionally a state logger at every step. Returns (diagram, handles, logger)."""
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import LogVectorOutput

    from smors_drake.model.manifold import add_chord_reference, connect_generalized_forces
    from smors_drake.model.plant import PlantSettings, build_plant

    builder = DiagramBuilder()
    handles = build_plant(builder, params, settings=PlantSettings(time_step_s=h, gravity_mps2=gravity), ground=ground)
    connect_generalized_forces(builder, handles, [add_chord_reference(builder, handles).get_output_port()])
    logger = LogVectorOutput(handles.plant.get_state_output_port(), builder, publish_period=h) if log else None
    return builder.Build(), handles, logger


def drake_context(diagram, handles, q_arms, hub_position_m=(0.0, 0.0, 0.3)):
    """A context at rest on the PCC manifold at curvatures q_arms, hub upright at hub_position_m."""
    from smors_drake.model.reduced import ReducedState, augmented_positions

    ctx = diagram.CreateDefaultContext()
    pc = handles.plant.GetMyMutableContextFromRoot(ctx)
    handles.plant.SetPositions(pc, augmented_positions(handles, ReducedState(hub_position_m, [1, 0, 0, 0], q_arms)))
    return ctx


def undamped(params: VehicleParams) -> VehicleParams:
    """``params`` without bending damping."""
    sa = params.soft_arm
    segs = {f"segment{j}": dataclasses.replace(s, bending_damping_Nms_per_rad=0.0)
            for j, s in enumerate(params.segments, start=1)}
    return dataclasses.replace(params, soft_arm=dataclasses.replace(sa, **segs))


# ----------------------------------------------------------------------------- 1. speed
def time_mujoco(params, h, duration, repeats, contact) -> list[float]:
    """Microseconds per mj_step of the drop (hub at 0.3 m, rest shape), ``repeats`` times."""
    ms = MujocoSmors(params, h, contact=contact)
    n = round(duration / h)
    out = []
    for _ in range(repeats):
        ms.set_state(params.per_segment("rest_curvature_rad"))
        start = time.perf_counter()
        mujoco.mj_step(ms.model, ms.data, nstep=n)
        out.append((time.perf_counter() - start) / n * 1e6)
    return out


def time_drake(params, h, duration, repeats) -> list[float]:
    """Microseconds per step of the passive Drake soft plant on the same drop (no loggers)."""
    diagram, handles, _ = drake_passive_diagram(params, h, STANDARD_GRAVITY_MPS2, True, log=False)
    return _us_per_step(lambda: (diagram, drake_context(diagram, handles, params.per_segment("rest_curvature_rad"))),
                        h, duration, repeats)


def _us_per_step(make, h, duration, repeats) -> list[float]:
    """Microseconds per step of ``repeats`` simulations of ``duration`` at step h, each from a fresh
    (diagram, context) = ``make()``."""
    from pydrake.systems.analysis import Simulator

    n = round(duration / h)
    out = []
    for _ in range(repeats):
        diagram, ctx = make()
        sim = Simulator(diagram, ctx)
        sim.Initialize()
        start = time.perf_counter()
        sim.AdvanceTo(n * h)
        out.append((time.perf_counter() - start) / n * 1e6)
    return out


def time_reduced_plant(params, h, duration, repeats) -> list[float]:
    """Microseconds per step of Drake's reduced-coordinate plant (``plant.kind: reduced``) alone on the
    same drop (no loggers)."""
    from smors_drake.control.law import reduced_state_to_vector
    from smors_drake.model.plant import PlantSettings
    from smors_drake.model.reduced import ReducedState
    from smors_drake.model.reduced_plant import bare_reduced_plant

    x0 = reduced_state_to_vector(ReducedState([0.0, 0.0, 0.3], [1.0, 0.0, 0.0, 0.0],
                                              params.per_segment("rest_curvature_rad")))
    return _us_per_step(lambda: bare_reduced_plant(params, PlantSettings(time_step_s=h), x0)[:2], h, duration,
                        repeats)


# ----------------------------------------------------------------------------- 2. free oscillation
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


# ----------------------------------------------------------------------------- report
def _fast_cell(t, q, f) -> str:
    """Amplitude [mrad] of the f [Hz] mode in q_2 over the first and the last quarter of the free oscillation."""
    T = FREE_OSCILLATION_S
    early, late = mode_amplitude(t, q[:, 1], f, 0.0, 0.25 * T), mode_amplitude(t, q[:, 1], f, 0.75 * T, T)
    return f"{1e3 * early:.1f}/{1e3 * late:.1f}"


def _row(name, *cells, w=14):
    return f"  {name:<34}" + "".join(f"{c:>{w}}" for c in cells)


def landing_damping(params, contact: ContactChoice, delta_landing: float) -> ContactChoice:
    """``contact`` with B raised so that MuJoCo's damping-to-stiffness ratio equals Hunt-Crossley's c at the
    landing's peak compression ``delta_landing`` [m] instead of at rest (the ratio goes as 1 / (d(delta) delta),
    ``ContactChoice``). Hunt-Crossley damping grows with the elastic force, MuJoCo's with d only."""
    ds = hydroelastic_static_compression(params)
    d = mujoco_impedance(contact.solimp, np.array([delta_landing, ds]))
    f = float(d[0] * delta_landing / (d[1] * ds))
    return dataclasses.replace(contact, damping=contact.damping * f)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=3.0, help="drop duration [s] (also the timed run)")
    parser.add_argument("--repeats", type=int, default=5, help="timing repeats (medians printed)")
    args = parser.parse_args()
    if mujoco is None:
        sys.exit("mujoco_anchor: MuJoCo is not installed (pip install 'smors-drake[bench]' or pip install mujoco)")
    wall0 = time.perf_counter()
    params = load_vehicle()
    print(f"MuJoCo {mujoco.__version__} against the Drake soft plant; packaged default vehicle, "
          f"{params.total_mass_kg():.3f} kg")

    # -- 0. the model and its contact
    m_mj, m_dr, mdiff = mass_matrix_check(params)
    print("\n0. model (rest shape, hub upright)")
    print(f"  total mass: MuJoCo {m_mj:.12f} kg, Drake {m_dr:.12f} kg, difference {m_mj - m_dr:.1e} kg")
    print(f"  30 x 30 mass matrix, same joints: max |M_mj - M_drake| / max |M| = {mdiff:.1e}")
    sag_mj, sag_red = mujoco_static_sag(params), reduced_static_sag(params)
    print("  static sag under gravity, hub welded, no ground: q_1, q_2 of arm 1 [rad] MuJoCo "
          f"{sag_mj[0]:.6f}, {sag_mj[1]:.6f}; reduced model {sag_red[0]:.6f}, {sag_red[1]:.6f}; "
          f"max |difference| over the arms {np.abs(sag_mj - sag_red).max():.1e} rad")
    contact, delta_mj, shape_err = calibrate_contact(params, STEPS_S[0])
    delta_star = hydroelastic_static_compression(params)
    lo, hi = CONTACT_FIT_RANGE_M
    solimp = ", ".join(f"{v:.4g}" for v in contact.solimp)
    print(f"  tip contact: MuJoCo solref = (-K, -B) = ({-contact.stiffness:.5g}, {-contact.damping:.5g}), "
          f"solimp = ({solimp})")
    print(f"    solimp: force law fitted to the hydroelastic pad F(delta) over {lo * 1e3:g}-{hi * 1e3:g} mm, "
          f"max shape error {100 * shape_err:.0f}%")
    print(f"    K: static compression at W/3 = hydroelastic {delta_star * 1e3:.3f} mm (MuJoCo reaches "
          f"{delta_mj * 1e3:.3f} mm at 2 ms); B: Hunt-Crossley c = {params.contact.hunt_crossley_dissipation_s_per_m} "
          "s/m matched at that compression")

    # -- 1. speed
    print(f"\n1. speed: microseconds per step over the passive drop from 0.3 m ({args.duration:g} s), medians")
    print(_row("", "MuJoCo", "Drake", "Drake reduced", "Drake/MuJoCo", "reduced/MuJoCo", w=16))
    n_drake = max(1, (args.repeats + 1) // 2)
    for h in STEPS_S:
        mj = time_mujoco(params, h, args.duration, args.repeats, contact)
        dr = time_drake(params, h, args.duration, n_drake)
        rd = time_reduced_plant(params, h, args.duration, args.repeats)
        mj_, dr_, rd_ = statistics.median(mj), statistics.median(dr), statistics.median(rd)
        print(_row(f"h = {h * 1e3:g} ms", f"{mj_:.1f}", f"{dr_:.1f}", f"{rd_:.1f}", f"{dr_ / mj_:.1f}x",
                   f"{rd_ / mj_:.1f}x", w=16)
              + f"   (MuJoCo {', '.join(f'{v:.1f}' for v in mj)}; Drake {', '.join(f'{v:.0f}' for v in dr)}; "
                f"reduced {', '.join(f'{v:.0f}' for v in rd)})")
    print(f"  MuJoCo: mj_step, Euler, Newton, elliptic cones, {args.repeats} repeats. Drake: plant + SceneGraph + "
          f"chord reference and reaction, SAP 'lagged', hydroelastic, no loggers, {n_drake} repeats. Drake reduced: "
          f"the reduced-coordinate plant alone (12 PCC coordinates, the tips in closed form), {args.repeats} repeats. "
          "One thread each.")

    # -- 2. free oscillation
    theta_seen = []
    print(f"\n2. free oscillation, {FREE_OSCILLATION_S:g} s: no gravity, no ground, hub free in space; q_1 = rest + "
          f"{FREE_KICK_RAD} rad on every soft arm, at rest")
    f_modes = modal_frequencies(params)
    print("  reduced model linearised at rest, undamped: " + ", ".join(f"{f:.3f}" for f in f_modes) + " Hz")
    t_ref = np.arange(0.0, FREE_OSCILLATION_S + 1e-9, STEPS_S[0])
    for damped in (True, False):
        q_red = reduced_free(params, damped, t_ref)
        runs = {}
        for h in STEPS_S:
            t, q, th, res = mujoco_free(params, h, damped, FREE_OSCILLATION_S)
            theta_seen.append(th)
            runs[f"MuJoCo {h * 1e3:g} ms"] = (t, q, res)
        for h in STEPS_S:
            t, q = drake_free(params, h, damped, FREE_OSCILLATION_S)
            runs[f"Drake {h * 1e3:g} ms"] = (t, q, None)
        label = "damped (vehicle file)" if damped else "undamped"
        print(f"\n  {label}: curvature minus the reduced model's on a 2 ms grid [mrad], arm 1 (max over the 3 arms"
              " in brackets); dominant frequency [Hz]")
        f_fast = f_modes[-1]
        print(_row("", "RMS dq_1", "max dq_1", "RMS dq_2", "max dq_2", "f(q_1)", "f(q_2)", f"A{f_fast:.0f}Hz(q_2)",
                   w=13))
        print(_row("reduced (DOP853, rtol 1e-10)", "", "", "", "", f"{dominant_frequency(t_ref, q_red[:, 0]):.3f}",
                   f"{dominant_frequency(t_ref, q_red[:, 1]):.3f}", _fast_cell(t_ref, q_red, f_fast), w=13))
        for name, (t, q, res) in runs.items():
            qs = q[np.rint(t_ref / (t[1] - t[0])).astype(int)]
            e = qs - q_red
            cells = []
            for seg in (0, 1):
                cols = e[:, seg::2]
                cells += [f"{1e3 * np.sqrt(np.mean(cols[:, 0] ** 2)):.2f}",
                          f"{1e3 * np.abs(cols[:, 0]).max():.2f}[{1e3 * np.abs(cols).max():.2f}]"]
            cells += [f"{dominant_frequency(t_ref, qs[:, 0]):.3f}", f"{dominant_frequency(t_ref, qs[:, 1]):.3f}",
                      _fast_cell(t, q, f_fast)]
            extra = f"   residuals: coupler {res[0]:.1e} rad, chord {res[1]:.1e} m" if res is not None else ""
            print(_row(name, *cells, w=13) + extra)
        print(f"  A{f_fast:.0f}Hz: amplitude of the reduced model's fastest mode in q_2, first / last 0.25 s [mrad]")
        print(f"  (scale: the reduced q_1 swings over {1e3 * np.ptp(q_red[:, 0]):.0f} mrad, q_2 over "
              f"{1e3 * np.ptp(q_red[:, 1]):.0f} mrad)")

    # -- 3. drop
    print(f"\n3. drop (diagrams/drop.yaml): passive, hub at 0.3 m, rest shape, {args.duration:g} s")
    drops, notes, tip_radius = {}, [], {}
    for h in STEPS_S:
        t, z, tips, fz, radius, result = drake_drop(args.duration, h)
        drops[f"Drake {h * 1e3:g} ms"] = (t, z, tips, fz)
        tip_radius[f"Drake {h * 1e3:g} ms"] = radius
        notes.append(f"Drake {h * 1e3:g} ms: status {result.status}")
    peak = {}
    for h in STEPS_S:
        r = mujoco_drop(params, h, args.duration, contact)
        theta_seen.append(r["theta"])
        name = f"MuJoCo {h * 1e3:g} ms"
        drops[name] = (r["t"], r["z"], r["tips"], r["force_z"])
        tip_radius[name] = float(r["tip_radius"][r["t"] >= r["t"][-1] - SETTLE_WINDOW_S].mean())
        peak[h] = float(-r["tips"].min())
        notes.append(f"{name}: residuals coupler {r['residuals'][0]:.1e} rad, chord {r['residuals'][1]:.1e} m; "
                     f"non-tip geometry touched: {', '.join(r['other']) or 'none'}")
    h = STEPS_S[1]
    landing = landing_damping(params, contact, peak[h])
    r = mujoco_drop(params, h, args.duration, landing)
    name = f"MuJoCo {h * 1e3:g} ms B*{landing.damping / contact.damping:.1f}"
    drops[name] = (r["t"], r["z"], r["tips"], r["force_z"])
    tip_radius[name] = float(r["tip_radius"][r["t"] >= r["t"][-1] - SETTLE_WINDOW_S].mean())
    notes.append(f"{name}: B matched to Hunt-Crossley at this run's own peak compression {peak[h] * 1e3:.2f} mm "
                 f"(unstable at 2 ms); non-tip geometry touched: {', '.join(r['other']) or 'none'}")
    for n in notes:
        print("  " + n)
    names = list(drops)
    ref, mj2 = names[0], names[2]
    metrics = {n: drop_metrics(*drops[n]) | {"settled tip radius [mm]": 1e3 * tip_radius[n]}
               for n in names}
    w = 21
    print(_row("", *names, "MuJoCo 2 - Drake 2", w=w))
    for key in metrics[ref]:
        vals = [metrics[n][key] for n in names]
        print(_row(key, *(f"{v:.4f}" for v in vals), f"{metrics[mj2][key] - metrics[ref][key]:+.4f}", w=w))
    print("  hub height [m] at")
    for tq in (0.0, 0.1, 0.15, 0.2, 0.25, 0.3, 0.4, 0.5, 0.75, 1.0, 1.5, 2.0, args.duration):
        vals = {n: float(np.interp(tq, drops[n][0], drops[n][1])) for n in names}
        print(_row(f"  t = {tq:.2f} s", *(f"{vals[n]:.4f}" for n in names), f"{vals[mj2] - vals[ref]:+.4f}", w=w))
    t_grid = np.arange(0.0, args.duration + 1e-9, STEPS_S[0])
    z = {n: np.interp(t_grid, drops[n][0], drops[n][1]) for n in names}
    pairs = [(names[1], names[0])] + [(n, names[0]) for n in names[2:]] + [(n, names[1]) for n in names[3:]]
    for a, b in pairs:
        e = z[a] - z[b]
        print(f"  hub height, {a} - {b}: RMS {1e3 * np.sqrt(np.mean(e**2)):.2f} mm, "
              f"max {1e3 * np.abs(e).max():.2f} mm")

    # -- chord polynomial
    print(f"\nchord polycoef (quartic in theta_1 - theta_0, least squares on theta_1 in {CHORD_FIT_THETA_RAD} rad):")
    for j, seg in enumerate(params.segments, start=1):
        th0 = 0.5 * seg.rest_curvature_rad
        cols = np.concatenate([x[:, k] for x in theta_seen for k in range(j - 1, 6, 2)])
        lo, hi = float(cols.min()), float(cols.max())
        coef = chord_polycoef(seg.length_m, th0)
        print(f"  segment {j} (L = {seg.length_m} m, theta_0 = {th0} rad): [{', '.join(f'{c:.6g}' for c in coef)}]")
        print(f"    theta_1 reached in these runs [{lo:.3f}, {hi:.3f}] rad: max |poly - (L/2) sinc| there "
              f"{chord_poly_error(seg.length_m, th0, lo, hi):.2e} m; over the fit range "
              f"{chord_poly_error(seg.length_m, th0, *CHORD_FIT_THETA_RAD):.2e} m"
              + ("   OUTSIDE THE FIT RANGE" if lo < CHORD_FIT_THETA_RAD[0] or hi > CHORD_FIT_THETA_RAD[1] else ""))
    print(f"\nwall time {time.perf_counter() - wall0:.0f} s")


if __name__ == "__main__":
    main()
