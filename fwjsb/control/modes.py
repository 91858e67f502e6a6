"""The paper's law as a scenario names it: its `controller:` block, its two modes, and how it is built.

`paper`: the law as printed, with the paper's Sec. IV gains (and the choices docs/paper-choices.md lists
where the paper is silent). `practical`: the named changes of docs/practical-changes.md, each a switch
a scenario can turn off again (`controller.changes.<name>: ...`) to measure what it does.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Literal

from pydantic import Field

from fwjsb.control.flores import (
    FLORES_METRICS,
    AirplaneConstants,
    FloresController,
    FloresGains,
    PracticalChanges,
    Reference,
)
from fwjsb.control.law import LawSetup, LawSpec
from fwjsb.core.errors import InputError
from fwjsb.core.spec import Flag, Number, Section, num


class FloresGainsSpec(Section):
    """Overrides of the law's gains (null: the mode's default; docs/practical-changes.md)."""

    k_v: Number | None = num(None, ge=1e-3, le=1e4, tune=(0.5, 20.0, "log"))
    k_gamma: Number | None = num(None, ge=1e-3, le=1e4, tune=(0.2, 10.0, "log"))
    k_theta1: Number | None = num(None, ge=1e-3, le=1e4, tune=(2.0, 50.0, "log"))
    k_theta2: Number | None = num(None, ge=1e-3, le=1e4, tune=(1.0, 20.0, "log"))
    k_s: Number | None = num(None, ge=1e-3, le=1e4, tune=(0.5, 10.0, "log"))
    k_omega: Number | None = num(None, ge=1e-3, le=1e4, tune=(2.0, 60.0, "log"))
    psi_a_deg: Number | None = num(None, ge=0.1, le=90.0, tune=(30.0, 88.0, "linear"))
    k_delta_per_m: Number | None = num(None, ge=1e-5, le=100.0, tune=(0.005, 0.2, "log"))


class ChangesSpec(Section):
    """Overrides of the practical changes (null: the mode's default)."""

    signed_thrust: Flag | None = None
    alpha_from_lift_slope: Flag | None = None
    turn_compensation: Flag | None = None
    cross_term_weight: Number | None = num(None, ge=0.0, le=10.0)
    heading_gain: Number | None = num(None, ge=0.0, le=100.0)
    course_and_ground_speed: Flag | None = None
    cross_track_integral: Number | None = num(None, ge=0.0, le=10.0)


class FloresSpec(LawSpec):
    """controller.law: flores, the paper's full controller (the default)."""

    law: Literal["flores"] = "flores"
    mode: Literal["paper", "practical"] = "paper"
    sign: Literal["exact", "tanh"] | None = num(None, doc="null: exact in paper mode, tanh in practical")
    sign_epsilon: Number = num(0.05, ge=1e-4, le=10.0)
    elevator: Literal["theta", "tau"] = num("theta", doc="6-DOF: track theta_d, or realise the paper's tau")
    gains: FloresGainsSpec = Field(default_factory=FloresGainsSpec)
    changes: ChangesSpec = Field(default_factory=ChangesSpec)

    def gain_values(self, scenario, airframe, airspeed_ref_mps: float) -> dict[str, float]:
        g, _ = controller_settings(self, scenario.limits)
        return {"k_v": g.k_v, "k_gamma": g.k_gamma, "k_theta1": g.k_theta1, "k_theta2": g.k_theta2, "k_s": g.k_s,
                "k_omega": g.k_omega, "psi_a_deg": math.degrees(g.psi_a), "k_delta_per_m": g.k_delta}

    @property
    def elevator_mode(self) -> str:
        return self.elevator

    @property
    def label(self) -> str:
        return f"flores, {self.mode} mode"

PAPER_GAINS = FloresGains()
PAPER_CHANGES = PracticalChanges()

# k_v 50 (a 20 ms speed time constant) needs a lag-free thrust; the propeller's ~0.3 s lag wants ~2.
# k_delta sets the outer path bandwidth (~ v psi_a k_delta); a bank-limited airframe wants ~0.3 rad/s.
# alpha_d stays 3 deg below the stall of uav3kg (15 deg).
PRACTICAL_GAINS = replace(FloresGains(), k_v=2.0, k_gamma=1.0, k_delta=0.025, sign="tanh",
                          alpha_min_rad=math.radians(-5.0), alpha_max_rad=math.radians(12.0))
PRACTICAL_CHANGES = PracticalChanges(
    signed_thrust=True,
    alpha_from_lift_slope=True,
    turn_compensation=True,
    cross_term_weight=0.0,
    heading_gain=1.0,
    course_and_ground_speed=True,
    cross_track_integral=0.05,
)


def controller_settings(controller, limits) -> tuple[FloresGains, PracticalChanges]:
    """Gains and switches for a scenario's `controller:` and `limits:` blocks."""
    practical = controller.mode == "practical"
    gains = PRACTICAL_GAINS if practical else PAPER_GAINS
    changes = PRACTICAL_CHANGES if practical else PAPER_CHANGES
    g = controller.gains
    updates = {k: getattr(g, k) for k in ("k_v", "k_gamma", "k_theta1", "k_theta2", "k_s", "k_omega")
               if getattr(g, k) is not None}
    if g.psi_a_deg is not None:
        updates["psi_a"] = math.radians(g.psi_a_deg)
    if g.k_delta_per_m is not None:
        updates["k_delta"] = g.k_delta_per_m
    if controller.sign is not None:
        updates["sign"] = controller.sign
    updates["sign_epsilon"] = controller.sign_epsilon
    if limits.thrust_max_n is not None:
        updates["thrust_max_n"] = limits.thrust_max_n
    if limits.alpha_min_deg is not None:
        updates["alpha_min_rad"] = math.radians(limits.alpha_min_deg)
    if limits.alpha_max_deg is not None:
        updates["alpha_max_rad"] = math.radians(limits.alpha_max_deg)
    gains = replace(gains, **updates)
    ch = controller.changes
    changes = replace(changes, **{k: getattr(ch, k) for k in PracticalChanges.__dataclass_fields__
                                  if getattr(ch, k) is not None})
    return gains, changes


def check(sc) -> None:
    """The gains as the flight will build them: a limit given alone meets the mode's other limit here."""
    try:
        controller_settings(sc.controller, sc.limits)
    except ValueError as e:
        key = "limits.alpha_min_deg" if "alpha" in str(e) else "controller.gains"
        raise InputError(key, f"with the {sc.controller.mode} mode's defaults: {e}") from None


def build(setup: LawSetup) -> FloresController:
    sc = setup.scenario
    gains, changes = controller_settings(sc.controller, sc.limits)
    ref = sc.references
    reference = Reference(setup.airspeed_ref_mps, math.radians(ref.gamma_deg), ref.altitude_hold_m,
                          math.radians(ref.altitude_gain_deg_per_m), math.radians(ref.gamma_limit_deg))
    af = setup.airframe
    return FloresController(setup.path, reference, af, AirplaneConstants(af.mass_kg, af.iyy_kg_m2), setup.dt_s,
                            gains, changes, sc.initial.s0_m)


METRICS = FLORES_METRICS
