"""ArduPlane's AUTO-mode waypoint sequencing, the L1 turn distance and loiter radius correction, in the fwjsb frame.

Written from the ArduPilot source, not copied from it:
- `ArduPlaneMission` walks a list of NAV_WAYPOINT commands as AUTO mode does: Plane::verify_nav_wp
  (ArduPlane/commands_logic.cpp) decides when the target is done; AP_Mission::update then starts the next command at
  once (advance_current_nav_cmd), whose Plane::do_nav_wp -> Plane::set_next_WP (ArduPlane/commands.cpp) moves the old
  target into prev_WP_loc; Plane::setup_turn_angle (ArduPlane/navigation.cpp, with AP_Mission::
  get_next_ground_course_cd) measures the turn at the new target.
- `turn_distance_m` is AP_L1_Control::turn_distance (both overloads), `loiter_radius_m` is AP_L1_Control::loiter_radius,
  `line_path_proportion` / `past_finish_line` are Location::line_path_proportion / past_interval_finish_line
  (libraries/AP_Common/Location.cpp), `l1_distance_m` is the L1 distance update_waypoint computes.
- The waypoint list itself comes from fwjsb's own rule, shared with PX4's missions: fwjsb/control/mission_plan.py
  (`mission_waypoints`, with L1 as the look-ahead distance).

Equations (positions (north, east) in m; bearings from north, clockwise; a turn angle is positive to the right):

    L1 distance   L1 = max(zeta P max(Vg, 0.1) / pi, dist_min)                         (update_waypoint)
    turn angle    turn = wrap_180(bearing(next -> following) - bearing(prev -> next)); 90 deg when no waypoint
                  follows                                                              (setup_turn_angle)
    acceptance    d = min(WP_RADIUS EAS2TAS^2, L1) min(|turn|, 90 deg) / 90 deg        (turn_distance)
    finish line   p(P; A, B) = (B - A).(P - A) / |B - A|^2, and p = 1 when |B - A|^2 < 0.001 m^2
                                                                                       (line_path_proportion)
    done          |P - next| <= d ("Reached waypoint") or p(P; prev, next) >= 1 ("Passed waypoint")
                                                                                       (verify_nav_wp)
    switch        prev <- next and cross-track, except on the first leg after entering AUTO (Mode::enter clears
                  next_wp_crosstrack): prev <- P, no cross-track; and prev <- P whenever P is already past the new
                  leg's finish line; then next <- the following waypoint              (set_next_WP)
    L1 line       update_waypoint(prev, next) when cross-tracking, update_waypoint(P, next) when not (verify_nav_wp)

So a corner is cut: the next leg starts up to min(WP_RADIUS, L1) before a turn of 90 deg or more (WP_RADIUS defaults
to 90 m, so in practice L1), proportionally less for a gentler one, and a straight-through waypoint (turn 0) switches
only at its finish line. The last waypoint (nothing follows: turn 90 deg) completes L1 before it.

Timing: ArduPlane runs this at 10 Hz (navigate in the scheduler). verify_nav_wp calls update_waypoint on the current
leg before it checks, so a switch takes effect from the next call: `ArduPlaneMission.update` returns the leg to fly
on this call and reports the switch it made after it (`event`).

Left out on purpose: WP_MAX_RADIUS (default 0, which disables it), the per-command pass-by and acceptance radius
(NAV_WAYPOINT p1, default 0), every other mission command (loiter, land, takeoff), DO_JUMP repeat counts
(`loop=True` is a DO_JUMP repeated forever), MIS_RESTART, the RTL that AUTO switches to when the mission ends
(Plane::exit_mission_callback; here only `complete` is set), the quadplane waypoint radius, and Location's integer
(1e-7 deg, cm) rounding.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import NamedTuple

from fwjsb.control.l1 import G_MPS2, VG_MIN_WAYPOINT_MPS, L1Params
from fwjsb.control.mission_plan import loop_restart_index

Vec = tuple[float, float]  # (north, east)

WP_RADIUS_DEFAULT_M = 90.0  # ArduPlane/config.h WP_RADIUS_DEFAULT (parameter WP_RADIUS)
# AP_L1_Control::turn_distance(wp_radius, turn_angle): the full distance from 90 deg of turn on, linear below
TURN_DISTANCE_FULL_DEG = 90.0
# Plane::setup_turn_angle: the turn assumed when the mission cannot tell (no navigation command follows)
UNKNOWN_TURN_DEG = 90.0
# Location::line_path_proportion: a leg shorter than sqrt(0.001) m counts as already passed (proportion 1)
FINISH_LINE_MIN_D2_M2 = 0.001
# AP_L1_Control::loiter_radius: NAVL1_LIM_BANK is constrained to 0..89 deg
LOITER_BANK_LIMIT_MAX_DEG = 89.0

EVENT_NONE = 0
EVENT_REACHED = 1  # within the acceptance distance: verify_nav_wp's "Reached waypoint"
EVENT_PASSED = 2  # across the finish line: verify_nav_wp's "Passed waypoint"


def _bearing(a: Vec, b: Vec) -> float:
    # Location::get_bearing(_to): from north, clockwise. It computes pi/2 + atan2(-d_north, d_east), which is
    # atan2(d_east, d_north) except for two equal points, where it gives pi/2 (east): kept, as it feeds the turn
    # angle of the zero-length first leg when AUTO starts on the first waypoint.
    if b[0] == a[0] and b[1] == a[1]:
        return 0.5 * math.pi
    return math.atan2(b[1] - a[1], b[0] - a[0])


def _wrap_180_deg(angle_deg: float) -> float:
    return angle_deg - 360.0 * math.floor((angle_deg + 180.0) / 360.0)


def l1_distance_m(params: L1Params, ground_speed_mps: float) -> float:
    """The L1 distance AP_L1_Control::update_waypoint computes (and turn_distance then reads as _L1_dist):
    L1 = max(zeta P Vg / pi, dist_min), with Vg floored at 0.1 m/s. (update_waypoint also uses 0.1 m/s when flying
    backwards; a caller with that case passes the L1Output's l1_distance_m instead.)"""
    vg = max(float(ground_speed_mps), VG_MIN_WAYPOINT_MPS)
    return max(params.damping * params.period_s * vg / math.pi, params.dist_min_m)


def turn_distance_m(wp_radius_m: float, l1_dist_m: float, turn_angle_deg: float = TURN_DISTANCE_FULL_DEG,
                    eas2tas: float = 1.0) -> float:
    """AP_L1_Control::turn_distance(wp_radius, turn_angle): how far before a waypoint its leg counts as done.

    turn_distance(wp_radius) = min(wp_radius EAS2TAS^2, L1) is the distance for a 90 deg turn; the two-argument form
    keeps it from 90 deg on and scales it by |turn| / 90 deg below, so that a straight-through waypoint is not
    completed early."""
    distance_90 = min(wp_radius_m * eas2tas * eas2tas, l1_dist_m)
    turn = abs(turn_angle_deg)
    if turn >= TURN_DISTANCE_FULL_DEG:
        return distance_90
    return distance_90 * turn / TURN_DISTANCE_FULL_DEG


def line_path_proportion(pos_ne: Vec, a_ne: Vec, b_ne: Vec) -> float:
    """Location::line_path_proportion: how far along A->B the point is, as a fraction of |AB| (> 1 past B)."""
    ab = (b_ne[0] - a_ne[0], b_ne[1] - a_ne[1])
    d2 = ab[0] * ab[0] + ab[1] * ab[1]
    if d2 < FINISH_LINE_MIN_D2_M2:  # the two points are (nearly) the same: already there
        return 1.0
    return (ab[0] * (pos_ne[0] - a_ne[0]) + ab[1] * (pos_ne[1] - a_ne[1])) / d2


def past_finish_line(pos_ne: Vec, a_ne: Vec, b_ne: Vec) -> bool:
    """Location::past_interval_finish_line: past the line through B perpendicular to A->B."""
    return line_path_proportion(pos_ne, a_ne, b_ne) >= 1.0


def loiter_radius_m(radius_m: float, eas2tas: float = 1.0, airspeed_mps: float = 0.0, bank_limit_deg: float = 0.0,
                    g: float = G_MPS2, scaling_disabled: bool = False) -> float:
    """AP_L1_Control::loiter_radius: the radius update_loiter actually flies for a commanded one.

    update_loiter calls it first thing, on |radius|. With k = EAS2TAS^2, phi = NAVL1_LIM_BANK constrained to
    0..89 deg (default 0), a = g tan(phi) and V = TECS's target airspeed (AP_TECS::get_target_airspeed, an EAS;
    0 when there is no TECS):

        R k                 when phi = 0, V = 0 or a = 0 (plain altitude scaling; the default)
        R k                 when R_sl = V^2 / a > R (the limit says R cannot be flown at sea level: scale it anyway)
        max(R_sl k, R)      otherwise (the larger of the asked radius and the bank-limited radius at altitude)

    At EAS2TAS = 1 every branch gives R: the correction only acts where TAS exceeds EAS. `scaling_disabled` is
    AP_L1_Control::_disable_loiter_radius_scaling (set by follow_path in current versions): R unchanged.
    """
    radius = abs(float(radius_m))
    if scaling_disabled:
        return radius
    bank = min(max(float(bank_limit_deg), 0.0), LOITER_BANK_LIMIT_MAX_DEG)
    lateral_accel_sea_level = math.tan(math.radians(bank)) * g
    eas2tas_sq = eas2tas * eas2tas
    if bank == 0.0 or airspeed_mps == 0.0 or lateral_accel_sea_level == 0.0:
        return radius * eas2tas_sq
    sea_level_radius = airspeed_mps * airspeed_mps / lateral_accel_sea_level
    if sea_level_radius > radius:
        return radius * eas2tas_sq
    return max(sea_level_radius * eas2tas_sq, radius)


class MissionStep(NamedTuple):
    """One call of ArduPlaneMission.update (units in the names)."""

    a_ne: Vec  # the L1 line's start to fly now: prev_WP_loc when cross-tracking, else the aircraft's position
    b_ne: Vec  # the L1 line's end: next_WP_loc, the target waypoint
    prev_wp_ne: Vec  # prev_WP_loc (the finish line is drawn through b_ne across prev_wp_ne -> b_ne)
    target_index: int  # index of b_ne in the mission's waypoints
    wp_distance_m: float  # |P - b_ne|
    acceptance_m: float  # turn_distance(WP_RADIUS, turn_angle) at this call's L1 distance
    turn_angle_deg: float  # auto_state.next_turn_angle at b_ne, positive right
    event: int  # EVENT_NONE, or the check that completed b_ne on this call: EVENT_REACHED, EVENT_PASSED
    complete: bool  # the last waypoint is done (not looping): ArduPlane would now leave AUTO for RTL


class ArduPlaneMission:
    """AUTO mode's NAV_WAYPOINT sequencing over `waypoints` ((north, east) m), with its memory (prev/next waypoint,
    the cross-track flags, the turn angle at the target).

    Call `update` with the position and ground velocity every navigation step (ArduPlane: 10 Hz); fly the returned
    leg with L1Guidance.waypoint(pos, vel, step.a_ne, step.b_ne). The first call plays the entry into AUTO: the
    first waypoint is flown to straight from where the aircraft is (no cross-track), every later leg from the
    previous waypoint. `loop=True` makes a closed mission: after the last waypoint the first follows (the second,
    when the last repeats the first), as with a DO_JUMP repeated forever; the turn angle at the last waypoint is
    measured towards it (AP_Mission::get_next_nav_cmd follows the jump).
    """

    def __init__(self, waypoints: Iterable[Vec], l1: L1Params | None = None,
                 wp_radius_m: float = WP_RADIUS_DEFAULT_M, loop: bool = False, eas2tas: float = 1.0):
        pts = tuple((float(p[0]), float(p[1])) for p in waypoints)
        if not pts:
            raise ValueError("waypoints: need at least one")
        if not all(math.isfinite(c) for p in pts for c in p):
            raise ValueError("waypoints: must be finite numbers")
        if not (math.isfinite(wp_radius_m) and wp_radius_m >= 0.0):
            raise ValueError(f"wp_radius_m: must be >= 0, got {wp_radius_m}")
        if not (math.isfinite(eas2tas) and eas2tas > 0.0):
            raise ValueError(f"eas2tas: must be > 0, got {eas2tas}")
        self.waypoints = pts
        self.l1 = L1Params() if l1 is None else l1
        self.wp_radius_m = float(wp_radius_m)
        self.eas2tas = float(eas2tas)
        self.loop = bool(loop)
        self.loop_to = loop_restart_index(pts) if self.loop else 0
        self.reset()

    def reset(self) -> None:
        """Back to before the entry into AUTO: the next `update` starts the mission from its first waypoint."""
        self.started = False
        self.complete = False
        self.laps = 0  # times the loop went round (DO_JUMP taken)
        self.target_index = 0
        self.prev_wp_ne: Vec = (math.nan, math.nan)  # Plane::prev_WP_loc
        self.next_wp_ne: Vec = (math.nan, math.nan)  # Plane::next_WP_loc
        self.crosstrack = False  # auto_state.crosstrack: fly from prev_WP_loc (else from the current position)
        self.next_wp_crosstrack = False  # auto_state.next_wp_crosstrack; Mode::enter clears it
        self.turn_angle_deg = UNKNOWN_TURN_DEG  # auto_state.next_turn_angle

    def start_on_leg(self, index: int) -> None:
        """Begin mid-mission, on the leg from waypoint index - 1 to waypoint index, cross-tracking: the state AUTO is
        in just after completing waypoint index - 1 (set_next_WP with next_wp_crosstrack set). l1_tecs starts every
        path this way, so that a flight begins on the path's first leg instead of flying to its start point
        (which entering AUTO would do, `update` without this)."""
        if not 1 <= index < len(self.waypoints):
            raise ValueError(f"index: must be in 1..{len(self.waypoints) - 1}, got {index}")
        self.reset()
        self.started = True
        self.next_wp_ne = self.waypoints[index - 1]
        self.next_wp_crosstrack = True
        self._set_next_wp(index, self.next_wp_ne)

    def _following_index(self, index: int) -> int | None:
        # AP_Mission::get_next_nav_cmd(current + 1): the next waypoint, through the DO_JUMP when looping
        if index + 1 < len(self.waypoints):
            return index + 1
        return self.loop_to if self.loop else None

    def _set_next_wp(self, index: int, pos_ne: Vec) -> None:
        # Plane::set_next_WP (via do_nav_wp)
        if self.next_wp_crosstrack:
            self.prev_wp_ne = self.next_wp_ne  # the old target starts the new leg
            self.crosstrack = True
        else:  # the first leg after entering AUTO: from here, straight at the waypoint
            self.prev_wp_ne = pos_ne
            self.next_wp_crosstrack = True
            self.crosstrack = False
        self.next_wp_ne = self.waypoints[index]
        self.target_index = index
        if past_finish_line(pos_ne, self.prev_wp_ne, self.next_wp_ne):
            # already past the new leg's end (after a jump): start it from here, or it would complete at once
            self.prev_wp_ne = pos_ne
        # Plane::setup_turn_angle
        following = self._following_index(index)
        if following is None:
            self.turn_angle_deg = UNKNOWN_TURN_DEG
        else:
            leg = _bearing(self.prev_wp_ne, self.next_wp_ne)
            next_leg = _bearing(self.next_wp_ne, self.waypoints[following])
            self.turn_angle_deg = _wrap_180_deg(math.degrees(next_leg - leg))

    def _advance(self, pos_ne: Vec) -> None:
        # AP_Mission::update: the verified command is done; start the next one or complete the mission
        following = self._following_index(self.target_index)
        if following is None:
            self.complete = True
            return
        if following <= self.target_index:
            self.laps += 1
        self._set_next_wp(following, pos_ne)

    def update(self, pos_ne: Vec, ground_vel_ne: Vec, l1_distance: float | None = None) -> MissionStep:
        """One navigation step (Plane::verify_nav_wp). `l1_distance` is the L1 distance update_waypoint uses on this
        step; by default it is computed from the ground speed (`l1_distance_m`)."""
        pos = (float(pos_ne[0]), float(pos_ne[1]))
        if not self.started:
            # ModeAuto::update on entry: next_WP_loc = prev_WP_loc = current_loc, then the first command starts
            self.started = True
            self.prev_wp_ne = self.next_wp_ne = pos
            self._set_next_wp(0, pos)
        a_ne = self.prev_wp_ne if self.crosstrack else pos
        wp_distance = math.dist(pos, self.next_wp_ne)
        if self.complete:
            return MissionStep(a_ne, self.next_wp_ne, self.prev_wp_ne, self.target_index, wp_distance, 0.0,
                               self.turn_angle_deg, EVENT_NONE, True)
        if l1_distance is None:
            l1_distance = l1_distance_m(self.l1, math.hypot(float(ground_vel_ne[0]), float(ground_vel_ne[1])))
        acceptance = turn_distance_m(self.wp_radius_m, l1_distance, self.turn_angle_deg, self.eas2tas)
        if wp_distance <= acceptance:
            event = EVENT_REACHED
        elif past_finish_line(pos, self.prev_wp_ne, self.next_wp_ne):
            event = EVENT_PASSED
        else:
            event = EVENT_NONE
        step = MissionStep(a_ne, self.next_wp_ne, self.prev_wp_ne, self.target_index, wp_distance, acceptance,
                           self.turn_angle_deg, event, False)
        if event != EVENT_NONE:
            self._advance(pos)
        return step._replace(complete=self.complete)
