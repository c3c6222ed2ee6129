# Drop and settle: the passive default vehicle (no thrust, no tendon torque)
# falls from rest with its hub 0.3 m above the ground, lands on its three
# soft-arm tips and comes to rest. Tests the PCC plant, contact and damping.
name: drop
description: Passive drop of the default SMORS from 0.3 m onto rigid ground
vehicle_file: ""          # packaged default vehicle
arm_model: pcc
duration_s: 3.0           # s, enough to settle (arm modes decay in < 1 s)
plant:
  time_step_s: 0.002      # s, the paper's 2 ms
initial:
  hub_position_m: [0.0, 0.0, 0.3]    # m, tips ~0.22 m above the ground
  hub_rpy_deg: [0.0, 0.0, 0.0]
  hub_velocity_mps: [0.0, 0.0, 0.0]
  hub_angular_velocity_radps: [0.0, 0.0, 0.0]
  arm_curvature_rad: []   # rest curvature
controller: !Passive {}   # no thrust, no tendon torque
random_seed: 0
