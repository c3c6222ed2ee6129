# The grasp vehicle of issue #24: the default vehicle with longer legs and a stronger tendon winch, the
# smallest change found (analysis/README.md, "Which objects can the arms cage", the loaded map) that holds
# a useful sphere in hover with its weight on the arms. Each change alone holds nothing of 0.2 kg:
# the 3 N m winch with these legs leaves the held shapes at the tip-depth fold (no trim holds the load),
# the default legs with a 6 N m winch let the weight push the sphere through the tips or need more than
# the 9 N thrust limit. Only these keys differ from smors_drake/data/default_vehicle.yaml.
soft_arm:
  segment2:
    # m, L_2: 0.25 (0.15 on the default). The tips reach 0.32 m below the roots instead of 0.24, so the
    # cage is deep enough to close its tips under a 0.13 m sphere (contacts ~30 deg below its equator)
    # without the sphere's top reaching the hub; a longer leg also keeps the tips, not the rotor discs,
    # the lowest points at rest.
    length_m: 0.25
    mass_kg: 0.075                      # kg, the same beam, ~0.3 kg/m
    bending_stiffness_Nm_per_rad: 4.8   # N m/rad, k_2 = EI/L_2 with the default's EI = 1.2 N m^2
  # N m, winch limit: twice the default's 3. The same servo on a spool of half the radius (or a 2:1 gear):
  # twice the tendon tension (~400 N on Dyneema rated > 1 kN) at half the closing speed. The held grasp
  # needs ~4.7-5.3 N m of tendon torque; 6 leaves a margin of ~0.8 N m.
  tendon_torque_max_Nm: 6.0
