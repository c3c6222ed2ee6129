# Identify a SMORS on which the paper's controller gives the paper's Fig. 3 (issue #23), the first
# stage of diagrams/studies/paper_design.yaml (which goes on from its design to Fig. 4).
#
# The paper (Ryll & Katzschmann, ICRA 2022) gives none of its masses, rotor tilt, rotor limits, arm
# stiffness, gains or ball parameters. This study searches them, each within a range a buildable
# vehicle allows (the reasons beside each), for the paper's Fig. 3 over the WHOLE run: peak
# |e_p| <= 0.09 m and peak e_R <= 8 deg (the paper's peaks, which it reports in contact), with the two
# back soft arms touching the ground before the front one at every landing. Both readings of the
# paper's printed R_d are searched: the velocity-aligned frame (the project's reading) and its
# transpose (nose-up while descending).
#   smors study diagrams/studies/paper_design_fig3.yaml --out runs/paper_design_fig3 [--workers N]
# (421 runs, 13 min on 2 cores). What it found: diagrams/README.md, "The identified paper design".
name: paper_design_fig3
description: >-
  CMA-ES over the vehicle (rotor tilt and thrust limit, arm stiffness and rest curvature, hub mass), the
  paper's controller's gains, the ball (speed, contact frequency, radius) and the reading of the paper's
  R_d, for the paper's Fig. 3 over the whole run (peak |e_p| <= 0.09 m and peak e_R <= 8 deg:
  paper_fig3_error_ratio <= 1) with the back arms touching first at every landing.
base_scenario: ../jump.yaml
overrides:
  # A design that loses the ball by 0.3 m or 30 deg is far from the paper's 0.09 m and 8 deg: stop it
  # there (its score still ranks it by how long it lasted) rather than simulate it to its end.
  - "limits={max_position_error_m: 0.3, max_attitude_error_deg: 30.0, ground_strike: true, stop: true}"
  # The search starts from the transposed reading (the parameter below still searches both): in a first
  # run of this study from the velocity reading, none of the 62 ok designs that kept that reading
  # landed back arms first, so the search never left the infeasible reading's basin.
  - "reference.attitude=velocity_transposed"
design: !CmaEs
  parameters:
    # --- the paper's R_d: its printed frame has det -1, so both proper readings are candidates
    - {key: reference.attitude, choices: [velocity, velocity_transposed]}
    # --- the vehicle
    # rad: 20-50 deg. Below 20 deg a hexarotor's lateral force is under ~0.3 of its weight at hover
    # thrust (not fully actuated in practice); above 50 deg over a third of the thrust is spent
    # against itself (cos 50 deg = 0.64). Built tilted hexarotors use 20-35 deg.
    - {key: vehicle.rotor.tilt_rad, lo: 0.35, hi: 0.87}
    # N per motor: 9 N (0.9 kgf, the default's 9 in propeller on 4S) to 25 N (2.5 kgf, a 9-10 in
    # propeller on a 6S 2806-2810 class motor; datasheets give 2.2-2.8 kgf at full throttle).
    - {key: vehicle.rotor.thrust_max_N, lo: 9.0, hi: 25.0}
    # N m/rad: k = EI / L. A TPU (E ~ 25-80 MPa) or silicone-over-spring-steel beam of 20-30 mm section
    # gives EI ~ 0.5-3 N m^2, so k_1 = EI / 0.20 m = 2.5-15 and k_2 = EI / 0.15 m = 3.3-20.
    - {key: vehicle.soft_arm.segment1.bending_stiffness_Nm_per_rad, lo: 3.0, hi: 15.0}
    - {key: vehicle.soft_arm.segment2.bending_stiffness_Nm_per_rad, lo: 3.0, hi: 20.0}
    # rad: the arms' moulded shape. Segment 1 tilts its propeller (0.2-0.8 rad, 11-46 deg, about the
    # rigid arms' tilt range); segment 2 curls the leg under the hub (0.4-1.2 rad: less and the tip
    # lands outboard of the propeller, more and the wrench map nears its rank loss at q_1 = 2.05 rad).
    - {key: vehicle.soft_arm.segment1.rest_curvature_rad, lo: 0.2, hi: 0.8}
    - {key: vehicle.soft_arm.segment2.rest_curvature_rad, lo: 0.4, hi: 1.2}
    # kg: the hub (frame, battery, electronics) of a 0.5 m hexarotor: 0.8 (3S 2200 mAh) to 2.0 (6S
    # 5000 mAh). The arms, rotors and tips add 0.9 kg.
    - {key: vehicle.hub.mass_kg, lo: 0.8, hi: 2.0}
    # --- the paper's controller (eq. 13-15): one value on all three axes of each gain
    # 1/s^2 and 1/s: position bandwidth 2-5 rad/s, damping ratio 0.3-1.3 at 3 rad/s
    - {key: controller.gains.k_p, lo: 4.0, hi: 25.0}
    - {key: controller.gains.k_v, lo: 2.0, hi: 12.0}
    # 1/s^2 and 1/s: attitude bandwidth 4.5-15 rad/s; above that the controller's 2 ms period and the
    # motors' ~20-40 ms lag of a real vehicle leave no phase margin.
    - {key: controller.gains.k_R, lo: 20.0, hi: 225.0}
    - {key: controller.gains.k_w, lo: 6.0, hi: 30.0}
    # --- the ball
    # m/s: the paper's Fig. 3 covers ~2 m per second of hops (read off its x axis); 1.5-4 m/s.
    - {key: reference.forward_speed_mps, lo: 1.5, hi: 4.0}
    # rad/s: the ball's contact stiffness; 15 rad/s already asks for a 7 cm compression, 50 a contact
    # shorter than 63 ms, less than the motors' response allows.
    - {key: reference.contact_frequency_radps, lo: 15.0, hi: 50.0}
    # m: the hub height at which the ball touches down; the level vehicle's tips touch at ~0.18 m
    # (default arms), so 0.15-0.24 m lands the legs before, with or after the ball.
    - {key: reference.ball_radius_m, lo: 0.15, hi: 0.24}
  objective: paper_fig3_error_ratio
  constraints:
    - {metric: back_arms_first_fraction, min: 1.0}   # the paper: "the two soft arms in the back first touch"
  # the trade-off the report shows beside the best design: tracking, energy and the motors it takes
  pareto: [paper_fig3_error_ratio, propeller_energy_J, thrust_max_N]
  evaluations: 420
  population: 14
  sigma0: 0.25
  seed: 2022
