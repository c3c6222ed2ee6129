# The paper's forward-jumping experiment (Fig. 3): the hub tracks a friction-free
# deformable ball that moves forward and bounces at 30% gravity; the arms are held
# at their hover tip depth by the arm controller while ground contact deflects them.
name: jump
description: "Forward jumping at 30% gravity: the hub tracks a bouncing deformable ball (paper, Fig. 3)"
vehicle_file: vehicles/skids.yaml   # smooth skid caps on the tips (see the file)
# The same experiment on the identified paper design, on which the paper's controller does what the
# paper shows: `smors simulate` runs it into OUT/compare/jump_paper_design/ and the report shows it first.
compare_with: [jump_paper_design.yaml]
arm_model: pcc
duration_s: 4.0             # s, three and a half bounces
plant:
  # s: 0.5 ms with two integration substeps (the dynamics at 0.25 ms; controller inputs, logs and
  # judgement every 0.5 ms), by the convergence rule (analysis/step_size_study.py): every metric
  # within 5%, the energy within 2%, of the run at h/4 (measured against 0.125 ms with two
  # substeps: peak position and attitude errors 1.1% and 0.2%, RMS 2.9% and 4.9%, speed lost per
  # landing 2.6%, energy 0.7%). Without the substeps the peak position error is 24% off. The
  # MultibodyPlant passes the rule at 0.5 ms too (1.6, 0.1, 4.0, 3.2, 2.9, 0.2%). The controller
  # still runs every 2 ms.
  time_step_s: 0.0005
  # The reduced-coordinate plant (variants/reduced_coordinates.py): the vehicle in its 12 PCC
  # coordinates, the tips' hydroelastic spheres in closed form. The MultibodyPlant (the augmented
  # chain with Drake's meshed hydroelastic contact, `--set 'plant.kind=!MultibodyChain {}'`) gives
  # the same run within 5.5% (tests/test_jump.py) at a fifth of the speed: its SAP step costs more
  # than a 4x-real-time budget allows at any converged step (smors_drake/model/README.md).
  kind: !ReducedCoordinates
    substeps: 2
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
  start_xy_m: [0.0, 0.0]      # m, the ball starts above the origin, at release_height_m
  arm_tip_depth_m: []         # held at the rest shape's tip depth
