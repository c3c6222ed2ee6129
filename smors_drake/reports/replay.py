"""A Meshcat replay of a run, exported as one self-contained HTML file (no network)."""

import html
from pathlib import Path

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


FORCE_SCALE_M_PER_N = 0.02  # arrow length per newton of the ground's force on a tip (a tip's share of the
# weight, ~6 N, draws 12 cm)
FOLLOW_SPAN_M = 1.5  # a run whose hub moves farther than this is replayed with the view following it
MAX_GROUND_LINES = 400  # the ground lines of a followed replay (a 200 m path at 0.5 m)
OVERLAY = "/drake/smors_overlay"  # under /drake, so the view's shift moves it with the vehicle's world


REPLAY_LEGEND_MARK = "smors-replay-legend:"  # the legend, as JSON in an HTML comment (the report reads it)


def replay_overlay(title: str, subtitle: str, legend: list[tuple[str, str]], duration_s: float) -> str:
    """The HTML of the replay's own panel (top left): its title, a legend of every drawn element and
    playback that is always visible: play/pause, restart, a time slider and the time."""
    import json

    items = "".join(f'<div class="smors-item"><span class="smors-swatch" style="background:{colour}"></span>'
                    f"{html.escape(text)}</div>" for colour, text in legend)
    return f"""
<!-- {REPLAY_LEGEND_MARK} {json.dumps([text for _, text in legend])} -->
<div id="smors-overlay">
  <div class="smors-title">{html.escape(title)}</div>
  <div class="smors-subtitle">{html.escape(subtitle)}</div>
  {items}
  <div class="smors-controls">
    <button id="smors-play" type="button">&#10074;&#10074; pause</button>
    <button id="smors-restart" type="button">&#8634; restart</button>
    <input id="smors-slider" type="range" min="0" max="{duration_s:.6g}" step="0.001" value="0">
    <span id="smors-time">t = 0.00 s / {duration_s:.2f} s</span>
  </div>
  <div class="smors-hint">Drag to rotate, scroll to zoom, right-drag to pan; Meshcat's own menu: "Open Controls".</div>
</div>
<style>
  #smors-overlay {{ position: fixed; top: 8px; left: 8px; z-index: 10; max-width: 430px; padding: 8px 10px;
    background: rgba(255, 255, 255, 0.88); border-radius: 6px; font: 13px/1.35 sans-serif; color: #222; }}
  .smors-title {{ font-weight: bold; font-size: 15px; }}
  .smors-subtitle {{ color: #555; margin-bottom: 4px; }}
  .smors-swatch {{ display: inline-block; width: 22px; height: 8px; margin-right: 6px; border-radius: 2px;
    vertical-align: middle; }}
  .smors-controls {{ margin-top: 6px; display: flex; align-items: center; gap: 6px; flex-wrap: wrap; }}
  #smors-slider {{ width: 150px; }}
  #smors-time {{ font-variant-numeric: tabular-nums; min-width: 120px; }}
  .smors-hint {{ color: #666; font-size: 11px; margin-top: 4px; }}
</style>
<script>
(function () {{
  const duration = {duration_s:.6g};
  const play = document.getElementById("smors-play"), restart = document.getElementById("smors-restart");
  const slider = document.getElementById("smors-slider"), readout = document.getElementById("smors-time");
  let dragging = false;
  function animator() {{ return (typeof viewer !== "undefined") ? viewer.animator : null; }}
  function show() {{
    const a = animator();
    if (!a) return;
    const t = Math.min(a.time, duration);
    if (!dragging) slider.value = t;
    readout.textContent = "t = " + t.toFixed(2) + " s / " + duration.toFixed(2) + " s";
    play.innerHTML = a.playing ? "&#10074;&#10074; pause" : "&#9654; play";
  }}
  play.addEventListener("click", function () {{
    const a = animator();
    if (!a) return;
    if (a.playing) {{ a.pause(); }} else {{ a.play(); }}
    show();
  }});
  restart.addEventListener("click", function () {{
    const a = animator();
    if (!a) return;
    a.reset(); a.play(); show();
  }});
  slider.addEventListener("input", function () {{
    const a = animator();
    if (!a) return;
    dragging = true;
    if (a.playing) a.pause();
    const t = parseFloat(slider.value);
    a.seek(t); a.display_progress(t); show();
  }});
  slider.addEventListener("change", function () {{ dragging = false; }});
  setInterval(show, 100);
}})();
</script>
"""


def replay_legend(path) -> list[str]:
    """The legend a replay.html was written with (what it draws), [] for one without."""
    import json
    import re

    try:
        text = open(path, encoding="utf-8", errors="replace").read()
    except OSError:
        return []
    found = re.search(r"<!-- " + re.escape(REPLAY_LEGEND_MARK) + r" (.*?) -->", text)
    try:
        return [str(x) for x in json.loads(found.group(1))] if found else []
    except ValueError:
        return []


def _arrow_transform(point, force):
    """The pose of a unit arrow along +z (base at the origin) pointing along ``force`` from ``point``."""
    from pydrake.math import RotationMatrix

    f = np.asarray(force, float)
    n = float(np.linalg.norm(f))
    axis = f / n if n > 0 else np.array([0.0, 0.0, 1.0])
    z = np.array([0.0, 0.0, 1.0])
    v, c = np.cross(z, axis), float(z @ axis)
    if np.linalg.norm(v) < 1e-9:
        R = RotationMatrix() if c > 0 else RotationMatrix.MakeXRotation(np.pi)
    else:
        K = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
        R = RotationMatrix(np.eye(3) + K + K @ K / (1 + c))
    return RigidTransform(R, np.asarray(point, float))


def _quiet_meshcat() -> Meshcat:
    """A Meshcat for recording only: its "listening at http://localhost:..." line is not logged (nobody
    is meant to connect; a live viewer is the scenario's ``meshcat: true``)."""
    import logging

    drake_log = logging.getLogger("drake")

    def drop(record: logging.LogRecord) -> bool:
        return "Meshcat listening for connections" not in record.getMessage()

    drake_log.addFilter(drop)
    try:
        return Meshcat()
    finally:
        drake_log.removeFilter(drop)


def write_replay(result, path, fps: float = 30.0) -> None:
    """Record the logged states at ``fps`` in Meshcat and save ``meshcat.StaticHtml()``.

    Drawn beside the vehicle: the reference path (blue) and a blue marker at the reference point (for
    the bouncing ball the ball itself, translucent), the hub's own path (grey), the ground's force
    on each soft-arm tip (red arrows, ``FORCE_SCALE_M_PER_N``) and a grasp's object (green) at its
    logged pose. A run that moves farther than
    ``FOLLOW_SPAN_M`` is replayed with the view following the hub: the world (everything under
    /drake) is shifted back by the hub's horizontal displacement while the camera stays, so the
    vehicle stays framed and the ground and the paths move. Meshcat serves on localhost only; the
    HTML it exports embeds everything and loads nothing.
    """
    from pydrake.geometry import Cylinder

    from smors_drake.layout import REFERENCE

    loaded = result.loaded
    builder = DiagramBuilder()
    soft = loaded.scenario.arm_model == "pcc"
    params = loaded.true_params
    obj = loaded.scenario.object
    handles = build_plant(builder, params, loaded.scenario.arm_model, settings=loaded.scenario.plant.settings(),
                          chord_visuals=not soft, grasp_object=obj if obj.present else None)
    object_states = result.signals.get("object_state") if handles.object_body is not None else None
    meshcat = _quiet_meshcat()
    vis_params = MeshcatVisualizerParams()
    vis_params.role = Role.kIllustration
    visualizer = MeshcatVisualizer.AddToBuilder(builder, handles.scene_graph, meshcat, vis_params)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    plant_context = handles.plant.GetMyMutableContextFromRoot(context)
    vis_context = visualizer.GetMyContextFromRoot(context)
    nq = handles.nq
    fq = handles.floating_joint.position_start()
    t = result.times
    hub_path = result.states[:, fq + 4 : fq + 7] if len(result.states) else np.zeros((1, 3))
    follow = float(np.ptp(hub_path[:, 0]) + np.ptp(hub_path[:, 1])) > FOLLOW_SPAN_M
    start = hub_path[0]
    legend = [("#9a9a9a", "the vehicle: hub, rigid arms and rotor discs (its illustration geometry)")]
    if object_states is not None:
        legend.append(("#33a64d", f"the object: a ball of {1000 * obj.radius_m:.0f} mm radius and {obj.mass_kg:g} kg "
                                  "(green), at its logged pose"))
    if follow:  # a 3/4 view 1.8 m from the vehicle, kept while the world moves under it
        meshcat.SetCameraPose(start + np.array([-1.0, -1.5, 0.8]), start + np.array([0.0, 0.0, -0.1]))
        meshcat.SetProperty("/Grid", "visible", False)  # the grid would stand still while the world moves
        # every 0.5 m under the path, at most MAX_GROUND_LINES of them (a run that flew off, e.g. one that
        # diverged, would otherwise ask for millions)
        lines = np.arange(np.floor(hub_path[:, 0].min()) - 2.0, hub_path[:, 0].max() + 3.0, 0.5)
        for x in lines[:: max(1, int(np.ceil(len(lines) / MAX_GROUND_LINES)))]:
            meshcat.SetLine(f"{OVERLAY}/ground_lines/x{x:+.1f}", np.array([[x, x], [-2.0, 2.0], [0.002, 0.002]]),
                            1.0, Rgba(0.5, 0.5, 0.45, 1.0))
        legend.append(("#807f73", "ground lines every 0.5 m: the view follows the hub, the world moves under it"))
    else:
        mid = 0.5 * (hub_path.min(axis=0) + hub_path.max(axis=0))
        meshcat.SetCameraPose(mid + np.array([-1.2, -1.8, 1.0]), mid)
    if len(t) > 1:
        meshcat.SetLine(f"{OVERLAY}/hub_path", np.ascontiguousarray(hub_path.T), 1.0, Rgba(0.4, 0.4, 0.4, 1.0))
        legend.append(("#666666", "the hub's path (grey line)"))
    ref = result.signals.get("reference")
    if ref is not None and len(ref):
        p_d = REFERENCE.get(ref, "p_d")
        meshcat.SetLine(f"{OVERLAY}/reference_path", np.ascontiguousarray(p_d.T), 2.0, Rgba(0.1, 0.3, 0.9, 1.0))
        radius = loaded.scenario.reference.replay_marker_radius_m() if loaded.scenario.reference else 0.02
        meshcat.SetObject(f"{OVERLAY}/reference_point", Sphere(radius),
                          Rgba(0.1, 0.3, 0.9, 0.8 if radius <= 0.05 else 0.2))  # a ball: translucent
        legend.append(("#1a4de6", "the reference path (blue line)"))
        legend.append(("rgba(26, 77, 230, 0.35)" if radius > 0.05 else "#1a4de6",
                       f"the reference's ball, {radius:.3g} m radius (translucent blue): the reference point rides it"
                       if radius > 0.05 else "the reference point (blue sphere)"))
    tips = result.built.systems.get("tip_contact_forces")
    samples = tips.samples if tips is not None else []
    sample_times = np.array([s[0] for s in samples])
    red = Rgba(0.9, 0.1, 0.1, 1.0)
    if samples:
        legend.append(("#e61a1a", f"the ground's force on each soft-arm tip (red arrow, {100 * FORCE_SCALE_M_PER_N:g} "
                                  "cm per N)"))
    for k in range(3 if samples else 0):  # unit arrows (1 m along +z), scaled per frame
        meshcat.SetObject(f"{OVERLAY}/tip_forces/tip{k}/shaft", Cylinder(0.006, 1.0), red)
        meshcat.SetTransform(f"{OVERLAY}/tip_forces/tip{k}/shaft", RigidTransform([0.0, 0.0, 0.5]))
    recording = visualizer.StartRecording(set_transforms_while_recording=False)
    assert recording is not None
    orange = Rgba(0.95, 0.55, 0.1, 1.0)
    if soft:  # each soft segment as beads along its arc, animated with the recording
        legend.append(("#f28c1a", "the soft arms: beads along each PCC segment's constant-curvature arc (orange)"))
        for s in handles.segments:
            for b in range(ARC_BEADS):
                meshcat.SetObject(f"{OVERLAY}/arcs/arm{s.arm}_seg{s.j}/bead{b}", Sphere(params.soft_arm.beam_radius_m),
                                  orange)
    for t_frame in np.arange(0.0, t[-1] + 1e-9, 1.0 / fps):
        k = min(int(np.searchsorted(t, t_frame)), len(t) - 1)
        context.SetTime(float(t[k]))
        handles.plant.SetPositions(plant_context, handles.model_instance, result.states[k, :nq])
        if object_states is not None and len(object_states) > k:  # a grasp's object, at its logged pose
            handles.plant.SetPositions(plant_context, handles.object_instance, object_states[k, :7])
        visualizer.ForcedPublish(vis_context)
        frame = recording.frame(float(t[k]))
        if follow:
            shift = start - hub_path[k]
            shift[2] = 0.0
            recording.SetTransform(frame, "/drake", RigidTransform(shift))
        if ref is not None and len(ref):
            recording.SetTransform(frame, f"{OVERLAY}/reference_point", RigidTransform(p_d[k]))
        if samples:
            j = min(int(np.searchsorted(sample_times, t[k])), len(samples) - 1)
            forces = samples[j][1]
            for tip in range(3):
                f, point = forces[3 * tip:3 * tip + 3], forces[9 + 3 * tip:12 + 3 * tip]
                length = float(np.linalg.norm(f)) * FORCE_SCALE_M_PER_N
                recording.SetTransform(frame, f"{OVERLAY}/tip_forces/tip{tip}", _arrow_transform(point, f))
                recording.SetProperty(frame, f"{OVERLAY}/tip_forces/tip{tip}", "scale",
                                      [1.0, 1.0, max(length, 1e-4)])
                recording.SetProperty(frame, f"{OVERLAY}/tip_forces/tip{tip}", "visible", bool(length > 1e-3))
        if soft:
            q = handles.plant.GetPositions(plant_context)
            for s in handles.segments:
                X_WS = s.revolute1.frame_on_parent().CalcPoseInWorld(plant_context)
                curvature = q[s.q_indices[0]] + q[s.q_indices[3]]
                for b, point in enumerate(arc_points(curvature, s.length_m)):
                    recording.SetTransform(frame, f"{OVERLAY}/arcs/arm{s.arm}_seg{s.j}/bead{b}",
                                           X_WS @ RigidTransform(point))
    visualizer.StopRecording()
    visualizer.PublishRecording()
    scenario = loaded.scenario
    source = Path(loaded.path).name if loaded.path is not None else "a scenario built in Python"
    title = f"SMORS replay: {scenario.name or source}"
    subtitle = f"{source}, {float(t[-1]):.2f} s simulated, status {result.status}"
    page = meshcat.StaticHtml().replace("<title>Drake MeshCat</title>", f"<title>{html.escape(title)}</title>", 1)
    page = page.replace("</body>", replay_overlay(title, subtitle, legend, float(t[-1])) + "</body>", 1)
    with open(path, "w") as f:
        f.write(page)
