"""The report of a hover linearisation run (``smors linearize``)."""

import html
import json
from pathlib import Path

from smors_drake.reports.html import write_report


def linearization_section(run_dir: Path) -> str:
    """The linear models' section: matrix sizes and norms, trim state and inputs."""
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


def write_linearization_report(run_dir) -> Path:
    """``report.html`` of a ``smors linearize`` run directory."""
    run_dir = Path(run_dir)
    metrics = json.loads((run_dir / "metrics.json").read_text())
    return write_report(run_dir, f"SMORS hover linearisation: {metrics.get('scenario', run_dir.name)}",
                        [linearization_section(run_dir)], "scenario.yaml")
