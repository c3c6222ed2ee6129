"""The PCC arm against a continuum (Cosserat) rod of the same parameters (issue #25, first part).

    python analysis/cosserat_check.py --out DIR [--elements-per-10cm 10] [--vehicle FILE]

Needs PyElastica (the ``bench`` extra: ``pip install -e ".[bench]"``). The rod, its mapping from the vehicle's
parameters and the PCC side are in ``analysis/cosserat_rod.py``. Writes DIR/summary.json and DIR/*.png:

* ``closed_form_checks``: the rod itself against closed forms before any comparison: a uniform straight
  cantilever (the arm's EI, line density, length) under a small tip load against P L^3 / (3 EI), and its first
  bending mode against (1.875^2 / (2 pi)) sqrt(EI / (rho A L^4)); each at n and 2n cells;
* ``discretisation_change``: every compared quantity's relative change when the cells are doubled;
* ``cases``: the static arm under gravity (hub clamped at pitches -90..90 deg), the unloaded rest shape, and a
  sweep of vertical tip forces up to the largest of the default jump's landings (hub level, with gravity),
  PCC against the rod: tip position (per arm length), tip angle, and the tip's displacement and rotation from
  the rest shape (per the rod's).

Exit status 0, or 3 when a closed-form check or the discretisation fails its bound (2% and 1%).
"""

import argparse
import importlib.metadata
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

if not __package__:  # run as a file: the repository root on the path, for analysis.cosserat_rod
    sys.path[0] = str(Path(__file__).resolve().parents[1])

from analysis import cosserat_rod as cr  # noqa: E402
from smors_drake.params import STANDARD_GRAVITY_MPS2, load_vehicle  # noqa: E402

PITCHES_DEG = (0.0, 30.0, -30.0, 90.0, -90.0)  # hub pitch R_y: > 0 tips arm 1's root down, 90 hangs it
CHECK_CELLS = 20  # the closed-form checks' cells (and twice that for their discretisation change)
TIP_LOAD_N = 0.05  # small: deflection 1.7e-3 of the length, so the linear closed form holds
# N, the largest tip force of the default jump's landings: |F| of arm 1's tip, 56.5 N up and 11.3 N back
# (`smors simulate diagrams/jump.yaml`, log.npz signal_tip_contact, measured 2026-12-20). The sweep applies it
# as a vertical force, up to this magnitude, on the level hub's arm with gravity.
LANDING_TIP_FORCE_N = 57.6
TIP_FORCES_N = (2.0, 5.0, 10.0, 20.0, 40.0, LANDING_TIP_FORCE_N)
CLOSED_FORM_BOUND = 0.02
DISCRETISATION_BOUND = 0.01


def _rel(a, b):
    return abs(a - b) / abs(b)


def _case_name(pitch):
    if pitch == 0:
        return "gravity, hub level"
    return f"gravity, hub pitched {pitch:+g} deg ({'root down' if pitch > 0 else 'root up'})"


def run(out: Path, per10: int, vehicle=None) -> int:
    import elastica  # noqa: F401  (fails early without the bench extra)

    t_start = time.perf_counter()
    params = load_vehicle(vehicle)
    s1, s2 = params.segments
    L = s1.length_m + s2.length_m
    EI, rho_a = s1.bending_stiffness_Nm_per_rad * s1.length_m, s1.mass_kg / s1.length_m
    r = params.soft_arm.beam_radius_m

    checks, change = {}, {}
    tl = [cr.tip_load_check(n, L, r, EI, rho_a, TIP_LOAD_N) for n in (CHECK_CELLS, 2 * CHECK_CELLS)]
    fm = [cr.first_mode_check(n, L, r, EI, rho_a) for n in (CHECK_CELLS, 2 * CHECK_CELLS)]
    checks["tip_load"] = {"what": "uniform straight cantilever, small tip load P: tip deflection vs P L^3 / (3 EI)",
                          "EI_Nm2": EI, "length_m": L, "runs": tl}
    checks["first_mode"] = {"what": "uniform cantilever, first bending mode, undamped, mode-shaped impulse: frequency "
                                    "from the tip's zero crossings vs (1.875^2 / (2 pi)) sqrt(EI / (rho A L^4))",
                            "EI_Nm2": EI, "line_density_kg_per_m": rho_a, "length_m": L,
                            "runs": [{k: v for k, v in f.items() if k not in ("t", "tip_z")} for f in fm]}
    change["tip_load_deflection"] = _rel(tl[0]["continuum_m"], tl[1]["continuum_m"])
    change["first_mode_frequency"] = _rel(fm[0]["continuum_Hz"], fm[1]["continuum_Hz"])

    from smors_drake.model.reduced import ReducedPccModel

    model = ReducedPccModel(params, gravity_mps2=STANDARD_GRAVITY_MPS2)
    cases, shapes, sweep_shapes = [], [], []
    specs = [(0.0, 0.0, "rest shape, no gravity (PCC is exact here: a check of the mapping)")]
    specs += [(p, STANDARD_GRAVITY_MPS2, _case_name(p)) for p in PITCHES_DEG]
    specs = [(*sp, None) for sp in specs]
    specs += [(0.0, STANDARD_GRAVITY_MPS2, f"tip force {f:g} N up, gravity, hub level", f) for f in TIP_FORCES_N]
    rests = {n: cr.rod_rest_tip(params, n) for n in (per10, 2 * per10)}
    for pitch, g, name, f_up in specs:
        force = None if f_up is None else [0.0, 0.0, f_up]
        coarse = cr.gravity_case(params, math.radians(pitch), per10, g=g, model=model, rod_rest=rests[per10],
                                 tip_force_A=force, duration_s=0.3 if f_up is None else 0.5)
        fine = cr.gravity_case(params, math.radians(pitch), 2 * per10, g=g, model=model,
                               rod_rest=rests[2 * per10], tip_force_A=force, duration_s=0.3 if f_up is None else 0.5)
        key = name.split(" (")[0]
        change[f"{key}: tip position per arm length"] = float(
            np.linalg.norm(np.subtract([coarse["continuum"]["tip_x_m"], coarse["continuum"]["tip_z_m"]],
                                       [fine["continuum"]["tip_x_m"], fine["continuum"]["tip_z_m"]])) / L)
        change[f"{key}: tip angle"] = _rel(coarse["continuum"]["tip_angle_deg"], fine["continuum"]["tip_angle_deg"])
        if g:
            # What PCC is judged on: the rod's tip displacement and rotation from its rest shape.
            cc, cf = coarse["continuum"], fine["continuum"]
            change[f"{key}: tip displacement"] = _rel(cc["tip_displacement_m"], cf["tip_displacement_m"])
            change[f"{key}: tip rotation"] = _rel(cc["tip_rotation_deg"], cf["tip_rotation_deg"])
        cases.append({"name": name, "hub_pitch_deg": pitch, "gravity_mps2": g, "tip_force_up_N": f_up or 0.0,
                      "pcc": coarse["pcc"],
                      "continuum": coarse["continuum"], "relative_error": coarse["relative_error"]})
        if f_up is None:
            shapes.append((name, pitch, coarse["pcc_shape"], coarse["rod_shape"]))
        else:
            sweep_shapes.append((f_up, coarse["pcc_shape"], coarse["rod_shape"]))

    failures = [f"{k} run at {run['n_cells']} cells: {run['relative_error']:.3g}" for k in ("tip_load", "first_mode")
                for run in checks[k]["runs"] if run["relative_error"] > CLOSED_FORM_BOUND]
    failures += [f"discretisation change of {k}: {v:.3g}" for k, v in change.items() if v > DISCRETISATION_BOUND]
    summary = {
        "pyelastica_version": importlib.metadata.version("pyelastica"),
        "vehicle": str(vehicle) if vehicle else "default",
        "cells": {"closed_form_checks": [CHECK_CELLS, 2 * CHECK_CELLS],
                  "cases": [cases[0]["continuum"]["n_cells"], 2 * cases[0]["continuum"]["n_cells"]]},
        "bounds": {"closed_form": CLOSED_FORM_BOUND, "discretisation_change": DISCRETISATION_BOUND},
        "closed_form_checks": checks,
        "discretisation_change": change,
        "discretisation_change_max": max(change.values()),
        "cases": cases,
        "failures": failures,
        "wall_s": time.perf_counter() - t_start,
    }
    out.mkdir(parents=True, exist_ok=True)
    (out / "summary.json").write_text(json.dumps(summary, indent=2, default=float) + "\n")
    _figures(out, shapes, fm[0], params)
    _error_figure(out, [c for c in cases if not c["tip_force_up_N"]])
    _sweep_figure(out, [c for c in cases if c["tip_force_up_N"]], sweep_shapes)
    _print(summary)
    return 3 if failures else 0


def _figures(out, shapes, mode, params):
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(shapes), figsize=(3.0 * len(shapes), 3.4), sharey=True)
    for ax, (name, pitch, p_pcc, p_rod) in zip(axes, shapes, strict=True):
        ax.plot(p_rod[0], p_rod[2], "-", color="0.2", lw=3, alpha=0.4, label="Cosserat rod")
        ax.plot(p_pcc[:, 0], p_pcc[:, 2], "--", color="C3", lw=1.5, label="PCC")
        if name.startswith("gravity"):
            c, s = math.cos(math.radians(pitch)), math.sin(math.radians(pitch))
            # gravity in A: R_y(pitch)^T (0, 0, -1) = (sin, 0, -cos)
            ax.annotate("", xy=(0.06 + 0.05 * s, -0.11 - 0.05 * c), xytext=(0.06, -0.11),
                        arrowprops={"arrowstyle": "->", "color": "C0"})
            ax.text(0.045, -0.105, "g", color="C0")
        ax.set_title(name.replace(" (", "\n("), fontsize=8, wrap=True)
        ax.set_aspect("equal")
        ax.set_xlabel("x_A [m]")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("z_A [m]")
    axes[0].legend(fontsize=7, loc="lower left")
    fig.suptitle("Arm 1 in its arm frame (root at 0, clamped): PCC vs the Cosserat rod", fontsize=10)
    fig.tight_layout()
    fig.savefig(out / "static_shapes.png", dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6.5, 3.0))
    ax.plot(mode["t"], 1e3 * mode["tip_z"], lw=1)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("tip z [mm]")
    ax.set_title(f"First-mode check, {mode['n_cells']} cells: {mode['continuum_Hz']:.3f} Hz measured, "
                 f"{mode['closed_form_Hz']:.3f} Hz closed form", fontsize=9)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "first_mode.png", dpi=120)
    plt.close(fig)


def _error_figure(out, cases):
    """Tip displacement and rotation under gravity from the rest shape, PCC against the rod, per hub pitch."""
    import matplotlib.pyplot as plt

    loaded = [c for c in cases if c["gravity_mps2"]]
    labels = [f"{c['hub_pitch_deg']:+g}" for c in loaded]
    x = np.arange(len(loaded))
    fig, axes = plt.subplots(1, 2, figsize=(9.5, 3.4))
    for ax, key, scale, unit in ((axes[0], "tip_displacement_m", 1e3, "tip displacement from rest [mm]"),
                                 (axes[1], "tip_rotation_deg", 1.0, "tip rotation from rest [deg]")):
        for dx, side, color in ((-0.2, "continuum", "0.4"), (0.2, "pcc", "C3")):
            ax.bar(x + dx, [scale * c[side][key] for c in loaded], 0.4, color=color,
                   label="Cosserat rod" if side == "continuum" else "PCC")
        err = "tip_displacement" if key.startswith("tip_disp") else "tip_rotation"
        for i, c in enumerate(loaded):
            top = max(scale * c["pcc"][key], scale * c["continuum"][key], 0.0)
            ax.text(i, top, f"{c['relative_error'][err]:.1%}", ha="center", va="bottom", fontsize=7)
        ax.set_xticks(x, labels)
        ax.set_xlabel("hub pitch [deg] (> 0: arm root down)")
        ax.set_ylabel(unit)
        ax.axhline(0, color="k", lw=0.5)
        ax.grid(alpha=0.3, axis="y")
    axes[0].legend(fontsize=8)
    fig.suptitle("Arm 1 under gravity, hub clamped: PCC against the rod (labels: PCC's relative error)", fontsize=10)
    fig.tight_layout()
    fig.savefig(out / "gravity_errors.png", dpi=120)
    plt.close(fig)


def _sweep_figure(out, cases, shapes):
    """The tip-force sweep: shapes, and PCC's relative errors against the force."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
    ax = axes[0]
    for k, (f, p_pcc, p_rod) in enumerate(shapes):
        ax.plot(p_rod[0], p_rod[2], "-", color=f"C{k}", lw=3, alpha=0.35)
        ax.plot(p_pcc[:, 0], p_pcc[:, 2], "--", color=f"C{k}", lw=1.2, label=f"{f:g} N")
    ax.set_aspect("equal")
    ax.set_xlabel("x_A [m]")
    ax.set_ylabel("z_A [m]")
    ax.set_title("shapes: rod (thick), PCC (dashed)", fontsize=9)
    ax.legend(fontsize=7, title="tip force up", title_fontsize=7)
    ax.grid(alpha=0.3)
    ax = axes[1]
    f = [c["tip_force_up_N"] for c in cases]
    for key, label in (("tip_displacement", "tip displacement (per the rod's)"),
                       ("tip_rotation", "tip rotation (per the rod's)"),
                       ("tip_position_per_arm_length", "tip position (per arm length)")):
        ax.plot(f, [100 * c["relative_error"][key] for c in cases], "o-", label=label)
    ax.axhline(5, color="k", lw=0.8, ls=":")
    ax.set_xlabel("tip force up [N] (with gravity, hub level)")
    ax.set_ylabel("PCC's relative error [%]")
    ax.set_title("PCC against the rod", fontsize=9)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "tip_force_sweep.png", dpi=120)
    plt.close(fig)


def _print(summary):
    for k in ("tip_load", "first_mode"):
        for run in summary["closed_form_checks"][k]["runs"]:
            print(f"{k:<10} {run['n_cells']:>3} cells: relative error {run['relative_error']:.3%}")
    print(f"largest discretisation change {summary['discretisation_change_max']:.3%}")
    for c in summary["cases"]:
        e, p, r = c["relative_error"], c["pcc"], c["continuum"]
        line = (f"{c['name'][:44]:<45} tip {e['tip_position_per_arm_length']:.3%} of L; "
                f"angle {p['tip_angle_deg']:.2f} vs {r['tip_angle_deg']:.2f} deg")
        if c["gravity_mps2"]:
            line += (f"; displacement {1e3 * p['tip_displacement_m']:.2f} vs {1e3 * r['tip_displacement_m']:.2f} mm "
                     f"({e['tip_displacement']:.1%}), rotation {p['tip_rotation_deg']:.3f} vs "
                     f"{r['tip_rotation_deg']:.3f} deg ({e['tip_rotation']:.1%})")
        print(line)
    for f in summary["failures"]:
        print("FAILED:", f)
    print(f"wall {summary['wall_s']:.0f} s")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--elements-per-10cm", type=int, default=10, help="the arm's cells per 0.1 m (default 10)")
    ap.add_argument("--vehicle", help="a vehicle file (default: the packaged default vehicle)")
    a = ap.parse_args(argv)
    return run(a.out, a.elements_per_10cm, a.vehicle)


if __name__ == "__main__":
    sys.exit(main())
