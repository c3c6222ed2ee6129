# The smallest rotor tilt (for two thrust limits and three attitude-loop bandwidths) at which
# the paper's own jump, with its velocity-aligned attitude (jump.yaml), tracks within the
# paper's numbers: 0.09 m and 8 deg.
#   smors study diagrams/studies/paper_jump_tilt.yaml --out runs/paper_tilt
name: paper_jump_tilt
description: >-
  The paper's jump (velocity-aligned attitude, gravity fraction 0.3) judged by the paper's own
  tracking: lost beyond 0.09 m or 8 deg. Which rotor tilt and thrust limit does it need?
base_scenario: ../jump.yaml
overrides:
  - "limits={max_position_error_m: 0.09, max_attitude_error_deg: 8.0, ground_strike: true, stop: true}"
design: !Grid
  axes:
    - {key: vehicle.rotor.thrust_max_N, values: [9.0, 18.0]}   # N: the default, 2x
    # the attitude loop, critically damped at 6 (jump.yaml), 12 and 20 rad/s
    - key: controller.gains
      choices: ["{k_R: [36.0, 36.0, 36.0], k_w: [12.0, 12.0, 12.0]}",
                "{k_R: [144.0, 144.0, 144.0], k_w: [24.0, 24.0, 24.0]}",
                "{k_R: [400.0, 400.0, 400.0], k_w: [40.0, 40.0, 40.0]}"]
    - {key: vehicle.rotor.tilt_rad, values: [0.45, 0.611, 0.8, 1.0, 1.2]}   # rad: 26, 35 (default), 46, 57, 69 deg
  report_smallest_ok: vehicle.rotor.tilt_rad
