# The forward jump of diagrams/jump.yaml with one change to the reference: the desired
# attitude follows the velocity in flight, as in the paper, but levels out over the
# last 5 cm before touch-down and stays level in contact, so the legs land and push
# off level instead of the body swinging its pitch through ~46 deg within each 0.16 s
# contact. With the paper's attitude that swing keeps a command at a limit 72% of the
# time and the peak position error in contact is 0.39 m; here 31% and 0.084 m.
base_scenario: jump.yaml
name: jump_level
description: "Forward jumping at 30% gravity, attitude level in contact (variant of jump.yaml)"
plant:
  # 0.5 ms with four integration substeps (the dynamics at 0.125 ms), by the convergence rule
  # (analysis/step_size_study.py): every metric within 2.9%, the energy within 0.1%, of h/4 (0.125 ms,
  # four substeps). With two substeps the peak position and attitude errors are 7.2% off: a short
  # rebound after the first landing needs the finer step. On the MultibodyPlant this variant needs
  # h = 0.25 ms (at 0.5 ms the speed lost per landing is 12.5% off).
  kind: !ReducedCoordinates
    substeps: 4
reference: !BouncingBall
  attitude: velocity_level_in_contact
  level_band_m: 0.05          # m: a quarter of the 0.2 m drop (0.10 and 0.15 m were tried: worse conditioned)
