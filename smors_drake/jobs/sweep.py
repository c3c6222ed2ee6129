"""Energy of jumping versus flying: the paper's Fig. 4 as a resumable, parallel sweep.

Each gait (a jump scenario) runs at every gravity fraction gamma of the bouncing ball, over
the same forward distance, in its own run directory (``DIR/points/<gait>/gamma_0.300``).
Every point is judged (``ok``, ``lost_tracking``, ``ground_strike``, ``diverged``; the
sweep file's ``limits`` apply to all its points) and ``energy.csv`` holds, per point, its
status, tracking peaks, distance travelled, the vertical impulse split and the energy
under three measures, each normalised by the same gait's pure forward flight (gamma = 0).
Running and resuming the points is ``jobs.points``; ``energy.csv`` is a ``table_io`` table.
"""

import dataclasses
from pathlib import Path

from smors_drake.evaluation.series import RunLimits
from smors_drake.jobs.points import finished_pairs, run_points
from smors_drake.jobs.worker import Point, clashing_overrides, point_dir
from smors_drake.paper import ENERGY_NORMALIZED_AT_FULL_GRAVITY
from smors_drake.table_io import read_table, write_table
from smors_drake.yaml_io import Checker, ParameterError, load_typed


@dataclasses.dataclass
class Gait:
    """One curve of the sweep: a jump scenario (with a !BouncingBall reference)."""

    label: str = ""  # its name in the CSV, the figures and points/<label>/ (default: the file's stem)
    base_scenario: str = ""  # relative to the sweep file


@dataclasses.dataclass
class EnergySweepConfig:
    """An energy sweep over the gravity fraction of the jumps' references."""

    name: str = "energy_sweep"
    base_scenario: str = "jump.yaml"  # the one gait, relative to this file (when ``gaits`` is empty)
    gaits: list[Gait] = dataclasses.field(default_factory=list)  # several gaits on one figure
    gravity_fractions: list[float] = dataclasses.field(default_factory=lambda: [k / 10 for k in range(11)])
    forward_distance_m: float = 10.0  # the same for every point: duration = distance / forward speed
    # How every point is judged (lost_tracking, ground_strike); absent = each base scenario's own.
    limits: RunLimits | None = None
    write_replays: bool = False  # Meshcat replays per point (2.5 MB each)
    # Scenario or vehicle overrides for every point, KEY=VALUE as --set (e.g. "plant.kind=!MultibodyChain {}")
    overrides: list[str] = dataclasses.field(default_factory=list)


def load_sweep(path, overrides=()) -> tuple[EnergySweepConfig, list[tuple[str, Path]]]:
    """(config, [(gait label, base scenario path)]) of a sweep file, checked; errors name file and key.
    ``overrides``: KEY=VALUE for every point after the file's own (the command line's ``--set``)."""
    path = Path(path)
    cfg = load_typed(path, EnergySweepConfig)
    fixed = ["reference.gravity_fraction", "duration_s", "name"] + (["limits"] if cfg.limits is not None else [])
    for where, items in (("--set", overrides), ("overrides", cfg.overrides)):
        for item, key in clashing_overrides(items, fixed):
            who = "the sweep's limits set it" if key == "limits" else (
                "the sweep sets it for every point (its gravity_fractions, forward_distance_m and point names)")
            raise ParameterError(f"{path}: {where} {item}: has no effect: {who} ({key}); remove it, or change the "
                                 "sweep file")
    cfg.overrides = [*cfg.overrides, *overrides]
    c = Checker(str(path))
    fractions = cfg.gravity_fractions
    c.require(bool(fractions) and all(isinstance(g, float) and 0.0 <= g <= 1.0 for g in fractions),
              "gravity_fractions", fractions, "a non-empty list of values in [0, 1]")
    c.require(0.0 in fractions, "gravity_fractions", fractions, "a list that contains 0.0 (the energies are "
              "normalised to pure forward flight)")
    c.require(len(set(fractions)) == len(fractions), "gravity_fractions", fractions, "distinct values")
    c.number("forward_distance_m", cfg.forward_distance_m, 0.0, 100.0, lo_open=True, allowed="0 < d <= 100 m")
    if cfg.limits is not None:
        c.positive("limits.max_position_error_m", cfg.limits.max_position_error_m)
        c.positive("limits.max_attitude_error_deg", cfg.limits.max_attitude_error_deg)
    gaits = cfg.gaits or [Gait(base_scenario=cfg.base_scenario)]
    out = []
    for k, gait in enumerate(gaits):
        key = f"gaits[{k}].base_scenario" if cfg.gaits else "base_scenario"
        base = path.parent / gait.base_scenario
        if c.require(bool(gait.base_scenario) and base.is_file(), key, gait.base_scenario,
                     f"an existing scenario file (relative to {path.parent})"):
            label = gait.label or Path(gait.base_scenario).stem
            c.require(label.replace("_", "").replace("-", "").isalnum(), f"gaits[{k}].label", label,
                      "letters, digits, '_' and '-'")
            out.append((label, base))
    c.require(len({label for label, _ in out}) == len(out), "gaits", [g for g, _ in out], "distinct labels")
    c.raise_if_any()
    return cfg, out


def gamma_key(gamma: float) -> str:
    """The run directory name of a point at gravity fraction ``gamma``."""
    return f"gamma_{gamma:.3f}"


def sweep_points(cfg: EnergySweepConfig, gaits: list[tuple[str, Path]]) -> list[Point]:
    """The sweep's points: every gait at every gravity fraction, over the same distance."""
    from smors_drake.scenario import load_scenario

    points = []
    for label, base in gaits:
        loaded = load_scenario(base, overrides=cfg.overrides)
        ball = loaded.scenario.reference
        if not hasattr(ball, "gravity_fraction"):
            raise ParameterError(f"{base}: key 'reference': the energy sweep needs a !BouncingBall reference")
        if ball.forward_speed_mps <= 0:
            raise ParameterError(f"{base}: key 'reference.forward_speed_mps' = {ball.forward_speed_mps}: the energy "
                                 "sweep needs > 0 m/s (the points cover the same distance)")
        h = loaded.time_step_s
        duration = max(1, round(cfg.forward_distance_m / ball.forward_speed_mps / h)) * h  # whole plant steps
        for g in sorted(cfg.gravity_fractions):
            overrides = list(cfg.overrides) + [f"reference.gravity_fraction={g!r}", f"duration_s={duration!r}",
                                               f"name={loaded.scenario.name}_{gamma_key(g)}"]
            if cfg.limits is not None:
                lim = cfg.limits
                overrides.append(f"limits={{max_position_error_m: {lim.max_position_error_m!r}, "
                                 f"max_attitude_error_deg: {lim.max_attitude_error_deg!r}, "
                                 f"ground_strike: {str(lim.ground_strike).lower()}, stop: {str(lim.stop).lower()}}}")
            points.append(Point(f"{label}/{gamma_key(g)}", str(base), overrides, cfg.write_replays, weight=g))
    return points


CSV_FIELDS = (
    "gait", "gravity_fraction", "status", "energy_J", "energy_normalized", "electrical_energy_J",
    "electrical_energy_normalized", "thrust_impulse_Ns", "thrust_impulse_normalized", "duration_s",
    "distance_travelled_m", "peak_position_error_m", "peak_attitude_error_deg", "peak_position_error_m_contact",
    "peak_attitude_error_deg_contact", "ground_impulse_share", "rotor_impulse_flight_share",
    "rotor_impulse_contact_share", "hub_clearance_min_m", "rotor_clearance_min_m", "commands_at_limits_fraction",
    "n_contacts", "failure_time_s", "error",
)
_FROM_METRICS = {"energy_J": "propeller_energy_J", "duration_s": "sim_time_s"}
_MEASURES = (("energy_J", "energy_normalized"), ("electrical_energy_J", "electrical_energy_normalized"),
             ("thrust_impulse_Ns", "thrust_impulse_normalized"))


def energy_rows(points: list[Point], rows: list[dict]) -> list[dict]:
    """One CSV row per finished point (values as numbers, '' where a point has none)."""
    out = []
    for p, r in finished_pairs(points, rows):
        gait, key = p.name.split("/")
        row = {"gait": gait, "gravity_fraction": float(key.split("_")[1]), "status": r.get("status", "failed"),
               "error": r.get("error", "")}
        for field in CSV_FIELDS:
            if field in row:
                continue
            value = r.get(_FROM_METRICS.get(field, field))
            if field == "n_contacts":
                value = len(r["contact_intervals_s"]) if "contact_intervals_s" in r else None
            row[field] = value
        out.append(row)
    for gait in {r["gait"] for r in out}:
        ref = next((r for r in out if r["gait"] == gait and r["gravity_fraction"] == 0.0 and r["status"] == "ok"), None)
        for r in out:
            if r["gait"] != gait:
                continue
            for value, normalised in _MEASURES:  # a point that is not ok (stopped early) has no comparable energy
                r[normalised] = (r[value] / ref[value] if ref is not None and r["status"] == "ok"
                                 and isinstance(r.get(value), float) else None)
    return out  # in the points' order: gait by gait, gamma ascending


def write_energy_csv(out: Path, rows: list[dict]) -> Path:
    """``energy.csv`` (``table_io``): one row per point; every number but the count of contacts as a float."""
    def number(k, v):
        return float(v) if isinstance(v, int) and not isinstance(v, bool) and k != "n_contacts" else v

    return write_table(Path(out) / "energy.csv", CSV_FIELDS, [{k: number(k, r.get(k)) for k in CSV_FIELDS}
                                                             for r in rows])


def _as_float(value) -> float | None:
    try:
        return float(value)
    except (TypeError, ValueError):
        return None


def gait_summary(rows: list[dict], gait: str) -> dict:
    """Per gait: points ok, the normalised energy at gamma = 1, its largest rise between points, min."""
    mine = [r for r in rows if r["gait"] == gait]
    ok = [r for r in mine if r["status"] == "ok"]
    energies = [(_as_float(r["gravity_fraction"]), _as_float(r["energy_normalized"])) for r in ok]
    energies = sorted((g, e) for g, e in energies if e is not None)
    at1 = next((e for g, e in energies if g == 1.0), None)
    rises = [b - a for (_, a), (_, b) in zip(energies, energies[1:], strict=False)]
    return {"points": len(mine), "points_ok": len(ok),
            "statuses": {s: sum(1 for r in mine if r["status"] == s) for s in sorted({r["status"] for r in mine})},
            "energy_normalized_at_gamma1": at1,
            "energy_normalized_min": min((e for _, e in energies), default=None),
            "energy_largest_rise": max(rises, default=None),
            "peak_position_error_m_max": max((_as_float(r["peak_position_error_m"]) for r in ok), default=None),
            "peak_attitude_error_deg_max": max((_as_float(r["peak_attitude_error_deg"]) for r in ok), default=None)}


def sweep_metrics(cfg: EnergySweepConfig, gaits, rows: list[dict], interrupted: bool) -> dict:
    """metrics.json of a sweep: its points, statuses and, per gait, the summary of its curve."""
    complete = len(rows) == len(gaits) * len(cfg.gravity_fractions)
    failed = [r for r in rows if r["status"] == "failed"]
    return {
        "job": "sweep", "sweep": cfg.name, "scenario": cfg.name,
        "status": "interrupted" if interrupted else ("ok" if complete and not failed else "incomplete"),
        "error": "; ".join(f"{r['gait']} gamma {r['gravity_fraction']}: {r['error']}" for r in failed),
        "points": len(gaits) * len(cfg.gravity_fractions), "points_finished": len(rows),
        "gaits": {label: gait_summary(rows, label) for label, _ in gaits},
        "gait_scenarios": {label: str(base) for label, base in gaits},
        "paper_energy_normalized_at_gamma1": ENERGY_NORMALIZED_AT_FULL_GRAVITY,
    }


def run_energy_sweep(sweep_file, out, workers: int | None = None, progress=None,
                     recompute_changed: bool = False, engine=None, overrides=()) -> tuple[list[dict], bool]:
    """Run (or resume) the sweep (on ``engine``, default a pool of ``workers``; ``overrides`` after the
    file's); returns (its CSV rows, interrupted). Writes sweep.yaml and energy.csv into ``out``, and a run
    directory per point (``write_sweep_outputs`` adds the figures and the report of ``smors sweep energy``).

    Example::

        from smors_drake import run_energy_sweep

        # the paper's Fig. 4: 11 points of 4 s each (analysis/tutorial.ipynb runs a 3-point one)
        rows, interrupted = run_energy_sweep("diagrams/studies/energy_sweep.yaml", "runs/sweep", workers=2)
        print([(r["gravity_fraction"], r["energy_normalized"]) for r in rows])
    """
    from smors_drake.jobs.rundir import definition_copy

    cfg, gaits = load_sweep(sweep_file, overrides)
    points = sweep_points(cfg, gaits)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "sweep.yaml").write_text(definition_copy(sweep_file, overrides))
    rows, interrupted = run_points(points, out, workers, progress, recompute_changed, engine=engine)
    table = energy_rows(points, rows)
    write_energy_csv(out, table)
    return table, interrupted


def point_reports(out: Path, cfg, gaits) -> dict:
    """(gait, gamma) -> relative path of each finished point's report."""
    links = {}
    for p in sweep_points(cfg, gaits):
        report = point_dir(out, p) / "report.html"
        if report.exists():
            gait, key = p.name.split("/")
            links[(gait, float(key.split("_")[1]))] = str(report.relative_to(out))
    return links


def write_sweep_outputs(out: Path, sweep_file, interrupted: bool = False, overrides=()) -> dict:
    """energy.png, impulse.png, metrics.json and report.html of a finished (or partial) sweep (``overrides``:
    the command line's, as ``run_energy_sweep`` got them)."""
    from smors_drake.jobs.rundir import write_metrics
    from smors_drake.plots.sweep import energy_figure, impulse_figure
    from smors_drake.reports.html import write_figure_list
    from smors_drake.reports.sweep import write_sweep_report

    out = Path(out)
    cfg, gaits = load_sweep(sweep_file, overrides)
    rows = read_table(out / "energy.csv")
    labels = [label for label, _ in gaits]
    energy_figure(rows, out / "energy.png", labels)
    impulse_figure(rows, out / "impulse.png", labels)
    write_figure_list(out, [
        (out / "energy.png", "Rotor energy of each point over the same forward distance, normalised by the same "
                             "gait's pure forward flight (gravity fraction 0): momentum theory (the headline), "
                             "electrical (DC motor) and thrust impulse. Points that are not ok (lost tracking, "
                             "ground strike) stopped where they failed: they are marked on a strip at the top and "
                             "never join the curves. The star is the paper's 70%."),
        (out / "impulse.png", "Vertical impulse over each run as a share of the weight's impulse M g T: rotors in "
                              "flight, rotors in contact, ground. An ideal bouncing ball's ground share is its "
                              "gravity fraction; a gait that lets the legs carry the landing gets close to it."),
    ])
    metrics = sweep_metrics(cfg, gaits, rows, interrupted)
    metrics.update(authority_metrics(gaits, cfg.overrides))
    write_metrics(out, metrics)
    write_sweep_report(out)
    return metrics


def authority_metrics(gaits, overrides=()) -> dict:
    """Per gait: its reference attitude and contact law, and the forward-acceleration authority of its
    vehicle at the paper's velocity-aligned landing pitch for its ball and for the same ball at full
    gravity (``evaluation.actuation.landing_pitch_authority``), for the report's explanation; and the
    vehicle's summary. ``overrides``: the sweep file's, as its points get them (a vehicle override
    changes what the report says)."""
    import copy

    from smors_drake.evaluation.actuation import landing_pitch_authority
    from smors_drake.scenario import load_scenario

    out, vehicle = {}, None
    for label, base in gaits:
        loaded = load_scenario(base, overrides=list(overrides))
        vehicle = vehicle or loaded.params.summary()  # the first gait's vehicle
        full = copy.deepcopy(loaded)
        full.scenario.reference.gravity_fraction = 1.0
        law = getattr(loaded.scenario.controller, "contact_law", None)
        out[label] = {"attitude": loaded.scenario.reference.attitude,
                      "contact_law": bool(law is not None and law.enabled),
                      "at_scenario_gravity": landing_pitch_authority(loaded),
                      "at_full_gravity": landing_pitch_authority(full)}
    return {"authority": out, "vehicle": vehicle}
