"""The PCC arm against a continuum (Cosserat) rod of the same parameters (issue #25).

    python analysis/cosserat_check.py --out DIR [--elements-per-10cm 10] [--jump SCENARIO] [--vehicle FILE]
                                      [--landing-log LOG]

Needs PyElastica (the ``bench`` extra: ``pip install -e ".[bench]"``). The rod, its mapping from the vehicle's
parameters and the PCC side are in ``analysis/cosserat_rod.py``. The arm compared is soft arm 1 of the jump's
vehicle (``diagrams/jump.yaml``'s own vehicle file, or ``--vehicle``); the script runs that jump (~2 s) for
its landings, unless ``--landing-log`` gives a run's log.npz. Writes DIR/summary.json and DIR/*.png:

* ``closed_form_checks``: the rod itself against closed forms before any comparison: a uniform straight
  cantilever (the arm's EI, line density, length) under a small tip load against P L^3 / (3 EI), and its first
  bending mode against (1.875^2 / (2 pi)) sqrt(EI / (rho A L^4)); each at n and 2n cells;
* ``discretisation_change``: every compared quantity's relative change when the cells are doubled;
* ``cases`` (each ``name``, ``pcc``, ``continuum``, ``relative_error``): the unloaded rest shape; the static arm
  under gravity (hub clamped at pitches -90..90 deg); a sweep of vertical tip forces up to the largest of the
  jump's landings and of tendon torques to their limit (hub level, with gravity); the hover trim's own rotor
  thrust (out of the arm's plane); the first two bending modes (frequency and shape); the jump's largest landing
  as a tip force history on the clamped arm;
* ``breakdown``: the load beyond which an error of PCC exceeds 5%; ``segments``: PCC arms of 3, 4 and 7
  segments on the static cases; ``unsettled_cases``: loads under which the rod did not settle (left out).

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
from smors_drake.params import STANDARD_GRAVITY_MPS2  # noqa: E402

PITCHES_DEG = (0.0, 30.0, -30.0, 90.0, -90.0)  # hub pitch R_y: > 0 tips arm 1's root down, 90 hangs it
CHECK_CELLS = 20  # the closed-form checks' cells (and twice that for their discretisation change)
TIP_LOAD_N = 0.05  # small: deflection 1.7e-3 of the length, so the linear closed form holds
JUMP_SCENARIO = Path(__file__).resolve().parents[1] / "diagrams" / "jump.yaml"
# N: the tip-force sweep's forces below the largest tip force of the jump's landings, which ends it (measured
# by this script from its own run of the jump: `landing_from_jump`). Applied vertically on the level hub's arm
# with gravity.
TIP_FORCES_N = (2.0, 5.0, 10.0, 20.0, 40.0)
TENDON_FRACTIONS = (-1.0, -0.5, 0.5, 1.0)  # of the tendon's limit tendon_torque_max_Nm
# The compared splits of the arm into PCC segments [m of the 0.35 m default arm, as fractions of L_1 and L_2]:
# the model's two, and more; the rotor stays on a segment end (the PCC plant carries it on one).
SPLITS = {"2 (the model)": ((1.0,), (1.0,)), "3: segment 1 halved": ((0.5, 0.5), (1.0,)),
          "3: segment 2 halved": ((1.0,), (0.5, 0.5)), "4: both halved": ((0.5, 0.5), (0.5, 0.5)),
          "7: thirds and quarters": ((0.25,) * 4, (1 / 3,) * 3)}
BREAKDOWN_ERROR = 0.05  # PCC "breaks down" where a relative error first exceeds 5% (issue #25)
CLOSED_FORM_BOUND = 0.02
DISCRETISATION_BOUND = 0.01


def _rel(a, b):
    return abs(a - b) / abs(b)


def _case_name(pitch):
    if pitch == 0:
        return "gravity, hub level"
    return f"gravity, hub pitched {pitch:+g} deg ({'root down' if pitch > 0 else 'root up'})"


def landing_from_jump(vehicle=None, log_path=None, jump=JUMP_SCENARIO) -> dict:
    """The largest landing of the jump scenario ``jump`` (run here, on ``vehicle`` if given, unless ``log_path``
    names a run's log.npz): the soft arm whose tip took the largest force, that landing's force on it in its arm
    frame A (R_WA = R_WB R_z(arm yaw): the hub's attitude taken out), from 20 ms before its contact to 150 ms
    after."""
    from smors_drake import build_diagram, load_scenario, simulate_scenario
    from smors_drake.pcc import arm_yaw

    jump = Path(jump)
    loaded = load_scenario(jump, overrides=[f"vehicle_file={Path(vehicle).resolve()}"] if vehicle else None)
    if log_path is None:
        result = simulate_scenario(loaded, build_diagram(loaded))
        names = list(result.built.handles.plant.GetStateNames(False))
        t, states, tips, status = result.times, result.states, result.signals["tip_contact"], result.status
    else:
        log = np.load(log_path)
        names, t, states, tips = list(log["state_names"]), log["time_s"], log["state"], log["signal_tip_contact"]
        status = f"read from {log_path}"
    quat = states[:, [names.index(f"hub_floating_q{c}") for c in "wxyz"]]
    F_W = tips[:, :9].reshape(-1, 3, 3)
    mag = np.linalg.norm(F_W, axis=2)
    k = int(mag.max(axis=0).argmax())  # soft arm 2k + 1
    i_peak = int(mag[:, k].argmax())
    on = mag[:, k] > 1e-9
    i0 = i_peak - int(np.argmin(on[i_peak::-1])) + 1  # the landing's first sample in contact
    i1 = i_peak + int(np.argmin(on[i_peak:]))  # its first sample out of contact
    from pydrake.common.eigen_geometry import Quaternion

    F_A = np.empty((len(t), 3))
    c, sn = math.cos(arm_yaw(2 * k + 1)), math.sin(arm_yaw(2 * k + 1))
    R_BA = np.array([[c, -sn, 0.0], [sn, c, 0.0], [0.0, 0.0, 1.0]])
    for j in range(len(t)):
        R_WB = Quaternion(quat[j] / np.linalg.norm(quat[j])).rotation()
        F_A[j] = (R_WB @ R_BA).T @ F_W[j, k]
    window = (float(t[i0]) - 0.02, float(t[i1]) + 0.15)
    repo = JUMP_SCENARIO.parents[1]
    name = jump.resolve().relative_to(repo) if jump.resolve().is_relative_to(repo) else jump
    return {"scenario": str(name), "vehicle_file": str(loaded.scenario.vehicle_file), "status": status,
            "params": loaded.params, "soft_arm": 2 * k + 1, "gravity_mps2": loaded.scenario.plant.gravity_mps2,
            "peak_force_N": float(mag[i_peak, k]), "peak_force_A_N": F_A[i_peak].tolist(),
            "peak_time_s": float(t[i_peak]), "contact_s": [float(t[i0]), float(t[i1])], "window_s": list(window),
            "t": t, "F_A": F_A}


def _breakdown(cases, key, err_key, bound=BREAKDOWN_ERROR) -> dict:
    """Where the error ``err_key`` first exceeds ``bound`` along a sweep (cases in the swept key's order):
    ``exceeds_at`` the swept value, linearly interpolated (None when it stays within the bound; the smallest
    load when it is beyond it from the start), the errors at the sweep's ends, and its largest."""
    x = [c[key] for c in cases]
    e = [c["relative_error"][err_key] for c in cases]
    at = None
    for j in range(len(x)):
        if e[j] > bound:
            at = x[0] if j == 0 else float(x[j - 1] + (bound - e[j - 1]) * (x[j] - x[j - 1]) / (e[j] - e[j - 1]))
            break
    return {"exceeds_at": at, "beyond_from_the_smallest_load": e[0] > bound, "error_at_smallest_load": e[0],
            "error_at_largest_load": e[-1], "largest_error": max(e), "sweep": [x[0], x[-1]]}


def _split_lengths(params, split):
    s1, s2 = params.segments
    return [f * s1.length_m for f in split[0]] + [f * s2.length_m for f in split[1]]


def run(out: Path, per10: int, vehicle=None, landing_log=None, jump=JUMP_SCENARIO) -> int:
    import elastica  # noqa: F401  (fails early without the bench extra)

    t_start = time.perf_counter()
    # The arm compared is that of the jump's vehicle (its own vehicle_file, or --vehicle in its place).
    landing = landing_from_jump(vehicle, landing_log, jump)
    params = landing.pop("params")
    s1, s2 = params.segments
    L = s1.length_m + s2.length_m
    EI, rho_a = s1.bending_stiffness_Nm_per_rad * s1.length_m, s1.mass_kg / s1.length_m
    r = params.soft_arm.beam_radius_m

    f_land = landing["peak_force_N"]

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
    cases, shapes, sweep_shapes, tendon_shapes = [], [], [], []
    tau_max = params.soft_arm.tendon_torque_max_Nm
    g0 = STANDARD_GRAVITY_MPS2
    specs = [(0.0, 0.0, "rest shape, no gravity (PCC is exact here: a check of the mapping)", None, 0.0)]
    specs += [(p, g0, _case_name(p), None, 0.0) for p in PITCHES_DEG]
    specs += [(0.0, g0, f"tip force {f:.3g} N up, gravity, hub level", f, 0.0)
              for f in [f for f in TIP_FORCES_N if f < f_land] + [f_land]]
    specs += [(0.0, g0, f"tendon {fr * tau_max:+.3g} N m, gravity, hub level", None, fr * tau_max)
              for fr in TENDON_FRACTIONS]
    rests = {n: cr.rod_rest_tip(params, n) for n in (per10, 2 * per10)}
    unsettled = []
    for pitch, g, name, f_up, tau in specs:
        force = None if f_up is None else [0.0, 0.0, f_up]
        duration = 0.3 if (f_up is None and not tau) else 0.5
        coarse, fine = (cr.gravity_case(params, math.radians(pitch), n, g=g, model=model, rod_rest=rests[n],
                                         tip_force_A=force, tendon_Nm=tau, duration_s=duration)
                        for n in (per10, 2 * per10))
        key = name.split(" (")[0]
        if not (coarse["continuum"]["settled"] and fine["continuum"]["settled"]):
            # The rod did not settle at one of the two cell counts (``cosserat_rod.settled``): no comparison.
            unsettled.append({"name": name, "pcc": coarse["pcc"], "continuum": {
                n["continuum"]["n_cells"]: {k: n["continuum"][k] for k in ("residual_speed_mps", "max_axial_strain")}
                for n in (coarse, fine)}})
            continue
        change[f"{key}: tip position per arm length"] = float(
            np.linalg.norm(np.subtract([coarse["continuum"]["tip_x_m"], coarse["continuum"]["tip_z_m"]],
                                       [fine["continuum"]["tip_x_m"], fine["continuum"]["tip_z_m"]])) / L)
        change[f"{key}: tip angle"] = _rel(coarse["continuum"]["tip_angle_deg"], fine["continuum"]["tip_angle_deg"])
        if g:
            # What PCC is judged on: the rod's tip displacement and rotation from its rest shape.
            cc, cf = coarse["continuum"], fine["continuum"]
            change[f"{key}: tip displacement"] = _rel(cc["tip_displacement_m"], cf["tip_displacement_m"])
            change[f"{key}: tip rotation"] = _rel(cc["tip_rotation_deg"], cf["tip_rotation_deg"])
        cases.append({"name": name, "kind": "static", "hub_pitch_deg": pitch, "gravity_mps2": g,
                      "tip_force_up_N": f_up or 0.0, "tendon_Nm": tau, "pcc": coarse["pcc"],
                      "continuum": coarse["continuum"], "relative_error": coarse["relative_error"]})
        if f_up is not None:
            sweep_shapes.append((f_up, coarse["pcc_shape"], coarse["rod_shape"]))
        elif tau:
            tendon_shapes.append((tau, coarse["pcc_shape"], coarse["rod_shape"]))
        else:
            shapes.append((name, pitch, coarse["pcc_shape"], coarse["rod_shape"]))

    # Hover: the rotor's own thrust (tilted out of the arm's plane), its drag torque and the tendon's hover torque.
    hov = [cr.hover_case(params, n) for n in (per10, 2 * per10)]
    for key in ("rotor_out_of_plane_m", "tip_out_of_plane_m"):
        change[f"hover: {key}"] = _rel(hov[0]["continuum"][key], hov[1]["continuum"][key])
    change["hover: thrust axis angle to PCC's"] = _rel(hov[0]["relative_error"]["thrust_axis_angle_deg"],
                                                      hov[1]["relative_error"]["thrust_axis_angle_deg"])
    cases.append({"name": f"hover trim, hub level: rotor thrust {hov[0]['pcc']['thrust_N']:.3g} N tilted "
                          f"{math.degrees(params.rotor.tilt_rad):.0f} deg, tendon {hov[0]['pcc']['tendon_Nm']:.3g} "
                          "N m, gravity", "kind": "hover", **{k: hov[0][k] for k in ("pcc", "continuum",
                                                                                     "relative_error")}})

    # The first two bending modes about the rest shape (no gravity, hub clamped).
    f_pcc, v_pcc = cr.pcc_modes(params)
    rod_m = [cr.rod_modes(params, n) for n in (per10, 2 * per10)]
    for k, label in enumerate(("first", "second")):
        rf, ff = rod_m[0]["frequencies_Hz"][k], rod_m[1]["frequencies_Hz"][k]
        change[f"{label} bending mode: frequency"] = _rel(rf, ff)
        shape_r = rod_m[0]["shapes"][:, k]
        mac = cr.modal_assurance(v_pcc[:, k], shape_r)
        change[f"{label} bending mode: shape (1 - MAC)"] = 1.0 - cr.modal_assurance(shape_r, rod_m[1]["shapes"][:, k])
        cases.append({"name": f"{label} bending mode, rest shape, no gravity", "kind": "mode",
                      "pcc": {"frequency_Hz": float(f_pcc[k]), "shape_q1_q2": v_pcc[:, k].tolist()},
                      "continuum": {"n_cells": rod_m[0]["n_cells"], "frequency_Hz": rf,
                                    "shape_q1_q2": shape_r.tolist(), "wall_s": rod_m[0]["wall_s"]},
                      "relative_error": {"frequency": _rel(f_pcc[k], rf), "shape_MAC": mac,
                                         "shape_one_minus_MAC": 1.0 - mac}})

    # The largest landing of the jump, its tip force history on the clamped arm (undamped, both models).
    t_win = np.arange(landing["window_s"][0], landing["window_s"][1], 5e-4)

    def force_of_t(t):
        return np.array([np.interp(t, landing["t"], landing["F_A"][:, i]) for i in range(3)])

    # At 2n and 4n cells: the contact's force rises in ~3 ms and rings the higher modes, whose peaks converge
    # slower (measured: the peak change of q_2 moved 1.6% from 35 to 70 cells, 0.5% from 70 to 140).
    land = [cr.landing_case(params, n, t_win, force_of_t, landing["gravity_mps2"]) for n in (2 * per10, 4 * per10)]
    cases.append(_landing_case_entry(land[0], params, landing))
    fine_entry = _landing_case_entry(land[1], params, landing)
    for key in ("peak_tip_displacement_m", "peak_q1_change_rad", "peak_q2_change_rad"):
        change[f"landing: {key}"] = _rel(cases[-1]["continuum"][key], fine_entry["continuum"][key])

    # More segments: the same static cases with PCC arms of 3, 4 and 7 segments (apart from the reduced model).
    static = [c for c in cases if c["kind"] == "static" and c["gravity_mps2"]]
    splits = _splits(params, static)

    failures = [f"{k} run at {run['n_cells']} cells: {run['relative_error']:.3g}" for k in ("tip_load", "first_mode")
                for run in checks[k]["runs"] if run["relative_error"] > CLOSED_FORM_BOUND]
    failures += [f"discretisation change of {k}: {v:.3g}" for k, v in change.items() if v > DISCRETISATION_BOUND]
    force_cases = [c for c in cases if c["kind"] == "static" and c["tip_force_up_N"]]
    tendon_cases = sorted([c for c in cases if c["kind"] == "static" and c["tendon_Nm"]], key=lambda c: c["tendon_Nm"])
    breakdown = {f"tip force [N] where {e} exceeds {BREAKDOWN_ERROR:.0%}": _breakdown(force_cases, "tip_force_up_N", e)
                 for e in ("tip_position_per_arm_length", "tip_displacement", "tip_rotation")}
    for sign, part in ((1, [c for c in tendon_cases if c["tendon_Nm"] > 0]),
                       (-1, [c for c in tendon_cases if c["tendon_Nm"] < 0][::-1])):
        for e in ("tip_position_per_arm_length", "tip_displacement"):
            breakdown[f"tendon {'curling' if sign > 0 else 'straightening'} [N m] where {e} exceeds "
                      f"{BREAKDOWN_ERROR:.0%}"] = _breakdown(part, "tendon_Nm", e)
    summary = {
        "pyelastica_version": importlib.metadata.version("pyelastica"),
        "vehicle": landing["vehicle_file"],
        "cells": {"closed_form_checks": [CHECK_CELLS, 2 * CHECK_CELLS],
                  "cases": [cases[0]["continuum"]["n_cells"], 2 * cases[0]["continuum"]["n_cells"]],
                  "landing": [land[0]["n_cells"], land[1]["n_cells"]]},
        "bounds": {"closed_form": CLOSED_FORM_BOUND, "discretisation_change": DISCRETISATION_BOUND,
                   "breakdown_error": BREAKDOWN_ERROR},
        "landing": {k: v for k, v in landing.items() if k not in ("t", "F_A")},
        "closed_form_checks": checks,
        "discretisation_change": change,
        "discretisation_change_max": max(change.values()),
        "cases": cases,
        "breakdown": breakdown,
        "unsettled_cases": unsettled,
        "segments": splits,
        "failures": failures,
        "wall_s": time.perf_counter() - t_start,
    }
    out.mkdir(parents=True, exist_ok=True)
    (out / "summary.json").write_text(json.dumps(summary, indent=2, default=_json) + "\n")
    (out / "summary.md").write_text(markdown_table(summary))
    _figures(out, shapes, fm[0], params)
    _error_figure(out, [c for c in cases if c["kind"] == "static" and not c["tip_force_up_N"] and not c["tendon_Nm"]])
    _sweep_figure(out, force_cases, sweep_shapes, "tip_force_up_N", "tip force up [N] (with gravity, hub level)",
                  "tip_force_sweep.png", "tip force up", "N")
    _sweep_figure(out, tendon_cases, sorted(tendon_shapes, key=lambda s: s[0]), "tendon_Nm",
                  "tendon torque [N m] (with gravity, hub level; > 0 curls)", "tendon_sweep.png", "tendon", "N m")
    _modes_figure(out, params, f_pcc, v_pcc, rod_m[0])
    _landing_figure(out, land[0], landing)
    _segments_figure(out, splits, f_land)
    _print(summary)
    return 3 if failures else 0


def _json(x):
    if isinstance(x, np.ndarray):
        return x.tolist()
    return float(x)


def _landing_case_entry(land, params, landing) -> dict:
    """The landing transient's case: peaks of the tip's displacement and of the segment bends' change from their
    start (the static equilibrium), PCC against the rod; and the RMS of the tip's difference over the window per
    the rod's peak displacement."""
    def peaks(tip, bends):
        d = np.linalg.norm(tip - tip[0], axis=1)
        db = bends - bends[0]
        return {"peak_tip_displacement_m": float(d.max()), "peak_q1_change_rad": float(np.abs(db[:, 0]).max()),
                "peak_q2_change_rad": float(np.abs(db[:, 1]).max())}

    rod = peaks(land["rod_tip"], land["rod_bends"])
    pcc = peaks(land["pcc_tip"], land["pcc_bends"])
    tip_diff = (land["pcc_tip"] - land["pcc_tip"][0]) - (land["rod_tip"] - land["rod_tip"][0])
    err = {k: _rel(pcc[k], rod[k]) for k in rod}
    err["tip_rms_difference_per_peak_displacement"] = float(
        np.sqrt(np.mean(np.sum(tip_diff**2, axis=1))) / rod["peak_tip_displacement_m"])
    return {"name": f"landing transient, soft arm {landing['soft_arm']}'s tip force of the jump "
                    f"(peak {landing['peak_force_N']:.3g} N), hub clamped level, undamped",
            "kind": "landing", "pcc": pcc, "continuum": {"n_cells": land["n_cells"], **rod, "wall_s": land["wall_s"]},
            "relative_error": err}


def _splits(params, static_cases) -> dict:
    """PCC arms of more segments (``SPLITS``) on the static loaded cases, each against the rod's tip: the tip
    position per arm length and the tip displacement from rest per the rod's. The two-segment chain is the
    model's own (``pcc_chain_static`` equals ``pcc_static``; its tests hold them equal)."""
    out = {}
    L = sum(s.length_m for s in params.segments)
    for label, split in SPLITS.items():
        lengths = _split_lengths(params, split)
        rows = []
        for c in static_cases:
            force = [0.0, 0.0, c["tip_force_up_N"]] if c["tip_force_up_N"] else None
            ch = cr.pcc_chain_static(params, lengths, math.radians(c["hub_pitch_deg"]), c["gravity_mps2"],
                                     tip_force_A=force, tendon_Nm=c["tendon_Nm"])
            rod = c["continuum"]
            p_rod = np.array([rod["tip_x_m"], rod["tip_z_m"]])
            rest_rod = p_rod - _rod_disp_vec(c)
            disp_pcc = ch["tip_xz_m"] - ch["rest_tip_xz_m"]
            disp_rod = p_rod - rest_rod
            rows.append({"case": c["name"], "converged": ch["converged"],
                         "tip_position_per_arm_length": float(np.linalg.norm(ch["tip_xz_m"] - p_rod) / L),
                         "tip_displacement": float(np.linalg.norm(disp_pcc - disp_rod) / np.linalg.norm(disp_rod))})
        out[label] = {"lengths_m": lengths, "coordinates_per_arm": len(lengths), "cases": rows}
    return out


def _rod_disp_vec(case):
    """The rod's tip displacement vector from its rest tip (x, z), from the case's stored rest-relative numbers."""
    return np.array(case["continuum"]["tip_displacement_xz_m"])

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


def _sweep_figure(out, cases, shapes, key, xlabel, filename, legend_title, unit):
    """A load sweep: shapes, and PCC's relative errors against the load."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
    ax = axes[0]
    for k, (f, p_pcc, p_rod) in enumerate(shapes):
        ax.plot(p_rod[0], p_rod[2], "-", color=f"C{k}", lw=3, alpha=0.35)
        ax.plot(p_pcc[:, 0], p_pcc[:, 2], "--", color=f"C{k}", lw=1.2, label=f"{f:.3g} {unit}")
    ax.set_aspect("equal")
    ax.set_xlabel("x_A [m]")
    ax.set_ylabel("z_A [m]")
    ax.set_title("shapes: rod (thick), PCC (dashed)", fontsize=9)
    ax.legend(fontsize=7, title=legend_title, title_fontsize=7)
    ax.grid(alpha=0.3)
    ax = axes[1]
    f = [c[key] for c in cases]
    for err, label in (("tip_displacement", "tip displacement (per the rod's)"),
                       ("tip_rotation", "tip rotation (per the rod's)"),
                       ("tip_position_per_arm_length", "tip position (per arm length)")):
        ax.plot(f, [100 * c["relative_error"][err] for c in cases], "o-", label=label)
    ax.axhline(100 * BREAKDOWN_ERROR, color="k", lw=0.8, ls=":")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("PCC's relative error [%]")
    ax.set_title("PCC against the rod", fontsize=9)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / filename, dpi=120)
    plt.close(fig)


def _modes_figure(out, params, f_pcc, v_pcc, rod):
    """The first two bending modes: curvature along the arc, the rod's against PCC's piecewise constant."""
    import matplotlib.pyplot as plt

    s1, s2 = params.segments
    L1, L = s1.length_m, s1.length_m + s2.length_m
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.4))
    for k, ax in enumerate(axes):
        ax.plot(rod["cell_centres_m"], rod["kappa_shapes_per_m"][:, k], "-", color="0.3", lw=2.5, alpha=0.6,
                label=f"rod, {rod['frequencies_Hz'][k]:.2f} Hz")
        kap = [v_pcc[0, k] / L1, v_pcc[1, k] / s2.length_m]
        ax.step([0.0, L1, L], [kap[0], kap[1], kap[1]], where="post", color="C3", ls="--",
                label=f"PCC, {f_pcc[k]:.2f} Hz")
        ax.axvline(L1, color="0.6", lw=0.8, ls=":")
        ax.axhline(0.0, color="k", lw=0.5)
        ax.text(L1, ax.get_ylim()[1], " rotor", fontsize=7, va="top")
        ax.set_xlabel("arc length s [m]")
        ax.set_ylabel("curvature of the mode [1/m]\n(larger segment bend = 1 rad)")
        ax.set_title(f"{('first', 'second')[k]} bending mode: PCC {f_pcc[k] / rod['frequencies_Hz'][k] - 1:+.1%} "
                     "in frequency", fontsize=9)
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    fig.suptitle(f"Arm 1's bending modes about its rest shape, hub clamped, no gravity ({rod['n_cells']} cells)",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(out / "modes.png", dpi=120)
    plt.close(fig)


def _landing_figure(out, land, landing):
    """The landing transient: the tip force history, the segment bends and the tip's displacement over time."""
    import matplotlib.pyplot as plt

    t = 1e3 * (land["t"] - landing["contact_s"][0])
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.4))
    ax = axes[0]
    ax.plot(t, land["force"][:, 2], label="F_z (up)")
    ax.plot(t, land["force"][:, 0], label="F_x (along the arm)")
    ax.set_ylabel("tip force in A [N]")
    ax.set_title(f"soft arm {landing['soft_arm']}'s largest landing of the jump", fontsize=9)
    ax = axes[1]
    for i, c in enumerate(("C0", "C1")):
        ax.plot(t, land["rod_bends"][:, i], "-", color=c, lw=2.5, alpha=0.45, label=f"q_{i + 1} rod")
        ax.plot(t, land["pcc_bends"][:, i], "--", color=c, lw=1.2, label=f"q_{i + 1} PCC")
    ax.set_ylabel("segment bend [rad]")
    ax.set_title("bend of each segment's span", fontsize=9)
    ax = axes[2]
    for name, c in (("x", "C2"), ("z", "C3")):
        j = 0 if name == "x" else 2
        ax.plot(t, 1e3 * (land["rod_tip"][:, j] - land["rod_tip"][0, j]), "-", color=c, lw=2.5, alpha=0.45,
                label=f"tip {name} rod")
        ax.plot(t, 1e3 * (land["pcc_tip"][:, j] - land["pcc_tip"][0, j]), "--", color=c, lw=1.2,
                label=f"tip {name} PCC")
    ax.set_ylabel("tip displacement in A [mm]")
    ax.set_title("tip displacement from the start", fontsize=9)
    for ax in axes:
        ax.axvspan(0.0, 1e3 * (landing["contact_s"][1] - landing["contact_s"][0]), color="0.9", zorder=0)
        ax.set_xlabel("time from touch-down [ms] (shaded: in contact)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle("Landing with the hub clamped level: the jump's tip force on both arms (undamped)", fontsize=10)
    fig.tight_layout()
    fig.savefig(out / "landing.png", dpi=120)
    plt.close(fig)


SEGMENT_FIGURE_CASES = ("gravity, hub level", "gravity, hub pitched +30 deg (root down)", "tip force 10 N up",
                        "tip force {land}", "tendon +3 N m", "tendon -3 N m")


def _segments_figure(out, splits, landing_force_N):
    """PCC's tip error against the rod for arms of more segments, for representative loaded cases (every case is
    in summary.json)."""
    import matplotlib.pyplot as plt

    labels = list(splits)
    names = [r["case"] for r in splits[labels[0]]["cases"]]
    wanted = [w.format(land=f"{landing_force_N:.3g} N up") for w in SEGMENT_FIGURE_CASES]
    chosen = [j for j, n in enumerate(names) if any(n.startswith(w) for w in wanted)]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.0))
    x = np.arange(len(labels))
    for ax, key, title in ((axes[0], "tip_position_per_arm_length", "tip position error per arm length [%]"),
                           (axes[1], "tip_displacement", "tip displacement error per the rod's [%]")):
        for c, j in enumerate(chosen):
            ax.plot(x, [100 * splits[lab]["cases"][j][key] for lab in labels], "o-", color=f"C{c}", lw=1.2, ms=4,
                    label=names[j].replace(", gravity, hub level", "").split(" (")[0])
        ax.axhline(100 * BREAKDOWN_ERROR, color="k", lw=0.8, ls=":")
        ax.set_xticks(x, [lab.replace(": ", ":\n") for lab in labels], fontsize=7)
        ax.set_xlabel("PCC segments per arm")
        ax.set_yscale("log")
        ax.set_title(title, fontsize=9)
        ax.grid(alpha=0.3, which="both")
    axes[1].legend(fontsize=7, loc="lower left")
    fig.suptitle("More PCC segments against the rod (static cases with gravity; the rotor on a segment end)",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(out / "segments.png", dpi=120)
    plt.close(fig)


def _pct(x):
    return "" if x is None else f"{100 * x:.2g}%" if abs(x) < 0.1 else f"{100 * x:.1f}%"


def markdown_table(summary) -> str:
    """The comparison as Markdown tables (DIR/summary.md): what the documentation shows, as measured."""
    out = [f"PCC against the Cosserat rod: {summary['vehicle']}, {summary['cells']['cases'][0]} cells "
           f"(landing {summary['cells']['landing'][0]}); largest discretisation change "
           f"{_pct(summary['discretisation_change_max'])}.", "",
           "| case | tip error / arm length | tip displacement PCC / rod [mm] | error | tip rotation PCC / rod [deg] "
           "| error |", "| --- | --- | --- | --- | --- | --- |"]
    for c in summary["cases"]:
        if c["kind"] != "static":
            continue
        e, p, r = c["relative_error"], c["pcc"], c["continuum"]
        if not c["gravity_mps2"]:
            out.append(f"| {c['name']} | {_pct(e['tip_position_per_arm_length'])} | | | tip angle "
                       f"{p['tip_angle_deg']:.3f} / {r['tip_angle_deg']:.3f} | {e['tip_angle']:.1g} |")
            continue
        out.append(f"| {c['name']} | {_pct(e['tip_position_per_arm_length'])} | {1e3 * p['tip_displacement_m']:.3g} / "
                   f"{1e3 * r['tip_displacement_m']:.3g} | {_pct(e['tip_displacement'])} | "
                   f"{p['tip_rotation_deg']:.3g} / {r['tip_rotation_deg']:.3g} | {_pct(e['tip_rotation'])} |")
    out += ["", "| dynamic case | PCC | rod | error |", "| --- | --- | --- | --- |"]
    for c in summary["cases"]:
        e, p, r = c["relative_error"], c["pcc"], c["continuum"]
        if c["kind"] == "mode":
            out.append(f"| {c['name']} | {p['frequency_Hz']:.2f} Hz, shape (q1, q2) ({p['shape_q1_q2'][0]:.2f}, "
                       f"{p['shape_q1_q2'][1]:.2f}) | {r['frequency_Hz']:.2f} Hz, ({r['shape_q1_q2'][0]:.2f}, "
                       f"{r['shape_q1_q2'][1]:.2f}) | frequency {e['frequency']:+.1%}, MAC {e['shape_MAC']:.3f} |")
        elif c["kind"] == "landing":
            out.append(f"| {c['name']} | peak tip displacement {1e3 * p['peak_tip_displacement_m']:.1f} mm, peak "
                       f"bend changes {p['peak_q1_change_rad']:.3f} / {p['peak_q2_change_rad']:.3f} rad | "
                       f"{1e3 * r['peak_tip_displacement_m']:.1f} mm, {r['peak_q1_change_rad']:.3f} / "
                       f"{r['peak_q2_change_rad']:.3f} rad | {_pct(e['peak_tip_displacement_m'])}, "
                       f"{_pct(e['peak_q1_change_rad'])} / {_pct(e['peak_q2_change_rad'])}; RMS tip difference "
                       f"{_pct(e['tip_rms_difference_per_peak_displacement'])} of the peak |")
        elif c["kind"] == "hover":
            out.append(f"| {c['name']} | rotor and tip in the arm's plane, q1 {p['q1_rad']:.4f} rad | rotor "
                       f"{1e3 * r['rotor_out_of_plane_m']:.1f} mm, tip {1e3 * r['tip_out_of_plane_m']:.1f} mm out of "
                       f"it, q1 {r['q1_rad']:.4f} rad | thrust axis {e['thrust_axis_angle_deg']:.2f} deg apart; "
                       f"rotor position {_pct(e['rotor_position_per_L1'])} of L_1, tip "
                       f"{_pct(e['tip_position_per_arm_length'])} of L |")
    out += ["", "| PCC segments per arm | coordinates per arm | worst tip error / arm length | worst tip "
                "displacement error | at the largest tip force compared: tip error / L, displacement error |",
            "| --- | --- | --- | --- | --- |"]
    for label, sp in summary["segments"].items():
        rows = sp["cases"]
        land = [r for r in rows if r["case"].startswith("tip force")][-1]
        out.append(f"| {label} | {sp['coordinates_per_arm']} | "
                   f"{_pct(max(r['tip_position_per_arm_length'] for r in rows))} | "
                   f"{_pct(max(r['tip_displacement'] for r in rows))} | {_pct(land['tip_position_per_arm_length'])}, "
                   f"{_pct(land['tip_displacement'])} |")
    for u in summary["unsettled_cases"]:
        speeds = ", ".join(f"{v['residual_speed_mps']:.2g}" for v in u["continuum"].values())
        out += ["", f"The rod did not settle: {u['name']} (node speeds {speeds} m/s at "
                    f"{', '.join(map(str, u['continuum']))} cells; left out)."]
    return "\n".join(out) + "\n"


def _print(summary):
    for k in ("tip_load", "first_mode"):
        for run in summary["closed_form_checks"][k]["runs"]:
            print(f"{k:<10} {run['n_cells']:>3} cells: relative error {run['relative_error']:.3%}")
    print(f"largest discretisation change {summary['discretisation_change_max']:.3%}")
    ld = summary["landing"]
    print(f"landing: {ld['scenario']} ({ld['status']}), soft arm {ld['soft_arm']}, peak {ld['peak_force_N']:.3g} N "
          f"at {ld['peak_time_s']:.3f} s")
    for c in summary["cases"]:
        e, p, r = c["relative_error"], c["pcc"], c["continuum"]
        if c["kind"] == "mode":
            print(f"{c['name'][:44]:<45} {p['frequency_Hz']:.2f} vs {r['frequency_Hz']:.2f} Hz "
                  f"({e['frequency']:+.1%}), shape MAC {e['shape_MAC']:.3f}")
            continue
        if c["kind"] == "hover":
            print(f"{c['name'][:44]:<45} rod's rotor {1e3 * r['rotor_out_of_plane_m']:.1f} mm and tip "
                  f"{1e3 * r['tip_out_of_plane_m']:.1f} mm out of the arm's plane (PCC: 0); thrust axis "
                  f"{e['thrust_axis_angle_deg']:.2f} deg from PCC's; q1 {p['q1_rad']:.4f} vs {r['q1_rad']:.4f} rad")
            continue
        if c["kind"] == "landing":
            print(f"{c['name'][:44]:<45} peak tip displacement {1e3 * p['peak_tip_displacement_m']:.1f} vs "
                  f"{1e3 * r['peak_tip_displacement_m']:.1f} mm ({e['peak_tip_displacement_m']:.1%}), q1 "
                  f"{e['peak_q1_change_rad']:.1%}, q2 {e['peak_q2_change_rad']:.1%}, RMS tip difference "
                  f"{e['tip_rms_difference_per_peak_displacement']:.1%} of the peak")
            continue
        line = (f"{c['name'][:44]:<45} tip {e['tip_position_per_arm_length']:.3%} of L; "
                f"angle {p['tip_angle_deg']:.2f} vs {r['tip_angle_deg']:.2f} deg")
        if c["gravity_mps2"]:
            line += (f"; displacement {1e3 * p['tip_displacement_m']:.2f} vs {1e3 * r['tip_displacement_m']:.2f} mm "
                     f"({e['tip_displacement']:.1%}), rotation {p['tip_rotation_deg']:.3f} vs "
                     f"{r['tip_rotation_deg']:.3f} deg ({e['tip_rotation']:.1%})")
        print(line)
    for k, v in summary["breakdown"].items():
        at = ("never in the sweep" if v["exceeds_at"] is None else
              "from the smallest load" if v["beyond_from_the_smallest_load"] else f"{v['exceeds_at']:.3g}")
        print(f"{k}: {at} (error {v['error_at_smallest_load']:.1%} at {v['sweep'][0]:.3g}, "
              f"{v['error_at_largest_load']:.1%} at {v['sweep'][1]:.3g}, largest {v['largest_error']:.1%})")
    for label, sp in summary["segments"].items():
        worst = max(sp["cases"], key=lambda r: r["tip_displacement"])
        print(f"{label:<24} worst tip displacement error {worst['tip_displacement']:.1%} ({worst['case'][:30]}), "
              f"worst tip position {max(r['tip_position_per_arm_length'] for r in sp['cases']):.2%} of L")
    for u in summary["unsettled_cases"]:
        speeds = ", ".join(f"{v['residual_speed_mps']:.3g}" for v in u["continuum"].values())
        print(f"{u['name']}: the rod did not settle (residual speeds {speeds} m/s at "
              f"{', '.join(map(str, u['continuum']))} cells): left out of the comparison")
    for f in summary["failures"]:
        print("FAILED:", f)
    print(f"wall {summary['wall_s']:.0f} s")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--elements-per-10cm", type=int, default=10, help="the arm's cells per 0.1 m (default 10)")
    ap.add_argument("--vehicle", help="a vehicle file in place of the jump's own (default: the jump scenario's)")
    ap.add_argument("--jump", default=str(JUMP_SCENARIO), help="the jump scenario whose landing and vehicle are "
                                                               "compared (default: diagrams/jump.yaml)")
    ap.add_argument("--landing-log", help="a jump run's log.npz to take the landing from (default: run the jump "
                                          "here, ~60 s)")
    a = ap.parse_args(argv)
    return run(a.out, a.elements_per_10cm, a.vehicle, a.landing_log, a.jump)


if __name__ == "__main__":
    sys.exit(main())
