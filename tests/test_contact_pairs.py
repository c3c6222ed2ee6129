"""Which geometries may touch the ground (``!MultibodyChain {body_ground_contact}``), and that the left-out pairs
cannot change a run that stops at a ground strike."""

from pathlib import Path

import numpy as np

from smors_drake.diagram import build_diagram
from smors_drake.scenario import MULTIBODY_PLANT, load_scenario
from smors_drake.simulate import run

ROOT = Path(__file__).resolve().parents[1]


def _ground_partners(loaded) -> set[str]:
    built = build_diagram(loaded)
    sg = built.handles.scene_graph
    context = sg.GetMyContextFromRoot(built.diagram.CreateDefaultContext())
    inspector = sg.get_query_output_port().Eval(context).inspector()
    names = set()
    for a, b in inspector.GetCollisionCandidates():
        pair = {inspector.GetName(a), inspector.GetName(b)}
        if "ground_collision" in pair:
            names |= {n.rsplit("::", 1)[-1] for n in pair - {"ground_collision"}}
    return names


TIPS = {"tip1_collision", "tip3_collision", "tip5_collision"}
BODIES = {"hub_collision"} | {f"rotor{i}_collision" for i in range(1, 7)}


def test_tips_only_when_a_ground_strike_stops_the_run_else_every_body():
    jump = ROOT / "diagrams/jump.yaml"

    def partners(*overrides):  # the main job on the MultibodyPlant (the reduced plant has tips only)
        return _ground_partners(load_scenario(jump, duration_s=0.01, overrides=[*MULTIBODY_PLANT, *overrides]))

    assert partners() == TIPS  # limits: strike stops (the default)
    assert partners("limits.stop=false") == TIPS | BODIES
    assert partners("limits.ground_strike=false") == TIPS | BODIES
    assert partners("plant.kind.body_ground_contact=always") == TIPS | BODIES


def test_left_out_pairs_change_nothing_up_to_the_strike_and_the_kept_pairs_hold_the_hub_up():
    """A passive rigid-arm vehicle released upside down falls onto its rotor discs. Stopping at the strike,
    the run with the hub and rotor pairs left out equals the one with them kept, bit for bit, up to the
    strike; run on with them kept, the discs hold the vehicle up (without them it would fall through)."""
    common = ["arm_model=rigid", "initial.hub_position_m=[0.0, 0.0, 0.12]", "initial.hub_rpy_deg=[180.0, 0.0, 0.0]"]
    drop = ROOT / "diagrams/drop.yaml"
    auto = run(load_scenario(drop, duration_s=0.6, overrides=common))
    kept = run(load_scenario(drop, duration_s=0.6, overrides=common + ["plant.kind.body_ground_contact=always"]))
    assert auto.status == kept.status == "ground_strike"
    assert auto.failure_time_s == kept.failure_time_s
    assert np.array_equal(auto.states, kept.states)
    on = run(load_scenario(drop, duration_s=0.6, overrides=common + ["limits.stop=false"]))
    assert on.status == "ground_strike"
    hub_z = on.states[:, 6]  # [q_WB (4), p_WB (3), ...]
    assert hub_z[-1] > 0.05, "the discs' contact must hold the hub above the ground"  # it rests at ~0.068 m
    assert np.ptp(hub_z[-50:]) < 1e-3  # and it rests there (the last 0.1 s)
