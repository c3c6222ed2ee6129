"""A Meshcat replay of a run, exported as one self-contained HTML file (no network)."""

import numpy as np
from pydrake.geometry import Meshcat, MeshcatVisualizer, MeshcatVisualizerParams, Role
from pydrake.systems.framework import DiagramBuilder

from smors_drake.model.plant import build_plant


def write_replay(result, path, fps: float = 30.0) -> None:
    """Record the logged states at ``fps`` in Meshcat and save ``meshcat.StaticHtml()``.

    Meshcat serves on localhost only; the HTML it exports embeds the scene and the
    animation and loads nothing from the network.
    """
    loaded = result.loaded
    builder = DiagramBuilder()
    handles = build_plant(builder, loaded.params, loaded.scenario.arm_model, time_step_s=result.built.time_step_s)
    meshcat = Meshcat()
    params = MeshcatVisualizerParams()
    params.role = Role.kIllustration
    visualizer = MeshcatVisualizer.AddToBuilder(builder, handles.scene_graph, meshcat, params)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    plant_context = handles.plant.GetMyMutableContextFromRoot(context)
    vis_context = visualizer.GetMyContextFromRoot(context)
    nq = handles.plant.num_positions()
    recording = visualizer.StartRecording(set_transforms_while_recording=False)
    assert recording is not None
    t = result.times
    for t_frame in np.arange(0.0, t[-1] + 1e-9, 1.0 / fps):
        k = min(int(np.searchsorted(t, t_frame)), len(t) - 1)
        context.SetTime(float(t[k]))
        handles.plant.SetPositions(plant_context, result.states[k, :nq])
        visualizer.ForcedPublish(vis_context)
    visualizer.StopRecording()
    visualizer.PublishRecording()
    with open(path, "w") as f:
        f.write(meshcat.StaticHtml())
