"""The waypoint mission a user would upload to fly a fwjsb path with an autopilot, for ArduPlane and PX4 alike.

fwjsb's own rule, not an autopilot's: both autopilots fly a curve only as a list of waypoints (NAV_WAYPOINT items),
so a path has to be cut into legs before either can fly it. One rule serves both, so that a comparison measures the
autopilots and not two ways of planning: `mission_waypoints` cuts the path into legs of equal arc length of at most
LEG_SPACING look-ahead distances of the guidance that will fly them (ArduPlane: L1, fwjsb/control/ardupilot_mission.py
l1_distance_m; PX4: NPFG's equivalent look-ahead, fwjsb/control/px4_mission.py npfg_lookahead_m), and
`loop_restart_index` says where a closed mission goes round again.
"""

from __future__ import annotations

import math

from fwjsb.core.paths import Line, Path, Waypoints

Vec = tuple[float, float]  # (north, east)

# legs of at most this many look-ahead distances of arc length, and at least this many on a closed path
LEG_SPACING = 1.5
MIN_CLOSED_LEGS = 4
# a closed mission whose last waypoint is within this of its first repeats it (and then loops to the second waypoint,
# as a DO_JUMP to item 2 would; a jump to item 1 would fly a zero-length leg)
SAME_POINT_M = 1e-6


def mission_waypoints(path: Path, lookahead_m: float, spacing: float = LEG_SPACING, s_start_m: float = 0.0,
                      corners: bool = False) -> tuple[Vec, ...]:
    """The waypoint list (north, east) for flying `path` as a mission, given the look-ahead distance of the guidance
    that will fly it (at the planned ground speed).

    Rule: the path from s_start_m (to its end when open, once round when closed) is cut into n legs of equal arc
    length, n = ceil(span / (spacing lookahead)) (at least 1, and at least MIN_CLOSED_LEGS on a closed path), and the
    waypoints are the n + 1 points between them: both ends included, and on a closed path the last is the first
    again, so that a looping mission flies it round and round. A Line is its two ends (both autopilots fly a straight
    leg as it is); `corners=True` gives a Waypoints path's own corner points, as a user would upload them.

    Why about 1.5 look-ahead distances: each leg should be longer than the look-ahead, so that the point the guidance
    steers for lies on the leg being flown and the aircraft settles on each leg before it switches (both autopilots
    switch about one look-ahead before a waypoint: ArduPlane L1 |turn| / 90 deg, PX4 its acceptance radius, NPFG's
    switch distance 0.32 e_b, about e_b / pi); and short enough that the polygon stays close to the curve: a leg c on
    a turn of radius R misses the arc by the sagitta c^2 / (8 R) (at most 0.28 L^2 / R at c = 1.5 L) and turns c / R
    at each waypoint. ArduPlane retuned (NAVL1_PERIOD 6 s, 13 m/s: L1 = 18.6 m) on a 40 m radius: legs of <= 27.9 m,
    2.4 m sagitta, 40 deg turns; PX4 retuned (NPFG_PERIOD 6 s, NPFG_DAMPING 0.7: e_b / pi = 17.4 m) nearly the same.
    """
    if not (math.isfinite(lookahead_m) and lookahead_m > 0.0):
        raise ValueError(f"lookahead_m: must be > 0, got {lookahead_m}")
    if not (math.isfinite(spacing) and spacing > 0.0):
        raise ValueError(f"spacing: must be > 0, got {spacing}")
    if corners and isinstance(path, Waypoints):
        return tuple((float(p[0]), float(p[1])) for p in path.points_m)
    length = float(path.length_m)
    if not math.isfinite(length) or length <= 0.0:
        raise ValueError(f"path: needs a finite length, got {length}")
    if path.closed:
        s0, span = float(s_start_m), length
    else:
        s0 = min(max(float(s_start_m), 0.0), length)
        span = length - s0
    if isinstance(path, Line):
        return (path.point(s0), path.point(length))
    minimum = MIN_CLOSED_LEGS if path.closed else 1
    legs = max(math.ceil(span / (spacing * lookahead_m) - 1e-9), minimum)
    points = [tuple(float(c) for c in path.point(s0 + span * k / legs)) for k in range(legs + 1)]
    if path.closed:
        points[-1] = points[0]  # exactly the first again (the mission loops through it)
    return tuple(points)


def loop_restart_index(waypoints: tuple[Vec, ...]) -> int:
    """Where a looping mission goes after its last waypoint (a DO_JUMP repeated forever): the second waypoint when the
    last repeats the first (as mission_waypoints makes a closed path), else the first. A loop needs two distinct
    waypoints."""
    repeats_first = len(waypoints) >= 2 and math.dist(waypoints[-1], waypoints[0]) < SAME_POINT_M
    distinct = len(waypoints) - 1 if repeats_first else len(waypoints)
    if distinct < 2:
        raise ValueError("waypoints: a looping mission needs at least two distinct waypoints")
    return 1 if repeats_first else 0
