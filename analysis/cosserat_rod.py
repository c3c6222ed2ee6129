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


def pcc_cell_curvatures(params, spec: RodSpec, q1: float, q2: float) -> np.ndarray:
    """The rod's cell curvatures (n) of the PCC arm with bends (q_1, q_2): q_i / L_i on segment i's cells."""
    s1, s2 = params.segments
    return np.where(np.arange(spec.n_cells) < round(s1.length_m / spec.dl), q1 / s1.length_m, q2 / s2.length_m)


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


def build_rod(spec: RodSpec, initial_kappa_per_m=None, tendon_Nm: float = 0.0):
    """The PyElastica CosseratRod of ``spec`` (RodSpec: the half elements beyond root and tip), in the shape of
    ``initial_kappa_per_m`` (default: straight); a tendon torque ``tendon_Nm`` shifts the rest curvature by
    tau / EI (``simulate``)."""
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
    rod.rest_kappa[1, :] = BEND_SIGN * (spec.rest_kappa_per_m + tendon_Nm / spec.EI_Nm2)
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
    angles: np.ndarray  # (len(t), n+1) each element's tangent angle below x [rad] (``element_angles``)


def simulate(spec: RodSpec, duration_s: float, dt_s: float, gravity=None, tip_force=None,
             damping_per_s: float = 0.0, initial_kappa_per_m=None, initial_velocity=None,
             record_every: int = 0, tendon_Nm: float = 0.0, initial_directors_position=None,
             rotor_thrust=None) -> RodRun:
    """Integrate the clamped rod (PositionVerlet).

    ``damping_per_s``: AnalyticalLinearDamper's uniform constant gamma (v' = -gamma v on every node and element
    rate, integrated exactly, so it costs no stability): for statics, ~2x the first mode's angular frequency
    (about critical for it, the higher modes decay at gamma / 2 anyway); 0 for the free oscillation.
    ``initial_velocity``: (3, n+2) node velocities at t = 0 (an impulse). The tip is s = L, the midpoint of the
    last element (RodSpec), and a tip force acts there (half on each of its nodes). ``tip_force`` is a 3-vector
    in A or a function of time returning one (a landing's force history).
    ``tendon_Nm``: the tendon's torque tau (q > 0 sense: it curls the arm downwards), constant. The PCC model's
    tendon torque is the generalised force tau on both curvatures of its arm (``ReducedPccModel.input_matrix``),
    the virtual work tau d(q_1 + q_2) of a couple tau at the tip: a tendon anchored at the tip, its moment tau
    along the whole arm (its axial compression left out, as PCC's inextensible arm does). In the rod that moment
    is carried by every cell's bending moment EI (kappa - kappa0) = tau + (the other loads' moment), the same as
    a rest curvature kappa0 + tau / EI with no couple: ``build_rod`` shifts the rest curvature so. (A couple on
    the last element instead, the same statics, blew up at 86 cells on diagrams/vehicles/second.yaml: node
    speeds 1e4 m/s within 0.2 s at any time step; the shifted rest curvature settles there.)
    ``initial_directors_position``: (position, directors) to start from (a settled equilibrium).
    ``rotor_thrust``: (thrust [N], tilt alpha [rad], drag torque ratio signed by the spin [m]) of the rotor on the
    element whose midpoint is the rotor (s = L_1): a follower thrust along the propeller axis, which turns with that
    element as PCC's R_y(q_1) R_x(-alpha) e_z does with the rotor body (in the element's material frame
    (d1, d2, d3) = (normal, -y, tangent) the axis is (cos alpha, -sin alpha, 0)), and its drag torque about it.
    """
    import time

    import elastica as ea

    class _Sim(ea.BaseSystemCollection, ea.Constraints, ea.Forcing, ea.Damping):
        pass

    class _TipForce(ea.NoForces):
        def __init__(self, force):
            super().__init__()
            if callable(force):
                self.force = force
            else:
                constant = np.asarray(force, float)
                self.force = lambda t: constant

        def apply_forces(self, system, time=0.0):
            system.external_forces[:, -2:] += 0.5 * np.asarray(self.force(time), float)[:, None]

    class _RotorThrust(ea.NoForces):
        def __init__(self, element, thrust):
            super().__init__()
            f, alpha, drag = thrust
            self.k = element
            self.axis_material = np.array([math.cos(alpha), -math.sin(alpha), 0.0])
            self.f, self.drag = f, drag

        def apply_forces(self, system, time=0.0):
            Q = system.director_collection[:, :, self.k]  # rows d1, d2, d3 in A
            F = self.f * (Q.T @ self.axis_material)
            system.external_forces[:, self.k:self.k + 2] += 0.5 * F[:, None]

        def apply_torques(self, system, time=0.0):
            system.external_torques[:, self.k] += self.drag * self.f * self.axis_material

    sim = _Sim()
    rod = build_rod(spec, initial_kappa_per_m, tendon_Nm)
    sim.append(rod)
    sim.constrain(rod).using(ea.OneEndFixedBC, constrained_position_idx=(0,), constrained_director_idx=(0,))
    if gravity is not None:
        sim.add_forcing_to(rod).using(ea.GravityForces, acc_gravity=np.asarray(gravity, float))
    if tip_force is not None:
        sim.add_forcing_to(rod).using(_TipForce, force=tip_force)
    if rotor_thrust is not None:
        sim.add_forcing_to(rod).using(_RotorThrust, element=round(min(spec.point_masses) / spec.dl),
                                      thrust=rotor_thrust)
    if damping_per_s > 0:
        sim.dampen(rod).using(ea.AnalyticalLinearDamper, uniform_damping_constant=damping_per_s, time_step=dt_s)
    sim.finalize()
    if initial_directors_position is not None:
        rod.position_collection[:] = initial_directors_position[0]
        rod.director_collection[:] = initial_directors_position[1]
    if initial_velocity is not None:
        rod.velocity_collection[:] = initial_velocity
    stepper = ea.PositionVerlet()
    n_steps = int(round(duration_s / dt_s))
    def tip():
        return 0.5 * (rod.position_collection[:, -1] + rod.position_collection[:, -2])

    ts, tips, angles = [0.0], [tip()], [element_angles(rod.director_collection)]
    t = 0.0
    t0 = time.perf_counter()
    for k in range(1, n_steps + 1):
        t = stepper.step(sim, t, dt_s)
        if record_every and k % record_every == 0:
            ts.append(t)
            tips.append(tip())
            angles.append(element_angles(rod.director_collection))
    wall = time.perf_counter() - t0
    if not np.all(np.isfinite(rod.position_collection)):
        raise FloatingPointError(f"the rod diverged (dt {dt_s:g} s too large?)")
    strain = np.linalg.norm(np.diff(rod.position_collection, axis=1), axis=0) / rod.rest_lengths - 1.0
    if not record_every:
        ts, tips, angles = [t], [tip()], [element_angles(rod.director_collection)]
    return RodRun(np.array(ts), np.array(tips), rod.position_collection.copy(), rod.director_collection.copy(),
                  float(np.linalg.norm(rod.velocity_collection, axis=0).max()), float(np.abs(strain).max()), wall,
                  np.array(angles))


def stable_dt(spec: RodSpec, safety: float = 0.25) -> float:
    """A time step below the explicit limit: the axial wave's crossing time of an element, dl sqrt(rho / E)."""
    area = math.pi * spec.radius_m**2
    E = float(spec.EI_Nm2.max()) / (area**2 / (4 * math.pi))
    rho = float(spec.line_density_kg_per_m.min()) / area
    return safety * spec.dl * math.sqrt(rho / E)


def element_angles(directors: np.ndarray) -> np.ndarray:
    """Each element's tangent angle below the arm's x axis [rad] (n + 1), unwrapped: element k's midpoint is at
    s = k dl, so the difference of elements k and j is the bend angle of the arc [j dl, k dl] (PCC's q)."""
    d3 = directors[2]
    return np.unwrap(np.arctan2(-d3[2], d3[0]))


def segment_bends(spec: RodSpec, angles: np.ndarray, boundaries_m=None) -> list[float]:
    """The rod's bend angle over each PCC segment's span [rad] (what PCC calls q_i) from its element angles;
    ``boundaries_m``: the segments' ends along the arc (default: the spec's two segments, its rotor point)."""
    if boundaries_m is None:
        boundaries_m = [min(spec.point_masses), spec.length_m]
    idx = [0] + [round(b / spec.dl) for b in boundaries_m]
    return [float(angles[j] - angles[i]) for i, j in zip(idx[:-1], idx[1:], strict=True)]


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
def pcc_static(params, pitch_rad: float, g: float = STANDARD_GRAVITY_MPS2, model=None, tip_force_A=None,
               tendon_Nm: float = 0.0) -> np.ndarray:
    """Curvatures (q_1, q_2) [rad] of soft arm 1 in the reduced PCC model's static equilibrium under gravity with
    the hub clamped at R_WB = R_y(pitch): the arm rows of g_q(q) + K (q - q0) = J_tip^T F = 0 (the hub rows are
    the holding reaction). g_q is the model's own, so its masses are where the PCC plant puts them: each segment's
    mass at its chord midpoint, the rotor at the end of segment 1, the tip pad at the end of segment 2.
    ``tip_force_A``: a force [N] on arm 1's tip, in A (J_tip^T F its generalised force, J_tip the model's);
    ``tendon_Nm``: arm 1's tendon torque (the generalised force tau on q_1 and q_2, the model's input matrix)."""
    from scipy.optimize import fsolve

    from smors_drake.model.reduced import ReducedPccModel, ReducedState

    if model is None:
        model = ReducedPccModel(params, gravity_mps2=g)
    quat = [math.cos(pitch_rad / 2), 0.0, math.sin(pitch_rad / 2), 0.0]

    force = np.zeros(3) if tip_force_A is None else np.asarray(tip_force_A, float)

    def arm_forces(q, scale):
        model.set_state(ReducedState(np.zeros(3), quat, q))
        f = (model.gravity() + model.elastic())[6:]
        J_A = model.state.R_WB.T @ model.end_effector_jacobian()[0:3, 6:8]  # arm 1's tip; A = B (arm yaw 0)
        f[:2] -= scale * (J_A.T @ force + tendon_Nm)
        return f

    # Continuation in the load (in 1 / 20 steps from the unloaded arm): a large tip force turns the arm through
    # its straight shape, which a single solve from the rest shape can miss (the paper design's soft segment 1).
    q = np.array(params.per_segment("rest_curvature_rad"), float)
    steps = 20 if (np.any(force) or tendon_Nm) else 1
    with warnings.catch_warnings():  # fsolve warns when xtol is beyond reach; the residual below judges
        warnings.simplefilter("ignore", RuntimeWarning)
        for scale in np.linspace(1.0 / steps, 1.0, steps):
            q = fsolve(arm_forces, q, args=(scale,), xtol=1e-12)
    residual = float(np.abs(arm_forces(q, 1.0)).max())
    if residual > 1e-9:
        raise RuntimeError(f"no PCC static equilibrium at pitch {math.degrees(pitch_rad):g} deg, tip force "
                           f"{force.tolist()} N, tendon {tendon_Nm:g} N m (residual {residual:.3g} N m)")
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
SETTLED_SPEED_MPS = 1e-3  # m/s: a settled rod's largest node speed (the static cases end at ~1e-5)
SETTLED_STRAIN = 1e-2  # the largest axial strain of a sound run (~1e-3 under the largest tip force)
RETRY_SPEED_MPS = 0.1  # m/s: a run slower than this but not settled is creeping, and is settled further


def settled(run: RodRun) -> bool:
    """Whether a damped run reached a static equilibrium: nearly at rest and nearly inextensible. Measured, a run
    can fail so: on diagrams/vehicles/second.yaml (segments of EI 2.52 and 1.8 N m^2) a tip force of 20 N and
    more settles at 43 cells and blows up at 86 (node speeds 7-9e3 m/s, at any time step, with the EI graded over
    the junction's cells too), while the same arm with equal EI (k_2 = 16.8) settles at 86. A numerical defect
    of the rod with a step in EI under large bending, not a property of the arm: such a case is reported and
    left out, never compared."""
    return bool(run.max_speed < SETTLED_SPEED_MPS and run.max_axial_strain < SETTLED_STRAIN)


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
                 g: float = STANDARD_GRAVITY_MPS2, model=None, rod_rest=None, tip_force_A=None,
                 tendon_Nm: float = 0.0) -> dict:
    """The static arm under gravity with the hub clamped at pitch ``pitch_rad``: PCC (q_1, q_2) against the rod
    (started in the PCC equilibrium's shape and settled by damping). ``g = 0`` is the unloaded rest shape, which
    PCC describes exactly (piecewise-constant rest curvature): a check of the mapping.

    Relative errors: the tip position per arm length and the tip angle per the rod's; and, against the load's
    own effect, the tip displacement (from each model's rest shape) per the rod's, and likewise the tip rotation.
    ``rod_rest``: ``rod_rest_tip`` at the same cells (computed when None). ``tip_force_A``: a force [N] on the
    tip in A besides gravity (a landing's ground reaction is +z). ``tendon_Nm``: the tendon's torque (a couple
    at the tip in the rod, ``simulate``).
    """
    s1, s2 = params.segments
    L = s1.length_m + s2.length_m
    if g == 0.0:
        q1, q2 = s1.rest_curvature_rad, s2.rest_curvature_rad
    else:
        q1, q2 = pcc_static(params, pitch_rad, g, model, tip_force_A, tendon_Nm)
    p_pcc, phi_pcc = pcc_tip(params, q1, q2)
    spec = arm_spec(params, elements_per_10cm)
    start = pcc_cell_curvatures(params, spec, q1, q2)
    kw = {"gravity": gravity_in_arm_frame(pitch_rad, g), "tip_force": tip_force_A, "tendon_Nm": tendon_Nm,
          "damping_per_s": damping_for_statics(spec)}
    run = simulate(spec, duration_s, stable_dt(spec, 0.5), initial_kappa_per_m=start, **kw)
    # Still creeping (a soft arm far from PCC's shape settles slower than the damping's design assumes: the paper
    # design's 10 N case at 2.5e-3 m/s after 0.5 s): go on from where it is, up to three more times. A run that
    # blew up (``settled``) is not retried.
    for _ in range(3):
        if settled(run) or run.max_speed > RETRY_SPEED_MPS:
            break
        run = simulate(spec, duration_s, stable_dt(spec, 0.5), initial_directors_position=(run.position,
                                                                                            run.directors), **kw)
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
        "continuum": {"n_cells": spec.n_cells,
                      **dict(zip(("q1_rad", "q2_rad"), segment_bends(spec, run.angles[-1]), strict=True)),
                      "tip_x_m": float(p_rod[0]), "tip_z_m": float(p_rod[2]),
                      "tip_angle_deg": math.degrees(phi_rod), "tip_displacement_m": float(np.linalg.norm(disp_rod)),
                      "tip_displacement_xz_m": [float(disp_rod[0]), float(disp_rod[2])],
                      "tip_rotation_deg": math.degrees(rot_rod), "max_axial_strain": run.max_axial_strain,
                      "residual_speed_mps": run.max_speed, "wall_s": run.wall_s, "settled": settled(run)},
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


# ----------------------------------------------------------------------------- dynamics: modes and a landing
def _level_state(params, q_arm1, qdot_arm1=(0.0, 0.0)):
    from smors_drake.model.reduced import ReducedState

    q = np.array(params.per_segment("rest_curvature_rad"), float)
    q[:2] = q_arm1
    nu = np.zeros(12)
    nu[6:8] = qdot_arm1
    return ReducedState(np.zeros(3), [1.0, 0.0, 0.0, 0.0], q, nu)


def pcc_modes(params) -> tuple[np.ndarray, np.ndarray]:
    """The PCC arm's two bending modes about its rest shape, hub clamped, no gravity: (frequencies [Hz], (2, 2)
    shapes as columns (q_1, q_2), each scaled to its largest component +1). The arm block of the reduced model's
    B_q and K: the other arms and the hub do not move (the hub is clamped)."""
    from scipy.linalg import eigh

    from smors_drake.model.reduced import ReducedPccModel

    model = ReducedPccModel(params, gravity_mps2=0.0)
    model.set_state(_level_state(params, params.per_segment("rest_curvature_rad")[:2]))
    M = model.mass_matrix()[6:8, 6:8]
    K = np.diag(params.per_segment("bending_stiffness_Nm_per_rad")[:2])
    w2, V = eigh(K, M)
    V = V / V[np.abs(V).argmax(axis=0), [0, 1]]
    return np.sqrt(w2) / (2 * math.pi), V


def _sinusoid_fit(t, Y, freqs):
    """Least squares of the columns of Y (len(t), m) on a constant and cos/sin at ``freqs``, the frequencies
    refined by Gauss-Newton (scipy least_squares): (frequencies, complex amplitudes (len(freqs), m))."""
    from scipy.optimize import least_squares

    def basis(f):
        w = 2 * math.pi * np.asarray(f)[None, :] * t[:, None]
        return np.hstack([np.ones((len(t), 1)), np.cos(w), np.sin(w)])

    def residual(f):
        A = basis(f)
        coef, *_ = np.linalg.lstsq(A, Y, rcond=None)
        return (A @ coef - Y).ravel()

    scale = np.abs(Y).max()
    fit = least_squares(lambda f: residual(f) / scale, np.asarray(freqs, float), x_scale=0.01, xtol=1e-12)
    A = basis(fit.x)
    coef, *_ = np.linalg.lstsq(A, Y, rcond=None)
    k = len(freqs)
    return fit.x, coef[1:1 + k] - 1j * coef[1 + k:]


def spectrum_peaks(t, y, n_peaks, f_min=1.0):
    """The ``n_peaks`` largest peaks of the Blackman-windowed, 8x zero-padded spectrum of y (len(t), m), summed
    over its columns, above ``f_min`` [Hz], in ascending frequency. A peak is the largest value within +-4 / T of
    itself (T the record's span): the window's main lobe is +-3 / T wide, and its side lobes (-58 dB) then never
    count as peaks of their own."""
    y = y - y.mean(axis=0)
    n = 8 * len(t)
    spec = (np.abs(np.fft.rfft(y * np.blackman(len(t))[:, None], n=n, axis=0)) ** 2).sum(axis=1)
    f = np.fft.rfftfreq(n, t[1] - t[0])
    half = int(np.ceil(4.0 / (t[-1] - t[0]) / (f[1] - f[0])))
    peaks = [i for i in range(half, len(f) - half) if f[i] > f_min and spec[i] == spec[i - half:i + half + 1].max()]
    peaks = sorted(peaks, key=lambda i: -spec[i])[:n_peaks]
    return np.sort(f[peaks])


def rod_modes(params, elements_per_10cm: int, duration_s: float = 2.0, tip_speed_mps: float = 0.01,
              n_fit: int = 4) -> dict:
    """The rod's first two in-plane bending modes about its rest shape, root clamped, no gravity, undamped.

    The rod starts in its rest shape with its tip (the last two nodes) moving at ``tip_speed_mps`` along the
    arc's normal: a tap at the tip (a small impulse, ~0.1 mm amplitude: linear), which excites every in-plane
    mode. The recorded curvature of each cell is fitted by sinusoids at the ``n_fit`` largest spectral peaks
    (refined by least squares): the lowest two are the bending modes (the rod's axial modes, its EA = 4 EI / r^2,
    lie above 150 Hz). A mode's shape is the fitted amplitudes of the two segments' bend angles (as PCC's
    (q_1, q_2)), and its curvature along the arc.
    """
    spec = arm_spec(params, elements_per_10cm)
    dt = stable_dt(spec, 0.5)
    pos, directors = arc_shape(spec, spec.rest_kappa_per_m)
    phi_e = element_angles(directors)
    phi_nodes = np.concatenate([phi_e[:1], 0.5 * (phi_e[1:] + phi_e[:-1]), phi_e[-1:]])
    s = (np.arange(spec.n_elements + 1) >= spec.n_elements - 1).astype(float)
    v = tip_speed_mps * s * np.stack([np.sin(phi_nodes), np.zeros_like(s), np.cos(phi_nodes)])
    run = simulate(spec, duration_s, dt, initial_kappa_per_m=spec.rest_kappa_per_m, initial_velocity=v,
                   record_every=max(1, round(2.5e-4 / dt)))
    bends = np.array([segment_bends(spec, a) for a in run.angles])
    cells = np.diff(run.angles, axis=1) / spec.dl  # (len(t), n) curvature of each cell
    peaks = spectrum_peaks(run.t, cells, n_fit)
    freqs, amp = _sinusoid_fit(run.t, np.hstack([bends, cells]), peaks)
    order = np.argsort(freqs)
    freqs, amp = freqs[order], amp[order]
    shapes, kappa, imaginary = [], [], []
    for k in range(2):
        a = amp[k] * np.exp(-1j * np.angle(amp[k][np.abs(amp[k][:2]).argmax()]))  # the larger segment real > 0
        scale = np.abs(a[:2]).max()
        shapes.append(a[:2].real / scale)
        kappa.append(a[2:].real / scale)
        imaginary.append(np.abs(a[:2].imag).max() / scale)
    return {"n_cells": spec.n_cells, "frequencies_Hz": freqs[:2].tolist(), "all_fitted_Hz": freqs.tolist(),
            "shapes": np.array(shapes).T, "kappa_shapes_per_m": np.array(kappa).T,
            "cell_centres_m": (np.arange(spec.n_cells) + 0.5) * spec.dl, "wall_s": run.wall_s,
            "imaginary_part_max": float(max(imaginary))}


def modal_assurance(a, b) -> float:
    """MAC = (a . b)^2 / (|a|^2 |b|^2): 1 for parallel shapes."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float((a @ b) ** 2 / ((a @ a) * (b @ b)))


def pcc_transient(params, t_s, force_A, g: float, q_start, rtol: float = 1e-9) -> dict:
    """Arm 1 of the reduced PCC model, hub clamped level, under gravity g and a tip force history ``force_A(t)``
    (3-vector in A), undamped (the rod has no material damping; both are the same elastic arm): the arm rows of
    B_q q'' = -C_q nu - g_q - K (q - q0) + J_tip^T F with the hub's velocities zero (a clamped hub). Returns the
    curvatures and the tip at the times ``t_s``."""
    from scipy.integrate import solve_ivp

    from smors_drake.model.reduced import ReducedPccModel

    model = ReducedPccModel(params, gravity_mps2=g)

    def rhs(t, x):
        model.set_state(_level_state(params, x[:2], x[2:]))
        h = (model.coriolis() + model.gravity() + model.elastic())[6:8]
        f = model.end_effector_jacobian()[0:3, 6:8].T @ np.asarray(force_A(t), float)  # level hub: A = W
        return np.concatenate([x[2:], np.linalg.solve(model.mass_matrix()[6:8, 6:8], f - h)])

    dt = float(np.min(np.diff(t_s)))
    sol = solve_ivp(rhs, (t_s[0], t_s[-1]), np.concatenate([q_start, [0.0, 0.0]]), t_eval=t_s, rtol=rtol,
                    atol=1e-10, max_step=dt, method="DOP853")
    if not sol.success:
        raise RuntimeError(f"the PCC transient failed: {sol.message}")
    tips = np.array([pcc_tip(params, *q)[0] for q in sol.y[:2].T])
    return {"q": sol.y[:2].T, "tip": tips}


def landing_case(params, elements_per_10cm: int, t_s, force_A_of_t, g: float, settle_s: float = 0.3) -> dict:
    """A landing with the hub clamped level: both models start in their static equilibrium under gravity g and
    take the same tip force history (a real landing's, ``force_A_of_t``, 3-vector in A); undamped (``pcc_transient``).
    Returns the time, the force, both models' segment bends and tips."""
    spec = arm_spec(params, elements_per_10cm)
    q_start = pcc_static(params, 0.0, g)
    start = pcc_cell_curvatures(params, spec, *q_start)
    dt = stable_dt(spec, 0.5)
    grav = gravity_in_arm_frame(0.0, g)
    settled = simulate(spec, settle_s, dt, gravity=grav, damping_per_s=damping_for_statics(spec),
                       initial_kappa_per_m=start)
    t0, t1 = float(t_s[0]), float(t_s[-1])
    every = max(1, round(float(np.min(np.diff(t_s))) / dt))
    run = simulate(spec, t1 - t0, dt, gravity=grav, tip_force=lambda t: force_A_of_t(t + t0),
                   initial_directors_position=(settled.position, settled.directors), record_every=every)
    t_rod = run.t + t0
    pcc = pcc_transient(params, t_rod, force_A_of_t, g, q_start)
    return {"n_cells": spec.n_cells, "t": t_rod, "force": np.array([force_A_of_t(t) for t in t_rod]),
            "rod_bends": np.array([segment_bends(spec, a) for a in run.angles]), "rod_tip": run.tip,
            "pcc_bends": pcc["q"], "pcc_tip": pcc["tip"], "wall_s": run.wall_s}


# ----------------------------------------------------------------------------- more segments
def pcc_chain_static(params, lengths_m, pitch_rad: float = 0.0, g: float = STANDARD_GRAVITY_MPS2, tip_force_A=None,
                     tendon_Nm: float = 0.0) -> dict:
    """A planar PCC arm of any number of segments of ``lengths_m`` (summing to the arm's length, with a boundary
    at the rotor's s = L_1), of the same material: each segment's k = EI / L_seg, rest bend kappa0 L_seg, mass
    rho A L_seg at its chord midpoint (as the PCC plant puts it), the rotor at its s = L_1 boundary, the tip pad
    at the end; the tendon a couple at the tip (tau on every segment's bend). Its static equilibrium by
    minimising the potential energy. Written apart from the reduced model: for two segments it must give
    ``pcc_static`` (the test holds them equal), a hand sum of the same masses."""
    from scipy.optimize import minimize

    s1, s2 = params.segments
    L1, L = s1.length_m, s1.length_m + s2.length_m
    ends = np.cumsum(lengths_m)
    if not (math.isclose(ends[-1], L) and np.any(np.isclose(ends, L1))):
        raise ValueError(f"segments {lengths_m} must sum to {L} m and end one at the rotor, s = {L1} m")
    first = ends <= L1 + 1e-12
    seg = [s1 if f else s2 for f in first]
    EI = np.array([s.bending_stiffness_Nm_per_rad * s.length_m for s in seg])
    k = EI / np.asarray(lengths_m)
    q0 = np.array([s.rest_curvature_rad / s.length_m * Ls for s, Ls in zip(seg, lengths_m, strict=True)])
    m = np.array([s.mass_kg / s.length_m * Ls for s, Ls in zip(seg, lengths_m, strict=True)])
    rotor_at = int(np.flatnonzero(np.isclose(ends, L1))[0])
    grav = gravity_in_arm_frame(pitch_rad, g)[[0, 2]]
    F = np.zeros(2) if tip_force_A is None else np.asarray(tip_force_A, float)[[0, 2]]

    def points(q):
        """(chord midpoints, segment ends) in (x, z) of A."""
        phi, p, mids, ends_p = 0.0, np.zeros(2), [], []
        for qi, Li in zip(q, lengths_m, strict=True):
            c = Li * (np.sinc(qi / (2 * math.pi)))  # chord L sinc(q/2), numpy's sinc(x) = sin(pi x)/(pi x)
            d = np.array([math.cos(phi + qi / 2), -math.sin(phi + qi / 2)])
            mids.append(p + 0.5 * c * d)
            p = p + c * d
            ends_p.append(p)
            phi += qi
        return np.array(mids), np.array(ends_p)

    def energy(q):
        mids, ends_p = points(q)
        U = 0.5 * np.sum(k * (q - q0) ** 2) - tendon_Nm * np.sum(q)
        U -= m @ (mids @ grav) + params.rotor.mass_kg * ends_p[rotor_at] @ grav
        U -= params.soft_arm.tip_mass_kg * ends_p[-1] @ grav + F @ ends_p[-1]
        return U

    q = minimize(energy, q0 + tendon_Nm / k, method="BFGS", options={"gtol": 1e-10}).x
    h = 1e-6  # judged by the residual generalised force, not by BFGS's own flag (it stops on lost precision)
    residual = max(abs(energy(q + h * e) - energy(q - h * e)) / (2 * h) for e in np.eye(len(q)))
    _, ends_p = points(q)
    return {"q_rad": q, "tip_xz_m": ends_p[-1], "tip_angle_rad": float(np.sum(q)), "converged": residual < 1e-7,
            "residual_Nm": float(residual),
            "rest_tip_xz_m": points(q0)[1][-1], "rest_tip_angle_rad": float(np.sum(q0))}


# ----------------------------------------------------------------------------- hover: the rotor's own thrust
def hover_case(params, elements_per_10cm: int, g: float = STANDARD_GRAVITY_MPS2, duration_s: float = 0.5) -> dict:
    """Arm 1 in the hover trim (``smors_drake.model.trim``, hub level, tips at their rest depth): its rotor's
    thrust f_1 along the tilted propeller axis and its drag torque at s = L_1, its tendon's hover torque tau_1 at
    the tip, gravity. PCC's arm 1 is the trim's (its arm rows of h = G u hold by the trim). The rod takes the same
    loads (a follower thrust: ``simulate``'s ``rotor_thrust``) and settles. The thrust's part along y of A,
    f sin(alpha) (out of the arm's bending plane), bends and twists the rod sideways; PCC's arm is rigid out of
    its plane. Compared: the rotor's position and its thrust axis (what the controller's allocation relies on),
    and the tip."""
    from smors_drake import pcc
    from smors_drake.model.trim import solve_hover_trim

    trim = solve_hover_trim(params, np.zeros(3), [1.0, 0.0, 0.0, 0.0], gravity_mps2=g)
    q1, q2 = (float(v) for v in trim.state.q_arms[:2])
    f1, tau1 = float(trim.u[0]), float(trim.u[6])
    alpha = params.rotor.tilt_rad
    drag = pcc.propeller_spin_sign(1) * params.rotor.drag_torque_ratio_m
    s1 = params.segments[0]
    T1 = pcc.segment_transform(q1, s1.length_m)
    p_rotor_pcc = np.asarray(pcc.planar_position_to_arm(T1), float)
    axis_pcc = pcc.rot_y(q1) @ pcc.rot_x(-alpha) @ np.array([0.0, 0.0, 1.0])
    p_tip_pcc = pcc_tip(params, q1, q2)[0]

    spec = arm_spec(params, elements_per_10cm)
    n1 = round(s1.length_m / spec.dl)
    start = pcc_cell_curvatures(params, spec, q1, q2)
    run = simulate(spec, duration_s, stable_dt(spec, 0.5), gravity=gravity_in_arm_frame(0.0, g),
                   damping_per_s=damping_for_statics(spec), initial_kappa_per_m=start, tendon_Nm=tau1,
                   rotor_thrust=(f1, alpha, drag))
    p_rotor_rod = 0.5 * (run.position[:, n1] + run.position[:, n1 + 1])
    axis_rod = run.directors[:, :, n1].T @ np.array([math.cos(alpha), -math.sin(alpha), 0.0])
    L = spec.length_m
    bends = segment_bends(spec, run.angles[-1])
    axis_angle = math.degrees(math.acos(min(1.0, float(axis_pcc @ axis_rod))))
    return {
        "pcc": {"q1_rad": q1, "q2_rad": q2, "thrust_N": f1, "tendon_Nm": tau1, "rotor_m": p_rotor_pcc.tolist(),
                "tip_m": p_tip_pcc.tolist(), "thrust_axis": axis_pcc.tolist()},
        "continuum": {"n_cells": spec.n_cells, "q1_rad": bends[0], "q2_rad": bends[1],
                      "rotor_m": p_rotor_rod.tolist(), "tip_m": run.tip[-1].tolist(),
                      "thrust_axis": axis_rod.tolist(), "rotor_out_of_plane_m": float(p_rotor_rod[1]),
                      "tip_out_of_plane_m": float(run.tip[-1][1]), "residual_speed_mps": run.max_speed,
                      "wall_s": run.wall_s},
        "relative_error": {"rotor_position_per_L1": float(np.linalg.norm(p_rotor_pcc - p_rotor_rod)) / s1.length_m,
                           "tip_position_per_arm_length": float(np.linalg.norm(p_tip_pcc - run.tip[-1])) / L,
                           "thrust_axis_angle_deg": axis_angle,
                           "q1": abs(q1 - bends[0]) / abs(bends[0])},
    }
