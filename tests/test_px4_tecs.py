"""PX4's TECS (fwjsb.control.px4_tecs) against hand-computed values.

Numbers used throughout (defaults; g = 9.80665, dt = 0.02 s, PX4's 50 Hz):
    STE rate limits: max = CLMB_MAX g = 5 g = 49.03325 W/kg, min = -SINK_MIN g = -2 g = -19.6133 W/kg
    k = 1 / (max - min) = 1 / 68.64655 per W/kg (STE rate to throttle)
    at V = 15 m/s: V g = 147.09975
    STE rate filter coefficient dt / (dt + STE_R_TC) = 0.02 / 0.42 = 0.0476190
    pitch step limit dt VERT_ACC / V = 0.02 * 7 / 15 = 0.0093333 rad
"""

import math

import pytest

from fwjsb.control.px4_tecs import (
    PX4TECS,
    PX4AirspeedSetpoint,
    PX4SlewRate,
    PX4TECSParams,
)

G = 9.80665
DT = 0.02
STE_MAX = 5.0 * G  # 49.03325
STE_MIN = -2.0 * G  # -19.6133
K_THR = 1.0 / (STE_MAX - STE_MIN)  # 1 / 68.64655
ALPHA_STE = DT / (DT + 0.4)  # 0.0476190


def tecs(h_m=100.0, climb_rate_mps=0.0, airspeed_mps=15.0, pitch_rad=None, throttle=None, **params):
    t = PX4TECS(PX4TECSParams(**params), DT)
    t.reset(h_m, climb_rate_mps, airspeed_mps, pitch_rad, throttle)
    return t


def test_px4_start_in_level_flight_gives_zero_pitch_and_trim_throttle():
    # PX4's initialize zeroes the integrators: level, on speed, on height, every rate setpoint and error is 0, so
    # pitch = 0 / (V g) + 0 = 0 and throttle = trim + 0 = FW_THR_TRIM 0.6
    out = tecs().update(100.0, 0.0, 15.0, 100.0, 15.0, 0.0)
    assert out.pitch_rad == 0.0 and out.throttle == 0.6
    assert out.height_rate_setpoint_mps == 0.0 and out.airspeed_rate_setpoint_mps2 == 0.0
    assert out.ste_rate_setpoint == 0.0 and out.seb_rate_setpoint == 0.0
    assert out.pitch_integrator_rad == 0.0 and out.throttle_integrator == 0.0
    assert out.altitude_reference_m == 100.0 and out.height_rate_reference_mps == 0.0
    assert out.underspeed_ratio == 0.0 and not out.underspeed


def test_seeded_reset_gives_no_startup_step():
    # steady flight at the reset state: the integrators hold the reset pitch and throttle (0.55 = trim 0.6 - 0.05)
    t = tecs(pitch_rad=0.05, throttle=0.55)
    for _ in range(3):
        out = t.update(100.0, 0.0, 15.0, 100.0, 15.0, 0.0)
        assert out.pitch_rad == pytest.approx(0.05, abs=1e-15)
        assert out.throttle == pytest.approx(0.55, abs=1e-15)
    assert out.pitch_integrator_rad == pytest.approx(0.05, abs=1e-15)
    assert out.throttle_integrator == pytest.approx(-0.05, abs=1e-15)


def test_airspeed_filter_gain_and_first_step():
    # s = 1 / SPD_STD = 1 / 0.07 = 14.285714, r = SPD_PRC_STD / SPD_DEV_STD^2 = 0.2 / 0.04 = 5, d = s + r = 19.285714,
    # c = sqrt(0.2 (2 s + r)) = sqrt(6.7142857) = 2.5911939
    # K00 = s c / d = 0.7407407 * 2.5911939 = 1.9194029, K01 = r / d = 0.2592593,
    # K10 = s^2 0.2 / d = 40.816327 / 19.285714 = 2.1164021, K11 = r c / d = 0.2592593 * 2.5911939 = 0.6717910
    t = tecs()
    (k00, k01), (k10, k11) = t.kalman_gain
    assert (k00, k01, k10, k11) == pytest.approx((1.9194029, 0.2592593, 2.1164021, 0.6717910), abs=1e-6)
    # from (15, 0) measuring 16 m/s with rate input 0: innovations (1, 0);
    # speed = 15 + 0.02 * 1.9194029 = 15.0383881, rate = 0 + 0.02 * 2.1164021 = 0.0423280 m/s^2
    out = t.update(100.0, 0.0, 16.0, 100.0, 15.0, 0.0)
    assert out.airspeed_filtered_mps == pytest.approx(15.0383881, abs=1e-6)
    assert out.airspeed_rate_filtered_mps2 == pytest.approx(0.0423280, abs=1e-6)
    # the rate input counts too: 2 m/s^2 measured at the same speed: speed 15 + 0.02 * 0.2592593 * 2 = 15.0103704,
    # rate 0.02 * 0.6717910 * 2 = 0.0268716
    out = tecs().update(100.0, 0.0, 15.0, 100.0, 15.0, 0.0, 2.0)
    assert out.airspeed_filtered_mps == pytest.approx(15.0103704, abs=1e-6)
    assert out.airspeed_rate_filtered_mps2 == pytest.approx(0.0268716, abs=1e-6)


def test_airspeed_filter_clips_at_zero_speed():
    # from (0.01, 0) measuring 0 with rate -100: speed 0.01 + 0.02 (K00 (-0.01) + K01 (-100)) = -0.5089 < 0 -> 0;
    # the speed innovation that gives 0: (-0.01 / 0.02 - K01 (-100)) / K00 = 25.4259259 / 1.9194029 = 13.246790;
    # rate = 0.02 (K10 13.246790 + K11 (-100)) = 0.02 (28.035533 - 67.179101) = -0.782871 m/s^2
    t = tecs(airspeed_mps=0.01)
    out = t.update(100.0, 0.0, 0.0, 100.0, 15.0, 0.0, -100.0)
    assert out.airspeed_filtered_mps == 0.0
    assert out.airspeed_rate_filtered_mps2 == pytest.approx(-0.782871, abs=1e-6)
    assert math.isfinite(out.pitch_rad) and math.isfinite(out.throttle)


def test_reference_model_first_step_after_a_height_step():
    # demand 50 m above: the stopping speed sqrt(b^2 + 8 * 7 * 50) / 2 - b / 2 = 26.4 m/s (b = 4 * 49 / 1000 = 0.196)
    # is clamped to min(CLMB_R_SP 3, CLMB_MAX 5) = 3 m/s. Jerk 1000 m/s^3 reaches VERT_ACC 7 m/s^2 after
    # T1 = 7 / 1000 = 0.007 s: a = 7, v = 0.5 * 1000 * 0.007^2 = 0.0245, x = 1000 * 0.007^3 / 6 = 5.716667e-5;
    # then 0.013 s at 7 m/s^2 (T2 = (3 - 0.049) / 7 = 0.42 s is longer): v = 0.0245 + 7 * 0.013 = 0.1155 m/s,
    # x += 0.0245 * 0.013 + 0.5 * 7 * 0.013^2 = 0.00091, so x = 0.000967167 m above the start
    out = tecs().update(100.0, 0.0, 15.0, 150.0, 15.0, 0.0)
    assert out.height_rate_reference_mps == pytest.approx(0.1155, abs=1e-12)
    assert out.altitude_reference_m - 100.0 == pytest.approx(0.000967167, abs=1e-9)
    # height rate setpoint = (x_ref - h) / ALT_TC + HRATE_FF v_ref = 0.000967167 / 5 + 0.3 * 0.1155 = 0.0348434 m/s
    assert out.height_rate_setpoint_mps == pytest.approx(0.000967167 / 5.0 + 0.3 * 0.1155, abs=1e-9)
    assert out.seb_rate_setpoint == pytest.approx(G * out.height_rate_setpoint_mps, rel=1e-12)


def test_reference_model_climbs_at_the_target_rate_and_stops_on_the_demand():
    # up 50 m at FW_T_CLMB_R_SP = 3 m/s, then down 30 m at FW_T_SINK_R_SP = 2 m/s; the reference ignores the
    # aircraft (altitude branch), so feed it a steady state
    t = tecs()
    refs = [t.update(100.0, 0.0, 15.0, 150.0, 15.0, 0.0) for _ in range(int(30 / DT))]
    assert max(r.height_rate_reference_mps for r in refs) == pytest.approx(3.0, abs=1e-9)
    assert max(r.altitude_reference_m for r in refs) == pytest.approx(150.0, abs=0.05)
    assert refs[-1].altitude_reference_m == pytest.approx(150.0, abs=0.02)
    assert abs(refs[-1].height_rate_reference_mps) < 0.05
    refs = [t.update(100.0, 0.0, 15.0, 120.0, 15.0, 0.0) for _ in range(int(30 / DT))]
    assert min(r.height_rate_reference_mps for r in refs) == pytest.approx(-2.0, abs=1e-9)
    assert refs[-1].altitude_reference_m == pytest.approx(120.0, abs=0.02)


def test_slower_airspeed_demand_feed_forward_below_trim_and_pitch_rate_limit():
    # V 15, V_sp 14: V'_sp = (14 - 15) / TAS_TC 5 = -0.2 m/s^2 (within 0.5 * -19.6133 / 15 = -0.654);
    # SKE'_sp = V_sp V'_sp = 14 * -0.2 = -2.8 W/kg (the setpoint airspeed, not the measured 15)
    # throttle: feed-forward below trim 0.6 - 2.8 * 0.6 / 19.6133 = 0.5143438; damping (-2.8 - 0) * 0.05 * k =
    # -0.0020394; integrator -2.8 * 0.02 * 0.02 * k = -0.0000163; sum 0.5122881
    out = tecs().update(100.0, 0.0, 15.0, 100.0, 14.0, 0.0)
    assert out.airspeed_rate_setpoint_mps2 == pytest.approx(-0.2, abs=1e-12)
    assert out.ste_rate_setpoint == pytest.approx(-2.8, abs=1e-12)
    ff = 0.6 - 2.8 * 0.6 / (2.0 * G)
    assert ff == pytest.approx(0.5143438, abs=1e-7)
    assert out.throttle_integrator == pytest.approx(-2.8 * 0.02 * DT * K_THR, rel=1e-12)
    assert out.throttle == pytest.approx(ff - 2.8 * 0.05 * K_THR - 2.8 * 0.02 * DT * K_THR, rel=1e-12)
    assert out.throttle == pytest.approx(0.5122881, abs=1e-7)
    # pitch: SEB'_sp = 0 - (-2.8) = 2.8 W/kg; (2.8 * PTCH_DAMP 0.1 + SEB_R_FF 1 * 2.8) / (15 g) = 3.08 / 147.09975 =
    # 0.0209382 rad plus the integrator's 2.8 * 0.1 / 147.09975 * 0.02 = 0.0000381; but one step may move the
    # pitch only dt VERT_ACC / V = 0.0093333 rad
    assert out.seb_rate_setpoint == pytest.approx(2.8, abs=1e-12)
    assert out.pitch_integrator_rad == pytest.approx(2.8 * 0.1 / (15 * G) * DT, rel=1e-12)
    assert out.pitch_rad == pytest.approx(DT * 7.0 / 15.0, rel=1e-12)
    # without the rate limit (VERT_ACC 100; 100 * 0.02 / 15 = 0.133 rad), the full value 0.0209763
    out = tecs(vert_acc_mps2=100.0).update(100.0, 0.0, 15.0, 100.0, 14.0, 0.0)
    assert out.pitch_rad == pytest.approx(3.08 / (15 * G) + 2.8 * 0.1 / (15 * G) * DT, rel=1e-12)
    assert out.pitch_rad == pytest.approx(0.0209763, abs=1e-7)
    # SEB_R_FF 2 doubles the feed-forward part: (0.28 + 5.6) / 147.09975 + 0.0000381 = 0.0400105
    out = tecs(vert_acc_mps2=100.0, seb_rate_ff=2.0).update(100.0, 0.0, 15.0, 100.0, 14.0, 0.0)
    assert out.pitch_rad == pytest.approx(5.88 / (15 * G) + 2.8 * 0.1 / (15 * G) * DT, rel=1e-12)


def test_bank_feed_forward_above_trim():
    # 60 deg bank: load factor 2, STE'_sp = RLL2THR 15 * (2 - 1) = 15 W/kg; feed-forward above trim
    # 0.6 + 15 * (1 - 0.6) / 49.03325 = 0.7223659; damping 15 * 0.05 * k = 0.0109256 (the STE rate estimate is 0);
    # integrator 15 * 0.02 * 0.02 * k = 0.0000874; sum 0.7333789
    out = tecs().update(100.0, 0.0, 15.0, 100.0, 15.0, math.radians(60.0))
    assert out.ste_rate_setpoint == pytest.approx(15.0, rel=1e-12)
    assert out.throttle == pytest.approx(0.6 + 15 * 0.4 / STE_MAX + 15 * 0.05 * K_THR + 15 * 0.02 * DT * K_THR,
                                         rel=1e-12)
    assert out.throttle == pytest.approx(0.7333789, abs=1e-7)
    assert out.pitch_rad == 0.0  # the turn asks for energy, not for a different balance


def test_height_rate_setpoint_clamp_gives_full_feed_forward():
    # measured 100 m below the reference: (100 - 0) / 5 = 20 m/s, clamped to CLMB_MAX 5 m/s; SPE'_sp = 5 g is the STE
    # rate limit, so the feed-forward is the maximum throttle
    out = tecs().update(0.0, 0.0, 15.0, 100.0, 15.0, 0.0)
    assert out.height_rate_setpoint_mps == 5.0
    assert out.ste_rate_setpoint == pytest.approx(STE_MAX, rel=1e-12)
    assert out.throttle == 1.0
    # and 100 m above it: -SINK_MAX 5 m/s, STE'_sp clamped to -SINK_MIN g, feed-forward the minimum throttle
    out = tecs().update(200.0, 0.0, 15.0, 100.0, 15.0, 0.0)
    assert out.height_rate_setpoint_mps == -5.0
    assert out.ste_rate_setpoint == pytest.approx(STE_MIN, rel=1e-12)
    assert out.throttle == 0.0


def test_ste_rate_filter_first_step():
    # reset level (filter on 0), then climbing at 1 m/s: raw STE rate g * 1 = 9.80665, filtered 0.0476190 * 9.80665 =
    # 0.4669833 W/kg
    out = tecs().update(100.0, 1.0, 15.0, 100.0, 15.0, 0.0)
    assert out.ste_rate_estimate == pytest.approx(ALPHA_STE * G, rel=1e-12)
    assert out.ste_rate_estimate == pytest.approx(0.4669833, abs=1e-7)
    # the SEB rate estimate is unfiltered: w_p g h' = 9.80665, its error 0 - 9.80665
    assert out.seb_rate_estimate == pytest.approx(G, rel=1e-12)
    assert out.seb_rate_error == pytest.approx(-G, rel=1e-12)


def test_underspeed_ratio_below_the_minimum_airspeed():
    # V_start = V_min - 0.15 V_trim = 10 - 2.25 = 7.75, V_full = 10 - 4.5 = 5.5; at 7 m/s: 1 - (7 - 5.5) / 2.25 = 1/3
    # throttle = 1/3 * 1 + 2/3 * 0.6 = 0.7333333 (on the 7 m/s demand: no energy rate setpoint)
    out = tecs(airspeed_mps=7.0).update(100.0, 0.0, 7.0, 100.0, 7.0, 0.0)
    assert out.underspeed_ratio == pytest.approx(1.0 / 3.0, rel=1e-12) and out.underspeed
    assert out.throttle == pytest.approx(1.0 / 3.0 + 2.0 / 3.0 * 0.6, rel=1e-12)
    # weights: w = 2 r + (1 - r) SPDWEIGHT = 2/3 + 2/3 = 4/3, so w_p = 2/3, w_k = 4/3; demanding 8 m/s:
    # V'_sp = 1 / 5 = 0.2, SKE'_sp = 8 * 0.2 = 1.6, SEB'_sp = -4/3 * 1.6 = -2.1333333 W/kg
    out = tecs(airspeed_mps=7.0).update(100.0, 0.0, 7.0, 100.0, 8.0, 0.0)
    assert out.seb_rate_setpoint == pytest.approx(-4.0 / 3.0 * 1.6, rel=1e-12)
    # the throttle integrator is faded by (1 - r): 1.6 * 0.02 * 0.02 * k * 2/3
    assert out.throttle_integrator == pytest.approx(1.6 * 0.02 * DT * K_THR * 2.0 / 3.0, rel=1e-12)
    # fully undersped at 5.5 m/s and below: full throttle; no underspeed at 7.75 and above
    assert tecs(airspeed_mps=5.0).update(100.0, 0.0, 5.0, 100.0, 5.0, 0.0).throttle == 1.0
    out = tecs(airspeed_mps=8.0).update(100.0, 0.0, 8.0, 100.0, 8.0, 0.0)
    assert out.underspeed_ratio == 0.0 and out.throttle == 0.6


def test_integrators_do_not_wind_into_a_saturated_output():
    # throttle at its maximum (seeded: integrator 1.0 - 0.6 = 0.4): a faster demand (positive STE rate error) must
    # not raise the integrator; a slower one (-2.8 W/kg) lowers it by 2.8 * 0.02 * 0.02 * k = 1.63154e-5
    out = tecs(throttle=1.0).update(100.0, 0.0, 15.0, 100.0, 16.0, 0.0)
    assert out.throttle_integrator == pytest.approx(0.4, abs=1e-15) and out.throttle == 1.0
    out = tecs(throttle=1.0).update(100.0, 0.0, 15.0, 100.0, 14.0, 0.0)
    assert out.throttle_integrator == pytest.approx(0.4 - 2.8 * 0.02 * DT * K_THR, abs=1e-12)
    # pitch at its maximum 30 deg (integrator 0.5235988): a slower demand (SEB rate error +2.8) is blocked; a faster
    # one (SEB'_sp = -16 * 0.2 = -3.2) lowers it by 3.2 * 0.1 / (15 g) * 0.02 = 4.35079e-5 rad
    pmax = math.radians(30.0)
    out = tecs(pitch_rad=pmax).update(100.0, 0.0, 15.0, 100.0, 14.0, 0.0)
    assert out.pitch_integrator_rad == pytest.approx(pmax, abs=1e-15) and out.pitch_rad == pytest.approx(pmax)
    out = tecs(pitch_rad=pmax).update(100.0, 0.0, 15.0, 100.0, 16.0, 0.0)
    assert out.pitch_integrator_rad == pytest.approx(pmax - 3.2 * 0.1 / (15 * G) * DT, abs=1e-12)
    # and at the minimum throttle a lower demand can't wind it further down
    out = tecs(throttle=0.0).update(100.0, 0.0, 15.0, 100.0, 14.0, 0.0)
    assert out.throttle_integrator == pytest.approx(-0.6, abs=1e-15) and out.throttle == 0.0


def test_throttle_slew_rate():
    # FW_THR_SLEW_MAX 0.5 /s: at most 0.02 * 1 * 0.5 = 0.01 per step, from the reset's 0.6 towards full throttle
    out = tecs(throttle_slew_per_s=0.5).update(0.0, 0.0, 15.0, 100.0, 15.0, 0.0)
    assert out.throttle == pytest.approx(0.61, abs=1e-12)


def test_throttle_trim_per_call_is_clamped_to_the_limits():
    # PX4 passes a trim each call (PerformanceModel::getTrimThrottle, clamped to the throttle limits)
    assert tecs().update(100.0, 0.0, 15.0, 100.0, 15.0, 0.0, throttle_trim=0.5).throttle == 0.5
    assert tecs(throttle_max=0.8).update(100.0, 0.0, 15.0, 100.0, 15.0, 0.0, throttle_trim=0.9).throttle == 0.8


@pytest.mark.parametrize("bad", [
    {"alt_time_const_s": 0.0}, {"vert_acc_mps2": -1.0}, {"spd_weight": 2.5}, {"thr_integ": -0.1},
    {"pitch_min_rad": 0.6}, {"throttle_min": 1.0}, {"throttle_trim": 1.2}, {"airspeed_trim_mps": 25.0},
    {"hrate_ff": float("nan")}, {"airspeed_std_mps": 0.0},
])
def test_params_are_validated(bad):
    with pytest.raises(ValueError):
        PX4TECSParams(**bad)


def test_dt_is_validated():
    for dt in (0.0, 0.0005, 1.5):
        with pytest.raises(ValueError):
            PX4TECS(PX4TECSParams(), dt)


def test_slew_helpers():
    # FW_PN_R_SLEW_MAX 90 deg/s: 1.8 deg per 0.02 s step
    roll = PX4SlewRate(math.radians(90.0))
    assert roll.update(math.radians(45.0), DT) == pytest.approx(math.radians(1.8), rel=1e-12)
    roll.set(math.radians(10.0))
    assert roll.update(math.radians(10.5), DT) == pytest.approx(math.radians(10.5), rel=1e-12)
    # airspeed setpoint: 1 m/s^2 from the current airspeed; limited to FW_AIRSPD_MIN 10 .. MAX 20; no setpoint = trim
    sp = PX4AirspeedSetpoint(PX4TECSParams())
    sp.reset(12.0)
    assert sp.update(18.0, DT) == pytest.approx(12.02, abs=1e-12)
    assert sp.update(None, DT) == pytest.approx(12.04, abs=1e-12)  # towards trim 15
    sp.reset(8.0)  # starts at max(min, airspeed) = 10
    assert sp.update(5.0, DT) == 10.0
    sp.reset(19.99)
    assert sp.update(25.0, DT) == 20.0  # the target is clamped to 20 before the slew
    assert sp.update(25.0, DT, airspeed_min_mps=12.0) == 20.0
    sp.reset(10.0)
    assert sp.update(10.0, DT, airspeed_min_mps=12.0) == pytest.approx(12.0)  # a raised minimum is jumped to


def _fly_point_mass(h0, v0, h_dem, v_dem, seconds, bank_rad=0.0):
    """A point mass on energy: thrust 8 m/s^2 per unit throttle against drag that balances 0.6 at 15 m/s and grows
    0.08 m/s^2 per m/s; the flight path angle follows pitch minus a 0.04 rad angle of attack with a 0.5 s lag.
    Full throttle climbs at about 5 m/s at 15 m/s, as CLMB_MAX says."""
    thrust, drag_slope, alpha0, tau = 8.0, 0.08, 0.04, 0.5
    t = PX4TECS(PX4TECSParams(), DT)
    h, v, gamma = h0, v0, 0.0
    t.reset(h, 0.0, v, alpha0, 0.6 + drag_slope * (v0 - 15.0) / thrust)
    history = []
    for _ in range(int(seconds / DT)):
        out = t.update(h, v * math.sin(gamma), v, h_dem, v_dem, bank_rad)
        vdot = thrust * (out.throttle - 0.6) - drag_slope * (v - 15.0) - G * math.sin(gamma)
        gamma += (out.pitch_rad - alpha0 - gamma) / tau * DT
        h += v * math.sin(gamma) * DT
        v += vdot * DT
        history.append((h, v, out))
    return history


@pytest.mark.parametrize("h_dem, v_dem", [(130.0, 17.0), (80.0, 13.0), (100.0, 18.0)])
def test_closed_loop_point_mass_converges(h_dem, v_dem):
    history = _fly_point_mass(100.0, 15.0, h_dem, v_dem, 120.0)
    for h, v, out in history:
        assert math.isfinite(h) and math.isfinite(v) and 0.0 <= out.throttle <= 1.0
        assert math.radians(-30.0) <= out.pitch_rad <= math.radians(30.0)
    h, v, out = history[-1]
    assert h == pytest.approx(h_dem, abs=0.3)
    assert v == pytest.approx(v_dem, abs=0.2)
    # no more than a small overshoot past the demanded height
    heights = [x[0] for x in history]
    assert max(heights) <= max(h_dem, 100.0) + 1.5 and min(heights) >= min(h_dem, 100.0) - 1.5
    # the trim the integrators learn: throttle 0.6 + 0.08 (V - 15) / 8, pitch = the 0.04 rad angle of attack
    assert out.throttle == pytest.approx(0.6 + 0.08 * (v_dem - 15.0) / 8.0, abs=0.01)
    assert out.pitch_rad == pytest.approx(0.04, abs=0.01)


def test_closed_loop_turn_settles_where_the_roll_feed_forward_is_balanced():
    # a 30 deg bank, and no extra drag in the model: the RLL2THR feed-forward 15 (1/cos 30 - 1) = 2.32051 W/kg is
    # then wrong, and both integrators act on rate errors only, so the aircraft settles where the energy errors cancel
    # it: STE'_sp = 0 and SEB'_sp = 0 give SPE'_sp = SKE'_sp = -1.160254 W/kg, i.e.
    # h = 100 + 1.160254 * ALT_TC 5 / g = 100.59157 m and V = 15 + 1.160254 * TAS_TC 5 / V_sp 15 = 15.38675 m/s
    history = _fly_point_mass(100.0, 15.0, 100.0, 15.0, 300.0, bank_rad=math.radians(30.0))
    h, v, out = history[-1]
    offset = 0.5 * 15.0 * (1.0 / math.cos(math.radians(30.0)) - 1.0)
    assert offset == pytest.approx(1.160254, abs=1e-6)
    assert h == pytest.approx(100.0 + offset * 5.0 / G, abs=0.005)
    assert v == pytest.approx(15.0 + offset * 5.0 / 15.0, abs=0.005)
    assert out.ste_rate_setpoint == pytest.approx(0.0, abs=0.01)
