"""What it takes to build a vehicle: the numbers that say whether a parameter set is a SMORS
someone could make (the identified paper design, diagrams/vehicles/paper_design.yaml, is
justified by them).

``vehicle_sheet(params)`` computes, from the parameters alone:

- the thrust-to-weight ratio 6 f_max / (m g) and the hover thrust per rotor (from the hover trim);
- what one rotor must do at its thrust limit: its speed from f = c_f w^2, the motor's back-EMF
  voltage there at its KV (the battery must give more: the cell count is the next whole number
  of 3.7 V cells above it), and the ideal-rotor shaft power f^1.5 / (FM sqrt(2 rho A));
- each soft-arm segment's bending rigidity EI = k L (the PCC segment's stiffness is the beam's
  EI over its length), and the Young's modulus a solid round beam of the arm's beam radius would
  need, E = EI / (pi r^4 / 4), so the material can be named.
"""

import math

from smors_drake.params import VehicleParams

CELL_V = 3.7  # V, a lithium-polymer cell's nominal voltage
# Young's moduli of materials a soft arm can be moulded or printed from [Pa] (datasheet ranges)
MATERIALS = (("silicone rubber (Shore 30-60A)", 0.5e6, 5e6), ("TPU 85-95A", 10e6, 40e6),
             ("TPU 60-70D", 40e6, 150e6), ("PA12 / nylon", 1.0e9, 2.0e9))


def material_for(youngs_modulus_Pa: float) -> str:
    """The material class whose Young's modulus range holds ``youngs_modulus_Pa`` (or the nearest one)."""
    for name, lo, hi in MATERIALS:
        if lo <= youngs_modulus_Pa <= hi:
            return name
    name, lo, hi = min(MATERIALS, key=lambda m: min(abs(math.log(youngs_modulus_Pa / m[1])),
                                                     abs(math.log(youngs_modulus_Pa / m[2]))))
    return f"nearest: {name}"


def vehicle_sheet(params: VehicleParams, gravity_mps2: float = 9.81) -> dict:
    """The build sheet of ``params`` (see the module docstring); every value from the parameters."""
    from smors_drake.model.trim import solve_hover_trim

    r, arm = params.rotor, params.soft_arm
    mass = params.total_mass_kg()
    trim = solve_hover_trim(params, [0.0, 0.0, 1.0], [1.0, 0.0, 0.0, 0.0], gravity_mps2=gravity_mps2)
    hover = [float(f) for f in trim.u[:6]]
    w_max = math.sqrt(r.thrust_max_N / r.thrust_coefficient_N_s2)  # rad/s
    rpm_max = w_max * 60.0 / (2.0 * math.pi)
    back_emf = rpm_max / r.motor_velocity_constant_rpm_per_V  # V
    disc = math.pi * r.propeller_radius_m ** 2
    power = r.thrust_max_N ** 1.5 / (r.figure_of_merit * math.sqrt(2.0 * r.air_density_kg_m3 * disc))
    second_moment = math.pi * arm.beam_radius_m ** 4 / 4.0  # m^4, solid round beam
    segments = []
    for name, seg in (("segment1", arm.segment1), ("segment2", arm.segment2)):
        ei = seg.bending_stiffness_Nm_per_rad * seg.length_m
        e = ei / second_moment
        segments.append({"segment": name, "EI_Nm2": ei, "youngs_modulus_Pa": e, "material": material_for(e)})
    return {
        "total_mass_kg": mass, "weight_N": mass * gravity_mps2,
        "thrust_to_weight": 6.0 * r.thrust_max_N / (mass * gravity_mps2),
        "hover_thrust_N": hover, "hover_thrust_fraction_of_max": max(hover) / r.thrust_max_N,
        "thrust_max_N": r.thrust_max_N, "tilt_deg": math.degrees(r.tilt_rad),
        "propeller_diameter_in": 2.0 * r.propeller_radius_m / 0.0254,
        "rotor_speed_at_max_rpm": rpm_max, "back_emf_at_max_V": back_emf,
        "battery_cells": math.ceil(back_emf / CELL_V), "shaft_power_at_max_W": power,
        "beam_radius_m": arm.beam_radius_m, "segments": segments,
    }


def sheet_lines(sheet: dict) -> list[str]:
    """The sheet as sentences (for a report or the terminal)."""
    seg = "; ".join(f"{s['segment']}: EI = {s['EI_Nm2']:.2f} N m^2, E = {s['youngs_modulus_Pa'] / 1e6:.0f} MPa "
                    f"({s['material']})" for s in sheet["segments"])
    return [
        f"total mass {sheet['total_mass_kg']:.2f} kg; thrust-to-weight {sheet['thrust_to_weight']:.1f} "
        f"(6 x {sheet['thrust_max_N']:.1f} N); hover thrusts {min(sheet['hover_thrust_N']):.2f}-"
        f"{max(sheet['hover_thrust_N']):.2f} N ({100 * sheet['hover_thrust_fraction_of_max']:.0f}% of the limit at "
        "most)",
        f"rotors tilted {sheet['tilt_deg']:.0f} deg; at the thrust limit a {sheet['propeller_diameter_in']:.0f} in "
        f"propeller turns at {sheet['rotor_speed_at_max_rpm']:.0f} rpm, the motor's back-EMF is "
        f"{sheet['back_emf_at_max_V']:.1f} V (a {sheet['battery_cells']}S battery), its ideal shaft power "
        f"{sheet['shaft_power_at_max_W']:.0f} W",
        f"soft arms (solid round beam of radius {1000 * sheet['beam_radius_m']:.0f} mm): {seg}",
    ]


def main(argv=None) -> int:
    """``python -m smors_drake.model.buildable VEHICLE.yaml``: print the build sheet."""
    import argparse

    from smors_drake.params import load_vehicle

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("vehicle", nargs="?", help="vehicle file (default: the default vehicle)")
    args = ap.parse_args(argv)
    for line in sheet_lines(vehicle_sheet(load_vehicle(args.vehicle))):
        print(line)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
