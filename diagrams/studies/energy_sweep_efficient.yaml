# The paper's Fig. 4 for two gaits on one figure: the energy-saving gait
# (jump_efficient.yaml: level attitude, the legs carry the landing) and the paper's own
# jump (jump.yaml), each with its reference gravity morphed from 0 to 1 over the same
# forward distance. The default sweep: run it with
#   smors sweep energy --out DIR
name: energy_sweep_efficient
gaits:
  - {label: efficient, base_scenario: ../jump_efficient.yaml}
  - {label: paper, base_scenario: ../jump.yaml}
gravity_fractions: [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]
forward_distance_m: 10.0   # m: 4 s at 2.5 m/s, three to six bounces
# as energy_sweep.yaml: lost beyond 0.5 m (two vehicle radii) or 30 deg; hub or rotor strikes count
limits: {max_position_error_m: 0.5, max_attitude_error_deg: 30.0, ground_strike: true, stop: true}
write_replays: false
