"""The MuJoCo SMORS: its MJCF from the vehicle parameters, the chord quartic, the contact fitted to the
hydroelastic tip pad (``ContactChoice``), and ``MujocoSmors``, the compiled model with its joint addresses."""

import dataclasses

import numpy as np

try:
    import mujoco
except ImportError:  # the script says so in one line (main); the test skips
    mujoco = None

from smors_drake import pcc
from smors_drake.params import STANDARD_GRAVITY_MPS2, VehicleParams
from smors_drake.pcc import RIGID_ARMS, SOFT_ARMS

# rad, half-curvature range theta_1 = q/2 of the chord fit: q in [-0.6, 1.8] rad covers the rest shapes
# (0.5, 0.8), the free oscillation (0.7 +- 0.2) and the landing (q_2 reaches ~1.1) with margin; the fit
# error is printed over the range the runs actually reach.
CHORD_FIT_THETA_RAD = (-0.3, 0.9)
# -, impedance of the manifold equalities, MuJoCo's largest: 1 - d = 1e-4 of the constraint is soft
# (MuJoCo's regularisation R = (1 - d)/d A_hat); residuals are printed.
EQUALITY_IMPEDANCE = 0.9999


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

