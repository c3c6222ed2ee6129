# A 0.5 m step in x together with a 20 deg roll step, from the hover trim at 1 m (hover.yaml: the
# same vehicle, plant, controller and gains). A fully actuated vehicle tracks both at once without
# tilting to translate.
base_scenario: hover.yaml
name: step
description: "0.5 m position step together with a 20 deg roll step from hover; full actuation, no tilting to translate"
duration_s: 6.0
reference: !Setpoint
  position_m: [0.5, 0.0, 1.0]
  rpy_deg: [20.0, 0.0, 0.0]
