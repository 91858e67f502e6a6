"""ArduPlane's attitude controllers: AP_RollController and AP_PitchController on their AC_PID rate loops.

Written from ArduPilot's public sources (libraries/APM_Control/AP_RollController.cpp, AP_PitchController.cpp,
AP_FW_Controller.cpp _get_rate_out, libraries/AC_PID/AC_PID.cpp update_all / update_i, ArduPlane/Attitude.cpp
calc_speed_scaler, stabilize_roll, stabilize_pitch), not translated from them:

- angle loop: the desired rate is the angle error over the time constant (get_servo_out: RLL2SRV_TCONST,
  PTCH2SRV_TCONST), limited by RLL2SRV_RMAX / PTCH2SRV_RMAX_UP / _DN when set (0, off, by default); the pitch one adds
  the level turn's pitch rate (_get_coordination_rate_offset);
- rate loop: AC_PID run in rad/s on the desired and measured rate both multiplied by scaler^2 (so P, I and D act as
  scaler^2: a surface's moment grows with airspeed^2), its target low-passed at FLTT, its error at FLTE, its
  derivative at FLTD; the integrator frozen while the output is at the 45 deg limit (unless it unwinds) and below the
  minimum airspeed; the feed-forward FF times the filtered desired rate times scaler / EAS2TAS (a rate needs a
  surface in proportion to 1 / airspeed);
- output: the sum in radians of notional deflection, in +-45 deg of servo travel (+-4500 centidegrees), which is the
  normalised surface here (+-1 = the surface's full throw);
- scaler = SCALING_SPEED / EAS, constrained to [min(0.5, SCALING_SPEED / (2 AIRSPEED_MAX)),
  max(2, SCALING_SPEED / (0.7 AIRSPEED_MIN))] (calc_speed_scaler).

Not emulated: AC_PID's slew limiter (SMAX 150: it lowers P and D only when their output slews faster than that, which
the defaults' D = 0 and small P do not reach here), the centidegree integers the angles travel in, ArduPlane's 50 Hz
loop (these run at the plant's rate), AUTOTUNE itself, the rudder (AP_YawController: fwjsb's rudder loop stays).

Gains for uav3kg (docs/laws.md, "The autopilots' attitude controllers"): every parameter at ArduPilot's default
except the two feed-forwards, RLL_RATE_FF and PTCH_RATE_FF, set to what AUTOTUNE measures on this airframe: the
servo a steady rate needs (fwjsb/inner/design.py steady_rate_surfaces) at the reference airspeed. The defaults are
for a typical 1-2 m model; on uav3kg, whose full aileron rolls at 77 deg/s at 12.9 m/s, the default roll FF flies
69 % of the demanded rate and the bank settles on the integrator (docs/laws.md has the measured step).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from fwjsb.airframe.model import G0, RHO_SL, Airframe
from fwjsb.inner.design import steady_rate_surfaces
from fwjsb.inner.pi import clip

NOTIONAL_THROW_RAD = math.radians(45.0)  # +-4500 centidegrees: the controllers' full output, a normalised surface of 1


@dataclass(frozen=True)
class AcPidGains:
    """One AC_PID's parameters (names as in ArduPilot: RLL_RATE_P, ...)."""

    p: float
    i: float
    d: float
    ff: float
    imax: float
    filt_t_hz: float  # FLTT: the target's low-pass
    filt_e_hz: float  # FLTE: the error's (0: off)
    filt_d_hz: float  # FLTD: the derivative's


# AP_RollController.h / AP_PitchController.h: their rate_pid's defaults
ROLL_RATE_DEFAULTS = AcPidGains(p=0.08, i=0.15, d=0.0, ff=0.345, imax=0.666, filt_t_hz=3.0, filt_e_hz=0.0,
                                filt_d_hz=12.0)
PITCH_RATE_DEFAULTS = AcPidGains(p=0.04, i=0.15, d=0.0, ff=0.345, imax=0.666, filt_t_hz=3.0, filt_e_hz=0.0,
                                 filt_d_hz=12.0)


@dataclass(frozen=True)
class ArduPilotAttitudeParams:
    roll_rate: AcPidGains = ROLL_RATE_DEFAULTS
    pitch_rate: AcPidGains = PITCH_RATE_DEFAULTS
    roll_tconst_s: float = 0.5  # RLL2SRV_TCONST
    pitch_tconst_s: float = 0.5  # PTCH2SRV_TCONST
    roll_rmax_rad_s: float = 0.0  # RLL2SRV_RMAX (0: no limit)
    pitch_rmax_up_rad_s: float = 0.0  # PTCH2SRV_RMAX_UP
    pitch_rmax_down_rad_s: float = 0.0  # PTCH2SRV_RMAX_DN
    roll_ff: float = 1.0  # PTCH2SRV_RLL: the turn's pitch-rate offset's gain
    scaling_speed_mps: float = 15.0  # SCALING_SPEED
    airspeed_min_mps: float = 9.0  # AIRSPEED_MIN (ARSPD_FBW_MIN)
    airspeed_max_mps: float = 22.0  # AIRSPEED_MAX (ARSPD_FBW_MAX)
    roll_limit_rad: float = math.radians(45.0)  # ROLL_LIMIT_DEG (LIM_ROLL_CD): the pitch output fades beyond it


def speed_scaler(eas_mps: float, prm: ArduPilotAttitudeParams) -> float:
    """ArduPlane/Attitude.cpp Plane::calc_speed_scaler, with an airspeed estimate."""
    airspeed_min = max(prm.airspeed_min_mps, 5.0)  # MIN_AIRSPEED_MIN
    lo = min(0.5, prm.scaling_speed_mps / (2.0 * prm.airspeed_max_mps))
    hi = max(2.0, prm.scaling_speed_mps / (0.7 * airspeed_min))
    scaler = prm.scaling_speed_mps / eas_mps if eas_mps > 0.0001 else hi
    return clip(scaler, lo, hi)


def coordination_rate_offset_rad_s(phi_rad: float, theta_rad: float, eas_mps: float, eas2tas: float,
                                   prm: ArduPilotAttitudeParams) -> float:
    """AP_PitchController::_get_coordination_rate_offset: the body pitch rate a level coordinated turn at this bank
    needs, cos(theta) |g / V_TAS tan(phi) sin(phi)| RLL, the bank within +-80 deg, V at least AIRSPEED_MIN (upright
    flight only: fwjsb's limits keep the airplane there); none above 70 deg of pitch."""
    if abs(theta_rad) > math.radians(70.0):
        return 0.0
    bank = clip(phi_rad, -math.radians(80.0), math.radians(80.0))
    v = max(eas_mps * eas2tas, prm.airspeed_min_mps)
    return math.cos(theta_rad) * abs(G0 / v * math.tan(bank) * math.sin(bank)) * prm.roll_ff


def _lowpass_alpha(dt: float, hz: float) -> float:
    """AP_Math calc_lowpass_alpha_dt: dt / (dt + 1 / (2 pi f)); 1 (no filter) for f <= 0."""
    if hz <= 0.0 or dt <= 0.0:
        return 1.0
    return dt / (dt + 1.0 / (2.0 * math.pi * hz))


class AcPid:
    """AC_PID as the fixed-wing controllers use it (update_all, update_i, get_ff), in rad/s."""

    __slots__ = ("g", "dt", "a_t", "a_e", "a_d", "target", "error", "derivative", "integrator", "fresh")

    def __init__(self, gains: AcPidGains, dt: float):
        self.g = gains
        self.dt = dt
        self.a_t, self.a_e, self.a_d = (_lowpass_alpha(dt, gains.filt_t_hz), _lowpass_alpha(dt, gains.filt_e_hz),
                                        _lowpass_alpha(dt, gains.filt_d_hz))
        self.reset()

    def reset(self) -> None:
        self.target = self.error = self.derivative = self.integrator = 0.0
        self.fresh = True  # AC_PID's _reset_filter: the first update takes the target as it is

    def update_all(self, target: float, measurement: float, limit: bool) -> float:
        """P + I + D (the feed-forward is feed_forward()); limit: the output is saturated, the integrator may only
        shrink."""
        if self.fresh:
            self.fresh = False
            self.target = target
            self.error = target - measurement
            self.derivative = 0.0
        else:
            last = self.error
            self.target += self.a_t * (target - self.target)
            self.error += self.a_e * ((self.target - measurement) - self.error)
            self.derivative += self.a_d * ((self.error - last) / self.dt - self.derivative)
        g = self.g
        if g.i == 0.0:
            self.integrator = 0.0
        elif not limit or (self.integrator > 0.0 > self.error) or (self.integrator < 0.0 < self.error):
            self.integrator = clip(self.integrator + self.error * g.i * self.dt, -g.imax, g.imax)
        return self.error * g.p + self.integrator + self.derivative * g.d

    def feed_forward(self) -> float:
        return self.target * self.g.ff


class _RateAxis:
    """AP_FW_Controller::_get_rate_out for one axis: the AC_PID on scaler^2-scaled rates plus the feed-forward
    scaled by scaler / EAS2TAS, in radians of notional deflection; the last output remembered for the integrator
    limit."""

    __slots__ = ("pid", "last_out_rad")

    def __init__(self, gains: AcPidGains, dt: float):
        self.pid = AcPid(gains, dt)
        self.last_out_rad = 0.0

    def reset(self) -> None:
        self.pid.reset()
        self.last_out_rad = 0.0

    def rate_out(self, desired_rad_s: float, rate_rad_s: float, scaler: float, eas2tas: float,
                 underspeed: bool) -> float:
        """The output in radians of notional deflection (+ = roll right / nose up), not yet limited to 45 deg."""
        pid = self.pid
        limit = abs(self.last_out_rad) >= NOTIONAL_THROW_RAD or underspeed
        held = pid.integrator
        s2 = scaler * scaler
        pid_out = pid.update_all(desired_rad_s * s2, rate_rad_s * s2, limit)
        if underspeed:  # below the minimum airspeed the integrator is locked
            pid_out += held - pid.integrator
            pid.integrator = held
        out = pid.feed_forward() / (scaler * eas2tas) + pid_out
        self.last_out_rad = out
        return out


class ArduPilotAttitude:
    """Both controllers, as Plane::stabilize_roll and stabilize_pitch call them each loop: bank and pitch setpoints in,
    normalised aileron (+ = roll right) and elevator (fwjsb's + = nose down) out."""

    __slots__ = ("prm", "roll", "pitch")

    def __init__(self, prm: ArduPilotAttitudeParams, dt: float):
        self.prm = prm
        self.roll = _RateAxis(prm.roll_rate, dt)
        self.pitch = _RateAxis(prm.pitch_rate, dt)

    def reset(self) -> None:
        self.roll.reset()
        self.pitch.reset()

    def update(self, phi_cmd_rad: float, theta_cmd_rad: float, phi_rad: float, theta_rad: float, p_rad_s: float,
               q_rad_s: float, eas_mps: float, eas2tas: float) -> tuple[float, float]:
        prm = self.prm
        scaler = speed_scaler(eas_mps, prm)
        # AP_RollController::get_servo_out
        roll_rate = (phi_cmd_rad - phi_rad) / prm.roll_tconst_s
        if prm.roll_rmax_rad_s:
            roll_rate = clip(roll_rate, -prm.roll_rmax_rad_s, prm.roll_rmax_rad_s)
        aileron = self.roll.rate_out(roll_rate, p_rad_s, scaler, eas2tas, eas_mps <= prm.airspeed_min_mps)
        # AP_PitchController::get_servo_out: the angle loop's rate (limited), plus the turn's offset
        pitch_rate = (theta_cmd_rad - theta_rad) / prm.pitch_tconst_s
        if prm.pitch_rmax_down_rad_s and pitch_rate < -prm.pitch_rmax_down_rad_s:
            pitch_rate = -prm.pitch_rmax_down_rad_s
        elif prm.pitch_rmax_up_rad_s and pitch_rate > prm.pitch_rmax_up_rad_s:
            pitch_rate = prm.pitch_rmax_up_rad_s
        pitch_rate += coordination_rate_offset_rad_s(phi_rad, theta_rad, eas_mps, eas2tas, prm)
        elevator = self.pitch.rate_out(pitch_rate, q_rad_s, scaler, eas2tas, eas_mps <= 0.5 * prm.airspeed_min_mps)
        # beyond the roll limit + 5 deg the elevator fades out, to nothing at 90 deg (AP_PitchController)
        roll_abs = abs(phi_rad)
        past = prm.roll_limit_rad + math.radians(5.0)
        if roll_abs > past and prm.roll_limit_rad < math.radians(85.0) and abs(theta_rad) < math.radians(70.0):
            elevator *= 1.0 - (roll_abs - past) / (math.radians(90.0) - prm.roll_limit_rad)
        return (clip(aileron / NOTIONAL_THROW_RAD, -1.0, 1.0), -clip(elevator / NOTIONAL_THROW_RAD, -1.0, 1.0))


def ardupilot_params(airframe: Airframe, qbar_ref_pa: float, roll_limit_rad: float,
                     roll_time_constant_s: float | None = None) -> ArduPilotAttitudeParams:
    """ArduPilot's defaults with the two feed-forwards as AUTOTUNE finds them on this airframe (module docstring):
    FF such that FF x scaler / EAS2TAS, in notional radians, is the surface a steady rate needs at the reference
    airspeed (sea-level density: EAS2TAS 1). roll_time_constant_s: RLL2SRV_TCONST (controller.roll_time_constant_s)."""
    prm = ArduPilotAttitudeParams(roll_limit_rad=roll_limit_rad)
    if roll_time_constant_s is not None:
        prm = replace(prm, roll_tconst_s=roll_time_constant_s)
    need = steady_rate_surfaces(airframe, qbar_ref_pa)
    scaler = speed_scaler(math.sqrt(2.0 * qbar_ref_pa / RHO_SL), prm)
    return replace(prm, roll_rate=replace(prm.roll_rate, ff=need.aileron_per_rad_s * NOTIONAL_THROW_RAD / scaler),
                   pitch_rate=replace(prm.pitch_rate, ff=need.elevator_per_rad_s * NOTIONAL_THROW_RAD / scaler))
