# The identified paper design (issue #23): a SMORS on which the paper's own controller, gait and
# desired attitude (read as the transpose of the velocity-aligned frame) give both of the paper's
# experiments: Fig. 3 and Fig. 4 (diagrams/README.md, "The identified paper design").
#
# The paper gives none of these numbers. They were IDENTIFIED, not measured: CMA-ES searched them within
# physically argued ranges (diagrams/studies/paper_design_fig3.yaml, then paper_design.yaml; this is
# the latter's best design, g013/p04, rounded to three figures). The default vehicle stays as it is.
# What it takes to build (python -m smors_drake.model.buildable diagrams/vehicles/paper_design.yaml;
# tests/test_params.py holds these numbers to it):
#   - 2.74 kg in all; thrust-to-weight 3.3 (6 x 14.7 N); hover needs 7.50-8.13 N per rotor (55% of
#     the limit at most: the rotors are tilted 49 deg);
#   - the 9 in propellers at 14.7 N turn at 9453 rpm, 10.3 V of back-EMF at 920 rpm/V (a 3S battery;
#     4S for headroom under load), 297 W of ideal shaft power each: a 2216-2814 class motor;
#   - segment 1: EI = 0.69 N m^2, segment 2 (the leg): EI = 2.28 N m^2. As solid beams of the arms'
#     24 mm diameter that is E = 42 and 140 MPa, both TPU 60-70D (the leg the harder grade).
# Only these keys differ from smors_drake/data/default_vehicle.yaml.
hub:
  mass_kg: 2.0    # kg, the top of the searched 0.8-2.0: a 6S 5000 mAh battery class (1.2 on the default)
rotor:
  tilt_rad: 0.852       # rad, 48.8 deg (35 on the default): near the searched 50 deg edge
  thrust_max_N: 14.7    # N, 1.5 kgf per motor (9 on the default)
soft_arm:
  segment1:
    bending_stiffness_Nm_per_rad: 3.45   # N m/rad (6 on the default)
    rest_curvature_rad: 0.729            # rad (0.5 on the default)
  segment2:
    bending_stiffness_Nm_per_rad: 15.2   # N m/rad (8 on the default): the stiff leg the vehicle lands on
    rest_curvature_rad: 0.638            # rad (0.8 on the default)
contact:
  static_friction: 0.2    # the skids of vehicles/skids.yaml, as the main job
  dynamic_friction: 0.2
