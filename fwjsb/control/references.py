"""What every law flies to, besides the path: the airspeed to hold and the altitude to be at.

Both are read from the scenario's `references:` block; the loop records them and the common metrics measure every
law against them (fwjsb/evaluation/metrics.py).
"""

from __future__ import annotations

import math

from fwjsb.airframe.model import Airframe


def design_airspeed_mps(scenario, airframe: Airframe) -> float:
    """v_d of a scenario (fwjsb.scenario.Scenario): given, or the paper's V_d = sqrt(m g / (C_L c)) with
    c = rho S / 2 (Sec. IV).

    The paper's C_L is 0.96; with a realistic lift slope that is the edge of the stall, not the best-L/D
    alpha of 6 deg it claims. By default C_L is the aircraft's C_L at its best-L/D alpha
    (docs/paper-choices.md).
    """
    ref = scenario.references
    if ref.airspeed_mps is not None:
        return ref.airspeed_mps
    cl = ref.cl_design
    if cl is None:
        cl = float(airframe.cl_static(airframe.best_lift_to_drag_alpha_rad()))
    return airframe.level_flight_airspeed_mps(cl)


def altitude_demand_m(references, h0_m: float, airspeed_ref_mps: float, t_s):
    """The altitude a flight is to be at, at time t_s (a float or an array): references.altitude_hold_m, or, without
    one, the start altitude climbing at references.gamma_deg at the reference airspeed (the paper's constant gamma_d).
    The autopilots' TECS demands it; altitude_rms_m measures every law against it."""
    if references.altitude_hold_m is not None:
        return references.altitude_hold_m + 0.0 * t_s
    return h0_m + airspeed_ref_mps * math.sin(math.radians(references.gamma_deg)) * t_s
