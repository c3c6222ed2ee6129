# The paper's Fig. 4 on the identified paper design (vehicles/paper_design.yaml): the paper's own gait
# (jump_paper_design.yaml: its controller, R_d read as the transpose of the velocity-aligned frame),
# with the energy-saving gait beside it (jump_efficient_paper_design.yaml), each with its reference
# gravity morphed from 0 to 1 over the same forward distance.
#   smors sweep energy --sweep diagrams/studies/energy_sweep_paper_design.yaml --out runs/fig4_paper_design
name: energy_sweep_paper_design
gaits:
  - {label: paper, base_scenario: ../jump_paper_design.yaml}
  - {label: efficient, base_scenario: ../jump_efficient_paper_design.yaml}
gravity_fractions: [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]
forward_distance_m: 10.0   # m: 3.0 s at 3.3 m/s, the identification's distance
# as energy_sweep.yaml: lost beyond 0.5 m or 30 deg; hub or rotor strikes count
limits: {max_position_error_m: 0.5, max_attitude_error_deg: 30.0, ground_strike: true, stop: true}
write_replays: false
