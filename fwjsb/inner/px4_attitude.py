"""PX4's fixed-wing attitude controllers: fw_att_control's roll, pitch and yaw (turn) controllers feeding
fw_rate_control's rate controller.

Written from PX4's public sources (src/modules/fw_att_control/FixedwingAttitudeControl.cpp Run,
fw_roll_controller.cpp RollController::control_roll, fw_pitch_controller.cpp PitchController::control_pitch,
fw_yaw_controller.cpp YawController::control_yaw; src/modules/fw_rate_control/FixedwingRateControl.cpp Run and
get_airspeed_and_update_scaling; src/lib/rate_control/rate_control.cpp RateControl::update and updateIntegral;
defaults from fw_att_control_params.c and fw_rate_control_params.c), not translated from them:

- angle loops: the Euler rate setpoint is the angle error over FW_R_TC / FW_P_TC; turned into body rates with the
  yaw controller's turn rate tan(phi) cos(theta) g / V (the bank within +-80 deg and within the bank setpoint's size)
  of the previous cycle, as Run calls roll and pitch before yaw: p_sp = roll_rate - sin(theta) yaw_rate,
  q_sp = cos(phi) pitch_rate + cos(theta) sin(phi) yaw_rate (the pitch controller's turn compensation), limited by
  FW_R_RMAX and FW_P_RMAX_POS / _NEG;
- rate loop: torque = (P e + I + FF / s x rate_sp) s^2, e = rate_sp - rate, s = FW_AIRSPD_TRIM / airspeed (the
  airspeed within FW_AIRSPD_STALL..FW_AIRSPD_MAX): P and I act as s^2, the feed-forward as s; the integrator
  I += (1 - (e / 400 deg/s)^2) FW_xR_I e dt within +-FW_xR_IMAX, not integrating further into a saturated output;
- output: the normalised torque, which on an airplane with one pair of surfaces per axis is the normalised surface
  (+ roll right, + pitch up; fwjsb's elevator is + nose down).

Not emulated: the D terms (FW_RR_D, FW_PR_D default 0: they read the gyro's angular acceleration), the trim
interpolation over airspeed (FW_DTRIM_*, default 0), the controllers' own rates (here the plant's), the yaw rate
controller (fwjsb's rudder loop stays).

Gains for uav3kg (docs/laws.md, "The autopilots' attitude controllers"): PX4's defaults except FW_RR_FF and FW_PR_FF,
set as PX4's rate-controller tuning guide sets them (the feed-forward alone flies the demanded rate): the surface a
steady rate needs on this airframe (fwjsb/inner/design.py steady_rate_surfaces) at the reference airspeed, over s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from fwjsb.airframe.model import G0, RHO_SL, Airframe
from fwjsb.inner.design import steady_rate_surfaces
from fwjsb.inner.pi import clip

I_FACTOR_RATE_RAD_S = math.radians(400.0)  # RateControl::updateIntegral: the I gain fades with the rate error


@dataclass(frozen=True)
class Px4RateGains:
    p: float
    i: float
    ff: float
    imax: float


ROLL_RATE_DEFAULTS = Px4RateGains(p=0.05, i=0.1, ff=0.5, imax=0.2)  # FW_RR_P, FW_RR_I, FW_RR_FF, FW_RR_IMAX
PITCH_RATE_DEFAULTS = Px4RateGains(p=0.08, i=0.1, ff=0.5, imax=0.4)  # FW_PR_*


@dataclass(frozen=True)
class Px4AttitudeParams:
    roll_rate: Px4RateGains = ROLL_RATE_DEFAULTS
    pitch_rate: Px4RateGains = PITCH_RATE_DEFAULTS
    roll_tc_s: float = 0.4  # FW_R_TC
    pitch_tc_s: float = 0.4  # FW_P_TC
    roll_rmax_rad_s: float = math.radians(70.0)  # FW_R_RMAX
    pitch_rmax_up_rad_s: float = math.radians(60.0)  # FW_P_RMAX_POS
    pitch_rmax_down_rad_s: float = math.radians(60.0)  # FW_P_RMAX_NEG
    airspeed_trim_mps: float = 15.0  # FW_AIRSPD_TRIM
    airspeed_stall_mps: float = 7.0  # FW_AIRSPD_STALL
    airspeed_max_mps: float = 20.0  # FW_AIRSPD_MAX


def airspeed_scaling(cas_mps: float, prm: Px4AttitudeParams) -> float:
    """FixedwingRateControl::get_airspeed_and_update_scaling (FW_ARSP_SCALE_EN 1): trim over the constrained CAS."""
    return prm.airspeed_trim_mps / clip(cas_mps, prm.airspeed_stall_mps, prm.airspeed_max_mps)


def turn_yaw_rate_rad_s(phi_cmd_rad: float, phi_rad: float, theta_rad: float, cas_mps: float,
                        prm: Px4AttitudeParams) -> float:
    """YawController::control_yaw's Euler yaw rate setpoint (upright): the coordinated turn's
    tan(phi) cos(theta) g / V, phi within +-80 deg and within |phi_sp|, V the airspeed as
    FixedwingAttitudeControl::get_airspeed_constrained gives it."""
    bank = clip(phi_rad, -math.radians(80.0), math.radians(80.0))
    bank = clip(bank, -abs(phi_cmd_rad), abs(phi_cmd_rad))
    v = clip(cas_mps, prm.airspeed_stall_mps, prm.airspeed_max_mps)
    return math.tan(bank) * math.cos(theta_rad) * G0 / v


def body_rate_setpoints(phi_cmd_rad: float, theta_cmd_rad: float, phi_rad: float, theta_rad: float,
                        yaw_rate_rad_s: float, prm: Px4AttitudeParams) -> tuple[float, float, float]:
    """(roll body rate, pitch body rate, pitch Euler rate) setpoints: RollController::control_roll and
    PitchController::control_pitch with the yaw controller's Euler yaw rate."""
    roll_euler = (phi_cmd_rad - phi_rad) / prm.roll_tc_s
    p_sp = clip(roll_euler - math.sin(theta_rad) * yaw_rate_rad_s, -prm.roll_rmax_rad_s, prm.roll_rmax_rad_s)
    pitch_euler = (theta_cmd_rad - theta_rad) / prm.pitch_tc_s
    q_sp = math.cos(phi_rad) * pitch_euler + math.cos(theta_rad) * math.sin(phi_rad) * yaw_rate_rad_s
    return p_sp, clip(q_sp, -prm.pitch_rmax_down_rad_s, prm.pitch_rmax_up_rad_s), pitch_euler


class Px4RateAxis:
    """One axis of RateControl with FixedwingRateControl's airspeed scaling around it."""

    __slots__ = ("g", "dt", "integral", "saturated")

    def __init__(self, gains: Px4RateGains, dt: float):
        self.g = gains
        self.dt = dt
        self.integral = 0.0
        self.saturated = 0  # +1 / -1: the last output was beyond +-1 that way (the allocator's unallocated torque)

    def reset(self) -> None:
        self.integral = 0.0
        self.saturated = 0

    def update(self, rate_sp_rad_s: float, rate_rad_s: float, scaling: float) -> float:
        """The normalised torque, limited to +-1."""
        g = self.g
        error = rate_sp_rad_s - rate_rad_s
        torque = g.p * error + self.integral + g.ff / scaling * rate_sp_rad_s  # RateControl::update
        # RateControl::updateIntegral, after the output (the torque above used the integral as it was)
        e = min(error, 0.0) if self.saturated > 0 else (max(error, 0.0) if self.saturated < 0 else error)
        fade = max(0.0, 1.0 - (e / I_FACTOR_RATE_RAD_S) ** 2)
        self.integral = clip(self.integral + fade * g.i * e * self.dt, -g.imax, g.imax)
        u = torque * scaling * scaling
        self.saturated = 1 if u > 1.0 else (-1 if u < -1.0 else 0)
        return clip(u, -1.0, 1.0)


class Px4Attitude:
    """fw_att_control + fw_rate_control for roll and pitch: bank and pitch setpoints in, normalised aileron
    (+ = roll right) and elevator (fwjsb's + = nose down) out."""

    __slots__ = ("prm", "roll", "pitch", "yaw_rate")

    def __init__(self, prm: Px4AttitudeParams, dt: float):
        self.prm = prm
        self.roll = Px4RateAxis(prm.roll_rate, dt)
        self.pitch = Px4RateAxis(prm.pitch_rate, dt)
        self.yaw_rate = 0.0  # the yaw controller's Euler rate setpoint, from the previous cycle

    def reset(self) -> None:
        self.roll.reset()
        self.pitch.reset()
        self.yaw_rate = 0.0

    def update(self, phi_cmd_rad: float, theta_cmd_rad: float, phi_rad: float, theta_rad: float, p_rad_s: float,
               q_rad_s: float, eas_mps: float, eas2tas: float) -> tuple[float, float]:
        prm = self.prm
        p_sp, q_sp, _ = body_rate_setpoints(phi_cmd_rad, theta_cmd_rad, phi_rad, theta_rad, self.yaw_rate, prm)
        self.yaw_rate = turn_yaw_rate_rad_s(phi_cmd_rad, phi_rad, theta_rad, eas_mps, prm)
        s = airspeed_scaling(eas_mps, prm)
        return self.roll.update(p_sp, p_rad_s, s), -self.pitch.update(q_sp, q_rad_s, s)


def px4_params(airframe: Airframe, qbar_ref_pa: float, roll_time_constant_s: float | None = None) -> Px4AttitudeParams:
    """PX4's defaults with FW_RR_FF and FW_PR_FF set for this airframe (module docstring): FF s is the surface a
    steady rate needs at the reference airspeed. roll_time_constant_s: FW_R_TC (controller.roll_time_constant_s)."""
    prm = Px4AttitudeParams()
    if roll_time_constant_s is not None:
        prm = replace(prm, roll_tc_s=roll_time_constant_s)
    need = steady_rate_surfaces(airframe, qbar_ref_pa)
    s = airspeed_scaling(math.sqrt(2.0 * qbar_ref_pa / RHO_SL), prm)
    return replace(prm, roll_rate=replace(prm.roll_rate, ff=need.aileron_per_rad_s / s),
                   pitch_rate=replace(prm.pitch_rate, ff=need.elevator_per_rad_s / s))
