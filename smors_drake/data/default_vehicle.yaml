# SMORS default vehicle. The paper (Ryll & Katzschmann, ICRA 2022) gives no
# masses, lengths or constants; each value below is a physically plausible
# choice for a 0.5 m class tilted hexarotor, with its unit and reason.
# Units are SI and are also carried by every key name.
# Sign convention: a segment curvature q > 0 curls the soft arm downwards.

hub:
  # Carbon frame, 4S 3 Ah battery (~0.35 kg), flight controller, ESCs, tendon
  # winches and the three rigid arm tubes; motors and arms are counted apart.
  mass_kg: 1.2
  # Principal inertia about its centre of mass [Ixx, Iyy, Izz], kg m^2: a 1.2 kg flat body with
  # its mass spread to ~0.15 m (radius of gyration 0.10 m in-plane, 0.135 m yaw).
  inertia_kgm2: [0.012, 0.012, 0.022]
  # m, the hub's centre of mass in B: the battery centred under the frame (robustness
  # studies move it in the simulated vehicle only: true_vehicle.hub.com_offset_m).
  com_offset_m: [0.0, 0.0, 0.0]
  radius_m: 0.06    # m, central plate radius (collision cylinder)
  height_m: 0.05    # m, battery stack height (collision cylinder, centred on O_B)
  arm_tube_radius_m: 0.008  # m, 16 mm carbon tubes of the rigid arms (drawn; their mass is in mass_kg)

rotor:
  rigid_arm_length_m: 0.25  # m, l: 0.5 m motor-to-motor diameter class
  # rad, alpha = 35 deg: the smallest round tilt at which the vehicle holds a
  # 20 deg roll in hover within the thrust limits (measured with the hover trim:
  # at 20 deg tilt a static roll above ~12 deg needs negative thrust, at 30 deg
  # the smallest thrust is 0.35 N, at 35 deg 1.0 N). Fixed-tilt fully actuated
  # hexarotors use 15-35 deg; the price is cos(35 deg) = 0.82 of the thrust
  # going into lift in hover.
  tilt_rad: 0.611
  # N/(rad/s)^2, c_f of a 9x4.5 in propeller: 3.3 N hover thrust at ~470 rad/s (4500 rpm).
  thrust_coefficient_N_s2: 1.5e-5
  # m, c_f^tau = drag torque / thrust, 0.01-0.02 m for 9-10 in propellers.
  drag_torque_ratio_m: 0.016
  thrust_min_N: 0.3   # N, idle thrust: ESCs keep the motors spinning
  thrust_max_N: 9.0   # N, ~0.9 kgf per motor: thrust-to-weight ~2.9 for the vehicle
  mass_kg: 0.065      # kg, motor (50 g) + propeller (10 g) + mount (5 g)
  # m, the rotor as a solid cylinder about its propeller axis: a 2212-size motor bell is
  # ~28 mm across and ~26 mm tall, the hub of the propeller adds a few mm.
  body_radius_m: 0.02
  body_height_m: 0.03
  propeller_radius_m: 0.114  # m, 9 in propeller; discs 0.25 m apart do not overlap
  disc_thickness_m: 0.01     # m, the swept disc as a collision cylinder: blade thickness plus flex
  # s, 0 = ideal rotors as in the paper; ~0.02-0.05 s for real 9 in motors.
  motor_time_constant_s: 0.0
  # -, hover figure of merit P_ideal / P: 0.5-0.7 for small UAV propellers
  # (Leishman, Principles of Helicopter Aerodynamics, ch. 2).
  figure_of_merit: 0.6
  air_density_kg_m3: 1.225  # kg/m^3, ISA sea level
  # DC motor of the electrical energy measure (P = V I with V = k_e w + R I, I = tau / k_t + I_0,
  # tau = c_f^tau f): a 2212-size 920 KV outrunner, the usual motor for 9-10 in propellers on 4S.
  motor_velocity_constant_rpm_per_V: 920.0  # rpm/V, k_e = k_t = 60 / (2 pi KV) = 0.0104 V s/rad
  motor_resistance_ohm: 0.12                # ohm, winding resistance (datasheets: 0.1-0.15)
  motor_no_load_current_A: 0.5              # A, at 10 V (datasheets: 0.3-0.6)

soft_arm:
  # m, arms start at the hub rim.
  root_offset_m: 0.05
  segment1:  # root to propeller mount
    length_m: 0.20    # m, L_1: propeller at 0.25 m from O_B when straight, like l
    mass_kg: 0.06     # kg, TPU beam with constraint layer and brackets (~0.3 kg/m)
    # N m/rad, k_1 = EI/L_1 with EI = 1.2 N m^2 (a ~15 mm TPU beam with a stiff
    # constraint layer): hover thrust bends it by ~0.1 rad, landing by ~0.25 rad.
    bending_stiffness_Nm_per_rad: 6.0
    # N m s/rad, ~10% of critical damping of the first bending mode (~5 Hz).
    bending_damping_Nms_per_rad: 0.04
    # rad, pre-curved downwards like a landing leg, so the tips are the lowest
    # points of the vehicle at rest and the tendon can straighten or curl it.
    rest_curvature_rad: 0.5
  segment2:  # propeller mount to tip (end effector), the leg the vehicle lands on
    # m, L_2: long and curled enough that the tips, not the 35 deg tilted rotor
    # discs below the mounts, touch the ground at rest (0.10 m let the discs touch).
    length_m: 0.15
    mass_kg: 0.045    # kg, same beam (~0.3 kg/m)
    bending_stiffness_Nm_per_rad: 8.0    # N m/rad, k_2 = EI/L_2, same EI = 1.2 N m^2 as segment 1
    bending_damping_Nms_per_rad: 0.012   # N m s/rad, ~10% of critical (~20 Hz mode)
    # rad, curled down into a leg. Not more: at 1.0 rad the tip points almost
    # straight down, its depth barely changes with q_2, the tip-depth task of the
    # controller becomes ill-conditioned and its zero dynamics unstable (measured:
    # closed-loop eigenvalue +4600 1/s at 1.0 rad, all stable at 0.8 rad).
    rest_curvature_rad: 0.8
  # m, cross-section radius of the beam with its brackets (~24 mm across): the segment's
  # inertia about its chord is that of a solid cylinder, m r^2 / 2.
  beam_radius_m: 0.012
  tip_mass_kg: 0.01         # kg, rubber contact pad
  tip_radius_m: 0.015       # m, contact pad sphere
  tendon_torque_max_Nm: 3.0 # N m, winch limit: curls segment 1 by 0.5 rad against k_1

contact:
  # Pa, soft rubber pad (Shore ~40A, E ~ 1-2 MPa) softened by its foam core.
  tip_hydroelastic_modulus_Pa: 5.0e5
  # Pa, hub shell and propeller guards (stiff plastic seen through a thin skin).
  body_hydroelastic_modulus_Pa: 1.0e7
  # m, resolution hints of the compliant meshes: a quarter of the tip pad radius, by the mesh study of
  # analysis/step_size_study.py --tip-meshes (README, step-size study: the jump at 0.5 ms within the
  # convergence rule of a 1.875 mm mesh; half the radius, 7.5 mm, was not), at 15% more CPU per step.
  # The hub and the rotor discs only matter if they strike the ground.
  tip_mesh_resolution_m: 0.00375
  body_mesh_resolution_m: 0.02
  rotor_mesh_resolution_m: 0.05
  # s/m, Hunt-Crossley: rubber on concrete has a restitution of ~0.5 at 1 m/s.
  hunt_crossley_dissipation_s_per_m: 2.0
  static_friction: 0.8   # rubber on concrete
  dynamic_friction: 0.8  # equal to static: keeps the SAP friction model regular

