"""Design optimisation: CMA-ES (the ``cma`` package) over scenario and vehicle keys, on a study's engine.

The parameters are searched in the box [lo, hi] normalised to [0, 1]^n, from x0 with step
``sigma0``; each generation's ``population`` designs run in parallel as points
(``points/gNNN/pKK``). A design is feasible when its run ends ``ok`` and every constraint on
its metrics holds; an infeasible one scores above every feasible one, less so the closer it
came, and among equally infeasible ones by its objective (rank-based CMA needs only the order).
The first point is the base design (x0), so the report compares the best design with it. With a
fixed ``seed`` a rerun asks for the same designs; a resumed run replays the finished generations
from their points' results. A parameter with ``choices`` is categorical (its coordinate's bins);
``pareto`` names metrics whose front over the feasible designs is reported beside the best one.

``normalize_by`` (overrides such as ``reference.gravity_fraction=0.0``) also runs the base and
the best designs under those overrides and reports the objective's ratio (the paper's Fig. 4
normalisation: the same design in pure forward flight).
"""

import math
import time

import numpy as np

from smors_drake.jobs.engines import ProcessPoolEngine
from smors_drake.jobs.points import finished_pairs, run_points
from smors_drake.jobs.study_definition import base_value, make_point
from smors_drake.jobs.worker import Point
from smors_drake.yaml_io import ParameterError

INFEASIBLE = 1e9  # added to the score of an infeasible design (above any feasible objective)


def penalized(row: dict, design) -> tuple[float, bool, float]:
    """(score, feasible, total constraint violation) of one evaluated design."""
    if row.get("status") != "ok":
        done = row.get("sim_time_s") or 0.0
        total = row.get("duration_s") or 0.0
        # a run that failed later is nearer: 1 + the fraction of its duration it did not reach
        violation = 1.0 + (1.0 - done / total if total else 1.0)
        return INFEASIBLE * (1.0 + violation), False, violation
    violation = 0.0
    for c in design.constraints:
        value = row.get(c.metric)
        if not isinstance(value, int | float) or not math.isfinite(value):
            violation += 1.0
            continue
        scale = max(abs(c.max) if math.isfinite(c.max) else 0.0, abs(c.min) if math.isfinite(c.min) else 0.0, 1e-9)
        violation += max(0.0, value - c.max) / scale + max(0.0, c.min - value) / scale
    objective = row.get(design.objective)
    if not isinstance(objective, int | float) or not math.isfinite(objective):
        return INFEASIBLE * 3.0, False, violation + 1.0
    if violation > 0:
        # ranked by the violation, then by the objective: designs that miss a constraint by the same amount
        # (e.g. a fraction that is 0 for a whole family of designs) still tell the search which tracks better
        return INFEASIBLE * (1.0 + violation) + min(max(float(objective), 0.0), 0.1 * INFEASIBLE), False, violation
    return float(objective), True, 0.0


def _base_scalar(study, p) -> float:
    """A parameter's base value; for a list key (e.g. the gains' three axes) their mean; for a categorical
    one the centre of its base choice's bin."""
    value = base_value(study.base_loaded, p.key)
    if p.choices:
        if str(value) not in p.choices:
            raise ParameterError(f"{study.path}: design parameter {p.key}: its base value {value!r} is not one of "
                                 f"its choices {p.choices}")
        return (p.choices.index(str(value)) + 0.5) / len(p.choices)
    return float(np.mean(value)) if isinstance(value, list) else float(value)


def choice_of(p, x: float) -> str:
    """The choice whose bin of [0, 1] holds x (equal bins, in the file's order)."""
    n = len(p.choices)
    return p.choices[min(max(int(math.floor(float(x) * n)), 0), n - 1)]


def assignment_of(study, x) -> dict:
    """key -> value of a design vector x; a list key gets x in every element (one value for all axes); a
    categorical key its choice."""
    out = {}
    for p, v in zip(study.design.parameters, x, strict=True):
        if p.choices:
            out[p.key] = choice_of(p, v)
            continue
        base = base_value(study.base_loaded, p.key)
        out[p.key] = [float(v)] * len(base) if isinstance(base, list) else float(v)
    return out


def _bounds(study):
    d = study.design
    lo = np.array([0.0 if p.choices else p.lo for p in d.parameters])
    hi = np.array([1.0 if p.choices else p.hi for p in d.parameters])
    x0 = np.array([p.x0 if not (math.isnan(p.x0) or p.choices) else _base_scalar(study, p) for p in d.parameters])
    for p, v in zip(d.parameters, x0, strict=True):
        if not p.choices and not p.lo <= v <= p.hi:
            raise ParameterError(f"{study.path}: design parameter {p.key}: its base value {v} is outside "
                                 f"[{p.lo}, {p.hi}]; give x0 or widen the bounds")
    return lo, hi, x0


def check_optimization(study) -> None:
    """Every parameter at both ends of its box (the others at x0) is a valid scenario: the ranges are
    checked before anything runs."""
    lo, hi, x0 = _bounds(study)
    names = [p.key for p in study.design.parameters]
    for k, key in enumerate(names):
        choices = study.design.parameters[k].choices
        ends = [(j + 0.5) / len(choices) for j in range(len(choices))] if choices else (lo[k], hi[k])
        for end in ends:
            x = x0.copy()
            x[k] = end
            try:
                make_point(study, "check", assignment_of(study, x), 0)
            except ParameterError as e:
                shown = repr(choice_of(study.design.parameters[k], end)) if choices else end
                raise ParameterError(f"{study.path}: design parameter {key} = {shown} (the end of its range, or "
                                     f"one of its choices) is refused: {e}") from None


def _case_points(study, name, assignment, index) -> list:
    """The points that evaluate one design: one per case (``name/<label>``, the case's overrides after the
    study's), or the design's own point when the study has no cases."""
    cases = study.design.cases
    if not cases:
        return [make_point(study, name, assignment, index)]
    return [make_point(study, f"{name}/{case.label}", assignment, index, case.overrides) for case in cases]


def merged_row(study, name: str, case_rows: list[dict]) -> dict:
    """One design's row from its cases' rows: every scalar as <label>.<key>, the first case's also unprefixed;
    the status is ok when every case is, else the first case's that is not (with its error); sim_time_s and
    duration_s are the sums (how far the design got)."""
    out = {}
    for case, row in zip(study.design.cases, case_rows, strict=True):
        out.update({f"{case.label}.{k}": v for k, v in row.items() if isinstance(v, int | float | str) and k != "name"})
    out.update({k: v for k, v in case_rows[0].items() if isinstance(v, int | float | str)})
    bad = next(((c, r) for c, r in zip(study.design.cases, case_rows, strict=True) if r.get("status") != "ok"), None)
    out["status"] = "ok" if bad is None else bad[1].get("status", "failed")
    out["error"] = "" if bad is None else f"{bad[0].label}: {bad[1].get('error', '')}"
    out["sim_time_s"] = sum(r.get("sim_time_s") or 0.0 for r in case_rows)
    out["duration_s"] = sum(r.get("duration_s") or 0.0 for r in case_rows)
    out["name"] = name
    out["report_dir"] = f"points/{name}/{study.design.cases[0].label}"
    return out


def _design_points(study, name, assignment, index):
    """(the design's point, the points that evaluate it) or (None, a refusal row)."""
    try:
        runs = _case_points(study, name, assignment, index)
    except ParameterError as e:
        return None, {"name": name, "status": "refused", "error": str(e).splitlines()[0]}
    if not study.design.cases:
        return runs[0], runs
    design = Point(name, str(study.base), runs[0].overrides)
    design.assignment = assignment
    return design, runs


def _run_designs(study, designs: list, out, progress, recompute_changed, engine):
    """Run the points of ``designs`` [(design point, its runs)]; returns (a row per finished design, interrupted)."""
    runs = [p for _, ps in designs for p in ps]
    done, interrupted = run_points(runs, out, progress=progress, recompute_changed=recompute_changed, engine=engine)
    if not study.design.cases:
        return done, interrupted
    by_name = {r["name"]: r for r in done}
    rows = []
    for design, ps in designs:
        if all(p.name in by_name for p in ps):
            rows.append(merged_row(study, design.name, [by_name[p.name] for p in ps]))
    return rows, interrupted


def run_optimization(study, out, engine=None, progress=None, recompute_changed: bool = False):
    """Run (or resume) a CMA-ES study; returns (points, rows, interrupted, extra metrics)."""
    try:
        import cma
    except ImportError:
        raise ParameterError("an optimisation study needs the cma package: pip install -e '.[study]'") from None
    d = study.design
    engine = engine or ProcessPoolEngine()
    lo, hi, x0 = _bounds(study)
    span = hi - lo
    es = cma.CMAEvolutionStrategy(list((x0 - lo) / span), d.sigma0,
                                  {"bounds": [0.0, 1.0], "popsize": d.population, "seed": d.seed, "verbose": -9,
                                   "maxfevals": d.evaluations, "tolfun": 0.0, "tolx": 1e-6})
    points, rows, history = [], [], []
    interrupted = False
    start = time.perf_counter()
    base_point, base_runs = _design_points(study, "base", assignment_of(study, x0), 0)
    if base_point is None:
        raise ParameterError(f"{study.path}: the base design is refused: {base_runs['error']}")
    base_rows, interrupted = _run_designs(study, [(base_point, base_runs)], out, progress, recompute_changed, engine)
    points.append(base_point)
    rows += base_rows
    _require_numeric_metrics(study, base_rows)
    gen = 0
    try:
        while not interrupted and not es.stop() and len(points) - 1 < d.evaluations:
            X = es.ask()
            batch, refused = [], {}
            for k, xn in enumerate(X):
                x = lo + np.clip(np.asarray(xn), 0.0, 1.0) * span
                assignment = assignment_of(study, x)
                point, runs = _design_points(study, f"g{gen:03d}/p{k:02d}", assignment, len(points) + k)
                if point is None:
                    fake = Point(runs["name"], str(study.base))
                    fake.assignment = assignment
                    refused[k] = (fake, runs)
                else:
                    batch.append((k, point, runs))
            done, interrupted = _run_designs(study, [(p, r) for _, p, r in batch], out, progress, recompute_changed,
                                             engine)
            if interrupted:
                points += [p for _, p, _ in batch]
                rows += done
                break
            by_name = {r["name"]: r for r in done}
            scores, generation = [], []
            for k in range(len(X)):
                if k in refused:
                    point, row = refused[k]
                else:
                    point = next(p for j, p, _ in batch if j == k)
                    row = by_name[point.name]
                score, feasible, violation = penalized(row, d)
                scores.append(score)
                points.append(point)
                rows.append(row)
                generation.append({"name": point.name, "score": score, "feasible": feasible,
                                   "violation": violation, "x": point.assignment})
            es.tell(X, scores)
            history.append(generation)
            gen += 1
    except KeyboardInterrupt:
        interrupted = True
    extra = optimization_metrics(study, points, rows, history, x0, time.perf_counter() - start)
    if not interrupted and d.normalize_by and extra.get("best") is not None:
        extra["normalized"] = _normalize(study, out, extra, engine, progress, recompute_changed)
    return points, rows, interrupted, extra


def _require_numeric_metrics(study, base_rows) -> None:
    """Stop (before any generation) when the base design ran but the objective or a constraint is not a number
    in its results (e.g. a list-valued metric): every design would score alike and nothing be optimised."""
    d = study.design
    row = base_rows[0] if base_rows else {}
    if row.get("status") in ("refused", "failed", None):
        return  # judged below like any design; its error is in its row
    for name in [d.objective, *(c.metric for c in d.constraints), *d.pareto]:
        value = row.get(name)
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ParameterError(f"{study.path}: design metric {name!r} is {value!r} in the base design's results "
                                 "(points/base/metrics.json), not a number: the objective, constraints and "
                                 "pareto metrics must be scalar metrics of a run")


def pareto_front(study, points, rows) -> list[dict]:
    """The feasible designs (status ok, constraints met) that no other feasible design beats or equals on every
    metric of ``design.pareto`` (all minimised), sorted by the first: name, values, x."""
    d = study.design
    if not d.pareto:
        return []
    cands = []
    for p, row in finished_pairs(points, rows):
        _, feasible, _ = penalized(row, d)
        values = [row.get(m) for m in d.pareto]
        if feasible and all(isinstance(v, int | float) and math.isfinite(v) for v in values):
            cands.append((p, row, np.array(values, float)))
    front = []
    for p, row, v in cands:
        dominated = any(np.all(w <= v) and np.any(w < v) for _, _, w in cands)
        duplicate = any(np.all(f["_v"] == v) for f in front)
        if not dominated and not duplicate:
            front.append({"name": p.name, "values": dict(zip(d.pareto, v.tolist(), strict=True)),
                          "x": p.assignment, "row": _scalars(row), "_v": v})
    front.sort(key=lambda f: tuple(f["_v"]))
    for f in front:
        del f["_v"]
    return front


def optimization_metrics(study, points, rows, history, x0, wall_s: float) -> dict:
    """The best feasible design, the base design's score, the convergence history."""
    d = study.design
    scored = []
    for p, row in finished_pairs(points, rows):
        score, feasible, violation = penalized(row, d)
        scored.append((p, row, score, feasible))
    feasible = [s for s in scored if s[3] and s[0].name != "base"]
    best = min(feasible, key=lambda s: s[2]) if feasible else None
    base = next((s for s in scored if s[0].name == "base"), None)
    convergence = []
    best_so_far = math.inf
    for k, generation in enumerate(history):
        values = [g["score"] for g in generation if g["feasible"]]
        best_so_far = min([best_so_far, *values])
        convergence.append({"generation": k, "evaluations": sum(len(g) for g in history[:k + 1]),
                            "feasible": len(values), "best": min(values) if values else None,
                            "median": float(np.median(values)) if values else None,
                            "best_so_far": best_so_far if math.isfinite(best_so_far) else None})
    return {
        "optimization": {"objective": d.objective, "constraints": [c.__dict__ for c in d.constraints],
                         "parameters": [p.__dict__ | {"base": float(v)} for p, v in zip(d.parameters, x0, strict=True)],
                         "pareto": list(d.pareto),
                         "evaluations": sum(len(g) for g in history), "generations": len(history),
                         "population": d.population, "sigma0": d.sigma0, "seed": d.seed, "wall_time_s": wall_s},
        "convergence": convergence,
        "pareto_front": pareto_front(study, points, rows),
        "best": None if best is None else {"name": best[0].name, "objective": best[2], "x": best[0].assignment,
                                           "row": _scalars(best[1])},
        "base_design": None if base is None else {"objective": base[2] if base[3] else None, "feasible": base[3],
                                                  "status": base[1].get("status"), "x": base[0].assignment,
                                                  "row": _scalars(base[1])},
    }


def _scalars(row: dict) -> dict:
    return {k: v for k, v in row.items() if isinstance(v, int | float | str)}


def _normalize(study, out, extra, engine, progress, recompute_changed) -> dict:
    """The objective of the base and best designs under ``normalize_by``, and each ratio."""
    d = study.design
    overrides = list(d.normalize_by)
    todo = [make_point(study, f"normalize/{which}", extra[key]["x"], 0, overrides)
            for which, key in (("base", "base_design"), ("best", "best")) if extra.get(key)]
    rows, _ = run_points(todo, out, progress=progress, recompute_changed=recompute_changed, engine=engine)
    out_ = {"overrides": overrides}
    for row in rows:
        which = row["name"].split("/")[-1]
        key = "base_design" if which == "base" else "best"
        ref = row.get(d.objective)
        value = extra[key]["row"].get(d.objective)
        out_[which] = {"reference_objective": ref, "status": row.get("status"),
                       "ratio": value / ref if isinstance(ref, float) and ref > 0 and isinstance(value, float)
                       and row.get("status") == "ok" else None}
    return out_
