"""NPFG (PX4's path following guidance) against values computed by hand from the source's equations.

Every expected number is worked out in a comment with math only, never with the code under test.
Frames: (north, east); positive lateral acceleration and curvature to the right.
"""

import math

import pytest

from fwjsb.control.npfg import NPFG, NPFGParams, bank_from_lateral_accel

TOL = 1e-9  # pure float arithmetic on the same formulas: only rounding separates the two sides
V = 13.0  # m/s, the testbed UAV's cruise airspeed
NORTH = (1.0, 0.0)


def _line_north(pos, ground_vel, wind=(0.0, 0.0), params=None, airspeed=V):
    """A northbound line through the origin: closest point (x, 0), tangent north, curvature 0."""
    return NPFG(params or NPFGParams()).guide(pos, ground_vel, wind, airspeed, (pos[0], 0.0), NORTH, 0.0)


def _close(actual, expected, tol=TOL, what=""):
    assert math.isclose(actual, expected, rel_tol=0.0, abs_tol=tol), f"{what}: {actual} != {expected} (tol {tol})"


# ----------------------------------------------------------------------------------------------
# gains, time constant, track-error bound
# ----------------------------------------------------------------------------------------------
def test_defaults_at_13mps_give_kp_0p880_T_7s_and_bound_91m():
    # P = 10 s (the lower bound 1.5 pi 0.5 / 0.7 = 3.366 s is below it), zeta = 0.7:
    # kp = 4 pi zeta / P = 4 pi 0.7 / 10 = 0.879646 rad/s; T = P zeta = 7 s; e_b = Vg T = 13 * 7 = 91 m
    out = _line_north((0.0, 0.0), (V, 0.0))
    _close(out.period_s, 10.0, what="period")
    _close(out.p_gain, 4.0 * math.pi * 0.7 / 10.0, what="kp")
    _close(out.p_gain, 0.8796459430051421, 1e-12, "kp number")
    _close(out.time_const_s, 7.0, what="T")
    _close(out.track_error_bound_m, 91.0, what="e_b")


def test_below_1mps_the_bound_is_half_T_times_vg_squared_plus_1():
    # Vg = 0.5 m/s: e_b = 0.5 T (Vg^2 + 1) = 0.5 * 7 * 1.25 = 4.375 m (Vg T would give 3.5 m)
    out = _line_north((0.0, 0.0), (0.5, 0.0))
    _close(out.track_error_bound_m, 4.375, what="e_b at 0.5 m/s")
    # Vg = 0: 0.5 * 7 * 1 = 3.5 m, still > 0, so the normalised error never divides by zero
    _close(_line_north((0.0, 0.0), (0.0, 0.0)).track_error_bound_m, 3.5, what="e_b at rest")


def test_large_roll_time_constant_raises_the_period_to_its_lower_bound_and_the_p_gain_keeps_the_nominal_one():
    # tau = 3 s: P_lb = SF pi tau / zeta = 1.5 pi 3 / 0.7 = 20.196 s > 10 s, so P = 20.196 s;
    # T = 20.196 * 0.7 = 14.137 s, e_b = 13 T = 183.8 m; kp from the nominal NPFG_PERIOD, as PX4's 2025 split
    # sets it (AirspeedDirectionController::setPGainFromPeriodAndDamping): 4 pi 0.7 / 10 = 0.8796 rad/s, where
    # npfg.cpp's 4 pi 0.7 / 20.196 = 0.4355 rad/s came from the adapted period
    p_lb = 1.5 * math.pi * 3.0 / 0.7
    out = _line_north((0.0, 0.0), (V, 0.0), params=NPFGParams(roll_time_constant_s=3.0))
    _close(out.period_s, p_lb, what="bounded period")
    _close(out.period_s, 20.19595277307724, 1e-9, "bounded period number")
    _close(out.p_gain, 4.0 * math.pi * 0.7 / 10.0, what="kp")
    _close(out.track_error_bound_m, 13.0 * 0.7 * p_lb, what="e_b")
    # with the bound switched off (NPFG_LB_PERIOD = 0) the user's 10 s stays
    off = _line_north((0.0, 0.0), (V, 0.0), params=NPFGParams(roll_time_constant_s=3.0, en_period_lb=False))
    _close(off.period_s, 10.0, what="unbounded period")


def test_upper_bound_shortens_a_long_period_on_a_tight_circle_in_tailwind():
    # circle R = 20 m clockwise, centre (0, 0); aircraft on it at the north point (20, 0), tangent east.
    # wind 10 m/s east (along the tangent), air velocity 13 m/s east -> ground velocity 23 m/s east.
    # NPFG_PERIOD 30 s. air turn rate = |kappa Va| = 13 / 20 = 0.65 rad/s;
    # wind factor = 2 (1 - sqrt(1 - 10/13)) = 2 (1 - 0.480384) = 1.039230;
    # feasibility on track: w x t = 0, w . t > 0 -> sin^2(pi/2 clamp(13/1.5)) = 1;
    # P_ub = 4 pi zeta / (0.65 * 1.039230 * 1) = 8.796459 / 0.675500 = 13.0222 s;
    # P_lb (curved, windy, zeta >= 0.5) = SF 4 pi tau zeta = 1.5 * 4 pi 0.5 0.7 = 6.597 s;
    # on the path the proximity is 1, so P = max(P_lb, P_ub) = 13.0222 s
    wf = 2.0 * (1.0 - math.sqrt(1.0 - 10.0 / 13.0))
    p_ub = 4.0 * math.pi * 0.7 / (13.0 / 20.0 * wf)
    npfg = NPFG(NPFGParams(period_s=30.0))
    out = npfg.guide((20.0, 0.0), (0.0, 23.0), (0.0, 10.0), V, (20.0, 0.0), (0.0, 1.0), 1.0 / 20.0)
    _close(out.period_s, p_ub, 1e-9, "upper-bounded period")
    _close(out.period_s, 13.0222, 1e-4, "upper-bounded period number")


# ----------------------------------------------------------------------------------------------
# look-ahead angle and bearing
# ----------------------------------------------------------------------------------------------
def test_on_the_path_lookahead_is_pi_over_2_and_bearing_is_the_tangent():
    out = _line_north((0.0, 0.0), (V, 0.0))
    _close(out.lookahead_angle_rad, math.pi / 2, what="lambda")
    _close(out.bearing_rad, 0.0, 1e-12, "bearing")
    _close(out.lateral_accel_mps2, 0.0, 1e-12, "a_lat")


@pytest.mark.parametrize("e_m", [91.0, 200.0])
def test_at_or_beyond_the_bound_lookahead_is_0_and_bearing_points_straight_at_the_path(e_m):
    # e_b = 91 m (13 m/s, T = 7 s). Right of a northbound line (east of it): the bearing is west, -pi/2
    out = _line_north((0.0, e_m), (V, 0.0))
    _close(out.track_error_m, e_m, what="e")
    _close(out.lookahead_angle_rad, 0.0, what="lambda")
    _close(out.bearing_rad, -math.pi / 2, what="bearing")


def test_halfway_to_the_bound_lookahead_is_pi_over_8():
    # e = e_b / 2 = 45.5 m: lambda = (pi/2) (0.5 - 1)^2 = pi/8 = 0.392699 rad
    out = _line_north((0.0, 45.5), (V, 0.0))
    _close(out.lookahead_angle_rad, math.pi / 8, what="lambda")


def test_right_of_a_northbound_path_bearing_is_north_west_and_acceleration_left():
    # e = +10 m (east), Vg = 13 m/s north, no wind: ebar = 10/91; lambda = (pi/2)(81/91)^2 = 1.244535 rad.
    # bearing = cos(lambda) (-n) + sin(lambda) t = (sin lambda, -cos lambda) = (0.947, -0.321):
    # bearing angle = -(pi/2 - lambda) = -0.326261 rad (north-west-ish).
    # air ref = 13 * bearing (min ground speed 5 < 13 leaves the nominal airspeed);
    # a_fb = kp (va x va_ref)/|va_ref| = kp * (13 * (-13 cos lambda)) / 13 = -13 kp cos lambda
    #      = -13 * 0.879646 * 0.320504 = -3.6651 m/s^2; feed-forward 0 on a line
    lam = (math.pi / 2) * (1.0 - 10.0 / 91.0) ** 2
    kp = 4.0 * math.pi * 0.7 / 10.0
    out = _line_north((0.0, 10.0), (V, 0.0))
    _close(out.track_error_m, 10.0, what="e")
    _close(out.lookahead_angle_rad, lam, what="lambda")
    _close(out.bearing_rad, -(math.pi / 2 - lam), what="bearing")
    assert -math.pi / 2 < out.bearing_rad < 0.0, f"bearing {out.bearing_rad} not north-west"
    _close(out.lateral_accel_mps2, -13.0 * kp * math.cos(lam), what="a_lat")
    _close(out.lateral_accel_mps2, -3.6651, 1e-4, "a_lat number")
    # the mirror image: left of the path -> bearing north-east, acceleration right
    left = _line_north((0.0, -10.0), (V, 0.0))
    _close(left.track_error_m, -10.0, what="e left")
    _close(left.bearing_rad, math.pi / 2 - lam, what="bearing left")
    _close(left.lateral_accel_mps2, 13.0 * kp * math.cos(lam), what="a_lat left")


def test_flying_the_wrong_way_holds_the_full_kp_va_demand():
    # 1 m right of a northbound line flying south at 13 m/s: the heading error is > 90 deg, so
    # a_fb = +kp Va (turn right, towards the west and the path) = 0.879646 * 13 = 11.4354 m/s^2;
    # the feed-forward is 0 (line, and max(vg . t, 0) = 0)
    out = _line_north((0.0, 1.0), (-V, 0.0))
    _close(out.lateral_accel_mps2, 4.0 * math.pi * 0.7 / 10.0 * 13.0, what="a_lat")


# ----------------------------------------------------------------------------------------------
# feasibility and the wind triangle
# ----------------------------------------------------------------------------------------------
def test_no_wind_bearing_is_fully_feasible():
    out = _line_north((0.0, 10.0), (V, 0.0))
    _close(out.feasibility, 1.0, what="feasibility")
    _close(out.feasibility_on_track, 1.0, what="feasibility on track")


def test_crosswind_stronger_than_airspeed_makes_the_bearing_infeasible():
    # on the path, bearing north, wind 14 m/s east; air velocity 13 m/s: (13 - 14)/1.5 < 0 -> 0
    air = (math.sqrt(13.0**2 - 12.0**2), -12.0)  # any 13 m/s air velocity
    wind = (0.0, 14.0)
    out = _line_north((0.0, 0.0), (air[0] + wind[0], air[1] + wind[1]), wind)
    _close(out.feasibility, 0.0, what="feasibility")
    _close(out.feasibility_on_track, 0.0, what="feasibility on track")


def test_crosswind_within_the_buffer_gives_feasibility_one_half():
    # bearing north, wind 12.25 m/s east, airspeed 13 m/s: |w x b| = 12.25, w . b = 0 (not headwind);
    # x = (13 - 12.25)/1.5 = 0.5; f = sin^2(pi/2 * 0.5) = 0.5
    air = (math.sqrt(13.0**2 - 12.25**2), -12.25)  # crabbing into the wind, ground track north
    wind = (0.0, 12.25)
    out = _line_north((0.0, 0.0), (air[0] + wind[0], air[1] + wind[1]), wind)
    _close(out.feasibility, 0.5, 1e-9, "feasibility")
    # wind triangle (min ground speed 5 > w . b = 0: needed = hypot(5, 12.25) = 13.23 m/s > 13, < 20):
    # air ref = along b + (w x b) n with w x b = -12.25 and n = (0, 1): heading atan2(-12.25, sqrt(13.23^2-12.25^2))
    needed = math.hypot(5.0, 12.25)
    _close(out.airspeed_ref_mps, needed, 1e-9, "airspeed ref")
    _close(out.airspeed_ref_heading_rad, math.atan2(-12.25, math.sqrt(needed**2 - 12.25**2)), 1e-9, "heading")


def test_headwind_component_makes_the_whole_wind_speed_count():
    # bearing north, wind 12.5 m/s from the north (w = (-12.5, 0)), airspeed 13: w . b < 0, so the source
    # compares the airspeed with |w| = 12.5, not with |w x b| = 0: x = 0.5/1.5 = 1/3, f = sin^2(pi/6) = 0.25
    wind = (-12.5, 0.0)
    out = _line_north((0.0, 0.0), (V + wind[0], 0.0), wind)
    _close(out.feasibility, 0.25, 1e-9, "feasibility")


def test_min_ground_speed_raises_the_airspeed_reference_up_to_the_maximum():
    # headwind 10 m/s on the bearing: needed = hypot(5 - (-10), 0) = 15 m/s > 13 nominal -> 15 m/s, north
    out = _line_north((0.0, 0.0), (3.0, 0.0), (-10.0, 0.0))
    _close(out.airspeed_ref_mps, 15.0, what="airspeed ref")
    _close(out.airspeed_ref_heading_rad, 0.0, what="heading")
    # headwind 18 m/s: needed 23 m/s > FW_AIRSPD_MAX 20 -> 20 m/s
    strong = _line_north((0.0, 0.0), (-5.0, 0.0), (-18.0, 0.0))
    _close(strong.airspeed_ref_mps, 20.0, what="airspeed ref at max")
    # NPFG_EN_MIN_GSP = 0: the nominal 13 m/s stays
    off = _line_north((0.0, 0.0), (3.0, 0.0), (-10.0, 0.0), NPFGParams(en_min_ground_speed=False))
    _close(off.airspeed_ref_mps, 13.0, what="airspeed ref, logic off")


def test_crosswind_triangle_heading_crabs_into_the_wind():
    # bearing north, wind 5 m/s east, no min-ground-speed raise (5 > w . b = 0 -> needed = hypot(5, 5)
    # = 7.07 < 13): air ref = sqrt(13^2 - 5^2) north + (w x b = -5) east = (12, -5): heading atan2(-5, 12)
    wind = (0.0, 5.0)
    out = _line_north((0.0, 0.0), (12.0, 0.0), wind)
    _close(out.airspeed_ref_mps, 13.0, what="airspeed ref")
    _close(out.airspeed_ref_heading_rad, math.atan2(-5.0, 12.0), what="heading")
    _close(out.lateral_accel_mps2, 0.0, 1e-12, "a_lat (already crabbing)")


# ----------------------------------------------------------------------------------------------
# curvature feed-forward
# ----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("clockwise", [True, False])
def test_on_a_circle_r20_flown_exactly_a_lat_is_v_squared_over_r(clockwise):
    # centre (0, 0), R = 20 m, aircraft at the north point (20, 0) on the circle, velocity 13 m/s along
    # the tangent, no wind: the feedback is 0 and the feed-forward is Va * 1 * kappa * Vg
    # = 13 * 13 / 20 = 8.45 m/s^2, to the right when clockwise
    d = 1.0 if clockwise else -1.0
    t = (0.0, d)
    out = NPFG().guide((20.0, 0.0), (0.0, d * V), (0.0, 0.0), V, (20.0, 0.0), t, d / 20.0)
    _close(out.lateral_accel_mps2, d * 169.0 / 20.0, 1e-9, "a_lat")
    _close(out.lateral_accel_ff_mps2, d * 8.45, 1e-9, "a_ff")


def test_inside_a_circle_the_feed_forward_uses_the_concentric_curvature():
    # clockwise circle R = 20 m, centre (0, 0); aircraft 5 m inside at (15, 0) flying east at 13 m/s.
    # closest (20, 0), t = (0, 1), n = (-1, 0): e = (-5, 0) . n = +5 m (inside = right of a clockwise path)
    # kappa_p = (1/20) / (1 - 5/20) = 1/15; a_ff = 13 * 1 * (1/15) * 13 = 11.2667 m/s^2
    # lambda = (pi/2)(1 - 5/91)^2; bearing = (cos lambda, sin lambda); a_fb = -13 kp cos lambda
    # a = a_fb + sin^2(lambda) a_ff
    lam = (math.pi / 2) * (1.0 - 5.0 / 91.0) ** 2
    kp = 4.0 * math.pi * 0.7 / 10.0
    a_ff = 13.0 * 13.0 / 15.0
    expected = -13.0 * kp * math.cos(lam) + math.sin(lam) ** 2 * a_ff
    out = NPFG().guide((15.0, 0.0), (0.0, V), (0.0, 0.0), V, (20.0, 0.0), (0.0, 1.0), 1.0 / 20.0)
    _close(out.track_error_m, 5.0, what="e")
    _close(out.lateral_accel_ff_mps2, math.sin(lam) ** 2 * a_ff, 1e-9, "weighted a_ff")
    _close(out.lateral_accel_mps2, expected, 1e-9, "a_lat")


# ----------------------------------------------------------------------------------------------
# bank
# ----------------------------------------------------------------------------------------------
def test_bank_is_atan_a_over_g_within_the_limit_and_clipped_beyond():
    lim = math.radians(50.0)  # FW_R_LIM default
    # 8.45 m/s^2: atan(8.45 / 9.80665) = atan(0.861660) = 0.711225 rad (40.75 deg) < 50 deg
    _close(bank_from_lateral_accel(8.45, lim), math.atan(8.45 / 9.80665), what="bank")
    _close(bank_from_lateral_accel(8.45, lim), 0.711225, 1e-5, "bank number")
    _close(bank_from_lateral_accel(-8.45, lim), -math.atan(8.45 / 9.80665), what="bank left")
    # 20 m/s^2: atan(2.039431) = 1.114913 rad > 0.872665 rad -> clipped to +-50 deg
    _close(bank_from_lateral_accel(20.0, lim), lim, what="bank clipped")
    _close(bank_from_lateral_accel(-20.0, lim), -lim, what="bank clipped left")


def test_impossible_parameters_are_refused_with_their_name():
    with pytest.raises(ValueError, match="damping"):
        NPFGParams(damping=1.5)
    with pytest.raises(ValueError, match="period_s"):
        NPFGParams(period_s=0.0)
    with pytest.raises(ValueError, match="period_safety_factor"):
        NPFGParams(period_safety_factor=0.5)
