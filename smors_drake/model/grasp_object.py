"""The free object of a grasp scenario (issue #24) and the contact geometry a grasp needs.

The object is a free rigid body in its own model instance, added to the MultibodyPlant after the vehicle,
so the vehicle's coordinates stay the plant's leading ones and every consumer of the vehicle's state reads
its instance (``SmorsPlantHandles.state_output_port``). It touches the ground and the vehicle through
Drake's hydroelastic contact: the object is compliant, so it may touch the rigid ground and every
compliant vehicle geometry (tip pads, hub, rotor discs and the soft segments' capsules below).

**The segments touch along their chords, not their arcs.** Each soft segment gets two compliant capsules
of the beam's radius, one on each chord-end body (``base`` and ``chord_end``), each as long as the rest
chord's half. A rigid body cannot bend, so the capsules lie on the chord, which is inside the arc (on the
side of its centre of curvature) by up to the sagitta L (1 - cos(q/2)) / q ~ L q / 8: 6 mm for segment 1
at q = 0.5, 30 mm for a 0.25 m segment 2 curled to q = 1.9 rad. The grasp holds the object on the tip
pads, which are exact; where a chord touches the object the real arc would touch it later, or not at all,
so the chords over-report the arms' contact (``object_contact`` counts the tips' contacts apart). The
capsules touch the object only: they are filtered against the ground (the reduced model and the jump
have no segment-ground contact either).
"""

import dataclasses
import math

import numpy as np
from pydrake.geometry import (
    AddCompliantHydroelasticProperties,
    AddContactMaterial,
    Capsule,
    CollisionFilterDeclaration,
    GeometrySet,
    ProximityProperties,
    Sphere,
)
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import CoulombFriction
from pydrake.multibody.tree import SpatialInertia, UnitInertia

from smors_drake.model.geometry import compliant_properties
from smors_drake.yaml_io import spec

OBJECT_SHAPES = ("none", "sphere")
OBJECT_RGBA = np.array([0.2, 0.65, 0.3, 1.0])


@dataclasses.dataclass
class GraspObject:
    """A free object resting on the ground (a scenario's ``object:``; ``shape: none``, the default: no object).

    The defaults are the recommended object of the loaded caging map (analysis/caging_map.py --loaded on
    diagrams/vehicles/grasp.yaml): a sphere of 110 mm radius and 0.33 kg, half the largest mass the grasp
    vehicle holds there in hover.
    """

    shape: str = spec("none", choices=OBJECT_SHAPES)
    # m: the loaded map's recommended radius (caged with a +-13.7 mm band on the grasp vehicle)
    radius_m: float = spec(0.11, lo=0.01, hi=1.0)
    # kg: a hollow ball (a 110 mm plastic ball with a filled core); half the 0.66 kg the map holds
    mass_kg: float = spec(0.33, lo=0.001, hi=50.0)
    # "shell" (a ball: I = 2/3 m R^2) or "solid" (I = 2/5 m R^2)
    inertia: str = spec("shell", choices=("shell", "solid"))
    # m, the centre's x, y on the ground (it rests at z = radius_m)
    position_m: list[float] = spec(factory=lambda: [0.0, 0.0], length=2, lo=-1000.0, hi=1000.0)
    # Coulomb friction of the object's surface; Drake combines it with the vehicle's (0.8) as
    # 2 mu_1 mu_2 / (mu_1 + mu_2): 0.6 (plastic) gives 0.69 against the rubber tips
    static_friction: float = spec(0.6, lo=0.0, hi=2.0)
    dynamic_friction: float = spec(0.6, lo=0.0, hi=2.0)
    # Pa: a stiff foam or thick-walled plastic ball seen through its skin (the tips are 5e5)
    hydroelastic_modulus_Pa: float = spec(1.0e6, lo=1e4, hi=1e9)
    # m: resolution hint of its compliant mesh, a fifth of the radius (finer than 5 mm meshes a 0.1 m ball in
    # hundreds of thousands of tetrahedra)
    mesh_resolution_m: float = spec(0.02, lo=0.005, hi=0.5)
    hunt_crossley_dissipation_s_per_m: float = spec(2.0, lo=0.0, hi=100.0)  # s/m, as the vehicle's contacts

    @property
    def present(self) -> bool:
        """Whether the scenario has an object (``shape`` not "none")."""
        return self.shape != "none"

    def rest_position_m(self) -> np.ndarray:
        """The centre of the object at rest on the ground (m, W)."""
        return np.array([self.position_m[0], self.position_m[1], self.radius_m])

    def spatial_inertia(self) -> SpatialInertia:
        """Its mass and inertia about its centre (a shell or a solid sphere)."""
        unit = (UnitInertia.HollowSphere if self.inertia == "shell" else UnitInertia.SolidSphere)(self.radius_m)
        return SpatialInertia(self.mass_kg, np.zeros(3), unit)


def add_grasp_object(handles, obj: GraspObject) -> None:
    """The object as a free body of its own model instance (before ``Finalize``), at rest on the ground."""
    plant = handles.plant
    instance = plant.AddModelInstance("object")
    body = plant.AddRigidBody("object", instance, obj.spatial_inertia())
    props = ProximityProperties()
    AddCompliantHydroelasticProperties(obj.mesh_resolution_m, obj.hydroelastic_modulus_Pa, props)
    AddContactMaterial(dissipation=obj.hunt_crossley_dissipation_s_per_m,
                       point_stiffness=obj.hydroelastic_modulus_Pa * obj.mesh_resolution_m,
                       friction=CoulombFriction(obj.static_friction, obj.dynamic_friction), properties=props)
    shape = Sphere(obj.radius_m)
    plant.RegisterCollisionGeometry(body, RigidTransform(), shape, "object_collision", props)
    plant.RegisterVisualGeometry(body, RigidTransform(), shape, "object_visual", OBJECT_RGBA)
    plant.SetDefaultFloatingBaseBodyPose(body, RigidTransform(obj.rest_position_m()))
    handles.object_body, handles.object_instance = body, instance


def register_segment_collision(handles) -> None:
    """Two compliant capsules of the beam radius on each soft segment's chord (module docstring)."""
    plant, params = handles.plant, handles.params
    contact = params.contact
    radius = params.soft_arm.beam_radius_m
    props = compliant_properties(contact.tip_hydroelastic_modulus_Pa, radius / 2, contact)
    for s in handles.segments:
        d0 = max(s.rest_chord_half_m, 1e-3)
        half = Capsule(radius, d0)
        on_base = RigidTransform(RotationMatrix.MakeYRotation(math.pi / 2), [d0 / 2, 0, 0])
        on_end = RigidTransform(RotationMatrix.MakeYRotation(math.pi / 2), [-d0 / 2, 0, 0])
        pre = f"arm{s.arm}_seg{s.j}"
        plant.RegisterCollisionGeometry(s.base_body, on_base, half, f"{pre}_collision_a", props)
        plant.RegisterCollisionGeometry(s.chord_end_body, on_end, half, f"{pre}_collision_b", props)


def segment_collision_ids(handles) -> list:
    """The segments' capsule geometry ids (``register_segment_collision``)."""
    inspector = handles.scene_graph.model_inspector()
    plant, ids = handles.plant, []
    for s in handles.segments:
        for body in (s.base_body, s.chord_end_body):
            ids.extend(g for g in plant.GetCollisionGeometriesForBody(body)
                       if "_collision_" in inspector.GetName(g))
    return ids


def exclude_segment_ground_contact(handles) -> None:
    """The segments' capsules touch the object only (after ``Finalize``)."""
    plant, sg = handles.plant, handles.scene_graph
    ground = plant.GetCollisionGeometriesForBody(plant.world_body())
    sg.collision_filter_manager().Apply(CollisionFilterDeclaration().ExcludeBetween(
        GeometrySet(segment_collision_ids(handles)), GeometrySet(ground)))


def object_geometry_ids(handles) -> set:
    """The object's collision geometry ids (empty without an object)."""
    return set(handles.plant.GetCollisionGeometriesForBody(handles.object_body)) if handles.object_body else set()

