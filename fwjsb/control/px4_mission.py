"""PX4's fixed-wing mission mode in the fwjsb frame: the Navigator's waypoint switching and the geometry the position
controller hands NPFG on each leg.

Written from the PX4-Autopilot source, not copied from it:
- `PX4Mission` walks NAV_WAYPOINT items as the Navigator does in AUTO_MISSION. MissionBlock::position_achieved
  (src/modules/navigator/mission_block.cpp; is_mission_item_reached in older trees) reaches a fixed-wing
  NAV_CMD_WAYPOINT when the horizontal distance to it is at most the acceptance radius (and the altitude within
  NAV_FW_ALT_RAD, which these altitude-hold flights always are). That is the only test: a fixed-wing waypoint has no
  "passed it" or finish-line check and no rejection (ArduPlane's Plane::verify_nav_wp has both). The mission then
  moves on: the reached item becomes the previous setpoint and the next one the current (MissionBase::
  setActiveMissionItems), so each leg starts at the item just reached.
- `acceptance_radius_m` is Navigator::get_acceptance_radius (navigator_main.cpp): the larger of the item's radius and
  the position controller's published one, which FixedwingPositionControl::status_publish sets to
  NPFG::switchDistance(500) = min(500, NPFG_SW_DST_MLT e_b) (npfg.cpp; DirectionalGuidance::switchDistance in 2025
  trees: e_b the track-error bound of the last guidance step; fwjsb.control.npfg.NPFG.switch_distance_m).
- `navigate_waypoints` is FixedWingModeManager::navigateWaypoints (src/modules/fw_mode_manager, 2025; the same test
  in FixedwingPositionControl before it) with navigateWaypoint and navigateLine; `navigate_loiter` is
  FixedWingModeManager::navigateLoiter. Each returns what NPFG takes (DirectionalGuidance::guideToPath): the point on
  the path, the unit tangent there, the curvature.
- `npfg_lookahead_m` and the use of fwjsb/control/mission_plan.py's mission_waypoints are fwjsb's own (below).

Equations (positions (north, east) in m):

    switch distance  d_sw = min(500 m, NPFG_SW_DST_MLT e_b), e_b = Vg NPFG_PERIOD NPFG_DAMPING (adapted period)
    acceptance       r = max(NAV_ACC_RAD, d_sw)                                        (get_acceptance_radius)
    reached          |P - current|_xy <= r                                               (position_achieved)
    leg A -> B       |AB| < eps: fly to B; AB.(P - A) < -eps and |P - A| > d_sw: fly to A (in front of the leg);
                     AB.(P - B) > eps: fly back to B (past the end); else the line AB   (navigateWaypoints)
    fly to W         tangent (W - P) / |W - P|, point W, curvature 0: NPFG's bearing is then straight at W
                                                                                          (navigateWaypoint)
    line AB          tangent AB / |AB|, point A + ((P - A).t) t, curvature 0               (navigateLine)

Choices where PX4 leaves it to the user or to the moment:
- The items' own acceptance radius (MAV_CMD_NAV_WAYPOINT param2) is NAV_ACC_RAD, so a leg switches at
  max(NAV_ACC_RAD, d_sw): Navigator::get_acceptance_radius(), the Navigator's radius for an item without its own. An
  item uploaded with param2 = 0 is switched at d_sw alone while the controller's status is fresh (position_achieved
  falls back to NAV_ACC_RAD only below NAV_EPSILON_POSITION): the same switch wherever d_sw exceeds NAV_ACC_RAD,
  as at the retuned 6 s period (d_sw = 0.32 x 13 x 4.2 = 17.5 m against 10 m).
- navigateWaypoints as FixedWingModeManager (2025) has it. Older trees' NPFG::navigateWaypoints (npfg.cpp) handled
  the start differently: in front of A it flew straight at A only while that bearing was shallower than the one to
  the line, with no switch-distance test; the two differ only before the first leg is joined.
- The Navigator checks after the position controller's step, with the switch distance that step published; the new
  leg is flown from the next step. Before the first step, the bound is taken at the nominal period.
- The flight starts on the first leg (item 0 reached, item 1 current: `start_on_leg`), as l1_tecs does, not flying
  to the path's start point.
- After the last item of an open path the mission is over and the Navigator loiters at it (MissionBlock::
  set_loiter_item: NAV_CMD_LOITER_UNLIMITED, NAV_LOITER_RAD 80 m, positive clockwise): `complete`, flown with
  navigate_loiter. A closed path loops (a DO_JUMP repeated forever), as ArduPlaneMission does.

Where the mission comes from: fwjsb/control/mission_plan.py's mission_waypoints, the rule l1_tecs's missions use, with
NPFG's own look-ahead distance in L1's place, not ArduPlane's L1 (a PX4 user's mission should not depend on
NAVL1_PERIOD). NPFG's look-ahead angle near the path is lambda ~ pi/2 - pi e / e_b, so the track converges as
de/dt = -Vg sin(pi e / e_b): the linear law of a pure-pursuit point e_b / pi ahead, the role L1 plays for ArduPlane
(and e_b / pi = NPFG_DAMPING NPFG_PERIOD Vg / pi is L1's own formula, NAVL1_DAMPING NAVL1_PERIOD Vg / pi). The
rule's two arguments (the leg outlasts the switch one look-ahead before its end, the polygon's sagitta stays small)
carry over as they are: PX4 switches at d_sw = 0.32 e_b = 1.005 e_b / pi, one look-ahead, as ArduPlane switches at
L1 before a 90 deg turn. Retuned (6 s, 0.7, 12.87 m/s): 17.2 m, legs of <= 25.8 m; ArduPlane's L1 is 18.4 m.

Left out: per-item acceptance radii, loiter, land and takeoff items, the altitude first-order hold between items
(control_auto_position; the scenarios here hold one altitude), the switch to a loiter when laterally close but not
at altitude (handle_setpoint_type), MIS_* mission-start logic, and geodetic (lat/lon) rounding.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import NamedTuple

from fwjsb.control.mission_plan import loop_restart_index
from fwjsb.control.npfg import NPFGParams, time_constant_s, track_error_bound_m

Vec = tuple[float, float]  # (north, east)

NAV_ACC_RAD_DEFAULT_M = 10.0  # navigator_params.c NAV_ACC_RAD
NAV_LOITER_RAD_DEFAULT_M = 80.0  # navigator_params.c NAV_LOITER_RAD (positive: clockwise)
# FixedwingPositionControl / FixedWingModeManager call switchDistance(500.0f): the cap on the switch distance
SWITCH_DISTANCE_CAP_M = 500.0
FLT_EPSILON = 1.1920929e-07  # float.h: navigateWaypoints' tolerances on the dot products and the leg length
# FixedWingModeManager::navigateLoiter: closer to the centre than this, the radial direction is taken from the motion
LOITER_CENTRE_M = 0.1

NAV_LINE = 0  # navigateLine: on the leg
NAV_TO_START = 1  # navigateWaypoint(A): in front of the leg's start, farther than the switch distance
NAV_TO_END = 2  # navigateWaypoint(B): past the leg's end (or a zero-length leg)
NAV_LOITER = 3  # navigateLoiter: the mission is over, loitering at its last item


class PathSetpoint(NamedTuple):
    """What NPFG takes (DirectionalGuidance::guideToPath): the point on the path, the unit tangent, the curvature."""

    point_ne: Vec
    unit_tangent_ne: Vec
    curvature_per_m: float
    nav: int  # NAV_LINE, NAV_TO_START, NAV_TO_END, NAV_LOITER


def npfg_lookahead_m(params: NPFGParams, ground_speed_mps: float) -> float:
    """NPFG's look-ahead distance for planning legs: e_b / pi at the nominal period (module docstring)."""
    return track_error_bound_m(ground_speed_mps, time_constant_s(params.period_s, params.damping)) / math.pi


def acceptance_radius_m(nav_acc_rad_m: float, switch_distance_m: float) -> float:
    """Navigator::get_acceptance_radius: the item's radius (NAV_ACC_RAD) or the controller's, whichever is larger."""
    return max(nav_acc_rad_m, switch_distance_m)


def _unit(v: Vec) -> Vec:
    size = math.hypot(v[0], v[1])
    return (v[0] / size, v[1] / size)


def navigate_waypoint(waypoint_ne: Vec, pos_ne: Vec, fallback_tangent_ne: Vec, nav: int) -> PathSetpoint:
    """FixedWingModeManager::navigateWaypoint: a path through the waypoint pointing at it from here. On the waypoint
    itself PX4 keeps its last command; fwjsb then flies `fallback_tangent_ne` through it (a measure-zero case)."""
    to_wp = (waypoint_ne[0] - pos_ne[0], waypoint_ne[1] - pos_ne[1])
    tangent = _unit(to_wp) if math.hypot(*to_wp) >= FLT_EPSILON else fallback_tangent_ne
    return PathSetpoint(waypoint_ne, tangent, 0.0, nav)


def navigate_waypoints(a_ne: Vec, b_ne: Vec, pos_ne: Vec, switch_distance_m: float) -> PathSetpoint:
    """FixedWingModeManager::navigateWaypoints: the leg A -> B as NPFG flies it (module docstring)."""
    ab = (b_ne[0] - a_ne[0], b_ne[1] - a_ne[1])
    ap = (pos_ne[0] - a_ne[0], pos_ne[1] - a_ne[1])
    bp = (pos_ne[0] - b_ne[0], pos_ne[1] - b_ne[1])
    if math.hypot(*ab) < FLT_EPSILON:  # the two items on top of each other: fly to the one
        return navigate_waypoint(b_ne, pos_ne, (1.0, 0.0), NAV_TO_END)
    t = _unit(ab)
    if ab[0] * ap[0] + ab[1] * ap[1] < -FLT_EPSILON and math.hypot(*ap) > switch_distance_m:
        return navigate_waypoint(a_ne, pos_ne, t, NAV_TO_START)
    if ab[0] * bp[0] + ab[1] * bp[1] > FLT_EPSILON:  # a safety net: the Navigator should have switched before
        return navigate_waypoint(b_ne, pos_ne, t, NAV_TO_END)
    along = ap[0] * t[0] + ap[1] * t[1]  # navigateLine: the projection on the leg
    return PathSetpoint((a_ne[0] + along * t[0], a_ne[1] + along * t[1]), t, 0.0, NAV_LINE)


def navigate_loiter(centre_ne: Vec, radius_m: float, clockwise: bool, pos_ne: Vec,
                    ground_vel_ne: Vec) -> PathSetpoint:
    """FixedWingModeManager::navigateLoiter: the radial projection on the circle, the tangent in the loiter's
    direction, curvature +-1/R (positive clockwise). fwjsb's Circle.geometry at the closest point is the same
    formula, which is why npfg_tecs flies a circle path through it unchanged."""
    d = 1.0 if clockwise else -1.0
    r = (pos_ne[0] - centre_ne[0], pos_ne[1] - centre_ne[1])
    if math.hypot(*r) >= LOITER_CENTRE_M:
        radial = _unit(r)
    elif math.hypot(*ground_vel_ne) >= LOITER_CENTRE_M:  # at the centre: the direction of motion
        radial = _unit(ground_vel_ne)
    else:  # at rest at the centre: north
        radial = (1.0, 0.0)
    point = (centre_ne[0] + radius_m * radial[0], centre_ne[1] + radius_m * radial[1])
    return PathSetpoint(point, (-d * radial[1], d * radial[0]), d / radius_m, NAV_LOITER)


class MissionStep(NamedTuple):
    """One call of PX4Mission.update (units in the names)."""

    target_index: int  # the current item's index (the one the switch was checked against)
    wp_distance_m: float  # horizontal distance to it
    acceptance_m: float  # max(NAV_ACC_RAD, the switch distance)
    reached: bool  # the item was reached on this call: the next leg is flown from the next step
    complete: bool  # the last item of an open mission is done: the Navigator loiters at it


class PX4Mission:
    """The Navigator's NAV_WAYPOINT sequencing over `waypoints` ((north, east) m): the previous and current item.

    Fly `leg()` (previous, current) with navigate_waypoints, then call `update` with the position and the switch
    distance that guidance step published. `loop=True` repeats the mission forever (through the second item when the
    last repeats the first). A new mission starts on its first leg (`start_on_leg(1)`)."""

    def __init__(self, waypoints: Iterable[Vec], nav_acc_rad_m: float = NAV_ACC_RAD_DEFAULT_M, loop: bool = False,
                 loiter_radius_m: float = NAV_LOITER_RAD_DEFAULT_M):
        pts = tuple((float(p[0]), float(p[1])) for p in waypoints)
        if len(pts) < 2:
            raise ValueError(f"waypoints: need at least two, got {len(pts)}")
        if not all(math.isfinite(c) for p in pts for c in p):
            raise ValueError("waypoints: must be finite numbers")
        if not (math.isfinite(nav_acc_rad_m) and nav_acc_rad_m > 0.0):
            raise ValueError(f"nav_acc_rad_m: must be > 0, got {nav_acc_rad_m}")
        if not (math.isfinite(loiter_radius_m) and loiter_radius_m != 0.0):
            raise ValueError(f"loiter_radius_m: must be a nonzero number, got {loiter_radius_m}")
        self.waypoints = pts
        self.nav_acc_rad_m = float(nav_acc_rad_m)
        self.loiter_radius_m = float(loiter_radius_m)
        self.loop = bool(loop)
        self.loop_to = loop_restart_index(pts) if self.loop else 0
        self.start_on_leg(1)

    def start_on_leg(self, index: int) -> None:
        """The state just after item index - 1 was reached: previous = item index - 1, current = item index."""
        if not 1 <= index < len(self.waypoints):
            raise ValueError(f"index: must be in 1..{len(self.waypoints) - 1}, got {index}")
        self.previous_index, self.target_index = index - 1, index
        self.complete = False
        self.laps = 0

    def leg(self) -> tuple[Vec, Vec]:
        """(previous item, current item): the leg navigate_waypoints flies now."""
        return self.waypoints[self.previous_index], self.waypoints[self.target_index]

    def loiter(self) -> tuple[Vec, float, bool]:
        """(centre, radius, clockwise) of the loiter after the mission: at the last item, NAV_LOITER_RAD."""
        return self.waypoints[self.target_index], abs(self.loiter_radius_m), self.loiter_radius_m > 0.0

    def update(self, pos_ne: Vec, switch_distance_m: float) -> MissionStep:
        """One Navigator check (MissionBlock::position_achieved) after a guidance step that published
        `switch_distance_m`; on reaching the item, the next becomes current."""
        distance = math.dist((float(pos_ne[0]), float(pos_ne[1])), self.waypoints[self.target_index])
        acceptance = acceptance_radius_m(self.nav_acc_rad_m, switch_distance_m)
        if self.complete:
            return MissionStep(self.target_index, distance, acceptance, False, True)
        index = self.target_index
        reached = distance <= acceptance
        if reached:
            following = index + 1 if index + 1 < len(self.waypoints) else (self.loop_to if self.loop else None)
            if following is None:
                self.complete = True
            else:
                self.laps += following <= index
                self.previous_index, self.target_index = index, following
        return MissionStep(index, distance, acceptance, reached, self.complete)
