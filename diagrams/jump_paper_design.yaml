# The paper's forward jump (Fig. 3) on the identified paper design (vehicles/paper_design.yaml): the
# main job's controller, gait and plant, with the paper's desired attitude read as the transpose of
# the velocity-aligned frame (nose-up while descending: the paper's printed R_d has det -1, so both
# proper readings are candidates, and only this one lands on the back arms first), and the gains and
# ball the identification found (studies/paper_design.yaml, its best design g013/p04, rounded to three
# figures). What it measures: diagrams/README.md, "The identified paper design".
#   smors simulate diagrams/jump_paper_design.yaml --out runs/jump_paper_design
base_scenario: jump.yaml
name: jump_paper_design
description: "The paper's jump (Fig. 3) on the identified paper design: the paper's controller, R_d transposed"
vehicle_file: vehicles/paper_design.yaml
initial:
  start_at_reference: true   # the hub starts on the ball (its release point and forward speed)
controller: !PaperController
  gains:   # identified; the main job's in brackets
    k_p: [24.5, 24.5, 24.5]     # 1/s^2 (9): 4.9 rad/s position bandwidth
    k_v: [7.81, 7.81, 7.81]     # 1/s (6): damping ratio 0.79
    k_R: [173.0, 173.0, 173.0]  # 1/s^2 (36): 13 rad/s attitude bandwidth
    k_w: [24.1, 24.1, 24.1]     # 1/s (12): damping ratio 0.92
reference: !BouncingBall
  attitude: velocity_transposed
  forward_speed_mps: 3.30        # m/s (2.5)
  release_height_m: 0.361        # m (0.38): a 0.13 m drop
  ball_radius_m: 0.233           # m (0.18): it touches down with the level vehicle's tips
  contact_frequency_radps: 15.0  # rad/s (20): the bottom of the searched 15-50
