"""PX4's Nonlinear Path Following Guidance (NPFG): from path geometry and wind to lateral acceleration.

Written from PX4-Autopilot src/lib/npfg/npfg.cpp (NPFG::evaluate and the helpers it calls) and its 2025
split into src/lib/npfg/DirectionalGuidance.cpp (bearing, period adaptation, feed-forward),
CourseToAirspeedRefMapper.cpp (wind triangle, minimum ground speed) and AirspeedDirectionController.cpp
(feedback on the air-velocity direction). Defaults are the published parameters of
src/modules/fw_path_navigation/fw_path_navigation_params.c (newer: fw_mode_manager_params.yaml,
fw_lat_long_params.yaml). Theory: Stastny & Siegwart, IROS 2019, and Stastny's PhD thesis (ETH 2020).
The code is ours; each piece names the PX4 function it follows.

Frames: local (north, east) in m and m/s; angles from north, clockwise. Positive lateral acceleration and
curvature are to the right (clockwise seen from above). With the unit tangent t = (tn, te), the right-hand
normal is n = (-te, tn) and the signed track error e = (p - closest) . n is positive right of the path.
Wind is the velocity of the air over the ground (where it blows to): air velocity = ground velocity - wind.

The caller finds the closest point, the unit tangent and the curvature there (fwjsb.core.paths gives all
three: point(s), (cos psi_f, sin psi_f), Cc(s)). PX4's own wrappers reduce to the same input:
- line A -> B (navigateWaypoints): closest = the projection of p on the line, t = (B - A) / |B - A|,
  curvature 0;
- circle of centre c, radius R, direction d = +1 clockwise / -1 counter-clockwise (navigateLoiter):
  r = (p - c) / |p - c|, closest = c + R r, t = d (-r_e, r_n), curvature d / R, so e = -d (|p - c| - R).

`NPFG` is stateless: PX4's npfg.cpp computed the track-error bound with the previous step's time constant;
DirectionalGuidance.cpp (followed here) adapts the period first and uses it in the same step. The version
followed is the 2025 split throughout: the feedback's p-gain comes from the nominal NPFG_PERIOD
(AirspeedDirectionController's, set by FwLateralLongitudinalControl), where npfg.cpp took it from the adapted
period; the two differ only while the period is adapted (the roll-time-constant lower bound above NPFG_PERIOD).

Elsewhere: the mission's leg and loiter wrappers (navigateWaypoints with its "fly to A first" case, navigateLoiter)
are fwjsb/control/px4_mission.py. Left out: roll slew-rate limiting
(FW_PN_R_SLEW_MAX: fwjsb/control/baselines.py applies it after NPFG, as FixedwingPositionControl does); wind-excess
regulation (NPFG_WIND_REG: the branch of NPFG::refAirVelocity that raises the airspeed to hold the bearing when only
airspeed_max can; newer PX4 dropped it), so an infeasible bearing at the reference airspeed goes straight to the
mitigation law; EAS/TAS conversions (all speeds here are true).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import NamedTuple

G0_MPS2 = 9.80665  # CONSTANTS_ONE_G
EPSILON = 1.0e-6  # npfg.hpp / DirectionalGuidance.hpp NPFG_EPSILON: "small number bigger than machine epsilon"

Vec2 = tuple[float, float]


@dataclass(frozen=True)
class NPFGParams:
    """PX4 published defaults, each with its parameter name (or the constant that fixes it in the source)."""

    period_s: float = 10.0  # NPFG_PERIOD
    damping: float = 0.7  # NPFG_DAMPING (npfg.hpp's member default 0.7071 is overridden by the parameter)
    roll_time_constant_s: float = 0.5  # NPFG_ROLL_TC; the caller sets it from the airframe; 0 disables bounding
    period_safety_factor: float = 1.5  # NPFG_PERIOD_SF
    en_period_lb: bool = True  # NPFG_LB_PERIOD
    en_period_ub: bool = True  # NPFG_UB_PERIOD (only acts when the lower bound is on)
    en_track_keeping: bool = False  # NPFG_TRACK_KEEP (npfg.hpp member default; the older .c param said 1)
    en_min_ground_speed: bool = True  # NPFG_EN_MIN_GSP
    min_ground_speed_mps: float = 5.0  # FW_GND_SPD_MIN
    track_keeping_gsp_max_mps: float = 5.0  # NPFG_GSP_MAX_TK
    airspeed_max_mps: float = 20.0  # FW_AIRSPD_MAX; the caller sets it from the airframe
    switch_distance_multiplier: float = 0.32  # NPFG_SW_DST_MLT
    airspeed_buffer_mps: float = 1.5  # npfg.hpp AIRSPEED_BUFFER: width of the feasibility transition
    min_radius_m: float = 0.5  # npfg.hpp MIN_RADIUS: smallest effective radius in the feed-forward
    nte_fraction: float = 0.5  # npfg.hpp NTE_FRACTION: normalized track error of full track-keeping speed

    def __post_init__(self):
        # the ranges PX4's setters clamp to (setPeriod, setDamping, setPeriodSafetyFactor, ...): here a wrong
        # value is the user's mistake and says so
        positive = ("period_s", "airspeed_max_mps", "switch_distance_multiplier", "airspeed_buffer_mps",
                    "min_radius_m", "nte_fraction")
        for f in fields(self):
            value = getattr(self, f.name)
            if f.type in (bool, "bool"):
                continue
            if not isinstance(value, float | int) or not math.isfinite(value):
                raise ValueError(f"{f.name}: must be a finite number, got {value!r}")
            if f.name in positive and value <= 0:
                raise ValueError(f"{f.name}: must be > 0, got {value}")
            if value < 0:
                raise ValueError(f"{f.name}: must be >= 0, got {value}")
        if not 0 < self.damping <= 1:
            raise ValueError(f"damping: must be in (0, 1], got {self.damping}")
        if self.period_safety_factor < 1:
            raise ValueError(f"period_safety_factor: must be >= 1, got {self.period_safety_factor}")


class NPFGOutput(NamedTuple):
    """One guidance step."""

    lateral_accel_mps2: float  # positive right; feedback + feasibility- and proximity-weighted feed-forward
    bearing_rad: float  # commanded ground-track bearing (clockwise from north)
    airspeed_ref_heading_rad: float  # heading of the air-velocity reference
    track_error_m: float  # signed, positive right of the path
    track_error_bound_m: float
    lookahead_angle_rad: float  # from the track-error direction (0) to the tangent (pi/2)
    feasibility: float  # 0..1, of the bearing in the wind (PX4 getBearingFeas)
    period_s: float  # after the lower/upper bounds
    time_const_s: float
    p_gain: float  # rad/s
    airspeed_ref_mps: float  # the nominal airspeed unless the minimum-ground-speed logic raised it
    lateral_accel_ff_mps2: float  # the weighted curvature feed-forward part of lateral_accel_mps2
    feasibility_on_track: float  # 0..1, of the path tangent at the closest point; weights the feed-forward too


# --------------------------------------------------------------------------------------------------
# 2-D vectors as (north, east) tuples
# --------------------------------------------------------------------------------------------------
def _dot(a: Vec2, b: Vec2) -> float:
    return a[0] * b[0] + a[1] * b[1]


def _cross(a: Vec2, b: Vec2) -> float:
    """> 0 when b is clockwise (to the right) of a: matrix::Vector2f::cross / npfg cross2D."""
    return a[0] * b[1] - a[1] * b[0]


def _norm(a: Vec2) -> float:
    return math.hypot(a[0], a[1])


# --------------------------------------------------------------------------------------------------
# The stages, each a pure function
# --------------------------------------------------------------------------------------------------
# npfg.cpp NPFG::pGain: the gain that gives the linearised track-error dynamics this period and damping
def p_gain(period_s: float, damping: float) -> float:
    return 4.0 * math.pi * damping / period_s


# npfg.cpp NPFG::timeConst / DirectionalGuidance::timeConst
def time_constant_s(period_s: float, damping: float) -> float:
    return period_s * damping


# DirectionalGuidance::trackErrorBound: e_b = Vg T; below 1 m/s a parabola that meets it at 1 m/s and
# stays positive at Vg = 0, so the normalized error never divides by zero
def track_error_bound_m(ground_speed_mps: float, time_const_s: float) -> float:
    if ground_speed_mps > 1.0:
        return ground_speed_mps * time_const_s
    return 0.5 * time_const_s * (ground_speed_mps * ground_speed_mps + 1.0)


# DirectionalGuidance::normalizedTrackError
def normalized_track_error(track_error_m: float, bound_m: float) -> float:
    return min(max(abs(track_error_m) / bound_m, 0.0), 1.0)


# DirectionalGuidance::lookAheadAngle: quadratic in the normalized error, pi/2 on the path, 0 at the bound
def lookahead_angle_rad(normalized_error: float) -> float:
    return 0.5 * math.pi * (normalized_error - 1.0) ** 2


# DirectionalGuidance::trackProximity: 1 on the path, 0 at or beyond the bound
def track_proximity(lookahead_rad: float) -> float:
    return math.sin(lookahead_rad) ** 2


# DirectionalGuidance::bearingVec: cos(lambda) towards the path plus sin(lambda) along it; on the path
# (e = 0) the normal part has weight cos(pi/2) = 0, so its sign does not matter
def bearing_vector(unit_tangent: Vec2, lookahead_rad: float, signed_track_error_m: float) -> Vec2:
    normal = (-unit_tangent[1], unit_tangent[0])  # right of the path
    towards = -1.0 if signed_track_error_m >= 0.0 else 1.0  # right of the path -> head left
    c, s = math.cos(lookahead_rad), math.sin(lookahead_rad)
    return (c * towards * normal[0] + s * unit_tangent[0], c * towards * normal[1] + s * unit_tangent[1])


# DirectionalGuidance::bearingFeasibility: sin^2 ramp over the last airspeed_buffer of margin between the
# airspeed and the crosswind; with any headwind along the bearing the whole wind speed must be beaten
def bearing_feasibility(wind_cross_bearing: float, wind_dot_bearing: float, airspeed_mps: float,
                        wind_speed_mps: float, airspeed_buffer_mps: float) -> float:
    against = wind_speed_mps if wind_dot_bearing < 0.0 else abs(wind_cross_bearing)
    x = min(max((airspeed_mps - against) / airspeed_buffer_mps, 0.0), 1.0)
    return math.sin(0.5 * math.pi * x) ** 2


# DirectionalGuidance::windFactor: the source's approximation of how wind scales the required turn rate
def wind_factor(airspeed_mps: float, wind_speed_mps: float) -> float:
    if wind_speed_mps > airspeed_mps or airspeed_mps < EPSILON:
        return 2.0
    return 2.0 * (1.0 - math.sqrt(1.0 - min(1.0, wind_speed_mps / airspeed_mps)))


# DirectionalGuidance::periodLowerBound: marginal stability against a first-order roll lag (the caller
# applies the safety factor); pi tau / zeta straight or in calm air, blended towards 4 pi tau zeta on a
# curved path in wind as the tangent becomes feasible
def period_lower_bound_s(air_turn_rate_rad_s: float, wind_fac: float, feas_on_track: float,
                         roll_time_constant_s: float, damping: float) -> float:
    straight = math.pi * roll_time_constant_s / damping
    if air_turn_rate_rad_s * wind_fac < EPSILON or damping < 0.5:
        return straight
    curved = 4.0 * math.pi * roll_time_constant_s * damping
    return curved * feas_on_track + (1.0 - feas_on_track) * straight


# DirectionalGuidance::periodUpperBound: longest period that still keeps a curved track in wind; the
# on-track feasibility drops the bound (to inf) where the curvature cannot be followed anyway
def period_upper_bound_s(air_turn_rate_rad_s: float, wind_fac: float, feas_on_track: float,
                         damping: float) -> float:
    demand = air_turn_rate_rad_s * wind_fac * feas_on_track
    if air_turn_rate_rad_s * wind_fac > EPSILON and demand > 0.0:
        return 4.0 * math.pi * damping / demand
    return math.inf


# DirectionalGuidance::adaptPeriod: bound the user's period below (roll lag) and above (track keeping),
# ramping the curvature-dependent parts in with the track proximity found at the straight-path bound
def adapt_period_s(prm: NPFGParams, ground_speed_mps: float, airspeed_mps: float, wind_speed_mps: float,
                   track_error_m: float, curvature_per_m: float, feas_on_track: float) -> float:
    period = prm.period_s
    if not prm.en_period_lb or prm.roll_time_constant_s <= EPSILON:
        return period
    turn_rate = abs(curvature_per_m * airspeed_mps)
    wf = wind_factor(airspeed_mps, wind_speed_mps)
    tau, zeta, sf = prm.roll_time_constant_s, prm.damping, prm.period_safety_factor
    lb_straight = period_lower_bound_s(0.0, wf, feas_on_track, tau, zeta) * sf
    lb_curved = period_lower_bound_s(turn_rate, wf, feas_on_track, tau, zeta) * sf
    # the proximity cannot be known before the period is; the source takes it at the straight-path bound
    bound = track_error_bound_m(ground_speed_mps, time_constant_s(lb_straight, zeta))
    proximity = track_proximity(lookahead_angle_rad(normalized_track_error(track_error_m, bound)))
    lb = lb_curved * proximity + (1.0 - proximity) * lb_straight
    period = max(lb, period)
    if prm.en_period_ub:
        ub = period_upper_bound_s(turn_rate, wf, feas_on_track, zeta)
        if math.isfinite(ub) and period > ub:
            adapted = max(lb, ub)  # the lower bound wins where they conflict
            period = adapted * proximity + (1.0 - proximity) * period
    return period


# CourseToAirspeedRefMapper::getMinAirspeedForCurrentBearing (thesis eq. 5.18) and npfg.cpp
# NPFG::minGroundSpeed: the forward ground speed to hold along the bearing; the track-keeping part grows
# with the track error only where the bearing is infeasible
def min_ground_speed_ref_mps(prm: NPFGParams, normalized_error: float, feas_combined: float) -> float:
    track_keeping = 0.0
    if prm.en_track_keeping:
        track_keeping = ((1.0 - feas_combined) * prm.track_keeping_gsp_max_mps
                         * min(max(normalized_error / prm.nte_fraction, 0.0), 1.0))
    desired = prm.min_ground_speed_mps if prm.en_min_ground_speed else 0.0
    return max(track_keeping, desired)


# npfg.cpp NPFG::refAirVelocity (its minimum-ground-speed branch) = CourseToAirspeedRefMapper plus
# FwLateralLongitudinalControl::adapt_airspeed_setpoint: raise the airspeed between nominal and max until
# the ground speed along the bearing reaches the minimum; then solve the wind triangle at that airspeed
def airspeed_ref_mps(prm: NPFGParams, airspeed_nom_mps: float, wind_cross_bearing: float,
                     wind_dot_bearing: float, min_ground_speed_mps: float) -> float:
    if not (prm.en_min_ground_speed or prm.en_track_keeping) or min_ground_speed_mps <= wind_dot_bearing:
        return airspeed_nom_mps
    needed = math.hypot(min_ground_speed_mps - wind_dot_bearing, wind_cross_bearing)
    if needed > prm.airspeed_max_mps:
        return prm.airspeed_max_mps
    return max(needed, airspeed_nom_mps)


# CourseToAirspeedRefMapper::mapCourseSetpointToHeadingSetpoint with bearingIsFeasible,
# projectAirspOnBearing, solveWindTriangle and infeasibleAirVelRef: the air velocity of magnitude
# airspeed whose sum with the wind lies on the bearing; if none exists, the mitigation law that points
# the air velocity to minimise the run-away
def air_velocity_ref(wind_ne: Vec2, bearing: Vec2, airspeed_mps: float) -> Vec2:
    w_x_b, w_d_b, w = _cross(wind_ne, bearing), _dot(wind_ne, bearing), _norm(wind_ne)
    if abs(w_x_b) < airspeed_mps and (w_d_b > 0.0 or w < airspeed_mps):
        along = math.sqrt(max(airspeed_mps * airspeed_mps - w_x_b * w_x_b, 0.0))
        # along the bearing plus w_x_b along its right normal (-b_e, b_n): cancels the wind across it
        return (along * bearing[0] - w_x_b * bearing[1], w_x_b * bearing[0] + along * bearing[1])
    k = math.sqrt(max(w * w - airspeed_mps * airspeed_mps, 0.0))
    v = (k * bearing[0] - wind_ne[0], k * bearing[1] - wind_ne[1])
    size = _norm(v)
    if size < EPSILON:  # the source would normalise a zero vector; fall back to flying the bearing
        return (airspeed_mps * bearing[0], airspeed_mps * bearing[1])
    return (airspeed_mps * v[0] / size, airspeed_mps * v[1] / size)


# npfg.cpp NPFG::lateralAccel (AirspeedDirectionController::controlHeading): kp Va sin(heading error),
# held at +-kp Va beyond 90 deg so a reversed aircraft turns at full demand instead of easing off
def lateral_accel_feedback_mps2(air_vel_ne: Vec2, air_vel_ref_ne: Vec2, gain: float) -> float:
    airspeed = _norm(air_vel_ne)
    cross = _cross(air_vel_ne, air_vel_ref_ne)
    if _dot(air_vel_ne, air_vel_ref_ne) < 0.0:
        return gain * (-airspeed if cross < 0.0 else airspeed)
    return gain * cross / _norm(air_vel_ref_ne)


# DirectionalGuidance::lateralAccelFF: the acceleration that holds the curvature of the concentric path
# through the aircraft, kappa_p = kappa / max(1 - kappa e, |kappa| r_min), at the along-track ground
# speed, in the air-mass frame: Va (1 + w.t / sqrt(Va^2 - (w x t)^2)) kappa_p max(vg.t, 0)
def lateral_accel_ff_mps2(prm: NPFGParams, unit_tangent: Vec2, ground_vel_ne: Vec2, wind_ne: Vec2,
                          airspeed_mps: float, signed_track_error_m: float, curvature_per_m: float) -> float:
    kappa = curvature_per_m
    kappa_p = kappa / max(1.0 - kappa * signed_track_error_m, abs(kappa) * prm.min_radius_m)
    tangent_ground_speed = max(_dot(ground_vel_ne, unit_tangent), 0.0)
    w_x_t = _cross(wind_ne, unit_tangent)
    air_along = math.sqrt(max(airspeed_mps * airspeed_mps - w_x_t * w_x_t, 0.0))
    speed_ratio = 1.0 + _dot(wind_ne, unit_tangent) / max(air_along, EPSILON)
    return airspeed_mps * speed_ratio * kappa_p * tangent_ground_speed


# --------------------------------------------------------------------------------------------------
# The law
# --------------------------------------------------------------------------------------------------
class NPFG:
    """Stateless: guide() is a pure function of its inputs and the parameters."""

    def __init__(self, params: NPFGParams | None = None):
        self.params = params if params is not None else NPFGParams()

    # DirectionalGuidance::guideToPath, then the reference airspeed and heading (CourseToAirspeedRefMapper)
    # and the feedback (npfg.cpp NPFG::lateralAccel), summed as npfg.cpp NPFG::evaluate does
    def guide(self, pos_ne: Vec2, ground_vel_ne: Vec2, wind_ne: Vec2, airspeed_mps: float,
              closest_point_ne: Vec2, unit_tangent_ne: Vec2, curvature_per_m: float) -> NPFGOutput:
        """One step. `airspeed_mps` is the nominal (commanded) true airspeed, PX4's airspeed_nom_; the
        aircraft's own airspeed is |ground_vel - wind|, as in PX4."""
        prm = self.params
        size = _norm(unit_tangent_ne)
        if not size > EPSILON:
            raise ValueError(f"unit_tangent_ne: must be a nonzero vector, got {unit_tangent_ne!r}")
        t = (unit_tangent_ne[0] / size, unit_tangent_ne[1] / size)  # absorbs a caller's rounding
        airspeed_nom = max(airspeed_mps, 0.1)  # npfg.hpp setAirspeedNom's floor

        ground_speed = _norm(ground_vel_ne)
        air_vel = (ground_vel_ne[0] - wind_ne[0], ground_vel_ne[1] - wind_ne[1])
        airspeed = _norm(air_vel)
        wind_speed = _norm(wind_ne)

        rel = (pos_ne[0] - closest_point_ne[0], pos_ne[1] - closest_point_ne[1])
        track_error = _cross(t, rel)  # = rel . n, n = (-te, tn): positive right of the path

        feas_on_track = bearing_feasibility(_cross(wind_ne, t), _dot(wind_ne, t), airspeed, wind_speed,
                                            prm.airspeed_buffer_mps)
        period = adapt_period_s(prm, ground_speed, airspeed, wind_speed, track_error, curvature_per_m,
                                feas_on_track)
        tc = time_constant_s(period, prm.damping)
        # the feedback gain from the nominal NPFG_PERIOD, as PX4's 2025 split sets it
        # (FwLateralLongitudinalControl: AirspeedDirectionController::setPGainFromPeriodAndDamping(NPFG_DAMPING,
        # NPFG_PERIOD), once per parameter update); the adapted period shapes the track-error bound and the
        # look-ahead only. npfg.cpp (PX4 <= 1.15) took it from the adapted period.
        gain = p_gain(prm.period_s, prm.damping)
        bound = track_error_bound_m(ground_speed, tc)
        nte = normalized_track_error(track_error, bound)
        lookahead = lookahead_angle_rad(nte)
        proximity = track_proximity(lookahead)
        bearing = bearing_vector(t, lookahead, track_error)

        w_x_b, w_d_b = _cross(wind_ne, bearing), _dot(wind_ne, bearing)
        feas = bearing_feasibility(w_x_b, w_d_b, airspeed, wind_speed, prm.airspeed_buffer_mps)
        feas_combined = feas * feas_on_track  # npfg.cpp NPFG::evaluate: both the bearing and the tangent

        min_gsp = min_ground_speed_ref_mps(prm, nte, feas_combined)
        va_ref = airspeed_ref_mps(prm, airspeed_nom, w_x_b, w_d_b, min_gsp)
        air_ref = air_velocity_ref(wind_ne, bearing, va_ref)

        a_fb = lateral_accel_feedback_mps2(air_vel, air_ref, gain)
        a_ff = feas_combined * proximity * lateral_accel_ff_mps2(prm, t, ground_vel_ne, wind_ne, airspeed,
                                                                 track_error, curvature_per_m)
        return NPFGOutput(
            lateral_accel_mps2=a_fb + a_ff,
            bearing_rad=math.atan2(bearing[1], bearing[0]),
            airspeed_ref_heading_rad=math.atan2(air_ref[1], air_ref[0]),
            track_error_m=track_error,
            track_error_bound_m=bound,
            lookahead_angle_rad=lookahead,
            feasibility=feas,
            period_s=period,
            time_const_s=tc,
            p_gain=gain,
            airspeed_ref_mps=va_ref,
            lateral_accel_ff_mps2=a_ff,
            feasibility_on_track=feas_on_track,
        )

    # DirectionalGuidance::switchDistance: NPFG's bearing turns in quadratically, so the full bound
    # overstates the distance at which to switch to the next segment
    def switch_distance_m(self, acceptance_radius_m: float, track_error_bound_m: float) -> float:
        return min(acceptance_radius_m, track_error_bound_m * self.params.switch_distance_multiplier)


# npfg.cpp NPFG::updateRollSetpoint / FwLateralLongitudinalControl::mapLateralAccelerationToRollAngle:
# the coordinated-turn bank for the acceleration, limited to +-FW_R_LIM (50 deg default)
def bank_from_lateral_accel(a_lat_mps2: float, bank_limit_rad: float, g: float = G0_MPS2) -> float:
    bank = math.atan(a_lat_mps2 / g)
    return min(max(bank, -bank_limit_rad), bank_limit_rad)
