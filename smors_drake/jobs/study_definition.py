"""The study file, typed: a base scenario, overrides for all its points, and a design.

A study file names a base scenario, overrides for all its points, and a design:

* ``!Grid``: the full product of axes, each a key (any scenario key, ``vehicle.*`` for the
  vehicle the controller knows, ``true_vehicle.*`` for the simulated one only) and its values;
* ``!MonteCarlo``: N samples of named distributions per key, from a seed (point i's sample
  depends only on the seed and i, so a larger N keeps the first points);
* ``!CmaEs``: an optimisation (``jobs.optimize``).

``load_study`` checks the file (keys, ranges, the design's keys against the base scenario);
``study_points`` makes every point of a grid or Monte Carlo design (a ``jobs.worker.Point``,
its scenario loaded and validated before anything runs), ``make_point`` one point of any
design. Running a study is ``jobs.study``.
"""

import dataclasses
import difflib
import itertools
import math
import os
from pathlib import Path

import numpy as np

from smors_drake.jobs.worker import Point, load_point
from smors_drake.yaml_io import Checker, ParameterError, spec


@dataclasses.dataclass
class Axis:
    """One axis of a grid: a key and its values (numbers) or choices (YAML texts: strings, booleans, lists)."""

    key: str = ""
    values: list[float] = dataclasses.field(default_factory=list)
    choices: list[str] = dataclasses.field(default_factory=list)


@dataclasses.dataclass
class Grid:
    """The full product of the axes (the first axis varies slowest)."""

    axes: list[Axis] = dataclasses.field(default_factory=list)
    # A key of the axes: the report names, for each combination of the other axes, the smallest of its
    # values at which the point is ok (e.g. the smallest rotor tilt at which a jump tracks).
    report_smallest_ok: str = ""


DISTRIBUTIONS = ("uniform", "normal", "loguniform")


@dataclasses.dataclass
class Distribution:
    """How one key is sampled: uniform or loguniform in [lo, hi], or normal (mean, std) clipped to [lo, hi]
    where lo < hi. ``relative``: the sample multiplies the base scenario's value (each element of a list by
    the same factor unless ``per_element``); ``per_element``: each element of a list key sampled apart."""

    key: str = ""
    kind: str = spec("uniform", choices=DISTRIBUTIONS)
    lo: float = 0.0
    hi: float = 0.0
    mean: float = 0.0
    std: float = spec(0.0, lo=0.0)
    relative: bool = False
    per_element: bool = False
    # Keys that get the same sampled value (e.g. the static friction with the dynamic one).
    also_keys: list[str] = dataclasses.field(default_factory=list)


@dataclasses.dataclass
class MonteCarlo:
    """``samples`` points, each key drawn from its distribution (numpy's default_rng([seed, i]))."""

    samples: int = spec(32, lo=1, hi=100000)
    seed: int = spec(0, lo=0, hi=2**31 - 1)
    keys: list[Distribution] = dataclasses.field(default_factory=list)


@dataclasses.dataclass
class Parameter:
    """One design variable of an optimisation, searched within [lo, hi] from x0 (NaN: the base value).

    With ``choices`` (e.g. the two readings of the paper's R_d) the variable is categorical: CMA-ES searches
    its coordinate in [0, 1], split into equal bins, one per choice; lo, hi and x0 are not used."""

    key: str = ""
    lo: float = 0.0
    hi: float = 1.0
    x0: float = math.nan
    choices: list[str] = dataclasses.field(default_factory=list)


@dataclasses.dataclass
class Constraint:
    """A metric's bounds; a point outside them (or not ok) is infeasible."""

    metric: str = ""
    max: float = math.inf
    min: float = -math.inf


@dataclasses.dataclass
class Case:
    """One of the runs every design of an optimisation is evaluated by: its label and its overrides (after the
    study's and the design's), e.g. {label: fig4, overrides: ["reference.gravity_fraction=1.0"]}."""

    label: str = ""
    overrides: list[str] = dataclasses.field(default_factory=list)


@dataclasses.dataclass
class CmaEs:
    """Minimise a metric over parameters with CMA-ES (the ``cma`` package), evaluations on the study's engine."""

    parameters: list[Parameter] = dataclasses.field(default_factory=list)
    objective: str = "propeller_energy_J"  # a metric of the runs, minimised
    constraints: list[Constraint] = dataclasses.field(default_factory=list)  # and status ok, always
    evaluations: int = spec(200, lo=2, hi=100000)
    population: int = spec(8, lo=2, hi=1000)  # points per generation (run in parallel)
    sigma0: float = spec(0.25, lo=1e-4, hi=1.0)  # initial step in the box normalised to [0, 1]
    seed: int = spec(1, lo=1, hi=2**31 - 1)  # cma's seed: the same seed, the same designs
    # Also run the base and the best designs with these overrides and report the objective's ratio
    # (e.g. ["reference.gravity_fraction=0.0"]: energy relative to the same design's pure flight).
    normalize_by: list[str] = dataclasses.field(default_factory=list)
    # Metrics (all minimised) whose Pareto front over the feasible designs the report gives beside the best
    # one, e.g. [paper_fig3_error_ratio, propeller_energy_J, thrust_max_N].
    pareto: list[str] = dataclasses.field(default_factory=list)
    # Evaluate every design by several runs (points/gNNN/pKK/<label>): the design's row holds each run's
    # metrics as <label>.<metric> (the objective, constraints and pareto name them so, e.g.
    # fig4.energy_per_hover_energy) and the first case's also unprefixed; it is ok only when every run is.
    cases: list[Case] = dataclasses.field(default_factory=list)


@dataclasses.dataclass
class StudyConfig:
    """A study file (diagrams/studies/)."""

    name: str = "study"
    description: str = ""
    # Another study file (relative to this one) whose keys are this one's defaults: e.g. its Monte Carlo
    # design run on another base_scenario. Its overrides come first, this file's after them; an
    # optimisation's parameters add to the base's (one with a base parameter's key replaces it).
    base_study: str = ""
    base_scenario: str = ""  # relative to the study file
    overrides: list[str] = dataclasses.field(default_factory=list)  # KEY=VALUE for every point (as --set)
    # > 0: each point's duration is this distance over its reference.forward_speed_mps (whole plant steps)
    forward_distance_m: float = spec(0.0, lo=0.0, hi=1000.0)
    design: Grid | MonteCarlo | CmaEs = dataclasses.field(default_factory=Grid)
    write_replays: bool = False


@dataclasses.dataclass
class Study:
    """A loaded study: its file, config, base scenario path, and the base scenario loaded once."""

    path: Path
    config: StudyConfig
    base: Path
    base_loaded: object

    @property
    def design(self):
        return self.config.design


def yaml_value(value) -> str:
    """A value as the YAML text of a ``KEY=VALUE`` override."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, list | tuple | np.ndarray):
        return "[" + ", ".join(yaml_value(v) for v in value) + "]"
    if isinstance(value, float | np.floating):
        return repr(float(value))
    return str(value)


def base_value(loaded, key: str):
    """The value of a dotted key in a loaded scenario (``vehicle.*`` and ``true_vehicle.*`` from its vehicles)."""
    obj = loaded.scenario
    for prefix, params in (("true_vehicle.", loaded.true_params), ("vehicle.", loaded.params)):
        if key.startswith(prefix):
            key, obj = key[len(prefix):], params
            break
    for name in key.split("."):
        if not hasattr(obj, name):
            raise ParameterError(f"unknown key '{key}'")
        obj = getattr(obj, name)
    return obj


def load_study_config(path: Path, chain: tuple[Path, ...] = ()) -> StudyConfig:
    """The study file on its ``base_study`` (recursively): the base's keys are this file's defaults, its
    base_scenario rebased onto this file's folder, its overrides before this file's; a cycle is refused."""
    from smors_drake.yaml_io import load_text, read_document, untagged_variants

    path = Path(path)
    resolved = path.resolve()
    if resolved in chain:
        raise ParameterError(f"{path}: key 'base_study': the bases form a cycle "
                             f"({' -> '.join(str(p) for p in (*chain, resolved))})")
    text, raw = read_document(path)
    base = raw.get("base_study") if isinstance(raw, dict) else None
    if not base:
        return load_text(text, raw, StudyConfig, str(path))
    base_path = path.parent / str(base)
    if not isinstance(base, str) or not base_path.is_file():
        raise ParameterError(f"{path}: key 'base_study' = {base!r}: no such study file ({base_path})")
    defaults = load_study_config(base_path, (*chain, resolved))
    if defaults.base_scenario:
        defaults.base_scenario = os.path.relpath(base_path.parent / defaults.base_scenario, path.parent)
    untagged = untagged_variants(raw, StudyConfig)
    if untagged:
        raise ParameterError(f"{path}: key '{untagged[0]}' must name its kind (a tag such as "
                             f"!{type(defaults.design).__name__} {{...}}) in a study with a base_study")
    cfg = load_text(text, raw, StudyConfig, str(path), defaults)
    if "overrides" in raw:
        cfg.overrides = [*defaults.overrides, *cfg.overrides]
    given = (raw.get("design") or {}) if isinstance(raw.get("design"), dict) else {}
    if "parameters" in given and isinstance(cfg.design, CmaEs) and isinstance(defaults.design, CmaEs):
        # an optimisation's parameters add to the base's; one with a base parameter's key replaces it
        mine = {par.key: par for par in cfg.design.parameters}
        base_keys = {par.key for par in defaults.design.parameters}
        cfg.design.parameters = ([mine.get(par.key, par) for par in defaults.design.parameters]
                                 + [par for par in cfg.design.parameters if par.key not in base_keys])
    cfg.base_study = ""
    return cfg


def fixed_keys(cfg: StudyConfig) -> list[str]:
    """The keys whose value the design sets whatever the overrides say: a grid's axes, a Monte Carlo's
    absolute (not relative) keys, its seed, and the duration when the study sets the forward distance. (An
    optimisation's parameters start from their base values, so an override there sets the start.)"""
    d = cfg.design
    keys = []
    if isinstance(d, Grid):
        keys += [a.key for a in d.axes]
    elif isinstance(d, MonteCarlo):
        keys += [k for dist in d.keys if not dist.relative for k in [dist.key, *dist.also_keys]]
        keys.append("random_seed")
    if cfg.forward_distance_m > 0:
        keys.append("duration_s")
    return keys


def _refuse_overrides_the_design_sets(path: Path, cfg: StudyConfig, command_line) -> None:
    """An override that the design would override again has no effect: refuse it, naming who sets the key."""
    from smors_drake.jobs.worker import clashing_overrides

    design = type(cfg.design).__name__
    checks = [("--set", command_line, fixed_keys(cfg)), ("overrides", cfg.overrides, fixed_keys(cfg))]
    if isinstance(cfg.design, CmaEs):  # a case's overrides come before the design's values
        params = [par.key for par in cfg.design.parameters]
        checks += [(f"design.cases[{k}].overrides", case.overrides, params) for k, case in enumerate(cfg.design.cases)]
    for where, items, keys in checks:
        for item, key in clashing_overrides(items, keys):
            who = ("the study's forward_distance_m sets it" if key == "duration_s" else
                   f"the study's {design} design sets it for every point")
            raise ParameterError(f"{path}: {where} {item}: has no effect: {who} ({key}); remove it, or change the "
                                 "design")


def load_study(path, overrides=()) -> Study:
    """The study file, checked: its keys and ranges, its base scenario with the study's overrides
    (``overrides``: KEY=VALUE after the file's own, the command line's ``--set``)."""
    from smors_drake.scenario import load_scenario
    from smors_drake.yaml_io import check_schema

    path = Path(path)
    cfg = load_study_config(path)
    _refuse_overrides_the_design_sets(path, cfg, overrides)
    cfg.overrides = [*cfg.overrides, *overrides]
    c = Checker(str(path))
    check_schema(c, cfg)
    base = path.parent / cfg.base_scenario
    c.require(bool(cfg.base_scenario) and base.is_file(), "base_scenario", cfg.base_scenario,
              f"an existing scenario file (relative to {path.parent})")
    c.require(bool(cfg.name) and cfg.name.replace("_", "").replace("-", "").isalnum(), "name", cfg.name,
              "letters, digits, '_' and '-'")
    d = cfg.design
    if isinstance(d, Grid):
        c.require(bool(d.axes), "design.axes", d.axes, "at least one axis")
        for k, axis in enumerate(d.axes):
            c.require(bool(axis.key), f"design.axes[{k}].key", axis.key, "a dotted scenario or vehicle key")
            c.require(bool(axis.values) != bool(axis.choices), f"design.axes[{k}]", axis.key,
                      "values (numbers) or choices (YAML texts), one of them")
        c.require(len({a.key for a in d.axes}) == len(d.axes), "design.axes", [a.key for a in d.axes],
                  "distinct keys")
        c.require(not d.report_smallest_ok or d.report_smallest_ok in {a.key for a in d.axes if a.values},
                  "design.report_smallest_ok", d.report_smallest_ok, "empty or the key of a numeric axis")
    elif isinstance(d, MonteCarlo):
        c.require(bool(d.keys), "design.keys", d.keys, "at least one sampled key")
        for k, dist in enumerate(d.keys):
            where = f"design.keys[{k}]"
            c.require(bool(dist.key), f"{where}.key", dist.key, "a dotted scenario or vehicle key")
            if dist.kind in ("uniform", "loguniform"):
                c.require(math.isfinite(dist.lo) and math.isfinite(dist.hi) and dist.lo < dist.hi,
                          f"{where}.hi", dist.hi, f"> lo = {dist.lo} (finite)")
            if dist.kind == "loguniform":
                c.require(dist.lo > 0, f"{where}.lo", dist.lo, "> 0 for a loguniform distribution")
            if dist.kind == "normal":
                c.require(dist.std > 0, f"{where}.std", dist.std, "> 0 for a normal distribution")
    else:
        c.require(bool(d.parameters), "design.parameters", d.parameters, "at least one parameter")
        for k, par in enumerate(d.parameters):
            c.require(bool(par.key), f"design.parameters[{k}].key", par.key, "a dotted scenario or vehicle key")
            if par.choices:
                c.require(len(set(par.choices)) == len(par.choices) >= 2, f"design.parameters[{k}].choices",
                          par.choices, "at least two different values")
                continue
            c.require(math.isfinite(par.lo) and math.isfinite(par.hi) and par.lo < par.hi,
                      f"design.parameters[{k}].hi", par.hi, f"> lo = {par.lo} (finite)")
            c.require(math.isnan(par.x0) or par.lo <= par.x0 <= par.hi, f"design.parameters[{k}].x0", par.x0,
                      f"within [{par.lo}, {par.hi}] (or absent: the base value)")
        c.require(bool(d.objective), "design.objective", d.objective, "a metric name, e.g. propeller_energy_J")
        labels = [case.label for case in d.cases]
        for k, label in enumerate(labels):
            c.require(bool(label) and label.replace("_", "").isalnum() and labels.count(label) == 1,
                      f"design.cases[{k}].label", label, "letters, digits and '_', different for every case")
        _check_metric_names(c, d)
    c.raise_if_any()
    try:
        loaded = load_scenario(base, overrides=cfg.overrides)
    except ParameterError as e:
        raise ParameterError(f"{path}: base_scenario with the study's overrides: {e}") from None
    study = Study(path, cfg, base, loaded)
    keys = design_keys(study)
    for key in keys:
        try:
            base_value(loaded, key)
        except ParameterError as e:
            raise ParameterError(f"{path}: design key '{key}': {e} in {base}") from None
    return study


def _check_metric_names(c, d: CmaEs) -> None:
    """The objective, the constraints and the Pareto metrics must be numbers a run writes (the catalogue of
    reports/catalog.py; a plugin adds its own metrics to ``METRICS`` there): a misspelt one would otherwise
    score every design alike and nothing would be optimised."""
    from smors_drake.reports.catalog import METRICS

    labels = {case.label for case in d.cases}
    known = sorted(METRICS)
    hint = "a scalar metric of a run, e.g. propeller_energy_J, peak_position_error_m (reports/catalog.py lists them)"
    wanted = [("design.objective", d.objective)]
    wanted += [(f"design.constraints[{k}].metric", con.metric) for k, con in enumerate(d.constraints)]
    wanted += [(f"design.pareto[{k}]", name) for k, name in enumerate(d.pareto)]
    for where, given in wanted:
        prefix, _, rest = given.partition(".")
        name = rest if rest and prefix in labels else given  # a case's metric: <label>.<metric>
        if name and name not in known:
            close = difflib.get_close_matches(name, known, n=3)
            c.require(False, where, given, hint + (f"; did you mean {', '.join(close)}?" if close else ""))


def design_keys(study: Study) -> list[str]:
    """The keys the design varies, in the file's order."""
    d = study.design
    if isinstance(d, Grid):
        return [a.key for a in d.axes]
    if isinstance(d, MonteCarlo):
        return list(dict.fromkeys(k for dist in d.keys for k in [dist.key, *dist.also_keys]))
    return [p.key for p in d.parameters]


def grid_assignments(grid: Grid) -> list[dict]:
    """Every point of a grid: key -> value (a number or a YAML text)."""
    axes = [[(a.key, v) for v in (a.values or a.choices)] for a in grid.axes]
    return [dict(combo) for combo in itertools.product(*axes)]


def _draw(rng, dist: Distribution, n: int | None) -> float | np.ndarray:
    size = n
    if dist.kind == "uniform":
        x = rng.uniform(dist.lo, dist.hi, size)
    elif dist.kind == "loguniform":
        x = np.exp(rng.uniform(math.log(dist.lo), math.log(dist.hi), size))
    else:
        x = rng.normal(dist.mean, dist.std, size)
        if dist.lo < dist.hi:
            x = np.clip(x, dist.lo, dist.hi)
    return x


def monte_carlo_assignments(mc: MonteCarlo, loaded) -> list[dict]:
    """Point i's values: drawn with numpy's default_rng([seed, i]), key by key in the file's order."""
    out = []
    for i in range(mc.samples):
        rng = np.random.default_rng([mc.seed, i])
        point = {}
        for dist in mc.keys:
            base = base_value(loaded, dist.key)
            is_list = isinstance(base, list)
            n = len(base) if is_list and dist.per_element else None
            x = _draw(rng, dist, n)
            if dist.relative:
                value = [float(b * (x[k] if n else x)) for k, b in enumerate(base)] if is_list else float(base * x)
            else:
                value = [float(v) for v in x] if n else ([float(x)] * len(base) if is_list else float(x))
            point[dist.key] = value
            for other in dist.also_keys:
                point[other] = value
        out.append(point)
    return out


def point_overrides(study: Study, assignment: dict, index: int, extra=()) -> list[str]:
    """The overrides of one point: the study's, ``extra`` (a case's, a normalisation's), then its assignment,
    its seed and its duration."""
    overrides = [*study.config.overrides, *extra]
    overrides += [f"{k}={v if isinstance(v, str) else yaml_value(v)}" for k, v in assignment.items()]
    if isinstance(study.design, MonteCarlo):
        overrides.append(f"random_seed={study.design.seed * 100003 % (2**31 - 1) + index}")
    return overrides


def _duration_override(study: Study, overrides: list[str], name: str) -> list[str]:
    """With forward_distance_m: the point's duration over that distance at its forward speed."""
    from smors_drake.scenario import load_scenario

    if study.config.forward_distance_m <= 0:
        return []
    loaded = load_scenario(study.base, overrides=overrides)
    speed = getattr(loaded.scenario.reference, "forward_speed_mps", None)
    if not speed or speed <= 0:
        raise ParameterError(f"{study.path}: point {name}: forward_distance_m needs a reference with "
                             "forward_speed_mps > 0")
    h = loaded.time_step_s
    return [f"duration_s={max(1, round(study.config.forward_distance_m / speed / h)) * h!r}"]


def make_point(study: Study, name: str, assignment: dict, index: int, extra=()) -> Point:
    """One point, its scenario loaded and validated (errors name the study file and the point); ``extra``:
    overrides after the study's, before the assignment (``point_overrides``)."""
    overrides = point_overrides(study, assignment, index, extra)
    try:
        overrides += _duration_override(study, overrides, name)
        point = Point(name, str(study.base), overrides, study.config.write_replays,
                      weight=float(overrides and len(overrides)))
        loaded = load_point(point)
    except ParameterError as e:
        shown = ", ".join(f"{k} = {v}" for k, v in assignment.items())
        raise ParameterError(f"{study.path}: point {name} ({shown}): {e}") from None
    point.weight = loaded.scenario.duration_s / loaded.time_step_s
    point.assignment = assignment
    return point


def study_points(study: Study) -> list[Point]:
    """Every point of a grid or Monte Carlo study, each scenario validated before anything runs."""
    d = study.design
    if isinstance(d, Grid):
        assignments = grid_assignments(d)
    elif isinstance(d, MonteCarlo):
        assignments = monte_carlo_assignments(d, study.base_loaded)
    else:
        raise ParameterError(f"{study.path}: an optimisation's points are made generation by generation")
    width = max(4, len(str(len(assignments) - 1)))
    return [make_point(study, f"p{i:0{width}d}", a, i) for i, a in enumerate(assignments)]
