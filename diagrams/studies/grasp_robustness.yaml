# Monte Carlo of the pick and place (grasp.yaml, issue #24): the ball lies off where the plan believes it
# is, and its mass and friction are uncertain; the controller and the plan know neither.
#   smors study diagrams/studies/grasp_robustness.yaml --out runs/grasp_robustness [--workers N]
name: grasp_robustness
description: >-
  The pick and place with the ball up to 6 cm off its planned position, 0.15-0.45 kg and a friction
  coefficient of 0.05-1.0; the plan, its closing torque and the controller stay the nominal ball's.
base_scenario: ../grasp.yaml
overrides:
  - "reference.object_xy_m=[0.0, 0.0]"   # the plan believes the ball at the origin, wherever it lies
write_replays: false
design: !MonteCarlo
  samples: 32
  seed: 24
  keys:
    # m: where the ball really lies, each axis; the cage's radius band is +-14 mm at the tips
    - {key: object.position_m, kind: uniform, lo: -0.06, hi: 0.06, per_element: true}
    # kg: from half the nominal 0.33 kg to near the 0.474 kg the closed arms hold in the loaded hover at
    # 5.17 N m (a heavier ball would be refused before its run)
    - {key: object.mass_kg, kind: uniform, lo: 0.15, hi: 0.45}
    # the ball's surface: from near ice to rubber (Drake combines it with the tips' 0.8)
    - {key: object.dynamic_friction, kind: uniform, lo: 0.05, hi: 1.0, also_keys: [object.static_friction]}
