# The robustness Monte Carlo of jump_robustness.yaml (model error, friction and tip stiffness, motor
# lag, a noisy state estimate, a gust; the same 64 samples and seed) on the identified paper design:
# the paper's controller and gait on diagrams/jump_paper_design.yaml.
#   smors study diagrams/studies/paper_design_robustness.yaml --out runs/paper_design_robustness
name: paper_design_robustness
description: >-
  The paper's gait on the identified paper design, with the simulated vehicle's hub mass, inertia and
  centre of mass unknown to the controller, the ground's friction and the tips' stiffness uncertain,
  motor lag, a state estimate with noise, and a gust on the hub (jump_robustness.yaml's samples).
base_study: jump_robustness.yaml
base_scenario: ../jump_paper_design.yaml
