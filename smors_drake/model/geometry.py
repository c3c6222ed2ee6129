"""Visual and collision geometry of SMORS and the ground, and their contact properties.

Kept apart from the dynamics (bodies, joints: ``model.plant``), as Drake's quadrotor
example keeps ``QuadrotorGeometry``. Registration order is that of the bodies (hub, rigid
arms, then each soft arm's segments root to tip), which fixes the geometry ids.

Contact: compliant hydroelastic tips, hub and rotor discs against a rigid half-space;
the vehicle's own geometries never collide with each other.
"""

import math

import numpy as np
from pydrake.geometry import (
    AddCompliantHydroelasticProperties,
    AddContactMaterial,
    AddRigidHydroelasticProperties,
    Box,
    Capsule,
    CollisionFilterDeclaration,
    Cylinder,
    GeometrySet,
    HalfSpace,
    ProximityProperties,
    Sphere,
)
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import CoulombFriction

from smors_drake import pcc
from smors_drake.params import VehicleParams

# Colours (RGBA) for the visual geometry.
HUB_RGBA = np.array([0.15, 0.15, 0.15, 1.0])
SOFT_RGBA = np.array([0.95, 0.55, 0.1, 1.0])
ROTOR_RGBA = np.array([0.3, 0.5, 0.9, 0.5])
TIP_RGBA = np.array([0.1, 0.1, 0.1, 1.0])
GROUND_RGBA = np.array([0.8, 0.8, 0.75, 1.0])
# The ground's visual box (display only; the collision ground is an infinite half-space):
# centre and size [m], covering a 10 m forward jump and more.
GROUND_VISUAL_CENTER_M = (10.0, 0.0, -0.005)
GROUND_VISUAL_SIZE_M = (40.0, 20.0, 0.01)


def compliant_properties(modulus: float, resolution: float, contact) -> ProximityProperties:
    """Compliant hydroelastic properties (modulus [Pa], mesh resolution [m]), the vehicle's friction, dissipation."""
    props = ProximityProperties()
    AddCompliantHydroelasticProperties(resolution, modulus, props)
    AddContactMaterial(
        dissipation=contact.hunt_crossley_dissipation_s_per_m,
        point_stiffness=modulus * resolution,
        friction=CoulombFriction(contact.static_friction, contact.dynamic_friction),
        properties=props,
    )
    return props


def add_ground(plant, params: VehicleParams) -> None:
    """A rigid hydroelastic half-space z <= 0 on the world body."""
    c = params.contact
    props = ProximityProperties()
    AddRigidHydroelasticProperties(props)
    AddContactMaterial(
        dissipation=c.hunt_crossley_dissipation_s_per_m,
        point_stiffness=c.body_hydroelastic_modulus_Pa * c.body_mesh_resolution_m,  # as the hub's
        friction=CoulombFriction(c.static_friction, c.dynamic_friction),
        properties=props,
    )
    plant.RegisterCollisionGeometry(plant.world_body(), RigidTransform(), HalfSpace(), "ground_collision", props)
    plant.RegisterVisualGeometry(plant.world_body(), RigidTransform(list(GROUND_VISUAL_CENTER_M)),
                                 Box(*GROUND_VISUAL_SIZE_M), "ground_visual", GROUND_RGBA)


def register_vehicle_geometry(handles, chord_visuals: bool = True) -> None:
    """Visual and collision geometry of every body of ``handles`` (before ``Finalize``).

    ``chord_visuals``: draw each soft segment along its chord (rigid geometry cannot
    follow the arc; the replay draws the arcs itself and turns these off).
    """
    plant, params = handles.plant, handles.params
    contact = params.contact
    body_props = compliant_properties(contact.body_hydroelastic_modulus_Pa, contact.body_mesh_resolution_m, contact)
    rotor_props = compliant_properties(contact.body_hydroelastic_modulus_Pa, contact.rotor_mesh_resolution_m, contact)
    tip_props = compliant_properties(contact.tip_hydroelastic_modulus_Pa, contact.tip_mesh_resolution_m, contact)
    hub = handles.hub
    hub_shape = Cylinder(params.hub.radius_m, params.hub.height_m)
    plant.RegisterVisualGeometry(hub, RigidTransform(), hub_shape, "hub_visual", HUB_RGBA)
    plant.RegisterCollisionGeometry(hub, RigidTransform(), hub_shape, "hub_collision", body_props)
    rotor_disc = Cylinder(params.rotor.propeller_radius_m, params.rotor.disc_thickness_m)
    for i in (2, 4, 6):
        psi = pcc.arm_yaw(i)
        X_tube = RigidTransform(
            RotationMatrix.MakeZRotation(psi) @ RotationMatrix.MakeYRotation(math.pi / 2),
            pcc.rot_z(psi) @ np.array([params.rotor.rigid_arm_length_m / 2, 0, 0]),
        )
        tube = Cylinder(params.hub.arm_tube_radius_m, params.rotor.rigid_arm_length_m)
        plant.RegisterVisualGeometry(hub, X_tube, tube, f"arm{i}_tube", HUB_RGBA)
        X_BP = handles.X_BodyP[i]
        plant.RegisterVisualGeometry(hub, X_BP, rotor_disc, f"rotor{i}_visual", ROTOR_RGBA)
        plant.RegisterCollisionGeometry(hub, X_BP, rotor_disc, f"rotor{i}_collision", rotor_props)
    for s in handles.segments:
        pre = f"arm{s.arm}_seg{s.j}"
        if chord_visuals:
            _register_segment_visuals(plant, pre, s.base_body, s.chord_end_body, s.rest_chord_half_m,
                                      params.soft_arm.beam_radius_m)
        if s.j == 1:
            X_EP = handles.X_BodyP[s.arm]
            plant.RegisterVisualGeometry(s.end_body, X_EP, rotor_disc, f"rotor{s.arm}_visual", ROTOR_RGBA)
            plant.RegisterCollisionGeometry(s.end_body, X_EP, rotor_disc, f"rotor{s.arm}_collision", rotor_props)
        else:
            tip = Sphere(params.soft_arm.tip_radius_m)
            plant.RegisterVisualGeometry(s.end_body, RigidTransform(), tip, f"tip{s.arm}_visual", TIP_RGBA)
            plant.RegisterCollisionGeometry(s.end_body, RigidTransform(), tip, f"tip{s.arm}_collision", tip_props)


def _register_segment_visuals(plant, pre, base, chord_end, d0, radius):
    """Draw the segment along its chord, one capsule half on each chord-end body.

    The chord is within the sagitta L q / 8 (1.2 cm at L = 0.2 m, q = 0.5) of the arc.
    """
    half = Capsule(radius, max(d0, 1e-3))
    X_on_base = RigidTransform(RotationMatrix.MakeYRotation(math.pi / 2), [d0 / 2, 0, 0])
    X_on_end = RigidTransform(RotationMatrix.MakeYRotation(math.pi / 2), [-d0 / 2, 0, 0])
    plant.RegisterVisualGeometry(base, X_on_base, half, f"{pre}_visual_a", SOFT_RGBA)
    plant.RegisterVisualGeometry(chord_end, X_on_end, half, f"{pre}_visual_b", SOFT_RGBA)


def exclude_self_collisions(handles) -> None:
    """The vehicle touches the ground, never itself (arms never reach the hub)."""
    plant, sg = handles.plant, handles.scene_graph
    bodies = [plant.get_body(b) for b in plant.GetBodyIndices(handles.model_instance)]
    ids = []
    for b in bodies:
        ids.extend(plant.GetCollisionGeometriesForBody(b))
    sg.collision_filter_manager().Apply(CollisionFilterDeclaration().ExcludeWithin(GeometrySet(ids)))


def exclude_body_ground_contact(handles) -> None:
    """Only the tips touch the ground: the hub's and the rotor discs' collision geometries are filtered
    against the world's (after ``Finalize``)."""
    plant, sg = handles.plant, handles.scene_graph
    inspector = sg.model_inspector()
    vehicle = []
    for b in plant.GetBodyIndices(handles.model_instance):
        vehicle.extend(g for g in plant.GetCollisionGeometriesForBody(plant.get_body(b))
                       if not inspector.GetName(g).rsplit("::", 1)[-1].startswith("tip"))
    ground = plant.GetCollisionGeometriesForBody(plant.world_body())
    sg.collision_filter_manager().Apply(
        CollisionFilterDeclaration().ExcludeBetween(GeometrySet(vehicle), GeometrySet(ground)))
