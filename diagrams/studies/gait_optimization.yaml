# The paper's future work: an energy-optimal multimodal trajectory and leg design. CMA-ES over
# the gait (speed, release height, ball stiffness) and the legs (stiffness, rest curvature) and
# the rotor tilt, minimising the rotor energy over 10 m at full gravity, subject to tracking.
#   smors study diagrams/studies/gait_optimization.yaml --out runs/gait_opt [--workers N | --dask-local N]
name: gait_optimization
description: >-
  Minimise the rotor energy (momentum theory) of the energy-saving gait over 10 m at full
  gravity, with peak position error <= 0.25 m and every run ok; reported against the base
  design and normalised by the same design's pure forward flight.
base_scenario: ../jump_efficient.yaml
overrides:
  - "reference.gravity_fraction=1.0"
  - "limits={max_position_error_m: 0.5, max_attitude_error_deg: 30.0, ground_strike: true, stop: true}"
forward_distance_m: 10.0     # m: every design covers the same distance (its duration follows its speed)
design: !CmaEs
  parameters:
    - {key: reference.forward_speed_mps, lo: 1.5, hi: 4.0}
    - {key: reference.release_height_m, lo: 0.32, hi: 0.5}
    - {key: reference.contact_frequency_radps, lo: 20.0, hi: 40.0}   # rad/s: below 20 the ball at full gravity takes the hub into the ground
    - {key: vehicle.soft_arm.segment2.bending_stiffness_Nm_per_rad, lo: 4.0, hi: 16.0}
    - {key: vehicle.soft_arm.segment2.rest_curvature_rad, lo: 0.4, hi: 1.2}
    - {key: vehicle.rotor.tilt_rad, lo: 0.45, hi: 0.8}
  objective: propeller_energy_J
  constraints:
    - {metric: peak_position_error_m, max: 0.25}
  evaluations: 200
  population: 10
  sigma0: 0.25
  seed: 1
  normalize_by: ["reference.gravity_fraction=0.0"]
