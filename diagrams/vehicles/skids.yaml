# The default vehicle with smooth plastic skid caps on its soft-arm tips, for the
# forward jump on a smooth floor. The paper's reference is a friction-free ball;
# with the default rubber pads (mu = 0.8) each landing at 2.5 m/s takes ~70% of
# the forward speed (friction impulse ~ mu * 2 m v_impact), with skids ~20%.
# Only these keys differ from smors_drake/data/default_vehicle.yaml.
contact:
  static_friction: 0.2   # hard plastic (POM/PTFE) on a smooth floor: 0.1-0.3
  dynamic_friction: 0.2
