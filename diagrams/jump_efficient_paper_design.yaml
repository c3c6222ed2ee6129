# The energy-saving gait (jump_efficient.yaml: level attitude, a contact law that lets the legs carry
# the landing) on the identified paper design, with its ball and gains (jump_paper_design.yaml): the
# gait the paper design's Fig. 4 (studies/energy_sweep_paper_design.yaml) shows beside the paper's.
# The contact law and sensor are jump_efficient.yaml's values.
base_scenario: jump_paper_design.yaml
name: jump_efficient_paper_design
description: "The energy-saving gait (level, contact law) on the identified paper design"
controller: !PaperController
  contact_law: {enabled: true, hold_weight_fraction: 1.0, position_feedback_scale: [1.0, 1.0, 0.0],
                acceleration_scale: [1.0, 1.0, 0.0], attitude_feedback_scale: 1.0}
  contact_sensor: {period_s: 0.002, force_on_N: 2.0, force_off_N: 0.5, blend_time_s: 0.02}
reference: !BouncingBall
  attitude: level
