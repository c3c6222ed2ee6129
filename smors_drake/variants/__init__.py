"""The built-in scenario variants (importing this package registers them; ``base`` is their base classes).

Plant kinds (``plant.kind:`` tags): ``!MultibodyChain`` (the augmented-chain MultibodyPlant, the model),
``!ReducedCoordinates`` (the same vehicle in its 12 PCC coordinates). Controllers (``controller:`` tags):
``!PaperController`` (the paper's controller), ``!Passive`` (no actuation). References (``reference:``
tags): ``!Setpoint``, ``!BouncingBall`` (the paper's jump), ``!PickAndPlace`` (a grasp of the scenario's
``object``). Each file is one variant: its typed
parameters, how it validates itself and adds itself to the diagram, and what it adds to metrics,
figures and the report. ``control/README.md`` shows how to write a controller or a reference,
``model/README.md`` a plant kind.
"""

from smors_drake.variants import (  # noqa: F401
    bouncing_ball,
    multibody_chain,
    paper_controller,
    passive,
    pick_and_place,
    reduced_coordinates,
    setpoint,
)
