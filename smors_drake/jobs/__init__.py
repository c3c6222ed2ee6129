"""User jobs: a scenario, linearisation or sweep into a run directory (logs, metrics, figures, report).

Within ``jobs/`` a module imports only the modules above it in this list (and the floors
above ``jobs/``: ``reports/``, ``evaluation/``, ``table_io``, ``yaml_io``, ...):

* ``rundir`` run directories;
* ``simulate`` the simulate job (a run into its directory);
* ``linearize`` the linearisation job; ``convergence`` the step-size rule's runs (the rule itself
  is ``evaluation.convergence``);
* ``worker`` what runs one point in a worker process (``Point``, ``run_point``, the warm-up);
* ``engines`` where the points run (``Engine``: a process pool, Dask);
* ``points`` many points, resumable and interruptible, on an engine;
* ``study_definition`` the typed study file (its designs, its points);
* ``optimize`` CMA-ES, ``study_results`` a study's table and summary, ``sweep`` the energy sweep;
* ``study`` runs a study.
"""
