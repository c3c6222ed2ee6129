"""Drake systems of the plant side: rotors, propellers and tendons, the plant-to-reduced state map."""
