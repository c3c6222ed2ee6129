"""Every figure of the package passes the layout check (``smors_drake.plots.check``, issue #26): no text or
legend leaves the figure, no legend sits on a label or on more than a small share of the data.

The check runs inside ``save_figure``, the one function that writes a figure; here it raises. The figures
are drawn from small synthetic tables and from two short runs (a step and a jump), so the file takes seconds.
"""

import ast
import types
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pytest

from smors_drake.plots import check
from smors_drake.plots.check import FigureDefect, figure_problems, save_figure

PLOTS = Path(__file__).resolve().parents[1] / "smors_drake" / "plots"


@pytest.fixture(autouse=True)
def strict(monkeypatch):
    monkeypatch.setattr(check, "STRICT", True)


# --- the checker itself: it must fail on bad figures -------------------------------------------------------

def _lines(ax, n=400):
    t = np.linspace(0.0, 1.0, n)
    for k in range(3):
        ax.plot(t, 0.5 + 0.3 * np.sin(2 * np.pi * (t + k / 3)), label=f"curve {k}")


def test_a_clean_figure_passes():
    fig, ax = plt.subplots(figsize=(6, 4), constrained_layout=True)
    _lines(ax)
    ax.set_ylim(-0.2, 1.6)
    ax.legend(loc="upper center", ncol=3)  # in the empty band above the curves
    ax.set_xlabel("t [s]")
    assert figure_problems(fig) == []


def test_a_legend_off_the_figure_is_flagged(tmp_path):
    fig, ax = plt.subplots(figsize=(6, 4))
    _lines(ax)
    ax.legend(loc="center left", bbox_to_anchor=(1.05, 0.5))  # beyond the right edge: clipped when saved
    problems = figure_problems(fig)
    assert any("legend leaves the figure" in p for p in problems), problems
    with pytest.raises(FigureDefect, match="leaves the figure"):
        save_figure(fig, tmp_path / "bad.png")
    assert not (tmp_path / "bad.png").exists()


def test_a_label_off_the_figure_is_flagged():
    fig, ax = plt.subplots(figsize=(3, 2))
    _lines(ax)
    ax.set_title("a title far too long to fit a figure only three inches wide, so it is cut at both ends")
    assert any("title" in p and "leaves the figure" in p for p in figure_problems(fig))


def test_a_legend_over_the_data_is_flagged():
    fig, ax = plt.subplots(figsize=(6, 4), constrained_layout=True)
    rng = np.random.default_rng(0)
    ax.plot(rng.uniform(size=500), rng.uniform(size=500), ".", label="samples")
    ax.plot([0, 1], [0.5, 0.5], label="mean")
    ax.legend(loc="center", fontsize=14, markerscale=3)
    problems = figure_problems(fig)
    assert any("covers" in p and "of the data" in p for p in problems), problems


def test_a_legend_over_one_line_is_flagged_even_when_the_axes_holds_much_more():
    """The step run's response.png had its legend over the dashed desired line: 28% of that line, under
    5% of the axes' data."""
    fig, ax = plt.subplots(figsize=(6, 4), constrained_layout=True)
    t = np.linspace(0, 6, 600)
    for level in (0.0, 1.0, 0.9, 0.1):
        ax.plot(t, np.full_like(t, level), color="k")
    ax.plot(t, np.full_like(t, 0.5), "--", label="desired")
    ax.plot(t, 0.5 * (1 - np.exp(-t)), label="actual")
    ax.legend(loc="center left")
    problems = figure_problems(fig)
    assert any("'desired'" in p for p in problems), problems


def test_a_legend_over_an_axis_label_is_flagged():
    fig, ax = plt.subplots(figsize=(6, 4), constrained_layout=True)
    _lines(ax)
    ax.set_ylabel("a label")
    ax.legend(loc="center right", bbox_to_anchor=(0.02, 0.5))  # over the y tick labels and the label
    assert any("y axis" in p for p in figure_problems(fig))


def test_every_figure_is_written_through_save_figure():
    """No plotting module writes a file behind the check's back."""
    for path in PLOTS.glob("*.py"):
        if path.name == "check.py":
            continue
        calls = [n for n in ast.walk(ast.parse(path.read_text())) if isinstance(n, ast.Attribute)
                 and n.attr == "savefig"]
        assert not calls, f"{path.name} calls savefig; write figures with plots.check.save_figure"


# --- every figure the package draws -------------------------------------------------------------------------

STUDY_KEYS = ["vehicle.rotor.thrust_max_N", "controller.gains", "vehicle.rotor.tilt_rad"]
GAINS = ["{k_R: [36.0, 36.0, 36.0], k_w: [12.0, 12.0, 12.0]}", "{k_R: [144.0, 144.0, 144.0], k_w: [24.0, 24.0, 24.0]}",
         "{k_R: [400.0, 400.0, 400.0], k_w: [40.0, 40.0, 40.0]}"]


def _grid_rows(ok) -> list[dict]:
    """paper_jump_tilt's 30 points (2 thrusts x 3 gains x 5 tilts); ``ok(thrust, gains, tilt)`` says which
    are ok."""
    rows = []
    for thrust in (9.0, 18.0):
        for g, gains in enumerate(GAINS):
            for tilt in (0.45, 0.611, 0.8, 1.0, 1.2):
                good = ok(thrust, g, tilt)
                rows.append({"name": f"p{len(rows):04d}", STUDY_KEYS[0]: str(thrust), STUDY_KEYS[1]: gains,
                             STUDY_KEYS[2]: str(tilt), "status": "ok" if good else "lost_tracking",
                             "peak_position_error_m": str(0.02 + 0.05 * tilt / (1 + g)),
                             "peak_attitude_error_deg": str(4 + 3 * tilt - g),
                             "propeller_energy_J": str(300 - 20 * tilt + thrust) if good else ""})
    return rows


@pytest.mark.parametrize("ok", [lambda thrust, g, tilt: False,  # paper_jump_tilt as run: nothing ok
                                lambda thrust, g, tilt: thrust > 10 and tilt < 1.1,
                                lambda thrust, g, tilt: True])
def test_grid_figure(tmp_path, ok):
    from smors_drake.plots.study import grid_figure, primary_axis

    rows = _grid_rows(ok)
    assert primary_axis(rows, STUDY_KEYS) == "vehicle.rotor.tilt_rad"  # 5 values, not the 2 thrusts first declared
    assert grid_figure(rows, STUDY_KEYS, tmp_path / "grid.png")
    assert (tmp_path / "grid.png").is_file()


def test_study_figures(tmp_path):
    from smors_drake.plots import study as P

    rng = np.random.default_rng(1)
    rows = [{"name": f"p{k}", "a": str(rng.uniform()), "b": str(rng.uniform(1, 2)),
             "status": "ok" if k % 7 else "lost_tracking", "peak_position_error_m": str(rng.uniform(0.01, 0.1)),
             "peak_attitude_error_deg": str(rng.uniform(1, 9)), "propeller_energy_J": str(rng.uniform(200, 300))}
            for k in range(40)]
    P.monte_carlo_figure(rows, tmp_path / "spread.png")
    assert P.sensitivity_figure(rows, ["a", "b"], tmp_path / "sensitivity.png")
    assert P.sensitivity_figure(rows, ["a"], tmp_path / "sensitivity_one.png")  # one key: a narrow figure
    convergence = [{"evaluations": 8 * (k + 1), "best_so_far": 1.0 / (k + 1), "best": 1.1 / (k + 1),
                    "median": 1.5 / (k + 1)} for k in range(12)]
    P.convergence_figure(convergence, 1.2, "peak_position_error_m", tmp_path / "convergence.png")
    P.convergence_figure(convergence, None, "peak_position_error_m", tmp_path / "convergence_nobase.png")
    metrics = {"optimization": {"pareto": ["peak_position_error_m", "propeller_energy_J", "a"],
                                "constraints": [{"metric": "peak_attitude_error_deg", "min": 0.0, "max": 8.0}]},
               "pareto_front": [{"name": "p1"}, {"name": "p2"}]}
    assert P.pareto_figure(rows, metrics, tmp_path / "pareto.png")


def _energy_rows(gaits) -> list[dict]:
    rows = []
    for k, gait in enumerate(gaits):
        for g in (0.0, 0.3, 0.6, 1.0):
            status = "ok" if g < 0.9 or k else "ground_strike"
            rows.append({"gait": gait, "gravity_fraction": str(g), "status": status,
                         "energy_normalized": str(1 - 0.3 * g), "electrical_energy_normalized": str(1 - 0.25 * g),
                         "thrust_impulse_normalized": str(1 - 0.2 * g), "rotor_impulse_flight_share": str(1 - g),
                         "rotor_impulse_contact_share": str(0.2 * g), "ground_impulse_share": str(0.8 * g)})
    return rows


@pytest.mark.parametrize("gaits", [["jump"], ["jump", "efficient"]])
def test_sweep_figures(tmp_path, gaits):
    from smors_drake.plots.sweep import energy_figure, impulse_figure

    rows = _energy_rows(gaits)
    energy_figure(rows, tmp_path / "energy.png", gaits)
    impulse_figure(rows, tmp_path / "impulse.png", gaits)  # one gait: its legend clipped "grou..." before


def test_linearization_figures(tmp_path):
    from smors_drake.plots.linearization import pole_map_figure, sweep_figure

    ol = np.array([0.0, 0.0, -8 + 50j, -8 - 50j, -130 + 350j, -130 - 350j, -12 + 60j, -12 - 60j])
    cl = np.array([-1.5, -6.0, -40.0, -20 + 250j, -20 - 250j, -300 + 400j, -300 - 400j])
    lqr = np.array([-0.7, -1.2, -6, -15, -5000.0, -50 + 70j, -50 - 70j])  # the fastest LQR pole far left
    pole_map_figure(types.SimpleNamespace(eig_open_loop=ol, eig_closed_loop=cl), lqr, np.exp(0.002 * cl),
                    tmp_path / "poles.png")
    tilt, rest = np.radians(np.linspace(20, 45, 7)), np.linspace(0.0, 1.2, 7)
    max_real = np.where(rest[:, None] > 0.7, 100 + 0 * tilt, -1.5 + 0 * tilt)
    max_real[3, 0] = 2.24e4
    sweep_figure({"tilt_rad": tilt, "rest_curvature_rad": rest, "max_real_closed_loop": max_real,
                  "allocation_condition_number": 6 + rest[:, None] + tilt}, tmp_path / "sweep.png")


def test_actuation_figure(tmp_path):
    from smors_drake.plots.actuation import actuation_figure

    q1, q2 = np.linspace(-1, 1, 21), np.linspace(-1, 1, 11)
    grid = {"q1": q1, "q2": q2, "condition_number": 1 + 1 / (np.abs(q1[:, None] - 0.3) + 0.01) + 0 * q2}
    actuation_figure(grid, tmp_path / "actuation.png", rest=(0.5, 0.8), singular=(0.3,))


@pytest.fixture(scope="module")
def short_runs():
    """A 1 s step and a 0.8 s jump (one touch-down), simulated once for the run figures."""
    from smors_drake.evaluation.metrics import run_metrics
    from smors_drake.scenario import load_scenario
    from smors_drake.simulate import run

    diagrams = Path(__file__).resolve().parents[1] / "diagrams"
    runs = {}
    for name, duration in (("step", 1.0), ("jump", 0.8)):
        result = run(load_scenario(diagrams / f"{name}.yaml", overrides=[f"duration_s={duration}"]))
        runs[name] = (result, run_metrics(result))
    return runs


def test_run_figures(tmp_path, short_runs):
    from smors_drake.plots.jump import jump_figure, side_view_figure
    from smors_drake.plots.run import closed_loop_figure, passive_run_figure

    step, _ = short_runs["step"]
    closed_loop_figure(step, tmp_path / "response.png")
    passive_run_figure(step, tmp_path / "arms.png")
    jump, metrics = short_runs["jump"]
    assert metrics["contact_intervals_s"], "the short jump should touch down once"
    jump_figure(jump, metrics, tmp_path / "jump")
    side_view_figure(jump, metrics, tmp_path / "side_view.png")
    for name in ("response.png", "arms.png", "jump.png", "jump.svg", "side_view.png"):
        assert (tmp_path / name).stat().st_size > 0


def test_a_hover_height_has_no_tick_offset(tmp_path, short_runs, monkeypatch):
    """arms.png read 1 m +- 78 um as 0-8 under a '1e-5+1' offset: no axis of it shows an offset."""
    from smors_drake.plots import run as R

    seen = []
    monkeypatch.setattr(R, "save_figure", lambda fig, path: seen.append(fig))
    R.passive_run_figure(short_runs["step"][0], tmp_path / "arms.png")
    fig = seen[0]
    fig.canvas.draw()
    for ax in fig.axes:
        assert ax.yaxis.get_offset_text().get_text() == "", ax.get_ylabel()
