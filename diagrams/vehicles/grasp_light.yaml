# A second grasp vehicle (issue #24), so the grasp is not tuned to one parameter set: the grasp vehicle
# (vehicles/grasp.yaml) with a smaller battery, longer first segments and harder tips. Fly it with
# `smors simulate diagrams/grasp.yaml --set vehicle_file=vehicles/grasp_light.yaml
# --set reference.close_tendon_Nm=[] --set reference.object_depth_m=[]` (the grasp designed for it:
# evaluation.grasp_design). Only these keys differ from smors_drake/data/default_vehicle.yaml.
hub:
  mass_kg: 1.0                        # kg, a 4S 2.2 Ah battery instead of 3 Ah (1.2 on the default)
  inertia_kgm2: [0.010, 0.010, 0.018]  # kg m^2, the default's scaled with the mass
rotor:
  thrust_max_N: 10.0                  # N, the grasp vehicle's motors (see vehicles/grasp.yaml)
soft_arm:
  segment1:
    length_m: 0.22                     # m, L_1 (0.20 on the default)
    mass_kg: 0.066                     # kg, the same beam, ~0.3 kg/m
    bending_stiffness_Nm_per_rad: 5.45  # N m/rad, k_1 = EI/L_1 with the default's EI = 1.2 N m^2
  segment2:
    length_m: 0.25                     # m, the grasp vehicle's legs
    mass_kg: 0.075
    bending_stiffness_Nm_per_rad: 4.8
  tendon_torque_max_Nm: 6.0            # N m, the grasp vehicle's winch
contact:
  static_friction: 0.5                 # -, harder rubber tips (0.8 on the default)
  dynamic_friction: 0.5
