"""Every documented option works: the option matrix (tests/option_matrix.py) and what it needs.

The matrix is generated from the schemas; these tests check that it covers every option, that
every case ends as documented (ok, a one-line refusal, or a failure status its numbers show),
that the linearised hover is stable wherever it is not documented otherwise, and that no
metric depends on how often the log is sampled.
"""

import math
import subprocess
import sys

import option_matrix as M
import pytest


def test_every_option_is_in_the_matrix():
    """A new option without a range (spec) or a reason in NOT_IN_MATRIX fails here."""
    missing = [key for key, typ, spec, _ in M._leaves()
               if spec is None and typ is not bool and key not in M.NOT_IN_MATRIX]
    assert not missing, f"options without a spec range (yaml_io.spec) or a NOT_IN_MATRIX reason: {missing}"


def test_every_variant_with_options_runs_in_a_base():
    from smors_drake.scenario import CONTROLLERS, REFERENCES
    from smors_drake.yaml_io import schema_leaves

    used = M.covered_variants()
    for cls in M._builtin(CONTROLLERS) + M._builtin(REFERENCES):
        if any(True for _ in schema_leaves(cls)):
            assert cls in used, f"no base scenario of the matrix uses {cls.__name__}: add one to BASES"


def test_documented_outcomes_name_real_cases():
    """No stale entry: every EXPECTED / CONTEXT entry is a case the matrix generates."""
    ids = {c.id for c in M.cases()}
    assert not set(M.EXPECTED) - ids, sorted(set(M.EXPECTED) - ids)
    linear = {c.id for c in M.linearization_cases()}
    assert not set(M.LINEAR_EXPECTED) - linear, sorted(set(M.LINEAR_EXPECTED) - linear)
    keys = {key for key, *_ in M._leaves()}
    for context in M.CONTEXT:
        assert context[0] in keys, context
    assert len(ids) > 250  # every option at both ends: a generator that silently yields little fails


def test_values_are_the_ends_of_each_range():
    from smors_drake.control.gains import ControllerGains
    from smors_drake.yaml_io import field_spec

    spec = field_spec(next(f for f in ControllerGains.__dataclass_fields__.values() if f.name == "k_v"))
    assert M._values(list[float], spec, [8.0] * 3) == [("lo", [0.01] * 3), ("hi", [400.0] * 3)]
    assert M._values(bool, None, False) == [(True, True)]


def _report(results, judge) -> str:
    return "\n".join(f"{r['id']}: {v}" for r, v in results if v)


@pytest.mark.slow
def test_option_matrix():
    """Every option at the ends of its range in short closed-loop and passive runs (about a minute on 2 cores)."""
    todo = M.cases()
    results = M.run_cases(todo, workers=2)
    verdicts = [(r, M.judge(c, r)) for c, r in zip(todo, results, strict=True)]
    assert not any(v for _, v in verdicts), _report(verdicts, M.judge)
    outcomes = {r["outcome"] for r in results}
    assert "traceback" not in outcomes and "diverged" not in outcomes
    # Refusals are one line each, naming the file and the key.
    for r in results:
        if r["outcome"] == "refused":
            assert "diagrams/" in r["message"] or "vehicle" in r["message"], r
    assert sum(r["outcome"] == "ok" for r in results) > 200


@pytest.mark.slow
def test_linearization_matrix():
    """Every vehicle option and gain at the ends of its range: the linearised hover (check_linearization,
    then linearize_hover) is refused in one line or stable, except where LINEAR_EXPECTED says why not."""
    todo = M.linearization_cases()
    results = M.run_cases(todo, workers=2, runner=M.run_linearization_case)
    verdicts = [(r, M.judge_linearization(c, r)) for c, r in zip(todo, results, strict=True)]
    assert not any(v for _, v in verdicts), _report(verdicts, M.judge_linearization)


# parameter_hash: the hash of the effective scenario, which holds log_period_s
LOG_INDEPENDENT_EXCLUDED = {"log_period_s", "wall_time_s", "realtime_factor", "parameter_hash"}


@pytest.mark.slow
@pytest.mark.parametrize("base,overrides", [
    ("closed", {}),
    ("passive", {}),
    ("jump", {}),
    ("closed", {"vehicle.rotor.motor_time_constant_s": 0.03}),  # the lag's discrete state
    ("jump", {"controller.contact_sensor.noise_std_N": 1.0, "controller.contact_sensor.latency_s": 0.004}),
])
def test_metrics_do_not_depend_on_log_period(base, overrides):
    """The same run logged at every plant step and every 50 ms: every metric identical."""
    duration = M.BASES[base][1]
    fine = M.run_case(M.Case("log", "fine", base, overrides | {"log_period_s": 1e-5}, duration))
    coarse = M.run_case(M.Case("log", "coarse", base, overrides | {"log_period_s": 0.05}, duration))
    assert fine["outcome"] == coarse["outcome"] == "ok", (fine["message"], coarse["message"])
    assert coarse["metrics"]["log_period_s"] == pytest.approx(0.05)
    for key, value in fine["metrics"].items():
        if key in LOG_INDEPENDENT_EXCLUDED:
            continue
        other = coarse["metrics"][key]
        if isinstance(value, float) and math.isfinite(value):
            assert other == pytest.approx(value, rel=1e-12, abs=1e-15), key
        else:
            assert other == value, key


def test_rotor_disc_spacing_against_a_hand_calculation():
    """Default vehicle: rigid-arm rotor 1 at (0.25, 0, 0); soft-arm rotor 2 at 60 deg, at the end of
    segment 1's PCC chord (L 0.2 m, q 0.5 rad) from the root 0.05 m out: u = L sin q / q, w = L (1 - cos q) / q."""
    from smors_drake.params import load_vehicle, rotor_disc_spacing_m

    L, q = 0.2, 0.5
    radial, down = 0.05 + L * math.sin(q) / q, L * (1 - math.cos(q)) / q
    c, s = math.cos(math.radians(60)), math.sin(math.radians(60))
    hand = math.dist((0.25, 0.0, 0.0), (radial * c, radial * s, -down))
    assert rotor_disc_spacing_m(load_vehicle()) == pytest.approx(hand, rel=1e-9)


@pytest.mark.slow
@pytest.mark.parametrize("overrides,code,text", [
    (["limits.max_position_error_m=0.001"], 4, "run lost tracking"),
    (["reference.position_m=[0, 0, -1]"], 2, "inside the ground"),
])
def test_cli_exit_codes(tmp_path, overrides, code, text):
    """The matrix runs in-process; the command line gives the same outcomes as documented exit codes."""
    args = [sys.executable, "-m", "smors_drake", "simulate", str(M.DIAGRAMS / "step.yaml"), "--out",
            str(tmp_path / "run"), "--duration", "0.3"]
    for o in overrides:
        args += ["--set", o]
    proc = subprocess.run(args, capture_output=True, text=True, timeout=300)
    assert proc.returncode == code, proc.stderr[-2000:]
    assert text in proc.stderr + proc.stdout
    assert "Traceback" not in proc.stderr
