"""A Meshcat replay of a run, exported as one self-contained HTML file (no network)."""

import numpy as np
from pydrake.geometry import Meshcat, MeshcatVisualizer, MeshcatVisualizerParams, Rgba, Role, Sphere
from pydrake.math import RigidTransform
from pydrake.systems.framework import DiagramBuilder

from smors_drake import pcc
from smors_drake.model.plant import build_plant

ARC_BEADS = 9  # beads per segment that trace its constant-curvature arc (each of the beam radius)


def arc_points(q: float, L: float, n: int = ARC_BEADS) -> np.ndarray:
    """(n, 3) points along a segment's arc in its start frame: (u, 0, -w) at s = 0..L."""
    sigma = np.linspace(0.0, 1.0, n)
    u = L * sigma * pcc.sinc(q * sigma)
    w = L * sigma * np.sin(0.5 * q * sigma) * pcc.sinc(0.5 * q * sigma)
    return np.column_stack([u, np.zeros(n), -w])


def write_replay(result, path, fps: float = 30.0) -> None:
    """Record the logged states at ``fps`` in Meshcat and save ``meshcat.StaticHtml()``.

    Meshcat serves on localhost only; the HTML it exports embeds the scene and the
    animation and loads nothing from the network.
    """
    loaded = result.loaded
    builder = DiagramBuilder()
    soft = loaded.scenario.arm_model == "pcc"
    handles = build_plant(builder, loaded.params, loaded.scenario.arm_model, settings=loaded.scenario.plant,
                          chord_visuals=not soft)
    meshcat = Meshcat()
    params = MeshcatVisualizerParams()
    params.role = Role.kIllustration
    visualizer = MeshcatVisualizer.AddToBuilder(builder, handles.scene_graph, meshcat, params)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    plant_context = handles.plant.GetMyMutableContextFromRoot(context)
    vis_context = visualizer.GetMyContextFromRoot(context)
    nq = handles.plant.num_positions()
    # a fixed camera beside the path, looking at its middle from the side
    fq = handles.floating_joint.position_start()
    hub_path = result.states[:, fq + 4 : fq + 7] if len(result.states) else np.zeros((1, 3))
    mid = 0.5 * (hub_path.min(axis=0) + hub_path.max(axis=0))
    span = max(float(np.ptp(hub_path[:, 0])), 1.5)
    meshcat.SetCameraPose(mid + np.array([0.0, -1.1 * span, 0.45 * span]), mid)
    recording = visualizer.StartRecording(set_transforms_while_recording=False)
    assert recording is not None
    orange = Rgba(0.95, 0.55, 0.1, 1.0)
    if soft:  # each soft segment as beads along its arc, animated with the recording
        for s in handles.segments:
            for b in range(ARC_BEADS):
                meshcat.SetObject(f"/smors_arcs/arm{s.arm}_seg{s.j}/bead{b}",
                                  Sphere(loaded.params.soft_arm.beam_radius_m), orange)
    t = result.times
    for t_frame in np.arange(0.0, t[-1] + 1e-9, 1.0 / fps):
        k = min(int(np.searchsorted(t, t_frame)), len(t) - 1)
        context.SetTime(float(t[k]))
        handles.plant.SetPositions(plant_context, result.states[k, :nq])
        visualizer.ForcedPublish(vis_context)
        if soft:
            frame = recording.frame(float(t[k]))
            q = handles.plant.GetPositions(plant_context)
            for s in handles.segments:
                X_WS = s.revolute1.frame_on_parent().CalcPoseInWorld(plant_context)
                curvature = q[s.q_indices[0]] + q[s.q_indices[3]]
                for b, p in enumerate(arc_points(curvature, s.length_m)):
                    recording.SetTransform(frame, f"/smors_arcs/arm{s.arm}_seg{s.j}/bead{b}", X_WS @ RigidTransform(p))
    visualizer.StopRecording()
    visualizer.PublishRecording()
    with open(path, "w") as f:
        f.write(meshcat.StaticHtml())
