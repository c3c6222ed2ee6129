# The energy sweep of energy_sweep.yaml over the jump variant whose desired attitude is
# level in contact (../jump_level.yaml). Run it with
#   smors sweep energy --sweep diagrams/studies/energy_sweep_level.yaml --out DIR
name: energy_sweep_level
base_scenario: ../jump_level.yaml
gravity_fractions: [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]
forward_distance_m: 10.0   # m: 4 s at 2.5 m/s, three to six bounces
limits: {max_position_error_m: 0.5, max_attitude_error_deg: 30.0, ground_strike: true, stop: true}
write_replays: false
