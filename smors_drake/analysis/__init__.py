"""Metrics, figures and reports computed from simulation results."""
