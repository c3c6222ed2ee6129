"""Parameter and scenario files: strict loading and clear errors before any Drake object."""

import dataclasses
import math
from pathlib import Path

import pytest

from smors_drake.params import (
    DEFAULT_VEHICLE_FILE,
    ParameterError,
    VehicleParams,
    load_vehicle,
    validate_vehicle,
)
from smors_drake.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]


def _write(tmp_path, text, name="vehicle.yaml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_default_vehicle_is_complete_and_valid():
    p = load_vehicle()
    validate_vehicle(p)
    # Every number comes from the file: no field is left at the NaN schema default.
    def walk(obj):
        for f in dataclasses.fields(obj):
            v = getattr(obj, f.name)
            if dataclasses.is_dataclass(v):
                walk(v)
            elif isinstance(v, float):
                assert math.isfinite(v), f.name
    walk(p)


def test_schema_defaults_alone_are_rejected():
    with pytest.raises(ParameterError, match="hub.mass_kg"):
        validate_vehicle(VehicleParams())


def test_partial_file_keeps_packaged_defaults(tmp_path):
    p = load_vehicle(_write(tmp_path, "hub: {mass_kg: 1.5}\n"))
    assert p.hub.mass_kg == 1.5
    assert p.rotor.tilt_rad == load_vehicle().rotor.tilt_rad


def test_unknown_key_names_file_and_full_key(tmp_path):
    path = _write(tmp_path, "soft_arm:\n  segment1:\n    lenght_m: 0.2\n")
    with pytest.raises(ParameterError) as e:
        load_vehicle(path)
    msg = str(e.value)
    assert str(path) in msg and "soft_arm.segment1.lenght_m" in msg and "length_m" in msg


def test_negative_mass_names_key_value_and_range(tmp_path):
    path = _write(tmp_path, "hub: {mass_kg: -1.0}\n")
    with pytest.raises(ParameterError) as e:
        load_vehicle(path)
    msg = str(e.value)
    assert str(path) in msg and "'hub.mass_kg' = -1.0" in msg and "0.1 <= x <= 20 kg" in msg
    assert len(msg.splitlines()) == 1  # one failure, one error line


def test_tilt_out_of_range(tmp_path):
    path = _write(tmp_path, "rotor: {tilt_rad: 1.7}\n")
    with pytest.raises(ParameterError, match=r"'rotor.tilt_rad' = 1.7 .*0.05 <= alpha <= 1.4 rad"):
        load_vehicle(path)


def test_inertia_triangle_and_limit_order(tmp_path):
    path = _write(tmp_path, "hub: {inertia_kgm2: [0.01, 0.01, 0.05]}\nrotor: {thrust_min_N: 10.0}\n")
    with pytest.raises(ParameterError) as e:
        load_vehicle(path)
    msg = str(e.value)
    assert "triangle inequality" in msg and "rotor.thrust_max_N" in msg
    assert len(msg.splitlines()) == 2


def test_missing_file(tmp_path):
    with pytest.raises(ParameterError, match="file not found"):
        load_vehicle(tmp_path / "nope.yaml")


def test_malformed_yaml(tmp_path):
    path = _write(tmp_path, "hub: {mass_kg: [1.0, 2.0}\n")
    with pytest.raises(ParameterError, match="malformed YAML"):
        load_vehicle(path)


def test_wrong_type(tmp_path):
    path = _write(tmp_path, "hub: {mass_kg: heavy}\n")
    with pytest.raises(ParameterError, match=str(path)):
        load_vehicle(path)


def test_scenario_errors_name_file_and_key(tmp_path):
    text = "name: x\nduration_s: -2.0\ninitial: {hub_position_m: [0, 0]}\ncontroller: !Passive {}\n"
    path = _write(tmp_path, text, "s.yaml")
    with pytest.raises(ParameterError) as e:
        load_scenario(path)
    msg = str(e.value)
    assert "duration_s" in msg and "initial.hub_position_m" in msg and str(path) in msg


def test_scenario_vehicle_file_is_resolved_relative_to_scenario(tmp_path):
    _write(tmp_path, "hub: {mass_kg: 1.4}\n")
    path = _write(tmp_path, "name: x\nvehicle_file: vehicle.yaml\ncontroller: !Passive {}\n", "s.yaml")
    assert load_scenario(path).params.hub.mass_kg == 1.4


def test_packaged_default_file_exists():
    assert DEFAULT_VEHICLE_FILE.is_file()


def test_command_line_overrides(tmp_path):
    from smors_drake.scenario import load_scenario

    loaded = load_scenario("diagrams/jump.yaml", overrides=["reference.gravity_fraction=0.5",
                                                            "duration_s=1"])
    assert loaded.scenario.reference.gravity_fraction == 0.5
    assert loaded.scenario.duration_s == 1.0
    with pytest.raises(ParameterError, match="unknown key 'reference.gravity'"):
        load_scenario("diagrams/jump.yaml", overrides=["reference.gravity=0.5"])
    with pytest.raises(ParameterError, match="expected a number"):
        load_scenario("diagrams/jump.yaml", overrides=["duration_s=long"])
    with pytest.raises(ParameterError, match="duration_s"):  # validated after overriding
        load_scenario("diagrams/jump.yaml", overrides=["duration_s=-1"])


def test_reference_attitude_mode_is_checked():
    with pytest.raises(ParameterError) as e:
        load_scenario("diagrams/jump.yaml", overrides=["reference.attitude=nose_up"])
    msg = str(e.value)
    assert "reference.attitude" in msg and "velocity_level_in_contact" in msg and "jump.yaml" in msg
    with pytest.raises(ParameterError, match="level_band_m"):
        load_scenario("diagrams/jump_level.yaml", overrides=["reference.level_band_m=0.0"])


def test_log_period_is_whole_plant_steps_and_checked():
    assert load_scenario("diagrams/jump.yaml").log_period_s == pytest.approx(0.001)  # 2 steps of 0.5 ms
    assert load_scenario("diagrams/jump.yaml", time_step_s=0.002).log_period_s == 0.002  # never below h
    h = 0.002 / 3  # 1 ms is 1.5 steps: rounded to 2
    assert load_scenario("diagrams/jump.yaml", time_step_s=h).log_period_s == pytest.approx(2 * h)
    with pytest.raises(ParameterError, match="log_period_s"):
        load_scenario("diagrams/jump.yaml", overrides=["log_period_s=0.0"])


def test_the_build_sheet_by_hand_on_the_default_vehicle():
    """model.buildable against a hand calculation from default_vehicle.yaml: mass 1.2 + 6 x 0.065 + 3 x (0.06 +
    0.045 + 0.01) = 1.935 kg; thrust-to-weight 6 x 9 / (1.935 x 9.81); at 9 N a rotor with c_f = 1.5e-5 N s^2
    turns at sqrt(9 / 1.5e-5) rad/s = 7397 rpm, 8.04 V back-EMF at 920 rpm/V (3S); EI = k L = 6 x 0.20 = 8 x
    0.15 = 1.2 N m^2, and a solid 12 mm radius beam needs E = 1.2 / (pi 0.012^4 / 4) = 73.7 MPa."""
    import math

    from smors_drake.model.buildable import material_for, vehicle_sheet
    from smors_drake.params import load_vehicle

    s = vehicle_sheet(load_vehicle())
    assert s["total_mass_kg"] == pytest.approx(1.935, abs=1e-12)
    assert s["thrust_to_weight"] == pytest.approx(54.0 / (1.935 * 9.81), rel=1e-12)
    assert s["rotor_speed_at_max_rpm"] == pytest.approx(math.sqrt(9.0 / 1.5e-5) * 60 / (2 * math.pi), rel=1e-12)
    assert s["rotor_speed_at_max_rpm"] == pytest.approx(7397, abs=1)
    assert s["back_emf_at_max_V"] == pytest.approx(8.04, abs=0.01) and s["battery_cells"] == 3
    # tilted rotors spend more than the weight in hover (here 1.30 of it: 35 deg rigid tilts, the soft arms'
    # propellers tilted further by the arms' rest curvature)
    assert 1.935 * 9.81 < sum(s["hover_thrust_N"]) < 1.935 * 9.81 / math.cos(0.611 + 0.3)
    for seg in s["segments"]:
        assert seg["EI_Nm2"] == pytest.approx(1.2, rel=1e-12)
        assert seg["youngs_modulus_Pa"] == pytest.approx(73.7e6, rel=1e-3)
    assert material_for(73.7e6) == "TPU 60-70D" and material_for(2e6).startswith("silicone")
    assert material_for(5e9).startswith("nearest: PA12")


def test_the_paper_designs_build_sheet_is_what_its_file_says():
    """diagrams/vehicles/paper_design.yaml justifies itself with its build sheet: the numbers its comments
    give are the sheet's, so a change to the design that is not carried into its justification fails here."""
    from smors_drake.model.buildable import vehicle_sheet
    from smors_drake.params import load_vehicle

    path = ROOT / "diagrams/vehicles/paper_design.yaml"
    s = vehicle_sheet(load_vehicle(path))
    text = path.read_text()
    stated = [f"{s['total_mass_kg']:.2f} kg", f"thrust-to-weight {s['thrust_to_weight']:.1f}",
              f"{min(s['hover_thrust_N']):.2f}-{max(s['hover_thrust_N']):.2f} N per rotor",
              f"({100 * s['hover_thrust_fraction_of_max']:.0f}% of", f"tilted {s['tilt_deg']:.0f} deg",
              f"{s['rotor_speed_at_max_rpm']:.0f} rpm", f"{s['back_emf_at_max_V']:.1f} V",
              f"a {s['battery_cells']}S battery", f"{s['shaft_power_at_max_W']:.0f} W",
              f"EI = {s['segments'][0]['EI_Nm2']:.2f} N m^2", f"EI = {s['segments'][1]['EI_Nm2']:.2f} N m^2",
              "E = {:.0f} and {:.0f} MPa".format(*(seg["youngs_modulus_Pa"] / 1e6 for seg in s["segments"]))]
    for phrase in stated:
        assert phrase in " ".join(line.lstrip("# ") for line in text.splitlines()), phrase
