"""The built-in scenario variants (importing this package registers them).

Controllers (``controller:`` tags): ``!PaperController`` (the paper's controller),
``!Passive`` (no actuation). References (``reference:`` tags): ``!Setpoint``,
``!BouncingBall`` (the paper's jump). Each file is one variant: its typed
parameters, how it validates itself and adds itself to the diagram, and what it adds
to metrics, figures and the report. ``control/README.md`` shows how to write one.
"""

from smors_drake.variants import bouncing_ball, paper_controller, passive, setpoint  # noqa: F401
