"""The vehicle's model: the augmented-chain plant, its geometry and manifold systems, the reduced
PCC dynamics (Drake-evaluated and compiled) and the hover trim."""
