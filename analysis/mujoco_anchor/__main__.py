"""The MuJoCo anchor's report: model, speed, free oscillation, drop, chord fit (the package docstring).

    python -m analysis.mujoco_anchor [--duration 3.0] [--repeats 5]
    python analysis/mujoco_anchor [--duration 3.0] [--repeats 5]
"""

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

if not __package__:  # run as a directory (python analysis/mujoco_anchor): the package from the repository root,
    sys.path[0] = str(Path(__file__).resolve().parents[2])  # not its files as top-level modules

from analysis.mujoco_anchor import __doc__ as ANCHOR_DOC  # noqa: E402
from analysis.mujoco_anchor.comparison import (  # noqa: E402
    FREE_KICK_RAD,
    FREE_OSCILLATION_S,
    SETTLE_WINDOW_S,
    calibrate_contact,
    dominant_frequency,
    drake_drop,
    drake_free,
    drop_metrics,
    landing_damping,
    mass_matrix_check,
    modal_frequencies,
    mode_amplitude,
    mujoco_drop,
    mujoco_free,
    mujoco_static_sag,
    reduced_free,
    reduced_static_sag,
)
from analysis.mujoco_anchor.model import (  # noqa: E402
    CHORD_FIT_THETA_RAD,
    CONTACT_FIT_RANGE_M,
    chord_poly_error,
    chord_polycoef,
    hydroelastic_static_compression,
    mujoco,
)
from analysis.mujoco_anchor.timing import time_drake, time_mujoco, time_reduced_plant  # noqa: E402
from smors_drake.params import load_vehicle  # noqa: E402

STEPS_S = (0.002, 0.00025)  # s, the paper's 2 ms and a step 8x finer


def _fast_cell(t, q, f) -> str:
    """Amplitude [mrad] of the f [Hz] mode in q_2 over the first and the last quarter of the free oscillation."""
    T = FREE_OSCILLATION_S
    early, late = mode_amplitude(t, q[:, 1], f, 0.0, 0.25 * T), mode_amplitude(t, q[:, 1], f, 0.75 * T, T)
    return f"{1e3 * early:.1f}/{1e3 * late:.1f}"


def _row(name, *cells, w=14):
    return f"  {name:<34}" + "".join(f"{c:>{w}}" for c in cells)



def main() -> None:
    parser = argparse.ArgumentParser(description=ANCHOR_DOC.splitlines()[0])
    parser.add_argument("--duration", type=float, default=3.0, help="drop duration [s] (also the timed run)")
    parser.add_argument("--repeats", type=int, default=5, help="timing repeats (medians printed)")
    args = parser.parse_args()
    if mujoco is None:
        sys.exit("mujoco_anchor: MuJoCo is not installed (pip install 'smors-drake[bench]' or pip install mujoco)")
    wall0 = time.perf_counter()
    params = load_vehicle()
    print(f"MuJoCo {mujoco.__version__} against the Drake soft plant; packaged default vehicle, "
          f"{params.total_mass_kg():.3f} kg")

    # -- 0. the model and its contact
    m_mj, m_dr, mdiff = mass_matrix_check(params)
    print("\n0. model (rest shape, hub upright)")
    print(f"  total mass: MuJoCo {m_mj:.12f} kg, Drake {m_dr:.12f} kg, difference {m_mj - m_dr:.1e} kg")
    print(f"  30 x 30 mass matrix, same joints: max |M_mj - M_drake| / max |M| = {mdiff:.1e}")
    sag_mj, sag_red = mujoco_static_sag(params), reduced_static_sag(params)
    print("  static sag under gravity, hub welded, no ground: q_1, q_2 of arm 1 [rad] MuJoCo "
          f"{sag_mj[0]:.6f}, {sag_mj[1]:.6f}; reduced model {sag_red[0]:.6f}, {sag_red[1]:.6f}; "
          f"max |difference| over the arms {np.abs(sag_mj - sag_red).max():.1e} rad")
    contact, delta_mj, shape_err = calibrate_contact(params, STEPS_S[0])
    delta_star = hydroelastic_static_compression(params)
    lo, hi = CONTACT_FIT_RANGE_M
    solimp = ", ".join(f"{v:.4g}" for v in contact.solimp)
    print(f"  tip contact: MuJoCo solref = (-K, -B) = ({-contact.stiffness:.5g}, {-contact.damping:.5g}), "
          f"solimp = ({solimp})")
    print(f"    solimp: force law fitted to the hydroelastic pad F(delta) over {lo * 1e3:g}-{hi * 1e3:g} mm, "
          f"max shape error {100 * shape_err:.0f}%")
    print(f"    K: static compression at W/3 = hydroelastic {delta_star * 1e3:.3f} mm (MuJoCo reaches "
          f"{delta_mj * 1e3:.3f} mm at 2 ms); B: Hunt-Crossley c = {params.contact.hunt_crossley_dissipation_s_per_m} "
          "s/m matched at that compression")

    # -- 1. speed
    print(f"\n1. speed: microseconds per step over the passive drop from 0.3 m ({args.duration:g} s), medians")
    print(_row("", "MuJoCo", "Drake", "Drake reduced", "Drake/MuJoCo", "reduced/MuJoCo", w=16))
    n_drake = max(1, (args.repeats + 1) // 2)
    for h in STEPS_S:
        mj = time_mujoco(params, h, args.duration, args.repeats, contact)
        dr = time_drake(params, h, args.duration, n_drake)
        rd = time_reduced_plant(params, h, args.duration, args.repeats)
        mj_, dr_, rd_ = statistics.median(mj), statistics.median(dr), statistics.median(rd)
        print(_row(f"h = {h * 1e3:g} ms", f"{mj_:.1f}", f"{dr_:.1f}", f"{rd_:.1f}", f"{dr_ / mj_:.1f}x",
                   f"{rd_ / mj_:.1f}x", w=16)
              + f"   (MuJoCo {', '.join(f'{v:.1f}' for v in mj)}; Drake {', '.join(f'{v:.0f}' for v in dr)}; "
                f"reduced {', '.join(f'{v:.0f}' for v in rd)})")
    print(f"  MuJoCo: mj_step, Euler, Newton, elliptic cones, {args.repeats} repeats. Drake: plant + SceneGraph + "
          f"chord reference and reaction, SAP 'lagged', hydroelastic, no loggers, {n_drake} repeats. Drake reduced: "
          f"the reduced-coordinate plant alone (12 PCC coordinates, the tips in closed form), {args.repeats} repeats. "
          "One thread each.")

    # -- 2. free oscillation
    theta_seen = []
    print(f"\n2. free oscillation, {FREE_OSCILLATION_S:g} s: no gravity, no ground, hub free in space; q_1 = rest + "
          f"{FREE_KICK_RAD} rad on every soft arm, at rest")
    f_modes = modal_frequencies(params)
    print("  reduced model linearised at rest, undamped: " + ", ".join(f"{f:.3f}" for f in f_modes) + " Hz")
    t_ref = np.arange(0.0, FREE_OSCILLATION_S + 1e-9, STEPS_S[0])
    for damped in (True, False):
        q_red = reduced_free(params, damped, t_ref)
        runs = {}
        for h in STEPS_S:
            t, q, th, res = mujoco_free(params, h, damped, FREE_OSCILLATION_S)
            theta_seen.append(th)
            runs[f"MuJoCo {h * 1e3:g} ms"] = (t, q, res)
        for h in STEPS_S:
            t, q = drake_free(params, h, damped, FREE_OSCILLATION_S)
            runs[f"Drake {h * 1e3:g} ms"] = (t, q, None)
        label = "damped (vehicle file)" if damped else "undamped"
        print(f"\n  {label}: curvature minus the reduced model's on a 2 ms grid [mrad], arm 1 (max over the 3 arms"
              " in brackets); dominant frequency [Hz]")
        f_fast = f_modes[-1]
        print(_row("", "RMS dq_1", "max dq_1", "RMS dq_2", "max dq_2", "f(q_1)", "f(q_2)", f"A{f_fast:.0f}Hz(q_2)",
                   w=13))
        print(_row("reduced (DOP853, rtol 1e-10)", "", "", "", "", f"{dominant_frequency(t_ref, q_red[:, 0]):.3f}",
                   f"{dominant_frequency(t_ref, q_red[:, 1]):.3f}", _fast_cell(t_ref, q_red, f_fast), w=13))
        for name, (t, q, res) in runs.items():
            qs = q[np.rint(t_ref / (t[1] - t[0])).astype(int)]
            e = qs - q_red
            cells = []
            for seg in (0, 1):
                cols = e[:, seg::2]
                cells += [f"{1e3 * np.sqrt(np.mean(cols[:, 0] ** 2)):.2f}",
                          f"{1e3 * np.abs(cols[:, 0]).max():.2f}[{1e3 * np.abs(cols).max():.2f}]"]
            cells += [f"{dominant_frequency(t_ref, qs[:, 0]):.3f}", f"{dominant_frequency(t_ref, qs[:, 1]):.3f}",
                      _fast_cell(t, q, f_fast)]
            extra = f"   residuals: coupler {res[0]:.1e} rad, chord {res[1]:.1e} m" if res is not None else ""
            print(_row(name, *cells, w=13) + extra)
        print(f"  A{f_fast:.0f}Hz: amplitude of the reduced model's fastest mode in q_2, first / last 0.25 s [mrad]")
        print(f"  (scale: the reduced q_1 swings over {1e3 * np.ptp(q_red[:, 0]):.0f} mrad, q_2 over "
              f"{1e3 * np.ptp(q_red[:, 1]):.0f} mrad)")

    # -- 3. drop
    print(f"\n3. drop (diagrams/drop.yaml): passive, hub at 0.3 m, rest shape, {args.duration:g} s")
    drops, notes, tip_radius = {}, [], {}
    for h in STEPS_S:
        t, z, tips, fz, radius, result = drake_drop(args.duration, h)
        drops[f"Drake {h * 1e3:g} ms"] = (t, z, tips, fz)
        tip_radius[f"Drake {h * 1e3:g} ms"] = radius
        notes.append(f"Drake {h * 1e3:g} ms: status {result.status}")
    peak = {}
    for h in STEPS_S:
        r = mujoco_drop(params, h, args.duration, contact)
        theta_seen.append(r["theta"])
        name = f"MuJoCo {h * 1e3:g} ms"
        drops[name] = (r["t"], r["z"], r["tips"], r["force_z"])
        tip_radius[name] = float(r["tip_radius"][r["t"] >= r["t"][-1] - SETTLE_WINDOW_S].mean())
        peak[h] = float(-r["tips"].min())
        notes.append(f"{name}: residuals coupler {r['residuals'][0]:.1e} rad, chord {r['residuals'][1]:.1e} m; "
                     f"non-tip geometry touched: {', '.join(r['other']) or 'none'}")
    h = STEPS_S[1]
    landing = landing_damping(params, contact, peak[h])
    r = mujoco_drop(params, h, args.duration, landing)
    name = f"MuJoCo {h * 1e3:g} ms B*{landing.damping / contact.damping:.1f}"
    drops[name] = (r["t"], r["z"], r["tips"], r["force_z"])
    tip_radius[name] = float(r["tip_radius"][r["t"] >= r["t"][-1] - SETTLE_WINDOW_S].mean())
    notes.append(f"{name}: B matched to Hunt-Crossley at this run's own peak compression {peak[h] * 1e3:.2f} mm "
                 f"(unstable at 2 ms); non-tip geometry touched: {', '.join(r['other']) or 'none'}")
    for n in notes:
        print("  " + n)
    names = list(drops)
    ref, mj2 = names[0], names[2]
    metrics = {n: drop_metrics(*drops[n]) | {"settled tip radius [mm]": 1e3 * tip_radius[n]}
               for n in names}
    w = 21
    print(_row("", *names, "MuJoCo 2 - Drake 2", w=w))
    for key in metrics[ref]:
        vals = [metrics[n][key] for n in names]
        print(_row(key, *(f"{v:.4f}" for v in vals), f"{metrics[mj2][key] - metrics[ref][key]:+.4f}", w=w))
    print("  hub height [m] at")
    for tq in (0.0, 0.1, 0.15, 0.2, 0.25, 0.3, 0.4, 0.5, 0.75, 1.0, 1.5, 2.0, args.duration):
        vals = {n: float(np.interp(tq, drops[n][0], drops[n][1])) for n in names}
        print(_row(f"  t = {tq:.2f} s", *(f"{vals[n]:.4f}" for n in names), f"{vals[mj2] - vals[ref]:+.4f}", w=w))
    t_grid = np.arange(0.0, args.duration + 1e-9, STEPS_S[0])
    z = {n: np.interp(t_grid, drops[n][0], drops[n][1]) for n in names}
    pairs = [(names[1], names[0])] + [(n, names[0]) for n in names[2:]] + [(n, names[1]) for n in names[3:]]
    for a, b in pairs:
        e = z[a] - z[b]
        print(f"  hub height, {a} - {b}: RMS {1e3 * np.sqrt(np.mean(e**2)):.2f} mm, "
              f"max {1e3 * np.abs(e).max():.2f} mm")

    # -- chord polynomial
    print(f"\nchord polycoef (quartic in theta_1 - theta_0, least squares on theta_1 in {CHORD_FIT_THETA_RAD} rad):")
    for j, seg in enumerate(params.segments, start=1):
        th0 = 0.5 * seg.rest_curvature_rad
        cols = np.concatenate([x[:, k] for x in theta_seen for k in range(j - 1, 6, 2)])
        lo, hi = float(cols.min()), float(cols.max())
        coef = chord_polycoef(seg.length_m, th0)
        print(f"  segment {j} (L = {seg.length_m} m, theta_0 = {th0} rad): [{', '.join(f'{c:.6g}' for c in coef)}]")
        print(f"    theta_1 reached in these runs [{lo:.3f}, {hi:.3f}] rad: max |poly - (L/2) sinc| there "
              f"{chord_poly_error(seg.length_m, th0, lo, hi):.2e} m; over the fit range "
              f"{chord_poly_error(seg.length_m, th0, *CHORD_FIT_THETA_RAD):.2e} m"
              + ("   OUTSIDE THE FIT RANGE" if lo < CHORD_FIT_THETA_RAD[0] or hi > CHORD_FIT_THETA_RAD[1] else ""))
    print(f"\nwall time {time.perf_counter() - wall0:.0f} s")


if __name__ == "__main__":
    main()
