"""A second physics engine as an anchor: the augmented rigid chain of SMORS in MuJoCo.

The MuJoCo model is generated here (an MJCF string) from the same vehicle parameters as the
Drake plant (``smors_drake.params``, the packaged default vehicle) and has the same tree:

* hub: a free body (``freejoint``), its inertia the hub's plus the three rigid-arm rotors';
* each soft arm i = 1, 3, 5 and segment j = 1, 2: body ``mid`` (joints hinge theta_1 about y,
  then slide d_2 along the rotated chord x; the segment mass as a cylinder along the chord)
  and body ``end`` (joints slide d_3, then hinge theta_4; the rotor after segment 1, the tip
  pad after segment 2), as ``model.plant`` builds them;
* bodies are defined at the rest shape (joint refs theta_0 = q0/2, d_0 = (L/2) sinc(theta_0)): MuJoCo
  scales its constraints with inverse weights computed at qpos0, and at an all-zero qpos0 (a collapsed
  chain) it made the chord constraint 20% soft;
* the PCC manifold by joint equalities: theta_4 = theta_1 and d_3 = d_2 (polycoef 0 1 0 0 0)
  and the chord d_2 = (L/2) sinc(theta_1) as a quartic in theta_1 - theta_0 (MuJoCo's polycoef is a
  quartic about the refs; ``chord_polycoef``), stiff: impedance 0.9999 and a time constant of two steps;
* bending springs 2k on each hinge at springref q0/2 and damping 2d on each, which on the
  manifold is exactly k (q - q0) and d qdot per segment (as in the Drake plant); Euler with its
  implicit damping off (``eulerdamp``, see ``build_mjcf``);
* contact: tip spheres (and hub, rotor discs) against a ground plane, MuJoCo soft contact with a
  direct stiffness-damping solref and a depth-dependent impedance fitted to the hydroelastic tip pad
  (``ContactChoice``), friction 0.8 on elliptic cones.

One run prints side by side: the cost of a step (MuJoCo at 2 ms and 0.25 ms against the Drake
soft plant and Drake's reduced-coordinate plant), a free oscillation (no gravity, no ground, hub
free in space) against the Drake plant and the continuous reduced PCC model, and the passive drop
of ``diagrams/drop.yaml``.
Nothing is asserted here (``tests/test_mujoco_anchor.py`` checks the model).

The package: ``model`` builds the MuJoCo model (MJCF, the chord quartic, the contact fit), ``drake`` the
Drake side it is compared with, ``timing`` times a step of each, ``comparison`` runs the free oscillation,
the drop and the model checks, and ``__main__`` prints the report.

    python -m analysis.mujoco_anchor [--duration 3.0] [--repeats 5]

Needs MuJoCo: ``pip install 'smors-drake[bench]'``.
"""
