"""`fwjsb aircraft NAME`: an airplane's trim and linear modes at a flight condition, and the table of them over the
envelope that docs/aircraft.md carries (python -m tools.modes_table --write).

The trim and the modes are JSBSim's, of the airplane's heavy-rotor twin (fwjsb/airframe/variants.py): FGLinearization
re-initialises the engine with the same steady-state search that fails on the physical rotor, so on the airplane
itself its thrust derivatives come out wrong (the phugoid's damping read 0.00 instead of 0.12); the rotor's inertia
does not enter A otherwise (linear_modes.py: A's rpm column is ~0), so the twin's A is the airplane's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from fwjsb.airframe.linear_modes import Mode, linear_modes

ENVELOPE_MPS = (9.0, 11.0, 13.0, 15.0, 17.0, 20.0)
# For comparison: approximate ranges for small fixed-wing UAVs of 2-15 kg as reported across the literature (e.g.
# the Aerosonde model of Beard and McLain 2012, the Skywalker X8 of Gryte et al. 2018); not from one source.
TYPICAL = ("short period 8-15 rad/s, damping 0.5-0.9; phugoid 0.4-1 rad/s, damping 0.05-0.2; dutch roll 3-6 rad/s, "
           "damping 0.1-0.4; roll subsidence 0.03-0.1 s; spiral slow, often unstable (doubling 10-60 s)")


@dataclass(frozen=True)
class AircraftCondition:
    airspeed_mps: float
    gamma_deg: float
    alpha_deg: float
    throttle: float
    elevator: float
    thrust_n: float
    power_w: float
    modes: tuple[Mode, ...]


def condition(aircraft: str = "uav3kg", variant: str = "realistic", airspeed_mps: float = 13.0,
              gamma_deg: float = 0.0) -> AircraftCondition:
    from fwjsb.airframe.model import aircraft_xml_path
    from fwjsb.airframe.variants import TRIM_ROTOR_IXX, variant_xml
    from fwjsb.plants.jsbsim.plant import InitialState, InnerLoopSettings, JSBSimPlant

    xml = variant_xml(variant_xml(aircraft_xml_path(aircraft), variant), rotor_ixx_kg_m2=TRIM_ROTOR_IXX)
    plant = JSBSimPlant(str(xml), 120.0, InnerLoopSettings(where="python"), physical_rotor=False)  # JSBSim's trim
    trim = plant.reset(InitialState(airspeed_mps=airspeed_mps, gamma_rad=math.radians(gamma_deg)))
    power_w = plant.power_state()[0]
    plant.fdm["fwjsb/ap/enabled"] = 0  # the open-loop airframe (linear_modes' notes)
    modes = tuple(m for m in linear_modes(plant.fdm) if m.name != "rotor")  # rotor: not a physical pole there
    return AircraftCondition(airspeed_mps, gamma_deg, math.degrees(trim.alpha_rad), trim.throttle, trim.elevator,
                             trim.thrust_n, power_w, modes)


def _mode_cell(m: Mode | None) -> str:
    if m is None:
        return "-"
    if m.frequency_rad_s == m.frequency_rad_s:  # oscillatory
        return f"{m.frequency_rad_s:.2f} rad/s, {m.damping:.2f}"
    if m.stable:
        return f"tau {m.time_constant_s:.3f} s"
    return f"unstable, doubles in {m.doubling_time_s:.1f} s"


def _by_name(c: AircraftCondition, name: str) -> Mode | None:
    return next((m for m in c.modes if m.name == name), None)


NAMES = ("short period", "phugoid", "dutch roll", "roll subsidence", "spiral")


def text(c: AircraftCondition, aircraft: str, variant: str) -> str:
    lines = [f"{aircraft} ({variant}) trimmed at {c.airspeed_mps:g} m/s, gamma {c.gamma_deg:g} deg: alpha "
             f"{c.alpha_deg:.2f} deg, throttle {c.throttle:.3f}, elevator trim {c.elevator:+.3f}, thrust "
             f"{c.thrust_n:.2f} N, electrical power {c.power_w:.0f} W", "modes (open loop):"]
    for m in c.modes:
        lines.append(f"  {m.name:16s} {_mode_cell(m):32s} dominant: {', '.join(m.dominant_states)}")
    return "\n".join(lines)


def envelope_table(aircraft: str = "uav3kg") -> str:
    rows = ["| variant | airspeed (m/s) | alpha (deg) | throttle | power (W) | " + " | ".join(NAMES) + " |",
            "|---|---:|---:|---:|---:|" + "---|" * len(NAMES)]
    for variant in ("realistic", "paper_inertia"):
        for v in ENVELOPE_MPS:
            c = condition(aircraft, variant, v)
            rows.append(f"| {variant} | {v:g} | {c.alpha_deg:.1f} | {c.throttle:.3f} | {c.power_w:.0f} | "
                        + " | ".join(_mode_cell(_by_name(c, n)) for n in NAMES) + " |")
    return "\n".join(rows) + f"\n\nApproximate ranges for small fixed-wing UAVs (several sources, not one): {TYPICAL}."
