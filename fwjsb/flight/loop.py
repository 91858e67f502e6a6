"""The loop: `run(scenario) -> Flight`, a pure function of a picklable Scenario.

Plant (JSBSim or the paper's point-mass model) -> ReducedState -> law -> Command -> plant, with the law at
`controller.guidance_rate_hz` and the plant (and, on JSBSim, the inner loops) at `rate_hz`. The law is whichever
`controller.law` names (fwjsb/control/registry.py): this file knows none of them. No global state: thousands of
flights can run in worker processes.
"""

from __future__ import annotations

import contextlib
import math
import numbers
import time
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from operator import itemgetter

import numpy as np
import pandas as pd

from fwjsb.airframe.model import load_airframe
from fwjsb.control import registry
from fwjsb.control.law import LawSetup
from fwjsb.control.references import altitude_demand_m, design_airspeed_mps
from fwjsb.core import interrupts
from fwjsb.core.errors import FlightFault, TrimError
from fwjsb.core.paths import Path, track_errors
from fwjsb.core.states import Command
from fwjsb.evaluation.faults import FaultMonitor
from fwjsb.evaluation.metrics import compute_metrics
from fwjsb.flight.recorder import COLUMNS, MEASURED_COLUMNS, Recorder, common_row
from fwjsb.plants.factory import PLANTS, make_plant
from fwjsb.scenario.schema import Scenario

TRACK_COLUMNS = ("path_s_m", "cross_track_m")  # after the flight, from the recorded positions (core.paths.track_errors)
_UNTRUSTED = ("non_finite", "jsbsim_run_failed", "internal_error")  # faults after which a JSBSim model is not reused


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


def make_sensors(sc: Scenario, dt_s: float):
    """The sensor layer between the plant and the law (fwjsb/sensors/models.py), None when the law reads the truth. Its
    seed is sensors.seed, or one derived from environment.seed (so a sweep's flights differ in both)."""
    config = sc.sensors.config()
    if config is None:
        return None
    from fwjsb.sensors.models import Sensors

    seed = sc.sensors.seed if sc.sensors.seed is not None else sc.environment.seed + 1_000_003
    return Sensors(config, seed, dt_s, events=sc.sensors.sensor_events())


@contextlib.contextmanager
def _no_fragmentation_warning():
    """The recorder's frame holds each column in its own block on purpose (no copy of the recording); pandas warns
    about 'a highly fragmented frame' when columns are added to one of 100 or more (a flight with the filter's)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", pd.errors.PerformanceWarning)
        yield


def _one_line_summary(e: BaseException) -> str:
    text = " ".join(str(e).split())
    return f"{type(e).__name__}: {text[:300]}" if text else type(e).__name__


class FlightLoop:
    """One flight, one guidance step at a time: what `run` drives to the end, and what an outside controller (a
    learned policy, a co-simulation) drives step by step.

        loop = FlightLoop(scenario)            # the scenario's law decides each step
        first = loop.reset()                   # load, trim, the first observed (true) state
        while not loop.done:
            loop.step()                        # or loop.step(command) with FlightLoop(sc, commands="attitude")
        flight = loop.finish()                 # the same Flight as run(scenario), bit for bit

    `commands=None`: the scenario's `controller.law` chooses every command. `commands="attitude"` (throttle, pitch,
    bank: Command.attitude) or `"paper"` (thrust, pitch, torque, yaw rate: Command.paper): step(command) flies the
    caller's command and the law is not built; the law's diagnostics columns are then absent. Either way the fault
    monitor, the recorder and the metrics are those of `run`.
    """

    def __init__(self, scenario: Scenario, commands: str | None = None):
        if commands not in (None, "paper", "attitude"):
            raise ValueError(f"commands must be None, 'paper' or 'attitude', got {commands!r}")
        if not isinstance(scenario, Scenario):
            raise TypeError("FlightLoop takes a Scenario (fwjsb.load makes one from a file, a name or a dict), got "
                            f"{'None' if scenario is None else type(scenario).__name__}")
        sc = self.scenario = scenario
        self.commands = commands
        self.law = registry.get(sc.controller.law)
        self.family = commands or self.law.command
        self.status, self.fault, self.trim, self.ctl = "completed", None, None, None
        self.path_complete_t = None
        self.state = self.measured = None  # the last observed true state, and what the law read (sensors on)
        self.output = None  # the law's last LawOutput (None when the caller commands)
        self.steps_done = 0
        self._started = False  # reset() was called (whether or not the set-up succeeded)
        self._observed = None  # the coming step's (state, measured), once observe() has read them
        self._wall0 = time.perf_counter()
        self._loop0 = None  # when the guidance loop started (after JSBSim's load and trim)
        self._finished = None
        self.airframe = load_airframe(str(sc.airframe_xml()))
        self.path = sc.path.build()
        self.v_ref = design_airspeed_mps(sc, self.airframe)
        self.substeps = max(1, int(round(sc.rate_hz / sc.guidance_rate_hz)))
        self.n_guidance = sc.guidance_steps
        self.dt_s = self.substeps / sc.rate_hz
        self.recorder = Recorder(0, post=TRACK_COLUMNS)  # no rows yet: replaced once the law is built (reset)

    @property
    def done(self) -> bool:
        """The flight has ended: its steps flown, a fault, an open path's end, or an interruption."""
        return self.status != "completed" or self.steps_done >= self.n_guidance

    @property
    def t_s(self) -> float:
        return self.plant.t_s if self.state is not None else 0.0

    @interrupts.interruptible
    def reset(self):
        """Build the law, the sensors and the plant (load and trim); return the first observed true state (None if
        the flight faulted in its set-up: see .fault)."""
        if self._started:
            raise RuntimeError("reset() once per loop: make a new FlightLoop for another flight")
        self._started = True
        sc, law = self.scenario, self.law
        try:
            if self.commands is None:
                # the law's own copy of the scenario: what it does to it cannot change how its flight is judged
                setup = LawSetup(sc.model_copy(deep=True), self.airframe, self.path, self.v_ref, self.dt_s)
                self.ctl = law.build(setup)
            self.sensors = make_sensors(sc, self.dt_s)  # None: the law reads the truth
            diagnostics = tuple(self.ctl.diagnostics._fields) if self.ctl is not None else ()
            recorded = COLUMNS + diagnostics + ((*MEASURED_COLUMNS, *self.sensors.columns) if self.sensors is not None
                                                else ())
            # the law's post-flight columns, if it names them, get their rows in the recording (recorder.py); a name
            # of a recorded column gets none (flight_columns may not replace a recorded column: finish refuses it)
            named = getattr(self.ctl, "flight_column_names", ())
            named = (named,) if isinstance(named, str) else tuple(dict.fromkeys(named))
            post = (*TRACK_COLUMNS, *(n for n in named if n not in recorded and n not in TRACK_COLUMNS))
            self.recorder = Recorder(self.n_guidance, recorded, post)
            self._checked = itemgetter(*(Command._fields.index(f) for f in registry.COMMAND_FIELDS[self.family]))
            self.monitor = FaultMonitor(sc.faults, self.airframe.stall_alpha_rad, self.dt_s)
            try:
                self.plant, self.trim = make_plant(sc, self.airframe, throttle_direct=self.family == "attitude")
            except TrimError as e:
                raise FlightFault("trim_failure", e.what, 0.0) from None
            self._step_fault = PLANTS[sc.plant].step_fault
            self._path_end = None if self.path.closed else self.path.length_m  # an open path ends; a closed one loops
            first = self.plant.observe()
            if self.sensors is not None:
                self.sensors.reset(first, self.plant.wind_ned_mps())
                first = self.sensors.measure(first, self.plant.wind_ned_mps())
            if self.ctl is not None:
                self.ctl.reset(first)
            self._s_hint = None
            self._loop0 = time.perf_counter()
            return first
        except FlightFault as f:
            self.status, self.fault = "fault", FaultRecord(f.name, f.detail, f.t_s)
        except BaseException as e:  # noqa: BLE001 - a bug or a numerical failure: a named fault, what was set up kept
            self._user_code_failed(e, at_t_s=0.0)
        return None

    @interrupts.interruptible
    def step(self, command: Command | None = None):
        """One guidance period: observe, decide (the law, or `command`), record, check the faults, advance the plant.
        Returns the true state it observed (what the row records); ends the flight (.done) on a fault or an open
        path's end."""
        if not self._started or self.done:
            self._check_started("step()")
            raise RuntimeError(f"the flight has ended ({self.status}): finish() it")
        if (command is None) != (self.commands is None):
            raise ValueError("step(command) needs FlightLoop(..., commands='attitude' or 'paper'); step() lets the "
                             "scenario's law decide" if command is not None else "this loop flies your commands: "
                             "pass step(command)")
        plant, sensors = self.plant, self.sensors
        try:
            st, meas = self._observed if self._observed is not None else self.observe()
            self._observed = None
            if command is None:
                out = self.output = self.ctl.step(meas)
                cmd, gamma_ref, cross_track, path_s, diagnostics = (out.command, out.gamma_ref_rad, out.cross_track_m,
                                                                    out.path_s_m, out.diagnostics)
            else:
                cmd, gamma_ref, diagnostics = command, math.nan, ()
                path_s = self._s_hint = self.path.closest_s(st.x_m, st.y_m, s_hint=self._s_hint)
                cross_track = self.path.frenet(path_s, st.x_m, st.y_m)[1]
            if sensors is not None:  # the inner loops run on the same estimate and gyros as the law
                plant.set_sensor_errors(meas.phi_rad - st.phi_rad, meas.theta_rad - st.theta_rad,
                                        meas.p_rad_s - st.p_rad_s, meas.q_rad_s - st.q_rad_s, meas.r_rad_s - st.r_rad_s)
            plant.apply(cmd)
            row = (*common_row(st, cmd, plant.actuators, self.v_ref, gamma_ref, plant.power_state()), *diagnostics)
            self.recorder.append(row if sensors is None else (*row, *meas[1:16], *sensors.nav_row()))
            self.steps_done += 1
            self.monitor.check(st, self._checked(cmd), cross_track, plant.ground_contact())
            if self._path_end is not None and path_s >= self._path_end:  # the end reached: nothing left to fly
                self.status, self.path_complete_t = "path_complete", st.t_s
                return st
            if not plant.advance(self.substeps):
                raise FlightFault(self._step_fault, "the plant refused to step", plant.t_s)
        except FlightFault as f:
            self.status, self.fault = "fault", FaultRecord(f.name, f.detail, f.t_s)
        except BaseException as e:  # noqa: BLE001 - a bug or a numerical failure mid-flight: a named fault, flight
            # kept
            self._user_code_failed(e, at_t_s=self.recorder.last_t_s())
        return self.state

    def observe(self):
        """(true state, measured state) at the start of the coming step: what the row records and what the law (or
        the caller deciding this step's command) reads. Observed once per step, however often it is asked."""
        if self._observed is None:
            self._check_started("observe()")
            if self._loop0 is None:  # reset() ended in a fault: there is no plant to observe
                raise RuntimeError(f"the flight ended in its set-up ({self.fault.name}): nothing to observe")
            st = self.plant.observe()  # the truth: recorded, and what the fault monitor judges
            meas = self.sensors.measure(st, self.plant.wind_ned_mps()) if self.sensors is not None else st
            self.state, self.measured = st, meas
            self._observed = (st, meas)
        return self._observed

    def _check_started(self, what: str) -> None:
        if not self._started:
            raise RuntimeError(f"{what} before reset(): reset() the loop first (it loads and trims the airplane)")

    def interrupt(self) -> None:
        """End the flight here (Ctrl-C): finish() keeps what was flown, with status "interrupted"."""
        if self.status == "completed":
            self.status = "interrupted"

    def running_metrics(self) -> dict:
        """The common metrics of the rows flown so far (fwjsb/evaluation/metrics.py): O(rows), for occasional use."""
        self._check_started("running_metrics()")
        self._track_columns()
        return self._metrics(self.recorder.arrays(), wall=time.perf_counter() - self._wall0)

    def _track_columns(self) -> None:
        """The common tracking errors, from the recorded position and the path's geometry (the same for every law),
        into the recording's post-flight rows."""
        arrays = self.recorder.arrays()
        s, e = track_errors(self.path, arrays["x_m"], arrays["y_m"])
        self.recorder.set_post("path_s_m", s)
        self.recorder.set_post("cross_track_m", e)

    def _metrics(self, columns: dict[str, np.ndarray], wall: float) -> dict:
        sc = self.scenario
        limits = (sc.limits.throttle_min, sc.limits.throttle_max) if PLANTS[sc.plant].has_motor else None
        t, h = columns["t_s"], columns["h_m"]
        h0 = float(h[0]) if len(h) else sc.initial.altitude_m
        return compute_metrics(columns, sc.expect.after_s, math.radians(sc.limits.bank_deg),
                               self.airframe.stall_speed_mps(), limits, wall, sc.expect.settle_band_m,
                               last_row_flown=self.status != "path_complete",
                               altitude_ref_m=altitude_demand_m(sc.references, h0, self.v_ref, t),
                               closed_length_m=float(self.path.length_m) if self.path.closed else None)

    def finish(self) -> Flight:
        """The Flight: the recorded frame with its post-flight columns, and the metrics. Once per loop."""
        if self._finished is not None:
            return self._finished
        self._check_started("finish()")
        sc, ctl = self.scenario, self.ctl
        loop_wall = time.perf_counter() - self._loop0 if self._loop0 is not None else 0.0
        recorder = self.recorder
        try:
            self._track_columns()
        except Exception as e:  # noqa: BLE001 - the flight is kept; its track errors are missing (NaN)
            self._user_code_failed(e, at_t_s=self.recorder.last_t_s())
        frame = recorder.frame()
        unnamed = self._law_columns(frame)
        frame = recorder.frame()  # again: one block over the recording, the law's columns now filled
        with _no_fragmentation_warning():
            for name, values in unnamed.items():
                frame[name] = values
        metrics = self._metrics(recorder.arrays(), wall=time.perf_counter() - self._wall0)
        own_metrics = self._law_metrics(frame, metrics) if ctl is not None and len(frame) else {}
        metrics.update(own_metrics)  # only names that are not the judge's (_law_metrics refuses those)
        for name in (self.law.metrics if ctl is not None else ()):
            metrics.setdefault(name, math.nan)
        fault = self.fault
        metrics["law"] = sc.controller.law if self.commands is None else f"external ({self.commands})"
        metrics["fault"] = fault.name if fault else None
        metrics["fault_detail"] = fault.detail if fault else None
        metrics["fault_t_s"] = fault.t_s if fault else None
        metrics["status"] = self.status
        metrics["loop_wall_time_s"] = loop_wall  # of wall_time_s, the part spent in the loop (no load, trim, metrics)
        metrics["airspeed_ref_mps"] = self.v_ref
        metrics["path_complete_t_s"] = self.path_complete_t  # when the law reached an open path's end (null: never)
        wind = sc.environment.wind_vector_ned_mps
        metrics["wind_to_ned_mps"] = list(wind)  # where the air goes TO (JSBSim's and wind_ned_mps's convention)
        metrics["wind_speed_mps"] = math.hypot(wind[0], wind[1])
        metrics["wind_from_deg"] = math.degrees(math.atan2(-wind[1], -wind[0])) % 360.0 if any(wind[:2]) else None
        plant = getattr(self, "plant", None)
        if hasattr(plant, "release") and self.done and (fault is None or fault.name not in _UNTRUSTED):
            # its JSBSim model may fly the next flight of this process (plants/jsbsim/loaded_models.py); not while
            # the loop may still be stepped (finish() asked for mid-flight)
            plant.release()
        self._finished = Flight(sc, frame, metrics, self.status, fault, self.path, self.v_ref, self.trim)
        return self._finished

    @interrupts.interruptible
    def _law_columns(self, frame: pd.DataFrame) -> dict[str, np.ndarray]:
        """The law's post-flight columns (Controller.flight_columns): the named ones into their reserved rows, the
        others returned. A law that fails here, or adds a column the flight records, faults the flight (kept)."""
        ctl, recorder, unnamed = self.ctl, self.recorder, {}
        try:
            for name, column in (ctl.flight_columns(frame) if ctl is not None else {}).items():
                if name in frame.columns and name not in recorder.post[len(TRACK_COLUMNS):]:
                    raise ValueError(f"flight_columns returned {name!r:.40}, a column the flight records: it may only "
                                     "add columns")
                values = np.asarray(column)  # by position, named or not (a Series' index is not the rows')
                if values.shape != (len(frame),):
                    raise ValueError(f"flight_columns' {name!r:.40} has shape {values.shape}, not the flight's "
                                     f"{len(frame)} rows")
                if name in recorder.post:
                    recorder.set_post(name, values.astype(float))  # its reserved row: numbers
                else:
                    unnamed[name] = values
        except BaseException as e:  # noqa: BLE001 - the flight is kept; its diagnostics are missing
            self._user_code_failed(e, at_t_s=self.recorder.last_t_s())
            return {}
        return unnamed

    @interrupts.interruptible
    def _law_metrics(self, frame: pd.DataFrame, common: dict) -> dict[str, float]:
        """The law's own metrics (Controller.flight_metrics), checked: a mapping of new names to numbers. The judge's
        metrics are the common ones, computed the same way for every law (fwjsb/evaluation/metrics.py): a law that
        returns one of those names, or something that is not a number, faults its flight (internal_error, kept),
        and the judge's values stand."""
        try:
            own = self.ctl.flight_metrics(frame, dict(common))  # a copy: the law cannot edit the judge's numbers
            return law_metrics_checked(own, judged=set(common) | set(FINISH_METRICS))
        except BaseException as e:  # noqa: BLE001 - the flight is kept; the law's own metrics are missing
            self._user_code_failed(e, at_t_s=self.recorder.last_t_s())
        return {}

    def _user_code_failed(self, e: BaseException, at_t_s: float) -> None:
        """An exception out of the law's code (or fwjsb's below it) ends the flight, its rows kept: internal_error,
        SystemExit included (a law does not end the command). KeyboardInterrupt: in a Python session, the user's
        Ctrl-C, which propagates (a notebook's loop of flights stops, not only this flight); under the `fwjsb`
        command, after a signal, the stop's escalation into code that did not return (fwjsb/core/interrupts.py),
        which ends the flight as interrupted; without a signal, the law's own raise: internal_error."""
        if isinstance(e, KeyboardInterrupt):
            if not interrupts.STOP.installed:
                raise e
            if interrupts.signalled():
                self.interrupt()
                return
        if self.fault is None:
            self.status, self.fault = "fault", FaultRecord("internal_error", _one_line_summary(e), at_t_s)


# what finish() adds to the metrics after the law's own: the flight's identity and outcome, never a law's to set
FINISH_METRICS = ("law", "fault", "fault_detail", "fault_t_s", "status", "loop_wall_time_s", "airspeed_ref_mps",
                  "path_complete_t_s", "wind_to_ned_mps", "wind_speed_mps", "wind_from_deg")


def law_metrics_checked(own, judged: set[str]) -> dict[str, float]:
    """A law's flight_metrics() as the flight's metrics take them: {name: float} (None is NaN), or ValueError /
    TypeError naming what is wrong: not a mapping, a name that is not a string or is one of the judge's, a value
    that is not a number."""
    if not isinstance(own, Mapping):
        raise TypeError(f"flight_metrics returned {type(own).__name__}, not a dict of metric name -> number")
    checked = {}
    for name, value in own.items():
        if not isinstance(name, str):
            raise TypeError(f"flight_metrics returned the name {name!r:.40}, not a string")
        if name in judged:
            raise ValueError(f"flight_metrics returned {name!r:.60}, a metric the judge computes for every law: a "
                             "law may only add its own")
        if value is None:
            checked[name] = math.nan
        elif isinstance(value, numbers.Real) and not isinstance(value, bool):
            checked[name] = float(value)
        else:
            raise TypeError(f"flight_metrics' {name!r:.60} is {type(value).__name__}, not a number")
    return checked


def run(scenario: Scenario, on_progress: Callable[[float], None] | None = None,
        should_stop: Callable[[], bool] | None = None, on_step: Callable[[FlightLoop], None] | None = None) -> Flight:
    """Fly the scenario with its law. Faults end the flight early; the recorded part is returned either way.

    on_progress(fraction) about 100 times a flight; should_stop() before every step (True: interrupted); on_step(loop)
    after every step (the live viewer, fwjsb/outputs/viewer/live.py: it reads loop.recorder)."""
    loop = FlightLoop(scenario)
    loop.reset()
    progress_every = max(1, loop.n_guidance // 100)
    while not loop.done:
        if should_stop is not None and should_stop():
            loop.interrupt()
            break
        k = loop.steps_done
        loop.step()
        if on_step is not None:
            on_step(loop)
        if on_progress is not None and k % progress_every == 0 and not loop.done:
            on_progress(k / loop.n_guidance)
    return loop.finish()
