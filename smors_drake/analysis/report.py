"""Self-contained HTML reports of run directories (figures embedded, no network)."""

import base64
import html
import json
import shutil
import subprocess
from pathlib import Path


def _table(metrics: dict) -> str:
    rows = []
    for key in sorted(metrics):
        value = metrics[key]
        if isinstance(value, float):
            text = f"{value:.6g}"
        elif isinstance(value, list):
            text = ", ".join(f"{v:.4g}" if isinstance(v, float) else
                             ("[" + ", ".join(f"{x:.4g}" for x in v) + "]" if isinstance(v, list) else str(v))
                             for v in value)
        else:
            text = str(value)
        rows.append(f"<tr><td><code>{html.escape(key)}</code></td><td>{html.escape(text)}</td></tr>")
    return "<table>" + "".join(rows) + "</table>"


PAPER_JUMP = {  # Ryll & Katzschmann, ICRA 2022, section Experiments (Fig. 3)
    "peak_position_error_m_contact": ("about 0.09 m", "peak norm position error, in contact"),
    "peak_attitude_error_deg_contact": ("about 8 deg", "peak norm attitude error, in contact"),
    "first_touch_order": ("the two back arms, then the front arm", "order in which the soft arms first touch"),
}


def _diagram_section(run_dir: Path) -> str:
    dot_file = run_dir / "diagram.dot"
    if not dot_file.exists():
        return ""
    dot = shutil.which("dot")
    if dot is None:
        return ("<h2>Diagram</h2><p><b>Graphviz 'dot' was not found</b>, so the diagram picture is missing "
                "(install it, e.g. <code>apt-get install graphviz</code>, and run <code>smors report</code> "
                "again). Its DOT source is in <code>diagram.dot</code>.</p>")
    svg = subprocess.run([dot, "-Tsvg", str(dot_file)], capture_output=True, check=True, timeout=60).stdout
    data = base64.b64encode(svg).decode("ascii")
    return ("<h2>Diagram</h2><p>The simulated Drake Diagram (<code>GetGraphvizString</code>, depth 1).</p>"
            f'<img src="data:image/svg+xml;base64,{data}" alt="diagram">')


def _attitude_paragraph(metrics: dict) -> str:
    ball = metrics.get("scenario_definition", {}).get("controller", {}).get("bouncing_ball", {})
    if ball.get("attitude") == "velocity_level_in_contact":
        return (
            "(1) This run's desired attitude is <b>not the paper's</b> near the ground: it follows the "
            "velocity in flight but levels out over the last "
            f"{100 * ball.get('level_band_m', float('nan')):.0f} cm before touch-down and stays level in "
            "contact (scenario key controller.bouncing_ball.attitude). With the paper's attitude the body "
            "must swing its pitch through about twice the landing angle within each short contact, which "
            "saturates the rotors most of the time and makes the peaks depend sensitively on small changes "
            "(see analysis/step_size_study.py); landing level, the legs take the landing."
        )
    return (
        "(1) The paper's desired attitude follows the ball's velocity, so the hub is asked to pitch by about "
        "23 deg nose-down before each landing and nose-up after it, at rates the 35 deg rotor tilts cannot "
        "follow while the ball decelerates; the bounded allocation then keeps the commands within limits at "
        "the price of tracking, and most of the peak position error is along-track lag. Pitched nose-down, "
        "the vehicle lands on its front arm first, unlike the paper's vehicle. Nose-up at take-off the "
        "thrusts cannot even hold the forward speed (analysis/jump_authority.py computes the feasible "
        "forward accelerations over the pitch). diagrams/jump_level.yaml levels the attitude in contact "
        "instead."
    )


def _jump_section(metrics: dict) -> str:
    rows = []
    for key, (paper, what) in PAPER_JUMP.items():
        ours = metrics.get(key)
        if isinstance(ours, float):
            ours = f"{ours:.3g}"
        elif isinstance(ours, list):
            ours = ", ".join(f"arm {a}" for a in ours) + " (arm 1 points forward)"
        rows.append(f"<tr><td>{html.escape(what)}</td><td>{html.escape(str(ours))}</td>"
                    f"<td>{html.escape(paper)}</td></tr>")
    return (
        "<h2>Against the paper</h2><table><tr><th>quantity</th><th>this run</th><th>paper (Fig. 3)</th></tr>"
        + "".join(rows) + "</table>"
        "<p><b>Why they differ.</b> The paper gives none of its vehicle's masses, lengths, stiffnesses, "
        "rotor tilt, gains, ball parameters or forward speed, and simulated with Simscape and a rigid "
        "contact model. Every one of those numbers here is our own physically argued choice (see the "
        "vehicle file and the scenario), not a fit: nothing was tuned towards the paper's values. Two "
        "choices matter most. " + _attitude_paragraph(metrics) + " (2) Our legs touch a floor with friction "
        "(smooth skids, mu = 0.2), while the reference ball is friction-free, so every landing costs forward "
        "speed that the position loop must win back in flight.</p>"
    )


def _sweep_section(run_dir: Path, metrics: dict) -> str:
    rows = []
    csv_file = run_dir / "energy.csv"
    if csv_file.exists():
        import csv

        with open(csv_file) as f:
            for r in csv.DictReader(f):
                en = f"{float(r['energy_normalized']):.3f}" if r["energy_normalized"] else "-"
                e = f"{float(r['energy_J']):.1f}" if r["energy_J"] else "-"
                rows.append(f"<tr><td>{float(r['gravity_fraction']):.2f}</td><td>{e}</td><td>{en}</td>"
                            f"<td>{html.escape(r['status'])} {html.escape(r['error'])}</td></tr>")
    at1 = metrics.get("energy_normalized_at_gamma1")
    ours = f"{at1:.2f}" if isinstance(at1, float) else "not computed"
    return (
        "<h2>Against the paper</h2><p>The paper (Fig. 4) finds that the energy falls steadily as the "
        "reference's gravity is morphed from 0% (pure forward translation) to 100%, to about 70% of the pure "
        f"translation at 100%. Here, at 100%: <b>{ours}</b> of the energy at 0%.</p>"
        "<table><tr><th>gravity fraction</th><th>energy [J]</th><th>normalised</th><th>status</th></tr>"
        + "".join(rows) + "</table>"
        "<p><b>What we include and the paper does not.</b> The energy is the integral of the rotor power "
        "model (momentum theory with a figure of merit of 0.6) over the same forward distance. Our vehicle "
        "carries the soft arms' own mass (0.47 kg of its 1.99 kg: segments, motors and tips), the 35 deg rotor "
        "tilt that costs 18% of the thrust in hover, floor friction at every landing that the position loop "
        "must make up with thrust, and saturated, chattering commands in contact that waste power; the paper "
        "notes that it ignores SMORS's extra mass compared with a conventional hexarotor. Power grows with "
        "thrust to the 3/2, so the thrust peaks of landings and take-offs cost more than the rest they buy.</p>"
    )


def _linearization_section(run_dir: Path) -> str:
    import numpy as np

    data = np.load(run_dir / "linearization.npz")
    A, B, Acl, K = data["A"], data["B"], data["A_closed_loop"], data["K"]
    names, inputs = [str(n) for n in data["state_names"]], [str(n) for n in data["input_names"]]

    def value_rows(labels, values):
        pairs = zip(labels, values, strict=True)
        return "".join(f"<tr><td>{html.escape(n)}</td><td>{x:.6g}</td></tr>" for n, x in pairs)

    rows, urows = value_rows(names, data["x0"]), value_rows(inputs, data["u0"])

    def summary(name, M):
        return (f"<tr><td>{name}</td><td>{M.shape[0]} x {M.shape[1]}</td><td>{np.linalg.norm(M, 2):.4g}</td>"
                f"<td>{np.linalg.matrix_rank(M)}</td></tr>")

    return (
        "<h2>Linear models</h2><p>Minimal coordinates x (24) and inputs u (9) at the hover trim; "
        "all matrices are in <code>linearization.npz</code>.</p>"
        "<table><tr><th>matrix</th><th>size</th><th>2-norm</th><th>rank</th></tr>"
        + summary("A (open loop)", A) + summary("B", B) + summary("A_closed_loop (paper's controller)", Acl)
        + summary("K (controller gain, u - u0 = K (x - x0))", K) + "</table>"
        "<h3>Trim state x0</h3><table>" + rows + "</table><h3>Trim inputs u0</h3><table>" + urows + "</table>"
    )


def write_run_report(run_dir) -> Path:
    """``run_dir/report.html`` from its metrics.json, scenario.yaml and PNG figures."""
    run_dir = Path(run_dir)
    metrics = json.loads((run_dir / "metrics.json").read_text())
    definition = run_dir / "scenario.yaml" if (run_dir / "scenario.yaml").exists() else run_dir / "sweep.yaml"
    scenario = definition.read_text() if definition.exists() else ""
    figures = []
    for png in sorted(run_dir.glob("*.png")):
        data = base64.b64encode(png.read_bytes()).decode("ascii")
        figures.append(f'<figure><img src="data:image/png;base64,{data}" alt="{png.name}">'
                       f"<figcaption>{html.escape(png.name)}</figcaption></figure>")
    title = f"SMORS run: {metrics.get('scenario', run_dir.name)}"
    replay = ""
    if (run_dir / "replay.html").exists():
        replay = ('<p>3-D replay: <a href="replay.html">replay.html</a> (Meshcat, self-contained, opens '
                  "offline in a browser).</p>")
    jump = _jump_section(metrics) if "peak_position_error_m_contact" in metrics else ""
    if metrics.get("scenario") == "energy_sweep":
        jump = _sweep_section(run_dir, metrics)
    if (run_dir / "linearization.npz").exists():
        jump = _linearization_section(run_dir)
    shown = {k: v for k, v in metrics.items() if k != "scenario_definition"}
    body = (
        f"<h1>{html.escape(title)}</h1>"
        f"<p>Status: <b>{html.escape(str(metrics.get('status', '')))}</b> "
        f"{html.escape(str(metrics.get('error', '')))}</p>" + replay + jump
        + "<h2>Metrics</h2>" + _table(shown) + "<h2>Figures</h2>" + "".join(figures)
        + _diagram_section(run_dir)
        + "<h2>Scenario</h2><pre>" + html.escape(scenario) + "</pre>"
    )
    style = ("body{font-family:sans-serif;max-width:60em;margin:2em auto}"
             "td{padding:2px 10px;border-bottom:1px solid #ddd}img{max-width:100%}")
    page = f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{html.escape(title)}</title>" \
           f"<style>{style}</style></head><body>{body}</body></html>"
    out = run_dir / "report.html"
    out.write_text(page)
    return out
