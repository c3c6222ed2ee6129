"""Computations on results (metrics, contact, actuation, linearisation): numbers only, no plotting."""
