"""The vehicle's model: the augmented-chain plant, its geometry and manifold systems, the reduced
PCC dynamics (Drake-evaluated; compiled in ``smors_drake.compiled``), the reduced-coordinate plant
and the hover trim."""
