"""The report of an energy sweep (``smors sweep energy``): the paper's Fig. 4, judged.

Every sentence is computed from the sweep's own results (energy.csv, metrics.json: its
gaits' summaries, the vehicle's numbers and the forward-acceleration authority at the
paper's landing pitch), never from the default vehicle's.
"""

import html
import json
from pathlib import Path

from smors_drake.paper import ENERGY_NORMALIZED_AT_FULL_GRAVITY as PAPER_NORMALIZED_AT_100
from smors_drake.reports.html import write_report
from smors_drake.table_io import read_table

MONOTONE_TOLERANCE = 0.03  # a rise of the normalised energy between neighbouring points up to this is noise


def _f(value, fmt=".3f", missing="-"):
    try:
        return format(float(value), fmt)
    except (TypeError, ValueError):
        return missing


def _table(rows: list[dict], gaits: list[str], links: dict) -> str:
    gammas = sorted({float(r["gravity_fraction"]) for r in rows})
    head = "".join(f"<th colspan='5'>{html.escape(g)}</th>" for g in gaits)
    sub = "".join("<th>status</th><th>energy</th><th>peak |e_p| [m]</th><th>peak e_R [deg]</th>"
                  "<th>ground share</th>" for _ in gaits)
    body = []
    for gamma in gammas:
        cells = []
        for gait in gaits:
            r = next((x for x in rows if x["gait"] == gait and float(x["gravity_fraction"]) == gamma), None)
            if r is None:
                cells.append("<td colspan='5'>not run</td>")
                continue
            link = links.get(f"{gait}/{gamma:.3f}")
            status = html.escape(r["status"])
            status = f"<a href='{html.escape(link)}'>{status}</a>" if link else status
            style = "" if r["status"] == "ok" else " style='color:#b00'"
            cells.append(f"<td{style}>{status}</td><td>{_f(r['energy_normalized'])}</td>"
                         f"<td>{_f(r['peak_position_error_m'])}</td><td>{_f(r['peak_attitude_error_deg'], '.1f')}</td>"
                         f"<td>{_f(r['ground_impulse_share'], '.2f')}</td>")
        body.append(f"<tr><td>{gamma:.2f}</td>{''.join(cells)}</tr>")
    return (f"<table><tr><th rowspan='2'>gravity fraction</th>{head}</tr><tr>{sub}</tr>{''.join(body)}</table>"
            "<p>Energy: momentum theory, normalised by the same gait's pure forward flight (gamma = 0); the other "
            "two measures are in <code>energy.csv</code>. Each status links to that point's own report.</p>")


def _observations(metrics: dict) -> str:
    out = []
    gaits = metrics.get("gaits", {})
    for gait, s in gaits.items():
        at1, rise = s.get("energy_normalized_at_gamma1"), s.get("energy_largest_rise")
        all_ok = s.get("points_ok") == s.get("points")
        statuses = ", ".join(f"{n} {k}" for k, n in s.get("statuses", {}).items())
        if all_ok and rise is not None and rise <= MONOTONE_TOLERANCE and at1 is not None and at1 < 1.0:
            verdict = (f"<b>reproduces the paper's trend</b>: every point is ok, the energy falls with the gravity "
                       f"fraction (no rise above {MONOTONE_TOLERANCE} between neighbours; largest {rise:+.3f}) to "
                       f"<b>{at1:.2f}</b> of pure flight at full gravity (paper: about {PAPER_NORMALIZED_AT_100:.2f})")
        else:
            reasons = []
            if not all_ok:
                reasons.append(f"not every point is ok ({statuses})")
            if at1 is None:
                reasons.append("the full-gravity point is not ok, so it has no place on the curve")
            elif at1 >= 1.0:
                reasons.append(f"at full gravity it needs {at1:.2f} of pure flight, more, not less")
            if rise is not None and rise > MONOTONE_TOLERANCE:
                reasons.append(f"the energy rises by up to {rise:+.3f} between neighbouring points")
            verdict = "<b>does not reproduce the paper's trend</b>: " + "; ".join(reasons or ["see the table"])
        out.append(f"<li><b>{html.escape(gait)}</b> {verdict}. Worst ok point: peak |e_p| "
                   f"{_f(s.get('peak_position_error_m_max'))} m, peak attitude error "
                   f"{_f(s.get('peak_attitude_error_deg_max'), '.1f')} deg.</li>")
    why = []
    authority = metrics.get("authority", {})
    paper_like = [g for g, a in authority.items() if a.get("attitude") == "velocity"]
    if paper_like:
        gait = paper_like[0]
        a, f = authority[gait]["at_scenario_gravity"], authority[gait]["at_full_gravity"]
        from smors_drake.evaluation.actuation import acceleration_range_text, hold_band_text

        r = a["takeoff_forward_acceleration_range_mps2"]
        hold = ("cannot even hold its forward speed" if r is None or r[1] < 0 or r[0] > 0
                else "can still hold its forward speed")
        why.append(f"<b>Why the paper's attitude fails here.</b> <b>{html.escape(gait)}</b> follows the paper's "
                   f"velocity-aligned attitude, which asks for a pitch of +-{a['landing_pitch_deg']:.1f} deg at "
                   f"touch-down and take-off at gamma {a['gravity_fraction']:g} (+-{f['landing_pitch_deg']:.1f} deg "
                   "at full gravity), swung through within each contact. Pitched nose-up by that much in the "
                   f"ball's flight, the six thrusts give {acceleration_range_text(r)}: "
                   f"the vehicle {hold}; in that flight it can {hold_band_text(a['hold_speed_pitch_band_deg'])} "
                   "(<code>analysis/jump_authority.py</code>). The saturated allocation then trades tracking and "
                   "energy for staying within the limits.")
    shares = _ground_shares(metrics.get("_rows", []))
    if shares:
        why.append("<b>Who carries the landing</b> (ground share of the weight's impulse at gamma 0.3 / 1.0; an "
                   "ideal bouncing ball: 0.3 / 1.0): " + "; ".join(
                       f"{html.escape(g)} {_f(s.get(0.3), '.2f')} / {_f(s.get(1.0), '.2f')}" for g, s in shares.items())
                   + ". A law that lets the legs carry the landing (the rotors hold the weight in contact, no vertical "
                   "feedback) shifts impulse from the rotors to the ground; rotor power grows as thrust^1.5, so the "
                   "impulse the legs carry is energy saved.")
    v = metrics.get("vehicle")
    if v:
        why.append(f"What this model includes and the paper does not: the soft arms' own mass "
                   f"({v['soft_arms_mass_kg']:.2f} kg of the vehicle's {v['total_mass_kg']:.2f} kg: segments, their "
                   f"rotors and tip pads), the {v['tilt_deg']:.0f} deg rotor tilt (only "
                   f"{100 * v['lift_share_in_hover']:.0f}% of the thrust lifts in hover), and floor friction at "
                   f"every landing (mu = {v['friction']:g}), which the position loop must make up; the paper's "
                   "ball is friction-free and the paper notes that it ignores SMORS's extra mass.")
    return ("<h2>Against the paper (Fig. 4)</h2><p>The paper finds that as the reference's gravity is morphed from "
            "0% (pure forward translation) to 100%, the energy falls continuously to about "
            f"{100 * PAPER_NORMALIZED_AT_100:.0f}% of the pure translation. Here:</p><ul>" + "".join(out) + "</ul>"
            + "".join(f"<p>{w}</p>" for w in why))


def _ground_shares(rows: list[dict]) -> dict:
    """gait -> {gamma: ground impulse share} of the ok points."""
    out = {}
    for r in rows:
        if r["status"] == "ok" and r.get("ground_impulse_share"):
            out.setdefault(r["gait"], {})[float(r["gravity_fraction"])] = float(r["ground_impulse_share"])
    return out


def sweep_section(run_dir: Path, metrics: dict) -> str:
    """The comparison with the paper's Fig. 4 and the table of points."""
    csv_file = run_dir / "energy.csv"
    rows = read_table(csv_file) if csv_file.exists() else []
    gaits = list(dict.fromkeys(r["gait"] for r in rows))
    links = {}
    for r in rows:
        key = f"{r['gait']}/{float(r['gravity_fraction']):.3f}"
        report = run_dir / "points" / r["gait"] / f"gamma_{float(r['gravity_fraction']):.3f}" / "report.html"
        if report.exists():
            links[key] = str(report.relative_to(run_dir))
    note = ("<p><b>Partial sweep</b>: it was interrupted; rerun the same command to resume.</p>"
            if metrics.get("status") == "interrupted" else "")
    return note + _observations(metrics | {"_rows": rows}) + "<h2>Points</h2>" + _table(rows, gaits, links)


def write_sweep_report(run_dir) -> Path:
    """``report.html`` of a ``smors sweep energy`` run directory."""
    run_dir = Path(run_dir)
    metrics = json.loads((run_dir / "metrics.json").read_text())
    return write_report(run_dir, f"SMORS energy sweep: {metrics.get('sweep', run_dir.name)}",
                        [sweep_section(run_dir, metrics)], "sweep.yaml")
