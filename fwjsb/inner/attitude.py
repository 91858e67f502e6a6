"""Which attitude controllers fly a law's bank and pitch: the scenario's controller.attitude.

`fwjsb` is fwjsb's own pair (aileron_from_bank.py and elevator_from_pitch.py, gains from design.py), which also runs
inside JSBSim; `ardupilot` and `px4` are the autopilots' own (ardupilot_attitude.py, px4_attitude.py), in Python. A
new family is one file plus one entry in FAMILIES.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

from fwjsb.airframe.model import Airframe
from fwjsb.core.errors import InputError
from fwjsb.inner.ardupilot_attitude import ArduPilotAttitude, ardupilot_params
from fwjsb.inner.design import ROLL_DAMPING, roll_frequency_rad_s
from fwjsb.inner.px4_attitude import Px4Attitude, px4_params

FWJSB = "fwjsb"


class Family(NamedTuple):
    # (airframe, qbar_ref_pa, dt_s, bank_limit_rad, roll_time_constant_s) -> the controller pair
    build: Callable[..., object]
    # controller.roll_time_constant_s -> the roll angle loop's time constant
    roll_time_constant_s: Callable[[float | None], float]


def _ardupilot(airframe: Airframe, qbar_ref_pa: float, dt_s: float, bank_limit_rad: float, roll_tc_s):
    return ArduPilotAttitude(ardupilot_params(airframe, qbar_ref_pa, bank_limit_rad, roll_tc_s), dt_s)


def _px4(airframe: Airframe, qbar_ref_pa: float, dt_s: float, bank_limit_rad: float, roll_tc_s):
    return Px4Attitude(px4_params(airframe, qbar_ref_pa, roll_tc_s), dt_s)


FAMILIES = {
    "ardupilot": Family(_ardupilot, lambda tc: 0.5 if tc is None else tc),  # RLL2SRV_TCONST
    "px4": Family(_px4, lambda tc: 0.4 if tc is None else tc),  # FW_R_TC
}


def family_name(attitude: str | None) -> str:
    """controller.attitude with its default: null is fwjsb's own loops."""
    return FWJSB if attitude is None else attitude


def is_autopilot(attitude: str | None) -> bool:
    """Does an autopilot's pair fly (controller.attitude ardupilot or px4), not fwjsb's own loops?"""
    return family_name(attitude) != FWJSB


def check_placement(attitude: str | None, inner_loops: str | None, elevator_mode: str) -> None:
    """An autopilot's pair runs in Python and tracks a pitch: refused (one located line) inside JSBSim
    (inner_loops: jsbsim) and with the paper's torque (elevator: tau). The scenario's check and the plant's share it."""
    if not is_autopilot(attitude):
        return
    name = family_name(attitude)
    if inner_loops == "jsbsim":
        raise InputError("controller.inner_loops", f"the {name} attitude controllers run in Python only: use "
                         "inner_loops: python (or null)")
    if elevator_mode == "tau":
        raise InputError("controller.attitude", f"{name}'s pitch controller tracks a pitch; elevator: tau realises the "
                         "paper's torque instead: use elevator: theta")


def build_attitude(attitude: str | None, airframe: Airframe, qbar_ref_pa: float, dt_s: float, bank_limit_rad: float,
                   roll_time_constant_s: float | None):
    """The autopilot's controller pair (reset(), update(phi_cmd, theta_cmd, phi, theta, p, q, EAS, EAS2TAS) ->
    (aileron, elevator)), or None for fwjsb's own loops, which the plant runs as it always has."""
    name = family_name(attitude)
    if name == FWJSB:
        return None
    if name not in FAMILIES:
        raise InputError("controller.attitude", f"must be {FWJSB}, {', '.join(FAMILIES)} or null, got {name!r:.40}")
    return FAMILIES[name].build(airframe, qbar_ref_pa, dt_s, bank_limit_rad, roll_time_constant_s)


def roll_time_constant_s(attitude: str | None, designed_for_s: float | None) -> float:
    """The roll loop's first-order time constant: the autopilot's angle-loop constant, or fwjsb's loop's equivalent
    2 zeta / w (design.py; designed for controller.roll_time_constant_s when it is set)."""
    name = family_name(attitude)
    if name == FWJSB:
        return 2.0 * ROLL_DAMPING / roll_frequency_rad_s(designed_for_s)
    return FAMILIES[name].roll_time_constant_s(designed_for_s)
