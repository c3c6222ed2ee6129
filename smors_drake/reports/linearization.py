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


def summary_section(metrics: dict) -> str:
    """What was linearised and what it says, in words computed from the metrics."""
    re_cl, z = metrics.get("max_real_closed_loop"), metrics.get("max_abs_z_sampled")
    period = metrics.get("control_period_s", float("nan"))
    continuous = re_cl is not None and re_cl < 0
    sampled = z is not None and z < 1
    verdict = ("<b>stable</b>" if continuous else "<b>not stable</b>")
    sampled_verdict = ("<b>stable</b>" if sampled else "<b>not stable</b>")
    if sampled and not continuous:
        sampled_verdict += (" although the continuous law is not: the sample-and-hold changes the fast zero "
                            "dynamics, so this stability belongs to this period (a shorter one tends to the "
                            "unstable continuous law), and a simulation must resolve those dynamics with a plant "
                            "step well below the period to show it")
    elif continuous and not sampled:
        sampled_verdict += ": the period is too long for this law"
    uses = "".join(f"<li>{html.escape(u)}</li>" for u in metrics.get("settings_used", []))
    ignores = "".join(f"<li>{html.escape(u)}</li>" for u in metrics.get("settings_not_used", []))
    return (
        "<h2>What this says</h2><p>The soft vehicle was trimmed at hover (residual "
        f"{metrics.get('trim_residual', float('nan')):.2g}) and its continuous reduced model linearised with "
        f"Drake's <code>Linearize</code> (AutoDiffXd) in {metrics.get('linearize_time_s', float('nan')):.2f} s: "
        f"{metrics.get('n_states')} states. Open loop the largest real part of its poles is "
        f"{metrics.get('max_real_open_loop', float('nan')):.4g} 1/s (the free-floating body has zero poles). With "
        f"the paper's controller as a continuous law the closed loop is {verdict}: largest real part {re_cl:.4g} "
        f"1/s. Sampled at its {period:g} s period (zero-order hold, as the simulated controller) the largest |z| "
        f"is {z:.6f} (stable below 1): {sampled_verdict}. The controllability rank is "
        f"{metrics.get('controllability_rank')} of {metrics.get('n_states')}; the "
        f"9 x 9 allocation's condition number is {metrics.get('allocation_condition_number', float('nan')):.3g}. An "
        f"LQR on the same model places its slowest pole at {metrics.get('max_real_lqr', float('nan')):.4g} 1/s "
        "for comparison.</p><h3>Scenario settings</h3><p>Used:</p><ul>" + uses + "</ul><p>Not used (and why):</p>"
        "<ul>" + ignores + "</ul>"
    )


def modes_table(run_dir: Path) -> str:
    """The closed-loop modes as a table: eigenvalue, natural frequency, damping ratio, dominant states."""
    import numpy as np

    from smors_drake.evaluation.linearization import label_modes

    data = np.load(run_dir / "linearization.npz")
    groups = {}  # (eigenvalue rounded, conjugate pair folded) -> [count, labels]
    for m in label_modes(data["A_closed_loop"]):
        lam = m["eigenvalue"]
        imag = abs(lam.imag) if abs(lam.imag) > 1e-6 * max(abs(lam), 1.0) else 0.0  # numerical noise: real
        key = (float(f"{lam.real:.4g}"), float(f"{imag:.4g}"))
        entry = groups.setdefault(key, [0, {}])
        entry[0] += 1
        entry[1][m["label"]] = max(entry[1].get(m["label"], 0.0), m["share"])
    rows = []
    for (re, im), (count, labels) in groups.items():
        n = count // 2 if im else count  # a complex pair is one mode
        wn = float(np.hypot(re, im))
        zeta = -re / wn if wn > 0 else float("nan")
        eig = f"{re:.4g} +- {im:.4g}j" if im else f"{re:.4g}"
        where = ", ".join(f"{html.escape(g)} ({100 * s:.0f}%)" for g, s in sorted(labels.items()))
        rows.append(f"<tr><td>{eig}</td><td>{n}</td><td>{wn / (2 * np.pi):.3g}</td><td>{zeta:.3f}</td>"
                    f"<td>{where}</td></tr>")
    return ("<h3>Closed-loop modes</h3><p>Each distinct mode (a complex pair counted once), how many the "
            "vehicle has, its natural frequency, damping ratio and the state groups that hold most of its "
            "eigenvectors (share of |v|^2). Body modes follow the gains; the arm modes are the tip tasks and "
            "the zero dynamics left to each arm's elasticity.</p><table><tr><th>eigenvalue [1/s]</th>"
            "<th>modes</th><th>frequency [Hz]</th><th>damping ratio</th><th>dominant states</th></tr>"
            + "".join(rows) + "</table>")


def write_linearization_report(run_dir) -> Path:
    """``report.html`` of a ``smors linearize`` run directory."""
    run_dir = Path(run_dir)
    metrics = json.loads((run_dir / "metrics.json").read_text())
    return write_report(run_dir, f"SMORS hover linearisation: {metrics.get('scenario', run_dir.name)}",
                        [summary_section(metrics), modes_table(run_dir), linearization_section(run_dir)],
                        "scenario.yaml")
