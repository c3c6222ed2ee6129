# Identify a SMORS on which the paper's controller gives BOTH of the paper's experiments (issue #23):
# Fig. 3 (the jump at 30% gravity: peak |e_p| <= 0.09 m and peak e_R <= 8 deg over the whole run, the
# back arms first at every landing) and Fig. 4 (the same gait's rotor energy falling with the ball's
# gravity fraction to about 0.70 of flight at full gravity).
#
# Second stage. paper_design_fig3.yaml searched the same parameters, within the same argued ranges,
# for Fig. 3 alone; 8 designs of its Pareto front met Fig. 3 with margin (paper_fig3_error_ratio
# 0.57-0.96), but on each of the four checked the paper's gait was lost or struck the ground at full
# gravity. This
# stage starts from that front's design g028/p03 (ratio 0.585, 18.1 N, the lowest energy ratio along
# the sweep of the four checked) and evaluates every design by three runs of 10 m each:
#   fig3: gamma 0.3, the jump of Fig. 3 (its constraints);
#   mid:  gamma 0.6, so that the gait stays ok between the two ends;
#   fig4: gamma 1.0, Fig. 4's end, whose energy over that of flight it minimises.
#   smors study diagrams/studies/paper_design.yaml --out runs/paper_design [--workers N | --dask-local N]
# What it found, and the vehicle built from it: diagrams/README.md, "The identified paper design".
name: paper_design
description: >-
  CMA-ES over the paper design's vehicle, gains, ball and R_d reading (the ranges of
  paper_design_fig3.yaml), minimising the paper gait's rotor energy over that of flight at full gravity
  (Fig. 4), with the jump at 30% gravity meeting Fig. 3 (paper_fig3_error_ratio <= 1, back arms first)
  and the gait ok at gravity fractions 0.3, 0.6 and 1.0.
base_study: paper_design_fig3.yaml
forward_distance_m: 10.0   # m, as the energy sweeps: every run covers the same distance
overrides:
  - "initial.start_at_reference=true"   # the hub starts on the ball, whatever its release height
  # the start: paper_design_fig3's design g028/p03 (the base design of this study)
  - "vehicle.rotor.tilt_rad=0.7243"
  - "vehicle.rotor.thrust_max_N=18.1016"
  - "vehicle.soft_arm.segment1.bending_stiffness_Nm_per_rad=3.2539"
  - "vehicle.soft_arm.segment2.bending_stiffness_Nm_per_rad=15.0553"
  - "vehicle.soft_arm.segment1.rest_curvature_rad=0.5421"
  - "vehicle.soft_arm.segment2.rest_curvature_rad=0.7664"
  - "vehicle.hub.mass_kg=1.8513"
  - "controller.gains.k_p=[23.4557, 23.4557, 23.4557]"
  - "controller.gains.k_v=[9.7427, 9.7427, 9.7427]"
  - "controller.gains.k_R=[131.6608, 131.6608, 131.6608]"
  - "controller.gains.k_w=[19.9909, 19.9909, 19.9909]"
  - "reference.forward_speed_mps=2.5613"
  - "reference.contact_frequency_radps=15.2405"
  - "reference.ball_radius_m=0.2398"
design: !CmaEs   # the parameters and their ranges: paper_design_fig3.yaml's, and one more
  parameters:
    # m: the ball's apex. Fig. 3 fixes no drop height; at full gravity the velocity-aligned pitch at
    # touch-down is atan(sqrt(2 g (release - radius)) / speed), 37 deg for the start design's 0.16 m
    # drop at 2.3-2.6 m/s, which puts the low side's propeller discs on the ground (the first stage's
    # designs struck with a rotor at their first landing). 0.30-0.45 m: a 6-20 cm drop for its balls.
    - {key: reference.release_height_m, lo: 0.30, hi: 0.45}
  cases:
    - {label: fig3, overrides: ["reference.gravity_fraction=0.3"]}
    - {label: mid, overrides: ["reference.gravity_fraction=0.6"]}
    - {label: fig4, overrides: ["reference.gravity_fraction=1.0"]}
  objective: fig4.energy_per_hover_energy
  constraints:
    - {metric: fig3.paper_fig3_error_ratio, max: 1.0}
    - {metric: fig3.back_arms_first_fraction, min: 1.0}
  pareto: [fig4.energy_per_hover_energy, fig3.paper_fig3_error_ratio, thrust_max_N]
  evaluations: 180
  population: 12
  sigma0: 0.15
  seed: 2023
