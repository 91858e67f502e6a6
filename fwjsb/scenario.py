"""Scenarios: one YAML document describes one flight.

`load_scenario(path)` reads a file (UTF-8, at most 1 MB, yaml.safe_load only, limited aliases), applies
`--set key=value` overrides, and returns a frozen `Scenario` with every default filled. Every mistake
is an `InputError` naming the file and the key: `scenarios/x.yaml: path.radius_m: must be > 0, got -3`.

Keys carry their units (airspeed_mps, bank_limit_deg); defaults are the paper's Sec. IV values where it
gives them. docs/scenarios.md lists every key.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Literal

import yaml

from fwjsb import paths
from fwjsb.errors import InputError
from fwjsb.schema import dump_record, load_record, spec

MAX_FILE_BYTES = 1_000_000  # a scenario is a few hundred bytes; anything this big is a mistake
MAX_ALIASES = 100  # YAML alias bombs expand a few bytes into gigabytes of structure
MAX_DEPTH = 20
DEFAULT_GUIDANCE_HZ = 40.0  # on JSBSim; see Scenario.guidance_rate_hz
MAX_STEPS = 20_000_000  # duration x rate: a 1-hour flight at 2 kHz is 7.2 M steps, well inside


# --- sections ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class InitialSpec:
    x_m: float = spec(10.0, ge=-1e5, le=1e5, doc="north position (paper: x0 = 10)")
    y_m: float = spec(-5.0, ge=-1e5, le=1e5, doc="east position (paper: y0 = -5)")
    altitude_m: float = spec(100.0, ge=0.0, le=5000.0, doc="altitude above the origin's ground")
    airspeed_mps: float = spec(13.0, gt=0.0, le=60.0, doc="true airspeed (paper: V0 = 1)")
    heading_deg: float = spec(0.0, ge=-360.0, le=360.0, doc="heading from north, clockwise (paper: 0)")
    gamma_deg: float = spec(0.0, ge=-45.0, le=45.0, doc="flight-path angle (paper: 8)")
    pitch_deg: float | None = spec(None, ge=-60.0, le=60.0, doc="pitch when not trimmed (default alpha 6 deg + gamma)")
    trimmed: bool = spec(True, doc="trim the 6-DOF airplane at this airspeed and gamma")
    throttle: float = spec(0.5, ge=0.0, le=1.0, doc="throttle when not trimmed")
    s0_m: float | None = spec(0.0, doc="virtual particle's start (paper: s0 = 0); null: closest point")


@dataclass(frozen=True)
class ReferencesSpec:
    airspeed_mps: float | None = spec(None, gt=0.0, le=60.0,
                                      doc="v_d; null: the paper's V_d = sqrt(m g / (cl_design c)), c = rho S / 2")
    cl_design: float | None = spec(None, gt=0.0, le=3.0,
                                   doc="C_L of the V_d formula (paper: 0.96); null: C_L at the best-L/D alpha")
    gamma_deg: float = spec(1.0, ge=-20.0, le=20.0, doc="gamma_d (paper: 1 deg)")
    altitude_hold_m: float | None = spec(None, ge=0.0, le=5000.0,
                                         doc="extension: gamma_d from the altitude error (null: the paper's constant)")
    altitude_gain_deg_per_m: float = spec(1.0, gt=0.0, le=20.0)
    gamma_limit_deg: float = spec(10.0, gt=0.0, le=30.0)


@dataclass(frozen=True)
class CirclePath:
    type: Literal["circle"] = "circle"
    centre_m: tuple[float, float] = spec((0.0, 0.0), ge=-1e5, le=1e5)
    radius_m: float = spec(20.0, gt=0.0, le=1e4, doc="paper: 20")
    clockwise: bool = spec(True, doc="clockwise seen from above (heading increases)")
    start_angle_deg: float = spec(0.0, ge=-360.0, le=360.0, doc="where s = 0, seen from the centre, from north")

    def build(self) -> paths.Path:
        return paths.Circle(self.centre_m[0], self.centre_m[1], self.radius_m, self.clockwise,
                            math.radians(self.start_angle_deg))


@dataclass(frozen=True)
class LinePath:
    type: Literal["line"] = "line"
    start_m: tuple[float, float] = spec((0.0, 0.0), ge=-1e5, le=1e5)
    heading_deg: float = spec(0.0, ge=-360.0, le=360.0)
    length_m: float = spec(2000.0, gt=0.0, le=1e6)

    def build(self) -> paths.Path:
        return paths.Line(self.start_m[0], self.start_m[1], math.radians(self.heading_deg), self.length_m)


@dataclass(frozen=True)
class FigureEightPath:
    type: Literal["figure_eight"] = "figure_eight"
    centre_m: tuple[float, float] = spec((0.0, 0.0), ge=-1e5, le=1e5)
    half_length_m: float = spec(200.0, gt=0.0, le=1e4, doc="tightest turn is about half_length / 4.8")
    heading_deg: float = spec(0.0, ge=-360.0, le=360.0, doc="tangent at the crossing")

    def build(self) -> paths.Path:
        return paths.FigureEight(self.centre_m[0], self.centre_m[1], self.half_length_m,
                                 math.radians(self.heading_deg))


@dataclass(frozen=True)
class WaypointsPath:
    type: Literal["waypoints"] = "waypoints"
    points_m: tuple[tuple[float, float], ...] = spec(((0.0, 0.0), (300.0, 0.0), (300.0, 300.0)),
                                                      ge=-1e5, le=1e5, max_items=1000)
    fillet_radius_m: float = spec(40.0, gt=0.0, le=1e4)

    def build(self) -> paths.Path:
        return paths.Waypoints(self.points_m, self.fillet_radius_m)


PATH_TYPES = {"circle": CirclePath, "line": LinePath, "figure_eight": FigureEightPath,
              "waypoints": WaypointsPath}
PathSpec = CirclePath | LinePath | FigureEightPath | WaypointsPath


@dataclass(frozen=True)
class GainsSpec:
    """Overrides of the law's gains (null: the mode's default; docs/practical-changes.md)."""

    k_v: float | None = spec(None, gt=0.0, le=1e4)
    k_gamma: float | None = spec(None, gt=0.0, le=1e4)
    k_theta1: float | None = spec(None, gt=0.0, le=1e4)
    k_theta2: float | None = spec(None, gt=0.0, le=1e4)
    k_s: float | None = spec(None, gt=0.0, le=1e4)
    k_omega: float | None = spec(None, gt=0.0, le=1e4)
    psi_a_deg: float | None = spec(None, gt=0.0, le=90.0)
    k_delta_per_m: float | None = spec(None, gt=0.0, le=100.0)


@dataclass(frozen=True)
class ChangesSpec:
    """Overrides of the practical changes (null: the mode's default)."""

    signed_thrust: bool | None = None
    alpha_from_lift_slope: bool | None = None
    turn_compensation: bool | None = None
    cross_term_weight: float | None = spec(None, ge=0.0, le=10.0)
    heading_gain: float | None = spec(None, ge=0.0, le=100.0)
    course_and_ground_speed: bool | None = None
    cross_track_integral: float | None = spec(None, ge=0.0, le=10.0)


@dataclass(frozen=True)
class ControllerSpec:
    law: Literal["flores"] = "flores"
    mode: Literal["paper", "practical"] = "paper"
    sign: Literal["exact", "tanh"] | None = spec(None, doc="null: exact in paper mode, tanh in practical")
    sign_epsilon: float = spec(0.05, gt=0.0, le=10.0)
    guidance_rate_hz: float | None = spec(None, gt=0.0, le=10000.0,
                                          doc="null: 40 Hz on JSBSim (where rate_hz allows), every step on the "
                                          "point-mass model")
    elevator: Literal["theta", "tau"] = spec("theta", doc="6-DOF: track theta_d, or realise the paper's tau")
    inner_loops: Literal["python", "jsbsim"] | None = spec(
        None, doc="6-DOF: the inner loops as JSBSim components inside fdm.run() (faster) or in Python between "
        "steps (the reference); the two fly identical series. null: jsbsim, or python with elevator: tau")
    gains: GainsSpec = spec(default_factory=GainsSpec)
    changes: ChangesSpec = spec(default_factory=ChangesSpec)


@dataclass(frozen=True)
class LimitsSpec:
    bank_deg: float = spec(45.0, gt=0.0, le=80.0)
    pitch_deg: float = spec(30.0, gt=0.0, le=80.0)
    throttle_min: float = spec(0.0, ge=0.0, le=1.0)
    throttle_max: float = spec(1.0, ge=0.0, le=1.0)
    thrust_max_n: float | None = spec(None, gt=0.0, le=1e5, doc="null: none (the paper)")
    alpha_min_deg: float | None = spec(None, ge=-90.0, le=90.0)
    alpha_max_deg: float | None = spec(None, ge=-90.0, le=90.0)


@dataclass(frozen=True)
class EnvironmentSpec:
    wind_ned_mps: tuple[float, float, float] = spec((0.0, 0.0, 0.0), ge=-50.0, le=50.0,
                                                    doc="air-mass velocity (north, east, down): where it blows TO")
    turbulence: Literal["none", "light", "moderate", "severe"] = "none"
    seed: int = spec(1, ge=0, le=2**31 - 1)
    psi_disturbance_amplitude: float = spec(0.0, ge=0.0, le=1000.0,
                                            doc="reduced plant: the paper's heading-rate disturbance (rad/s)")
    psi_disturbance_frequency_rad_s: float = spec(0.5, gt=0.0, le=1000.0)


@dataclass(frozen=True)
class FaultSpec:
    """When a flight is declared failed (fwjsb.faults)."""

    stall_time_s: float = spec(1.0, gt=0.0, le=60.0, doc="alpha past the stall angle this long")
    overspeed_mps: float = spec(35.0, gt=0.0, le=200.0)
    max_bank_deg: float = spec(85.0, gt=0.0, le=180.0)
    max_pitch_deg: float = spec(70.0, gt=0.0, le=90.0)
    max_body_rate_rad_s: float = spec(8.0, gt=0.0, le=100.0)
    max_cross_track_m: float = spec(500.0, gt=0.0, le=1e6, doc="divergence from the path")


@dataclass(frozen=True)
class ExpectSpec:
    after_s: float = spec(30.0, ge=0.0, doc="tracking metrics count from this time")
    max: dict | None = None
    min: dict | None = None
    fault: str | None = spec(None, doc="the fault the flight is expected to end with (null: none)")


@dataclass(frozen=True)
class Scenario:
    name: str
    description: str = ""
    plant: Literal["jsbsim", "reduced"] = "jsbsim"
    aircraft: str = "uav3kg"
    duration_s: float = spec(60.0, gt=0.0, le=7200.0,
                             doc="at most 2 h: a flight is held in memory (~53 kB per flight second at 120 Hz)")
    rate_hz: float = spec(120.0, ge=20.0, le=10000.0,
                          doc="plant rate; JSBSim at most 2000 Hz (below 20 Hz its integration is not trustworthy "
                          "for a 3 kg airplane's fast modes; above 2 kHz only the cost grows)")
    initial: InitialSpec = spec(default_factory=InitialSpec)
    references: ReferencesSpec = spec(default_factory=ReferencesSpec)
    path: PathSpec = spec(default_factory=CirclePath)
    controller: ControllerSpec = spec(default_factory=ControllerSpec)
    limits: LimitsSpec = spec(default_factory=LimitsSpec)
    environment: EnvironmentSpec = spec(default_factory=EnvironmentSpec)
    faults: FaultSpec = spec(default_factory=FaultSpec)
    expect: ExpectSpec = spec(default_factory=ExpectSpec)

    @property
    def steps(self) -> int:
        return int(round(self.duration_s * self.rate_hz))

    @property
    def guidance_rate_hz(self) -> float:
        """The rate the control law runs at (and the recorder records at).

        Default on JSBSim: 40 Hz, an autopilot's guidance rate (PX4 runs L1/TECS at 50 Hz), chosen by
        measurement (benchmarks/guidance_rate.py, README): every shipped scenario's cross-track RMS is within
        3 % of its value at 120 Hz, where 20 Hz costs up to 8 % and 10 Hz up to 19 % (the bank command is held
        longer between updates). The inner loops stay at rate_hz. On the point-mass model the law runs every
        step: the exact-sign law is a continuous-time result (docs/paper-choices.md).
        """
        if self.controller.guidance_rate_hz is not None:
            return self.controller.guidance_rate_hz
        ratio = self.rate_hz / DEFAULT_GUIDANCE_HZ
        if self.plant == "jsbsim" and abs(ratio - round(ratio)) < 1e-9:
            return DEFAULT_GUIDANCE_HZ
        return self.rate_hz

    @property
    def inner_loops(self) -> str:
        """Where the 6-DOF inner loops run. Default: inside JSBSim, as the components of the aircraft's
        `fwjsb inner loops` system: the same series as the Python loops, bit for bit
        (tests/test_inner_loops_fcs.py), and a faster closed loop (benchmarks/step_rate.py). Except with
        `elevator: tau`, whose torque loop exists only in Python."""
        if self.controller.inner_loops is not None:
            return self.controller.inner_loops
        return "python" if self.controller.elevator == "tau" else "jsbsim"

    def to_dict(self) -> dict:
        return dump_record(self)


# --- loading ----------------------------------------------------------------------------------------
class _Loader(yaml.SafeLoader):
    """yaml.SafeLoader that also reads 1e3 and 1.0e-3 as numbers (YAML 1.2; PyYAML's 1.1 wants 1.0e+3)."""


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
    |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
    |\.[0-9_]+(?:[eE][-+][0-9]+)?
    |[-+]?\.(?:inf|Inf|INF)
    |\.(?:nan|NaN|NAN))$""", re.X),
    list("-+0123456789."))


def _load_path(data, where: str):
    if data is None:
        raise InputError(where, "missing (required: a mapping with a type)")
    if not isinstance(data, dict):
        raise InputError(where, f"must be a mapping with a type, got {data!r:.40}")
    kind = data.get("type", "circle")
    if not isinstance(kind, str) or kind not in PATH_TYPES:
        raise InputError(f"{where}.type", f"must be one of {', '.join(PATH_TYPES)}, got {kind!r:.40}")
    return load_record(PATH_TYPES[kind], data, where)


def _check_depth(node, depth=0, seen=None):
    """Refuse deep nesting. Each container is visited once: aliases share them, and walking every alias
    of an alias bomb would take exponential time."""
    if depth > MAX_DEPTH:
        raise InputError("document", f"nested deeper than {MAX_DEPTH} levels")
    seen = set() if seen is None else seen
    if isinstance(node, dict | list):
        if id(node) in seen:
            return
        seen.add(id(node))
        for v in node.values() if isinstance(node, dict) else node:
            _check_depth(v, depth + 1, seen)


def parse_yaml_text(raw: bytes) -> object:
    """Bytes -> YAML data, refusing what a scenario never needs (big files, alias bombs, bad bytes)."""
    if len(raw) > MAX_FILE_BYTES:
        raise InputError("document", f"file is {len(raw)} bytes; a scenario may be at most {MAX_FILE_BYTES}")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as e:
        raise InputError("document", f"not UTF-8 text (byte 0x{raw[e.start]:02x} at offset {e.start})") from None
    try:
        aliases = sum(isinstance(ev, yaml.AliasEvent) for ev in yaml.parse(text, Loader=_Loader))
        if aliases > MAX_ALIASES:
            raise InputError("document", f"{aliases} YAML aliases; at most {MAX_ALIASES} are allowed")
        data = yaml.load(text, Loader=_Loader)  # noqa: S506 - a SafeLoader subclass
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark else "document"
        problem = getattr(e, "problem", None) or str(e).splitlines()[0]
        raise InputError(where, f"YAML syntax error: {problem}") from None
    except RecursionError:
        raise InputError("document", f"nested deeper than {MAX_DEPTH} levels") from None
    _check_depth(data)
    return data


def apply_overrides(data: dict, overrides: list[str]) -> dict:
    """`--set a.b=value`: value parsed as a YAML scalar (never evaluated)."""
    for item in overrides:
        if "=" not in item:
            raise InputError("--set", f"expected key=value, got {item!r}")
        key, text = item.split("=", 1)
        parts = key.strip().split(".")
        if not all(re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", p) for p in parts):
            raise InputError("--set", f"not a dotted key: {key!r}")
        try:
            value = yaml.load(text, Loader=_Loader) if text.strip() else None  # noqa: S506 (safe)
        except yaml.YAMLError:
            raise InputError(f"--set {key}", f"not a YAML value: {text!r}") from None
        if isinstance(value, dict | list) and len(str(value)) > 10000:
            raise InputError(f"--set {key}", "value too large")
        node = data
        for p in parts[:-1]:
            child = node.get(p)
            if child is None:
                child = node[p] = {}
            if not isinstance(child, dict):
                raise InputError(f"--set {key}", f"{p} is not a mapping")
            node = child
        node[parts[-1]] = value
    return data


def scenario_from_data(data, where_file: str = "") -> Scenario:
    try:
        if not isinstance(data, dict):
            raise InputError("document", f"must be a mapping of keys to values, got {type(data).__name__}")
        data = dict(data)
        path_data = data.pop("path", None)
        if "name" not in data:
            raise InputError("name", "missing (required)")
        sc = load_record(Scenario, data)
        path = _load_path(path_data, "path")
        sc = replace(sc, path=path)
        try:
            path.build()
        except ValueError as e:
            raise InputError("path", str(e)) from None
        _check_consistency(sc)
        return sc
    except InputError as e:
        if where_file:
            raise InputError(f"{where_file}: {e.where}", e.what) from None
        raise


def _check_consistency(sc: Scenario) -> None:
    if not re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9_.-]{0,63}", sc.name):
        raise InputError("name", f"must be 1-64 letters, digits, '-', '_' or '.', got {sc.name!r:.40}")
    if sc.plant == "jsbsim" and sc.rate_hz > 2000:
        raise InputError("rate_hz", f"JSBSim runs at most 2000 Hz, got {sc.rate_hz:g}")
    if sc.steps > MAX_STEPS:
        raise InputError("duration_s", f"duration x rate = {sc.steps} steps; at most {MAX_STEPS}")
    env = sc.environment
    if sc.plant == "reduced" and (any(env.wind_ned_mps) or env.turbulence != "none"):
        key = "environment.wind_ned_mps" if any(env.wind_ned_mps) else "environment.turbulence"
        raise InputError(key, "the point-mass plant (eq. model_lateral) has no air mass; use plant: jsbsim")
    if sc.plant == "jsbsim" and env.psi_disturbance_amplitude:
        raise InputError("environment.psi_disturbance_amplitude", "the paper's heading-rate disturbance acts on the "
                         "point-mass plant only; on jsbsim use wind or turbulence")
    if sc.limits.throttle_min >= sc.limits.throttle_max:
        raise InputError("limits.throttle_min", "must be below limits.throttle_max")
    g = sc.controller.guidance_rate_hz
    if g is not None and (g > sc.rate_hz or abs(sc.rate_hz / g - round(sc.rate_hz / g)) > 1e-9):
        raise InputError("controller.guidance_rate_hz", f"must divide rate_hz = {sc.rate_hz:g}, got {g:g}")
    from fwjsb.metrics import METRIC_NAMES

    for bound in ("max", "min"):
        table = getattr(sc.expect, bound) or {}
        for key, value in table.items():
            if key not in METRIC_NAMES:
                import difflib

                close = difflib.get_close_matches(str(key), METRIC_NAMES, n=1)
                hint = f" (did you mean {close[0]}?)" if close else ""
                raise InputError(f"expect.{bound}.{key}", f"unknown metric{hint}")
            if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
                raise InputError(f"expect.{bound}.{key}", f"must be a finite number, got {value!r:.40}")
    from fwjsb.faults import FAULT_NAMES

    if sc.expect.fault is not None and sc.expect.fault not in FAULT_NAMES:
        raise InputError("expect.fault", f"must be one of {', '.join(FAULT_NAMES)} or null, got {sc.expect.fault!r}")
    from fwjsb.resources import aircraft_names

    if sc.aircraft not in aircraft_names():
        raise InputError("aircraft", f"unknown aircraft {sc.aircraft!r} (shipped: {', '.join(aircraft_names())})")


def load_scenario(path: str | Path, overrides: list[str] | None = None) -> Scenario:
    p = Path(path)
    try:
        if not p.is_file():
            raise InputError("", "no such scenario file")
        if p.stat().st_size > MAX_FILE_BYTES:
            raise InputError("document", f"file is {p.stat().st_size} bytes; a scenario may be at most "
                             f"{MAX_FILE_BYTES}")
        data = parse_yaml_text(p.read_bytes())
        if overrides:
            if not isinstance(data, dict):
                raise InputError("document", "must be a mapping of keys to values")
            data = apply_overrides(data, overrides)
    except InputError as e:
        raise InputError(f"{p}: {e.where}" if e.where else str(p), e.what) from None
    return scenario_from_data(data, str(p))


def dump_scenario(sc: Scenario) -> str:
    return yaml.safe_dump(sc.to_dict(), sort_keys=False)
