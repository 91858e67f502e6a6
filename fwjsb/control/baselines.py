"""The autopilots' own guidance and energy control as laws: `l1_tecs` (ArduPlane) and `npfg_tecs` (PX4's NPFG).

Both wire an autopilot's loops the way the autopilot does: lateral guidance gives a lateral acceleration, turned
into a bank command (fwjsb/control/l1.py, npfg.py); TECS (fwjsb/control/tecs.py, ArduPilot's AP_TECS) gives
throttle and pitch from the height and airspeed demands. Bank goes to the roll loop, pitch to the pitch loop,
throttle straight to the motor: the same inner loops, limits and airframe as the paper's law (Command's attitude
family, fwjsb/core/states.py).

Paths:
- l1_tecs flies a circle with AP_L1_Control::update_loiter and a line with update_waypoint (A = the line's start,
  B = its end). ArduPlane has no mode for a figure-eight or a filleted polyline: there L1 tracks the local tangent
  line at the path's closest point (update_waypoint with A = the closest point, B = A + the tangent), which turns
  late into a curve (L1 has no curvature feed-forward).
- npfg_tecs flies every path natively: NPFG takes the closest point, the tangent and the curvature there.
The closest point is followed from the previous one (fwjsb.core.paths.Path.follow_s), so a figure-eight's crossing does
not make it jump to the other lobe.

Gains: `tuning: published` is every parameter at the autopilot's published default. `tuning: retuned` (the
default) first sets the parameters that describe the airframe as the tuning guides say to measure them (cruise
throttle, full-throttle climb and idle sink at the reference airspeed, airspeed limits, NPFG's roll time constant
from the bank loop), then the one guidance period chosen by the search on the calm R = 40 m circle
(tools/retune_baselines.py; docs/laws.md gives the numbers). Any gain can be set in controller.gains.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Literal, NamedTuple

from pydantic import Field

from fwjsb.airframe.model import G0, RHO_SL, Airframe
from fwjsb.control.l1 import L1Guidance, L1Params
from fwjsb.control.l1 import bank_from_lateral_accel as l1_bank
from fwjsb.control.law import LawOutput, LawSetup, LawSpec
from fwjsb.control.npfg import NPFG, NPFGParams
from fwjsb.control.npfg import bank_from_lateral_accel as npfg_bank
from fwjsb.control.references import altitude_demand_m
from fwjsb.control.tecs import TECS, TECSParams
from fwjsb.core.memo import BoundedCache
from fwjsb.core.paths import Circle, Line
from fwjsb.core.spec import Number, Section, num
from fwjsb.core.states import NAN, Command, ReducedState

METRICS: tuple[str, ...] = ()  # the common metrics say it all; the diagnostics columns hold the internals

# The guidance periods the search on the calm R = 40 m circle chose (tools/retune_baselines.py, docs/laws.md)
RETUNED_L1_PERIOD_S = 6.0  # published NAVL1_PERIOD: 17
RETUNED_NPFG_PERIOD_S = 6.0  # published NPFG_PERIOD: 10


# --------------------------------------------------------------------------------------------------
# The scenario's controller blocks
# --------------------------------------------------------------------------------------------------
class TecsGainsSpec(Section):
    """TECS parameters (ArduPilot AP_TECS names); null: the tuning's value."""

    tecs_time_const_s: Number | None = num(None, ge=0.5, le=60.0, doc="TECS_TIME_CONST")
    tecs_thr_damp: Number | None = num(None, ge=0.0, le=10.0, doc="TECS_THR_DAMP")
    tecs_integ_gain: Number | None = num(None, ge=0.0, le=10.0, doc="TECS_INTEG_GAIN")
    tecs_ptch_damp: Number | None = num(None, ge=0.0, le=10.0, doc="TECS_PTCH_DAMP")
    tecs_spd_weight: Number | None = num(None, ge=0.0, le=2.0, doc="TECS_SPDWEIGHT")
    tecs_rll2thr: Number | None = num(None, ge=0.0, le=100.0, doc="TECS_RLL2THR")
    tecs_climb_max_mps: Number | None = num(None, gt=0.0, le=30.0, doc="TECS_CLMB_MAX")
    tecs_sink_min_mps: Number | None = num(None, gt=0.0, le=30.0, doc="TECS_SINK_MIN")
    tecs_sink_max_mps: Number | None = num(None, gt=0.0, le=30.0, doc="TECS_SINK_MAX")
    tecs_vert_acc_mps2: Number | None = num(None, gt=0.0, le=50.0, doc="TECS_VERT_ACC")
    tecs_throttle_cruise: Number | None = num(None, ge=0.0, le=1.0, doc="TRIM_THROTTLE")


class L1TecsGainsSpec(TecsGainsSpec):
    l1_period_s: Number | None = num(None, ge=1.0, le=60.0, doc="NAVL1_PERIOD")
    l1_damping: Number | None = num(None, ge=0.3, le=1.5, doc="NAVL1_DAMPING")
    l1_xtrack_i: Number | None = num(None, ge=0.0, le=0.1, doc="NAVL1_XTRACK_I")


class NpfgTecsGainsSpec(TecsGainsSpec):
    npfg_period_s: Number | None = num(None, ge=1.0, le=100.0, doc="NPFG_PERIOD")
    npfg_damping: Number | None = num(None, gt=0.0, le=1.0, doc="NPFG_DAMPING")
    npfg_roll_time_constant_s: Number | None = num(None, ge=0.0, le=5.0, doc="NPFG_ROLL_TC")


class _AutopilotSpec(LawSpec):
    tuning: Literal["published", "retuned"] = num(
        "retuned", doc="published: the autopilot's parameter defaults; retuned: the airframe's own figures and the "
        "guidance period chosen on the calm R = 40 m circle (docs/laws.md)")

    @property
    def label(self) -> str:
        return f"{self.law}, {self.tuning}"


class L1TecsSpec(_AutopilotSpec):
    """controller.law: l1_tecs, ArduPlane's L1 guidance and TECS."""

    law: Literal["l1_tecs"] = "l1_tecs"
    gains: L1TecsGainsSpec = Field(default_factory=L1TecsGainsSpec)


class NpfgTecsSpec(_AutopilotSpec):
    """controller.law: npfg_tecs, PX4's NPFG guidance and ArduPilot's TECS."""

    law: Literal["npfg_tecs"] = "npfg_tecs"
    gains: NpfgTecsGainsSpec = Field(default_factory=NpfgTecsGainsSpec)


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


def roll_time_constant_s(designed_for_s: float | None = None) -> float:
    """NPFG_ROLL_TC for this airframe: the bank loop's equivalent first-order time constant 2 zeta / w (the sum of
    the second order's two time constants; fwjsb/inner/design.py: w = 7.98 rad/s, zeta = 1.26: 0.316 s; or the
    time constant the scenario's controller.roll_time_constant_s designs it for). Its slow pole alone (0.254 s) is
    optimistic: a flown small bank step fits 0.30-0.35 s."""
    from fwjsb.inner.design import ROLL_DAMPING, roll_frequency_rad_s

    return 2.0 * ROLL_DAMPING / roll_frequency_rad_s(designed_for_s)


def tecs_params(sc, airframe: Airframe, v_ref: float) -> TECSParams:
    lim = sc.limits
    p = TECSParams(throttle_min=lim.throttle_min, throttle_max=lim.throttle_max)
    if sc.controller.tuning == "retuned":
        fig = airframe_figures(airframe, v_ref)
        # AIRSPEED_MIN 1.2 V_stall (underspeed protection then acts at 0.9 of it, still above the stall); a
        # reference below it is flown at it, as ArduPlane clamps its airspeed demand
        v_min = 1.2 * airframe.stall_speed_mps()
        p = replace(p, throttle_cruise=fig["throttle_cruise"], climb_max_mps=fig["climb_max_mps"],
                    sink_min_mps=fig["sink_min_mps"], airspeed_min_mps=v_min,
                    airspeed_cruise_mps=max(v_ref, v_min + 0.5), airspeed_max_mps=max(22.0, 1.6 * v_ref, v_min + 1.0))
    g = sc.controller.gains
    overrides = {name: getattr(g, f"tecs_{name}") for name in (
        "time_const_s", "thr_damp", "integ_gain", "ptch_damp", "spd_weight", "rll2thr", "climb_max_mps",
        "sink_min_mps", "sink_max_mps", "vert_acc_mps2", "throttle_cruise") if getattr(g, f"tecs_{name}") is not None}
    return replace(p, **overrides)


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


_TECS_COLUMNS = [("height_demand_m", float), ("climb_rate_demand_mps", float), ("airspeed_demand_mps", float),
                 ("ste_error_j_per_kg", float), ("seb_rate_demand_w_per_kg", float), ("throttle_demand", float),
                 ("throttle_integrator", float), ("pitch_integrator_rad", float), ("underspeed", float)]
L1TecsDiagnostics = NamedTuple("L1TecsDiagnostics", [  # noqa: UP014 - the TECS fields are shared with NPFG's
    ("closest_s_m", float), ("track_error_m", float), ("lateral_accel_cmd_mps2", float), ("l1_nu_rad", float),
    ("l1_distance_m", float), ("l1_integrator_rad", float), ("l1_mode", float), *_TECS_COLUMNS])
NpfgTecsDiagnostics = NamedTuple("NpfgTecsDiagnostics", [  # noqa: UP014
    ("closest_s_m", float), ("track_error_m", float), ("lateral_accel_cmd_mps2", float), ("bearing_rad", float),
    ("track_error_bound_m", float), ("lookahead_angle_rad", float), ("feasibility", float),
    ("npfg_period_s", float), *_TECS_COLUMNS])


class _AutopilotLaw:
    """Lateral guidance -> bank; TECS -> throttle and pitch. Subclasses give `_lateral`."""

    diagnostics: type

    def __init__(self, setup: LawSetup, tecs: TECSParams):
        sc = setup.scenario
        self.airframe = setup.airframe
        self.path = setup.path
        self.v_ref = setup.airspeed_ref_mps
        self.references = sc.references
        self.bank_limit_rad = math.radians(sc.limits.bank_deg)
        self.tecs = TECS(tecs, setup.dt_s)
        self.s = 0.0
        self.h0_m = sc.initial.altitude_m
        self.steps = 0

    def reset(self, st: ReducedState) -> None:
        self.s = self.path.closest_s(st.x_m, st.y_m)
        self.h0_m = st.h_m
        self.steps = 0
        # TECS starts from the throttle the airplane flies with now (the one whose steady thrust is the measured one)
        p = self.tecs.params
        throttle = min(max(_throttle_for_thrust(self.airframe, st.thrust_n, st.v_mps), p.throttle_min), p.throttle_max)
        self.tecs.reset(st.h_m, st.v_mps, st.theta_rad, throttle)

    def _closest_s(self, st: ReducedState) -> float:
        """Follow the closest point from the last one (cheap); twice a second at 40 Hz also search the path around
        it, in case the followed point is a local minimum that is no longer the closest (a hairpin)."""
        s = self.path.follow_s(st.x_m, st.y_m, self.s)
        if self.steps % CLOSEST_POINT_RECHECK_STEPS == 0:
            searched = self.path.closest_s(st.x_m, st.y_m, s_hint=s)
            if abs(self.path.frenet(searched, st.x_m, st.y_m)[1]) < abs(self.path.frenet(s, st.x_m, st.y_m)[1]) - 0.5:
                s = searched
        return s

    def step(self, st: ReducedState) -> LawOutput:
        self.s = s = self._closest_s(st)
        self.steps += 1
        pos = (st.x_m, st.y_m)
        vg = (st.ground_speed_mps * math.cos(st.course_rad), st.ground_speed_mps * math.sin(st.course_rad))
        # the horizontal wind, as an autopilot's EKF estimates it: ground velocity minus air velocity
        wind = (vg[0] - (va := air_velocity_ne(st))[0], vg[1] - va[1])
        bank, track_error, lateral, airspeed_demand = self._lateral(st, s, pos, vg, wind)
        h_dem = altitude_demand_m(self.references, self.h0_m, self.v_ref, st.t_s)
        climb_rate = st.ground_speed_mps * math.tan(st.gamma_rad)  # gamma is the inertial flight-path angle
        t = self.tecs.update(st.h_m, climb_rate, st.v_mps, h_dem, airspeed_demand, st.phi_rad)
        # the pitch-rate a level turn needs, as ArduPlane's AP_PitchController::_get_coordination_rate_offset adds
        # (PX4's pitch controller does the same): g / V tan(phi) sin(phi) cos(theta)
        q_turn = G0 / max(st.v_mps, 1.0) * math.tan(st.phi_rad) * math.sin(st.phi_rad) * math.cos(st.theta_rad)
        command = Command._make((NAN, t.pitch_rad, NAN, NAN, q_turn, None, t.throttle, bank))
        gamma_ref = math.asin(max(-1.0, min(1.0, t.climb_rate_demand_mps / max(st.v_mps, 1.0))))
        diagnostics = self.diagnostics._make((s, track_error, *lateral, t.height_demand_m, t.climb_rate_demand_mps,
                                              t.airspeed_demand_mps, t.ste_error_j_per_kg,
                                              t.seb_rate_demand_w_per_kg, t.throttle, t.throttle_integrator,
                                              t.pitch_integrator, float(t.underspeed)))
        return LawOutput._make((command, gamma_ref, track_error, s, diagnostics))

    def flight_columns(self, frame) -> dict:
        return {}

    def flight_metrics(self, frame, common: dict) -> dict:
        return {}


class L1TecsLaw(_AutopilotLaw):
    diagnostics = L1TecsDiagnostics

    def __init__(self, setup: LawSetup, l1: L1Params, tecs: TECSParams):
        super().__init__(setup, tecs)
        self.l1 = L1Guidance(l1, setup.dt_s)

    def reset(self, st: ReducedState) -> None:
        super().reset(st)
        self.l1.reset()

    def _lateral(self, st, s, pos, vg, wind):
        path = self.path
        if isinstance(path, Circle):  # AP_L1_Control::update_loiter
            out = self.l1.loiter(pos, vg, (path.centre_x_m, path.centre_y_m), path.radius_m, path.clockwise,
                                 heading_rad=st.psi_rad)
        else:
            if isinstance(path, Line):  # AP_L1_Control::update_waypoint on the line's two ends
                a, b = path.point(0.0), path.point(path.length_m)
            else:  # no ArduPlane mode for this path: the tangent line at the closest point
                a = path.point(s)
                psi_f = path.tangent_angle(s)
                b = (a[0] + math.cos(psi_f), a[1] + math.sin(psi_f))
            out = self.l1.waypoint(pos, vg, a, b, heading_rad=st.psi_rad)
        track_error = path.frenet(s, st.x_m, st.y_m)[1]
        bank = l1_bank(out.lateral_accel_mps2, st.theta_rad, self.bank_limit_rad)
        lateral = (out.lateral_accel_mps2, out.nu_rad, out.l1_distance_m, out.integrator_rad, float(out.mode))
        return bank, track_error, lateral, self.v_ref


class NpfgTecsLaw(_AutopilotLaw):
    diagnostics = NpfgTecsDiagnostics

    def __init__(self, setup: LawSetup, npfg: NPFGParams, tecs: TECSParams):
        super().__init__(setup, tecs)
        self.npfg = NPFG(npfg)

    def _lateral(self, st, s, pos, vg, wind):
        x, y, psi_f, curvature = self.path.geometry(s)
        out = self.npfg.guide(pos, vg, wind, self.v_ref, (x, y), (math.cos(psi_f), math.sin(psi_f)), curvature)
        bank = npfg_bank(out.lateral_accel_mps2, self.bank_limit_rad)
        lateral = (out.lateral_accel_mps2, out.bearing_rad, out.track_error_bound_m, out.lookahead_angle_rad,
                   out.feasibility, out.period_s)
        # PX4 raises the airspeed setpoint where the minimum ground speed needs it (adapt_airspeed_setpoint)
        return bank, out.track_error_m, lateral, out.airspeed_ref_mps


def l1_params(sc) -> L1Params:
    g = sc.controller.gains
    p = L1Params() if sc.controller.tuning == "published" else replace(L1Params(), period_s=RETUNED_L1_PERIOD_S)
    overrides = {name: getattr(g, f"l1_{name}") for name in ("period_s", "damping", "xtrack_i")
                 if getattr(g, f"l1_{name}") is not None}
    return replace(p, **overrides)


def npfg_params(sc, airframe: Airframe, v_ref: float) -> NPFGParams:
    g = sc.controller.gains
    p = NPFGParams()
    if sc.controller.tuning == "retuned":
        p = replace(p, period_s=RETUNED_NPFG_PERIOD_S,
                    roll_time_constant_s=roll_time_constant_s(sc.controller.roll_time_constant_s),
                    airspeed_max_mps=max(20.0, 1.6 * v_ref))
    overrides = {name: getattr(g, f"npfg_{name}") for name in ("period_s", "damping", "roll_time_constant_s")
                 if getattr(g, f"npfg_{name}") is not None}
    return replace(p, **overrides)


def build_l1_tecs(setup: LawSetup) -> L1TecsLaw:
    sc = setup.scenario
    return L1TecsLaw(setup, l1_params(sc), tecs_params(sc, setup.airframe, setup.airspeed_ref_mps))


def build_npfg_tecs(setup: LawSetup) -> NpfgTecsLaw:
    sc = setup.scenario
    return NpfgTecsLaw(setup, npfg_params(sc, setup.airframe, setup.airspeed_ref_mps),
                       tecs_params(sc, setup.airframe, setup.airspeed_ref_mps))


def check(sc) -> None:
    """The parameters as the flight will build them (TECSParams, L1Params and NPFGParams check their ranges)."""
    from fwjsb.airframe.model import load_airframe
    from fwjsb.control.references import design_airspeed_mps
    from fwjsb.core.errors import InputError

    try:
        airframe = load_airframe(str(sc.airframe_xml()))
        v_ref = design_airspeed_mps(sc, airframe)
        tecs_params(sc, airframe, v_ref)
        l1_params(sc) if sc.controller.law == "l1_tecs" else npfg_params(sc, airframe, v_ref)
    except ValueError as e:
        key = "limits.throttle_max" if str(e).startswith("throttle") else "controller.gains"
        raise InputError(key, str(e)) from None
