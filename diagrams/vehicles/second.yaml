# A second vehicle, so that nothing is tuned to the default parameter set: a heavier hub,
# less tilted rotors, longer and stiffer arms, and the skids' low-friction tips. Every
# command is run on it too (diagrams/README.md, "The second vehicle"). Only these keys differ from
# smors_drake/data/default_vehicle.yaml.
hub:
  mass_kg: 2.0        # kg, a larger battery (1.2 on the default)
rotor:
  tilt_rad: 0.436     # rad, 25 deg (35 on the default): less lateral authority, more lift per thrust
soft_arm:
  segment1:
    length_m: 0.28                      # m, longer first segments (0.20 on the default)
    bending_stiffness_Nm_per_rad: 9.0   # N m/rad, stiffer beam (6 on the default)
  segment2:
    bending_stiffness_Nm_per_rad: 12.0  # N m/rad (8 on the default)
contact:
  static_friction: 0.2    # the skids of vehicles/skids.yaml
  dynamic_friction: 0.2
