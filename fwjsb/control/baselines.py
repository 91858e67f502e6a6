"""The autopilots' guidance and energy control as laws, assembled as each autopilot flies them.

`l1_tecs` is ArduPlane (AUTO mode):
- paths: a circle is a loiter (AP_L1_Control::update_loiter) at the radius AP_L1_Control::loiter_radius makes of it
  with NAVL1_LIM_BANK (gain navl1_lim_bank_deg) and TECS's target airspeed: with the limit at 0 (published) the
  radius scaled by EAS2TAS^2, 40.39 m for 40 m at 100 m altitude; with it at the bank limit (retuned) the radius
  itself where that bank flies it (40 m); every other path is a waypoint mission
  (fwjsb/control/ardupilot_mission.py: ArduPlane's waypoint switching, AP_L1_Control::update_waypoint on each leg).
  A line is its two ends; any other path (figure-eight, filleted polyline, a user's curve) is cut into legs of at
  most 1.5 L1 distances (fwjsb/control/mission_plan.py mission_waypoints, where the rule is argued), looping on a
  closed path. The flight starts on the first leg, from the closest point, cross-tracking
  (ArduPlaneMission.start_on_leg);
- rates: navigation and TECS's pitch and throttle (AP_TECS::update_pitch_throttle, called from Plane::update_alt)
  run at 10 Hz, as in Plane::scheduler_tasks; bank, pitch and throttle are held in between; TECS's speed filter
  (AP_TECS::update_50hz, 50 Hz in ArduPlane) at every guidance step (40 Hz by default);
- TECS (fwjsb/control/tecs.py, AP_TECS) reads the speed rate from the accelerometer, as AP_TECS::_update_speed
  does: body-x specific force - g sin(theta).
`npfg_tecs` is PX4 (FixedwingPositionControl / FixedWingModeManager), in one of two modes, `path_mode`:
- `mission` (the default), PX4's AUTO_MISSION: a circle is a loiter (navigateLoiter: NPFG on the circle's closest
  point, tangent and curvature); every other path a waypoint mission (fwjsb/control/px4_mission.py): the legs of
  mission_plan.py's rule with NPFG's own look-ahead distance (a line is its two ends), navigateWaypoints on each leg,
  the Navigator's switch at max(NAV_ACC_RAD, NPFG's switch distance), looping on a closed path; the flight starts on
  the first leg;
- `offboard`, PX4's offboard path following (FW_POSCTRL_MODE_AUTO_PATH, navigatePathTangent): NPFG (fwjsb/control/
  npfg.py) on every path, with its closest point, tangent and curvature, as an offboard computer streaming the
  path's setpoint and tangent would have it fly;
- PX4's TECS (fwjsb/control/px4_tecs.py), fed, as FixedwingPositionControl::tecs_update_pitch_throttle does, an
  airspeed rate of 0 and the load factor of the roll setpoint;
- the roll setpoint slewed at FW_PN_R_SLEW_MAX (90 deg/s) and the airspeed setpoint (NPFG's, raised for the
  minimum ground speed) clamped and slewed at 1 m/s^2 (adapt_airspeed_setpoint);
- rate: every guidance step (PX4 runs its position controller on each local-position update, 50-100 Hz; fwjsb's
  guidance step is 40 Hz by default), the Navigator's switch check after it.
Both: bank goes to the roll loop, pitch to the pitch loop (with the turn's pitch-rate offset that both autopilots'
pitch controllers add, for fwjsb's pitch loop, which does not add it itself), throttle straight to the motor: the same
inner loops, limits and airframe as the paper's law (Command's attitude family, fwjsb/core/states.py). Which attitude
controllers those are is the scenario's controller.attitude, for every law alike: fwjsb's own (the default), or
ArduPlane's AP_RollController / AP_PitchController or PX4's fw_att_control with its rate controller
(fwjsb/inner/ardupilot_attitude.py, px4_attitude.py), which add their own turn pitch rate and ignore the command's
q_d, so it is not added twice.

The closest point (for the recorded track error and NPFG's geometry) is followed from the previous one
(fwjsb.core.paths.Path.follow_s), so a figure-eight's crossing does not make it jump to the other lobe.

Gains: `tuning: published` is every parameter at the autopilot's published default. `tuning: retuned` (the
default) first sets the parameters that describe the airframe as the tuning guides say to measure them (cruise
throttle, full-throttle climb and idle sink at the reference airspeed, airspeed limits, NPFG's roll time constant
from the bank loop, NAVL1_LIM_BANK the bank limit), then the one guidance period chosen by the search on the calm
R = 40 m circle (tools/retune_baselines.py; docs/laws.md gives the numbers). Any gain can be set in controller.gains.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import ClassVar, Literal, NamedTuple

from pydantic import Field

from fwjsb.airframe.model import G0, RHO_SL, Airframe, eas2tas
from fwjsb.control.ardupilot_mission import (
    WP_RADIUS_DEFAULT_M,
    ArduPlaneMission,
    l1_distance_m,
    loiter_radius_m,
)
from fwjsb.control.l1 import L1Guidance, L1Params
from fwjsb.control.l1 import bank_from_lateral_accel as l1_bank
from fwjsb.control.law import LawOutput, LawSetup, LawSpec
from fwjsb.control.mission_plan import mission_waypoints
from fwjsb.control.npfg import NPFG, NPFGParams, time_constant_s, track_error_bound_m
from fwjsb.control.npfg import bank_from_lateral_accel as npfg_bank
from fwjsb.control.px4_mission import (
    NAV_ACC_RAD_DEFAULT_M,
    SWITCH_DISTANCE_CAP_M,
    PX4Mission,
    navigate_loiter,
    navigate_waypoints,
    npfg_lookahead_m,
)
from fwjsb.control.px4_tecs import PX4TECS, PX4AirspeedSetpoint, PX4SlewRate, PX4TECSParams
from fwjsb.control.references import altitude_demand_m
from fwjsb.control.tecs import TECS, TECSParams
from fwjsb.core.memo import BoundedCache
from fwjsb.core.paths import Circle
from fwjsb.core.spec import Number, Section, num
from fwjsb.core.states import NAN, Command, ReducedState

METRICS: tuple[str, ...] = ()  # the common metrics say it all; the diagnostics columns hold the internals

# The guidance periods the search on the calm R = 40 m circle chose (tools/retune_baselines.py, docs/laws.md)
RETUNED_L1_PERIOD_S = 6.0  # published NAVL1_PERIOD: 17
RETUNED_NPFG_PERIOD_S = 6.0  # published NPFG_PERIOD: 10

# Plane::scheduler_tasks: navigate (L1 and the mission) and update_alt (TECS update_pitch_throttle) at 10 Hz
ARDUPLANE_NAV_PERIOD_S = 0.1
# FixedwingPositionControl: FW_PN_R_SLEW_MAX, the roll setpoint's slew rate (deg/s)
PX4_ROLL_SLEW_DEG_S = 90.0
# AP_L1_Control.cpp var_info: NAVL1_LIM_BANK's default (0: the loiter radius scaled by EAS2TAS^2)
NAVL1_LIM_BANK_DEFAULT_DEG = 0.0


# --------------------------------------------------------------------------------------------------
# The scenario's controller blocks
# --------------------------------------------------------------------------------------------------
class TecsGainsSpec(Section):
    """ArduPilot's TECS parameters (AP_TECS names); null: the tuning's value."""

    tecs_time_const_s: Number | None = num(None, ge=0.5, le=60.0, doc="TECS_TIME_CONST", tune=(2.0, 10.0, "linear"))
    tecs_thr_damp: Number | None = num(None, ge=0.0, le=10.0, doc="TECS_THR_DAMP", tune=(0.1, 1.5, "linear"))
    tecs_integ_gain: Number | None = num(None, ge=0.0, le=10.0, doc="TECS_INTEG_GAIN", tune=(0.02, 0.5, "log"))
    tecs_ptch_damp: Number | None = num(None, ge=0.0, le=10.0, doc="TECS_PTCH_DAMP", tune=(0.0, 1.0, "linear"))
    tecs_spd_weight: Number | None = num(None, ge=0.0, le=2.0, doc="TECS_SPDWEIGHT")
    tecs_rll2thr: Number | None = num(None, ge=0.0, le=100.0, doc="TECS_RLL2THR")
    tecs_climb_max_mps: Number | None = num(None, gt=0.0, le=30.0, doc="TECS_CLMB_MAX")
    tecs_sink_min_mps: Number | None = num(None, gt=0.0, le=30.0, doc="TECS_SINK_MIN")
    tecs_sink_max_mps: Number | None = num(None, gt=0.0, le=30.0, doc="TECS_SINK_MAX")
    tecs_vert_acc_mps2: Number | None = num(None, gt=0.0, le=50.0, doc="TECS_VERT_ACC")
    tecs_throttle_cruise: Number | None = num(None, ge=0.0, le=1.0, doc="TRIM_THROTTLE")


class L1TecsGainsSpec(TecsGainsSpec):
    l1_period_s: Number | None = num(None, ge=1.0, le=60.0, doc="NAVL1_PERIOD", tune=(4.0, 25.0, "linear"))
    l1_damping: Number | None = num(None, ge=0.3, le=1.5, doc="NAVL1_DAMPING", tune=(0.6, 1.0, "linear"))
    l1_xtrack_i: Number | None = num(None, ge=0.0, le=0.1, doc="NAVL1_XTRACK_I", tune=(0.0, 0.05, "linear"))
    wp_radius_m: Number | None = num(
        None, ge=0.0, le=1000.0, tune=(2.0, 90.0, "log"),
        doc="WP_RADIUS, ArduPlane's waypoint radius: missions only (Plane::verify_nav_wp accepts a waypoint "
        "AP_L1_Control::turn_distance before it, min(WP_RADIUS EAS2TAS^2, L1) abs(turn) / 90 deg); null: ArduPlane's "
        "default 90 m")
    navl1_lim_bank_deg: Number | None = num(
        None, ge=0.0, le=89.0, tune=(0.0, 89.0, "linear"),
        doc="NAVL1_LIM_BANK, the bank a loiter is sized for: loiters only (AP_L1_Control::loiter_radius: 0 flies "
        "R EAS2TAS^2, otherwise max(R, V^2 / (g tan NAVL1_LIM_BANK) EAS2TAS^2) when that sea-level radius is at "
        "most R); null: published ArduPlane's default 0, retuned the scenario's limits.bank_deg")


class Px4TecsGainsSpec(Section):
    """PX4's TECS parameters (src/lib/tecs, FW_T_* names); null: the tuning's value."""

    tecs_alt_time_const_s: Number | None = num(None, ge=0.1, le=60.0, doc="FW_T_ALT_TC", tune=(2.0, 10.0, "linear"))
    tecs_tas_time_const_s: Number | None = num(None, ge=0.1, le=60.0, doc="FW_T_TAS_TC", tune=(2.0, 10.0, "linear"))
    tecs_hrate_ff: Number | None = num(None, ge=0.0, le=1.0, doc="FW_T_HRATE_FF")
    tecs_thr_damping: Number | None = num(None, ge=0.0, le=2.0, doc="FW_T_THR_DAMPING", tune=(0.01, 1.0, "log"))
    tecs_thr_integ: Number | None = num(None, ge=0.0, le=2.0, doc="FW_T_THR_INTEG", tune=(0.005, 0.5, "log"))
    tecs_pitch_integ: Number | None = num(None, ge=0.0, le=2.0, doc="FW_T_I_GAIN_PIT", tune=(0.05, 1.0, "log"))
    tecs_ptch_damp: Number | None = num(None, ge=0.0, le=10.0, doc="FW_T_PTCH_DAMP")
    tecs_rll2thr: Number | None = num(None, ge=0.0, le=100.0, doc="FW_T_RLL2THR")
    tecs_spd_weight: Number | None = num(None, ge=0.0, le=2.0, doc="FW_T_SPDWEIGHT")
    tecs_climb_max_mps: Number | None = num(None, gt=0.0, le=30.0, doc="FW_T_CLMB_MAX")
    tecs_sink_min_mps: Number | None = num(None, gt=0.0, le=30.0, doc="FW_T_SINK_MIN")
    tecs_sink_max_mps: Number | None = num(None, gt=0.0, le=30.0, doc="FW_T_SINK_MAX")
    tecs_vert_acc_mps2: Number | None = num(None, gt=0.0, le=50.0, doc="FW_T_VERT_ACC")
    tecs_ste_rate_time_const_s: Number | None = num(None, ge=0.0, le=10.0, doc="FW_T_STE_R_TC")
    tecs_seb_rate_ff: Number | None = num(None, ge=0.0, le=2.0, doc="FW_T_SEB_R_FF")
    tecs_throttle_trim: Number | None = num(None, ge=0.0, le=1.0, doc="FW_THR_TRIM")


class NpfgTecsGainsSpec(Px4TecsGainsSpec):
    npfg_period_s: Number | None = num(None, ge=1.0, le=100.0, doc="NPFG_PERIOD", tune=(4.0, 20.0, "linear"))
    npfg_damping: Number | None = num(None, gt=0.0, le=1.0, doc="NPFG_DAMPING", tune=(0.5, 1.0, "linear"))
    npfg_roll_time_constant_s: Number | None = num(None, ge=0.0, le=5.0, doc="NPFG_ROLL_TC")
    nav_acc_rad_m: Number | None = num(
        None, ge=0.05, le=200.0, tune=(2.0, 50.0, "log"),
        doc="NAV_ACC_RAD, PX4's acceptance radius: path_mode mission, every path but a circle (the Navigator switches "
        "a leg within max(NAV_ACC_RAD, NPFG's switch distance NPFG_SW_DST_MLT e_b) of its item, "
        "Navigator::get_acceptance_radius); null: PX4's default 10 m")


class _AutopilotSpec(LawSpec):
    joins_at_s0: ClassVar[bool] = False  # a loiter, a mission and NPFG join the path at its closest point
    tuning: Literal["published", "retuned"] = num(
        "retuned", doc="published: the autopilot's parameter defaults; retuned: the airframe's own figures and the "
        "guidance period chosen on the calm R = 40 m circle (docs/laws.md)")

    @property
    def flies(self) -> str:
        """How the autopilot is handed the path: "mission" (its AUTO mode's loiters and waypoint missions)."""
        return "mission"

    @property
    def label(self) -> str:
        return f"{self.law}, {self.tuning}, {self.flies}"


class L1TecsSpec(_AutopilotSpec):
    """controller.law: l1_tecs, ArduPlane in AUTO: L1 guidance on loiters and waypoint missions, and AP_TECS."""

    law: Literal["l1_tecs"] = "l1_tecs"
    gains: L1TecsGainsSpec = Field(default_factory=L1TecsGainsSpec)

    def gain_values(self, scenario, airframe, airspeed_ref_mps: float) -> dict[str, float]:
        return {**_values(self.gains, {"l1_": l1_params(scenario), "tecs_": tecs_params(scenario, airframe,
                                                                                         airspeed_ref_mps)}),
                "wp_radius_m": wp_radius_m(scenario), "navl1_lim_bank_deg": navl1_lim_bank_deg(scenario)}


class NpfgTecsSpec(_AutopilotSpec):
    """controller.law: npfg_tecs, PX4: NPFG guidance on a mission's loiters and legs (path_mode mission) or on the
    exact path (offboard), and PX4's TECS, with PX4's setpoint slews."""

    law: Literal["npfg_tecs"] = "npfg_tecs"
    gains: NpfgTecsGainsSpec = Field(default_factory=NpfgTecsGainsSpec)
    path_mode: Literal["mission", "offboard"] = num(
        "mission", doc="mission: PX4's mission mode (a circle a loiter, navigateLoiter; any other path a waypoint "
        "mission of legs <= 1.5 NPFG look-ahead distances flown with navigateWaypoints, switched at the acceptance "
        "radius: fwjsb/control/px4_mission.py); offboard: PX4's offboard path following (navigatePathTangent), NPFG "
        "on the path's own closest point, tangent and curvature, every path")

    @property
    def flies(self) -> str:
        return self.path_mode

    def gain_values(self, scenario, airframe, airspeed_ref_mps: float) -> dict[str, float]:
        return {**_values(self.gains, {"npfg_": npfg_params(scenario, airframe, airspeed_ref_mps),
                                       "tecs_": px4_tecs_params(scenario, airframe, airspeed_ref_mps)}),
                "nav_acc_rad_m": nav_acc_rad_m(scenario)}


def _values(gains: Section, params: dict) -> dict[str, float]:
    """The parameters' values by the gains' names (the inverse of _overrides: prefix + field name)."""
    found = {}
    for key in type(gains).model_fields:
        for prefix, p in params.items():
            if key.startswith(prefix) and hasattr(p, key[len(prefix):]):
                found[key] = float(getattr(p, key[len(prefix):]))
    return found


def _overrides(gains: Section, prefix: str) -> dict:
    """{name: value} for the gains `prefix + name` the scenario set: each gain of the block is named after the
    parameter it sets (tecs_time_const_s -> TECSParams.time_const_s)."""
    return {key[len(prefix):]: value for key in type(gains).model_fields
            if key.startswith(prefix) and (value := getattr(gains, key)) is not None}


# --------------------------------------------------------------------------------------------------
# The airframe's own figures (what the tuning guides say to measure, not to tune)
# --------------------------------------------------------------------------------------------------
def _level_alpha_rad(airframe: Airframe, v_mps: float) -> float:
    """alpha of level flight at v (bisection on C_L(alpha) q S = m g, within the linear lift range)."""
    need = airframe.mass_kg * G0 / (0.5 * RHO_SL * v_mps * v_mps * airframe.wing_area_m2)
    lo, hi = math.radians(-5.0), airframe.stall_alpha_rad
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if float(airframe.cl_static(mid)) < need else (lo, mid)
    return 0.5 * (lo + hi)


def _throttle_for_thrust(airframe: Airframe, thrust_n: float, v_mps: float) -> float:
    """The throttle whose steady thrust at v is thrust_n (bisection on the motor/propeller model)."""
    lo, hi = 0.0, 1.0
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if float(airframe.steady_thrust_n(mid, v_mps)) < thrust_n else (lo, mid)
    return 0.5 * (lo + hi)


_FIGURES: dict[tuple[str, float], dict[str, float]] = BoundedCache(256)  # (aircraft file, airspeed) -> figures


def airframe_figures(airframe: Airframe, v_mps: float) -> dict[str, float]:
    """airframe_figures_uncached, computed once per aircraft file and airspeed: validating a scenario and building its
    law both ask (~16 ms of bisections each), and a sweep asks thousands of times."""
    key = (str(airframe.xml_path), float(v_mps))
    if key not in _FIGURES:
        _FIGURES[key] = airframe_figures_uncached(airframe, v_mps)
    return dict(_FIGURES[key])


def airframe_figures_uncached(airframe: Airframe, v_mps: float) -> dict[str, float]:
    """Cruise throttle (TRIM_THROTTLE), full-throttle climb rate (TECS_CLMB_MAX) and idle sink rate (TECS_SINK_MIN) at
    v from the point-mass energy balance (T - D) v / (m g), with the drag of level flight.

    TECS_CLMB_MAX is what ArduPilot's docs define, the climb at full throttle (6.5 m/s here, a 30 deg climb: the
    motor gives 0.6 of the weight). It also scales TECS's throttle gain (the throttle range per energy rate), so
    capping it at what TECS's 15 deg pitch limit flies (2 m/s) was tried: the throttle loop gain then rose 2.3x and
    oscillated on the R = 20 m circle (airspeed RMS 0.06 -> 0.55 m/s, bank limit 0 -> 24 % of the time). With the
    full figure a large altitude step overshoots the airspeed instead (100 -> 130 m: +2.7 m/s), as ArduPlane would
    on this airframe unless its pitch limit is raised (docs/laws.md)."""
    alpha = _level_alpha_rad(airframe, v_mps)
    _, drag = airframe.lift_drag_n(alpha, v_mps)
    weight = airframe.mass_kg * G0
    climb = (float(airframe.steady_thrust_n(1.0, v_mps)) - drag) * v_mps / weight
    sink = (drag - float(airframe.steady_thrust_n(0.0, v_mps))) * v_mps / weight
    return {"throttle_cruise": _throttle_for_thrust(airframe, drag, v_mps), "climb_max_mps": climb,
            "sink_min_mps": sink}


def roll_time_constant_s(designed_for_s: float | None = None, attitude: str | None = None) -> float:
    """NPFG_ROLL_TC for this airframe: the roll loop's first-order time constant (fwjsb/inner/attitude.py). With
    fwjsb's loops the bank loop's equivalent 2 zeta / w (fwjsb/inner/design.py: w = 7.98 rad/s, zeta = 1.26: 0.316 s;
    or the time constant the scenario's controller.roll_time_constant_s designs it for); its slow pole alone
    (0.254 s) is optimistic: a flown small bank step fits 0.30-0.35 s. With an autopilot's attitude controllers
    (controller.attitude) their angle loop's constant, RLL2SRV_TCONST or FW_R_TC (a flown 20 deg step: docs/laws.md)."""
    from fwjsb.inner.attitude import roll_time_constant_s as loop_time_constant_s

    return loop_time_constant_s(attitude, designed_for_s)


def _retuned_airspeeds(airframe: Airframe, v_ref: float) -> tuple[float, float, float]:
    """(min, cruise, max) airspeed of the retuned autopilots. The minimum is 1.2 V_stall (underspeed protection acts
    a little below it, still above the stall); a reference below it is flown at it, as both autopilots clamp their
    airspeed setpoint."""
    v_min = 1.2 * airframe.stall_speed_mps()
    return v_min, max(v_ref, v_min + 0.5), max(22.0, 1.6 * v_ref, v_min + 1.0)


def tecs_params(sc, airframe: Airframe, v_ref: float) -> TECSParams:
    """ArduPilot's TECS for l1_tecs."""
    lim = sc.limits
    p = TECSParams(throttle_min=lim.throttle_min, throttle_max=lim.throttle_max)
    if sc.controller.tuning == "retuned":
        v_min, v_cruise, v_max = _retuned_airspeeds(airframe, v_ref)
        fig = airframe_figures(airframe, v_cruise)  # at the airspeed flown (a reference below the minimum is not)
        p = replace(p, throttle_cruise=fig["throttle_cruise"], climb_max_mps=fig["climb_max_mps"],
                    sink_min_mps=fig["sink_min_mps"], airspeed_min_mps=v_min, airspeed_cruise_mps=v_cruise,
                    airspeed_max_mps=v_max)
    return replace(p, **_overrides(sc.controller.gains, "tecs_"))


def px4_tecs_params(sc, airframe: Airframe, v_ref: float) -> PX4TECSParams:
    """PX4's TECS for npfg_tecs: published, PX4's defaults (FW_THR_TRIM 0.6 clamped into the scenario's throttle
    limits, as PerformanceModel::getTrimThrottle clamps it; airspeeds 10 / 15 / 20 m/s); retuned, the same airframe
    figures as ArduPilot's retuned TECS (trim throttle, full-throttle climb, idle sink, airspeed limits)."""
    lim = sc.limits
    p = PX4TECSParams(throttle_min=lim.throttle_min, throttle_max=lim.throttle_max,
                      throttle_trim=min(max(PX4TECSParams.throttle_trim, lim.throttle_min), lim.throttle_max))
    if sc.controller.tuning == "retuned":
        v_min, v_trim, v_max = _retuned_airspeeds(airframe, v_ref)
        fig = airframe_figures(airframe, v_trim)
        p = replace(p, throttle_trim=min(max(fig["throttle_cruise"], lim.throttle_min), lim.throttle_max),
                    climb_max_mps=fig["climb_max_mps"],
                    sink_min_mps=fig["sink_min_mps"], airspeed_min_mps=v_min, airspeed_trim_mps=v_trim,
                    airspeed_max_mps=v_max)
    return replace(p, **_overrides(sc.controller.gains, "tecs_"))


# --------------------------------------------------------------------------------------------------
# The laws
# --------------------------------------------------------------------------------------------------
CLOSEST_POINT_RECHECK_STEPS = 20


def air_velocity_ne(st: ReducedState) -> tuple[float, float]:
    """The horizontal air velocity (north, east): the body-axis air velocity V (cos a cos b, sin b, sin a cos b)
    rotated by the attitude (phi, theta, psi). Along the nose heading instead, a bank makes a false wind of
    V alpha sin(phi) (0.6 m/s on the R = 40 m circle), which turned NPFG's bank command over every step when the
    airplane pointed away from its bearing."""
    v, a, b = st.v_mps, st.alpha_rad, st.beta_rad
    u, vb, w = v * math.cos(a) * math.cos(b), v * math.sin(b), v * math.sin(a) * math.cos(b)
    cph, sph, cth, sth = math.cos(st.phi_rad), math.sin(st.phi_rad), math.cos(st.theta_rad), math.sin(st.theta_rad)
    cps, sps = math.cos(st.psi_rad), math.sin(st.psi_rad)
    north = cth * cps * u + (sph * sth * cps - cph * sps) * vb + (cph * sth * cps + sph * sps) * w
    east = cth * sps * u + (sph * sth * sps + cph * cps) * vb + (cph * sth * sps - sph * cps) * w
    return north, east


_ARDUPILOT_TECS_COLUMNS = [
    ("height_demand_m", float), ("climb_rate_demand_mps", float), ("airspeed_demand_mps", float),
    ("ste_error_j_per_kg", float), ("seb_rate_demand_w_per_kg", float), ("throttle_demand", float),
    ("throttle_integrator", float), ("pitch_integrator_rad", float), ("underspeed", float)]
L1TecsDiagnostics = NamedTuple("L1TecsDiagnostics", [  # noqa: UP014 - the TECS fields are a shared list
    ("closest_s_m", float), ("track_error_m", float), ("lateral_accel_cmd_mps2", float), ("l1_nu_rad", float),
    ("l1_distance_m", float), ("l1_integrator_rad", float), ("l1_mode", float), ("waypoint_index", float),
    ("loiter_radius_m", float), *_ARDUPILOT_TECS_COLUMNS])
NpfgTecsDiagnostics = NamedTuple("NpfgTecsDiagnostics", [  # noqa: UP014
    ("closest_s_m", float), ("track_error_m", float), ("lateral_accel_cmd_mps2", float), ("bank_demand_rad", float),
    ("bearing_rad", float), ("track_error_bound_m", float), ("lookahead_angle_rad", float), ("feasibility", float),
    ("npfg_period_s", float), ("airspeed_setpoint_mps", float), ("altitude_reference_m", float),
    ("height_rate_setpoint_mps", float), ("ste_rate_setpoint_w_per_kg", float), ("ste_rate_estimate_w_per_kg", float),
    ("seb_rate_setpoint_w_per_kg", float), ("seb_rate_estimate_w_per_kg", float), ("throttle_demand", float),
    ("throttle_integrator", float), ("pitch_integrator_rad", float), ("underspeed_ratio", float),
    # the mission (NaN on a loiter and in offboard mode): the current item, the acceptance radius, navigateWaypoints'
    # case (px4_mission.NAV_LINE, NAV_TO_START, NAV_TO_END, NAV_LOITER after the last item)
    ("waypoint_index", float), ("acceptance_radius_m", float), ("px4_nav", float)])


class _Demands(NamedTuple):
    """What an autopilot's navigation step decides, held until its next step."""

    bank_rad: float
    pitch_rad: float
    throttle: float
    climb_rate_demand_mps: float
    diagnostics: tuple  # the law's own diagnostics after closest_s_m and track_error_m


class _AutopilotLaw:
    """Guidance -> bank; TECS -> throttle and pitch, every `every` guidance steps. Subclasses give `_navigate`."""

    diagnostics: type

    def __init__(self, setup: LawSetup, period_s: float | None):
        sc = setup.scenario
        self.airframe = setup.airframe
        self.path = setup.path
        self.v_ref = setup.airspeed_ref_mps
        self.references = sc.references
        self.bank_limit_rad = math.radians(sc.limits.bank_deg)
        # the autopilot's own rate, in whole guidance steps (at least one): 10 Hz is 4 steps at 40 Hz
        self.every = 1 if period_s is None else max(1, round(period_s / setup.dt_s))
        self.period_s = self.every * setup.dt_s
        self.s = 0.0
        self.h0_m = sc.initial.altitude_m
        self.steps = 0
        self._held: _Demands | None = None

    def reset(self, st: ReducedState) -> None:
        # the autopilots join the path at its closest point, as a loiter, a mission started there and NPFG do;
        # initial.s0_m is the paper's law's particle start and is not theirs (docs/laws.md)
        self.s = self.path.closest_s(st.x_m, st.y_m)
        self.h0_m = st.h_m
        self.steps = 0
        self._held = None

    def _start_throttle(self, st: ReducedState, lo: float, hi: float) -> float:
        """The throttle the airplane flies with now (the one whose steady thrust is the measured one): TECS starts
        from it."""
        return min(max(_throttle_for_thrust(self.airframe, st.thrust_n, st.v_mps), lo), hi)

    def _closest_s(self, st: ReducedState) -> float:
        """Follow the closest point from the last one (cheap); twice a second at 40 Hz also search the path around
        it, in case the followed point is a local minimum that is no longer the closest (a hairpin)."""
        s = self.path.follow_s(st.x_m, st.y_m, self.s)
        if self.steps % CLOSEST_POINT_RECHECK_STEPS == 0:
            searched = self.path.closest_s(st.x_m, st.y_m, s_hint=s)
            if abs(self.path.frenet(searched, st.x_m, st.y_m)[1]) < abs(self.path.frenet(s, st.x_m, st.y_m)[1]) - 0.5:
                s = searched
        return s

    @staticmethod
    def _ground_velocity(st: ReducedState) -> tuple[float, float]:
        return st.ground_speed_mps * math.cos(st.course_rad), st.ground_speed_mps * math.sin(st.course_rad)

    def _height_demand(self, st: ReducedState) -> tuple[float, float]:
        """(height demand, climb rate): gamma is the inertial flight-path angle."""
        h_dem = altitude_demand_m(self.references, self.h0_m, self.v_ref, st.t_s)
        return h_dem, st.ground_speed_mps * math.tan(st.gamma_rad)

    def _every_step(self, st: ReducedState) -> None:
        """What the autopilot runs faster than its navigation, at every guidance step (nothing by default)."""

    def step(self, st: ReducedState) -> LawOutput:
        self.s = s = self._closest_s(st)
        track_error = self.path.frenet(s, st.x_m, st.y_m)[1]
        self._every_step(st)
        if self.steps % self.every == 0:
            self._held = self._navigate(st, s)
        self.steps += 1
        bank, pitch, throttle, climb_rate_demand, lateral = self._held
        # the pitch-rate a level turn needs, as ArduPlane's AP_PitchController::_get_coordination_rate_offset adds
        # (PX4's pitch controller does the same): g / V tan(phi) sin(phi) cos(theta), at the attitude loops' rate
        q_turn = G0 / max(st.v_mps, 1.0) * math.tan(st.phi_rad) * math.sin(st.phi_rad) * math.cos(st.theta_rad)
        command = Command._make((NAN, pitch, NAN, NAN, q_turn, None, throttle, bank))
        gamma_ref = math.asin(max(-1.0, min(1.0, climb_rate_demand / max(st.v_mps, 1.0))))
        diagnostics = self.diagnostics._make((s, track_error, *lateral))
        return LawOutput._make((command, gamma_ref, track_error, s, diagnostics))

    def flight_columns(self, frame) -> dict:
        return {}

    def flight_metrics(self, frame, common: dict) -> dict:
        return {}


class L1TecsLaw(_AutopilotLaw):
    """ArduPlane in AUTO (module docstring): a loiter or a waypoint mission flown with L1, and AP_TECS, at 10 Hz."""

    diagnostics = L1TecsDiagnostics

    def __init__(self, setup: LawSetup, l1: L1Params, tecs: TECSParams, wp_radius_m: float,
                 loiter_bank_limit_deg: float):
        super().__init__(setup, ARDUPLANE_NAV_PERIOD_S)
        self.l1_params = l1
        self.l1 = L1Guidance(l1, self.period_s)
        # AP_TECS::update_50hz (the speed filter) at every guidance step, update_pitch_throttle at 10 Hz
        self.tecs = TECS(tecs, self.period_s, speed_dt_s=setup.dt_s)
        self.wp_radius_m = wp_radius_m
        self.loiter_bank_limit_deg = loiter_bank_limit_deg  # NAVL1_LIM_BANK
        self.mission: ArduPlaneMission | None = None

    def reset(self, st: ReducedState) -> None:
        super().reset(st)
        self.l1.reset()
        p = self.tecs.params
        self.tecs.reset(st.h_m, st.v_mps, st.theta_rad, self._start_throttle(st, p.throttle_min, p.throttle_max))
        if not isinstance(self.path, Circle):
            self.mission = self._plan_mission(st)

    def _plan_mission(self, st: ReducedState) -> ArduPlaneMission:
        """The waypoints a user would upload for this path (mission_waypoints: legs of <= 1.5 L1 at the reference
        airspeed, a line as its ends), from the closest point on; the flight starts on the first leg."""
        points = mission_waypoints(self.path, l1_distance_m(self.l1_params, self.v_ref), s_start_m=self.s)
        mission = ArduPlaneMission(points, self.l1_params, self.wp_radius_m, loop=self.path.closed,
                                   eas2tas=eas2tas(st.h_m))
        mission.start_on_leg(1)
        return mission

    def _every_step(self, st: ReducedState) -> None:
        # AP_TECS::update_50hz -> _update_speed: the speed rate from the accelerometer, specific force x - g sin(theta)
        self.tecs.update_50hz(st.v_mps, st.accel_x_mps2 - G0 * math.sin(st.theta_rad))

    def _navigate(self, st: ReducedState, s: float) -> _Demands:
        pos, vg = (st.x_m, st.y_m), self._ground_velocity(st)
        path = self.path
        if isinstance(path, Circle):  # AP_L1_Control::update_loiter, at the radius loiter_radius makes of R
            k = eas2tas(st.h_m)
            # AP_L1_Control::loiter_radius: NAVL1_LIM_BANK and TECS's target airspeed (AP_TECS::get_target_airspeed)
            radius = loiter_radius_m(path.radius_m, k, self.tecs.target_airspeed_mps(k), self.loiter_bank_limit_deg)
            out = self.l1.loiter(pos, vg, (path.centre_x_m, path.centre_y_m), radius, path.clockwise,
                                 heading_rad=st.psi_rad)
            target = NAN
        else:  # Plane::verify_nav_wp: update_waypoint on the current leg, then the switch check
            leg = self.mission.update(pos, vg)
            out = self.l1.waypoint(pos, vg, leg.a_ne, leg.b_ne, heading_rad=st.psi_rad)
            radius, target = NAN, float(leg.target_index)
        bank = l1_bank(out.lateral_accel_mps2, st.theta_rad, self.bank_limit_rad)

        h_dem, climb_rate = self._height_demand(st)
        t = self.tecs.update(st.h_m, climb_rate, st.v_mps, h_dem, self.v_ref, st.phi_rad)
        lateral = (out.lateral_accel_mps2, out.nu_rad, out.l1_distance_m, out.integrator_rad, float(out.mode),
                   target, radius, t.height_demand_m, t.climb_rate_demand_mps, t.airspeed_demand_mps,
                   t.ste_error_j_per_kg, t.seb_rate_demand_w_per_kg, t.throttle, t.throttle_integrator,
                   t.pitch_integrator, float(t.underspeed))
        return _Demands(bank, t.pitch_rad, t.throttle, t.climb_rate_demand_mps, lateral)


class NpfgTecsLaw(_AutopilotLaw):
    """PX4 (module docstring): NPFG in mission or offboard mode, PX4's TECS and the setpoint slews, every guidance
    step."""

    diagnostics = NpfgTecsDiagnostics

    def __init__(self, setup: LawSetup, npfg: NPFGParams, tecs: PX4TECSParams, path_mode: str = "mission",
                 nav_acc_rad_m: float = NAV_ACC_RAD_DEFAULT_M):
        super().__init__(setup, None)
        self.npfg = NPFG(npfg)
        self.tecs = PX4TECS(tecs, self.period_s)
        self.roll_slew = PX4SlewRate(math.radians(PX4_ROLL_SLEW_DEG_S))
        self.airspeed_setpoint = PX4AirspeedSetpoint(tecs)
        self.path_mode = path_mode
        self.nav_acc_rad_m = nav_acc_rad_m  # NAV_ACC_RAD
        self.mission: PX4Mission | None = None
        self.switch_distance_m = NAN  # NPFG's switchDistance(500) after the last step: what navigateWaypoints reads

    def reset(self, st: ReducedState) -> None:
        super().reset(st)
        p = self.tecs.params
        climb_rate = st.ground_speed_mps * math.tan(st.gamma_rad)
        self.tecs.reset(st.h_m, climb_rate, st.v_mps, st.theta_rad,
                        self._start_throttle(st, p.throttle_min, p.throttle_max), st.phi_rad)
        self.roll_slew.set(st.phi_rad)
        self.airspeed_setpoint.reset(st.v_mps)
        self.mission = None
        if self.path_mode == "mission" and not isinstance(self.path, Circle):
            self.mission = self._plan_mission()
            # before the first step there is no published bound: NPFG's at the nominal period
            prm = self.npfg.params
            bound = track_error_bound_m(st.ground_speed_mps, time_constant_s(prm.period_s, prm.damping))
            self.switch_distance_m = self.npfg.switch_distance_m(SWITCH_DISTANCE_CAP_M, bound)

    def _plan_mission(self) -> PX4Mission:
        """The items a user would upload (mission_waypoints with NPFG's look-ahead at the reference airspeed, a line
        as its ends), from the closest point on; the flight starts on the first leg (px4_mission.py)."""
        points = mission_waypoints(self.path, npfg_lookahead_m(self.npfg.params, self.v_ref), s_start_m=self.s)
        return PX4Mission(points, self.nav_acc_rad_m, loop=self.path.closed)

    def _setpoint(self, s: float, pos, vg):
        """(point, unit tangent, curvature) for NPFG: the path's own at the closest point (offboard, and a circle,
        which is navigateLoiter's formula), or the mission's leg as navigateWaypoints makes it."""
        if self.mission is None:
            x, y, psi_f, curvature = self.path.geometry(s)
            return (x, y), (math.cos(psi_f), math.sin(psi_f)), curvature, NAN
        if self.mission.complete:  # the Navigator's loiter at the last item
            centre, radius, clockwise = self.mission.loiter()
            sp = navigate_loiter(centre, radius, clockwise, pos, vg)
        else:
            a, b = self.mission.leg()
            sp = navigate_waypoints(a, b, pos, self.switch_distance_m)
        return sp.point_ne, sp.unit_tangent_ne, sp.curvature_per_m, float(sp.nav)

    def _navigate(self, st: ReducedState, s: float) -> _Demands:
        pos, vg = (st.x_m, st.y_m), self._ground_velocity(st)
        # the horizontal wind, as an autopilot's EKF estimates it: ground velocity minus air velocity
        va = air_velocity_ne(st)
        wind = (vg[0] - va[0], vg[1] - va[1])
        point, tangent, curvature, nav = self._setpoint(s, pos, vg)
        out = self.npfg.guide(pos, vg, wind, self.v_ref, point, tangent, curvature)
        target, acceptance = NAN, NAN
        if self.mission is not None:
            # FixedwingPositionControl publishes switchDistance(500); the Navigator then checks the current item
            self.switch_distance_m = self.npfg.switch_distance_m(SWITCH_DISTANCE_CAP_M, out.track_error_bound_m)
            step = self.mission.update(pos, self.switch_distance_m)
            target, acceptance = float(step.target_index), step.acceptance_m
        bank_demand = npfg_bank(out.lateral_accel_mps2, self.bank_limit_rad)
        bank = self.roll_slew.update(bank_demand, self.period_s)
        # adapt_airspeed_setpoint: NPFG's setpoint (raised where the minimum ground speed needs it), clamped, slewed
        airspeed_sp = self.airspeed_setpoint.update(out.airspeed_ref_mps, self.period_s)

        h_dem, climb_rate = self._height_demand(st)
        # tecs_update_pitch_throttle: airspeed rate 0 (PX4's 'HOTFIX'), the load factor of the roll setpoint
        t = self.tecs.update(st.h_m, climb_rate, st.v_mps, h_dem, airspeed_sp, bank, 0.0)
        lateral = (out.lateral_accel_mps2, bank_demand, out.bearing_rad, out.track_error_bound_m,
                   out.lookahead_angle_rad, out.feasibility, out.period_s, airspeed_sp, t.altitude_reference_m,
                   t.height_rate_setpoint_mps, t.ste_rate_setpoint, t.ste_rate_estimate, t.seb_rate_setpoint,
                   t.seb_rate_estimate, t.throttle, t.throttle_integrator, t.pitch_integrator_rad,
                   t.underspeed_ratio, target, acceptance, nav)
        return _Demands(bank, t.pitch_rad, t.throttle, t.height_rate_setpoint_mps, lateral)


def l1_params(sc) -> L1Params:
    p = L1Params() if sc.controller.tuning == "published" else replace(L1Params(), period_s=RETUNED_L1_PERIOD_S)
    return replace(p, **_overrides(sc.controller.gains, "l1_"))


def npfg_params(sc, airframe: Airframe, v_ref: float) -> NPFGParams:
    p = NPFGParams()
    if sc.controller.tuning == "retuned":
        p = replace(p, period_s=RETUNED_NPFG_PERIOD_S,
                    roll_time_constant_s=roll_time_constant_s(sc.controller.roll_time_constant_s,
                                                              sc.controller.attitude),
                    airspeed_max_mps=_retuned_airspeeds(airframe, v_ref)[2])
    return replace(p, **_overrides(sc.controller.gains, "npfg_"))


def wp_radius_m(sc) -> float:
    """WP_RADIUS: the scenario's gain, else ArduPlane's default (both tunings)."""
    value = sc.controller.gains.wp_radius_m
    return WP_RADIUS_DEFAULT_M if value is None else value


def navl1_lim_bank_deg(sc) -> float:
    """NAVL1_LIM_BANK: the scenario's gain; else published ArduPlane's default 0 (AP_L1_Control.cpp var_info: the
    loiter radius scaled by EAS2TAS^2), retuned the airframe's bank limit, limits.bank_deg (what a user who wants
    the commanded circle sets: AP_L1_Control::loiter_radius then flies R wherever that bank can)."""
    value = sc.controller.gains.navl1_lim_bank_deg
    if value is not None:
        return value
    return NAVL1_LIM_BANK_DEFAULT_DEG if sc.controller.tuning == "published" else sc.limits.bank_deg


def nav_acc_rad_m(sc) -> float:
    """NAV_ACC_RAD: the scenario's gain, else PX4's default (both tunings). Read by missions only
    (Navigator::get_acceptance_radius: path_mode mission, every path but a circle)."""
    value = sc.controller.gains.nav_acc_rad_m
    return NAV_ACC_RAD_DEFAULT_M if value is None else value


def build_l1_tecs(setup: LawSetup) -> L1TecsLaw:
    sc = setup.scenario
    return L1TecsLaw(setup, l1_params(sc), tecs_params(sc, setup.airframe, setup.airspeed_ref_mps), wp_radius_m(sc),
                     navl1_lim_bank_deg(sc))


def build_npfg_tecs(setup: LawSetup) -> NpfgTecsLaw:
    sc = setup.scenario
    return NpfgTecsLaw(setup, npfg_params(sc, setup.airframe, setup.airspeed_ref_mps),
                       px4_tecs_params(sc, setup.airframe, setup.airspeed_ref_mps), sc.controller.path_mode,
                       nav_acc_rad_m(sc))


def check(sc) -> None:
    """The parameters as the flight will build them (TECSParams, PX4TECSParams, L1Params and NPFGParams check their
    ranges)."""
    from fwjsb.airframe.model import load_airframe
    from fwjsb.control.px4_tecs import DT_MAX_S, DT_MIN_S
    from fwjsb.control.references import design_airspeed_mps
    from fwjsb.core.errors import InputError

    if sc.controller.law == "npfg_tecs":  # PX4's TECS refuses intervals outside DT_MIN .. DT_MAX (TECS.hpp)
        hz = sc.guidance_rate_hz
        if not 1.0 / DT_MAX_S <= hz <= 1.0 / DT_MIN_S:
            key = "controller.guidance_rate_hz" if sc.controller.guidance_rate_hz is not None else "rate_hz"
            raise InputError(key, f"npfg_tecs runs PX4's TECS, which takes {1.0 / DT_MAX_S:g}-{1.0 / DT_MIN_S:g} Hz; "
                             f"the guidance rate would be {hz:g} Hz")
    try:
        airframe = load_airframe(str(sc.airframe_xml()))
        v_ref = design_airspeed_mps(sc, airframe)
        if sc.controller.law == "l1_tecs":
            tecs_params(sc, airframe, v_ref)
            l1_params(sc)
        else:
            px4_tecs_params(sc, airframe, v_ref)
            npfg_params(sc, airframe, v_ref)
    except ValueError as e:
        text = str(e)
        trim = "tecs_throttle_cruise" if sc.controller.law == "l1_tecs" else "tecs_throttle_trim"
        if text.startswith("throttle_trim") or text.startswith("throttle_cruise"):
            key = f"controller.gains.{trim}" if getattr(sc.controller.gains, trim) is not None else "limits"
        else:
            key = "limits" if text.startswith("throttle") else "controller.gains"
        raise InputError(key, text) from None
