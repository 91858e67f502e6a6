"""The loop: `run(scenario) -> Flight`, a pure function of a picklable Scenario.

Plant (JSBSim or the paper's point-mass model) -> ReducedState -> law -> Command -> plant, with the law at
`controller.guidance_rate_hz` and the plant (and, on JSBSim, the inner loops) at `rate_hz`. The law is whichever
`controller.law` names (fwjsb/control/registry.py): this file knows none of them. No global state: thousands of
flights can run in worker processes.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from operator import itemgetter

import pandas as pd

from fwjsb.airframe import Airframe, load_airframe
from fwjsb.control import registry
from fwjsb.control.law import LawSetup, altitude_demand_m
from fwjsb.errors import FlightFault, TrimError
from fwjsb.faults import FaultMonitor
from fwjsb.metrics import compute_metrics
from fwjsb.paths import Path, track_errors
from fwjsb.plants.factory import PLANTS, make_plant
from fwjsb.recorder import COLUMNS, MEASURED_COLUMNS, Recorder, common_row
from fwjsb.scenario import Scenario
from fwjsb.states import Command


@dataclass(frozen=True)
class FaultRecord:
    name: str
    detail: str
    t_s: float


@dataclass
class Flight:
    scenario: Scenario
    frame: pd.DataFrame
    metrics: dict
    status: str  # "completed", "path_complete" (an open path's end reached), "fault" or "interrupted"
    fault: FaultRecord | None
    path: Path
    airspeed_ref_mps: float
    trim: object | None = None


def design_airspeed_mps(scenario: Scenario, airframe: Airframe) -> float:
    """v_d: given, or the paper's V_d = sqrt(m g / (C_L c)) with c = rho S / 2 (Sec. IV).

    The paper's C_L is 0.96; with a realistic lift slope that is the edge of the stall, not the best-L/D
    alpha of 6 deg it claims. By default C_L is the aircraft's C_L at its best-L/D alpha
    (docs/paper-choices.md).
    """
    ref = scenario.references
    if ref.airspeed_mps is not None:
        return ref.airspeed_mps
    cl = ref.cl_design
    if cl is None:
        cl = float(airframe.cl_static(airframe.best_lift_to_drag_alpha_rad()))
    return airframe.level_flight_airspeed_mps(cl)


def make_sensors(sc: Scenario, dt_s: float):
    """The sensor layer between the plant and the law (fwjsb/sensors.py), None when the law reads the truth. Its
    seed is sensors.seed, or one derived from environment.seed (so a sweep's flights differ in both)."""
    config = sc.sensors.config()
    if config is None:
        return None
    from fwjsb.sensors import Sensors

    seed = sc.sensors.seed if sc.sensors.seed is not None else sc.environment.seed + 1_000_003
    return Sensors(config, seed, dt_s)


def _one_line_summary(e: BaseException) -> str:
    text = " ".join(str(e).split())
    return f"{type(e).__name__}: {text[:300]}" if text else type(e).__name__


def run(scenario: Scenario, on_progress: Callable[[float], None] | None = None,
        should_stop: Callable[[], bool] | None = None) -> Flight:
    """Fly the scenario. Faults end the flight early; the recorded part is returned either way."""
    sc = scenario
    wall0 = time.perf_counter()
    airframe = load_airframe(str(sc.airframe_xml()))
    path = sc.path.build()
    v_ref = design_airspeed_mps(sc, airframe)
    guidance_hz = sc.guidance_rate_hz
    substeps = max(1, int(round(sc.rate_hz / guidance_hz)))
    n_guidance = sc.guidance_steps
    law = registry.get(sc.controller.law)
    status, fault, trim, ctl, path_complete_t = "completed", None, None, None, None
    recorder = Recorder(n_guidance)  # replaced by one with the law's columns once the law is built
    loop0 = None  # when the guidance loop started (after JSBSim's load and trim)
    try:
        dt = substeps / sc.rate_hz
        ctl = law.build(LawSetup(sc, airframe, path, v_ref, dt))
        sensors = make_sensors(sc, dt)  # None: the law reads the truth
        recorder = Recorder(n_guidance, COLUMNS + tuple(ctl.diagnostics._fields)
                            + (MEASURED_COLUMNS if sensors is not None else ()))
        checked = itemgetter(*(Command._fields.index(f) for f in registry.COMMAND_FIELDS[law.command]))
        monitor = FaultMonitor(sc.faults, airframe.stall_alpha_rad, dt)
        try:
            plant, trim = make_plant(sc, airframe, throttle_direct=law.command == "attitude")
        except TrimError as e:
            raise FlightFault("trim_failure", e.what, 0.0) from None
        step_fault = PLANTS[sc.plant].step_fault
        path_end = None if path.closed else path.length_m  # an open path ends; a closed one loops
        progress_every = max(1, n_guidance // 100)
        first = plant.observe()
        if sensors is not None:
            sensors.reset(first, plant.wind_ned_mps())
            first = sensors.measure(first, plant.wind_ned_mps())
        ctl.reset(first)
        loop0 = time.perf_counter()
        for k in range(n_guidance):
            if should_stop is not None and should_stop():
                status = "interrupted"
                break
            st = plant.observe()  # the truth: recorded, and what the fault monitor judges
            meas = sensors.measure(st, plant.wind_ned_mps()) if sensors is not None else st
            out = ctl.step(meas)
            cmd = out.command
            if sensors is not None:  # the inner loops run on the same estimate and gyros as the law
                plant.set_sensor_errors(meas.phi_rad - st.phi_rad, meas.theta_rad - st.theta_rad,
                                        meas.p_rad_s - st.p_rad_s, meas.q_rad_s - st.q_rad_s, meas.r_rad_s - st.r_rad_s)
            plant.apply(cmd)
            row = (*common_row(st, cmd, plant.actuators, v_ref, out.gamma_ref_rad, plant.power_state()),
                   *out.diagnostics)
            recorder.append(row if sensors is None else (*row, *meas[1:16]))
            monitor.check(st, checked(cmd), out.cross_track_m, plant.on_ground())
            if path_end is not None and out.path_s_m >= path_end:  # the law reached the end: nothing left to fly
                status, path_complete_t = "path_complete", st.t_s
                break
            if not plant.advance(substeps):
                raise FlightFault(step_fault, "the plant refused to step", plant.t_s)
            if on_progress is not None and k % progress_every == 0:
                on_progress(k / n_guidance)
    except FlightFault as f:
        status, fault = "fault", FaultRecord(f.name, f.detail, f.t_s)
    except Exception as e:  # noqa: BLE001 - a bug or a numerical failure mid-flight: a named fault, flight kept
        status, fault = "fault", FaultRecord("internal_error", _one_line_summary(e), recorder.last_t_s())
    loop_wall = time.perf_counter() - loop0 if loop0 is not None else 0.0
    frame = recorder.frame()
    # The common tracking errors, from the recorded position and the path's geometry (the same for every law)
    frame["path_s_m"], frame["cross_track_m"] = track_errors(path, frame["x_m"].to_numpy(), frame["y_m"].to_numpy())
    try:
        for name, column in (ctl.flight_columns(frame) if ctl is not None else {}).items():
            frame[name] = column  # in place: the recorded columns are not copied
    except Exception as e:  # noqa: BLE001 - the flight is kept; its diagnostics are missing
        if fault is None:
            status, fault = "fault", FaultRecord("internal_error", _one_line_summary(e), recorder.last_t_s())
    wall = time.perf_counter() - wall0
    limits = (sc.limits.throttle_min, sc.limits.throttle_max) if PLANTS[sc.plant].has_motor else None
    h0 = float(frame["h_m"].iloc[0]) if len(frame) else sc.initial.altitude_m
    metrics = compute_metrics(frame, sc.expect.after_s, math.radians(sc.limits.bank_deg),
                              airframe.stall_speed_mps(), limits, wall, sc.expect.settle_band_m,
                              last_row_flown=status != "path_complete",
                              altitude_ref_m=altitude_demand_m(sc.references, h0, v_ref, frame["t_s"].to_numpy()))
    own_metrics = {}
    try:
        own_metrics = ctl.flight_metrics(frame, metrics) if ctl is not None and len(frame) else {}
    except Exception as e:  # noqa: BLE001 - the flight is kept; the law's own metrics are missing
        if fault is None:
            status, fault = "fault", FaultRecord("internal_error", _one_line_summary(e), recorder.last_t_s())
    metrics.update(own_metrics)
    for name in law.metrics:
        metrics.setdefault(name, math.nan)
    metrics["law"] = sc.controller.law
    metrics["fault"] = fault.name if fault else None
    metrics["fault_detail"] = fault.detail if fault else None
    metrics["fault_t_s"] = fault.t_s if fault else None
    metrics["status"] = status
    metrics["loop_wall_time_s"] = loop_wall  # of wall_time_s, the part spent in the loop (no load, trim, metrics)
    metrics["airspeed_ref_mps"] = v_ref
    metrics["path_complete_t_s"] = path_complete_t  # when the law reached an open path's end (null: never)
    wind = sc.environment.wind_vector_ned_mps
    metrics["wind_to_ned_mps"] = list(wind)  # where the air goes TO (JSBSim's and wind_ned_mps's convention)
    metrics["wind_speed_mps"] = math.hypot(wind[0], wind[1])
    metrics["wind_from_deg"] = math.degrees(math.atan2(-wind[1], -wind[0])) % 360.0 if any(wind[:2]) else None
    return Flight(sc, frame, metrics, status, fault, path, v_ref, trim)
