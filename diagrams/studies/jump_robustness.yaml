# Monte Carlo robustness of the energy-saving gait (jump_efficient.yaml): what is uncertain
# in a real vehicle, sampled per point; the controller always knows the nominal vehicle.
#   smors study diagrams/studies/jump_robustness.yaml --out runs/robustness [--workers N | --dask-local N]
name: jump_robustness
description: >-
  The energy-saving gait with the simulated vehicle's hub mass, inertia and centre of mass
  unknown to the controller, the ground's friction and the tips' stiffness uncertain, motor
  lag, a state estimate with noise, and a gust on the hub.
base_scenario: ../jump_efficient.yaml
overrides:
  # what a motion-capture or VIO estimate and an IMU give: 5 mm, 0.5 deg, 5 cm/s, 0.02 rad/s
  - "controller.state_noise={position_std_m: 0.005, attitude_std_deg: 0.5, velocity_std_mps: 0.05, angular_velocity_std_radps: 0.02}"
  - "wind_gust.duration_s=0.5"                  # s, a 1 - cosine gust of half a second
  # as the energy sweeps: lost beyond 0.5 m or 30 deg; a hub or rotor strike counts
  - "limits={max_position_error_m: 0.5, max_attitude_error_deg: 30.0, ground_strike: true, stop: true}"
design: !MonteCarlo
  samples: 64
  seed: 2022
  keys:
    # model error (true_vehicle.*: the plant only): +-10% hub mass and inertia, 5 mm centre of mass offset
    - {key: true_vehicle.hub.mass_kg, kind: uniform, lo: 0.9, hi: 1.1, relative: true}
    - {key: true_vehicle.hub.inertia_kgm2, kind: uniform, lo: 0.9, hi: 1.1, relative: true}
    - {key: true_vehicle.hub.com_offset_m, kind: uniform, lo: -0.005, hi: 0.005, per_element: true}
    # the ground and the feet (the controller has no contact model, so vehicle.* is the same)
    - {key: vehicle.contact.dynamic_friction, kind: uniform, lo: 0.1, hi: 1.0,
       also_keys: [vehicle.contact.static_friction]}
    - {key: vehicle.contact.tip_hydroelastic_modulus_Pa, kind: loguniform, lo: 0.5, hi: 2.0, relative: true}
    # motors: first-order lag of 0-40 ms (the controller assumes none)
    - {key: vehicle.rotor.motor_time_constant_s, kind: uniform, lo: 0.0, hi: 0.04}
    # a gust of up to 2 N per axis (10% of the weight) at a random time
    - {key: wind_gust.force_N, kind: uniform, lo: -2.0, hi: 2.0, per_element: true}
    - {key: wind_gust.start_s, kind: uniform, lo: 0.5, hi: 3.0}
