"""User jobs: a scenario, linearisation or sweep into a run directory (logs, metrics, figures, report)."""
