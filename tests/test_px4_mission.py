"""PX4's fixed-wing mission mode (fwjsb.control.px4_mission) by hand values, and npfg_tecs flying it.

Frame: x north, y east. NPFG retuned: NPFG_PERIOD 6 s, NPFG_DAMPING 0.7, so at 13 m/s the track-error bound is
e_b = 13 * 6 * 0.7 = 54.6 m, the switch distance NPFG_SW_DST_MLT e_b = 0.32 * 54.6 = 17.472 m and NPFG's look-ahead
e_b / pi = 17.37972 m; published (10 s): e_b = 91 m, 29.12 m, 28.96620 m.
"""

import math

import numpy as np
import pandas as pd
import pytest

from fwjsb.control import baselines
from fwjsb.control.mission_plan import mission_waypoints
from fwjsb.control.npfg import NPFG, NPFGParams
from fwjsb.control.px4_mission import (
    NAV_ACC_RAD_DEFAULT_M,
    NAV_LINE,
    NAV_LOITER,
    NAV_LOITER_RAD_DEFAULT_M,
    NAV_TO_END,
    NAV_TO_START,
    SWITCH_DISTANCE_CAP_M,
    PX4Mission,
    acceptance_radius_m,
    navigate_loiter,
    navigate_waypoints,
    npfg_lookahead_m,
)
from fwjsb.core.paths import Circle, FigureEight
from fwjsb.core.resources import SCENARIO_DIR
from fwjsb.flight.loop import run
from fwjsb.scenario.loader import load_scenario

RETUNED = NPFGParams(period_s=6.0, damping=0.7)
SWITCH_13 = 0.32 * 13.0 * 6.0 * 0.7  # 17.472 m


def test_npfgs_switch_distance_and_the_acceptance_radius_at_13_mps():
    assert NPFG(RETUNED).switch_distance_m(SWITCH_DISTANCE_CAP_M, 54.6) == pytest.approx(17.472, abs=1e-12)
    assert NPFG(NPFGParams()).switch_distance_m(SWITCH_DISTANCE_CAP_M, 91.0) == pytest.approx(29.12, abs=1e-12)
    assert NPFG(RETUNED).switch_distance_m(SWITCH_DISTANCE_CAP_M, 2000.0) == 500.0  # switchDistance(500)'s cap
    # Navigator::get_acceptance_radius: the larger of NAV_ACC_RAD and the switch distance
    assert NAV_ACC_RAD_DEFAULT_M == 10.0
    assert acceptance_radius_m(10.0, 17.472) == 17.472 and acceptance_radius_m(25.0, 17.472) == 25.0
    assert acceptance_radius_m(10.0, 0.32 * 2.0 * 4.2) == 10.0  # at 2 m/s ground speed: 2.688 m, NAV_ACC_RAD wins


def test_npfgs_lookahead_is_the_bound_over_pi_and_plans_the_legs():
    assert npfg_lookahead_m(RETUNED, 13.0) == pytest.approx(54.6 / math.pi, abs=1e-12)
    assert npfg_lookahead_m(RETUNED, 13.0) == pytest.approx(17.37972, abs=1e-5)
    assert npfg_lookahead_m(NPFGParams(), 13.0) == pytest.approx(28.96620, abs=1e-5)
    f8 = FigureEight(half_length_m=200.0)
    pts = mission_waypoints(f8, npfg_lookahead_m(RETUNED, 13.0))  # legs of <= 1.5 * 17.37972 = 26.06958 m of arc
    assert len(pts) - 1 == math.ceil(f8.length_m / 26.06958) and pts[0] == pts[-1]


def test_an_item_is_reached_within_the_acceptance_radius_and_the_next_leg_starts_there():
    m = PX4Mission([(0.0, 0.0), (100.0, 0.0), (100.0, 100.0)])
    assert m.leg() == ((0.0, 0.0), (100.0, 0.0)) and m.target_index == 1  # on the first leg
    step = m.update((82.5, 0.0), SWITCH_13)  # 17.5 m from the item: outside 17.472 m
    assert not step.reached and step.wp_distance_m == pytest.approx(17.5) and step.acceptance_m == SWITCH_13
    step = m.update((100.0 - SWITCH_13, 0.0), SWITCH_13)  # exactly at the radius: reached (<=)
    assert step.reached and step.target_index == 1 and not step.complete
    assert m.leg() == ((100.0, 0.0), (100.0, 100.0)) and m.target_index == 2  # the reached item starts the leg
    # NAV_ACC_RAD larger than the switch distance: it decides
    m = PX4Mission([(0.0, 0.0), (100.0, 0.0), (100.0, 100.0)], nav_acc_rad_m=25.0)
    assert m.update((76.0, 0.0), SWITCH_13).reached and m.target_index == 2


def test_a_fixed_wing_waypoint_is_not_reached_by_passing_it_and_navigate_waypoints_flies_back():
    """No finish line, no rejection: 30 m past the item and 5 m off the leg it is still the target, and
    navigateWaypoints flies back to it (its safety net past the end)."""
    m = PX4Mission([(0.0, 0.0), (100.0, 0.0), (100.0, 100.0)])
    step = m.update((130.0, 5.0), SWITCH_13)
    assert not step.reached and m.target_index == 1
    sp = navigate_waypoints(*m.leg(), (130.0, 5.0), SWITCH_13)
    assert sp.nav == NAV_TO_END and sp.point_ne == (100.0, 0.0)
    assert sp.unit_tangent_ne == pytest.approx((-30.0 / math.hypot(30.0, 5.0), -5.0 / math.hypot(30.0, 5.0)))


def test_navigate_waypoints_line_in_front_of_the_start_and_degenerate_legs():
    a, b = (0.0, 0.0), (100.0, 0.0)
    sp = navigate_waypoints(a, b, (30.0, -20.0), SWITCH_13)  # on the leg: the projection, the leg's direction
    assert (sp.nav, sp.point_ne, sp.unit_tangent_ne, sp.curvature_per_m) == (NAV_LINE, (30.0, 0.0), (1.0, 0.0), 0.0)
    # in front of A and 31.62 m from it (> 17.472 m): straight at A
    sp = navigate_waypoints(a, b, (-30.0, 10.0), SWITCH_13)
    assert sp.nav == NAV_TO_START and sp.point_ne == a
    assert sp.unit_tangent_ne == pytest.approx((30.0 / math.sqrt(1000.0), -10.0 / math.sqrt(1000.0)), abs=1e-15)
    # in front of A but within the switch distance (11.18 m): the line already, from the projection (-10, 0)
    sp = navigate_waypoints(a, b, (-10.0, 5.0), SWITCH_13)
    assert sp.nav == NAV_LINE and sp.point_ne == (-10.0, 0.0)
    # abeam A (dot product 0): the line
    assert navigate_waypoints(a, b, (0.0, 30.0), SWITCH_13).nav == NAV_LINE
    # two items on top of each other: fly to them
    sp = navigate_waypoints(b, b, (100.0, 40.0), SWITCH_13)
    assert sp.nav == NAV_TO_END and sp.unit_tangent_ne == pytest.approx((0.0, -1.0))


def test_a_closed_mission_loops_through_its_second_item_and_an_open_one_ends_in_a_loiter():
    square = [(0.0, 0.0), (100.0, 0.0), (100.0, 100.0), (0.0, 100.0), (0.0, 0.0)]
    m = PX4Mission(square, loop=True)
    seen = []
    for _ in range(6):  # put the aircraft on each target in turn
        step = m.update(m.waypoints[m.target_index], SWITCH_13)
        assert step.reached and not step.complete
        seen.append(m.target_index)
    assert seen == [2, 3, 4, 1, 2, 3] and m.laps == 1 and m.leg() == (square[2], square[3])
    m = PX4Mission([(0.0, 0.0), (100.0, 0.0)])
    step = m.update((95.0, 0.0), SWITCH_13)
    assert step.reached and step.complete and m.complete
    assert m.loiter() == ((100.0, 0.0), NAV_LOITER_RAD_DEFAULT_M, True) and NAV_LOITER_RAD_DEFAULT_M == 80.0
    assert not m.update((0.0, 0.0), SWITCH_13).reached  # done: nothing more to reach


def test_navigate_loiter_is_the_circles_own_geometry_at_its_closest_point():
    """Why npfg_tecs flies a circle in mission mode through the path's geometry unchanged: navigateLoiter's radial
    projection, tangent and curvature are Circle.geometry at the closest s."""
    for clockwise in (True, False):
        circle = Circle(centre_x_m=10.0, centre_y_m=-20.0, radius_m=40.0, clockwise=clockwise)
        for pos in ((60.0, -20.0), (10.0, 35.0), (-5.0, -30.0), (12.0, -19.0)):
            x, y, psi, kappa = circle.geometry(circle.closest_s(*pos))
            sp = navigate_loiter((10.0, -20.0), 40.0, clockwise, pos, (13.0, 0.0))
            assert sp.point_ne == pytest.approx((x, y), abs=1e-9) and sp.curvature_per_m == kappa
            assert sp.unit_tangent_ne == pytest.approx((math.cos(psi), math.sin(psi)), abs=1e-12)
            assert sp.nav == NAV_LOITER
    # at the centre the direction of motion picks the radial
    assert navigate_loiter((0.0, 0.0), 40.0, True, (0.0, 0.0), (0.0, 13.0)).point_ne == (0.0, 40.0)


def test_bad_input_is_refused():
    with pytest.raises(ValueError, match="waypoints: need at least two"):
        PX4Mission([(0.0, 0.0)])
    with pytest.raises(ValueError, match="finite"):
        PX4Mission([(0.0, 0.0), (math.nan, 0.0)])
    with pytest.raises(ValueError, match="nav_acc_rad_m"):
        PX4Mission([(0.0, 0.0), (1.0, 0.0)], nav_acc_rad_m=0.0)
    with pytest.raises(ValueError, match="looping mission"):
        PX4Mission([(0.0, 0.0), (0.0, 0.0)], loop=True)


# --------------------------------------------------------------------------------------------------
# npfg_tecs flying it (JSBSim)
# --------------------------------------------------------------------------------------------------
def test_the_label_says_the_mode_each_autopilot_flies():
    for law, sets, label in (("npfg_tecs", [], "npfg_tecs, retuned, mission"),
                             ("npfg_tecs", ["controller.path_mode=offboard"], "npfg_tecs, retuned, offboard"),
                             ("l1_tecs", ["controller.tuning=published"], "l1_tecs, published, mission")):
        sc = load_scenario(SCENARIO_DIR / "waypoints.yaml", [f"controller={{law: {law}}}", *sets])
        assert sc.controller.label == label


def fly(name, *sets):
    return run(load_scenario(SCENARIO_DIR / f"{name}.yaml", ["controller={law: npfg_tecs}", *sets]))


@pytest.mark.parametrize("name", ("figure-eight", "waypoints"))
def test_npfg_tecs_flies_a_curve_as_a_px4_mission_of_legs_by_default(name):
    """The mission's item advances leg after leg (about one per 1.5 look-ahead flown), each switch within the
    acceptance radius max(NAV_ACC_RAD, 0.32 e_b) of the item, and the figure-eight loops back to its first leg."""
    flight = fly(name)
    df, m = flight.frame, flight.metrics
    assert flight.scenario.controller.label == "npfg_tecs, retuned, mission"
    assert m["fault"] is None and m["cross_track_rms_m"] < 1.0, m["cross_track_rms_m"]  # 0.61 / 0.59 m measured
    index = df.waypoint_index.to_numpy()
    switches = np.flatnonzero(index[1:] != index[:-1])
    assert baselines.RETUNED_NPFG_PERIOD_S == RETUNED.period_s
    leg_m = 1.5 * npfg_lookahead_m(RETUNED, flight.airspeed_ref_mps)
    flown_m = df.ground_speed_mps.mean() * df.t_s.iloc[-1]
    assert len(switches) >= 0.8 * flown_m / leg_m, (len(switches), flown_m / leg_m)
    bound = df.track_error_bound_m.to_numpy()
    expected = np.maximum(NAV_ACC_RAD_DEFAULT_M, np.minimum(500.0, 0.32 * bound))
    assert np.array_equal(df.acceptance_radius_m.to_numpy(), expected)
    points = mission_waypoints(flight.path, leg_m / 1.5, s_start_m=df.closest_s_m.iloc[0])
    for k in switches:  # the row where the item was reached: within its radius of that item
        item = points[int(index[k])]
        assert math.dist((df.x_m.iloc[k], df.y_m.iloc[k]), item) <= df.acceptance_radius_m.iloc[k] + 1e-9
    if name == "figure-eight":
        assert (index[1:] < index[:-1]).any() and set(df.px4_nav.unique()) == {NAV_LINE}


def test_nav_acc_rad_switches_the_mission_where_it_exceeds_the_switch_distance():
    """NAV_ACC_RAD 40 m (above the 17.5 m switch distance): every recorded acceptance radius is 40 m and the
    mission switches earlier, so the flight differs; offboard flights never read it."""
    a = fly("waypoints", "duration_s=20").frame
    b = fly("waypoints", "controller.gains.nav_acc_rad_m=40", "duration_s=20").frame
    assert (b.acceptance_radius_m == 40.0).all() and a.acceptance_radius_m.max() < 20.0
    assert not a.x_m.equals(b.x_m)
    c = fly("waypoints", "controller.path_mode=offboard", "duration_s=3").frame
    d = fly("waypoints", "controller.path_mode=offboard", "controller.gains.nav_acc_rad_m=40", "duration_s=3").frame
    assert [col for col in c.columns if not c[col].equals(d[col])] == []
    assert c.waypoint_index.isna().all() and c.acceptance_radius_m.isna().all()


def test_npfg_tecs_offboard_reproduces_the_exact_curve_flight_bit_for_bit():
    """path_mode offboard is npfg_tecs's flight before missions: every column of the first 4 s on the figure-eight
    recorded from that code (tests/golden, python -m tools.golden) to the last bit. If this fails while
    test_golden.py passes, the offboard path changed; if both fail, look at JSBSim or the machine first."""
    from tools.golden import OFFBOARD_GOLDEN, offboard_flight

    golden = pd.read_csv(OFFBOARD_GOLDEN)  # 17 digits: each float64 exactly
    now = offboard_flight()
    assert len(now) == len(golden)
    differ = [c for c in golden.columns if not np.array_equal(now[c].to_numpy(float), golden[c].to_numpy(float),
                                                              equal_nan=True)]
    assert differ == [], f"columns that moved: {differ}"
    assert now.waypoint_index.isna().all() and now.px4_nav.isna().all()


def test_a_circle_is_a_loiter_in_mission_mode_the_same_flight_as_offboard():
    a = fly("circle-r40-wind-3mps", "duration_s=5").frame
    b = fly("circle-r40-wind-3mps", "controller.path_mode=offboard", "duration_s=5").frame
    assert [c for c in a.columns if not a[c].equals(b[c])] == [] and a.waypoint_index.isna().all()


def test_path_mode_is_refused_in_one_line_naming_the_key():
    from fwjsb.core.errors import InputError

    with pytest.raises(InputError, match="controller.path_mode"):
        load_scenario(SCENARIO_DIR / "waypoints.yaml", ["controller={law: npfg_tecs, path_mode: auto}"])
    with pytest.raises(InputError, match="controller.path_mode"):
        load_scenario(SCENARIO_DIR / "waypoints.yaml", ["controller={law: l1_tecs, path_mode: offboard}"])
