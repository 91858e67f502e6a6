"""ArduPlane's waypoint sequencing, turn distance and loiter radius (fwjsb.control.ardupilot_mission) by hand values.

Frame: x north, y east; turn angles positive right. L1 distances: NAVL1_PERIOD 17 s (published) at 13 m/s:
L1 = 0.75 * 17 * 13 / pi = 52.75986 m; NAVL1_PERIOD 6 s (retuned): L1 = 0.75 * 6 * 13 / pi = 18.62113 m.
WP_RADIUS is 90 m by default, so min(WP_RADIUS, L1) = L1 in both.
"""

import math

import pytest

from fwjsb.control.ardupilot_mission import (
    EVENT_NONE,
    EVENT_PASSED,
    EVENT_REACHED,
    WP_RADIUS_DEFAULT_M,
    ArduPlaneMission,
    l1_distance_m,
    line_path_proportion,
    loiter_radius_m,
    past_finish_line,
    turn_distance_m,
)
from fwjsb.control.l1 import G_MPS2, L1Params
from fwjsb.control.mission_plan import MIN_CLOSED_LEGS, mission_waypoints
from fwjsb.core.paths import Circle, FigureEight, Line, Waypoints

V = 13.0
VEL_N = (V, 0.0)
L1_17 = 0.75 * 17.0 * 13.0 / math.pi  # 52.75986 m
L1_6 = 0.75 * 6.0 * 13.0 / math.pi  # 18.62113 m
RETUNED = L1Params(period_s=6.0)


def started(waypoints, **kw):
    """A mission whose first waypoint, where the aircraft starts, is already done (entry into AUTO)."""
    m = ArduPlaneMission(waypoints, **kw)
    step = m.update(waypoints[0], VEL_N)
    assert step.event == EVENT_REACHED and step.target_index == 0
    assert m.target_index == 1 and m.crosstrack
    return m


def test_l1_distance_is_update_waypoints():
    assert L1_17 == pytest.approx(52.75986, abs=1e-5) and L1_6 == pytest.approx(18.62113, abs=1e-5)
    assert l1_distance_m(L1Params(), V) == pytest.approx(L1_17, rel=1e-12)
    assert l1_distance_m(RETUNED, V) == pytest.approx(L1_6, rel=1e-12)
    # below 0.1 m/s the ground speed is taken as 0.1 m/s: 0.75 * 17 * 0.1 / pi = 0.405845 m
    assert l1_distance_m(L1Params(), 0.0) == pytest.approx(0.405845, abs=1e-6)
    assert l1_distance_m(L1Params(dist_min_m=30.0), 0.0) == 30.0


def test_turn_distance_by_hand():
    assert WP_RADIUS_DEFAULT_M == 90.0
    # 90 deg and more: min(WP_RADIUS, L1); below: scaled by |turn| / 90
    assert turn_distance_m(90.0, L1_6, 90.0) == pytest.approx(18.62113, abs=1e-5)
    assert turn_distance_m(90.0, L1_6, -135.0) == pytest.approx(18.62113, abs=1e-5)
    assert turn_distance_m(90.0, L1_6, 45.0) == pytest.approx(9.310565, abs=1e-5)
    assert turn_distance_m(90.0, L1_6, 0.0) == 0.0
    # WP_RADIUS below L1 is the limit, scaled by EAS2TAS^2: 10 * 1.2^2 = 14.4 m
    assert turn_distance_m(10.0, L1_17, 90.0) == 10.0
    assert turn_distance_m(10.0, L1_17, 90.0, eas2tas=1.2) == pytest.approx(14.4, rel=1e-12)


def test_finish_line_proportion():
    a, b = (0.0, 0.0), (100.0, 0.0)
    assert line_path_proportion((99.9, 3.0), a, b) == pytest.approx(0.999, rel=1e-12)
    assert not past_finish_line((99.9, 3.0), a, b)
    assert past_finish_line((100.0, 3.0), a, b)  # on the finish line counts (>= 1)
    assert line_path_proportion((150.0, -40.0), a, b) == pytest.approx(1.5, rel=1e-12)
    # A == B (|AB|^2 < 0.001 m^2): already passed
    assert line_path_proportion((-5.0, 7.0), a, (0.01, 0.01)) == 1.0


def test_straight_through_waypoint_switches_at_the_finish_line_and_the_last_one_l1_early():
    m = started([(0.0, 0.0), (100.0, 0.0), (200.0, 0.0)])  # published L1 (17 s): 52.76 m at 13 m/s
    # the leg W0 -> W1 goes straight on into W1 -> W2: turn 0, acceptance 0; only the finish line completes W1
    s = m.update((99.9, 3.0), VEL_N)
    assert s.event == EVENT_NONE and s.turn_angle_deg == 0.0 and s.acceptance_m == 0.0
    assert s.a_ne == (0.0, 0.0) and s.b_ne == (100.0, 0.0) and s.wp_distance_m == pytest.approx(math.hypot(0.1, 3.0))
    s = m.update((100.0, 3.0), VEL_N)
    assert s.event == EVENT_PASSED and s.target_index == 1 and s.wp_distance_m == 3.0 and not s.complete
    # the returned leg was this step's; from the next one W1 -> W2, from W1 itself (not from where it was passed)
    assert m.target_index == 2 and m.prev_wp_ne == (100.0, 0.0) and m.next_wp_ne == (200.0, 0.0)
    # the last waypoint: nothing follows, so the turn is taken as 90 deg and it completes L1 = 52.76 m before it
    s = m.update((147.2, 0.0), VEL_N)
    assert s.event == EVENT_NONE and s.turn_angle_deg == 90.0 and s.acceptance_m == pytest.approx(L1_17, rel=1e-12)
    assert s.a_ne == (100.0, 0.0)
    s = m.update((147.3, 0.0), VEL_N)
    assert s.event == EVENT_REACHED and s.complete and m.complete
    s = m.update((150.0, 0.0), VEL_N)  # and stays complete (ArduPlane would be in RTL now)
    assert s.event == EVENT_NONE and s.complete and s.b_ne == (200.0, 0.0)


def test_switches_early_by_the_turn_distance_before_a_90_degree_turn():
    m = started([(0.0, 0.0), (200.0, 0.0), (200.0, 200.0)], l1=RETUNED)
    # north, then east: a right turn of +90 deg; acceptance min(90, 18.62113) = 18.62113 m before W1
    s = m.update((181.3, 0.0), VEL_N)
    assert s.turn_angle_deg == pytest.approx(90.0, abs=1e-12) and s.acceptance_m == pytest.approx(18.62113, abs=1e-5)
    assert s.event == EVENT_NONE  # 18.7 m out
    s = m.update((181.4, 0.0), VEL_N)
    assert s.event == EVENT_REACHED and s.wp_distance_m == pytest.approx(18.6, abs=1e-9)
    # the next leg flies from W1 (cross-track), though the aircraft is still 18.6 m short of it
    s = m.update((181.5, 0.5), VEL_N)
    assert s.a_ne == (200.0, 0.0) and s.b_ne == (200.0, 200.0) and s.target_index == 2


def test_turn_distance_for_a_left_turn_and_a_45_degree_turn():
    left = started([(0.0, 0.0), (200.0, 0.0), (200.0, -200.0)], l1=RETUNED)
    s = left.update((150.0, 0.0), VEL_N)
    assert s.turn_angle_deg == pytest.approx(-90.0, abs=1e-12) and s.acceptance_m == pytest.approx(L1_6)
    gentle = started([(0.0, 0.0), (200.0, 0.0), (300.0, 100.0)], l1=RETUNED)
    s = gentle.update((150.0, 0.0), VEL_N)
    assert s.turn_angle_deg == pytest.approx(45.0, abs=1e-12) and s.acceptance_m == pytest.approx(L1_6 / 2)
    assert gentle.update((190.6, 0.0), VEL_N).event == EVENT_NONE  # 9.4 m out
    assert gentle.update((190.7, 0.0), VEL_N).event == EVENT_REACHED  # 9.3 m <= 9.3106 m


def test_first_leg_flies_straight_from_the_aircraft_without_cross_track():
    m = ArduPlaneMission([(0.0, 0.0), (100.0, 0.0)], l1=RETUNED)
    s = m.update((-50.0, 10.0), VEL_N)
    # prev_WP_loc is where AUTO began; the L1 line starts at the aircraft on every step (update_waypoint(P, next))
    assert s.a_ne == (-50.0, 10.0) and s.prev_wp_ne == (-50.0, 10.0) and not m.crosstrack
    # turn at W0: this leg's bearing is atan2(-10, 50) = -11.30993 deg, the next one's 0 (north): +11.30993 deg,
    # so acceptance = 18.62113 * 11.30993 / 90 = 2.340041 m
    assert s.turn_angle_deg == pytest.approx(11.30993, abs=1e-5)
    assert s.acceptance_m == pytest.approx(L1_6 * math.degrees(math.atan2(10.0, 50.0)) / 90.0, rel=1e-12)
    assert s.acceptance_m == pytest.approx(2.340041, abs=1e-6)
    s = m.update((-40.0, 8.0), VEL_N)
    assert s.a_ne == (-40.0, 8.0) and s.prev_wp_ne == (-50.0, 10.0) and s.event == EVENT_NONE
    s = m.update((-2.0, 1.0), VEL_N)  # 2.236 m from W0 <= 2.340 m
    assert s.event == EVENT_REACHED
    s = m.update((1.0, 0.5), VEL_N)
    assert m.crosstrack and s.a_ne == (0.0, 0.0) and s.b_ne == (100.0, 0.0)


def test_a_new_leg_already_behind_the_aircraft_starts_from_the_aircraft():
    # W1 -> W2 turns back (180 deg): W1 completes 15 m short of it, already 1.5 legs past W2's finish line
    m = started([(0.0, 0.0), (100.0, 0.0), (90.0, 0.0)], l1=RETUNED)
    s = m.update((85.0, 0.0), VEL_N)
    assert abs(s.turn_angle_deg) == pytest.approx(180.0) and s.event == EVENT_REACHED
    assert line_path_proportion((85.0, 0.0), (100.0, 0.0), (90.0, 0.0)) == pytest.approx(1.5)
    assert m.prev_wp_ne == (85.0, 0.0) and m.next_wp_ne == (90.0, 0.0)  # set_next_WP: prev_WP_loc = current_loc


def test_loiter_radius_unchanged_without_bank_limit_at_sea_level():
    assert loiter_radius_m(40.0) == 40.0
    assert loiter_radius_m(-40.0, eas2tas=1.0, airspeed_mps=13.0, bank_limit_deg=0.0) == 40.0
    # with the limit set, still unchanged at EAS2TAS = 1: every branch gives R when TAS = EAS
    assert loiter_radius_m(40.0, eas2tas=1.0, airspeed_mps=15.0, bank_limit_deg=45.0) == 40.0
    assert loiter_radius_m(20.0, eas2tas=1.0, airspeed_mps=15.0, bank_limit_deg=45.0) == 20.0


def test_loiter_radius_scales_with_eas2tas_squared_and_the_bank_limit_caps_it():
    # no limit (NAVL1_LIM_BANK = 0, the default): R EAS2TAS^2 = 40 * 1.21 = 48.4 m
    assert loiter_radius_m(40.0, eas2tas=1.1) == pytest.approx(48.4, rel=1e-12)
    # limit 45 deg at 15 m/s: R_sl = 15^2 / (g tan 45) = 225 / 9.80665 = 22.9436 m; k = 1.2^2 = 1.44
    r_sl = 225.0 / G_MPS2
    assert r_sl == pytest.approx(22.9436, abs=1e-4)
    lim = dict(eas2tas=1.2, airspeed_mps=15.0, bank_limit_deg=45.0)
    # R = 100 >= R_sl: max(R_sl k, R) = max(33.039, 100) = 100 m (plain scaling would make it 144 m)
    assert loiter_radius_m(100.0, **lim) == 100.0
    # R = 30 >= R_sl: max(33.039, 30) = 33.039 m
    assert loiter_radius_m(30.0, **lim) == pytest.approx(r_sl * 1.44, rel=1e-12)
    assert loiter_radius_m(30.0, **lim) == pytest.approx(33.0388, abs=1e-4)
    # R = 20 < R_sl: "unachievable at sea level": plain scaling, 20 * 1.44 = 28.8 m
    assert loiter_radius_m(20.0, **lim) == pytest.approx(28.8, rel=1e-12)
    # no TECS target airspeed (0): plain scaling
    assert loiter_radius_m(100.0, eas2tas=1.2, airspeed_mps=0.0, bank_limit_deg=45.0) == pytest.approx(144.0)
    # the limit is constrained to 89 deg: R_sl = 225 / (g tan 89 deg) = 0.4005 m <= R = 0.5: R_sl k = 0.5767 m
    assert loiter_radius_m(0.5, eas2tas=1.2, airspeed_mps=15.0, bank_limit_deg=120.0) == pytest.approx(
        225.0 / (G_MPS2 * math.tan(math.radians(89.0))) * 1.44, rel=1e-12)
    assert loiter_radius_m(40.0, eas2tas=1.2, scaling_disabled=True) == 40.0


def test_spacing_rule_on_a_circle_and_the_mission_loops_round_it():
    circle = Circle(radius_m=40.0, clockwise=True)  # 251.327 m round
    pts = mission_waypoints(circle, lookahead_m=20.0)  # legs <= 1.5 * 20 = 30 m: ceil(251.327 / 30) = 9 legs
    assert len(pts) == 10 and pts[-1] == pts[0] == pytest.approx((40.0, 0.0))
    chords = [math.dist(a, b) for a, b in zip(pts[:-1], pts[1:], strict=True)]
    # equal arcs of 2 pi 40 / 9 = 27.925 m: chords 2 R sin(20 deg) = 27.3616 m
    assert chords == pytest.approx([80.0 * math.sin(math.radians(20.0))] * 9, abs=1e-9)
    assert chords[0] == pytest.approx(27.3616, abs=1e-4)
    m = ArduPlaneMission(pts, l1=RETUNED, loop=True)
    assert m.loop_to == 1  # the last repeats the first: the loop goes on to the second
    seen = []
    for k in range(1, 14):  # put the aircraft on each target in turn: every one is reached
        target = m.next_wp_ne if m.started else pts[0]
        s = m.update(target, VEL_N)
        assert s.event == EVENT_REACHED and not s.complete
        seen.append(m.target_index)
        if k >= 2:  # every leg after the first turns 40 deg right at its end, the closing one included
            assert s.turn_angle_deg == pytest.approx(40.0, abs=1e-9)
    assert seen == [1, 2, 3, 4, 5, 6, 7, 8, 9, 1, 2, 3, 4] and m.laps == 1
    assert m.prev_wp_ne == pytest.approx(pts[3]) and m.crosstrack


def test_spacing_rule_on_a_figure_eight_and_small_closed_paths():
    f8 = FigureEight(half_length_m=200.0)
    pts = mission_waypoints(f8, lookahead_m=L1_6)
    spacing = 1.5 * L1_6
    legs = len(pts) - 1
    assert legs == math.ceil(f8.length_m / spacing) and f8.length_m / legs <= spacing < f8.length_m / (legs - 1)
    assert pts[0] == pts[-1] == pytest.approx(f8.point(0.0))
    assert all(math.dist(a, b) <= f8.length_m / legs + 1e-9 for a, b in zip(pts[:-1], pts[1:], strict=True))
    # a circle much shorter than one spacing still gets MIN_CLOSED_LEGS legs
    assert len(mission_waypoints(Circle(radius_m=5.0), lookahead_m=20.0)) == MIN_CLOSED_LEGS + 1
    # s_start_m moves where a closed path's waypoints begin
    shifted = mission_waypoints(Circle(radius_m=40.0), lookahead_m=20.0, s_start_m=10.0)
    assert shifted[0] == pytest.approx(Circle(radius_m=40.0).point(10.0)) and shifted[-1] == shifted[0]


def test_open_paths_line_and_filleted_waypoints():
    assert mission_waypoints(Line(length_m=500.0), lookahead_m=L1_6) == ((0.0, 0.0), (500.0, 0.0))
    path = Waypoints(points_m=((0.0, 0.0), (200.0, 0.0), (200.0, 200.0)), fillet_radius_m=40.0)
    assert mission_waypoints(path, lookahead_m=L1_6, corners=True) == path.points_m
    pts = mission_waypoints(path, lookahead_m=L1_6)
    assert pts[0] == pytest.approx((0.0, 0.0)) and pts[-1] == pytest.approx(path.point(path.length_m))
    assert len(pts) - 1 == math.ceil(path.length_m / (1.5 * L1_6))


def test_bad_input_is_refused():
    with pytest.raises(ValueError):
        ArduPlaneMission([])
    with pytest.raises(ValueError):
        ArduPlaneMission([(0.0, 0.0), (0.0, 0.0)], loop=True)
    with pytest.raises(ValueError):
        ArduPlaneMission([(0.0, math.nan)])
    with pytest.raises(ValueError):
        mission_waypoints(Circle(), lookahead_m=0.0)
    # a loop whose last point is not the first goes back to the first
    assert ArduPlaneMission([(0.0, 0.0), (100.0, 0.0), (100.0, 100.0)], loop=True).loop_to == 0


def test_loiter_radius_at_100_m_and_2500_m_with_navl1_lim_bank_0_and_at_the_45_degree_bank_limit():
    """AP_L1_Control::loiter_radius at the ISA's EAS2TAS = (1 - 0.0065 h / 288.15)^(-4.25588 / 2): 1.004817 at 100 m
    (k = EAS2TAS^2 = 1.009657), 1.131473 at 2500 m (k = 1.280231). TECS's target airspeed 13 m/s EAS; at 45 deg the
    sea-level radius is 13^2 / (9.80665 tan 45 deg) = 17.2332 m."""
    from fwjsb.airframe.model import eas2tas

    assert eas2tas(100.0) == pytest.approx(1.004817, abs=1e-6) and eas2tas(2500.0) == pytest.approx(1.131473, abs=1e-6)
    r_sl = 13.0**2 / G_MPS2
    assert r_sl == pytest.approx(17.2332, abs=1e-4)
    expected = {  # (R, NAVL1_LIM_BANK, h): the radius flown, m
        (40.0, 0.0, 100.0): 40.3863,  # R k
        (40.0, 0.0, 2500.0): 51.2092,
        (40.0, 45.0, 100.0): 40.0,  # max(17.2332 k, R) = max(17.400, 40)
        (40.0, 45.0, 2500.0): 40.0,  # max(22.062, 40)
        (20.0, 45.0, 100.0): 20.0,  # max(17.400, 20)
        (20.0, 45.0, 2500.0): 22.0625,  # max(22.062, 20): the bank limit's radius at altitude
        (15.0, 45.0, 100.0): 15.1449,  # R_sl = 17.2332 > R: plain scaling, R k
        (15.0, 45.0, 2500.0): 19.2035,
    }
    for (radius, bank, h), flown in expected.items():
        got = loiter_radius_m(radius, eas2tas(h), 13.0, bank)
        assert got == pytest.approx(flown, abs=1e-4), (radius, bank, h, got, flown)
