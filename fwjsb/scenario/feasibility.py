"""Can the airplane fly what the scenario asks? Warnings that `validate`, `run` and `check` print before flying.

A scenario can be valid and still ask for something the airframe cannot do. Two such cases mislead silently:

- A turn tighter than the airplane can hold. In a coordinated turn at bank phi the turn radius over the ground
  is R = Vg^2 / (g tan phi); the tightest the airplane can hold in steady wind is at the worst-case ground speed,
  Vg = v_d + |horizontal wind| (flying downwind), at the bank limit. A path turning tighter than that pins the bank
  at its limit and the tracking numbers say more about the limit than about the law.
- A closest-point start (`initial.s0_m: null`) that lands on a later leg of a polyline: the legs before it are
  never flown.

The point-mass plant turns at any rate (omega is its input): only the second check applies to it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

from fwjsb.airframe.model import G0


@dataclass(frozen=True)
class TurnLimit:
    airspeed_mps: float
    ground_speed_max_mps: float
    bank_limit_deg: float
    radius_min_m: float  # the tightest steady turn the airplane can hold


def turn_limit(sc, v_d: float) -> TurnLimit:
    wind = sc.environment.wind_vector_ned_mps
    vg = v_d + math.hypot(wind[0], wind[1])
    bank = sc.limits.bank_deg
    return TurnLimit(v_d, vg, bank, vg * vg / (G0 * math.tan(math.radians(bank))))


def infeasible_turn(sc, v_d: float) -> str | None:
    """A sentence naming the place and the numbers if the path turns tighter than the airplane can hold."""
    if sc.plant != "jsbsim":
        return None
    path = sc.path.build()
    radius, s = path.tightest_turn()
    limit = turn_limit(sc, v_d)
    if not radius < limit.radius_min_m:
        return None
    x, y = path.point(s)
    wind = sc.environment.wind_vector_ned_mps
    in_wind = f" in {math.hypot(wind[0], wind[1]):g} m/s of wind" if any(wind[:2]) else ""
    return (f"path: turns with radius {radius:.1f} m at s = {s:.0f} m (x {x:.0f} m, y {y:.0f} m), tighter than the "
            f"airplane can hold: {limit.radius_min_m:.1f} m at ground speed up to {limit.ground_speed_max_mps:.1f} "
            f"m/s{in_wind} and the {limit.bank_limit_deg:g} deg bank limit (R = Vg^2 / (g tan phi_max))")


def skipped_legs(sc) -> str | None:
    joins_at_s0 = sc.controller.joins_at_s0
    if sc.initial.s0_m is not None and joins_at_s0:
        return None
    path = sc.path.build()
    s0 = path.closest_s(sc.initial.x_m, sc.initial.y_m)
    leg, legs = path.leg_of(s0)
    if leg <= 1:
        return None
    where = f"s = {s0:.0f} m on leg {leg} of {legs}: legs 1-{leg - 1} are never flown"
    if joins_at_s0:
        return f"initial.s0_m: null starts at the closest point, {where} (set initial.s0_m: 0 to fly the whole path)"
    return (f"initial: {sc.controller.law} joins the path at its closest point, {where} (start nearer the path's "
            "start; initial.s0_m is the paper's law's)")


class Warnings(NamedTuple):
    turn: str | None  # the path turns tighter than the airplane can hold (check reports it as INFEASIBLE)
    skipped_legs: str | None

    def lines(self) -> list[str]:
        return [w for w in self if w]


def warnings(sc, v_d: float) -> Warnings:
    return Warnings(infeasible_turn(sc, v_d), skipped_legs(sc))
