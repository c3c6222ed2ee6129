# Pick and place (issue #24): the grasp vehicle hovers above a ball on the ground, descends, closes its three
# soft arms around it with the tendons, lifts it, carries it 1.2 m sideways, puts it down and lets it go.
# The ball and the vehicle come from the loaded caging map (analysis/README.md, "The loaded map"), the closing
# torque from the grasp's design (evaluation/grasp_design.py): closed at 5.17 N m, the grasp vehicle's arms
# hold the 110 mm ball on their tip pads, 47 deg below its equator. Measured: diagrams/README.md.
name: grasp
description: "Pick and place: the soft arms close around a 0.33 kg ball, lift it, carry it 1.2 m and put it down"
vehicle_file: vehicles/grasp.yaml     # longer legs, 6 N m winch (see the file)
arm_model: pcc
duration_s: 18.5                      # s, the plan's 18.5 s (reference.phase_durations_s)
log_period_s: 0.002                   # s, every plant step
plant:
  # s: the MultibodyPlant (the grasp needs its contact between the arms and the object), at the paper's
  # controller period. The grasp vehicle's stiffest bending mode needs h <= 2.4 ms (validated on load).
  time_step_s: 0.002
  kind: !MultibodyChain
    # N/m: 1e6, not the default 1e8. At 1e8 the chord PD, whose reaction acts one step late, chatters
    # against the ball's contact at the plant step (the ball's vertical contact force +-2.4 N about its 3.2 N
    # weight in the hold, at 2, 1 and 0.5 ms alike; "similar" or "sap" contact, or no Hunt-Crossley
    # dissipation, left +-0.9 to 2.4 N); at 1e6 it is +-0.003 N, the slip 0.3 mm instead of 38 mm, and the run
    # twice as fast. The price (model/README.md): the free plant is ~1% off the exactly constrained dynamics;
    # here the chord residual stays below 0.02 mm.
    chord_stiffness_N_per_m: 1.0e6
initial:
  start_at_reference: true            # above the ball, at the approach height
  start_at_hover_trim: true
object:
  shape: sphere
  # m: the loaded map's recommended radius on the grasp vehicle (caged with a +-13.7 mm band)
  radius_m: 0.11
  # kg: the map's recommended mass, half the 0.66 kg held there with the tip depth held. Closed by a held
  # tendon torque, as here, the arms hold at most 0.53 kg (at 5.25 N m): a margin of 1.6 for the lift
  mass_kg: 0.33
  inertia: shell                      # a ball
  position_m: [0.0, 0.0]              # m, on the ground below the start
  static_friction: 0.6                # plastic: 0.69 against the rubber tips (Drake's combination)
  dynamic_friction: 0.6
  hydroelastic_modulus_Pa: 1.0e6      # Pa, a stiff foam ball
  mesh_resolution_m: 0.02             # m, a fifth of the radius
controller: !PaperController
  allocation: bounded
  period_s: 0.002
  gains:
    # the jump's body gains (position 3 rad/s, attitude 6 rad/s, critically damped): the ball's weight
    # (3.2 N) is a disturbance the position loop holds with a sag of m g / (M k_p) = 0.18 m
    k_p: [9.0, 9.0, 9.0]
    k_v: [6.0, 6.0, 6.0]
    k_R: [36.0, 36.0, 36.0]
    k_w: [12.0, 12.0, 12.0]
    # impedance arms: the grasp vehicle's hover is unstable with the PFL tip-depth task (max Re 948.5 1/s),
    # and the closing is a tendon torque (reference.close_tendon_Nm)
    arm_control: impedance
    k_imp_arm_Nm_per_m: 20.0
    # N m s/m: none. Past the tip-depth fold (~4.5 N m) more tendon torque raises the tips, so a damper on
    # the tip depth's rate pushes the arms the way they move: measured, 0.75 and more diverge while the arms
    # close (attitude error past 45 deg at 5.2-6.4 s), 0 to 0.5 grasp alike. The arms' own damping remains. The
    # spring is negative there too, but weaker than the arms': 1 + k_imp dw/dtau = 1 - 20 x 0.029 > 0 at 5.17 N m.
    d_imp_arm_Nms_per_m: 0.0
reference: !PickAndPlace
  approach_rise_m: 0.5
  # N m and m: what evaluation.grasp_design computes for this ball on this vehicle (the middle of the tendon
  # torques 4.94-5.41 N m whose loaded hover holds it, and where its centre then rests below O_B), written
  # here so the file loads in a second instead of eight (tests/test_grasp.py checks they are still the
  # design's). Leave both empty ([]) to design them, e.g. for another vehicle or object.
  close_tendon_Nm: [5.17]
  object_depth_m: [0.198]
  closing_clearance_m: 0.01
  lift_m: 0.7
  target_xy_m: [1.2, 0.0]
  retreat_m: 0.3
  phase_durations_s: [0.5, 2.5, 2.0, 1.0, 2.5, 1.0, 3.5, 2.5, 1.5, 1.5]
