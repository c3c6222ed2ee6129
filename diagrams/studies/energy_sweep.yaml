# Energy of jumping versus flying (paper, Fig. 4): the paper's jump (jump.yaml) with its
# reference gravity morphed from 0 (pure forward translation at the hover height) to 1
# (full gravity), all over the same forward distance. Not a scenario itself: run it with
# `smors sweep energy --sweep diagrams/studies/energy_sweep.yaml --out DIR`. energy_sweep_efficient.yaml
# (the default sweep) adds the energy-saving gait.
name: energy_sweep
base_scenario: ../jump.yaml
gravity_fractions: [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]
forward_distance_m: 10.0   # m: 4 s at 2.5 m/s, three to six bounces
# How every point is judged: a vehicle more than 0.5 m (two vehicle radii) or 30 deg off its
# reference is lost; the hub or a rotor disc touching the ground is a strike. A point that
# meets one stops there and never joins the curve.
limits: {max_position_error_m: 0.5, max_attitude_error_deg: 30.0, ground_strike: true, stop: true}
write_replays: false       # a Meshcat replay per point is 2.5 MB; the jump job writes one
