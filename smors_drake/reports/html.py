"""Self-contained HTML reports of run directories (figures embedded, no network).

A run directory holds ``metrics.json`` (with ``job`` and, for simulations, the
scenario's ``controller_kind`` and ``reference_kind``), its definition file and
``figures.json`` (figure files and their captions). ``write_run_report`` turns that into
``report.html``; each variant part of the scenario adds its own section
(``variants.base.Variant.report_section``), found by its kind, never by sniffing keys.
"""

import base64
import html
import json
import shutil
import subprocess
from pathlib import Path

from smors_drake.yaml_io import RECORD_END, ParameterError

FIGURES_FILE = "figures.json"


def table(metrics: dict) -> str:
    """An HTML table of a metrics dict (sorted keys)."""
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


def write_figure_list(run_dir: Path, figures) -> None:
    """Record (path, caption) pairs of a run's figures in ``figures.json``."""
    entries = [{"file": Path(p).name, "caption": caption} for p, caption in figures]
    (Path(run_dir) / FIGURES_FILE).write_text(json.dumps(entries, indent=1) + "\n")


def figures_html(run_dir: Path) -> str:
    """Every PNG of the run directory, embedded, with its caption from ``figures.json``."""
    captions = {}
    listing = run_dir / FIGURES_FILE
    if listing.exists():
        try:
            captions = {e["file"]: e["caption"] for e in json.loads(listing.read_text())}
        except (ValueError, TypeError, KeyError) as e:  # cut short or overwritten on the disk
            raise ParameterError(f"{listing}: not the figure list a smors job writes ({e!r}); rerun the command "
                                 "that wrote this directory") from None
    out = []
    for png in sorted(run_dir.glob("*.png")):
        data = base64.b64encode(png.read_bytes()).decode("ascii")
        caption = captions.get(png.name, "")
        text = f"<b>{html.escape(png.name)}</b>" + (f": {html.escape(caption)}" if caption else "")
        out.append(f'<figure><img src="data:image/png;base64,{data}" alt="{png.name}">'
                   f"<figcaption>{text}</figcaption></figure>")
    return "".join(out)


def diagram_section(run_dir: Path) -> str:
    """The Diagram: an overview with its subsystems collapsed into blocks (``diagram.overview_dot``), fitted to
    the page, and the full graph (``GetGraphvizString``, depth 1) as ``diagram.svg`` beside the report, one
    click away at its natural size; a note where Graphviz is missing."""
    dot_file, overview_file = run_dir / "diagram.dot", run_dir / "diagram_overview.dot"
    if not dot_file.exists():
        return ""
    dot = shutil.which("dot")
    if dot is None:
        return ("<h2>Diagram</h2><p><b>Graphviz 'dot' was not found</b>, so the diagram picture is missing "
                "(install it, e.g. <code>apt-get install graphviz</code>, and run <code>smors report</code> "
                "again). Its DOT source is in <code>diagram.dot</code>.</p>")
    try:
        full = subprocess.run([dot, "-Tsvg", str(dot_file)], capture_output=True, check=True, timeout=60).stdout
        overview = (subprocess.run([dot, "-Tsvg", str(overview_file)], capture_output=True, check=True,
                                   timeout=60).stdout if overview_file.exists() else None)
    except (subprocess.SubprocessError, OSError) as e:  # a report never fails a run: say what went wrong
        return (f"<h2>Diagram</h2><p><b>Graphviz 'dot' failed</b> ({html.escape(str(e)[:200])}); the DOT source is "
                "in <code>diagram.dot</code> (<code>smors report</code> redraws it).</p>")
    (run_dir / "diagram.svg").write_bytes(full)
    link = ('<a href="diagram.svg">diagram.svg</a>, the full Drake Diagram (<code>GetGraphvizString</code>, depth '
            "1: every system with its ports) at its natural size")
    if overview is None:  # a run directory written before the overview: the full graph, scrollable
        data = base64.b64encode(full).decode("ascii")
        return (f"<h2>Diagram</h2><p>{link}; here scrollable.</p>"
                "<div style='overflow:auto;max-height:36em;border:1px solid #ccc'>"
                f'<img src="data:image/svg+xml;base64,{data}" alt="diagram" style="max-width:none"></div>')
    data = base64.b64encode(overview).decode("ascii")
    return ("<h2>Diagram</h2><p>The simulated Drake Diagram with its subsystems collapsed into blocks (each lists "
            "its systems; an edge names the signals it carries; dashed: what is logged). The full graph: "
            f"{link}.</p>"
            f'<img src="data:image/svg+xml;base64,{data}" alt="diagram overview" style="max-width:100%">')


def write_page(run_dir: Path, title: str, body: str) -> Path:
    """Write ``run_dir/report.html`` from a title and an HTML body."""
    style = ("body{font-family:sans-serif;max-width:60em;margin:2em auto}"
             "td{padding:2px 10px;border-bottom:1px solid #ddd;vertical-align:top}img{max-width:100%}"
             "table.metrics{width:100%}table.metrics>tbody>tr>td:nth-child(3){min-width:14em}"
             "table.metrics>tbody>tr>td:first-child{overflow-wrap:anywhere;min-width:11em;max-width:16em}"
             "table.nested td{border-bottom:1px solid #eee;padding:0 6px;font-size:92%}")
    page = (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{html.escape(title)}</title>"
            f"<style>{style}</style></head><body>{body}</body></html>")
    out = Path(run_dir) / "report.html"
    out.write_text(page)
    return out


def write_report(run_dir, title: str, sections: list[str], definition_file: str | None = None,
                 rendered=()) -> Path:
    """``run_dir/report.html``: title, status, ``sections``, metrics (grouped, with units and meanings; less
    the keys ``rendered`` by the sections), figures, diagram, definition."""
    from smors_drake.reports.catalog import grouped_tables

    run_dir = Path(run_dir)
    metrics = json.loads((run_dir / "metrics.json").read_text())
    definition = run_dir / definition_file if definition_file else None
    try:
        text = definition.read_text() if definition is not None and definition.exists() else ""
    except UnicodeDecodeError as e:
        raise ParameterError(f"{definition}: not text ({e}); the report shows the definition that reproduces the "
                             "run, and this one is corrupted: rerun the command that wrote this directory") from None
    cut = ""  # a definition without its end line: cut short, or written before the end line existed
    if definition is not None and definition.exists() and not text.endswith(RECORD_END):
        cut = (f"<p><b>{html.escape(definition_file)} lacks its last line</b> ('{html.escape(RECORD_END.strip())}'): "
               "it was cut short, or written by a smors-drake before 2026-12-20. What it holds is shown as it stands"
               + ("" if text.strip() else " (nothing)") + "; the command that wrote this directory writes it whole."
               "</p>")
    shown = {k: v for k, v in metrics.items() if k != "scenario_definition" and k not in rendered}
    replay = ""
    if (run_dir / "replay.html").exists():
        from smors_drake.reports.replay import replay_legend

        shows = replay_legend(run_dir / "replay.html")
        replay = ('<p>3-D replay: <a href="replay.html">replay.html</a>, the run in Meshcat as one self-contained '
                  "file that opens offline in a browser. "
                  + (f"It shows {html.escape('; '.join(shows))}. " if shows else "")
                  + "Its panel at the top left has the legend, play and pause, a time slider and the time.</p>")
    body = (
        f"<h1>{html.escape(title)}</h1>"
        f"<p>Status: <b>{html.escape(str(metrics.get('status', '')))}</b> "
        f"{html.escape(str(metrics.get('error', '')))}{html.escape(points_judgement(metrics))}</p>"
        + replay + "".join(sections)
        + "<h2>Metrics</h2>" + grouped_tables(shown) + "<h2>Figures</h2>" + figures_html(run_dir)
        + diagram_section(run_dir)
        + (f"<h2>Definition ({html.escape(definition_file)})</h2>{cut}<pre>" + html.escape(text) + "</pre>"
           if text or cut else "")
    )
    return write_page(run_dir, title, body)


def points_judgement(metrics: dict) -> str:
    """For a sweep or study (metrics with ``points``): what its status means and how many points are not
    ok, so that a complete sweep of lost points never reads as an ok result. Empty for a single run."""
    if "points" not in metrics:
        return ""
    statuses = dict(metrics.get("statuses") or {})
    for part in (metrics.get("gaits") or {}).values():  # an energy sweep: per gait
        for status, count in (part.get("statuses") or {}).items():
            statuses[status] = statuses.get(status, 0) + count
    total = sum(statuses.values())
    bad = total - statuses.get("ok", 0)
    finished = metrics.get("points_finished", metrics["points"])
    what = "every point ran" if finished >= metrics["points"] else f"{finished} of {metrics['points']} points ran"
    judged = f"; {bad} of {total} points are not ok, each one's status in the table" if bad else (
        f"; all {total} points are ok" if total else "")
    return f" ({what}{judged})"


def comparison_section(metrics: dict) -> str:
    """This run beside the runs its scenario's ``compare_with`` named (each a run directory of its own)."""
    def cell(m, key, fmt):
        v = m.get(key)
        if v is None:
            return "-"
        return format(v, fmt) if isinstance(v, float) else html.escape(str(v))

    rows = (("status", "status", ""), ("peak |e_p|, overall [m]", "peak_position_error_m", ".3f"),
            ("peak e_R, overall [deg]", "peak_attitude_error_deg", ".1f"),
            ("peak |e_p|, in contact [m]", "peak_position_error_m_contact", ".3f"),
            ("peak e_R, in contact [deg]", "peak_attitude_error_deg_contact", ".1f"),
            ("landings with the back arms first (fraction)", "back_arms_first_fraction", ".2f"),
            ("max(peak |e_p| / 0.09 m, peak e_R / 8 deg): <= 1 meets the paper's Fig. 3", "paper_fig3_error_ratio",
             ".2f"),
            ("rotor energy [J]", "propeller_energy_J", ".0f"),
            ("distance travelled [m]", "distance_travelled_m", ".2f"),
            ("thrust limit per rotor [N]", "thrust_max_N", ".1f"),
            ("commands at their limits (fraction of steps)", "commands_at_limits_fraction", ".2f"))
    others = metrics["comparisons"]
    head = "<th></th><th>this run</th>" + "".join(
        f"<th><a href='{html.escape(o['run_dir'])}/report.html'>{html.escape(o['name'])}</a></th>" for o in others)
    body = "".join(f"<tr><td>{label}</td><td>{cell(metrics, key, fmt)}</td>"
                   + "".join(f"<td>{cell(o, key, fmt)}</td>" for o in others) + "</tr>" for label, key, fmt in rows)
    listed = "".join(f"<li><b>{html.escape(o['name'])}</b> ({html.escape(o['scenario'])}): "
                     f"{html.escape(o['description'])}. Its run directory is <code>{html.escape(o['run_dir'])}</code>"
                     f"; on its own: <code>smors simulate {html.escape(o.get('path', o['scenario']))} --out "
                     f"runs/{html.escape(o['name'])}</code>.</li>" for o in others)
    return ("<h2>Compared with</h2><p>This scenario names runs to compare it with (<code>compare_with</code>); they "
            f"ran after it, each into a run directory of its own.</p><ul>{listed}</ul><table><tr>{head}</tr>{body}"
            "</table>")


def write_run_report(run_dir) -> Path:
    """The report of a simulation run: each of its variant parts adds its section."""
    from smors_drake.variants.base import registered

    run_dir = Path(run_dir)
    metrics = json.loads((run_dir / "metrics.json").read_text())
    sections = [comparison_section(metrics)] if metrics.get("comparisons") else []
    for key in ("controller_kind", "reference_kind"):
        cls = registered(metrics.get(key) or "")
        if cls is not None:
            sections.append(cls.report_section(metrics, run_dir))
    return write_report(run_dir, f"SMORS run: {metrics.get('scenario', run_dir.name)}", sections, "scenario.yaml")


def write_study_report(run_dir) -> Path:
    """The report of a study script in ``analysis/`` (metrics, figures and its definition)."""
    run_dir = Path(run_dir)
    metrics = json.loads((run_dir / "metrics.json").read_text())
    return write_report(run_dir, f"SMORS study: {metrics.get('scenario', run_dir.name)}", [], "scenario.yaml")
