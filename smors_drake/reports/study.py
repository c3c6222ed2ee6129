"""The report of a design study (``smors study``): what ran, how it ended, and what it found.

Every number and sentence comes from the study's own results (``results.csv``,
``metrics.json``); every point's status links to its own report.
"""

import html
import json
import math
from pathlib import Path

from smors_drake import paper
from smors_drake.reports.html import write_figure_list, write_report
from smors_drake.table_io import read_table
from smors_drake.yaml_io import ParameterError

POINT_COLUMNS = (("status", None), ("peak_position_error_m", ".3f"), ("peak_attitude_error_deg", ".1f"),
                 ("propeller_energy_J", ".1f"), ("distance_travelled_m", ".2f"))


def _f(value, fmt=".3g") -> str:
    try:
        v = float(value)
    except (TypeError, ValueError):
        return html.escape(str(value)) if value not in (None, "") else "-"
    return format(v, fmt) if math.isfinite(v) else "-"


def _x(value, fmt=".4g") -> str:
    """A design value: a list whose elements are equal (one value on all axes) as that value."""
    if isinstance(value, list) and value and all(v == value[0] for v in value):
        return _f(value[0], fmt) + (" (each axis)" if len(value) > 1 else "")
    if isinstance(value, list):
        return ", ".join(_f(v, fmt) for v in value)
    return _f(value, fmt)


def short_names(keys: list[str]) -> list[str]:
    """Each dotted key's shortest suffix (whole dotted parts) that no other key shares."""
    out = []
    for key in keys:
        parts = key.split(".")
        for n in range(1, len(parts) + 1):
            suffix = ".".join(parts[-n:])
            if sum(k == suffix or k.endswith("." + suffix) for k in keys) == 1:
                break
        out.append(suffix)
    return out


def _mapping(value):
    """A point's key value that is a YAML flow mapping (a choice such as "{k_R: [36.0, 36.0, 36.0]}"), else None."""
    if not (isinstance(value, str) and value.startswith("{")):
        return None
    try:
        from smors_drake.yaml_io import parse_text

        parsed = parse_text(value, "results.csv")
    except ParameterError:
        return None
    return parsed if isinstance(parsed, dict) else None


def design_columns(rows: list[dict], keys: list[str]) -> list[tuple[str, object]]:
    """(column key, cell getter) of the design keys: a key whose values are mappings (a gains choice) is split
    into one column per entry (``controller.gains.k_R``), so no cell holds a dict."""
    columns = []
    for key in keys:
        maps = [_mapping(r.get(key)) for r in rows]
        if rows and all(m is not None for m in maps):
            entries = list(dict.fromkeys(k for m in maps for k in m))
            columns += [(f"{key}.{e}", lambda r, key=key, e=e: _cell(json.dumps(_mapping(r.get(key)).get(e))))
                        for e in entries]
        else:
            columns.append((key, lambda r, key=key: _cell(r.get(key))))
    return columns


def _points_table(out: Path, rows: list[dict], keys: list[str]) -> str:
    columns = design_columns(rows, keys)
    names = [html.escape(n).replace(".", ".<wbr>").replace("_", "_<wbr>")
             for n in short_names([c for c, _ in columns])]
    head = "".join(f"<th>{n}</th>" for n in ["point", *names]) + (
        "<th>status</th><th>peak |e_p| [m]</th><th>peak e_R [deg]</th><th>rotor energy [J]</th>"
        "<th>distance [m]</th><th>why not ok</th>")
    body = []
    for r in rows:
        report = out / (r.get("report_dir") or f"points/{r['name']}") / "report.html"  # a case's run: report_dir
        status = html.escape(r["status"])
        if report.exists():
            status = f"<a href='{html.escape(str(report.relative_to(out)))}'>{status}</a>"
        style = "" if r["status"] == "ok" else " style='color:#b00'"
        cells = [f"<td>{html.escape(r['name'])}</td>"] + [f"<td>{cell(r)}</td>" for _, cell in columns]
        cells.append(f"<td{style}>{status}</td>")
        cells += [f"<td>{_f(r.get(k), fmt)}</td>" for k, fmt in POINT_COLUMNS[1:]]
        cells.append(f"<td style='min-width:360px'>{html.escape((r.get('error') or '')[:160])}</td>")
        body.append("<tr>" + "".join(cells) + "</tr>")
    return (f"<h2>Points</h2><p>Each status links to the point's own report; <code>results.csv</code> holds every "
            "scalar metric of every point. The key columns are named by the end of their keys.</p>"
            "<div style='overflow-x:auto'><table style='font-size:11px'>"
            f"<tr>{head}</tr>{''.join(body)}</table></div>")


def _cell(value) -> str:
    """A point's key value from results.csv: a list of numbers (its YAML text) with equal elements as one value."""
    if isinstance(value, str) and value.startswith("["):
        try:
            return _x(json.loads(value), ".4g").replace(" (each axis)", "")
        except ValueError:
            pass
    return _f(value)


def _summary(metrics: dict) -> str:
    statuses = ", ".join(f"{n} {html.escape(s)}" for s, n in sorted(metrics.get("statuses", {}).items()))
    rate = metrics.get("success_rate")
    text = (f"<p>{html.escape(metrics.get('description') or '')}</p><p>Design <b>{metrics['design']}</b> over "
            f"{', '.join('<code>' + html.escape(k) + '</code>' for k in metrics.get('keys', []))} on "
            f"<code>{html.escape(Path(metrics['base_scenario']).name)}</code>"
            + (f" with {', '.join('<code>' + html.escape(o) + '</code>' for o in metrics['overrides'])}"
               if metrics.get("overrides") else "")
            + f": {metrics['points_finished']} of {metrics['points']} points finished ({statuses}) in "
            f"{metrics['wall_time_s']:.0f} s on {html.escape(metrics.get('engine', ''))}.")
    run_now, serial = metrics.get("points_run_now", 0), metrics.get("points_wall_time_sum_s", 0.0)
    if run_now and metrics["wall_time_s"] > 0:
        text += (f" The simulations of the {run_now} points run in this invocation took {serial:.0f} s between them: "
                 f"<b>{serial / metrics['wall_time_s']:.2f} s of simulation per second</b> of the study's wall time "
                 "(one worker doing nothing but simulate would reach 1; building each point's diagram, writing its "
                 "results and starting the workers count against it).")
    if rate is not None:
        text += f" <b>{100 * rate:.0f}%</b> of the finished points are ok (not lost, no ground strike, no divergence)."
    text += "</p>"
    summary = metrics.get("ok_summary") or {}
    if summary:
        rows = "".join(f"<tr><td>{html.escape(k)}</td>" + "".join(f"<td>{_f(v[q], '.4g')}</td>" for q in
                                                                  ("p5", "p50", "p95", "min", "max")) + "</tr>"
                       for k, v in summary.items())
        text += ("<h2>Spread over the ok points</h2><table><tr><th>metric</th><th>5th percentile</th><th>median</th>"
                 f"<th>95th percentile</th><th>min</th><th>max</th></tr>{rows}</table>")
    return text


def _smallest_section(metrics: dict) -> str:
    s = metrics.get("smallest_ok")
    if not s:
        return ""
    items = []
    for g in s["groups"]:
        where = ", ".join(f"{html.escape(k)} = {html.escape(v)}" for k, v in g["others"].items()) or "all points"
        along = "; ".join(f"{v:g}: {html.escape(st)}" for v, st, *_ in g["along"])
        best = (f"<b>{g['smallest']:g}</b>" if g["smallest"] is not None else "<b>none of the values</b>")
        items.append(f"<li>{where}: the smallest {html.escape(s['key'])} that ends ok is {best} ({along})</li>")
    return (f"<h2>Smallest {html.escape(s['key'])} that works</h2><p>Judged by the points' own limits "
            "(lost beyond the position or attitude limit, a ground strike of the hub or a rotor).</p><ul>"
            + "".join(items) + "</ul>")


def _optimization_section(metrics: dict) -> str:
    opt, best, base = metrics.get("optimization"), metrics.get("best"), metrics.get("base_design")
    if opt is None:
        return ""
    objective = opt["objective"]
    cons = "; ".join(f"{c['metric']} in [{c['min']:g}, {c['max']:g}]" for c in opt["constraints"]) or "none"
    text = (f"<h2>Optimisation</h2><p>CMA-ES minimised <code>{html.escape(objective)}</code> over "
            f"{len(opt['parameters'])} parameters in {opt['evaluations']} evaluations ({opt['generations']} "
            f"generations of {opt['population']}, sigma0 {opt['sigma0']:g} of each range, seed {opt['seed']}) in "
            f"{opt['wall_time_s'] / 60:.1f} min; feasible: status ok and {html.escape(cons)}.</p>")
    if best is None:
        return text + "<p><b>No feasible design was found.</b></p>"
    rows = []
    for p in opt["parameters"]:
        span = " or ".join(p["choices"]) if p.get("choices") else f"[{p['lo']:g}, {p['hi']:g}]"
        base_x = (base or {}).get("x", {}).get(p["key"], p["base"])
        rows.append(f"<tr><td><code>{html.escape(p['key'])}</code></td><td>{html.escape(span)}</td>"
                    f"<td>{_x(base_x)}</td><td>{_x(best['x'][p['key']])}</td></tr>")
    for key, label, fmt in ((objective, f"objective {objective}", ".4g"),
                            ("peak_position_error_m", "peak |e_p| [m]", ".3f"),
                            ("peak_attitude_error_deg", "peak e_R [deg]", ".1f"),
                            ("ground_impulse_share", "ground impulse share", ".2f")):
        rows.append(f"<tr><td>{label}</td><td></td><td>{_f((base or {}).get('row', {}).get(key), fmt)}"
                    f"{'' if (base or {}).get('feasible') else ' (not feasible)'}</td>"
                    f"<td>{_f(best['row'].get(key), fmt)}</td></tr>")
    text += ("<table><tr><th>parameter / result</th><th>range</th><th>base design</th><th>best design ("
             f"{html.escape(best['name'])})</th></tr>{''.join(rows)}</table>")
    base_obj = (base or {}).get("objective")
    if base_obj:
        text += (f"<p>The best design's {html.escape(objective)} is <b>{100 * (best['objective'] / base_obj - 1):+.1f}%"
                 "</b> against the base design's.</p>")
    norm = metrics.get("normalized")
    if norm:
        parts = []
        for which in ("base", "best"):
            r = norm.get(which) or {}
            if r.get("ratio") is not None:
                parts.append(f"{which} design {r['ratio']:.3f}")
        text += (f"<p>Normalised by the same design with {', '.join(html.escape(o) for o in norm['overrides'])}: "
                 f"{'; '.join(parts) or 'not available (a normalising run was not ok)'}"
                 f" (the paper: about {paper.ENERGY_NORMALIZED_AT_FULL_GRAVITY:g} at full gravity).</p>")
    return text + _pareto_section(metrics)


def _pareto_section(metrics: dict) -> str:
    """The feasible designs that no other beats on every one of the Pareto metrics, one row each."""
    opt, front = metrics["optimization"], metrics.get("pareto_front") or []
    names = opt.get("pareto") or []
    if not names:
        return ""
    if not front:
        return "<h3>Pareto front</h3><p>No feasible design, so no front.</p>"
    keys = [p["key"] for p in opt["parameters"]]
    short = short_names(keys)
    head = "".join(f"<th>{html.escape(n).replace('.', '.<wbr>').replace('_', '_<wbr>')}</th>"
                   for n in ["design", *names, *short])
    body = []
    for f in front:
        cells = [f"<td>{html.escape(f['name'])}</td>"]
        cells += [f"<td>{_f(f['values'][n], '.4g')}</td>" for n in names]
        cells += [f"<td>{_x(f['x'].get(k), '.3g').replace(' (each axis)', '')}</td>" for k in keys]
        body.append("<tr>" + "".join(cells) + "</tr>")
    return (f"<h3>Pareto front</h3><p>{len(front)} feasible designs that no other feasible design beats on "
            f"every one of {', '.join(html.escape(n) for n in names)} (all minimised), sorted by the first; the "
            "design columns are the parameters above, by the end of their keys (a gain: its value on each axis)."
            "</p><div style='overflow-x:auto'><table style='font-size:11px;white-space:nowrap'>"
            f"<tr>{head}</tr>{''.join(body)}</table></div>")


def write_design_study_report(out) -> Path:
    """``out/report.html`` of a design study."""
    out = Path(out)
    metrics = json.loads((out / "metrics.json").read_text())
    rows = read_table(out / "results.csv") if (out / "results.csv").exists() else []
    sections = [_summary(metrics), _smallest_section(metrics), _optimization_section(metrics),
                _points_table(out, rows, metrics.get("keys", []))]
    return write_report(out, f"SMORS study: {metrics.get('study', out.name)}", sections, "study.yaml",
                        # the sections above give these as tables and sentences (the convergence as a figure)
                        rendered=("smallest_ok", "ok_summary", "optimization", "best", "base_design", "normalized",
                                  "pareto_front", "convergence"))


def write_study_outputs(out) -> None:
    """The figures (by design) and the report of a finished or partial study."""
    from smors_drake.plots import study as P

    out = Path(out)
    metrics = json.loads((out / "metrics.json").read_text())
    rows = read_table(out / "results.csv")
    keys = metrics.get("keys", [])
    figures = []
    for old in out.glob("*.png"):
        old.unlink()
    if rows and metrics["design"] == "Grid" and P.grid_figure(rows, keys, out / "grid.png"):
        figures.append((out / "grid.png", "Peak position and attitude errors and rotor energy of the ok points "
                                          "along the numeric axis with the most values, one line per "
                                          "combination of the other axes (colour: the one with the most values); "
                                          "not-ok points marked by status on a strip at the top. A response no "
                                          "ok point has is left out; with no ok point the figure shows how each "
                                          "point ended."))
    if rows and metrics["design"] == "MonteCarlo":
        P.monte_carlo_figure(rows, out / "spread.png")
        figures.append((out / "spread.png", "Histograms of the ok points' peak errors and rotor energy with their "
                                            "5th, 50th and 95th percentiles."))
        if P.sensitivity_figure(rows, keys, out / "sensitivity.png"):
            figures.append((out / "sensitivity.png", "Peak position error of each ok point against each sampled "
                                                     "key (not-ok points as red crosses on top)."))
    if metrics.get("convergence"):
        base = (metrics.get("base_design") or {}).get("objective")
        P.convergence_figure(metrics["convergence"], base, metrics["optimization"]["objective"],
                             out / "convergence.png")
        where_base = ("dashed: the base design" if base is not None else
                      "the base design was not feasible, so no line marks it")
        figures.append((out / "convergence.png", "CMA-ES: best feasible objective so far, and each generation's "
                                                 f"best and median, against evaluations; {where_base}."))
        names = metrics["optimization"].get("pareto") or []
        if len(names) >= 2 and rows and P.pareto_figure(rows, metrics, out / "pareto.png"):
            figures.append((out / "pareto.png", f"Every evaluated design that ended ok: {names[0]} against "
                                                f"{names[1]}" + (f", coloured by {names[2]}" if len(names) > 2 else "")
                           + "; ringed: the Pareto front over all of them; grey: ok but infeasible (a constraint "
                             "missed)."))
    write_figure_list(out, figures)
    write_design_study_report(out)
