"""The compiled twin (numba): the reduced model, the control law and the reduced plant's step, held equal to Drake.

- ``tree``: the tree converter, the Drake plant's multibody tree as two flat arrays (``CompiledTree``);
- ``dynamics``: the model kernels (B_q, h, G, the tip-depth task, body kinematics, plant -> reduced state);
- ``law``: the control law's kernels (tasks, allocation, the box QP);
- ``step``: the reduced plant's step kernels (tip contact, the implicit Newton step, substeps, the manifold map);
- ``cache``: the one cache site (``LAYOUT_SIGNATURE`` over every kernel file, ``recompile_if_stale``, ``warm_up``);
- ``vehicle``: the Python side, one vehicle's packed inputs and the calls (``CompiledLaw``, ``compiled_vehicle``).

The Drake systems built on them live with their kind: ``control.law.SmorsControlLaw`` (the hot path of
``control.controller.SmorsController``) and ``model.reduced_plant.ReducedPlant``. This package imports
``layout``, ``pcc`` and the model it is read from (``model.reduced``), never the systems built on it.
"""
