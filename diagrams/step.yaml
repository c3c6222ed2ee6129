# A 0.5 m step in x together with a 20 deg roll step, from the hover trim at 1 m.
# A fully actuated vehicle tracks both at once without tilting to translate.
name: step
description: "0.5 m position step together with a 20 deg roll step from hover; full actuation, no tilting to translate"
vehicle_file: ""
arm_model: pcc
duration_s: 6.0
plant:
  time_step_s: 0.002        # s, the paper's 2 ms
initial:
  hub_position_m: [0.0, 0.0, 1.0]
  hub_rpy_deg: [0.0, 0.0, 0.0]
  start_at_hover_trim: true
controller: !PaperController
  allocation: pseudoinverse
  period_s: 0.002           # s, the paper's 2 ms
  # Critically damped: position 1.5 rad/s (a 0.5 m step asks 1.1 m/s^2 at first,
  # which the 20 deg tilts give within the thrust limits; 2 rad/s already
  # saturates a rotor), attitude 6 rad/s, arm tips 20 rad/s.
  gains:
    k_p: [2.25, 2.25, 2.25]
    k_v: [3.0, 3.0, 3.0]
    k_R: [36.0, 36.0, 36.0]
    k_w: [12.0, 12.0, 12.0]
    k_p_arm: 400.0
    k_d_arm: 40.0
reference: !Setpoint
  position_m: [0.5, 0.0, 1.0]
  rpy_deg: [20.0, 0.0, 0.0]
  arm_tip_depth_m: []     # the rest shape's tip depth
