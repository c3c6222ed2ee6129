"""The report of an energy sweep (``smors sweep energy``): the paper's Fig. 4."""

import html
import json
from pathlib import Path

from smors_drake.reports.html import write_report

PAPER_NORMALIZED_AT_100 = 0.70  # "requiring only 70% energy" at 100% gravity (paper, Fig. 4)


def sweep_section(run_dir: Path, metrics: dict) -> str:
    """The comparison with the paper's Fig. 4 and the table of points."""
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


def write_sweep_report(run_dir) -> Path:
    """``report.html`` of a ``smors sweep energy`` run directory."""
    run_dir = Path(run_dir)
    metrics = json.loads((run_dir / "metrics.json").read_text())
    return write_report(run_dir, f"SMORS energy sweep: {metrics.get('sweep', run_dir.name)}",
                        [sweep_section(run_dir, metrics)], "sweep.yaml")
