"""ArduPlane's L1 guidance (fwjsb.control.l1) against hand-computed values.

Frame: x north, y east; a positive lateral acceleration turns right. Defaults: NAVL1_PERIOD 17 s, NAVL1_DAMPING
0.75, so K = 4 zeta^2 = 2.25 and, at Vg = 13 m/s, L1 = 0.75 * 17 * 13 / pi = 52.7599 m and
K Vg^2 / L1 = 2.25 * 169 / 52.7599 = 7.20718 m/s^2 (the demand at Nu = 90 deg).
"""

import math

import pytest

from fwjsb.control.l1 import (
    MODE_LINE,
    MODE_LOITER_CAPTURE,
    MODE_LOITER_CIRCLE,
    MODE_TO_A,
    L1Guidance,
    L1Params,
    bank_from_lateral_accel,
)

V = 13.0
L1_13 = 0.75 * 17.0 * 13.0 / math.pi  # 52.75986 m
A_MAX_13 = 4 * 0.75**2 * 13.0**2 / L1_13  # 7.20718 m/s^2
NORTH_LINE = ((0.0, 0.0), (1000.0, 0.0))


def guidance(dt_s=0.02, **params):
    return L1Guidance(L1Params(**params), dt_s)


def test_l1_distance_at_13_mps_is_52_76_m():
    out = guidance().waypoint((0.0, 0.0), (V, 0.0), *NORTH_LINE)
    assert L1_13 == pytest.approx(52.7599, abs=1e-4)
    assert out.l1_distance_m == pytest.approx(L1_13, rel=1e-12)
    # on the line, along it: nothing to correct
    assert out.lateral_accel_mps2 == 0.0 and out.crosstrack_m == 0.0 and out.mode == MODE_LINE


def test_aircraft_10m_left_of_northbound_line_turns_right_by_hand_value():
    # 10 m west of a northbound track = left of it. Nu2 = 0 (flying along it); Nu1 = asin(10 / 52.7599) =
    # asin(0.189538) = 0.190692 rad (10.9 deg: outside the 5 deg integrator window, so no integral).
    # a = 7.20718 * sin(0.190692) = 7.20718 * 0.189538 = 1.366 m/s^2, to the right.
    out = guidance().waypoint((0.0, -10.0), (V, 0.0), *NORTH_LINE)
    nu1 = math.asin(10.0 / L1_13)
    assert nu1 == pytest.approx(0.190692, abs=1e-6)
    assert out.nu_rad == pytest.approx(nu1, rel=1e-12)
    assert out.lateral_accel_mps2 == pytest.approx(A_MAX_13 * 10.0 / L1_13, rel=1e-12)
    assert out.lateral_accel_mps2 == pytest.approx(1.36604, abs=1e-5)
    assert out.crosstrack_m == -10.0  # positive right of the track: this is left
    assert out.integrator_rad == 0.0


def test_cross_track_and_heading_combine_with_the_integrator_inside_its_window():
    # 3 m right (east) of the northbound track, nose 5 deg left of it (course 355 deg):
    # Nu1 = asin(-3 / 52.7599) = -0.0568921 rad (-3.26 deg, inside the 5 deg window);
    # one step of the integrator: I = Nu1 * XTRACK_I * dt = -0.0568921 * 0.02 * 0.02 = -2.27568e-5 rad;
    # Nu2 = +5 deg = 0.0872665 rad (velocity left of the track -> positive, asks for a right turn);
    # Nu = Nu1 + I + Nu2 = 0.0303516 rad; a = 7.20718 * sin(0.0303516) = 0.218716 m/s^2.
    vel = (V * math.cos(math.radians(-5.0)), V * math.sin(math.radians(-5.0)))
    out = guidance().waypoint((0.0, 3.0), vel, *NORTH_LINE)
    nu1 = math.asin(-3.0 / L1_13)
    integ = nu1 * 0.02 * 0.02
    nu = nu1 + integ + math.radians(5.0)
    assert out.integrator_rad == pytest.approx(integ, rel=1e-12)
    assert out.integrator_rad == pytest.approx(-2.27568e-5, rel=1e-5)
    assert out.nu_rad == pytest.approx(nu, rel=1e-12)
    assert out.lateral_accel_mps2 == pytest.approx(A_MAX_13 * math.sin(nu), rel=1e-12)
    assert out.lateral_accel_mps2 == pytest.approx(0.218716, abs=1e-6)
    assert out.crosstrack_m == pytest.approx(3.0, abs=1e-12)


def test_sign_left_of_track_turns_right_right_of_track_turns_left_on_any_heading_of_line():
    # northbound line: west is left. Eastbound line: north is left. Left -> positive (right turn).
    g = guidance()
    assert g.waypoint((0.0, -20.0), (V, 0.0), *NORTH_LINE).lateral_accel_mps2 > 0
    g.reset()
    assert g.waypoint((0.0, 20.0), (V, 0.0), *NORTH_LINE).lateral_accel_mps2 < 0
    east_line = ((0.0, 0.0), (0.0, 1000.0))
    g.reset()
    out = g.waypoint((20.0, 0.0), (0.0, V), *east_line)
    assert out.lateral_accel_mps2 == pytest.approx(A_MAX_13 * 20.0 / L1_13, rel=1e-12) and out.crosstrack_m == -20.0


def test_large_cross_track_is_captured_at_45_deg():
    # 500 m left of the track: e / L1 = 9.48 is clamped to sin 45 deg, so Nu1 = 45 deg.
    g = guidance()
    # flying along the track: a = 7.20718 * sin(45 deg) = 5.09625 m/s^2 (turn towards it)
    out = g.waypoint((0.0, -500.0), (V, 0.0), *NORTH_LINE)
    assert out.nu_rad == pytest.approx(math.pi / 4, rel=1e-12)
    assert out.lateral_accel_mps2 == pytest.approx(A_MAX_13 * math.sqrt(0.5), rel=1e-12)
    assert out.lateral_accel_mps2 == pytest.approx(5.09625, abs=1e-5)
    # already on a 45 deg intercept (course 045): Nu2 = -45 deg cancels Nu1, so it holds the intercept
    vel = (V * math.sqrt(0.5), V * math.sqrt(0.5))
    out = g.waypoint((0.0, -500.0), vel, *NORTH_LINE)
    assert out.nu_rad == pytest.approx(0.0, abs=1e-12)
    assert out.lateral_accel_mps2 == pytest.approx(0.0, abs=1e-12)


def test_integrator_accumulates_only_within_5_deg_and_clamps_at_0_1_rad():
    # 2 m left: Nu1 = asin(2 / 52.7599) = 0.0379167 rad (2.17 deg, inside the window).
    # With dt = 1 s each call adds 0.0379167 * 0.02 * 1 = 7.58334e-4 rad: 10 calls -> 7.58334e-3 rad,
    # and the 0.1 rad clamp is reached after 0.1 / 7.58334e-4 = 131.9 calls.
    g = guidance(dt_s=1.0)
    nu1 = math.asin(2.0 / L1_13)
    assert nu1 == pytest.approx(0.0379167, abs=1e-7)
    for _ in range(10):
        out = g.waypoint((0.0, -2.0), (V, 0.0), *NORTH_LINE)
    assert out.integrator_rad == pytest.approx(10 * nu1 * 0.02, rel=1e-12)
    # the integral is added to Nu1
    assert out.nu_rad == pytest.approx(nu1 + 10 * nu1 * 0.02, rel=1e-12)
    for _ in range(200):
        out = g.waypoint((0.0, -2.0), (V, 0.0), *NORTH_LINE)
    assert out.integrator_rad == 0.1
    # 10 m left: Nu1 = 10.9 deg, outside the window: the integrator holds (here at its clamp) ...
    out = g.waypoint((0.0, -10.0), (V, 0.0), *NORTH_LINE)
    assert out.integrator_rad == 0.1
    # ... and from zero it never starts
    g.reset()
    for _ in range(50):
        out = g.waypoint((0.0, -10.0), (V, 0.0), *NORTH_LINE)
    assert out.integrator_rad == 0.0
    # XTRACK_I = 0 disables it
    g = guidance(dt_s=1.0, xtrack_i=0.0)
    for _ in range(10):
        out = g.waypoint((0.0, -2.0), (V, 0.0), *NORTH_LINE)
    assert out.integrator_rad == 0.0


def test_far_behind_a_flies_straight_at_a():
    # 200 m south of A (> L1, along / dist = -1 < cos 135 deg): aim at A. Flying east, A is due north
    # (90 deg to the left): Nu = -90 deg, a = -7.20718 m/s^2 (full left).
    g = guidance()
    out = g.waypoint((-200.0, 0.0), (0.0, V), *NORTH_LINE)
    assert out.mode == MODE_TO_A
    assert out.nu_rad == pytest.approx(-math.pi / 2, rel=1e-12)
    assert out.lateral_accel_mps2 == pytest.approx(-A_MAX_13, rel=1e-12)
    # flying straight at A: nothing to correct
    out = g.waypoint((-200.0, 0.0), (V, 0.0), *NORTH_LINE)
    assert out.mode == MODE_TO_A and out.lateral_accel_mps2 == pytest.approx(0.0, abs=1e-12)
    # 40 m behind A (inside L1): the line law, not 'fly to A'
    assert g.waypoint((-40.0, 0.0), (V, 0.0), *NORTH_LINE).mode == MODE_LINE


def test_prevent_indecision_keeps_the_turn_direction_when_flying_away():
    # On the track, flying almost straight away from B (course 179 deg, then 181 deg): Nu2 = -179 deg then
    # +179 deg. Both beyond 0.9 pi with B 180 deg off the nose: the second keeps the first's sign, so the
    # demand stays a full left turn, -7.20718 m/s^2, instead of flipping to +7.20718.
    def vel(course_deg):
        return V * math.cos(math.radians(course_deg)), V * math.sin(math.radians(course_deg))

    g = guidance()
    first = g.waypoint((500.0, 0.0), vel(179.0), *NORTH_LINE)
    second = g.waypoint((500.0, 0.0), vel(181.0), *NORTH_LINE)
    assert first.lateral_accel_mps2 == pytest.approx(-A_MAX_13, rel=1e-12)
    assert second.lateral_accel_mps2 == pytest.approx(-A_MAX_13, rel=1e-12)
    g.reset()  # without the memory, 181 deg alone turns right
    assert g.waypoint((500.0, 0.0), vel(181.0), *NORTH_LINE).lateral_accel_mps2 == pytest.approx(A_MAX_13, rel=1e-12)


def test_ground_speed_floor_uses_the_nose():
    # at rest: Vg = 0.1 m/s along the heading; L1 = 0.75 * 17 * 0.1 / pi = 0.405845 m; 10 m left on a
    # northbound line, nose north: Nu1 = asin(clamp(10 / 0.4058)) = 45 deg; a = 2.25 * 0.01 / 0.405845 * sin 45
    out = guidance().waypoint((0.0, -10.0), (0.0, 0.0), *NORTH_LINE, heading_rad=0.0)
    l1 = 0.75 * 17.0 * 0.1 / math.pi
    assert out.l1_distance_m == pytest.approx(l1, rel=1e-12)
    assert out.lateral_accel_mps2 == pytest.approx(2.25 * 0.01 / l1 * math.sqrt(0.5), rel=1e-12)


# ------------------------------------------------------------------------------------------------------
# loiter
# ------------------------------------------------------------------------------------------------------
# PD gains at P = 17 s, zeta = 0.75: omega = 2 pi / 17 = 0.369599 rad/s, Kx = omega^2 = 0.136604 1/s^2,
# Kv = 2 * 0.75 * omega = 0.554399 1/s.
OMEGA = 2 * math.pi / 17.0
KX = OMEGA**2
KV = 1.5 * OMEGA


def test_on_the_circle_flying_tangent_demands_v2_over_r():
    # R = 20 m, north of the centre flying east = clockwise: e_r = 0, no radial speed, so only the
    # centripetal term: a = 13^2 / 20 = 8.45 m/s^2 to the right.
    g = guidance()
    out = g.loiter((20.0, 0.0), (0.0, V), (0.0, 0.0), 20.0, clockwise=True)
    assert out.mode == MODE_LOITER_CIRCLE
    assert out.lateral_accel_mps2 == pytest.approx(169.0 / 20.0, rel=1e-12)
    assert out.crosstrack_m == pytest.approx(0.0, abs=1e-12)
    # the same point flown counter-clockwise (west): -8.45 m/s^2
    out = g.loiter((20.0, 0.0), (0.0, -V), (0.0, 0.0), 20.0, clockwise=False)
    assert out.lateral_accel_mps2 == pytest.approx(-169.0 / 20.0, rel=1e-12)
    # east of the centre flying south is also clockwise
    out = g.loiter((0.0, 20.0), (-V, 0.0), (0.0, 0.0), 20.0, clockwise=True)
    assert out.lateral_accel_mps2 == pytest.approx(8.45, rel=1e-12)


def test_inside_the_circle_uses_the_circle_law_with_its_pd_term():
    # 30 m from the centre of a 50 m circle, tangent clockwise: e_r = -20 m;
    # a = Kx e_r + V^2 / max(25, 30) = 0.136604 * -20 + 169 / 30 = -2.73207 + 5.63333 = 2.90126 m/s^2
    out = guidance().loiter((30.0, 0.0), (0.0, V), (0.0, 0.0), 50.0, clockwise=True)
    assert out.mode == MODE_LOITER_CIRCLE and out.crosstrack_m == pytest.approx(-20.0, abs=1e-12)
    assert out.lateral_accel_mps2 == pytest.approx(KX * -20.0 + 169.0 / 30.0, rel=1e-12)
    assert out.lateral_accel_mps2 == pytest.approx(2.90126, abs=1e-5)


def test_far_outside_the_circle_uses_the_capture_law():
    # 500 m north of the centre of a 50 m clockwise circle, flying west: the centre is due south, 90 deg
    # left: Nu = -90 deg, a_capture = -7.20718 m/s^2. The circle law would ask for
    # Kx * 450 + 13^2 / 500 = 61.472 + 0.338 = 61.81 m/s^2; capture turns less, and we are outside: capture.
    g = guidance()
    out = g.loiter((500.0, 0.0), (0.0, -V), (0.0, 0.0), 50.0, clockwise=True)
    assert out.mode == MODE_LOITER_CAPTURE
    assert out.nu_rad == pytest.approx(-math.pi / 2, rel=1e-12)
    assert out.lateral_accel_mps2 == pytest.approx(-A_MAX_13, rel=1e-12)
    assert out.crosstrack_m == pytest.approx(450.0, rel=1e-12)
    # flying straight at the centre: Nu = 0, no turn yet
    out = g.loiter((500.0, 0.0), (-V, 0.0), (0.0, 0.0), 50.0, clockwise=True)
    assert out.mode == MODE_LOITER_CAPTURE and out.lateral_accel_mps2 == pytest.approx(0.0, abs=1e-12)


def test_capture_hands_over_to_circle_where_the_demands_cross():
    # Outside a 50 m clockwise circle, flying tangent clockwise (east, north of the centre): capture asks for
    # Nu = +90 deg, 7.20718 m/s^2; the circle law for Kx e_r + 169 / (50 + e_r).
    #   e_r = 60 m: 0.136604 * 60 + 169 / 110 = 8.19621 + 1.53636 = 9.73257 > 7.20718 -> capture (7.20718)
    #   e_r = 10 m: 0.136604 * 10 + 169 / 60  = 1.36604 + 2.81667 = 4.18270 < 7.20718 -> circle (4.18270)
    g = guidance()
    far = g.loiter((110.0, 0.0), (0.0, V), (0.0, 0.0), 50.0, clockwise=True)
    assert far.mode == MODE_LOITER_CAPTURE
    assert far.lateral_accel_mps2 == pytest.approx(A_MAX_13, rel=1e-12)
    near = g.loiter((60.0, 0.0), (0.0, V), (0.0, 0.0), 50.0, clockwise=True)
    assert near.mode == MODE_LOITER_CIRCLE
    assert near.lateral_accel_mps2 == pytest.approx(KX * 10.0 + 169.0 / 60.0, rel=1e-12)
    assert near.lateral_accel_mps2 == pytest.approx(4.18270, abs=1e-5)


def test_circle_pd_term_uses_the_outbound_radial_speed():
    # On a 50 m clockwise circle (e_r = 0), flying east with 2 m/s outward (north): v_out = 2, v_t = 13.
    # a_circle = Kv * 2 + 13^2 / 50 = 1.10880 + 3.38 = 4.48880 m/s^2. Capture: Nu = atan2(13, -2) = 98.7 deg,
    # clamped to 90 deg; but e_r = 0 is not outside, so the circle law flies.
    out = guidance().loiter((50.0, 0.0), (2.0, V), (0.0, 0.0), 50.0, clockwise=True)
    assert out.mode == MODE_LOITER_CIRCLE
    assert out.lateral_accel_mps2 == pytest.approx(KV * 2.0 + 169.0 / 50.0, rel=1e-12)


def test_circle_pd_demand_is_not_negative_when_flying_outward_the_wrong_way():
    # 30 m inside a 50 m clockwise circle (at 20 m from the centre), flying outward (north) and the wrong way
    # (west): PD = Kx * -30 + Kv * 5 = -4.09811 + 2.77199 = -1.32611 -> clamped to 0; centripetal
    # 13^2 / max(25, 20) = 6.76: a = +6.76 (keeps turning right, round to the right direction).
    out = guidance().loiter((20.0, 0.0), (5.0, -V), (0.0, 0.0), 50.0, clockwise=True)
    assert out.mode == MODE_LOITER_CIRCLE
    assert KX * -30.0 + KV * 5.0 == pytest.approx(-1.32611, abs=1e-5)
    assert out.lateral_accel_mps2 == pytest.approx(169.0 / 25.0, rel=1e-12)


# ------------------------------------------------------------------------------------------------------
# bank
# ------------------------------------------------------------------------------------------------------
def test_bank_from_lateral_accel_and_its_limits():
    # 8.45 m/s^2 level: atan(8.45 / 9.80665) = 40.7502 deg
    assert math.degrees(bank_from_lateral_accel(8.45, 0.0, math.radians(45))) == pytest.approx(40.7502, abs=1e-4)
    assert bank_from_lateral_accel(8.45, 0.0, math.radians(45)) == pytest.approx(math.atan(8.45 / 9.80665),
                                                                                  rel=1e-12)
    assert bank_from_lateral_accel(-8.45, 0.0, math.radians(45)) == pytest.approx(-math.atan(8.45 / 9.80665),
                                                                                   rel=1e-12)
    # the roll limit
    assert bank_from_lateral_accel(8.45, 0.0, math.radians(30)) == pytest.approx(math.radians(30), rel=1e-12)
    assert bank_from_lateral_accel(-20.0, 0.0, math.radians(30)) == pytest.approx(-math.radians(30), rel=1e-12)
    # pitched 20 deg: atan(8.45 / (9.80665 cos 20 deg)) = atan(0.916960) = 42.5196 deg
    assert math.degrees(bank_from_lateral_accel(8.45, math.radians(20), math.radians(80))) == pytest.approx(
        42.5196, abs=1e-4)
    # pitch beyond 60 deg counts as 60: atan(8.45 / (9.80665 * 0.5)) = 59.8745 deg
    assert bank_from_lateral_accel(8.45, math.radians(75), math.radians(80)) == pytest.approx(
        math.atan(8.45 / (9.80665 * 0.5)), rel=1e-12)
    assert math.degrees(math.atan(8.45 / (9.80665 * 0.5))) == pytest.approx(59.8745, abs=1e-4)


def test_params_reject_impossible_values():
    with pytest.raises(ValueError, match="period_s"):
        L1Params(period_s=0.0)
    with pytest.raises(ValueError, match="xtrack_i"):
        L1Params(xtrack_i=-0.1)
    with pytest.raises(ValueError, match="dt_s"):
        L1Guidance(L1Params(), 0.0)
