"""ArduPilot's TECS, total energy control of height and airspeed (libraries/AP_TECS/AP_TECS.cpp), for l1_tecs.

Written from the source (the version with TECS_HDEM_TCONST and TECS_FLARE_HGT), not copied from it. Throttle
controls the total specific energy STE = SPE + SKE, pitch controls the balance SEB = w_p SPE - w_k SKE:

    SPE = g h, SKE = V^2 / 2 (J/kg); their rates g hdot and V (Vdot - lowpass(Vdot)) (W/kg)
    throttle = (E_ste + THR_DAMP Edot_ste) K + cruise + (STEdot_dem + RLL2THR (1/cos^2 phi - 1)) / K_thr2STE + I_thr
        K_thr2STE = (STEdot_max - STEdot_min) / (thr_max - thr_min), K = 1 / (TIME_CONST K_thr2STE),
        I_thr += E_ste INTEG_GAIN K dt (clamped so that it can saturate the throttle by at most 0.1);
        Edot_ste is low-passed over 0.5 s, and THR_SLEWRATE limits the rate of the PD + feed-forward part
    pitch = (SEBdot_dem + PTCH_DAMP (SEBdot_dem - SEBdot) + I_seb + I_ke) / (V g),
        SEBdot_dem = w_p g hdot_dem + E_seb / TIME_CONST (clamped to -SINK_MAX g .. CLMB_MAX g),
        I_seb += (SEBdot_dem - SEBdot) INTEG_GAIN dt, I_ke += (SKE - SKE_dem) w_k dt / TIME_CONST
    w_k = min(SPDWEIGHT, 1), w_p = min(2 - SPDWEIGHT, 1); underspeed sets SPDWEIGHT to 2 and the throttle to full,
and (like a 'bad descent', an unreachable airspeed demand at full throttle) the airspeed demand to its minimum.

The demands are shaped first: the airspeed demand is rate-limited by the energy-rate limits (there is no
TECS_ACC_MAX in this version), the height demand is averaged over two samples, rate-limited to CLMB_MAX / SINK_MAX
(limits that shrink while pitch or throttle saturate) and low-passed with HDEM_TCONST, whose lag gives the climb
rate demand. Airspeed and its rate come from a second-order complementary filter (SPD_OMEGA), fed with the
body-x acceleration when it is given (`accel_x_mps2`), otherwise run on the airspeed alone (then the filter's own
integrator state is the airspeed-rate estimate).

All airspeeds are true airspeeds (ArduPilot's EAS2TAS conversion is left out: 1.005 at the 100 m we fly).
ArduPilot runs TECS in two loops: AP_TECS::update_50hz (the height complementary filter, left out below, then
_update_speed: the 5-sample average of the speed rate and the airspeed complementary filter) and
update_pitch_throttle (everything else, 10 Hz in ArduPlane). `TECS(params, dt_s, speed_dt_s)` does the same: the
caller calls `update_50hz` every `speed_dt_s` and `update` every `dt_s` (l1_tecs: every guidance step, 40 Hz by
default, and ArduPlane's 10 Hz), so the speed-rate average spans 5 fast samples (0.125 s at 40 Hz; ArduPilot's
0.1 s at 50 Hz), not 5 slow ones. Without `speed_dt_s`, `update` runs the speed filter itself, once per call.

Left out on purpose: landing (approach, flare, TECS_LAND_*, FLARE_HGT), takeoff and abort-landing stages (their
integrator, pitch-minimum and height-offset handling), gliding and the pitch feed-forward PTCH_FF_*, VTOL stages,
flight without an airspeed sensor (_update_throttle_without_airspeed, synthetic airspeed), TECS_OPTIONS (glider
only, descent speed-up), the height complementary filter (the caller gives height and climb rate), the stall-
prevention raise of the minimum airspeed with load factor, the wind-down of the maximum airspeed while the
throttle is saturated (_TASmax stays AIRSPEED_MAX), external pitch/throttle limit overrides, and the resets
ArduPilot does after long gaps between calls (`reset()` is the only reset).

One deliberate difference: in the inspected source, _update_pitch applies the VERT_ACC rate limit to the previous
demand and then overwrites it with the constrained unlimited demand, so the limit has no effect. Older versions
(and PX4's copy) constrain, rate-limit, then constrain again; we do that, since VERT_ACC is meant to act. Set
`vert_acc_mps2=math.inf` to get the current source's behaviour.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import NamedTuple

G_MPS2 = 9.80665  # ArduPilot's GRAVITY_MSS

# _update_speed: the airspeed estimate never goes below 3 m/s, and its rate integrator may not wind down below 3.1
TAS_FLOOR_MPS = 3.0
TAS_WINDUP_MPS = 3.1
# _update_speed: the accelerometer's speed rate goes through a 5-point moving average
VDOT_AVERAGE_POINTS = 5
# _update_throttle_with_airspeed: the throttle integrator may saturate the throttle by 0.1 (for noise)
THR_INTEG_MARGIN = 0.1
# _update_pitch: the pitch integrator may hold the demand up to 5 deg past the pitch limits (for gusts)
PITCH_INTEG_MARGIN_RAD = math.radians(5.0)
# _detect_underspeed: set below 90 % of the minimum airspeed at >= 95 % throttle; clear above 115 % after 3 s
UNDERSPEED_SET_FRACTION = 0.9
UNDERSPEED_THROTTLE_FRACTION = 0.95
UNDERSPEED_CLEAR_FRACTION = 1.15
UNDERSPEED_CLEAR_S = 3.0
# _detect_bad_descent: STE error > 200 J/kg (about 20 m) while the energy falls at >= 90 % throttle
BAD_DESCENT_STE_J_PER_KG = 200.0
BAD_DESCENT_THROTTLE_FRACTION = 0.9


@dataclass(frozen=True)
class TECSParams:
    """AP_TECS parameters (var_info defaults) and the ArduPlane parameters TECS reads (aparm)."""

    time_const_s: float = 5.0  # TECS_TIME_CONST
    thr_damp: float = 0.5  # TECS_THR_DAMP
    integ_gain: float = 0.3  # TECS_INTEG_GAIN (0.1 in older releases)
    ptch_damp: float = 0.3  # TECS_PTCH_DAMP (0 in older releases)
    vert_acc_mps2: float = 7.0  # TECS_VERT_ACC
    spd_weight: float = 1.0  # TECS_SPDWEIGHT: 0 pitch flies height only, 2 pitch flies speed only
    rll2thr: float = 10.0  # TECS_RLL2THR, W/kg of extra STE rate per unit of (1/cos^2 phi - 1)
    climb_max_mps: float = 5.0  # TECS_CLMB_MAX
    sink_min_mps: float = 2.0  # TECS_SINK_MIN (the sink at minimum throttle and cruise speed)
    sink_max_mps: float = 5.0  # TECS_SINK_MAX
    hgt_dem_tconst_s: float = 3.0  # TECS_HDEM_TCONST
    spd_omega: float = 2.0  # TECS_SPD_OMEGA, rad/s
    pitch_max_rad: float = math.radians(15.0)  # TECS_PITCH_MAX (15; when nonzero it replaces PTCH_LIM_MAX_DEG)
    pitch_min_rad: float = math.radians(-25.0)  # TECS_PITCH_MIN is 0 = use PTCH_LIM_MIN_DEG, default -25
    throttle_min: float = 0.0  # THR_MIN 0 %
    throttle_max: float = 1.0  # THR_MAX 100 %
    throttle_cruise: float = 0.45  # TRIM_THROTTLE 45 %; the caller sets it from the airframe's trim
    throttle_slew_pct_per_s: float = 100.0  # THR_SLEWRATE, % of the throttle range per s; 0 disables
    airspeed_min_mps: float = 9.0  # AIRSPEED_MIN (was ARSPD_FBW_MIN)
    airspeed_max_mps: float = 22.0  # AIRSPEED_MAX (was ARSPD_FBW_MAX)
    airspeed_cruise_mps: float = 12.0  # AIRSPEED_CRUISE (was TRIM_ARSPD_CM 1200); sets the deceleration limit

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            if not isinstance(value, float | int) or math.isnan(value):
                raise ValueError(f"{f.name}: must be a number, got {value!r}")
        positive = ("time_const_s", "vert_acc_mps2", "climb_max_mps", "sink_min_mps", "sink_max_mps",
                    "hgt_dem_tconst_s", "spd_omega", "airspeed_min_mps")
        for name in positive:
            if not getattr(self, name) > 0:
                raise ValueError(f"{name}: must be > 0, got {getattr(self, name)}")
        for name in ("thr_damp", "integ_gain", "ptch_damp", "rll2thr", "throttle_slew_pct_per_s"):
            if getattr(self, name) < 0:
                raise ValueError(f"{name}: must be >= 0, got {getattr(self, name)}")
        if not 0.0 <= self.spd_weight <= 2.0:
            raise ValueError(f"spd_weight: must be in [0, 2], got {self.spd_weight}")
        if not self.pitch_min_rad < self.pitch_max_rad:
            raise ValueError("pitch_min_rad: must be below pitch_max_rad")
        if not self.throttle_max - self.throttle_min >= 0.01:  # _update_throttle_limits keeps a 1 % range
            raise ValueError("throttle_max: must exceed throttle_min by at least 0.01")
        if not self.airspeed_min_mps < self.airspeed_cruise_mps < self.airspeed_max_mps:
            raise ValueError("airspeeds: need airspeed_min_mps < airspeed_cruise_mps < airspeed_max_mps")


class TECSOutput(NamedTuple):
    """One TECS step (specific energies per unit mass; angles in rad)."""

    throttle: float  # within throttle_min..throttle_max
    pitch_rad: float  # pitch demand
    height_demand_m: float  # after the rate limit and the HDEM_TCONST filter
    climb_rate_demand_mps: float  # the filter's lag: (rate-limited demand - filtered demand) / HDEM_TCONST
    airspeed_demand_mps: float  # after the rate limit
    ste_error_j_per_kg: float  # total energy error (potential part clamped by the speed margins)
    ste_rate_error_w_per_kg: float  # filtered, as the throttle uses it
    seb_error_j_per_kg: float
    seb_rate_demand_w_per_kg: float  # after the climb/sink clamp
    throttle_integrator: float  # throttle units
    pitch_integrator: float  # rad: the pitch the two pitch integrators add, (I_seb + I_ke) / (V g)
    underspeed: bool


def _clamp(x: float, lo: float, hi: float) -> float:
    return min(max(x, lo), hi)


def _linear_interpolate(out_low: float, out_high: float, x: float, x_low: float, x_high: float) -> float:
    # AP_Math linear_interpolate: either polarity of the input range, held at the end values outside it
    if x_low > x_high:
        x_low, x_high, out_low, out_high = x_high, x_low, out_high, out_low
    if x <= x_low:
        return out_low
    if x >= x_high:
        return out_high
    return out_low + (x - x_low) / (x_high - x_low) * (out_high - out_low)


class TECS:
    """AP_TECS for normal flight with an airspeed sensor. Call `reset` once, then `update` every `dt_s` s, and with
    `speed_dt_s` also `update_50hz` every `speed_dt_s` s (the module docstring)."""

    def __init__(self, params: TECSParams, dt_s: float, speed_dt_s: float | None = None):
        if not dt_s > 0:
            raise ValueError(f"dt_s: must be > 0, got {dt_s}")
        if speed_dt_s is not None and not 0 < speed_dt_s <= dt_s:
            raise ValueError(f"speed_dt_s: must be > 0 and at most dt_s ({dt_s}), got {speed_dt_s}")
        self.params = params
        self.dt_s = dt_s
        self.speed_dt_s = speed_dt_s
        self.reset(0.0, params.airspeed_cruise_mps, 0.0, params.throttle_cruise)

    def reset(self, h_m: float, airspeed_mps: float, pitch_rad: float, throttle: float) -> None:
        """Start on the current state: filters on it, demands equal to it, and integrators holding `pitch_rad` and
        `throttle`, so that a first update in steady flight returns them (no start-up transient). ArduPilot's
        _initialise_states instead zeroes the integrators and starts the throttle slew at TRIM_THROTTLE."""
        p = self.params
        # airspeed filter (_update_speed)
        self.tas_mps = max(airspeed_mps, TAS_FLOOR_MPS)
        self.tas_rate_integ_mps2 = 0.0  # _integDTAS_state
        self.vdot_samples: list[float] = []
        self.vdot_mps2 = 0.0
        self.vdot_lpf_mps2 = 0.0
        # speed demand (_update_speed_demand)
        self.tas_dem_adj_mps = self.tas_mps
        self.tas_rate_dem_lpf_mps2 = 0.0
        # height demand (_update_height_demand)
        self.hgt_dem_in_prev_m = h_m
        self.hgt_dem_rate_ltd_m = h_m
        self.hgt_dem_lpf_m = h_m
        self.hgt_dem_m = h_m
        self.hgt_dem_prev_m = h_m
        self.hgt_rate_dem_mps = 0.0
        self.max_climb_scaler = 1.0
        self.max_sink_scaler = 1.0
        self.climb_rate_limit_mps = p.climb_max_mps
        # throttle (_update_throttle_with_airspeed)
        self.ste_rate_error_lpf = 0.0  # _STEdotErrLast
        self.last_throttle_pdff = p.throttle_cruise  # slew state: the PD + feed-forward part
        self.throttle_integ = throttle - p.throttle_cruise
        self.throttle_dem = throttle
        self.throttle_clip = 0  # -1 at the minimum, +1 at the maximum
        # pitch (_update_pitch); with zero errors the demand is (I_seb + I_ke) / (V g)
        self.seb_integ = pitch_rad * self.tas_mps * G_MPS2
        self.ke_integ = 0.0
        self.pitch_dem_rad = pitch_rad
        self.pitch_dem_unc_rad = pitch_rad
        self.seb_rate_dem_clip = 0
        # protections
        self.underspeed = False
        self.time_since_slow_s = 0.0
        self.bad_descent = False

    def target_airspeed_mps(self, eas2tas: float = 1.0) -> float:
        """AP_TECS::get_target_airspeed: the rate-limited airspeed demand of the last update as an equivalent
        airspeed, _TAS_dem_adj / EAS2TAS (what AP_L1_Control::loiter_radius reads)."""
        return self.tas_dem_adj_mps / eas2tas

    # ----------------------------------------------------------------------------------------------
    def update(self, h_m: float, climb_rate_mps: float, airspeed_mps: float, h_demand_m: float,
               airspeed_demand_mps: float, bank_rad: float, accel_x_mps2: float | None = None) -> TECSOutput:
        """One step of AP_TECS::update_pitch_throttle. `accel_x_mps2` is the rate of change of speed along the body x
        axis from the IMU (ArduPilot forms it in _update_speed as accelerometer x + g R_bn[2][0], i.e. specific force
        x - g sin(theta)); with `speed_dt_s` the airspeed and it go to `update_50hz` instead, and are unused here."""
        p = self.params
        if self.speed_dt_s is None:
            self._update_speed(airspeed_mps, accel_x_mps2, self.dt_s)

        # AP_TECS::update_pitch_throttle: while the aircraft cannot follow (pitch or throttle at a limit), the
        # height demand input may not move further in that direction
        climbing_limited = self.pitch_dem_unc_rad > p.pitch_max_rad or self.throttle_clip > 0
        descending_limited = self.pitch_dem_unc_rad < p.pitch_min_rad or self.throttle_clip < 0
        if (climbing_limited and h_demand_m > self.hgt_dem_in_prev_m) or (
                descending_limited and h_demand_m < self.hgt_dem_in_prev_m):
            h_demand_m = self.hgt_dem_in_prev_m

        # _update_STE_rate_lim: the energy rates the aircraft can make; the climb limit is last step's (scaled)
        ste_rate_max = self.climb_rate_limit_mps * G_MPS2
        ste_rate_min = -p.sink_min_mps * G_MPS2
        ste_rate_neg_max = -p.sink_max_mps * G_MPS2

        tas_rate_dem = self._update_speed_demand(airspeed_demand_mps, ste_rate_max, ste_rate_min, ste_rate_neg_max)
        self._update_height_demand(h_demand_m)
        self._detect_underspeed(h_m)

        # _update_energies: demands and estimates; the rates are high-passed (minus their low-passed values) to
        # remove the bias the complementary filter leaves in the speed rate
        spe_dem = self.hgt_dem_m * G_MPS2
        ske_dem = 0.5 * self.tas_dem_adj_mps**2
        ske_rate_dem = self.tas_mps * (tas_rate_dem - self.tas_rate_dem_lpf_mps2)
        spe = h_m * G_MPS2
        ske = 0.5 * self.tas_mps**2
        spe_rate = climb_rate_mps * G_MPS2
        ske_rate = self.tas_mps * (self.vdot_mps2 - self.vdot_lpf_mps2)

        seb_error, seb_rate_dem = self._update_pitch(spe_dem, ske_dem, spe, ske, spe_rate, ske_rate)
        ste_error, ste_rate_error = self._update_throttle(spe_dem, ske_dem, ske_rate_dem, spe, ske, spe_rate,
                                                          ske_rate, ste_rate_max, ste_rate_min, bank_rad)

        # _detect_bad_descent: an unreachable airspeed demand, with the energy falling at full throttle
        ste_rate = spe_rate + ske_rate
        self.bad_descent = not self.underspeed and (
            (ste_error > BAD_DESCENT_STE_J_PER_KG and ste_rate < 0.0
             and self.throttle_dem >= BAD_DESCENT_THROTTLE_FRACTION * p.throttle_max)
            or (self.bad_descent and ste_error > 0.0))

        return TECSOutput(
            throttle=self.throttle_dem,
            pitch_rad=self.pitch_dem_rad,
            height_demand_m=self.hgt_dem_m,
            climb_rate_demand_mps=self.hgt_rate_dem_mps,
            airspeed_demand_mps=self.tas_dem_adj_mps,
            ste_error_j_per_kg=ste_error,
            ste_rate_error_w_per_kg=ste_rate_error,
            seb_error_j_per_kg=seb_error,
            seb_rate_demand_w_per_kg=seb_rate_dem,
            throttle_integrator=self.throttle_integ,
            pitch_integrator=(self.seb_integ + self.ke_integ) / (self.tas_mps * G_MPS2),
            underspeed=self.underspeed,
        )

    # ----------------------------------------------------------------------------------------------
    def update_50hz(self, airspeed_mps: float, accel_x_mps2: float | None = None) -> None:
        """AP_TECS::update_50hz's speed part (_update_speed), every `speed_dt_s`."""
        if self.speed_dt_s is None:
            raise RuntimeError("update_50hz: this TECS runs its speed filter in update (built without speed_dt_s)")
        self._update_speed(airspeed_mps, accel_x_mps2, self.speed_dt_s)

    def _update_speed(self, airspeed_mps: float, accel_x_mps2: float | None, dt: float) -> None:
        # AP_TECS::_update_speed: a second-order complementary filter, airspeed at low frequency and the
        # integrated acceleration at high frequency, both poles near SPD_OMEGA (gains w^2 and sqrt(2) w)
        p = self.params
        if accel_x_mps2 is not None:
            self.vdot_samples = (self.vdot_samples + [accel_x_mps2])[-VDOT_AVERAGE_POINTS:]
            self.vdot_mps2 = sum(self.vdot_samples) / len(self.vdot_samples)
            accel_input = self.vdot_mps2
        else:
            # no accelerometer: the filter becomes a second-order observer of the airspeed alone, whose
            # integrator state converges on dV/dt (it holds the accelerometer's bias in ArduPilot)
            self.vdot_mps2 = self.tas_rate_integ_mps2
            accel_input = 0.0
        alpha = dt / (dt + p.time_const_s)
        self.vdot_lpf_mps2 += alpha * (self.vdot_mps2 - self.vdot_lpf_mps2)

        error = airspeed_mps - self.tas_mps
        integ_input = error * p.spd_omega**2
        if self.tas_mps < TAS_WINDUP_MPS:
            integ_input = max(integ_input, 0.0)  # don't wind the rate down while pinned at the 3 m/s floor
        self.tas_rate_integ_mps2 += integ_input * dt
        tas_rate = self.tas_rate_integ_mps2 + accel_input + error * p.spd_omega * math.sqrt(2.0)
        self.tas_mps = max(self.tas_mps + tas_rate * dt, TAS_FLOOR_MPS)

    def _update_speed_demand(self, airspeed_demand_mps: float, ste_rate_max: float, ste_rate_min: float,
                             ste_rate_neg_max: float) -> float:
        # AP_TECS::_update_speed_demand: returns the demanded airspeed rate and moves the rate-limited demand
        p, dt = self.params, self.dt_s
        tas_min, tas_max = p.airspeed_min_mps, p.airspeed_max_mps
        # underspeed or an unreachable descent: ask for the minimum airspeed (least sink, best climb)
        tas_dem = tas_min if (self.underspeed or self.bad_descent) else airspeed_demand_mps
        tas_dem = _clamp(tas_dem, tas_min, tas_max)

        # accelerate with half the climb energy rate, decelerate with 90 % of the sink energy rates (margin for
        # the energy loop); the deceleration limit goes from SINK_MIN's at cruise speed to SINK_MAX's at max
        rate_max = 0.5 * ste_rate_max / self.tas_mps
        rate_min = _linear_interpolate(0.9 * ste_rate_neg_max / tas_max, 0.9 * ste_rate_min / p.airspeed_cruise_mps,
                                       self.tas_mps, tas_max, p.airspeed_cruise_mps)
        step = _clamp(tas_dem - self.tas_dem_adj_mps, rate_min * dt, rate_max * dt)
        tas_rate_dem = step / dt
        self.tas_dem_adj_mps = _clamp(self.tas_dem_adj_mps + step, tas_min, tas_max)
        alpha = dt / (dt + p.time_const_s)
        self.tas_rate_dem_lpf_mps2 += alpha * (tas_rate_dem - self.tas_rate_dem_lpf_mps2)
        return tas_rate_dem

    def _update_height_demand(self, h_demand_m: float) -> None:
        # AP_TECS::_update_height_demand
        p, dt = self.params, self.dt_s
        self.climb_rate_limit_mps = p.climb_max_mps * self.max_climb_scaler
        sink_rate_limit = p.sink_max_mps * self.max_sink_scaler

        # two-point average of the input (smooths one-sample steps), then the climb/sink rate limit
        averaged = 0.5 * (h_demand_m + self.hgt_dem_in_prev_m)
        self.hgt_dem_in_prev_m = h_demand_m
        self.hgt_dem_rate_ltd_m += _clamp(averaged - self.hgt_dem_rate_ltd_m,
                                          -sink_rate_limit * dt, self.climb_rate_limit_mps * dt)

        # first-order lag (HDEM_TCONST); its lag is the climb rate demand, consistent with the filtered demand
        tconst = p.hgt_dem_tconst_s
        coef = min(dt / (dt + max(tconst, dt)), 1.0)
        self.hgt_rate_dem_mps = (self.hgt_dem_rate_ltd_m - self.hgt_dem_lpf_m) / tconst
        self.hgt_dem_lpf_m += coef * (self.hgt_dem_rate_ltd_m - self.hgt_dem_lpf_m)
        self.hgt_dem_m = self.hgt_dem_lpf_m

        # don't let the demand run away from an aircraft that cannot follow it: while pitch, the SEB rate
        # demand or the throttle are at a limit, shrink that direction's rate limit (with the HDEM_TCONST lag),
        # otherwise let both recover towards 1
        climbing_limited = self.pitch_dem_unc_rad > p.pitch_max_rad or self.seb_rate_dem_clip > 0 \
            or self.throttle_clip > 0
        descending_limited = self.pitch_dem_unc_rad < p.pitch_min_rad or self.seb_rate_dem_clip < 0 \
            or self.throttle_clip < 0
        alpha = dt / max(dt + tconst, dt)
        if climbing_limited and self.hgt_dem_m > self.hgt_dem_prev_m:
            self.max_climb_scaler *= 1.0 - alpha
        elif descending_limited and self.hgt_dem_m < self.hgt_dem_prev_m:
            self.max_sink_scaler *= 1.0 - alpha
        else:
            self.max_climb_scaler += alpha * (1.0 - self.max_climb_scaler)
            self.max_sink_scaler += alpha * (1.0 - self.max_sink_scaler)
        self.hgt_dem_prev_m = self.hgt_dem_m

    def _detect_underspeed(self, h_m: float) -> None:
        # AP_TECS::_detect_underspeed: slow at (almost) full throttle. Cleared once 15 % above the minimum
        # airspeed for 3 s, or once the demanded height is reached.
        p = self.params
        tas_min = p.airspeed_min_mps
        self.time_since_slow_s += self.dt_s
        if self.underspeed and self.tas_mps >= UNDERSPEED_CLEAR_FRACTION * tas_min \
                and self.time_since_slow_s > UNDERSPEED_CLEAR_S:
            self.underspeed = False
        slow = self.tas_mps < UNDERSPEED_SET_FRACTION * tas_min
        if (slow and self.throttle_dem >= UNDERSPEED_THROTTLE_FRACTION * p.throttle_max) or (
                h_m < self.hgt_dem_m and self.underspeed):
            self.underspeed = True
            if slow:
                self.time_since_slow_s = 0.0
        else:
            self.underspeed = False

    def _update_pitch(self, spe_dem: float, ske_dem: float, spe: float, ske: float, spe_rate: float,
                      ske_rate: float) -> tuple[float, float]:
        # AP_TECS::_update_pitch: returns (SEB error, SEB rate demand) and sets the pitch demand
        p, dt = self.params, self.dt_s
        ske_weight = 2.0 if self.underspeed else p.spd_weight
        # neither weight above 1, so a tune made at SPDWEIGHT 1 stays stable at the end points
        spe_weight = min(2.0 - ske_weight, 1.0)
        ske_weight = min(ske_weight, 1.0)

        seb_error = (spe_dem * spe_weight - ske_dem * ske_weight) - (spe * spe_weight - ske * ske_weight)
        # follow the height demand's rate, and close the SEB error with the time constant
        seb_rate_dem = self.hgt_rate_dem_mps * G_MPS2 * spe_weight + seb_error / p.time_const_s
        seb_rate_min, seb_rate_max = -p.sink_max_mps * G_MPS2, p.climb_max_mps * G_MPS2
        self.seb_rate_dem_clip = 1 if seb_rate_dem > seb_rate_max else (-1 if seb_rate_dem < seb_rate_min else 0)
        seb_rate_dem = _clamp(seb_rate_dem, seb_rate_min, seb_rate_max)
        seb_rate_error = seb_rate_dem - (spe_rate * spe_weight - ske_rate * ske_weight)
        seb_rate_total = seb_rate_dem + seb_rate_error * p.ptch_damp

        # pitch = SEB rate / (V g): a climb angle gamma gives SPE rate V g gamma
        gain_inv = self.tas_mps * G_MPS2
        integ_min = gain_inv * (p.pitch_min_rad - PITCH_INTEG_MARGIN_RAD) - seb_rate_total
        integ_max = gain_inv * (p.pitch_max_rad + PITCH_INTEG_MARGIN_RAD) - seb_rate_total
        # one step may move the integrator by at most 10 % of its range (a single bad sample can't kick it)
        delta = _clamp(seb_rate_error * p.integ_gain * dt, -0.1 * (integ_max - integ_min),
                       0.1 * (integ_max - integ_min))
        predicted = (seb_rate_total + self.seb_integ + delta + self.ke_integ) / gain_inv
        if (predicted > p.pitch_max_rad and delta > 0.0) or (predicted < p.pitch_min_rad and delta < 0.0):
            # saturating: don't integrate further into the limit; fade both integrators out instead
            fade = 1.0 - dt / (dt + p.time_const_s)
            self.seb_integ *= fade
            self.ke_integ *= fade
        else:
            self.seb_integ += delta
            # the speed-trim integrator: too fast (SKE above demand) raises the nose
            self.ke_integ += (ske - ske_dem) * ske_weight * dt / p.time_const_s
        self.seb_integ = _clamp(self.seb_integ, integ_min, integ_max)
        ke_limit = 0.25 * (p.pitch_max_rad - p.pitch_min_rad) * gain_inv  # a quarter of the pitch range
        self.ke_integ = _clamp(self.ke_integ, -ke_limit, ke_limit)
        self.pitch_dem_unc_rad = (seb_rate_total + self.seb_integ + self.ke_integ) / gain_inv

        # limits, then the pitch rate that keeps the vertical acceleration V theta' within VERT_ACC, then the
        # limits again (the order of ArduPilot's older _update_pitch; see the module docstring)
        pitch = _clamp(self.pitch_dem_unc_rad, p.pitch_min_rad, p.pitch_max_rad)
        step_max = dt * p.vert_acc_mps2 / self.tas_mps
        pitch = _clamp(pitch, self.pitch_dem_rad - step_max, self.pitch_dem_rad + step_max)
        self.pitch_dem_rad = _clamp(pitch, p.pitch_min_rad, p.pitch_max_rad)
        return seb_error, seb_rate_dem

    def _update_throttle(self, spe_dem: float, ske_dem: float, ske_rate_dem: float, spe: float, ske: float,
                         spe_rate: float, ske_rate: float, ste_rate_max: float, ste_rate_min: float,
                         bank_rad: float) -> tuple[float, float]:
        # AP_TECS::_update_throttle_with_airspeed: returns (STE error, filtered STE rate error), sets the throttle
        p, dt = self.params, self.dt_s
        tas_min, tas_max = p.airspeed_min_mps, p.airspeed_max_mps
        # a height error may only ask for as much energy as the speed margins can absorb: a climb demand no
        # more than would slow us to the minimum airspeed, a descent no more than would speed us to the maximum
        spe_err_max = max(ske - 0.5 * tas_min**2, 0.0)
        spe_err_min = min(ske - 0.5 * tas_max**2, 0.0)
        spe_rate_dem = (spe_dem - spe) / p.time_const_s
        ste_error = _clamp(spe_dem - spe, spe_err_min, spe_err_max) + ske_dem - ske
        ste_rate_dem = _clamp(spe_rate_dem + ske_rate_dem, ste_rate_min, ste_rate_max)
        # a 0.5 s first-order filter on the rate error (accelerometer noise), coefficient 2 dt
        filt = min(2.0 * dt, 1.0)
        self.ste_rate_error_lpf += filt * (ste_rate_dem - spe_rate - ske_rate - self.ste_rate_error_lpf)
        ste_rate_error = self.ste_rate_error_lpf

        if self.underspeed:
            throttle = 1.0  # full power (clipped to throttle_max below)
        else:
            # the STE rate one unit of throttle buys, measured across the allowed range (climb at max, sink at min)
            k_thr2ste = (ste_rate_max - ste_rate_min) / (p.throttle_max - p.throttle_min)
            k_ste2thr = 1.0 / (p.time_const_s * k_thr2ste)
            # feed-forward: trim throttle plus the demanded energy rate, plus the induced drag of a banked turn.
            # ArduPilot's cos(phi) is the horizontal length of the body y axis, sqrt(1 - sin^2 phi cos^2 theta);
            # cos(bank) is that at zero pitch (at 45 deg bank and 15 deg pitch our bank term is 14 % larger)
            cos2 = _clamp(math.cos(bank_rad) ** 2, 0.1, 1.0)
            ff = p.throttle_cruise + (ste_rate_dem + p.rll2thr * (1.0 / cos2 - 1.0)) / k_thr2ste
            pdff = (ste_error + ste_rate_error * p.thr_damp) * k_ste2thr + ff

            # the integrator may push the throttle at most 0.1 past a limit, and spans at most half the range
            thr_min_nonneg = _clamp(p.throttle_min, 0.0, p.throttle_max)
            max_amp = 0.5 * (p.throttle_max - thr_min_nonneg)
            i_max = _clamp(p.throttle_max - pdff + THR_INTEG_MARGIN, -max_amp, max_amp)
            i_min = _clamp(p.throttle_min - pdff - THR_INTEG_MARGIN, -max_amp, max_amp)
            self.throttle_integ = _clamp(self.throttle_integ + ste_error * p.integ_gain * dt * k_ste2thr,
                                         i_min, i_max)

            if p.throttle_slew_pct_per_s > 0:  # THR_SLEWRATE acts on the PD + feed-forward part only
                step = dt * (p.throttle_max - thr_min_nonneg) * p.throttle_slew_pct_per_s * 0.01
                pdff = _clamp(pdff, self.last_throttle_pdff - step, self.last_throttle_pdff + step)
                self.last_throttle_pdff = pdff
            throttle = pdff + self.throttle_integ

        # AP_TECS::constrain_throttle: clip and remember which side (the height demand logic reads it)
        self.throttle_clip = 1 if throttle > p.throttle_max else (-1 if throttle < p.throttle_min else 0)
        self.throttle_dem = _clamp(throttle, p.throttle_min, p.throttle_max)
        return ste_error, ste_rate_error
