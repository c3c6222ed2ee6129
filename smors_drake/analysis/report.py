"""Self-contained HTML reports of run directories (figures embedded, no network)."""

import base64
import html
import json
from pathlib import Path


def _table(metrics: dict) -> str:
    rows = []
    for key in sorted(metrics):
        value = metrics[key]
        if isinstance(value, float):
            text = f"{value:.6g}"
        elif isinstance(value, list):
            text = ", ".join(f"{v:.4g}" if isinstance(v, float) else str(v) for v in value)
        else:
            text = str(value)
        rows.append(f"<tr><td><code>{html.escape(key)}</code></td><td>{html.escape(text)}</td></tr>")
    return "<table>" + "".join(rows) + "</table>"


def write_run_report(run_dir) -> Path:
    """``run_dir/report.html`` from its metrics.json, scenario.yaml and PNG figures."""
    run_dir = Path(run_dir)
    metrics = json.loads((run_dir / "metrics.json").read_text())
    scenario = (run_dir / "scenario.yaml").read_text() if (run_dir / "scenario.yaml").exists() else ""
    figures = []
    for png in sorted(run_dir.glob("*.png")):
        data = base64.b64encode(png.read_bytes()).decode("ascii")
        figures.append(f'<figure><img src="data:image/png;base64,{data}" alt="{png.name}">'
                       f"<figcaption>{html.escape(png.name)}</figcaption></figure>")
    title = f"SMORS run: {metrics.get('scenario', run_dir.name)}"
    body = (
        f"<h1>{html.escape(title)}</h1>"
        f"<p>Status: <b>{html.escape(str(metrics.get('status', '')))}</b> "
        f"{html.escape(str(metrics.get('error', '')))}</p>"
        "<h2>Metrics</h2>" + _table(metrics) + "<h2>Figures</h2>" + "".join(figures)
        + "<h2>Scenario</h2><pre>" + html.escape(scenario) + "</pre>"
    )
    style = ("body{font-family:sans-serif;max-width:60em;margin:2em auto}"
             "td{padding:2px 10px;border-bottom:1px solid #ddd}img{max-width:100%}")
    page = f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{html.escape(title)}</title>" \
           f"<style>{style}</style></head><body>{body}</body></html>"
    out = run_dir / "report.html"
    out.write_text(page)
    return out
