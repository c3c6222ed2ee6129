# An energy-saving gait for the paper's jump: the same vehicle, ball and gains as
# jump.yaml, with two changes. (1) The hub stays level throughout (attitude: level), so
# the legs land and push off level instead of the body swinging its pitch through ~46 deg
# in each 0.16 s contact, which the 35 deg rotor tilts cannot follow. (2) A contact law
# switched by the sensed tip contact lets the legs carry the landing: in contact the
# rotors hold the vehicle's weight and the vertical feedback is off; horizontal and
# attitude feedback stay on (control/gains.py, ContactLaw).
name: jump_efficient
description: "Forward jumping, level attitude, the legs carry the landing (energy-saving gait)"
vehicle_file: vehicles/skids.yaml   # smooth skid caps on the tips (see the file)
arm_model: pcc
duration_s: 4.0             # s, three and a half bounces
plant:
  # The reduced-coordinate plant, as jump.yaml (which says why).
  kind: reduced
  # s: 0.5 ms with two integration substeps, by the convergence rule (analysis/step_size_study.py):
  # every metric within 1.6%, the energy within 0.2%, of h/4 (0.125 ms, two substeps) at this gravity
  # fraction (0.3); at full gravity within 0.8% and 0.4%; on vehicles/second.yaml within 2.0% and 0.2%.
  # On the MultibodyPlant 0.5 ms passes too (2.9% and 0.1%; at full gravity 3.1% and 0.5%).
  time_step_s: 0.0005
  reduced_substeps: 2
initial:
  hub_position_m: [0.0, 0.0, 0.38]   # m, at the release height
  hub_rpy_deg: [0.0, 0.0, 0.0]
  hub_velocity_mps: [2.5, 0.0, 0.0]  # m/s, already moving with the ball
  start_at_hover_trim: true
controller: !PaperController
  # The contacts ask more than the rotors can give; the bounded allocation keeps
  # every command within its limits.
  allocation: bounded
  period_s: 0.002
  gains:
    # Position 3 rad/s (critically damped): each landing costs some forward speed
    # to friction, and 1.5 rad/s (the step's gains) recovered it too slowly
    # (peak error 0.67 m against 0.36 m).
    k_p: [9.0, 9.0, 9.0]
    k_v: [6.0, 6.0, 6.0]
    k_R: [36.0, 36.0, 36.0]
    k_w: [12.0, 12.0, 12.0]
    k_p_arm: 400.0
    k_d_arm: 40.0
    # Impedance arms: the tendons hold the hover tip depth as springs and let the
    # ground deflect the arms. With the PFL tip task a tip pinned to the ground was
    # inverted, the tendons chattered between their limits and the vehicle flipped.
    arm_control: impedance
    k_imp_arm_Nm_per_m: 20.0   # N m/m: 1 N m of tendon torque per 5 cm of tip depth error
    d_imp_arm_Nms_per_m: 2.0
  contact_law:
    enabled: true
    hold_weight_fraction: 1.0          # the rotors hold the weight; the legs take the landing's impulse
    position_feedback_scale: [1.0, 1.0, 0.0]   # no vertical position/velocity feedback in contact
    acceleration_scale: [1.0, 1.0, 0.0]        # nor the ball's vertical acceleration
    attitude_feedback_scale: 1.0
  contact_sensor:
    period_s: 0.002            # s, with the controller
    force_on_N: 2.0            # N, a third of a tip's share of the weight at rest (6.3 N)
    force_off_N: 0.5           # N
    blend_time_s: 0.02         # s, the contact law ramps in over 10 control periods
reference: !BouncingBall
  gravity_fraction: 0.3       # the paper's 30%
  # m/s: fast enough that the velocity-aligned attitude stays within ~23 deg of
  # level (impact speed 1.1 m/s), which the 35 deg rotor tilts can hold.
  forward_speed_mps: 2.5
  release_height_m: 0.38      # m, hover height of the release: a 0.2 m drop
  # m: the hub height at which the level vehicle's tips touch the ground
  # (hover tip depth 0.163 m + pad radius 0.015 m), so ball and legs land together.
  ball_radius_m: 0.18
  # rad/s: close to the legs' own landing frequency (~25 rad/s in the drop), so
  # the ball asks for a compression (0.06 m) that the arms can give.
  contact_frequency_radps: 20.0
  damping_ratio: 0.0          # elastic: every bounce returns to the release height
  start_time_s: 0.0
  attitude: level             # R_d = I throughout
  start_xy_m: [0.0, 0.0]      # m, the ball starts above the origin, at release_height_m
  arm_tip_depth_m: []         # held at the rest shape's tip depth
