"""The linearize job: trim the soft vehicle at hover, linearise it open and closed loop, analyse, report."""

import sys
import time
from pathlib import Path

import numpy as np

from smors_drake.jobs.rundir import ConsoleProgress, close_run_log, open_run_log, staged_run_dir, write_metrics
from smors_drake.params import ParameterError


def settings_used(loaded) -> tuple[list[str], list[str]]:
    """(what the linearisation uses, what of the scenario it does not use and why), one line each.

    Raises ParameterError for settings it cannot honour: a tilted setpoint (hover is level), a
    setpoint where the vehicle would be inside the ground.
    """
    s = loaded.scenario
    ref, c = s.reference, s.controller
    path = loaded.path
    if any(abs(a) > 0 for a in getattr(ref, "rpy_deg", [0.0])):
        raise ParameterError(f"{path}: key 'reference.rpy_deg' = {ref.rpy_deg!r} is out of range; allowed: "
                             "[0, 0, 0] for linearisation (the trim is level hover)")
    tips = list(ref.arm_tip_depth_m) or "rest"
    uses = [f"vehicle ({loaded.vehicle_path or 'packaged default'})", f"plant.gravity_mps2 = {s.plant.gravity_mps2:g}",
            f"reference.position_m = {list(ref.position_m)} and arm_tip_depth_m = {tips}",
            "controller.gains (PFL arms)", f"controller.period_s = {c.period_s:g} s (the sampled closed loop)"]
    ignores = ["plant.time_step_s, contact model and chord numerics: the continuous reduced model is linearised",
               "duration_s, initial, limits, log_period_s: no simulation is run"]
    if loaded.params.rotor.motor_time_constant_s > 0:
        ignores.append(f"rotor.motor_time_constant_s = {loaded.params.rotor.motor_time_constant_s:g} s: "
                       "the rotors are linearised as ideal (no lag)")
    if c.allocation == "bounded":
        ignores.append("controller.allocation = bounded: the linear model is the exact allocation, which the "
                       "bounded one equals wherever no limit is active (at the trim none is)")
    if c.contact_law.enabled:
        ignores.append("controller.contact_law: in the air its contact phase is 0")
    return uses, ignores


def check_linearization(loaded) -> tuple[list[str], list[str]]:
    """Everything ``linearize_to_dir`` needs, checked (ParameterError otherwise): the paper's controller with
    PFL arms, a level !Setpoint above the ground, a hover trim within the limits. Returns ``settings_used``."""
    s = loaded.scenario
    c, ref = s.controller, s.reference
    if getattr(c, "gains", None) is None:
        raise ParameterError(f"{loaded.path}: key 'controller' = !{c.kind()}: linearisation needs the paper's "
                             "controller (!PaperController)")
    if c.gains.arm_control != "pfl":
        raise ParameterError(f"{loaded.path}: key 'controller.gains.arm_control' = "
                             f"{c.gains.arm_control!r} is out of range; allowed: pfl for linearisation")
    if getattr(ref, "position_m", None) is None:
        raise ParameterError(f"{loaded.path}: key 'reference' = !{ref.kind()}: linearisation is at a hover "
                             "setpoint (!Setpoint)")
    uses, ignores = settings_used(loaded)
    from smors_drake.model.trim import TrimInfeasible, solve_hover_trim

    try:
        solve_hover_trim(loaded.params, list(ref.position_m), [1.0, 0.0, 0.0, 0.0], ref.arm_tip_depth_m or None,
                         gravity_mps2=s.plant.gravity_mps2)
    except TrimInfeasible as e:
        raise TrimInfeasible(f"{loaded.path}: {e}") from None
    _check_above_ground(loaded, ref.position_m)
    return uses, ignores


def linearize_to_dir(loaded, out, overwrite: bool = False, sweep_points: int | None = 7, console: bool = True) -> dict:
    """Linearise ``loaded``'s vehicle at its setpoint into ``out``; ``sweep_points`` None skips the design sweep.
    ``console``: a progress bar for the sweep and a summary table at the end (on stderr)."""
    uses, ignores = check_linearization(loaded)  # everything, before anything is written
    s = loaded.scenario
    c, ref = s.controller, s.reference
    gains, position = c.gains, ref.position_m
    g = s.plant.gravity_mps2
    final = Path(out)
    with staged_run_dir(final, overwrite) as out:
        (out / "settings.txt").write_text("uses:\n" + "".join(f"  {u}\n" for u in uses) + "does not use:\n"
                                          + "".join(f"  {i}\n" for i in ignores))
        metrics = _linearize_into(loaded, gains, ref, position, c, g, out, final, sweep_points, console)
    if console:
        print(f"{s.name}:\n{linearization_summary(metrics)}", file=sys.stderr)
    return metrics


def linearization_summary(metrics: dict) -> str:
    """A short table of a linearisation's main results, for the end of ``smors linearize``."""
    continuous = metrics["max_real_closed_loop"] < 0
    sampled = metrics["max_abs_z_sampled"] < 1
    period = metrics.get("control_period_s", float("nan"))
    rows = [("closed loop, continuous law", "stable" if continuous else "UNSTABLE"),
            ("max Re, continuous [1/s]", f"{metrics['max_real_closed_loop']:.4g}"),
            (f"closed loop, sampled {period:g} s", "stable" if sampled else "UNSTABLE"),
            ("max |z|, sampled loop", f"{metrics['max_abs_z_sampled']:.6f}"),
            ("max Re, open loop [1/s]", f"{metrics['max_real_open_loop']:.4g}"),
            ("controllability rank", f"{metrics['controllability_rank']} of {metrics['n_states']}"),
            ("allocation condition", f"{metrics['allocation_condition_number']:.3g}"),
            ("trim residual", f"{metrics['trim_residual']:.2g}")]
    if "sweep_max_real_closed_loop_max" in metrics:
        rows.append(("sweep: worst max Re [1/s]", f"{metrics['sweep_max_real_closed_loop_max']:.4g}"))
    return "\n".join(f"  {label:<30} {text}" for label, text in rows)


def _linearize_into(loaded, gains, ref, position, c, g, out: Path, final: Path, sweep_points, console) -> dict:
    from smors_drake.evaluation import linearization as L
    from smors_drake.jobs.simulate import write_effective_scenario
    from smors_drake.plots.linearization import pole_map_figure, sweep_figure
    from smors_drake.reports.html import write_figure_list
    from smors_drake.reports.linearization import write_linearization_report

    s = loaded.scenario
    log = open_run_log(out, name=final)
    try:
        write_effective_scenario(out, loaded)
        for line in (out / "settings.txt").read_text().splitlines():
            log.info("settings: %s", line.strip())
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
            "settings_used": settings_used(loaded)[0], "settings_not_used": settings_used(loaded)[1],
        }
        pole_map_figure(lin, eig_lqr, z, out / "poles.png")
        figures = [(out / "poles.png", "Continuous poles at hover (open loop, the paper's controller, an LQR "
                                       "comparison) and the sampled closed loop's eigenvalues.")]
        if sweep_points:
            progress = ConsoleProgress(f"{s.name}: design sweep", unit="designs") if console else None
            res = L.sweep(loaded.params, gains, np.linspace(0.0, 1.2, sweep_points),
                          np.radians(np.linspace(20.0, 45.0, sweep_points)), gravity_mps2=g, progress=progress)
            if progress is not None:
                progress.done()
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
        log.info("results in %s: %s", final, ", ".join(sorted(p.name for p in out.iterdir())))
        return metrics
    finally:
        close_run_log(log)


def _check_above_ground(loaded, position) -> None:
    """The vehicle at the setpoint, arms at rest, must be clear of the ground (z = 0)."""
    import numpy as np

    from smors_drake.model.kinematics import initial_clearance

    lowest = initial_clearance(loaded.params, np.asarray(position, float), np.eye(3),
                               loaded.params.per_segment("rest_curvature_rad"))
    if lowest < 0:
        raise ParameterError(f"{loaded.path}: key 'reference.position_m' = {list(position)}: the vehicle would be "
                             f"{-1000 * lowest:.0f} mm inside the ground there; allowed: a hover above it")
