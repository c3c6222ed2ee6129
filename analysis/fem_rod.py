"""A soft arm as a Drake deformable (FEM) body: a second continuum reference for the passive static cases (issue #25).

analysis/cosserat_rod.py is the first continuum reference (a PyElastica Cosserat rod). This module builds the
same arm as a volumetric finite-element body in Drake's own DeformableModel and settles it to static equilibrium
under gravity, so the Cosserat number can be checked by an independent model of a different kind (3-D elasticity
with linear tetrahedra, no beam assumptions).

Frame and signs are those of cosserat_rod.py: the arm frame A with its origin at the arm root, x along the unbent
arm, z up (gravity along -z with the hub level), bending about y; a curvature q > 0 curls the arm downwards.

The mapping from the vehicle's parameters (``smors_drake.params.load_vehicle()``), as in cosserat_rod.py:

* cross-section: a *square* of the same second moment as the circle of radius ``beam_radius_m``:
  side a = (3 pi)^(1/4) r (a^4 / 12 = pi r^4 / 4), because a structured hex grid meshes a square exactly; the
  area a^2 = 3.07 r^2 differs from pi r^2, so the density is set from the area actually meshed (below) and the line
  density and EI are both exactly those of the arm;
* Young's modulus E = EI / I with EI = k_i L_i and I = pi r^4 / 4;
* density rho = (m_i / L_i) / a^2 (the segment's line density over the meshed area);
* Poisson's ratio NU = 0 (module constant). Euler-Bernoulli's EI does not depend on it, and at 0 the 3-D beam is
  closest to the 1-D rod: no anticlastic bending, no stiffening at the clamped root face that cannot contract, and
  no Poisson locking of the linear tetrahedra (measured on the 70 x 4 x 4 mesh: -16.8% at 0, -20.4% at 0.3,
  -39.5% at 0.45 against the closed form). With nu = 0 the bent beam does not vary across its width, so two
  mirrored cells across (``n_width``) suffice and the refinement goes along the arc and through the depth;
* rest shape: the mesh *is* the rest shape, built along the PCC rest arcs (curvature q0_i / L_i per segment);
* root clamped: Drake's wall boundary condition (zero displacement, a Dirichlet condition on the FEM nodes) on
  every vertex of the root face x = 0;
* the rotor (``rotor.mass_kg``) at s = L_1 and the tip pad (``soft_arm.tip_mass_kg``) at s = L: each a small
  free rigid body (a solid sphere of that mass, centred on the beam's axis) held by Drake's fixed constraint to
  every vertex of the cross-section at that arc length (the PCC plant also puts the rotor at the end of segment 1);
* the static equilibrium: a discrete SAP plant (deformables need it) with mass damping, advanced until the tip
  stops moving.

Drake's DeformableModel holds one material (E, nu, rho) per deformable body. Both segments of the default vehicle
have EI = 1.2 N m^2 and 0.3 kg/m; a vehicle whose segments differ is refused (two deformable bodies cannot be
joined to each other in Drake 1.51, only to rigid bodies).

Measured (pydrake 1.51.1, 2 shared cores), the uniform cantilever of the arm (L = 0.35 m, EI = 1.2 N m^2,
0.3 kg/m) under its own weight against w L^4 / (8 EI) = 4.600 mm, cells along x depth x width:
70 x 8 x 2: -9.79% (Drake 6 s); 140 x 16 x 2: -2.44% (11 s); 280 x 16 x 2: -0.98% (29 s); and by
``linear_static_tip`` on the same meshes (Drake's settled tip equals it to <= 1e-4 wherever both ran):
280 x 32: -0.41%, 560 x 16: -0.61%, 560 x 32: -0.03%. Linear tetrahedra are too stiff in bending until the cells
are small along the arc *and* through the depth. The default arm under gravity, hub level, tip displacement from
the rest shape: 6.51 mm (20 cells / 10 cm x 8 deep), 7.04 mm (40 x 16, Drake 70 s), 7.15 mm (80 x 16, Drake
163 s), and by the direct solve 7.19 mm (80 x 32), 7.18 mm (160 x 16), 7.22 mm (160 x 32); the Cosserat rod
(cosserat_rod.gravity_case, 10 cells / 10 cm) gives 7.145 mm and PCC 6.579 mm.

Drake's registration takes a Shape, not a VolumeMesh: the tetrahedral mesh is generated here and handed to Drake
as the contents of a legacy-ASCII .vtk file in memory (``Mesh(InMemoryMesh(MemoryFile(..., ".vtk", ...)))``), which
Drake uses as given (no remeshing: ``resolution_hint`` is ignored for a Mesh).
"""

import dataclasses
import math
import time

import numpy as np

from smors_drake.params import STANDARD_GRAVITY_MPS2

NU = 0.0  # Poisson's ratio (module docstring)
SIDE_PER_RADIUS = (3.0 * math.pi) ** 0.25  # square of the circle's second moment


@dataclasses.dataclass
class BeamSpec:
    """A planar beam over the arc [0, L] on a structured grid: n_along cells along the arc (cell length L / n_along),
    n_width cells across the square section of side ``side_m`` along y (the bending axis) and n_depth along the
    section's normal (in the bending plane). Per-cell arrays are along the arc."""

    length_m: float
    side_m: float
    EI_Nm2: float
    line_density_kg_per_m: float
    rest_kappa_per_m: np.ndarray  # (n_along,) rest curvature, q > 0 sense (downwards)
    point_masses: dict  # arc length s [m], a multiple of the cell length -> mass [kg]
    n_width: int = 2
    n_depth: int = 8

    @property
    def n_along(self) -> int:
        return len(self.rest_kappa_per_m)

    @property
    def dl(self) -> float:
        return self.length_m / self.n_along

    @property
    def second_moment_m4(self) -> float:
        return self.side_m ** 4 / 12.0

    @property
    def youngs_modulus_Pa(self) -> float:
        return self.EI_Nm2 / self.second_moment_m4

    @property
    def density_kg_m3(self) -> float:
        return self.line_density_kg_per_m / self.side_m ** 2


def centreline(spec: BeamSpec):
    """(positions (n_along + 1, 3), tangent angles below x (n_along + 1,)) of the rest centre line at the cell
    boundaries, each cell an exact arc of its curvature."""
    n = spec.n_along
    dl = spec.dl
    phi = np.concatenate([[0.0], np.cumsum(spec.rest_kappa_per_m * dl)])
    p = np.zeros((n + 1, 3))
    for k in range(n):
        kap, a, b = spec.rest_kappa_per_m[k], phi[k], phi[k + 1]
        if abs(kap) < 1e-12:
            step = dl * np.array([math.cos(a), 0.0, -math.sin(a)])
        else:  # integral of (cos phi, 0, -sin phi) ds over the arc
            step = np.array([math.sin(b) - math.sin(a), 0.0, math.cos(b) - math.cos(a)]) / kap
        p[k + 1] = p[k] + step
    return p, phi


def beam_mesh(spec: BeamSpec):
    """The tetrahedral mesh of the beam: (vertices (N, 3), tetrahedra (M, 4) with positive volume, the arc-length
    index of each vertex (N,)). A structured (n_along x n_depth x n_width) hex grid over the swept square section,
    each hex split into 6 tetrahedra along its main diagonal (the Kuhn split: conforming between neighbours)."""
    n, nd, nw = spec.n_along, spec.n_depth, spec.n_width
    c, phi = centreline(spec)
    uw = np.linspace(-0.5, 0.5, nw + 1) * spec.side_m  # across, along y
    ud = np.linspace(-0.5, 0.5, nd + 1) * spec.side_m  # along the section's normal
    verts, arc = [], []
    for k in range(n + 1):
        normal = np.array([math.sin(phi[k]), 0.0, math.cos(phi[k])])  # z turned with the tangent
        for j in range(nd + 1):
            for i in range(nw + 1):
                verts.append(c[k] + uw[i] * np.array([0.0, 1.0, 0.0]) + ud[j] * normal)
                arc.append(k)
    verts = np.array(verts)

    def vid(k, j, i):
        return (k * (nd + 1) + j) * (nw + 1) + i

    # Kuhn split of the unit cube: each permutation of the axes gives the path 000 -> 111 of one tetrahedron.
    perms = [(0, 1, 2), (0, 2, 1), (1, 0, 2), (1, 2, 0), (2, 0, 1), (2, 1, 0)]
    tets = []
    for k in range(n):
        for j in range(nd):
            for i in range(nw):
                # With n_width even, the cells of the +y half are split as the mirror image of the -y half's, so
                # the mesh is symmetric about y = 0 (conforming: the mirror plane's faces map onto themselves) and a
                # load in the x-z plane cannot push the beam sideways through the split's anisotropy.
                mirror = nw % 2 == 0 and i >= nw // 2
                for perm in perms:
                    corner = [0, 0, 0]
                    path = [vid(k, j, i + mirror)]
                    for axis in perm:
                        corner[axis] += 1
                        ci = 1 - corner[2] if mirror else corner[2]
                        path.append(vid(k + corner[0], j + corner[1], i + ci))
                    tets.append(path)
    tets = np.array(tets)
    a, b, cc, d = (verts[tets[:, r]] for r in range(4))
    vol = np.einsum("ij,ij->i", b - a, np.cross(cc - a, d - a))
    flip = vol < 0
    tets[flip, 1], tets[flip, 2] = tets[flip, 2].copy(), tets[flip, 1].copy()
    return verts, tets, np.array(arc)


def vtk_contents(verts: np.ndarray, tets: np.ndarray) -> str:
    """A legacy-ASCII VTK unstructured grid of tetrahedra (cell type 10), as Drake reads a volume mesh."""
    lines = ["# vtk DataFile Version 3.0", "smors soft arm", "ASCII", "DATASET UNSTRUCTURED_GRID",
             f"POINTS {len(verts)} double"]
    lines += [f"{x:.17g} {y:.17g} {z:.17g}" for x, y, z in verts]
    lines.append(f"CELLS {len(tets)} {5 * len(tets)}")
    lines += [f"4 {a} {b} {c} {d}" for a, b, c, d in tets]
    lines.append(f"CELL_TYPES {len(tets)}")
    lines += ["10"] * len(tets)
    return "\n".join(lines) + "\n"


def uniform_cantilever(params, n_along: int, n_depth: int, n_width: int = 2, tip_mass_kg: float = 0.0) -> BeamSpec:
    """The closed-form check's beam: straight, of the arm's whole length, with segment 1's EI and line density."""
    s1, s2 = params.segments
    L = s1.length_m + s2.length_m
    return BeamSpec(length_m=L, side_m=SIDE_PER_RADIUS * params.soft_arm.beam_radius_m,
                    EI_Nm2=s1.bending_stiffness_Nm_per_rad * s1.length_m,
                    line_density_kg_per_m=s1.mass_kg / s1.length_m, rest_kappa_per_m=np.zeros(n_along),
                    point_masses={L: tip_mass_kg} if tip_mass_kg > 0 else {}, n_width=n_width, n_depth=n_depth)


def arm_spec(params, cells_per_10cm: int, n_depth: int, n_width: int = 2) -> BeamSpec:
    """Soft arm 1 of ``params`` pre-curved along its PCC rest arcs, with the rotor at s = L_1 and the tip pad at L.
    Both segment lengths must be multiples of the cell (0.1 m / cells_per_10cm)."""
    s1, s2 = params.segments
    ei = [s.bending_stiffness_Nm_per_rad * s.length_m for s in (s1, s2)]
    mu = [s.mass_kg / s.length_m for s in (s1, s2)]
    if not (math.isclose(ei[0], ei[1], rel_tol=1e-9) and math.isclose(mu[0], mu[1], rel_tol=1e-9)):
        raise ValueError(f"one Drake deformable body has one material: the segments' EI {ei} N m^2 and line "
                         f"densities {mu} kg/m must be equal")
    dl = 0.1 / cells_per_10cm
    n1, n2 = round(s1.length_m / dl), round(s2.length_m / dl)
    if not (math.isclose(n1 * dl, s1.length_m) and math.isclose(n2 * dl, s2.length_m)):
        raise ValueError(f"segment lengths {s1.length_m}, {s2.length_m} m are not multiples of the cell {dl} m")
    L = s1.length_m + s2.length_m
    kappa = np.concatenate([np.full(n1, s1.rest_curvature_rad / s1.length_m),
                            np.full(n2, s2.rest_curvature_rad / s2.length_m)])
    return BeamSpec(length_m=L, side_m=SIDE_PER_RADIUS * params.soft_arm.beam_radius_m, EI_Nm2=ei[0],
                    line_density_kg_per_m=mu[0], rest_kappa_per_m=kappa,
                    point_masses={s1.length_m: params.rotor.mass_kg, L: params.soft_arm.tip_mass_kg},
                    n_width=n_width, n_depth=n_depth)


@dataclasses.dataclass
class FemResult:
    tip_m: np.ndarray  # (3,) centroid of the tip face's vertices in A, settled
    rest_tip_m: np.ndarray  # (3,) the same in the rest (reference) mesh
    n_vertices: int
    n_tetrahedra: int
    sim_time_s: float
    residual_step_m: float  # how far the tip moved in the last step
    wall_s: float

    @property
    def tip_displacement_m(self) -> float:
        return float(np.linalg.norm(self.tip_m - self.rest_tip_m))


def build(spec: BeamSpec, gravity_A=(0.0, 0.0, -STANDARD_GRAVITY_MPS2), time_step_s: float = 5e-3,
          damping_per_s: float | None = None, material: str = "linear", nu: float = NU):
    """(diagram, plant, deformable body id, tip-face vertex indices, rest vertices) of the beam clamped at its root
    face, in a discrete SAP plant with gravity ``gravity_A``. ``damping_per_s``: Drake's mass damping coefficient
    (default: twice the uniform cantilever's first natural angular frequency, so the first mode is about
    critically damped)."""
    from pydrake.common import MemoryFile
    from pydrake.geometry import AddContactMaterial, Box, GeometryInstance, InMemoryMesh, Mesh, ProximityProperties
    from pydrake.math import RigidTransform, RotationMatrix
    from pydrake.multibody.fem import DeformableBodyConfig, MaterialModel
    from pydrake.multibody.plant import AddMultibodyPlant, CoulombFriction, MultibodyPlantConfig
    from pydrake.multibody.tree import SpatialInertia
    from pydrake.systems.framework import DiagramBuilder

    verts, tets, arc = beam_mesh(spec)
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(MultibodyPlantConfig(time_step=time_step_s, discrete_contact_approximation="sap"),
                                 builder)
    plant.mutable_gravity_field().set_gravity_vector(np.asarray(gravity_A, float))

    if damping_per_s is None:
        omega1 = 1.8751 ** 2 * math.sqrt(spec.EI_Nm2 / (spec.line_density_kg_per_m * spec.length_m ** 4))
        damping_per_s = 2.0 * omega1
    config = DeformableBodyConfig()
    config.set_youngs_modulus(spec.youngs_modulus_Pa)
    config.set_poissons_ratio(nu)
    config.set_mass_density(spec.density_kg_m3)
    config.set_mass_damping_coefficient(damping_per_s)
    config.set_stiffness_damping_coefficient(0.0)
    config.set_material_model({"linear": MaterialModel.kLinear, "corotated": MaterialModel.kCorotated,
                               "linear_corotated": MaterialModel.kLinearCorotated}[material])
    mesh = Mesh(InMemoryMesh(mesh_file=MemoryFile(vtk_contents(verts, tets), ".vtk", "smors_arm.vtk")))
    model = plant.mutable_deformable_model()
    instance = GeometryInstance(RigidTransform(), mesh, "arm")
    # The SAP driver needs the deformable geometry registered for proximity (it touches nothing here).
    props = ProximityProperties()
    AddContactMaterial(friction=CoulombFriction(0.5, 0.5), properties=props)
    instance.set_proximity_properties(props)
    body_id = model.RegisterDeformableBody(instance, config, spec.dl)
    body = model.GetMutableBody(body_id)
    if body.num_dofs() != 3 * len(verts):
        raise RuntimeError(f"Drake remeshed the beam: {body.num_dofs() // 3} vertices, {len(verts)} given")
    # Clamp: the root face is the plane x = 0 (the rest shape starts along x); vertices with x < dl/4 are fixed.
    body.SetWallBoundaryCondition(np.array([0.25 * spec.dl, 0.0, 0.0]), np.array([1.0, 0.0, 0.0]))

    c, phi = centreline(spec)
    for n_mass, (s, mass) in enumerate(sorted(spec.point_masses.items())):
        k = round(s / spec.dl)
        if not math.isclose(k * spec.dl, s, abs_tol=1e-12):
            raise ValueError(f"point mass at s = {s} m is not on a cell boundary (cell {spec.dl} m)")
        r = 0.25 * spec.side_m
        rigid = plant.AddRigidBody(f"point_mass_{n_mass}", SpatialInertia.SolidSphereWithMass(mass, r))
        X_WB = RigidTransform(RotationMatrix.MakeYRotation(phi[k]), c[k])  # B's x along the rest tangent
        plant.SetDefaultFloatingBaseBodyPose(rigid, X_WB)
        # The cross-section at s: a box thin along the tangent that holds exactly that layer of vertices.
        body.AddFixedConstraint(rigid, X_WB.inverse(), Box(0.25 * spec.dl, 1.5 * spec.side_m, 1.5 * spec.side_m),
                                RigidTransform())
    plant.Finalize()
    diagram = builder.Build()
    tip_face = np.flatnonzero(arc == spec.n_along)
    return diagram, plant, body_id, tip_face, verts


def settle(spec: BeamSpec, gravity_A=(0.0, 0.0, -STANDARD_GRAVITY_MPS2), time_step_s: float | None = None,
           damping_per_s: float | None = None, material: str = "linear", nu: float = NU,
           max_time_s: float = 20.0, tol_mps: float = 2.5e-6) -> FemResult:
    """Advance the clamped beam under gravity until its tip's mean speed over one step is below ``tol_mps``.

    ``time_step_s``: by default 0.02 s for a bare beam and 0.2 s when point masses hang on it. The settled state is
    only a static equilibrium for the bare beam: with a rigid body held by SAP's fixed constraint, Drake 1.51 settles
    to a state that still carries a steady velocity field in the beam's vertices and transmits less than the body's
    weight, by an error that falls roughly as 1 / time step (measured for a 0.1 kg tip mass on the 70 x 8 mesh
    against a direct static solve of the same mesh, ``linear_static_tip``: -4.3% of the tip load's deflection at
    0.01 s, -0.8% at 0.05 s, -0.25% at 0.1 s, -0.06% at 0.2 s). Large steps are harmless for statics: the
    integrator is implicit, and the answer is the fixed point."""
    from pydrake.systems.analysis import Simulator

    if time_step_s is None:
        time_step_s = 0.2 if spec.point_masses else 0.02
    t0 = time.perf_counter()
    diagram, plant, body_id, tip_face, verts = build(spec, gravity_A, time_step_s, damping_per_s, material, nu)
    sim = Simulator(diagram)
    plant_context = plant.GetMyContextFromRoot(sim.get_mutable_context())
    body = plant.deformable_model().GetBody(body_id)

    def tip():
        return body.GetPositions(plant_context)[:, tip_face].mean(axis=1)

    sim.Initialize()
    prev, change = tip(), math.inf
    for steps in range(1, max(2, round(max_time_s / time_step_s)) + 1):
        sim.AdvanceTo((steps + 0.5) * time_step_s)  # mid-step targets: exactly one more discrete update each
        now = tip()
        change = float(np.linalg.norm(now - prev))
        prev = now
        if change < tol_mps * time_step_s and steps > 5:
            break
    t = sim.get_context().get_time()
    return FemResult(tip_m=prev, rest_tip_m=verts[tip_face].mean(axis=0), n_vertices=len(verts),
                     n_tetrahedra=len(beam_mesh(spec)[1]), sim_time_s=t, residual_step_m=change,
                     wall_s=time.perf_counter() - t0)


def linear_static_tip(spec: BeamSpec, gravity_A=(0.0, 0.0, -STANDARD_GRAVITY_MPS2), tip_force_N=(0.0, 0.0, 0.0),
                      nu: float = NU) -> np.ndarray:
    """An independent check of Drake's settled answer, not a reference of its own: the tip-face centroid's
    displacement (3,) [m] of the *same* mesh and material in small-strain linear elasticity, solved directly
    (K u = f, scipy) with the same clamp, under the beam's own weight (a linear tetrahedron's weight split equally
    over its four vertices, exactly as its consistent load), each point mass's weight and ``tip_force_N`` spread
    equally over the vertices of their cross-sections (Drake holds each section rigid instead: a local difference)."""
    import scipy.sparse as sparse
    import scipy.sparse.linalg as sparse_linalg

    verts, tets, arc = beam_mesh(spec)
    E = spec.youngs_modulus_Pa
    lam, mu = E * nu / ((1 + nu) * (1 - 2 * nu)), E / (2 * (1 + nu))
    D = np.zeros((6, 6))
    D[:3, :3] = lam
    D[range(3), range(3)] += 2 * mu
    D[3:, 3:] = mu * np.eye(3)
    n = 3 * len(verts)
    M = np.concatenate([np.ones((len(tets), 4, 1)), verts[tets]], axis=2)  # (T, 4, 4)
    vol = np.linalg.det(M) / 6.0
    grad = np.linalg.inv(M)[:, 1:, :]  # (T, 3, 4) shape-function gradients
    B = np.zeros((len(tets), 6, 12))
    for a in range(4):
        gx, gy, gz = grad[:, 0, a], grad[:, 1, a], grad[:, 2, a]
        c = 3 * a
        B[:, 0, c], B[:, 1, c + 1], B[:, 2, c + 2] = gx, gy, gz
        B[:, 3, c], B[:, 3, c + 1] = gy, gx
        B[:, 4, c + 1], B[:, 4, c + 2] = gz, gy
        B[:, 5, c], B[:, 5, c + 2] = gz, gx
    Ke = vol[:, None, None] * np.einsum("tji,jk,tkl->til", B, D, B)
    dofs = (3 * tets[:, :, None] + np.arange(3)).reshape(len(tets), 12)
    rows, cols = np.repeat(dofs, 12, axis=1), np.tile(dofs, (1, 12))
    f = np.zeros(n)
    np.add.at(f, dofs, np.tile(np.asarray(gravity_A, float), 4)[None, :] * (spec.density_kg_m3 * vol / 4.0)[:, None])
    tip_face = np.flatnonzero(arc == spec.n_along)
    loads = [(spec.n_along, np.asarray(tip_force_N, float))]
    loads += [(round(s_m / spec.dl), mass * np.asarray(gravity_A, float)) for s_m, mass in spec.point_masses.items()]
    for k, force in loads:
        section = np.flatnonzero(arc == k)
        for v in section:
            f[3 * v:3 * v + 3] += force / len(section)
    K = sparse.csr_matrix((Ke.ravel(), (rows.ravel(), cols.ravel())), shape=(n, n))
    free = np.repeat(verts[:, 0] >= 0.25 * spec.dl, 3)  # the clamp of ``build``
    u = np.zeros(n)
    u[free] = sparse_linalg.spsolve(K[free][:, free].tocsc(), f[free])
    return u.reshape(-1, 3)[tip_face].mean(axis=0)
