"""Scenarios: one YAML document describes one flight.

The schema is a tree of pydantic models: field names are the YAML keys, annotations the types (numbers are
strict: `true` or `"20"` is not a number), `Field` bounds the values, unknown keys are errors, paths are a
union discriminated by `type`. Rules that tie several keys together live in `Scenario`'s validator.
`load_scenario(path)` reads a file through fwjsb.core.yamlio (the hardened YAML loader that `--set` values go
through too) and returns a frozen `Scenario` with every default filled. Every mistake is an `InputError`
naming the file, the YAML line and the key: `scenarios/x.yaml: line 7: path.radius_m: must be > 0, got -3`.

Keys carry their units (airspeed_mps, bank_limit_deg); defaults are the paper's Sec. IV values where it
gives them. docs/scenarios.md (generated) lists every key; `fwjsb schema` prints the JSON Schema.
"""

from __future__ import annotations

import difflib
import functools
import math
import re
from pathlib import Path
from typing import Annotated, Any, Literal, Union

from pydantic import (
    Discriminator,
    Field,
    Strict,
    Tag,
    field_validator,
    model_validator,
)

from fwjsb.control import registry
from fwjsb.core import paths
from fwjsb.core.errors import InputError
from fwjsb.core.spec import Flag, Integer, Number, Section, Text, num

DEFAULT_GUIDANCE_HZ = 40.0  # on JSBSim; see Scenario.guidance_rate_hz
MAX_STEPS = 20_000_000  # plant steps (duration x rate): bounds the wall time of one flight
# Recorded rows (duration x guidance rate): bounds memory. A row is ~45 float64 columns (~360 B); with the
# parquet and Rerun writers a 1-hour flight recorded at 120 Hz (432k rows) peaks at ~370 MB (README), so
# 1M rows stays under ~1 GB. The recorder grows with what is flown; this cap is checked at validation.
MAX_RECORDED_ROWS = 1_000_000
MAX_PATH_LENGTH_M = 1e6  # 21 h of flight at 13 m/s; also bounds the path tables built at validation

Coordinate = Annotated[float, Strict(), Field(ge=-1e5, le=1e5)]  # m, in the local frame (100 km around the origin)
WindComponent = Annotated[float, Strict(), Field(ge=-50.0, le=50.0)]
Point2 = tuple[Coordinate, Coordinate]


# --- sections ---------------------------------------------------------------------------------------
class InitialSpec(Section):
    x_m: Number = num(10.0, ge=-1e5, le=1e5, doc="north position (paper: x0 = 10)")
    y_m: Number = num(-5.0, ge=-1e5, le=1e5, doc="east position (paper: y0 = -5)")
    altitude_m: Number = num(100.0, ge=0.0, le=5000.0, doc="altitude above the origin's ground")
    airspeed_mps: Number = num(13.0, gt=0.0, le=60.0, doc="true airspeed (paper: V0 = 1)")
    heading_deg: Number = num(0.0, ge=-360.0, le=360.0, doc="heading from north, clockwise (paper: 0)")
    gamma_deg: Number = num(0.0, ge=-45.0, le=45.0, doc="flight-path angle (paper: 8)")
    pitch_deg: Number | None = num(None, ge=-60.0, le=60.0, doc="pitch when not trimmed (default alpha 6 deg + "
                                   "gamma)")
    trimmed: Flag = num(True, doc="trim the 6-DOF airplane at this airspeed and gamma")
    throttle: Number = num(0.5, ge=0.0, le=1.0, doc="throttle when not trimmed")
    s0_m: Number | None = num(0.0, ge=-MAX_PATH_LENGTH_M, le=MAX_PATH_LENGTH_M,
                              doc="virtual particle's start (paper: s0 = 0); null: closest point. The autopilot "
                              "laws always join the path at its closest point")


class ReferencesSpec(Section):
    airspeed_mps: Number | None = num(None, gt=0.0, le=60.0,
                                      doc="v_d; null: the paper's V_d = sqrt(m g / (cl_design c)), c = rho S / 2")
    cl_design: Number | None = num(None, gt=0.0, le=3.0,
                                   doc="C_L of the V_d formula (paper: 0.96); null: C_L at the best-L/D alpha")
    gamma_deg: Number = num(1.0, ge=-20.0, le=20.0, doc="gamma_d (paper: 1 deg)")
    altitude_hold_m: Number | None = num(None, ge=0.0, le=5000.0,
                                         doc="extension: gamma_d from the altitude error (null: the paper's "
                                         "constant)")
    altitude_gain_deg_per_m: Number = num(1.0, gt=0.0, le=20.0)
    gamma_limit_deg: Number = num(10.0, gt=0.0, le=30.0)


class PathSection(Section):
    """A path's keys. build() makes the path once per distinct spec and process: validation, the feasibility
    warnings and the flight all ask for it, and a figure-eight's arc-length table takes ~20 ms to make. Paths are
    immutable, so one object serves every caller."""

    def build(self) -> paths.Path:
        return _built(self)

    def make(self) -> paths.Path:
        raise NotImplementedError


@functools.lru_cache(maxsize=64)
def _built(spec: PathSection) -> paths.Path:
    return spec.make()


class CirclePath(PathSection):
    type: Literal["circle"] = "circle"
    centre_m: Point2 = num((0.0, 0.0), doc="centre (north, east)")
    radius_m: Number = num(20.0, ge=1.0, le=1e4, doc="paper: 20")
    clockwise: Flag = num(True, doc="clockwise seen from above (heading increases)")
    start_angle_deg: Number = num(0.0, ge=-360.0, le=360.0, doc="where s = 0, seen from the centre, from north")

    def make(self) -> paths.Path:
        return paths.Circle(self.centre_m[0], self.centre_m[1], self.radius_m, self.clockwise,
                            math.radians(self.start_angle_deg))


class LinePath(PathSection):
    type: Literal["line"] = "line"
    start_m: Point2 = num((0.0, 0.0), doc="start (north, east)")
    heading_deg: Number = num(0.0, ge=-360.0, le=360.0)
    length_m: Number = num(2000.0, ge=1.0, le=MAX_PATH_LENGTH_M, doc="the flight ends there (path_complete)")

    def make(self) -> paths.Path:
        return paths.Line(self.start_m[0], self.start_m[1], math.radians(self.heading_deg), self.length_m)


class FigureEightPath(PathSection):
    type: Literal["figure_eight"] = "figure_eight"
    centre_m: Point2 = num((0.0, 0.0))
    half_length_m: Number = num(200.0, ge=5.0, le=1e4, doc="tightest turn is about half_length / 4.8")
    heading_deg: Number = num(0.0, ge=-360.0, le=360.0, doc="tangent at the crossing")

    def make(self) -> paths.Path:
        return paths.FigureEight(self.centre_m[0], self.centre_m[1], self.half_length_m,
                                 math.radians(self.heading_deg))


class WaypointsPath(PathSection):
    type: Literal["waypoints"] = "waypoints"
    points_m: Annotated[tuple[Point2, ...], Field(min_length=2, max_length=1000)] = num(
        ((0.0, 0.0), (300.0, 0.0), (300.0, 300.0)),
        doc="2-1000 points (north, east), each coordinate within +-1e5; consecutive points differ")
    fillet_radius_m: Number = num(40.0, ge=1.0, le=1e4, doc="radius of the turn at each corner")

    @field_validator("points_m")
    @classmethod
    def _distinct(cls, points):
        for i in range(1, len(points)):
            if math.dist(points[i], points[i - 1]) < 1e-3:
                raise InputError(f"[{i}]", f"coincides with points_m[{i - 1}] (consecutive waypoints "
                                 "must differ)")
        return points

    def make(self) -> paths.Path:
        return paths.Waypoints(self.points_m, self.fillet_radius_m)


PATH_TYPES = {"circle": CirclePath, "line": LinePath, "figure_eight": FigureEightPath, "waypoints": WaypointsPath}


def _path_kind(value: Any) -> str | None:
    if isinstance(value, dict):
        kind = value.get("type", "circle")
        return kind if isinstance(kind, str) and kind in PATH_TYPES else None
    return getattr(value, "type", None)


PathSpec = Annotated[Union[tuple(Annotated[cls, Tag(name)] for name, cls in PATH_TYPES.items())],  # noqa: UP007
                     Discriminator(_path_kind, custom_error_type="path_type",
                                   custom_error_message="unknown path type")]


def _law_kind(value: Any) -> str | None:
    from fwjsb.control.registry import LAWS

    if isinstance(value, dict):
        kind = value.get("law", "flores")
        return kind if isinstance(kind, str) and kind in LAWS else None
    return getattr(value, "law", None)


def _controller_union():
    """The `controller:` block: one model per registered law (fwjsb/control/registry.py), chosen by `law`."""
    from fwjsb.control.registry import LAWS

    return Annotated[Union[tuple(Annotated[law.spec, Tag(name)] for name, law in LAWS.items())],  # noqa: UP007
                     Discriminator(_law_kind, custom_error_type="law_name", custom_error_message="unknown law")]


def _default_controller():
    from fwjsb.control.modes import FloresSpec

    return FloresSpec()


class LimitsSpec(Section):
    bank_deg: Number = num(45.0, gt=0.0, le=80.0)
    pitch_deg: Number = num(30.0, gt=0.0, le=80.0)
    throttle_min: Number = num(0.0, ge=0.0, le=1.0, doc="below throttle_max")
    throttle_max: Number = num(1.0, ge=0.0, le=1.0)
    thrust_max_n: Number | None = num(None, gt=0.0, le=1e5, doc="null: none (the paper)")
    alpha_min_deg: Number | None = num(None, ge=-90.0, le=90.0, doc="below alpha_max_deg (null: the mode's)")
    alpha_max_deg: Number | None = num(None, ge=-90.0, le=90.0)


class WindSpec(Section):
    """Steady wind as the weather gives it: the speed and the direction it blows FROM (meteorological)."""

    speed_mps: Number = Field(ge=0.0, le=50.0, description="required")
    from_deg: Number = Field(ge=-360.0, le=360.0, description="required: where the wind comes from, clockwise from "
                             "north (270: a west wind, blowing east)")


class GustSpec(Section):
    """A discrete 1 - cos gust of the air mass, horizontal, on top of the steady wind and the turbulence (JSBSim's
    cosine gust): its speed is amplitude/2 (1 - cos(2 pi (t - start_s) / length_s)) from start_s to start_s +
    length_s, at its peak halfway, blowing from from_deg."""

    amplitude_mps: Number = Field(gt=0.0, le=30.0, description="required: the peak speed")
    from_deg: Number = Field(ge=-360.0, le=360.0, description="required: where it blows FROM, clockwise from north "
                             "(meteorological, as wind.from_deg)")
    start_s: Number = Field(ge=0.0, le=7200.0, description="required: when it starts, within the flight (on the "
                            "first plant step at or after it)")
    length_s: Number = Field(gt=0.0, le=60.0, description="required: the whole gust, rise and fall (no steady part)")

    @property
    def to_ned(self) -> tuple[float, float, float]:
        """The unit direction (north, east, down) it blows TO; horizontal."""
        frm = math.radians(self.from_deg)
        # rounded as wind_vector_ned_mps: from 270 deg is exactly (0, 1, 0)
        return (round(-math.cos(frm), 12) + 0.0, round(-math.sin(frm), 12) + 0.0, 0.0)


class EnvironmentSpec(Section):
    wind: WindSpec | None = num(None, doc="steady wind, meteorological: {speed_mps, from_deg}; or give "
                                "wind_ned_mps, not both")
    wind_ned_mps: tuple[WindComponent, WindComponent, WindComponent] = num(
        (0.0, 0.0, 0.0), doc="air-mass velocity (north, east, down): where it blows TO (the opposite of the "
        "weather's convention; see wind)")
    turbulence: Literal["none", "light", "moderate", "severe"] = "none"
    seed: Integer = num(1, ge=0, le=2**31 - 1)
    gust: GustSpec | None = num(None, doc="a discrete 1 - cos gust (jsbsim): {amplitude_mps, from_deg, start_s, "
                                "length_s}")
    psi_disturbance_amplitude: Number = num(0.0, ge=0.0, le=1000.0,
                                            doc="reduced plant: the paper's heading-rate disturbance (rad/s)")
    psi_disturbance_frequency_rad_s: Number = num(0.5, gt=0.0, le=1000.0)

    @model_validator(mode="after")
    def _one_wind(self):
        if self.wind is not None and any(self.wind_ned_mps):
            raise InputError("wind", "give the wind once: wind (speed, from) or wind_ned_mps (north, east, down), "
                             "not both")
        return self

    @property
    def wind_vector_ned_mps(self) -> tuple[float, float, float]:
        """The air-mass velocity (north, east, down), where it blows TO, from whichever form was given."""
        if self.wind is None:
            return self.wind_ned_mps
        frm = math.radians(self.wind.from_deg)
        # rounded to 1e-12 m/s so that a wind from 270 deg is exactly (0, speed, 0), not (5.5e-16, speed, 0)
        return (round(-self.wind.speed_mps * math.cos(frm), 12) + 0.0,
                round(-self.wind.speed_mps * math.sin(frm), 12) + 0.0, 0.0)


class SensorEventSpec(Section):
    """An estimator fault: a GPS outage, a magnetometer disturbance or a gyro bias step (fwjsb/sensors/models.py
    SensorEvent)."""

    kind: Literal["gps_outage", "mag_disturbance", "gyro_bias_step"] = num(
        ..., doc="gps_outage: no GPS for the window; mag_disturbance: vector (gauss, body axes) added to the "
        "magnetometer for the window; gyro_bias_step: vector (rad/s) added to the gyro bias for the window")
    start_s: Number = num(..., ge=0.0, le=1e6, doc="when it starts (flight time)")
    duration_s: Number | None = num(None, gt=0.0, le=1e6, doc="how long it lasts; null: to the end")
    vector: tuple[Number, Number, Number] = num((0.0, 0.0, 0.0), doc="the disturbance or the bias step, body x, y, z")

    @model_validator(mode="after")
    def _sizes(self):
        caps = {"mag_disturbance": 10.0, "gyro_bias_step": 10.0, "gps_outage": math.inf}
        if any(not abs(x) <= caps[self.kind] for x in self.vector):
            raise InputError("vector", f"each component must be within +-{caps[self.kind]:g} for {self.kind}")
        return self


class SensorsSpec(Section):
    """What the laws read: the truth (preset none, the default) or what a small autopilot measures and estimates
    (fwjsb/sensors/models.py: every figure of a preset and the file it comes from)."""

    preset: Literal["none", "px4_sih", "px4_gazebo", "ardupilot_sitl"] = num(
        "none", doc="none: the true state; the others: the autopilots' simulators' sensor figures")
    scale: Number = num(1.0, ge=0.0, le=10.0, doc="every noise figure times this (rates and delays unchanged)")
    seed: Integer | None = num(None, ge=0, le=2**31 - 1, doc="null: from environment.seed")
    overrides: dict[str, Number] = num({}, doc="figures of fwjsb.sensors.models.SensorConfig by name, e.g. "
                                       "gps_delay_s: 0.2; with preset none they start from perfect sensors")
    estimator: Literal["ekf", "fill_in"] | None = num(
        None, doc="what the laws read: ekf, the navigation filter on the sensors (fwjsb/sensors/ekf.py); fill_in, "
        "the raw GPS and baro fields and fwjsb's made-up attitude error (judgement, cheap); null: ekf")
    events: list[SensorEventSpec] = num([], doc="estimator faults: gps_outage, mag_disturbance, gyro_bias_step")

    @model_validator(mode="after")
    def _figures(self):
        try:
            self.config()
        except InputError as e:
            own = ("sensors.scale", "sensors.estimator", "sensors.events")  # this block's keys, not a figure's
            where = (e.where[len("sensors."):] if e.where in own else
                     e.where.replace("sensors.", "overrides.", 1) if e.where.startswith("sensors.") else "")
            raise InputError(where, e.what) from None
        return self

    def config(self):
        """The SensorConfig this block means (None: the truth)."""
        from dataclasses import replace

        from fwjsb.sensors.models import SensorConfig, with_overrides
        from fwjsb.sensors.presets import PRESETS

        if self.preset == "none" and not self.overrides:
            if self.estimator is not None or self.events:
                key = "sensors.estimator" if self.estimator is not None else "sensors.events"
                raise InputError(key, "preset none reads the truth: choose a preset or overrides first")
            return None
        base = SensorConfig() if self.preset == "none" else PRESETS[self.preset]
        config = with_overrides(base.scale(self.scale), **self.overrides)
        return replace(config, estimator=self.estimator) if self.estimator is not None else config

    def sensor_events(self) -> tuple:
        from fwjsb.sensors.models import SensorEvent

        return tuple(SensorEvent(e.kind, float(e.start_s), math.inf if e.duration_s is None else float(e.duration_s),
                                 tuple(float(x) for x in e.vector)) for e in self.events)


class UncertaintySpec(Section):
    """How the flown airplane differs from the nominal one that the law and the inner loops are built on (the
    aircraft XML as fwjsb.airframe.model reads it), for Monte Carlo sweeps. Realised inside JSBSim by entries written
    into a copy of the aircraft XML (fwjsb/airframe/uncertainty_xml.py); at the defaults the shipped file flies, the
    nominal airplane, bit for bit (docs/aircraft.md, "Uncertainty for sweeps").
    The point-mass plant flies mass_scale, lift_scale and drag_scale only."""

    mass_scale: Number = num(1.0, ge=0.5, le=2.0, doc="true mass / nominal: a point mass at the CG (the inertias "
                             "stay nominal)")
    lift_scale: Number = num(1.0, ge=0.5, le=1.5, doc="true lift / nominal, at every state")
    drag_scale: Number = num(1.0, ge=0.5, le=2.0, doc="true drag / nominal, at every state")
    cm_offset: Number = num(0.0, ge=-0.1, le=0.1, doc="pitching-moment coefficient added, + nose up (jsbsim)")
    propeller_efficiency: Number = num(1.0, ge=0.5, le=1.2, doc="thrust / nominal at the same rotor state; its torque "
                                       "and current unchanged (jsbsim)")
    motor_efficiency: Number = num(1.0, ge=0.5, le=1.2, doc="the fraction of the commanded voltage the motor sees: "
                                   "throttle position = this x the command (jsbsim)")


class FaultSpec(Section):
    """When a flight is declared failed (fwjsb.evaluation.faults)."""

    stall_time_s: Number = num(1.0, gt=0.0, le=60.0, doc="alpha past the stall angle this long")
    overspeed_mps: Number = num(35.0, gt=0.0, le=200.0)
    max_bank_deg: Number = num(85.0, gt=0.0, le=180.0)
    max_pitch_deg: Number = num(70.0, gt=0.0, le=90.0)
    max_body_rate_rad_s: Number = num(8.0, gt=0.0, le=100.0)
    max_cross_track_m: Number = num(500.0, gt=0.0, le=1e6, doc="divergence from the path")


class ExpectSpec(Section):
    after_s: Number = num(30.0, ge=0.0, le=1e6, doc="tracking metrics count from this time")
    settle_band_m: Number = num(2.0, gt=0.0, le=1e4, doc="band of |cross-track| (the distance to the path) for "
                                "settling_time_s, band_entry_time_s, time_in_band_fraction and band_excursions")
    max: dict[str, Number] | None = num(None, doc="upper bounds, metric name -> value")
    min: dict[str, Number] | None = num(None, doc="lower bounds, metric name -> value")
    fault: str | None = num(None, doc="the fault the flight is expected to end with (null: none)")
    drift: dict[str, Any] | None = num(
        None, doc="tolerances against a stored baseline (fwjsb check --baseline, pytest --fwjsb-baseline), metric -> "
        "'10%' (relative) or a number (absolute); unnamed metrics keep fwjsb.evaluation.regression.DRIFT_DEFAULTS")
    known_miss: Text | None = num(None, doc="a bound known not to hold, with the numbers and the reason: the pytest "
                                  "plugin reports the scenario as xfail (and an unexpected pass as xpass)")

    @field_validator("drift")
    @classmethod
    def _drift(cls, table):
        from fwjsb.evaluation.regression import DIRECTIONS, parse_tolerance

        for key, value in (table or {}).items():
            if key not in DIRECTIONS:
                close = difflib.get_close_matches(key, list(DIRECTIONS), n=1)
                raise InputError(key, "no drift direction known for this metric" + (
                    f" (did you mean {close[0]}?)" if close else f" (known: {', '.join(DIRECTIONS)})"))
            try:
                if isinstance(value, bool) or not isinstance(value, int | float | str) or (
                        isinstance(value, float) and not math.isfinite(value)):
                    raise ValueError(f"must be a percentage like '10%' or a number, got {show_value(value)}")
                rel, absolute = parse_tolerance(value)
            except ValueError as e:
                raise InputError(key, str(e)) from None
            if rel < 0 or absolute < 0 or rel > 100:
                raise InputError(key, f"must be a tolerance >= 0 (at most 10000%), got {value!r:.40}")
        return table

    @field_validator("max", "min")
    @classmethod
    def _metric_names(cls, table):
        from fwjsb.control.registry import all_metric_names
        from fwjsb.evaluation.metrics import METRIC_NAMES

        known = [*METRIC_NAMES, *all_metric_names()]
        for key in table or {}:
            if key not in known:
                close = difflib.get_close_matches(key, known, n=1)
                raise InputError(key, "unknown metric" + (f" (did you mean {close[0]}?)" if close else
                                                          f" (known: {', '.join(known)})"))
        return table

    @field_validator("fault")
    @classmethod
    def _fault_name(cls, fault):
        from fwjsb.evaluation.faults import FAULT_NAMES

        if fault is not None and fault not in FAULT_NAMES:
            raise InputError("", f"must be one of {', '.join(FAULT_NAMES)} or null, got {fault!r:.40}")
        return fault

    @property
    def has_bounds(self) -> bool:
        return bool(self.max or self.min or self.fault)


class Scenario(Section):
    """One flight, as its YAML file says it (SI, every default filled, frozen): fwjsb.load makes one, fwjsb.run
    flies it. docs/scenarios.md lists every key."""

    name: Annotated[str, Strict(), Field(max_length=64)]
    description: Text = ""
    plant: Literal["jsbsim", "reduced"] = "jsbsim"
    aircraft: Annotated[str, Strict(), Field(max_length=64)] = "uav3kg"
    aircraft_variant: Literal["realistic", "paper_inertia"] | None = num(
        None, doc="the airplane's inertias: realistic (its build-up, docs/aircraft.md) or paper_inertia (the "
        "paper's I_y = 1 kg m^2); null: realistic on jsbsim, paper_inertia on the point-mass plant (the paper's)")
    duration_s: Number = num(60.0, gt=0.0, le=7200.0,
                             doc=f"at most 2 h, and at most {MAX_RECORDED_ROWS:,} recorded rows (duration x "
                             "guidance rate: ~360 B a row in memory)")
    rate_hz: Number = num(120.0, ge=20.0, le=10000.0,
                          doc="plant rate; JSBSim at most 2000 Hz (below 20 Hz its integration is not trustworthy "
                          "for a 3 kg airplane's fast modes; above 2 kHz only the cost grows)")
    initial: InitialSpec = Field(default_factory=InitialSpec)
    references: ReferencesSpec = Field(default_factory=ReferencesSpec)
    path: PathSpec
    plugins: tuple[Annotated[str, Strict(), Field(pattern=r"^[A-Za-z_]\w*(\.[A-Za-z_]\w*)*$", max_length=200)],
                   ...] = num((), doc="modules to import before validating: each registers a law of the user's "
                              "(docs/laws.md)")
    controller: _controller_union() = Field(default_factory=_default_controller)
    limits: LimitsSpec = Field(default_factory=LimitsSpec)
    environment: EnvironmentSpec = Field(default_factory=EnvironmentSpec)
    uncertainty: UncertaintySpec = Field(default_factory=UncertaintySpec)
    sensors: SensorsSpec = Field(default_factory=SensorsSpec)
    faults: FaultSpec = Field(default_factory=FaultSpec)
    expect: ExpectSpec = Field(default_factory=ExpectSpec)

    @model_validator(mode="after")
    def _consistent(self):
        _check_consistency(self)
        return self

    @property
    def airframe_variant(self) -> str:
        if self.aircraft_variant is not None:
            return self.aircraft_variant
        from fwjsb.plants.factory import PLANTS

        return PLANTS[self.plant].default_variant

    def airframe_xml(self) -> Path:
        """The aircraft XML this scenario flies: the shipped file, or its inertia variant
        (fwjsb/airframe/variants.py)."""
        from fwjsb.airframe.model import aircraft_xml_path
        from fwjsb.airframe.variants import variant_xml

        return variant_xml(aircraft_xml_path(self.aircraft), self.airframe_variant)

    @property
    def steps(self) -> int:
        return int(round(self.duration_s * self.rate_hz))

    @property
    def guidance_steps(self) -> int:
        return int(round(self.duration_s * self.guidance_rate_hz))

    @property
    def guidance_rate_hz(self) -> float:
        """The rate the control law runs at (and the recorder records at).

        Default on JSBSim: 40 Hz, an autopilot's guidance rate (PX4 runs L1/TECS at 50 Hz), chosen by
        measurement (benchmarks/guidance_rate.py, README): every shipped scenario's cross-track RMS is within
        3.4 % of its value at 120 Hz, where 20 Hz costs up to 7.3 % and 10 Hz up to 22 % (the bank command is held
        longer between updates). The inner loops stay at rate_hz. On the point-mass model the law runs every
        step: the exact-sign law is a continuous-time result (docs/paper-choices.md).
        """
        if self.controller.guidance_rate_hz is not None:
            return self.controller.guidance_rate_hz
        ratio = self.rate_hz / DEFAULT_GUIDANCE_HZ
        from fwjsb.plants.factory import PLANTS

        if PLANTS[self.plant].has_inner_loops and abs(ratio - round(ratio)) < 1e-9:
            return DEFAULT_GUIDANCE_HZ
        return self.rate_hz

    @property
    def inner_loops(self) -> str:
        """Where the 6-DOF inner loops run. Default: inside JSBSim, as the components of the aircraft's
        `fwjsb inner loops` system: the same series as the Python loops, bit for bit
        (tests/test_inner_loops_fcs.py), and a faster closed loop (benchmarks/step_rate.py). Except with
        `elevator: tau`, whose torque loop exists only in Python, and an autopilot's attitude controllers
        (controller.attitude ardupilot or px4: fwjsb/inner/ardupilot_attitude.py, px4_attitude.py), written in Python
        only."""
        if self.controller.inner_loops is not None:
            return self.controller.inner_loops
        from fwjsb.inner.attitude import is_autopilot

        if self.controller.elevator_mode == "tau" or is_autopilot(self.controller.attitude):
            return "python"
        return "jsbsim"

    def to_dict(self) -> dict:
        return self.model_dump(mode="python")


def _check_consistency(sc: Scenario) -> None:
    """Rules across keys. Each raises InputError(key, what), located at that key."""
    if not re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9_.-]{0,63}", sc.name):
        raise InputError("name", f"must be 1-64 letters, digits, '-', '_' or '.', starting with a letter or digit, "
                         f"got {sc.name!r:.40}")
    from fwjsb.plants.factory import PLANTS

    kind = PLANTS[sc.plant]
    if sc.rate_hz > kind.max_rate_hz:
        raise InputError("rate_hz", f"{kind.name} runs at most {kind.max_rate_hz:g} Hz, got {sc.rate_hz:g}")
    if sc.steps > MAX_STEPS:
        raise InputError("duration_s", f"duration x rate = {sc.steps:,} plant steps; at most {MAX_STEPS:,}")
    g = sc.controller.guidance_rate_hz
    if g is not None and (g > sc.rate_hz or abs(sc.rate_hz / g - round(sc.rate_hz / g)) > 1e-9):
        raise InputError("controller.guidance_rate_hz", f"must divide rate_hz = {sc.rate_hz:g}, got {g:g}")
    if sc.duration_s * sc.guidance_rate_hz < 1.0 - 1e-9:
        raise InputError("duration_s", f"{sc.duration_s:g} s at {sc.guidance_rate_hz:g} Hz is no guidance step; "
                         f"at least {1 / sc.guidance_rate_hz:g} s")
    if sc.guidance_steps > MAX_RECORDED_ROWS:
        raise InputError("duration_s", f"duration x guidance rate = {sc.guidance_steps:,} recorded rows; at most "
                         f"{MAX_RECORDED_ROWS:,} (~360 MB): shorten the flight or lower "
                         "controller.guidance_rate_hz")
    config = sc.sensors.config()
    if config is not None and config.estimator == "ekf":
        from fwjsb.sensors.ekf import MAX_HORIZON_STEPS

        steps = int(round(config.gps_delay_s * sc.guidance_rate_hz))
        if steps > MAX_HORIZON_STEPS:  # each step re-propagates the present through them (fwjsb/sensors/ekf.py)
            raise InputError("sensors.overrides.gps_delay_s", f"{config.gps_delay_s:g} s at {sc.guidance_rate_hz:g} "
                             f"Hz is {steps} guidance steps behind the present; the navigation filter's fusion "
                             f"horizon holds at most {MAX_HORIZON_STEPS} (as EKF2_DELAY_MAX bounds EKF2's buffers): "
                             "shorten the delay, lower the guidance rate, or use sensors.estimator: fill_in")
    env = sc.environment
    if not kind.has_air_mass and (any(env.wind_vector_ned_mps) or env.turbulence != "none"):
        key = ("environment.turbulence" if not any(env.wind_vector_ned_mps) else
               "environment.wind" if env.wind is not None else "environment.wind_ned_mps")
        raise InputError(key, "the point-mass plant (eq. model_lateral) has no air mass; use plant: jsbsim")
    if not kind.has_air_mass and env.gust is not None:
        raise InputError("environment.gust", "the point-mass plant (eq. model_lateral) has no air mass; use plant: "
                         "jsbsim")
    if env.gust is not None and env.gust.start_s >= sc.duration_s:
        raise InputError("environment.gust.start_s", f"{env.gust.start_s:g} s is at or after the end of the flight "
                         f"(duration_s {sc.duration_s:g} s): the gust would never blow")
    for i, event in enumerate(sc.sensors.events):
        if event.start_s >= sc.duration_s:
            raise InputError(f"sensors.events[{i}].start_s", f"{event.start_s:g} s is at or after the end of the "
                             f"flight (duration_s {sc.duration_s:g} s): the {event.kind} would never happen")
    if not kind.flies_all_uncertainty:  # it flies mass_scale, lift_scale and drag_scale; the rest it does not have
        nominal = UncertaintySpec()
        for key, what in (("cm_offset", "takes the paper's torque tau directly: it has no aerodynamic pitching moment "
                           "to offset"), ("propeller_efficiency", "takes the thrust directly: it has no propeller"),
                          ("motor_efficiency", "takes the thrust directly: it has no motor")):
            if getattr(sc.uncertainty, key) != getattr(nominal, key):
                raise InputError(f"uncertainty.{key}", f"the point-mass plant {what}; use plant: jsbsim (it flies "
                                 "mass_scale, lift_scale and drag_scale)")
    if not kind.heading_disturbance and env.psi_disturbance_amplitude:
        raise InputError("environment.psi_disturbance_amplitude", "the paper's heading-rate disturbance acts on the "
                         "point-mass plant only; on jsbsim use wind or turbulence")
    lim = sc.limits
    if lim.throttle_min >= lim.throttle_max:
        raise InputError("limits.throttle_min", f"must be below limits.throttle_max ({lim.throttle_min:g} >= "
                         f"{lim.throttle_max:g})")
    if lim.alpha_min_deg is not None and lim.alpha_max_deg is not None and lim.alpha_min_deg >= lim.alpha_max_deg:
        raise InputError("limits.alpha_min_deg", f"must be below limits.alpha_max_deg ({lim.alpha_min_deg:g} >= "
                         f"{lim.alpha_max_deg:g})")
    ctl = sc.controller
    if not kind.has_inner_loops and ctl.roll_time_constant_s is not None:
        raise InputError("controller.roll_time_constant_s", f"the {sc.plant} plant has no bank loop to design")
    from fwjsb.inner.attitude import check_placement, is_autopilot

    if not kind.has_inner_loops and is_autopilot(ctl.attitude):
        raise InputError("controller.attitude", f"the {sc.plant} plant has no attitude loops (it takes the paper's "
                         "tau and omega directly)")
    if kind.has_inner_loops:
        check_placement(ctl.attitude, ctl.inner_loops, ctl.elevator_mode)
    if kind.has_inner_loops and ctl.elevator_mode == "tau" and ctl.inner_loops == "jsbsim":
        raise InputError("controller.inner_loops", "jsbsim runs the theta elevator loop only; with elevator: tau use "
                         "inner_loops: python (or null)")
    from fwjsb.control.registry import LAWS
    from fwjsb.evaluation.metrics import METRIC_NAMES

    law = LAWS[ctl.law]
    if sc.plant not in law.plants:
        raise InputError("controller.law", f"{ctl.law} flies on plant: {' or '.join(law.plants)} only (it commands "
                         "throttle and bank, which the point-mass model does not have)")
    for side in ("max", "min", "drift"):
        for key in getattr(sc.expect, side) or {}:
            if key not in METRIC_NAMES and key not in law.metrics:
                owners = [name for name, other in LAWS.items() if key in other.metrics]
                raise InputError(f"expect.{side}.{key}", f"a metric of {', '.join(owners)} only; law {ctl.law} "
                                 "does not have it")
    if law.check is not None:
        law.check(sc)
    if sc.name.endswith(".incomplete"):
        raise InputError("name", "must not end in '.incomplete' (fwjsb marks unfinished runs that way)")
    from fwjsb.core.resources import aircraft_names

    if sc.aircraft not in aircraft_names():
        raise InputError("aircraft", f"unknown aircraft {sc.aircraft!r:.40} (shipped: {', '.join(aircraft_names())})")
    if kind.flies_all_uncertainty and sc.uncertainty != UncertaintySpec():
        from fwjsb.airframe.uncertainty_xml import check_fits

        check_fits(sc.airframe_xml())  # the uncertain airplane's copy must be writable from this file: say so now
    try:
        path = sc.path.build()
    except ValueError as e:
        raise InputError("path", str(e)) from None
    if path.length_m > MAX_PATH_LENGTH_M:
        raise InputError("path", f"is {path.length_m:.3g} m long; at most {MAX_PATH_LENGTH_M:.0e} m")
    s0 = sc.initial.s0_m
    if not path.closed and s0 is not None and s0 >= path.length_m:
        raise InputError("initial.s0_m", f"{s0:g} m is at or past the end of the path ({path.length_m:.0f} m long): "
                         "the flight would end at once")
    if not path.closed and not sc.controller.joins_at_s0:
        closest = path.closest_s(sc.initial.x_m, sc.initial.y_m)
        if closest >= path.length_m:
            raise InputError("initial", f"{sc.controller.law} joins the path at its closest point to initial x, y, "
                             f"which is its end ({path.length_m:.0f} m along it): the flight would end at once; start "
                             "elsewhere (initial.s0_m is the paper's law's)")
    elif not path.closed and s0 is None:
        closest = path.closest_s(sc.initial.x_m, sc.initial.y_m)
        if closest >= path.length_m:
            raise InputError("initial.s0_m", f"null starts at the closest point of the path to initial x, y, which "
                             f"is its end ({path.length_m:.0f} m along it): the flight would end at once; give s0_m "
                             "or start elsewhere")


# --- errors: pydantic's -> one located line ----------------------------------------------------------
def show_value(value) -> str:
    if isinstance(value, float):
        return repr(value)  # exactly: 7200.0001 must not print as 7200
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list | tuple):
        return f"a list of {len(value)}"
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def rebuild_controller_union() -> None:
    """After fwjsb.control.registry.register: the `controller` field takes the registered laws' blocks."""
    from pydantic.fields import FieldInfo

    Scenario.model_fields["controller"] = FieldInfo.from_annotated_attribute(
        _controller_union(), Field(default_factory=_default_controller))
    Scenario.model_rebuild(force=True)


def json_schema() -> dict:
    """The JSON Schema of a scenario file, for editors (`fwjsb schema`)."""
    schema = Scenario.model_json_schema()
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    schema["title"] = "fwjsb scenario"
    return schema


registry.ON_CHANGE.append(rebuild_controller_union)
