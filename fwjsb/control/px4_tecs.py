"""PX4's TECS, total energy control of height and airspeed (src/lib/tecs/TECS.cpp), for a PX4-style baseline.

Written from the source, not copied from it: PX4 main at commit defccfa9 (2024-12-20; TECS.cpp last changed in
4713a673, 2024-09-05), the version split into the classes TECSAirspeedFilter, TECSAltitudeReferenceModel,
TECSControl and TECS, with the defaults of src/modules/fw_pos_control/fw_path_navigation_params.c and
src/lib/fw_performance_model/performance_model_params.c. Unlike ArduPilot's TECS (fwjsb.control.tecs) this one
closes no energy loop of its own: height and airspeed errors become a height rate and an airspeed rate setpoint,
and throttle and pitch track the total energy rate STE' = SPE' + SKE' and the balance rate SEB' = w_p SPE' - w_k SKE'.
Energy rates are specific (per unit mass), W/kg = m^2/s^3.

Airspeed filter (TECSAirspeedFilter::update), a steady-state Kalman filter of a constant-rate model on x = (V, V'),
fed with the measured airspeed and an airspeed rate (FixedwingPositionControl gives 0, see `update`):
    x- = (V + dt V', V'),  x = x- + dt K (z - x-),  z = (V_meas, V'_meas)
    s = 1/SPD_STD, r = SPD_PRC_STD / SPD_DEV_STD^2, d = s + r, c = sqrt(SPD_PRC_STD (2 s + r))
    K = [[s c / d, r / d], [s^2 SPD_PRC_STD / d, r c / d]]   (defaults: [[1.91940, 0.25926], [2.11640, 0.67179]])
    a speed below zero is clipped to 0, its rate recomputed with the innovation that gives zero speed
Altitude reference (TECSAltitudeReferenceModel::update, altitude branch; motion_planning/VelocitySmoothing.cpp,
mathlib/math/TrajMath.hpp computeMaxSpeedFromDistance): every step a jerk-limited (JERK_MAX), acceleration-limited
(VERT_ACC) velocity trajectory is replanned from the reference's state (h_ref, h'_ref, h''_ref) towards
    h'_target = sign(D) (sqrt(b^2 + 8 VERT_ACC |D|) - b) / 2,  D = h_demand - h_ref,  b = 4 VERT_ACC^2 / JERK_MAX,
    clamped to -min(SINK_R_SP, SINK_MAX) .. min(CLMB_R_SP, CLMB_MAX) (the speed from which it can stop at D)
and followed for dt; this gives h_ref and the height rate reference h'_ref.
Control (TECSControl::update):
    STE'_max = CLMB_MAX g, STE'_min = -SINK_MIN g                                     _calculateTotalEnergyRateLimit
    V'_sp = clamp((V_sp - V) / TAS_TC, 0.5 STE'_min / V, 0.5 STE'_max / V)              _calcAirspeedControlOutput
    h'_sp = clamp((h_ref - h) / ALT_TC + HRATE_FF h'_ref, -SINK_MAX, CLMB_MAX)          _calcAltitudeControlOutput
    SPE'_sp = g h'_sp, SKE'_sp = V_sp V'_sp, SPE' = g h', SKE' = V V'                   _calcSpecificEnergyRates
    r_u = 1 - clamp((V - V_full) / (V_start - V_full), 0, 1),                          _detectUnderspeed
        V_start = V_min - 0.15 V_trim, V_full = V_min - 0.3 V_trim (neither below 0)
    w = 2 r_u + (1 - r_u) SPDWEIGHT, w_p = clamp(2 - w, 0, 2), w_k = clamp(w, 0, 2)    _updateSpeedAltitudeWeights
    SEB'_sp = w_p SPE'_sp - w_k SKE'_sp, SEB' = w_p SPE' - w_k SKE'                    _calcPitchControlSebRate
    I_p += (SEB'_sp - SEB') I_GAIN_PIT / (V g) dt, not further into a pitch limit       _calcPitchControlUpdate
    theta = clamp(((SEB'_sp - SEB') PTCH_DAMP + SEB_R_FF SEB'_sp) / (V g) + I_p)         _calcPitchControlOutput
    theta moves at most dt VERT_ACC / V per step, then is clamped again                 _calcPitchControl
    STE'_est = low-pass(SPE' + SKE'), coefficient dt / (dt + STE_R_TC)                  _calcThrottleControl
    STE'_sp = clamp(SPE'_sp + SKE'_sp + RLL2THR (n - 1), STE'_min, STE'_max), n = 1/cos(phi)
                                                                                        _calcThrottleControlSteRate
    k = 1 / (STE'_max - STE'_min)
    I_t += (STE'_sp - STE'_est) THR_INTEG k (1 - r_u) dt, not further into a throttle limit
                                                                                        _calcThrottleControlUpdate
    thr_ff = trim + STE'_sp (max - trim) / STE'_max above zero, trim + STE'_sp (trim - min) / |STE'_min| below
    thr = r_u thr_max + (1 - r_u) ((STE'_sp - STE'_est) THR_DAMPING k + thr_ff + I_t), clamped
                                                                                        _calcThrottleControlOutput
    the throttle moves at most dt (max - min) THR_SLEW_MAX per step (0 disables), then is clamped
                                                                                        _calcThrottleControl
There is no energy error term: the height and airspeed errors act only through h'_sp and V'_sp.

Units SI. All airspeeds are true airspeeds and EAS2TAS = 1 (PX4 feeds TECS equivalent airspeed and scales it with
eas_to_tas; at our altitudes the two are equal), and the air density is sea level's, so the performance model's
scaling of CLMB_MAX and SINK_MIN with density and weight (PerformanceModel::getMaximumClimbRate,
getMinimumSinkRate) is 1. One call interval, the fixed `dt_s`, replaces PX4's measured interval.

Left out on purpose:
  - fast descend (FW_T_F_ALT_ERR, -1 by default disables it: TECS::_setFastDescend, the lerp of the airspeed
    setpoint towards the maximum in calcTrueAirspeedSetpoint, the wider airspeed-rate limits, the weight
    1 + fast_descend, the throttle blend towards its minimum, the reference model reset while it is engaged);
  - the direct height-rate mode (hgt_rate_sp finite; ManualVelocitySmoothingZ; PX4's manual altitude and position
    modes), so the altitude branch of the reference model always runs;
  - flight without an airspeed sensor (airspeed_enabled false: trim airspeed, weight 0, integrator handling) and
    switching underspeed detection off (PX4 does so only while landing);
  - PX4's own resets: DT_MIN / DT_MAX re-initialisation, handle_alt_step, resetIntegrals outside `reset`;
  - what FixedwingPositionControl adds around TECS (see the report that came with this module): the FW_PSP_OFF pitch
    offset (0 by default), the trim throttle's airspeed and density mapping (FW_THR_ASPD_MIN/MAX, 0 = off by
    default; pass `throttle_trim` to `update` to use your own), the low-height altitude time constant
    (FW_T_THR_LOW_HGT, off by default), landing, takeoff, gliding and VTOL handling, the minimum airspeed's raise
    with load factor and wind, and NPFG's airspeed reference. The setpoint slews it applies are available here as
    `PX4SlewRate` and `PX4AirspeedSetpoint`, for the caller to use.
  - nothing about uncommanded descents or climb-out: PX4 removed them from TECS (commits 76116d79, e16f98c2, 2023).

Deliberate differences:
  - `reset` may seed the integrators so that a first update in steady flight returns the given pitch and throttle
    (no start-up transient); PX4's TECS::initialize zeroes them. Pass pitch_rad=None, throttle=None for PX4's start.
  - float64 instead of PX4's float32.
  - _calcPitchControlUpdate divides by V g with no guard; here V is floored at FLT_EPSILON, as the other divisions
    by V in the source are.
  - `update` takes the pitch and the throttle now (keyword arguments) only for a uniform interface: PX4's
    TECS::update takes `pitch` but never reads it, and takes no throttle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import NamedTuple

G_MPS2 = 9.80665  # CONSTANTS_ONE_G (lib/geo/geo.h)
FLT_EPSILON = 1.1920929e-07  # the float32 epsilon PX4 uses as its zero threshold and division guard

# TECS.hpp, _control_param.tas_error_percentage (no parameter sets it): the underspeed ramp starts 15 % of the trim
# airspeed below the minimum airspeed and is complete another 15 % below
TAS_ERROR_FRACTION = 0.15
# TECS.hpp, _reference_param.jerk_max (no parameter sets it): the reference's vertical jerk limit, m/s^3. So high
# that the reference is in effect acceleration-limited (VERT_ACC is reached in 7 ms)
JERK_MAX_MPS3 = 1000.0
# TECS.hpp DT_MIN / DT_MAX: PX4 skips shorter intervals and re-initialises after longer ones; we refuse both
DT_MIN_S = 0.001
DT_MAX_S = 1.0
# TECS.hpp set_altitude_error_time_constant / set_airspeed_error_time_constant: gain = 1 / max(tc, 0.1)
MIN_TIME_CONST_S = 0.1
# FixedwingPositionControl.hpp ASPD_SP_SLEW_RATE: the airspeed setpoint moves at most 1 m/s per s
ASPD_SP_SLEW_RATE_MPS2 = 1.0


@dataclass(frozen=True)
class PX4TECSParams:
    """PX4 parameter defaults (PARAM_DEFINE_FLOAT) for TECS and the values FixedwingPositionControl gives it."""

    alt_time_const_s: float = 5.0  # FW_T_ALT_TC
    tas_time_const_s: float = 5.0  # FW_T_TAS_TC
    hrate_ff: float = 0.3  # FW_T_HRATE_FF, gain from the reference's height rate to the height rate setpoint
    thr_damping: float = 0.05  # FW_T_THR_DAMPING (FW_T_THR_DAMP in older releases)
    thr_integ: float = 0.02  # FW_T_THR_INTEG (FW_T_INTEG_GAIN / FW_T_I_GAIN_THR in older releases)
    pitch_integ: float = 0.1  # FW_T_I_GAIN_PIT
    ptch_damp: float = 0.1  # FW_T_PTCH_DAMP
    rll2thr: float = 15.0  # FW_T_RLL2THR, W/kg of STE rate per unit of extra load factor (n - 1)
    spd_weight: float = 1.0  # FW_T_SPDWEIGHT: 0 pitch flies height only, 2 pitch flies speed only
    climb_max_mps: float = 5.0  # FW_T_CLMB_MAX (performance model, sea level, nominal weight)
    sink_min_mps: float = 2.0  # FW_T_SINK_MIN (performance model, sea level, nominal weight)
    sink_max_mps: float = 5.0  # FW_T_SINK_MAX
    vert_acc_mps2: float = 7.0  # FW_T_VERT_ACC
    ste_rate_time_const_s: float = 0.4  # FW_T_STE_R_TC
    seb_rate_ff: float = 1.0  # FW_T_SEB_R_FF
    climb_rate_target_mps: float = 3.0  # FW_T_CLMB_R_SP, the reference's climb rate in auto modes
    sink_rate_target_mps: float = 2.0  # FW_T_SINK_R_SP, the reference's sink rate in auto modes
    airspeed_std_mps: float = 0.07  # FW_T_SPD_STD
    airspeed_rate_std_mps2: float = 0.2  # FW_T_SPD_DEV_STD
    airspeed_process_std_mps2: float = 0.2  # FW_T_SPD_PRC_STD
    throttle_trim: float = 0.6  # FW_THR_TRIM; the caller sets it from the airframe's trim
    throttle_min: float = 0.0  # FW_THR_MIN
    throttle_max: float = 1.0  # FW_THR_MAX
    throttle_slew_per_s: float = 0.0  # FW_THR_SLEW_MAX, fraction of the throttle range per s; 0 disables
    pitch_min_rad: float = math.radians(-30.0)  # FW_P_LIM_MIN
    pitch_max_rad: float = math.radians(30.0)  # FW_P_LIM_MAX
    airspeed_min_mps: float = 10.0  # FW_AIRSPD_MIN
    airspeed_trim_mps: float = 15.0  # FW_AIRSPD_TRIM
    airspeed_max_mps: float = 20.0  # FW_AIRSPD_MAX (TECS uses it only for fast descend; PX4AirspeedSetpoint uses it)

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            if not isinstance(value, float | int) or isinstance(value, bool) or not math.isfinite(value):
                raise ValueError(f"{f.name}: must be a finite number, got {value!r}")
        positive = ("alt_time_const_s", "tas_time_const_s", "climb_max_mps", "sink_min_mps", "sink_max_mps",
                    "vert_acc_mps2", "climb_rate_target_mps", "sink_rate_target_mps", "airspeed_std_mps",
                    "airspeed_rate_std_mps2", "airspeed_process_std_mps2", "airspeed_min_mps")
        for name in positive:
            if not getattr(self, name) > 0:
                raise ValueError(f"{name}: must be > 0, got {getattr(self, name)}")
        for name in ("hrate_ff", "thr_damping", "thr_integ", "pitch_integ", "ptch_damp", "rll2thr",
                     "ste_rate_time_const_s", "seb_rate_ff", "throttle_slew_per_s"):
            if getattr(self, name) < 0:
                raise ValueError(f"{name}: must be >= 0, got {getattr(self, name)}")
        if not 0.0 <= self.spd_weight <= 2.0:
            raise ValueError(f"spd_weight: must be in [0, 2], got {self.spd_weight}")
        if not self.pitch_min_rad < self.pitch_max_rad:
            raise ValueError("pitch_min_rad: must be below pitch_max_rad")
        if not self.throttle_min < self.throttle_max:
            raise ValueError("throttle_min: must be below throttle_max")
        if not self.throttle_min <= self.throttle_trim <= self.throttle_max:
            raise ValueError("throttle_trim: must lie within throttle_min .. throttle_max")
        # PerformanceModel::runSanityChecks
        if not self.airspeed_min_mps <= self.airspeed_trim_mps <= self.airspeed_max_mps:
            raise ValueError("airspeeds: need airspeed_min_mps <= airspeed_trim_mps <= airspeed_max_mps")


class PX4TECSOutput(NamedTuple):
    """One TECS step (specific energy rates in W/kg; angles in rad)."""

    pitch_rad: float  # pitch setpoint, within the pitch limits
    throttle: float  # within throttle_min .. throttle_max
    altitude_reference_m: float  # the reference model's height
    height_rate_reference_mps: float  # the reference model's height rate
    height_rate_setpoint_mps: float  # h'_sp, the altitude loop's output
    airspeed_rate_setpoint_mps2: float  # V'_sp, the airspeed loop's output
    airspeed_filtered_mps: float  # the airspeed filter's speed
    airspeed_rate_filtered_mps2: float  # the airspeed filter's rate
    ste_rate_setpoint: float  # after the load-factor term and the clamp
    ste_rate_estimate: float  # low-passed with STE_R_TC
    ste_rate_error: float  # setpoint - estimate: what the throttle damping and integrator act on
    seb_rate_setpoint: float
    seb_rate_estimate: float
    seb_rate_error: float  # setpoint - estimate: what the pitch damping and integrator act on
    pitch_integrator_rad: float
    throttle_integrator: float  # throttle units
    underspeed_ratio: float  # r_u, 0 normal .. 1 fully undersped
    underspeed: bool  # r_u > 0


def _clamp(x: float, lo: float, hi: float) -> float:
    return min(max(x, lo), hi)


def _sign(x: float) -> int:
    # matrix::sign: -1, 0 or +1
    return (x > 0.0) - (x < 0.0)


class _VelocitySmoothing:
    """The parts of PX4's VelocitySmoothing (motion_planning/VelocitySmoothing.cpp) TECS uses: a 1-D trajectory
    (jerk j, acceleration a, velocity v, position x) that reaches a velocity setpoint in minimum time with
    |jerk| <= max_jerk and |a| <= max_accel, in three phases T1 (jerk +-max), T2 (constant a), T3 (jerk -+max)."""

    def __init__(self) -> None:
        self.max_jerk = 0.0
        self.max_accel = 0.0
        self.max_vel = 0.0
        self.reset(0.0, 0.0, 0.0)

    def reset(self, accel: float, vel: float, pos: float) -> None:
        # VelocitySmoothing::reset
        self.a, self.v, self.x = accel, vel, pos
        self.a0, self.v0, self.x0 = accel, vel, pos  # _state_init: where the current plan starts
        self.direction = 0
        self.t1 = self.t2 = self.t3 = 0.0
        self.local_time = 0.0

    def update_durations(self, vel_setpoint: float) -> None:
        # VelocitySmoothing::updateDurations: replan from the current state
        vel_sp = _clamp(vel_setpoint, -self.max_vel, self.max_vel)
        self.local_time = 0.0
        self.a0, self.v0, self.x0 = self.a, self.v, self.x
        self.direction = self._direction(vel_sp)
        # updateDurationsMinimizeTotalTime
        jerk = self.direction * self.max_jerk
        delta_v = vel_sp - self.v
        if abs(jerk) > FLT_EPSILON:
            self.t1 = self._t1(self.a, delta_v, jerk)
            self.t3 = max(self.a / jerk + self.t1, 0.0)  # computeT3
            self.t2 = self._t2(self.t1, self.t3, self.a, delta_v, jerk)
        else:
            self.t1 = self.t2 = self.t3 = 0.0

    def _direction(self, vel_sp: float) -> int:
        # computeDirection: accelerate towards the setpoint from the velocity we would have after braking the
        # current acceleration to zero (computeVelAtZeroAcc); if that is the setpoint exactly, brake
        vel_zero_acc = self.v
        if abs(self.a) > FLT_EPSILON:
            j_zero_acc = -_sign(self.a) * self.max_jerk
            t_zero_acc = -self.a / j_zero_acc
            vel_zero_acc = self.v + self.a * t_zero_acc + 0.5 * j_zero_acc * t_zero_acc**2
        direction = _sign(vel_sp - vel_zero_acc)
        return direction if direction != 0 else _sign(self.a)

    def _t1(self, a0: float, v3: float, j: float) -> float:
        # computeT1 (minimum time): the jerk phase that, mirrored by T3, changes the velocity by v3; shortened so the
        # acceleration stays within max_accel (saturateT1ForAccel), the rest is made up by T2
        delta = 2.0 * a0 * a0 + 4.0 * j * v3
        if delta < 0.0:
            return 0.0
        sqrt_delta = math.sqrt(delta)
        t1_plus = (-a0 + 0.5 * sqrt_delta) / j
        t1_minus = (-a0 - 0.5 * sqrt_delta) / j
        t1 = 0.0
        if t1_plus >= 0.0 and a0 / j + t1_plus >= 0.0:
            t1 = t1_plus
        elif t1_minus >= 0.0 and a0 / j + t1_minus >= 0.0:
            t1 = t1_minus
        accel_t1 = a0 + j * t1
        if accel_t1 > self.max_accel:
            t1 = (self.max_accel - a0) / j
        elif accel_t1 < -self.max_accel:
            t1 = (-self.max_accel - a0) / j
        return max(t1, 0.0)

    @staticmethod
    def _t2(t1: float, t3: float, a0: float, v3: float, j: float) -> float:
        # computeT2: the constant-acceleration time that completes the velocity change
        den = a0 + j * t1
        t2 = 0.0
        if abs(den) > FLT_EPSILON:
            t2 = (-0.5 * t1 * t1 * j - t1 * t3 * j - t1 * a0 + 0.5 * t3 * t3 * j - t3 * a0 + v3) / den
        return max(t2, 0.0)

    def _poly(self, jerk: float, t: float) -> None:
        # evaluatePoly from the current (a, v, x), in place
        self.x += self.v * t + 0.5 * self.a * t * t + jerk * t**3 / 6.0
        self.v += self.a * t + 0.5 * jerk * t * t
        self.a += jerk * t

    def update_traj(self, dt: float) -> None:
        # VelocitySmoothing::updateTraj: evaluate the plan at local time, phase by phase, from its start
        self.local_time += dt
        remain = self.local_time
        self.a, self.v, self.x = self.a0, self.v0, self.x0
        t1 = min(remain, self.t1)
        self._poly(self.direction * self.max_jerk, t1)
        remain -= t1
        if remain > 0.0:
            t2 = min(remain, self.t2)
            self._poly(0.0, t2)
            remain -= t2
        if remain > 0.0:
            t3 = min(remain, self.t3)
            self._poly(-self.direction * self.max_jerk, t3)
            remain -= t3
        if remain > 0.0:
            self.a = 0.0
            self._poly(0.0, remain)


def _max_speed_from_distance(jerk: float, accel: float, distance: float, final_speed: float) -> float:
    # math::trajectory::computeMaxSpeedFromDistance: the speed from which a constant deceleration `accel`, begun
    # after the 2 accel / jerk it takes to reverse the acceleration, ends at `final_speed` after `distance`
    b = 4.0 * accel * accel / jerk
    c = -2.0 * accel * distance - final_speed * final_speed
    return max(0.5 * (-b + math.sqrt(b * b - 4.0 * c)), final_speed)


class PX4TECS:
    """PX4 TECS with an airspeed sensor, altitude setpoints and fast descend off. Call `reset` once, then `update`
    every `dt_s` s."""

    def __init__(self, params: PX4TECSParams, dt_s: float):
        if not DT_MIN_S <= dt_s <= DT_MAX_S:
            raise ValueError(f"dt_s: must be in [{DT_MIN_S}, {DT_MAX_S}] s (TECS DT_MIN, DT_MAX), got {dt_s}")
        self.params = params
        self.dt_s = dt_s
        p = params
        # TECSAirspeedFilter::update: the gain depends on the parameters only, so compute it once
        s = 1.0 / p.airspeed_std_mps
        r = p.airspeed_process_std_mps2 / p.airspeed_rate_std_mps2**2
        d = s + r
        c = math.sqrt(p.airspeed_process_std_mps2 * (2.0 * s + r))
        self.kalman_gain = ((s * c / d, r / d), (s * s * p.airspeed_process_std_mps2 / d, r * c / d))
        # TECSControl::_calculateTotalEnergyRateLimit
        self.ste_rate_max = max(p.climb_max_mps, FLT_EPSILON) * G_MPS2
        self.ste_rate_min = -max(p.sink_min_mps, FLT_EPSILON) * G_MPS2
        self.altitude_error_gain = 1.0 / max(p.alt_time_const_s, MIN_TIME_CONST_S)
        self.airspeed_error_gain = 1.0 / max(p.tas_time_const_s, MIN_TIME_CONST_S)
        # the reference model's trajectory limits (TECSAltitudeReferenceModel::update)
        self._ref = _VelocitySmoothing()
        self._ref.max_jerk = JERK_MAX_MPS3
        self._ref.max_accel = p.vert_acc_mps2
        self._ref.max_vel = max(p.climb_max_mps, p.sink_max_mps)
        self.reset(0.0, 0.0, p.airspeed_trim_mps, None, None)

    # ----------------------------------------------------------------------------------------------
    def reset(self, h_m: float, climb_rate_mps: float, airspeed_mps: float, pitch_rad: float | None,
              throttle: float | None, bank_rad: float = 0.0) -> None:
        """Start on the current state (TECS::initialize): the reference at the height and climb rate, the airspeed
        filter at the airspeed with zero rate, the STE rate filter on the current STE rate. With `pitch_rad` and
        `throttle` given the integrators are set so that this state's outputs are exactly those (a first update in
        steady flight returns them); with None they are zero, as in PX4, and the outputs are what the control
        laws give without integrators."""
        p = self.params
        # TECSAltitudeReferenceModel::initialize
        self._ref.reset(0.0, climb_rate_mps, h_m)
        # TECSAirspeedFilter::initialize
        self.tas_mps = airspeed_mps
        self.tas_rate_mps2 = 0.0
        # TECSControl::initialize, with the airspeed setpoint equal to the airspeed and no airspeed rate
        trim = _clamp(p.throttle_trim, p.throttle_min, p.throttle_max)
        tas_rate_sp = self._airspeed_rate_setpoint(airspeed_mps, airspeed_mps)
        hgt_rate_sp = self._height_rate_setpoint(h_m, climb_rate_mps, h_m)
        spe_rate_sp, ske_rate_sp = hgt_rate_sp * G_MPS2, airspeed_mps * tas_rate_sp
        spe_rate, ske_rate = climb_rate_mps * G_MPS2, 0.0
        self.underspeed_ratio = self._underspeed_ratio(airspeed_mps)
        spe_w, ske_w = self._weights()
        seb_rate_sp = spe_rate_sp * spe_w - ske_rate_sp * ske_w
        seb_rate = spe_rate * spe_w - ske_rate * ske_w
        correction = self._pitch_correction_rad(seb_rate_sp, seb_rate, airspeed_mps)
        self.pitch_integ_rad = 0.0 if pitch_rad is None else pitch_rad - correction
        self.pitch_sp_rad = _clamp(correction + self.pitch_integ_rad, p.pitch_min_rad, p.pitch_max_rad)
        self.ste_rate_lpf = spe_rate + ske_rate  # _ste_rate_estimate_filter.reset
        ste_rate_sp = self._ste_rate_setpoint(spe_rate_sp, ske_rate_sp, bank_rad)
        base = self._throttle_without_integrator(ste_rate_sp, self.ste_rate_lpf, trim)
        ratio = self.underspeed_ratio
        if throttle is None or ratio >= 1.0:
            self.throttle_integ = 0.0
        else:
            # solve r_u max + (1 - r_u) (base + I) = throttle for I
            self.throttle_integ = (throttle - ratio * p.throttle_max) / (1.0 - ratio) - base
        self.throttle_sp = self._throttle_output(base)

    # ----------------------------------------------------------------------------------------------
    def update(self, h_m: float, climb_rate_mps: float, airspeed_mps: float, h_demand_m: float,
               airspeed_demand_mps: float, bank_rad: float, speed_deriv_mps2: float = 0.0, *,
               pitch_rad: float | None = None, throttle: float | None = None,
               throttle_trim: float | None = None) -> PX4TECSOutput:
        """One step (TECS::update). `speed_deriv_mps2` is the airspeed-rate measurement for the airspeed filter:
        FixedwingPositionControl::tecs_update_pitch_throttle gives 0 (a 'HOTFIX' against the bias the body-x
        acceleration showed in tight turns), which is the default here. `bank_rad` gives the load factor
        1/cos(bank); PX4 takes it from the roll setpoint (FixedwingPositionControl::getLoadFactor). `throttle_trim`
        replaces the parameter for this step, as PX4 passes a trim each call (clamped to the throttle limits, as
        PerformanceModel::getTrimThrottle does). `pitch_rad` and `throttle` are not used (module docstring)."""
        del pitch_rad, throttle  # PX4's TECS::update reads neither
        p, dt = self.params, self.dt_s
        trim = _clamp(p.throttle_trim if throttle_trim is None else throttle_trim, p.throttle_min, p.throttle_max)

        self._update_airspeed_filter(airspeed_mps, speed_deriv_mps2)
        self._update_reference(h_demand_m)
        tas, tas_rate = self.tas_mps, self.tas_rate_mps2

        # TECSControl::update; the airspeed setpoint goes in as given (TECS does not limit it: the position
        # controller's adapt_airspeed_setpoint has already clamped and slewed it)
        tas_rate_sp = self._airspeed_rate_setpoint(airspeed_demand_mps, tas)
        hgt_rate_sp = self._height_rate_setpoint(self._ref.x, self._ref.v, h_m)
        # _calcSpecificEnergyRates: the kinetic rate setpoint uses the airspeed setpoint, the estimate the airspeed
        spe_rate_sp, ske_rate_sp = hgt_rate_sp * G_MPS2, airspeed_demand_mps * tas_rate_sp
        spe_rate, ske_rate = climb_rate_mps * G_MPS2, tas * tas_rate
        self.underspeed_ratio = self._underspeed_ratio(tas)

        # _calcPitchControl
        spe_w, ske_w = self._weights()
        seb_rate_sp = spe_rate_sp * spe_w - ske_rate_sp * ske_w
        seb_rate = spe_rate * spe_w - ske_rate * ske_w
        if p.pitch_integ > FLT_EPSILON:
            # _calcPitchControlUpdate: a climb angle change of 1 rad changes SEB' by V g; don't integrate further
            # into the limit the last pitch setpoint sits at
            integ_input = (seb_rate_sp - seb_rate) * p.pitch_integ / (max(tas, FLT_EPSILON) * G_MPS2)
            if self.pitch_sp_rad >= p.pitch_max_rad:
                integ_input = min(integ_input, 0.0)
            elif self.pitch_sp_rad <= p.pitch_min_rad:
                integ_input = max(integ_input, 0.0)
            self.pitch_integ_rad += integ_input * dt
        else:
            self.pitch_integ_rad = 0.0
        pitch = _clamp(self._pitch_correction_rad(seb_rate_sp, seb_rate, tas) + self.pitch_integ_rad,
                       p.pitch_min_rad, p.pitch_max_rad)
        # the vertical acceleration limit as a pitch rate limit: V theta' <= VERT_ACC
        step = dt * p.vert_acc_mps2 / max(tas, FLT_EPSILON)
        pitch = _clamp(pitch, self.pitch_sp_rad - step, self.pitch_sp_rad + step)
        self.pitch_sp_rad = _clamp(pitch, p.pitch_min_rad, p.pitch_max_rad)

        # _calcThrottleControl: the STE rate estimate is low-passed (AlphaFilter, coefficient dt / (dt + tau))
        alpha = dt / (dt + p.ste_rate_time_const_s)
        self.ste_rate_lpf += alpha * (spe_rate + ske_rate - self.ste_rate_lpf)
        ste_rate_sp = self._ste_rate_setpoint(spe_rate_sp, ske_rate_sp, bank_rad)
        if p.thr_integ > FLT_EPSILON:
            # _calcThrottleControlUpdate: faded out with the underspeed ratio (the throttle goes to max anyway),
            # and not further into the limit the last throttle setpoint sits at
            ste_rate_to_throttle = 1.0 / (self.ste_rate_max - self.ste_rate_min)
            integ_input = ((ste_rate_sp - self.ste_rate_lpf) * p.thr_integ * dt * ste_rate_to_throttle
                           * (1.0 - self.underspeed_ratio))
            if self.throttle_sp >= p.throttle_max:
                integ_input = min(integ_input, 0.0)
            elif self.throttle_sp <= p.throttle_min:
                integ_input = max(integ_input, 0.0)
            self.throttle_integ = self.throttle_integ + integ_input if math.isfinite(integ_input) else 0.0
        else:
            self.throttle_integ = 0.0
        thr = self._throttle_output(self._throttle_without_integrator(ste_rate_sp, self.ste_rate_lpf, trim))
        if abs(p.throttle_slew_per_s) > FLT_EPSILON:
            step = dt * (p.throttle_max - p.throttle_min) * p.throttle_slew_per_s
            thr = _clamp(thr, self.throttle_sp - step, self.throttle_sp + step)
        self.throttle_sp = _clamp(thr, p.throttle_min, p.throttle_max)

        return PX4TECSOutput(
            pitch_rad=self.pitch_sp_rad,
            throttle=self.throttle_sp,
            altitude_reference_m=self._ref.x,
            height_rate_reference_mps=self._ref.v,
            height_rate_setpoint_mps=hgt_rate_sp,
            airspeed_rate_setpoint_mps2=tas_rate_sp,
            airspeed_filtered_mps=tas,
            airspeed_rate_filtered_mps2=tas_rate,
            ste_rate_setpoint=ste_rate_sp,
            ste_rate_estimate=self.ste_rate_lpf,
            ste_rate_error=ste_rate_sp - self.ste_rate_lpf,
            seb_rate_setpoint=seb_rate_sp,
            seb_rate_estimate=seb_rate,
            seb_rate_error=seb_rate_sp - seb_rate,
            pitch_integrator_rad=self.pitch_integ_rad,
            throttle_integrator=self.throttle_integ,
            underspeed_ratio=self.underspeed_ratio,
            underspeed=self.underspeed_ratio > 0.0,
        )

    # ----------------------------------------------------------------------------------------------
    def _update_airspeed_filter(self, airspeed_mps: float, speed_deriv_mps2: float) -> None:
        # TECSAirspeedFilter::update: predict with the constant-rate model, correct with dt times the continuous
        # Kalman gain (the discrete gain approximated as dt Kc)
        dt = self.dt_s
        (k00, k01), (k10, k11) = self.kalman_gain
        speed_pred = self.tas_mps + dt * self.tas_rate_mps2
        rate_pred = self.tas_rate_mps2
        innov_speed = airspeed_mps - speed_pred
        innov_rate = speed_deriv_mps2 - rate_pred
        speed = speed_pred + dt * (k00 * innov_speed + k01 * innov_rate)
        rate = rate_pred + dt * (k10 * innov_speed + k11 * innov_rate)
        if speed < FLT_EPSILON:
            # no negative airspeed: take the speed innovation that would have given zero speed for the rate too
            speed = 0.0
            innov_zero = (-speed_pred / dt - k01 * innov_rate) / k00
            rate = rate_pred + dt * (k10 * innov_zero + k11 * innov_rate)
        self.tas_mps, self.tas_rate_mps2 = speed, rate

    def _update_reference(self, h_demand_m: float) -> None:
        # TECSAltitudeReferenceModel::update, altitude branch: aim at the largest height rate from which the
        # reference can still stop at the demand, within the target climb and sink rates, and follow it for dt
        p = self.params
        target_climb = min(p.climb_rate_target_mps, p.climb_max_mps)
        target_sink = min(p.sink_rate_target_mps, p.sink_max_mps)
        delta = h_demand_m - self._ref.x
        sign_no_zero = 1.0 if delta >= 0.0 else -1.0  # math::signNoZero
        rate = sign_no_zero * _max_speed_from_distance(JERK_MAX_MPS3, p.vert_acc_mps2, abs(delta), 0.0)
        self._ref.update_durations(_clamp(rate, -target_sink, target_climb))
        self._ref.update_traj(self.dt_s)

    def _airspeed_rate_setpoint(self, tas_sp: float, tas: float) -> float:
        # TECSControl::_calcAirspeedControlOutput: first-order response to the airspeed error, with half of the
        # energy rate limits as margin for the energy loop
        v = max(tas, FLT_EPSILON)
        return _clamp((tas_sp - tas) * self.airspeed_error_gain, 0.5 * self.ste_rate_min / v,
                      0.5 * self.ste_rate_max / v)

    def _height_rate_setpoint(self, h_ref: float, h_rate_ref: float, h: float) -> float:
        # TECSControl::_calcAltitudeControlOutput: P on the reference error plus part of the reference's rate
        p = self.params
        rate = (h_ref - h) * self.altitude_error_gain + p.hrate_ff * h_rate_ref
        return _clamp(rate, -p.sink_max_mps, p.climb_max_mps)

    def _underspeed_ratio(self, tas: float) -> float:
        # TECSControl::_detectUnderspeed: 0 above V_min - 0.15 V_trim, ramping to 1 at V_min - 0.3 V_trim
        p = self.params
        bound = TAS_ERROR_FRACTION * p.airspeed_trim_mps  # tas_error_bound, also the soft bound
        fully = max(p.airspeed_min_mps - bound - bound, 0.0)
        starting = max(p.airspeed_min_mps - bound, fully)
        return 1.0 - _clamp((tas - fully) / max(starting - fully, FLT_EPSILON), 0.0, 1.0)

    def _weights(self) -> tuple[float, float]:
        # TECSControl::_updateSpeedAltitudeWeights: blend towards speed-only pitch (weight 2) as underspeed ramps in
        weight = _clamp(self.params.spd_weight, 0.0, 2.0)
        if self.underspeed_ratio > FLT_EPSILON:
            weight = 2.0 * self.underspeed_ratio + (1.0 - self.underspeed_ratio) * weight
        return _clamp(2.0 - weight, 0.0, 2.0), _clamp(weight, 0.0, 2.0)

    def _pitch_correction_rad(self, seb_rate_sp: float, seb_rate: float, tas: float) -> float:
        # TECSControl::_calcPitchControlOutput without the integrator: damping on the SEB rate error plus the
        # SEB rate feed-forward, over V g (a climb angle gamma makes an SPE rate V g gamma)
        p = self.params
        airspeed = tas if tas > FLT_EPSILON else p.airspeed_trim_mps
        correction = (seb_rate_sp - seb_rate) * p.ptch_damp + p.seb_rate_ff * seb_rate_sp
        return correction / (airspeed * G_MPS2)

    def _ste_rate_setpoint(self, spe_rate_sp: float, ske_rate_sp: float, bank_rad: float) -> float:
        # TECSControl::_calcThrottleControlSteRate: plus the induced drag of the extra load factor, within the
        # limits; PX4's load factor is 1 / max(cos(roll setpoint), FLT_EPSILON)
        load_factor = 1.0 / max(math.cos(bank_rad), FLT_EPSILON)
        rate = spe_rate_sp + ske_rate_sp + self.params.rll2thr * (load_factor - 1.0)
        return _clamp(rate, self.ste_rate_min, self.ste_rate_max)

    def _throttle_without_integrator(self, ste_rate_sp: float, ste_rate: float, trim: float) -> float:
        # TECSControl::_calcThrottleControlOutput, its predicted throttle and damping: STE'_max at the maximum,
        # 0 at trim, STE'_min at the minimum throttle, linear in between
        p = self.params
        if ste_rate_sp >= FLT_EPSILON:
            predicted = trim + ste_rate_sp * (p.throttle_max - trim) / self.ste_rate_max
        else:
            predicted = trim - ste_rate_sp * (trim - p.throttle_min) / self.ste_rate_min
        ste_rate_to_throttle = 1.0 / (self.ste_rate_max - self.ste_rate_min)
        return (ste_rate_sp - ste_rate) * p.thr_damping * ste_rate_to_throttle + predicted

    def _throttle_output(self, without_integrator: float) -> float:
        # TECSControl::_calcThrottleControlOutput, the rest: the integrator, the ramp to full throttle with the
        # underspeed ratio, the limits
        p = self.params
        thr = without_integrator + self.throttle_integ
        thr = self.underspeed_ratio * p.throttle_max + (1.0 - self.underspeed_ratio) * thr
        return _clamp(thr, p.throttle_min, p.throttle_max)


class PX4SlewRate:
    """PX4's SlewRate<float> (lib/slew_rate/SlewRate.hpp): the value moves towards each new value by at most
    rate * dt. FixedwingPositionControl slews the airspeed setpoint at ASPD_SP_SLEW_RATE = 1 m/s^2 (see
    PX4AirspeedSetpoint) and the roll setpoint at FW_PN_R_SLEW_MAX = 90 deg/s (radians(90) rad/s here)."""

    def __init__(self, rate_per_s: float, value: float = 0.0):
        if not rate_per_s >= 0:
            raise ValueError(f"rate_per_s: must be >= 0, got {rate_per_s}")
        self.rate_per_s = rate_per_s
        self.value = value

    def set(self, value: float) -> None:
        # setForcedValue
        self.value = value

    def update(self, target: float, dt_s: float) -> float:
        step = self.rate_per_s * dt_s
        self.value += _clamp(target - self.value, -step, step)
        return self.value


class PX4AirspeedSetpoint:
    """The slew and limits of FixedwingPositionControl::adapt_airspeed_setpoint (without its wind and ground-speed
    raises): a missing setpoint means trim; the setpoint is clamped to min .. max and slewed at 1 m/s^2, the slew
    starting from max(min, airspeed) and never left below the minimum or above the maximum."""

    def __init__(self, params: PX4TECSParams, rate_mps2: float = ASPD_SP_SLEW_RATE_MPS2):
        self.params = params
        self._slew = PX4SlewRate(rate_mps2, params.airspeed_trim_mps)

    def reset(self, airspeed_mps: float) -> None:
        # the slew restarts at max(min airspeed, current airspeed) whenever TECS was not running
        self._slew.set(max(self.params.airspeed_min_mps, airspeed_mps))

    def update(self, airspeed_setpoint_mps: float | None, dt_s: float,
               airspeed_min_mps: float | None = None) -> float:
        """`airspeed_min_mps` replaces FW_AIRSPD_MIN for this step (PX4 passes the load-factor-raised minimum)."""
        p = self.params
        v_min = p.airspeed_min_mps if airspeed_min_mps is None else airspeed_min_mps
        sp = airspeed_setpoint_mps
        if sp is None or not math.isfinite(sp) or sp <= FLT_EPSILON:
            sp = p.airspeed_trim_mps
        sp = _clamp(sp, v_min, p.airspeed_max_mps)
        if self._slew.value < v_min:  # the minimum rose while flying: jump up to it
            self._slew.set(v_min)
        if dt_s > FLT_EPSILON:
            self._slew.update(sp, dt_s)
        if self._slew.value > p.airspeed_max_mps:
            self._slew.set(p.airspeed_max_mps)
        return self._slew.value
