# An energy-saving gait for the paper's jump: jump.yaml (the same vehicle, ball, plant and gains)
# with two changes. (1) The hub stays level throughout (attitude: level), so the legs land and
# push off level instead of the body swinging its pitch through ~46 deg in each 0.16 s contact,
# which the 35 deg rotor tilts cannot follow. (2) A contact law switched by the sensed tip
# contact lets the legs carry the landing: in contact the rotors hold the vehicle's weight and
# the vertical feedback is off; horizontal and attitude feedback stay on (control/gains.py,
# ContactLaw).
#
# The plant step of jump.yaml (0.5 ms, two substeps) passes the convergence rule here too
# (analysis/step_size_study.py): every metric within 1.6%, the energy within 0.2%, of h/4
# (0.125 ms, two substeps) at this gravity fraction (0.3); at full gravity within 0.8% and 0.4%;
# on vehicles/second.yaml within 2.0% and 0.2%. On the MultibodyPlant 0.5 ms passes too (2.9% and
# 0.1%; at full gravity 3.1% and 0.5%).
base_scenario: jump.yaml
name: jump_efficient
description: "Forward jumping, level attitude, the legs carry the landing (energy-saving gait)"
controller: !PaperController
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
  attitude: level             # R_d = I throughout
