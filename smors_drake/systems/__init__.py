"""Drake systems of SMORS: rotors, arm forces, controller, references."""
