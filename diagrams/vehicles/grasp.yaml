# The grasp vehicle of issue #24: the default vehicle with longer legs and a stronger tendon winch, the
# smallest change found (analysis/README.md, "The loaded map") that holds a useful sphere in hover with its
# weight on the arms (R = 110 mm, 0.33 kg, margins there). Each change alone holds no 0.2 kg sphere:
# with the 3 N m winch these legs cage only near the tip-depth fold, where no trim holds the load; the
# default legs with a 6 N m winch let the weight push the sphere through the tips or need more than the
# 9 N thrust limit. Fly it with the impedance arm (controller.gains.arm_control: impedance): with the
# paper's PFL tip-depth task its hover is unstable (max Re 948.5 1/s; analysis/README.md, the loaded map).
# Only these keys differ from smors_drake/data/default_vehicle.yaml.
rotor:
  # N: a 2306-size motor on the same 9 in propeller (9 N on the default). The closed arms tilt the soft arms'
  # rotors (q_1 ~ 1.3 rad), so holding the 0.33 kg ball in hover needs 8.5 N of their 9. With 9 N, 22 of the
  # 32 points of the grasp's Monte Carlo (diagrams/studies/grasp_robustness.yaml) lost tracking or struck a
  # rotor disc, their commands at a limit in 8-67% of their steps; three of them, rerun with 10 N, all held.
  # The caging maps of analysis/README.md were measured with 9 N.
  thrust_max_N: 10.0
soft_arm:
  segment2:
    # m, L_2: 0.25 (0.15 on the default). The tips reach 0.32 m below the roots instead of 0.24, so the
    # cage is deep enough to close its tips under a 0.11 m sphere (contacts 39 deg below its equator)
    # without the sphere's top reaching the hub. Not checked here: landing and the jump on these legs.
    length_m: 0.25
    mass_kg: 0.075                      # kg, the same beam, ~0.3 kg/m
    bending_stiffness_Nm_per_rad: 4.8   # N m/rad, k_2 = EI/L_2 with the default's EI = 1.2 N m^2
  # N m, winch limit: twice the default's 3. The same servo on a spool of half the radius (or a 2:1 gear):
  # twice the tendon tension at half the closing speed. The recommended grasp needs 5.0 N m of tendon
  # torque in hover; 6 leaves a margin of 1.0 N m.
  tendon_torque_max_Nm: 6.0
