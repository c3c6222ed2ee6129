"""The linearize job: trim the soft vehicle at hover, linearise it open and closed loop, analyse, report."""

import time
from pathlib import Path

import numpy as np

from smors_drake.jobs.rundir import close_run_log, open_run_log, prepare_run_dir, write_metrics
from smors_drake.params import ParameterError


def linearize_to_dir(loaded, out, overwrite: bool = False, sweep_points: int | None = 7) -> dict:
    """Linearise ``loaded``'s vehicle at its setpoint into ``out``; ``sweep_points`` None skips the design sweep."""
    from smors_drake.evaluation import linearization as L
    from smors_drake.plots.linearization import pole_map_figure, sweep_figure
    from smors_drake.reports.html import write_figure_list
    from smors_drake.reports.linearization import write_linearization_report

    s = loaded.scenario
    c = s.controller
    gains = getattr(c, "gains", None)
    if gains is None:
        raise ParameterError(f"{loaded.path}: key 'controller' = !{c.kind()}: linearisation needs the paper's "
                             "controller (!PaperController)")
    if gains.arm_control != "pfl":
        raise ParameterError(f"{loaded.path}: key 'controller.gains.arm_control' = "
                             f"{gains.arm_control!r} is out of range; allowed: pfl for linearisation")
    ref = s.reference
    position = getattr(ref, "position_m", None)
    if position is None:
        raise ParameterError(f"{loaded.path}: key 'reference' = !{ref.kind()}: linearisation is at a hover "
                             "setpoint (!Setpoint)")
    g = s.plant.gravity_mps2
    out = prepare_run_dir(out, overwrite)
    log = open_run_log(out)
    try:
        (out / "scenario.yaml").write_text(Path(loaded.path).read_text())
        start = time.perf_counter()
        lin = L.linearize_hover(loaded.params, gains, position, ref.arm_tip_depth_m or None, gravity_mps2=g)
        elapsed = time.perf_counter() - start
        rank, uncontrollable = L.controllability(lin.A, lin.B)
        W = L.finite_gramian(lin.A, lin.B, 1.0)
        z = L.sampled_closed_loop_eigenvalues(lin, c.period_s)
        K_lqr, eig_lqr = L.lqr(lin)
        state_names, input_names = L.names()
        np.savez(out / "linearization.npz", A=lin.A, B=lin.B, A_closed_loop=lin.A_closed_loop, K=lin.K, x0=lin.x0,
                 u0=lin.u0, eig_open_loop=lin.eig_open_loop, eig_closed_loop=lin.eig_closed_loop,
                 eig_lqr=eig_lqr, K_lqr=K_lqr, z_sampled=z, state_names=state_names, input_names=input_names)
        modes = L.label_modes(lin.A_closed_loop)
        metrics = {
            "job": "linearize", "scenario": s.name, "status": "ok", "error": "",
            "trim_residual": lin.trim.residual, "n_states": int(lin.A.shape[0]),
            "controllability_rank": rank, "uncontrollable_eigenvalues": [str(e) for e in uncontrollable],
            "gramian_1s_condition_number": float(np.linalg.cond(W)),
            "max_real_open_loop": float(lin.eig_open_loop.real.max()),
            "max_real_closed_loop": float(lin.eig_closed_loop.real.max()),
            "max_real_lqr": float(eig_lqr.real.max()),
            "max_abs_z_sampled": float(np.abs(z).max()), "control_period_s": c.period_s,
            "allocation_condition_number": L.allocation_condition_number(lin),
            "linearize_time_s": elapsed,
            "closed_loop_modes": [f"{m['eigenvalue']:.4g}: {m['label']} ({100 * m['share']:.0f}%)" for m in modes],
        }
        pole_map_figure(lin, eig_lqr, z, out / "poles.png")
        figures = [(out / "poles.png", "Continuous poles at hover (open loop, the paper's controller, an LQR "
                                       "comparison) and the sampled closed loop's eigenvalues.")]
        if sweep_points:
            res = L.sweep(loaded.params, gains, np.linspace(0.0, 1.2, sweep_points),
                          np.radians(np.linspace(20.0, 45.0, sweep_points)), gravity_mps2=g)
            sweep_figure(res, out / "sweep.png")
            np.savez(out / "sweep.npz", **res)
            metrics["sweep_max_real_closed_loop_max"] = float(np.nanmax(res["max_real_closed_loop"]))
            figures.append((out / "sweep.png", "Closed-loop stability and allocation conditioning over the "
                                               "segment-1 rest curvature and the rotor tilt."))
        write_metrics(out, metrics)
        write_figure_list(out, figures)
        write_linearization_report(out)
        log.info("trim residual %.2g; linearised in %.3f s; closed-loop max Re %.4g 1/s; sampled max |z| %.6f; "
                 "controllability rank %d of %d", lin.trim.residual, elapsed, metrics["max_real_closed_loop"],
                 metrics["max_abs_z_sampled"], rank, lin.A.shape[0])
        log.info("results in %s: %s", out, ", ".join(sorted(p.name for p in out.iterdir())))
        return metrics
    finally:
        close_run_log(log)
