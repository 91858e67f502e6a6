"""ArduPilot's TECS (fwjsb.control.tecs) against hand-computed values.

Numbers used throughout (defaults; g = 9.80665):
    STE rate limits: max = CLMB_MAX g = 49.03325 W/kg, min = -SINK_MIN g = -19.6133 W/kg
    K_thr2STE = (49.03325 + 19.6133) / (1 - 0) = 68.64655 W/kg per unit throttle
    K_STE2thr = 1 / (TIME_CONST K_thr2STE) = 1 / (5 * 68.64655) = 0.00291347 per J/kg
    at V = 13 m/s: SKE = 84.5 J/kg; V g = 127.48645
"""

import math

import pytest

from fwjsb.control.tecs import TECS, TECSParams

G = 9.80665
DT = 0.02
K_THR2STE = (5.0 + 2.0) * G  # 68.64655
K_STE2THR = 1.0 / (5.0 * K_THR2STE)  # 0.00291347


def tecs(h_m=100.0, airspeed_mps=13.0, pitch_rad=0.0, throttle=0.45, **params):
    t = TECS(TECSParams(**params), DT)
    t.reset(h_m, airspeed_mps, pitch_rad, throttle)
    return t


def test_reset_gives_no_startup_step():
    # steady flight at the reset state: the first outputs are the reset pitch and throttle
    for accel in (0.0, None):
        t = tecs(h_m=120.0, airspeed_mps=14.0, pitch_rad=0.07, throttle=0.6)
        out = t.update(120.0, 0.0, 14.0, 120.0, 14.0, 0.0, accel)
        assert out.pitch_rad == pytest.approx(0.07, abs=1e-15)
        assert out.throttle == pytest.approx(0.6, abs=1e-15)
        assert out.height_demand_m == 120.0 and out.airspeed_demand_mps == 14.0
        assert out.ste_error_j_per_kg == 0.0 and out.seb_error_j_per_kg == 0.0
        assert out.pitch_integrator == pytest.approx(0.07, abs=1e-15)  # the integrators hold the trim pitch
        assert out.throttle_integrator == pytest.approx(0.6 - 0.45, abs=1e-15)


def test_energy_errors_and_rates_2m_low_climbing_1mps():
    # h = 98 m for a demand of 100 m, V = 13 m/s on its demand, climbing at 1 m/s:
    #   STE error = g * 2 = 19.6133 J/kg (below the speed-margin clamp 0.5 (13^2 - 9^2) = 44 J/kg)
    #   SEB error = 1 * 19.6133 - 1 * 0 = 19.6133 J/kg; SEB rate demand = 0 + 19.6133 / 5 = 3.92266 W/kg
    #   STE rate demand = 19.6133 / 5 = 3.92266 W/kg; its error 3.92266 - g * 1 = -5.88399 W/kg, filtered
    #   from 0 with coefficient 2 dt = 0.04: -0.235360 W/kg
    out = tecs().update(98.0, 1.0, 13.0, 100.0, 13.0, 0.0, 0.0)
    assert out.ste_error_j_per_kg == pytest.approx(2.0 * G, rel=1e-12)
    assert out.seb_error_j_per_kg == pytest.approx(2.0 * G, rel=1e-12)
    assert out.seb_rate_demand_w_per_kg == pytest.approx(2.0 * G / 5.0, rel=1e-12)
    assert out.ste_rate_error_w_per_kg == pytest.approx(0.04 * (2.0 * G / 5.0 - G), rel=1e-12)
    assert out.ste_rate_error_w_per_kg == pytest.approx(-0.235360, abs=1e-6)


def test_airspeed_filter_step_and_kinetic_energy_error():
    # measured 12 m/s while the filter holds 13: error -1, rate integrator -1 * 2^2 * 0.02 = -0.08,
    # filter rate -0.08 + 0 (accel) - 1 * 2 * sqrt(2) = -2.90843 m/s^2, new estimate 13 - 0.0581686 = 12.941831 m/s;
    # SKE = 0.5 * 12.941831^2 = 83.745501 J/kg against the demand's 84.5: STE error 0.754499 J/kg
    out = tecs().update(100.0, 0.0, 12.0, 100.0, 13.0, 0.0, 0.0)
    tas = 13.0 + (-1.0 * 4.0 * DT - 2.0 * math.sqrt(2.0)) * DT
    assert tas == pytest.approx(12.941831, abs=1e-6)
    assert out.ste_error_j_per_kg == pytest.approx(84.5 - 0.5 * tas**2, rel=1e-12)
    assert out.ste_error_j_per_kg == pytest.approx(0.754499, abs=1e-6)


def test_without_accelerometer_the_filter_integrator_tracks_the_airspeed_rate():
    # a 0.5 m/s^2 airspeed ramp: in steady state the second-order filter has no error and its integrator
    # equals the ramp's slope; with the accelerometer given, the rate is the (5-point averaged) accelerometer.
    for accel in (None, 0.5):
        t = tecs()
        for k in range(1, 1001):  # 20 s
            t.update(100.0, 0.0, 13.0 + 0.5 * k * DT, 100.0, 13.0, 0.0, accel)
        assert t.vdot_mps2 == pytest.approx(0.5, abs=1e-6)


def test_the_speed_filter_runs_in_update_50hz_at_its_own_rate_and_update_leaves_it_alone():
    """AP_TECS::update_50hz -> _update_speed every speed_dt_s, update_pitch_throttle every dt_s: five 0.02 s speed
    steps of the 12 m/s measurement move the estimate as five steps of the single-rate filter at 0.02 s do, and the
    10 Hz update after them does not step it again. The 5-sample average spans the fast samples: accelerations 1..5
    average 3."""
    fast = TECS(TECSParams(), 0.1, speed_dt_s=DT)
    fast.reset(100.0, 13.0, 0.0, 0.45)
    single = tecs()
    for k in range(1, 6):
        fast.update_50hz(12.0, float(k))
        single._update_speed(12.0, float(k), DT)
    assert fast.tas_mps == single.tas_mps and fast.vdot_mps2 == pytest.approx(3.0)
    before = fast.tas_mps
    fast.update(100.0, 0.0, 99.0, 100.0, 13.0, 0.0, 99.0)  # its airspeed and acceleration are not read
    assert fast.tas_mps == before and fast.vdot_mps2 == pytest.approx(3.0)
    with pytest.raises(RuntimeError, match="update_50hz: this TECS runs its speed filter in update"):
        tecs().update_50hz(13.0, 0.0)
    with pytest.raises(ValueError, match="speed_dt_s: must be > 0 and at most dt_s"):
        TECS(TECSParams(), 0.1, speed_dt_s=0.2)


def test_steady_throttle_is_cruise_plus_the_bank_term():
    # zero errors, wings level: throttle = TRIM_THROTTLE = 0.45
    out = tecs(throttle=0.45, throttle_slew_pct_per_s=0.0).update(100.0, 0.0, 13.0, 100.0, 13.0, 0.0, 0.0)
    assert out.throttle == pytest.approx(0.45, abs=1e-15)
    # banked 30 deg: + RLL2THR (1/cos^2 - 1) / K_thr2STE = 10 * (1/0.75 - 1) / 68.64655 = 0.0485579
    out = tecs(throttle=0.45, throttle_slew_pct_per_s=0.0).update(100.0, 0.0, 13.0, 100.0, 13.0,
                                                                  math.radians(30.0), 0.0)
    assert out.throttle == pytest.approx(0.45 + 10.0 * (1.0 / 0.75 - 1.0) / K_THR2STE, rel=1e-12)
    assert out.throttle == pytest.approx(0.498558, abs=1e-6)
    assert out.throttle_integrator == 0.0


def test_below_the_height_demand_the_throttle_goes_up_by_hand_value():
    # 5 m low at 13 m/s: the potential error g * 5 = 49.03 J/kg is clamped to the speed margin
    # 0.5 (13^2 - 9^2) = 44 J/kg. STE rate demand 49.03325 / 5 = 9.80665 W/kg; its error filtered: 0.04 * 9.80665.
    #   PD + FF = (44 + 0.5 * 0.392266) * 0.00291347 + 0.45 + 9.80665 / 68.64655 = 0.721621
    #   integrator = 44 * 0.3 * 0.02 * 0.00291347 = 0.000769157;  throttle = 0.722391
    out = tecs(throttle_slew_pct_per_s=0.0).update(95.0, 0.0, 13.0, 100.0, 13.0, 0.0, 0.0)
    pdff = (44.0 + 0.5 * 0.04 * G) * K_STE2THR + 0.45 + G / K_THR2STE
    integ = 44.0 * 0.3 * DT * K_STE2THR
    assert out.ste_error_j_per_kg == pytest.approx(44.0, rel=1e-12)
    assert out.throttle_integrator == pytest.approx(integ, rel=1e-12)
    assert out.throttle == pytest.approx(pdff + integ, rel=1e-12)
    assert out.throttle == pytest.approx(0.722391, abs=1e-6)
    # THR_SLEWRATE 100 %/s lets the PD + FF part move only 0.02 per 0.02 s step: 0.45 + 0.02 + 0.000769157
    out = tecs().update(95.0, 0.0, 13.0, 100.0, 13.0, 0.0, 0.0)
    assert out.throttle == pytest.approx(0.47 + integ, rel=1e-12)
    # and above the demand it goes down
    assert tecs().update(105.0, 0.0, 13.0, 100.0, 13.0, 0.0, 0.0).throttle < 0.45


def test_too_slow_with_speed_weight_1_pitches_down_by_hand_value():
    # flying 13 m/s, demand 15: the speed demand may rise at 0.5 * 49.03325 / 13 = 1.885894 m/s^2, so it
    # becomes 13.0377179 m/s; SKE demand 0.5 * 13.0377179^2 = 84.991044 J/kg, SKE 84.5.
    #   SEB error = 0 - (84.991044 - 84.5) = -0.491044; SEB rate demand -0.491044 / 5 = -0.0982088;
    #   with PTCH_DAMP 0.3 (estimate 0): total -0.0982088 * 1.3 = -0.127671
    #   SEB integrator -0.0982088 * 0.3 * 0.02 = -0.000589253; KE integrator (84.5 - 84.991044) * 0.02 / 5
    #   = -0.00196418; pitch = (-0.127671 - 0.000589253 - 0.00196418) / 127.48645 = -0.00102148 rad
    out = tecs().update(100.0, 0.0, 13.0, 100.0, 15.0, 0.0, 0.0)
    tas_dem = 13.0 + 0.5 * 5.0 * G / 13.0 * DT
    ske_dem = 0.5 * tas_dem**2
    seb_rate = -(ske_dem - 84.5) / 5.0
    pitch = (1.3 * seb_rate + seb_rate * 0.3 * DT + (84.5 - ske_dem) * DT / 5.0) / (13.0 * G)
    assert out.airspeed_demand_mps == pytest.approx(tas_dem, rel=1e-12)
    assert out.airspeed_demand_mps == pytest.approx(13.0377179, abs=1e-7)
    assert out.seb_error_j_per_kg == pytest.approx(-(ske_dem - 84.5), rel=1e-12)
    assert out.pitch_rad == pytest.approx(pitch, rel=1e-9)
    assert out.pitch_rad == pytest.approx(-0.00102148, abs=1e-8)
    assert out.throttle > 0.45  # and the throttle adds the kinetic energy


def test_speed_demand_decelerates_at_the_interpolated_sink_energy_rate():
    # from 13 toward 9 m/s: the limit runs from 0.9 * -19.6133 / 12 = -1.470998 m/s^2 at cruise (12) to
    # 0.9 * -49.03325 / 22 = -2.005906 at max (22); at 13: -1.470998 + 0.1 * (-2.005906 + 1.470998) = -1.524488,
    # so the demand becomes 13 - 1.524488 * 0.02 = 12.969510 m/s
    out = tecs().update(100.0, 0.0, 13.0, 100.0, 9.0, 0.0, 0.0)
    rate = -1.8 * G / 12.0 + 0.1 * (-4.5 * G / 22.0 + 1.8 * G / 12.0)
    assert out.airspeed_demand_mps == pytest.approx(13.0 + rate * DT, rel=1e-12)
    assert out.airspeed_demand_mps == pytest.approx(12.969510, abs=1e-6)


def test_height_demand_step_climbs_at_most_climb_max():
    # a 100 m step from 0 m, the aircraft not (yet) climbing: the two-point average gives 50 m then 100 m,
    # far above the rate-limited demand, which rises 5 m/s * 0.02 s = 0.1 m per step; the HDEM_TCONST filter
    # (coefficient 0.02 / 3.02) follows it. First step: demand 0.1 * 0.02 / 3.02 = 6.62252e-4 m, climb-rate
    # demand 0.1 / 3 = 0.0333333 m/s. For the first second nothing saturates, so the ramp is exact.
    t = tecs(h_m=0.0)
    out = t.update(0.0, 0.0, 13.0, 100.0, 13.0, 0.0, 0.0)
    assert out.height_demand_m == pytest.approx(0.1 * 0.02 / 3.02, rel=1e-12)
    assert out.climb_rate_demand_mps == pytest.approx(0.1 / 3.0, rel=1e-12)
    coef, lpf = 0.02 / 3.02, 0.1 * 0.02 / 3.02
    for k in range(2, 51):
        ramp = 0.1 * k
        rate, lpf = (ramp - lpf) / 3.0, lpf + coef * (ramp - lpf)
        out = t.update(0.0, 0.0, 13.0, 100.0, 13.0, 0.0, 0.0)
        assert out.height_demand_m == pytest.approx(lpf, rel=1e-12)
        assert out.climb_rate_demand_mps == pytest.approx(rate, rel=1e-12)
    # over a longer climb (the demand's rate limit then shrinks as the pitch saturates) it never exceeds 5 m/s
    last = out.height_demand_m
    for _ in range(1000):
        out = t.update(0.0, 0.0, 13.0, 100.0, 13.0, 0.0, 0.0)
        assert out.height_demand_m - last <= 5.0 * DT + 1e-12
        assert out.climb_rate_demand_mps <= 5.0 + 1e-12
        last = out.height_demand_m
    # and a 100 m step down sinks at most SINK_MAX = 5 m/s
    t = tecs(h_m=100.0)
    last = 100.0
    for _ in range(500):
        out = t.update(100.0, 0.0, 13.0, 0.0, 13.0, 0.0, 0.0)
        assert out.height_demand_m - last >= -5.0 * DT - 1e-12
        assert out.climb_rate_demand_mps >= -5.0 - 1e-12
        last = out.height_demand_m


def test_pitch_and_throttle_stay_within_their_limits_and_reach_them():
    # far below / above the demand for 40 s (the aircraft held where it is): both outputs end at their limits
    for h_dem, pitch_end, thr_end in ((300.0, math.radians(15.0), 1.0), (-100.0, math.radians(-25.0), 0.0)):
        t = tecs()
        for _ in range(2000):
            out = t.update(100.0, 0.0, 13.0, h_dem, 13.0, 0.0, 0.0)
            assert math.radians(-25.0) <= out.pitch_rad <= math.radians(15.0)
            assert 0.0 <= out.throttle <= 1.0
            assert abs(out.throttle_integrator) <= 0.5  # half the throttle range
        assert out.pitch_rad == pytest.approx(pitch_end, abs=1e-12)
        assert out.throttle == pytest.approx(thr_end, abs=1e-12)


def test_vert_acc_limits_the_pitch_rate():
    # 50 m low: the unlimited first pitch demand is far above dt VERT_ACC / V = 0.02 * 7 / 13 = 0.0107692 rad
    out = tecs().update(50.0, 0.0, 13.0, 100.0, 13.0, 0.0, 0.0)
    assert out.pitch_rad == pytest.approx(0.02 * 7.0 / 13.0, rel=1e-12)
    # vert_acc_mps2 = inf is the current ArduPilot source (its limit has no effect): the demand jumps further
    assert tecs(vert_acc_mps2=math.inf).update(50.0, 0.0, 13.0, 100.0, 13.0, 0.0, 0.0).pitch_rad > 0.02


def test_underspeed_gives_full_throttle_and_pitches_for_speed_even_below_the_height():
    # 8 m/s (< 0.9 * AIRSPEED_MIN 9 = 8.1) at full throttle: underspeed. SPDWEIGHT becomes 2 (potential weight
    # 0), the speed demand is held at >= 9 m/s: SEB error = -(0.5 * 81 - 0.5 * 64) = -8.5 J/kg, so pitch goes
    # down although the aircraft is 50 m low; the unlimited -0.0287 rad is rate-limited to
    # -0.02 * 7 / 8 = -0.0175 rad.
    t = tecs(airspeed_mps=8.0, throttle=1.0)
    out = t.update(100.0, 0.0, 8.0, 150.0, 13.0, 0.0, 0.0)
    assert out.underspeed
    assert out.throttle == 1.0
    assert out.seb_error_j_per_kg == pytest.approx(-8.5, rel=1e-12)
    assert out.pitch_rad == pytest.approx(-0.02 * 7.0 / 8.0, rel=1e-12)
    # at 13 m/s the same height error pitches up
    assert tecs().update(100.0, 0.0, 13.0, 150.0, 13.0, 0.0, 0.0).pitch_rad > 0
    # slow but at part throttle is not underspeed
    assert not tecs(airspeed_mps=8.0, throttle=0.5).update(100.0, 0.0, 8.0, 150.0, 13.0, 0.0, 0.0).underspeed


def test_underspeed_clears_3_s_after_the_last_slow_sample_once_15_percent_fast():
    # slow (8 m/s) for one step, then 11 m/s (> 1.15 * 9 = 10.35) while still 50 m low: the flag stays while
    # below the height demand, until 3 s have passed since the estimate was last below 8.1 m/s (step 1)
    t = tecs(airspeed_mps=8.0, throttle=1.0)
    assert t.update(100.0, 0.0, 8.0, 150.0, 13.0, 0.0, 0.0).underspeed
    flags = [t.update(100.0, 0.0, 11.0, 150.0, 13.0, 0.0, 0.0).underspeed for _ in range(200)]
    assert all(flags[:140])  # up to 2.8 s after the slow sample
    assert not any(flags[160:])  # from 3.2 s on
    # once above the (filtered) height demand, and no longer slow, it clears at once
    t = tecs(airspeed_mps=8.0, throttle=1.0)
    t.update(100.0, 0.0, 8.0, 150.0, 13.0, 0.0, 0.0)
    out = t.update(101.0, 0.0, 11.0, 90.0, 13.0, 0.0, 0.0)
    assert out.height_demand_m < 101.0 and not out.underspeed


def test_airspeed_estimate_floor_stops_its_rate_integrator_winding_down():
    # airspeed 0 for 10 s: the estimate stops at 3 m/s, and below 3.1 m/s its rate integrator only may rise
    t = tecs()
    for _ in range(500):
        t.update(100.0, 0.0, 0.0, 100.0, 13.0, 0.0, 0.0)
    assert t.tas_mps == 3.0
    pinned = t.tas_rate_integ_mps2
    for _ in range(500):
        t.update(100.0, 0.0, 0.0, 100.0, 13.0, 0.0, 0.0)
    assert t.tas_rate_integ_mps2 == pinned


def test_params_reject_impossible_values():
    with pytest.raises(ValueError, match="time_const_s"):
        TECSParams(time_const_s=0.0)
    with pytest.raises(ValueError, match="spd_weight"):
        TECSParams(spd_weight=2.5)
    with pytest.raises(ValueError, match="pitch_min_rad"):
        TECSParams(pitch_min_rad=0.5, pitch_max_rad=0.2)
    with pytest.raises(ValueError, match="airspeeds"):
        TECSParams(airspeed_cruise_mps=30.0)
