"""A soft arm as a Cosserat rod (PyElastica), and the PCC arm's static equilibrium beside it (issue #25).

PyElastica is an optional extra (``pip install -e ".[bench]"``): it is imported only inside the functions
that build a rod, so this module imports without it.

Frame: everything is in the arm frame A of soft arm 1 with its origin at the arm root: x along the
unbent arm, z the hub's up, bending about y. A curvature q > 0 curls the arm downwards (towards -z),
as in the PCC model (smors_drake/model/README.md, "Frames and signs"). The hub's attitude enters as the
direction of gravity in A (the root is clamped, so rotating gravity is the same as rotating the hub).

The mapping from the vehicle's parameters (``smors_drake.params.load_vehicle()``):

* bending stiffness: the PCC segment's k_i [N m/rad] acts on its bend angle q_i = kappa_i L_i with energy
  1/2 k_i (q_i - q0_i)^2. A rod of stiffness EI with constant curvature kappa stores
  1/2 EI (kappa - kappa0)^2 L_i = 1/2 (EI / L_i) (q_i - q0_i)^2, so EI_i = k_i L_i (piecewise, per segment;
  the parameter file's comment k_i = EI / L_i);
* rest curvature: kappa0_i = q0_i / L_i (piecewise);
* line density: rho_i A = m_i / L_i with A = pi r^2 of ``beam_radius_m`` (piecewise);
* the rotor (``rotor.mass_kg``) is a point mass at the node at s = L_1 (the PCC plant puts the rotor body at
  the end of segment 1), the tip pad (``soft_arm.tip_mass_kg``) a point mass at the last node;
* the root is clamped (OneEndFixedBC on the first node and the first element's directors).
"""

import dataclasses
import math
import warnings

import numpy as np

from smors_drake.params import STANDARD_GRAVITY_MPS2

# The rod's unbent direction and its normal in A: d3 = x, d1 = z, so d2 = d3 x d1 = -y. A downward curl is a
# rotation about +y, i.e. about -d2: its material curvature component 1 is -kappa.
DIRECTION = np.array([1.0, 0.0, 0.0])
NORMAL = np.array([0.0, 0.0, 1.0])
BEND_SIGN = -1.0  # rest_kappa[1] = BEND_SIGN * kappa (checked by the rest-shape case against PCC's exact arcs)

# Extension and shear (PCC assumes an inextensible, unshearable arm). The rod's axial and shear stiffness are
# those of the solid section of the beam's radius with the arm's EI: E = EI / I, EA = 4 EI / r^2 ~ 3.3e4 N,
# G = E / 3 (Poisson 0.5, a rubber-like TPU). Under the arm's ~2 N loads the axial and shear strains stay
# ~1e-4 (summary.json reports the measured largest), so the arm is nearly inextensible as PCC assumes; a
# stiffer axis would only shrink the stable time step (the axial wave crosses an element in dl sqrt(rho/E)).
POISSON = 0.5


@dataclasses.dataclass
class RodSpec:
    """A planar cantilever rod over the arc [0, L], piecewise over its n cells of length dl = L / n.

    PyElastica holds the rotation on the elements and the curvature between them (on the Voronoi points). A clamp
    that fixes the first element's directors holds the rotation at that element's *midpoint*, and the free end's
    rotation is its last element's. So the rod is built with n + 1 elements of length dl from s = -dl/2 to
    L + dl/2: the root (s = 0) is the midpoint of the clamped first element, the tip (s = L) the midpoint of the
    last, and the n curvatures between them are exactly the n cells [k dl, (k + 1) dl] of [0, L]. (Clamping at
    the first node instead leaves a rigid half element at the root, a beam shorter by dl/2: -7% tip deflection
    at 20 elements.) Each free node between two elements carries its cell's mass (at the cell's centre).
    Arrays are per cell (n).
    """

    length_m: float
    radius_m: float
    EI_Nm2: np.ndarray  # (n,) bending stiffness
    line_density_kg_per_m: np.ndarray  # (n,) rho A
    rest_kappa_per_m: np.ndarray  # (n,) rest curvature (q > 0 sense: downwards)
    point_masses: dict  # arc length s [m], a multiple of dl -> extra mass [kg]

    @property
    def n_cells(self) -> int:
        return len(self.EI_Nm2)

    @property
    def n_elements(self) -> int:
        return self.n_cells + 1

    @property
    def dl(self) -> float:
        return self.length_m / self.n_cells

    def node_arc(self) -> np.ndarray:
        """Arc length of the rod's nodes (n + 2) [m], from -dl/2 to L + dl/2."""
        return (np.arange(self.n_elements + 1) - 0.5) * self.dl


def uniform_spec(n_cells: int, length_m: float, radius_m: float, EI: float, line_density: float) -> RodSpec:
    """A uniform straight rod (the closed-form checks' cantilever), no point masses."""
    return RodSpec(length_m, radius_m, np.full(n_cells, EI), np.full(n_cells, line_density), np.zeros(n_cells), {})


def arm_spec(params, elements_per_10cm: int = 10) -> RodSpec:
    """Soft arm 1 of ``params`` as a rod: the two PCC segments piecewise (module docstring, the mapping).

    The cell length is 0.1 m / elements_per_10cm; both segment lengths must be multiples of it, so that the
    segments' junction (and the rotor on it) falls on a cell boundary (10 gives 35 cells for the default
    0.20 + 0.15 m arm).
    """
    sa = params.soft_arm
    s1, s2 = params.segments
    dl = 0.1 / elements_per_10cm
    n1, n2 = round(s1.length_m / dl), round(s2.length_m / dl)
    if not (math.isclose(n1 * dl, s1.length_m) and math.isclose(n2 * dl, s2.length_m)):
        raise ValueError(f"segment lengths {s1.length_m}, {s2.length_m} m are not multiples of the cell {dl} m")

    def per(f):
        return np.concatenate([np.full(n1, f(s1)), np.full(n2, f(s2))])

    L = s1.length_m + s2.length_m
    return RodSpec(
        length_m=L,
        radius_m=sa.beam_radius_m,
        EI_Nm2=per(lambda s: s.bending_stiffness_Nm_per_rad * s.length_m),
        line_density_kg_per_m=per(lambda s: s.mass_kg / s.length_m),
        rest_kappa_per_m=per(lambda s: s.rest_curvature_rad / s.length_m),
        point_masses={s1.length_m: params.rotor.mass_kg, L: sa.tip_mass_kg},
    )


def gravity_in_arm_frame(pitch_rad: float, g: float = STANDARD_GRAVITY_MPS2) -> np.ndarray:
    """Gravity in A when the hub is pitched by R_WB = R_y(pitch): pitch > 0 tips arm 1's root downwards."""
    c, s = math.cos(pitch_rad), math.sin(pitch_rad)
    R_WB = np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
    return R_WB.T @ np.array([0.0, 0.0, -g])


def arc_shape(spec: RodSpec, kappa_per_m: np.ndarray):
    """Node positions (3, n+2) and element directors (3, 3, n+1) of the planar rod with cell curvatures
    ``kappa_per_m`` (downwards positive): the clamped first element along x with its midpoint at the origin,
    each next element turned by kappa dl."""
    dl = spec.dl
    phi = np.concatenate([[0.0], np.cumsum(kappa_per_m * dl)])  # tangent angle below x of each element
    tangent = np.stack([np.cos(phi), np.zeros_like(phi), -np.sin(phi)])
    pos = np.zeros((3, spec.n_elements + 1))
    pos[0, 0] = -0.5 * dl
    pos[:, 1:] = pos[:, :1] + np.cumsum(dl * tangent, axis=1)
    d1 = np.stack([np.sin(phi), np.zeros_like(phi), np.cos(phi)])  # NORMAL turned with the tangent
    d2 = np.cross(tangent.T, d1.T).T
    directors = np.stack([d1, d2, tangent])  # rows d1, d2, d3 (PyElastica's Q maps world to material)
    return pos, directors


def build_rod(spec: RodSpec, initial_kappa_per_m=None):
    """The PyElastica CosseratRod of ``spec`` (RodSpec: the half elements beyond root and tip), in the shape of
    ``initial_kappa_per_m`` (default: straight)."""
    import elastica as ea

    area = math.pi * spec.radius_m**2
    inertia = area**2 / (4 * math.pi)
    E = float(spec.EI_Nm2.max()) / inertia  # module docstring: extension and shear of the solid section
    n, dl = spec.n_elements, spec.dl
    rho_cells = spec.line_density_kg_per_m / area
    density = np.concatenate([rho_cells[:1], 0.5 * (rho_cells[1:] + rho_cells[:-1]), rho_cells[-1:]])  # elements
    kappa0 = np.zeros(spec.n_cells) if initial_kappa_per_m is None else np.asarray(initial_kappa_per_m, float)
    pos, directors = arc_shape(spec, kappa0)
    rod = ea.CosseratRod.straight_rod(n, pos[:, 0], DIRECTION, NORMAL, n * dl, spec.radius_m, density,
                                      youngs_modulus=E, shear_modulus=E / (2 * (1 + POISSON)),
                                      position=pos, directors=directors)
    # Piecewise EI and rest curvature on the Voronoi points: Voronoi point j is cell j.
    rod.bend_matrix[0, 0, :] = spec.EI_Nm2
    rod.bend_matrix[1, 1, :] = spec.EI_Nm2
    rod.rest_kappa[:] = 0.0
    rod.rest_kappa[1, :] = BEND_SIGN * spec.rest_kappa_per_m
    rod.rest_sigma[:] = 0.0
    # Node masses: node j (1..n) carries cell j - 1, at its centre. The last cell is split between the last two
    # nodes (the end node needs a mass; this moves the arm's first mass moment by ~(dl / L)^2), and the clamped
    # first node gets a cell's mass (it never moves).
    m_cells = spec.line_density_kg_per_m * dl
    rod.mass[:] = 0.0
    rod.mass[0] = m_cells[0]
    rod.mass[1:-1] = m_cells
    rod.mass[-2] -= 0.5 * m_cells[-1]
    rod.mass[-1] = 0.5 * m_cells[-1]
    # Point masses at s = k dl, the midpoint of element k: half on each of its nodes.
    for s, m in spec.point_masses.items():
        k = round(s / dl)
        if not math.isclose(k * dl, s):
            raise ValueError(f"point mass at s = {s} m is not on an element midpoint (dl = {dl} m)")
        rod.mass[k] += 0.5 * m
        rod.mass[k + 1] += 0.5 * m
    return rod


@dataclasses.dataclass
class RodRun:
    t: np.ndarray  # recorded times [s]
    tip: np.ndarray  # (len(t), 3) tip position in A [m]
    position: np.ndarray  # (3, n+2) final node positions
    directors: np.ndarray  # (3, 3, n+1) final directors
    max_speed: float  # largest node speed at the end [m/s]
    max_axial_strain: float
    wall_s: float


def simulate(spec: RodSpec, duration_s: float, dt_s: float, gravity=None, tip_force=None,
             damping_per_s: float = 0.0, initial_kappa_per_m=None, initial_velocity=None,
             record_every: int = 0) -> RodRun:
    """Integrate the clamped rod (PositionVerlet).

    ``damping_per_s``: AnalyticalLinearDamper's uniform constant gamma (v' = -gamma v on every node and element
    rate, integrated exactly, so it costs no stability): for statics, ~2x the first mode's angular frequency
    (about critical for it, the higher modes decay at gamma / 2 anyway); 0 for the free oscillation.
    ``initial_velocity``: (3, n+2) node velocities at t = 0 (an impulse). The tip is s = L, the midpoint of the
    last element (RodSpec), and a tip force acts there (half on each of its nodes).
    """
    import time

    import elastica as ea

    class _Sim(ea.BaseSystemCollection, ea.Constraints, ea.Forcing, ea.Damping):
        pass

    class _TipForce(ea.NoForces):
        def __init__(self, force):
            super().__init__()
            self.half = 0.5 * np.asarray(force, float)

        def apply_forces(self, system, time=0.0):
            system.external_forces[:, -2:] += self.half[:, None]

    sim = _Sim()
    rod = build_rod(spec, initial_kappa_per_m)
    sim.append(rod)
    sim.constrain(rod).using(ea.OneEndFixedBC, constrained_position_idx=(0,), constrained_director_idx=(0,))
    if gravity is not None:
        sim.add_forcing_to(rod).using(ea.GravityForces, acc_gravity=np.asarray(gravity, float))
    if tip_force is not None:
        sim.add_forcing_to(rod).using(_TipForce, force=tip_force)
    if damping_per_s > 0:
        sim.dampen(rod).using(ea.AnalyticalLinearDamper, uniform_damping_constant=damping_per_s, time_step=dt_s)
    sim.finalize()
    if initial_velocity is not None:
        rod.velocity_collection[:] = initial_velocity
    stepper = ea.PositionVerlet()
    n_steps = int(round(duration_s / dt_s))
    def tip():
        return 0.5 * (rod.position_collection[:, -1] + rod.position_collection[:, -2])

    ts, tips = [0.0], [tip()]
    t = 0.0
    t0 = time.perf_counter()
    for k in range(1, n_steps + 1):
        t = stepper.step(sim, t, dt_s)
        if record_every and k % record_every == 0:
            ts.append(t)
            tips.append(tip())
    wall = time.perf_counter() - t0
    if not np.all(np.isfinite(rod.position_collection)):
        raise FloatingPointError(f"the rod diverged (dt {dt_s:g} s too large?)")
    strain = np.linalg.norm(np.diff(rod.position_collection, axis=1), axis=0) / rod.rest_lengths - 1.0
    if not record_every:
        ts, tips = [t], [tip()]
    return RodRun(np.array(ts), np.array(tips), rod.position_collection.copy(), rod.director_collection.copy(),
                  float(np.linalg.norm(rod.velocity_collection, axis=0).max()), float(np.abs(strain).max()), wall)


def stable_dt(spec: RodSpec, safety: float = 0.25) -> float:
    """A time step below the explicit limit: the axial wave's crossing time of an element, dl sqrt(rho / E)."""
    area = math.pi * spec.radius_m**2
    E = float(spec.EI_Nm2.max()) / (area**2 / (4 * math.pi))
    rho = float(spec.line_density_kg_per_m.min()) / area
    return safety * spec.dl * math.sqrt(rho / E)


def tip_angle(run: RodRun) -> float:
    """Tip tangent's angle below the arm's x axis [rad] (the PCC sense: q_1 + q_2)."""
    d3 = run.directors[2, :, -1]
    return math.atan2(-d3[2], d3[0])


# ----------------------------------------------------------------------------- closed forms
def cantilever_tip_deflection(P: float, L: float, EI: float) -> float:
    """P L^3 / (3 EI): small tip load on a uniform cantilever."""
    return P * L**3 / (3 * EI)


BETA1_L = 1.8751040687119611  # first root of cos(x) cosh(x) = -1


def cantilever_first_frequency(L: float, EI: float, line_density: float) -> float:
    """(1.875^2 / (2 pi)) sqrt(EI / (rho A L^4)) [Hz]: the first bending mode of a uniform cantilever."""
    return BETA1_L**2 / (2 * math.pi) * math.sqrt(EI / (line_density * L**4))


def cantilever_mode_shape(x: np.ndarray, L: float) -> np.ndarray:
    """The first mode shape of a clamped-free beam, 0 at the root, 2 at the tip."""
    b = BETA1_L / L
    sigma = (math.cosh(BETA1_L) + math.cos(BETA1_L)) / (math.sinh(BETA1_L) + math.sin(BETA1_L))
    return np.cosh(b * x) - np.cos(b * x) - sigma * (np.sinh(b * x) - np.sin(b * x))


def zero_crossing_frequency(t: np.ndarray, y: np.ndarray) -> float:
    """Frequency [Hz] from the zero crossings of y (an oscillation about 0), linearly interpolated: the span
    from the first to the last crossing over their count (each crossing is half a period)."""
    idx = np.nonzero(np.sign(y[1:]) != np.sign(y[:-1]))[0]
    idx = idx[y[idx] != 0.0] if len(idx) else idx
    tc = t[idx] - y[idx] * (t[idx + 1] - t[idx]) / (y[idx + 1] - y[idx])
    if len(tc) < 3:
        raise ValueError("fewer than three zero crossings: simulate longer")
    return 0.5 * (len(tc) - 1) / (tc[-1] - tc[0])


# ----------------------------------------------------------------------------- the PCC side
def pcc_tip_jacobian(params, q1: float, q2: float, h: float = 1e-6) -> np.ndarray:
    """d p_tip / d(q_1, q_2) (3 x 2) in A [m/rad], central differences of the closed-form tip."""
    cols = [(pcc_tip(params, q1 + h * e[0], q2 + h * e[1])[0] - pcc_tip(params, q1 - h * e[0], q2 - h * e[1])[0])
            / (2 * h) for e in ((1.0, 0.0), (0.0, 1.0))]
    return np.column_stack(cols)


def pcc_static(params, pitch_rad: float, g: float = STANDARD_GRAVITY_MPS2, model=None, tip_force_A=None) -> np.ndarray:
    """Curvatures (q_1, q_2) [rad] of soft arm 1 in the reduced PCC model's static equilibrium under gravity with
    the hub clamped at R_WB = R_y(pitch): the arm rows of g_q(q) + K (q - q0) = J_tip^T F = 0 (the hub rows are
    the holding reaction). g_q is the model's own, so its masses are where the PCC plant puts them: each segment's
    mass at its chord midpoint, the rotor at the end of segment 1, the tip pad at the end of segment 2.
    ``tip_force_A``: a force [N] on arm 1's tip, in A (J_tip^T F its generalised force)."""
    from scipy.optimize import fsolve

    from smors_drake.model.reduced import ReducedPccModel, ReducedState

    if model is None:
        model = ReducedPccModel(params, gravity_mps2=g)
    quat = [math.cos(pitch_rad / 2), 0.0, math.sin(pitch_rad / 2), 0.0]

    def arm_forces(q):
        model.set_state(ReducedState(np.zeros(3), quat, q))
        f = (model.gravity() + model.elastic())[6:]
        if tip_force_A is not None:
            f[:2] -= pcc_tip_jacobian(params, q[0], q[1]).T @ np.asarray(tip_force_A, float)
        return f

    with warnings.catch_warnings():  # fsolve warns when xtol is beyond reach; the residual below judges
        warnings.simplefilter("ignore", RuntimeWarning)
        q = fsolve(arm_forces, np.array(params.per_segment("rest_curvature_rad")), xtol=1e-12)
    residual = float(np.abs(arm_forces(q)).max())
    if residual > 1e-9:
        raise RuntimeError(f"no PCC static equilibrium at pitch {math.degrees(pitch_rad):g} deg "
                           f"(residual {residual:.3g} N m)")
    return q[:2]


def pcc_tip(params, q1: float, q2: float) -> tuple[np.ndarray, float]:
    """(tip position in A from the arm root [m], tip angle q_1 + q_2 [rad]) of the PCC arm."""
    from smors_drake import pcc

    s1, s2 = params.segments
    T = pcc.segment_transform(q1, s1.length_m) @ pcc.segment_transform(q2, s2.length_m)
    return np.asarray(pcc.planar_position_to_arm(T), float), q1 + q2


def pcc_arm_points(params, q1: float, q2: float, n: int = 40) -> np.ndarray:
    """(2n, 3) points along the PCC arm's two arcs in A (for figures)."""
    from smors_drake import pcc

    s1, s2 = params.segments
    pts = []
    for f in np.linspace(0, 1, n):
        pts.append(pcc.planar_position_to_arm(pcc.segment_transform(f * q1, f * s1.length_m)))
    T1 = pcc.segment_transform(q1, s1.length_m)
    for f in np.linspace(0, 1, n):
        pts.append(pcc.planar_position_to_arm(T1 @ pcc.segment_transform(f * q2, f * s2.length_m)))
    return np.array(pts, float)


# ----------------------------------------------------------------------------- the checks and the cases
def damping_for_statics(spec: RodSpec) -> float:
    """gamma = 2 omega_1 of the uniform beam with the spec's mean EI and line density (its point masses left out):
    about critical damping of the first mode, the slowest to settle. The arm's own first mode, with its rotor and
    tip, is lower, so this overdamps it somewhat; measured, the default arm's tip after 0.3 s (level hub, gravity)
    is within 3e-6 m of where 1.0 s leaves it."""
    EI, rho_a = float(spec.EI_Nm2.mean()), float(spec.line_density_kg_per_m.mean())
    return 2 * 2 * math.pi * cantilever_first_frequency(spec.length_m, EI, rho_a)


def tip_load_check(n_elements: int, L: float, radius: float, EI: float, line_density: float, P: float,
                   duration_s: float = 0.3) -> dict:
    """A uniform straight cantilever (no gravity) under a small tip load P along -z, settled by damping:
    the tip deflection against P L^3 / (3 EI)."""
    spec = uniform_spec(n_elements, L, radius, EI, line_density)
    run = simulate(spec, duration_s, stable_dt(spec, 0.5), tip_force=[0.0, 0.0, -P],
                   damping_per_s=damping_for_statics(spec))
    got, want = -float(run.tip[-1, 2]), cantilever_tip_deflection(P, L, EI)
    return {"n_cells": n_elements, "tip_load_N": P, "continuum_m": got, "closed_form_m": want,
            "relative_error": abs(got - want) / want, "residual_speed_mps": run.max_speed, "wall_s": run.wall_s}


def first_mode_check(n_elements: int, L: float, radius: float, EI: float, line_density: float,
                     periods: float = 4.0, tip_speed_mps: float = 0.01) -> dict:
    """A uniform cantilever (no gravity, undamped) set oscillating by an impulse in the shape of its first mode
    (node velocities v(x) = tip_speed phi_1(x) / phi_1(L) along z); the frequency from the tip's zero crossings
    against (1.875^2 / (2 pi)) sqrt(EI / (rho A L^4))."""
    spec = uniform_spec(n_elements, L, radius, EI, line_density)
    want = cantilever_first_frequency(L, EI, line_density)
    dt = stable_dt(spec, 0.5)
    v = np.zeros((3, spec.n_elements + 1))
    s = np.clip(spec.node_arc(), 0.0, L)
    v[2] = tip_speed_mps * cantilever_mode_shape(s, L) / cantilever_mode_shape(np.array([L]), L)[0]
    run = simulate(spec, periods / want, dt, initial_velocity=v, record_every=max(1, round(1e-4 / dt)))
    got = zero_crossing_frequency(run.t, run.tip[:, 2])
    return {"n_cells": n_elements, "continuum_Hz": got, "closed_form_Hz": want,
            "relative_error": abs(got - want) / want, "amplitude_m": float(np.abs(run.tip[:, 2]).max()),
            "wall_s": run.wall_s, "t": run.t, "tip_z": run.tip[:, 2]}


def rod_rest_tip(params, elements_per_10cm: int) -> tuple[np.ndarray, float]:
    """(tip position [m], tip angle [rad]) of the unloaded rod, settled from its rest shape: the reference its
    displacement under a load is measured from (the discretised rest arc differs from PCC's exact arc by
    ~1e-4 of the length, which would otherwise count as load)."""
    spec = arm_spec(params, elements_per_10cm)
    run = simulate(spec, 0.05, stable_dt(spec, 0.5), damping_per_s=damping_for_statics(spec),
                   initial_kappa_per_m=spec.rest_kappa_per_m)
    return run.tip[-1], tip_angle(run)


def gravity_case(params, pitch_rad: float, elements_per_10cm: int, duration_s: float = 0.3,
                 g: float = STANDARD_GRAVITY_MPS2, model=None, rod_rest=None, tip_force_A=None) -> dict:
    """The static arm under gravity with the hub clamped at pitch ``pitch_rad``: PCC (q_1, q_2) against the rod
    (started in the PCC equilibrium's shape and settled by damping). ``g = 0`` is the unloaded rest shape, which
    PCC describes exactly (piecewise-constant rest curvature): a check of the mapping.

    Relative errors: the tip position per arm length and the tip angle per the rod's; and, against the load's
    own effect, the tip displacement (from each model's rest shape) per the rod's, and likewise the tip rotation.
    ``rod_rest``: ``rod_rest_tip`` at the same cells (computed when None). ``tip_force_A``: a force [N] on the
    tip in A besides gravity (a landing's ground reaction is +z).
    """
    s1, s2 = params.segments
    L = s1.length_m + s2.length_m
    if g == 0.0:
        q1, q2 = s1.rest_curvature_rad, s2.rest_curvature_rad
    else:
        q1, q2 = pcc_static(params, pitch_rad, g, model, tip_force_A)
    p_pcc, phi_pcc = pcc_tip(params, q1, q2)
    spec = arm_spec(params, elements_per_10cm)
    start = np.where(np.arange(spec.n_cells) < round(s1.length_m / spec.dl), q1 / s1.length_m, q2 / s2.length_m)
    run = simulate(spec, duration_s, stable_dt(spec, 0.5), gravity=gravity_in_arm_frame(pitch_rad, g),
                   tip_force=tip_force_A, damping_per_s=damping_for_statics(spec), initial_kappa_per_m=start)
    p_rod, phi_rod = run.tip[-1], tip_angle(run)
    p_pcc_rest, phi_pcc_rest = pcc_tip(params, s1.rest_curvature_rad, s2.rest_curvature_rad)
    p_rod_rest, phi_rod_rest = rod_rest_tip(params, elements_per_10cm) if rod_rest is None else rod_rest
    disp_pcc, disp_rod = p_pcc - p_pcc_rest, p_rod - p_rod_rest
    rot_pcc, rot_rod = phi_pcc - phi_pcc_rest, phi_rod - phi_rod_rest
    loaded = g != 0.0
    return {
        "pcc": {"q1_rad": float(q1), "q2_rad": float(q2), "tip_x_m": float(p_pcc[0]), "tip_z_m": float(p_pcc[2]),
                "tip_angle_deg": math.degrees(phi_pcc), "tip_displacement_m": float(np.linalg.norm(disp_pcc)),
                "tip_rotation_deg": math.degrees(rot_pcc)},
        "continuum": {"n_cells": spec.n_cells, "tip_x_m": float(p_rod[0]), "tip_z_m": float(p_rod[2]),
                      "tip_angle_deg": math.degrees(phi_rod), "tip_displacement_m": float(np.linalg.norm(disp_rod)),
                      "tip_rotation_deg": math.degrees(rot_rod), "max_axial_strain": run.max_axial_strain,
                      "residual_speed_mps": run.max_speed, "wall_s": run.wall_s},
        "relative_error": {
            "tip_position_per_arm_length": float(np.linalg.norm(p_pcc - p_rod)) / L,
            "tip_angle": abs(phi_pcc - phi_rod) / abs(phi_rod),
            "tip_displacement": (float(np.linalg.norm(disp_pcc - disp_rod) / np.linalg.norm(disp_rod))
                                 if loaded else None),
            "tip_rotation": abs(rot_pcc - rot_rod) / abs(rot_rod) if loaded else None,
        },
        "rod_shape": run.position,
        "pcc_shape": pcc_arm_points(params, q1, q2),
    }
