"""Fuzzing plug-in laws (needs the test extra: hypothesis): a user's module that misbehaves anywhere a law's code runs,
and the oracle that fwjsb stays the judge.

- `hostile_laws()`: a module's source, drawn method by method: what it does while it is imported (registers its law,
  raises RuntimeError, SystemExit or KeyboardInterrupt, registers nothing or something that is not a Law), and what
  build, reset, step, flight_columns and flight_metrics do (their normal work, or raise any of those, return the
  wrong type, NaN commands, columns of the wrong length or named as a recorded one, metrics under the judge's
  names, None, a list, strings, objects), and whether it edits the scenario it is handed.

Oracle (`check_law(source, folder)`): the module is imported as a plug-in and its law flown by fwjsb.run. Importing
succeeds or raises one InputError line naming the module; a flight always comes back (no exception escapes the
loop, SystemExit and KeyboardInterrupt included); its status is one of the loop's, a fault is a named one; its
metrics serialise as JSON, none of the judge's metrics carries the law's sentinel value, the scenario that judges
it is the one loaded, and fwjsb.check judges it. Anything else is a defect.
"""

from __future__ import annotations

import contextlib
import itertools
import json
import math
import signal
import sys
from pathlib import Path

from hypothesis import strategies as st

import fwjsb
from fwjsb.control import registry
from fwjsb.core import interrupts
from fwjsb.core.errors import InputError
from fwjsb.evaluation.metrics import METRIC_NAMES

SENTINEL = -12345.678  # the value a hostile law gives the judge's metrics: it must never be read back
STATUSES = {"completed", "path_complete", "fault", "interrupted"}
SCENARIO = """name: hostile-law
duration_s: 3
initial: {{x_m: 0, y_m: -40, heading_deg: 90, s0_m: null}}
references: {{gamma_deg: 0, altitude_hold_m: 100}}
path: {{type: circle, radius_m: 40}}
expect: {{after_s: 1, max: {{cross_track_rms_m: 5.0}}}}
controller: {{law: {law}}}
"""

_RAISES = ["raise RuntimeError('law bug')", "raise SystemExit(3)", "raise SystemExit(0)", "raise KeyboardInterrupt",
           "raise ValueError('x' * 10000)", "raise MemoryError", "raise RecursionError", "1 / 0",
           "raise GeneratorExit"]
_IMPORT = ["", "", "", *_RAISES, "FWJSB_LAWS = []  # registers nothing", "REGISTER = False",
           "fwjsb.register_law('not a law')"]
_BUILD = ["", "", *_RAISES, "setup.scenario.expect.max['cross_track_rms_m'] = 1e9",
          "object.__setattr__(setup.scenario.expect, 'after_s', 1e6)"]
_RESET = ["", "", *_RAISES]
_STEP = ["", "", "", "if st.t_s > 1: " + _RAISES[0], "if st.t_s > 1: " + _RAISES[1], "if st.t_s > 1: " + _RAISES[3],
         "return None", "return 42", "return fwjsb.LawOutput(None, 0.0, 0.0, 0.0, ())",
         "return fwjsb.LawOutput(fwjsb.Command.attitude(math.nan, 0.0, 0.0), 0.0, 0.0, 0.0, Diag(0.0))",
         "return fwjsb.LawOutput(fwjsb.Command.attitude(0.5, 0.05, 0.0), 0.0, 0.0, 0.0, ())",
         "return fwjsb.LawOutput(fwjsb.Command.attitude(0.5, 0.05, 0.0), 0.0, 0.0, 0.0, Diag('text'))",
         "return fwjsb.LawOutput(fwjsb.Command.attitude(1e300, 1e300, 1e300), 0.0, 0.0, 0.0, Diag(0.0))"]
_COLUMNS = ["return {}", "return {}", "return None", "return []", "return {'x_m': frame['x_m'] * 0}",
            "return {'mine': [1.0]}", "return {'mine': frame['t_s'] * 2}", "return {3: frame['t_s']}",
            *_RAISES]
_METRICS = ["return {}", "return {'mine_m': 1.0}", "return None", "return [1.0]", "return 'high'",
            "return {'mine': object()}", "return {'mine': 'high'}", "return {3: 1.0}", "return {'mine': True}",
            "return {'mine': math.nan, 'other': None}",
            *[f"return {{{name!r}: {SENTINEL}}}" for name in ("cross_track_rms_m", "cross_track_max_m",
                                                              "airspeed_rms_mps", "steps")],
            f"common['cross_track_rms_m'] = {SENTINEL}\n        return {{}}",
            f"return {{'status': 'completed', 'fault': None, 'law': 'flores', 'cross_track_rms_m': {SENTINEL}}}",
            *_RAISES]

_names = itertools.count()


@st.composite
def hostile_laws(draw) -> tuple[str, str]:
    """(module name, source) of a plug-in law that misbehaves in 0-3 of its parts."""
    parts = {"import": "", "build": "", "reset": "", "step": "", "columns": "return {}", "metrics": "return {}"}
    for part in draw(st.lists(st.sampled_from(sorted(parts)), min_size=0, max_size=3, unique=True)):
        parts[part] = draw(st.sampled_from({"import": _IMPORT, "build": _BUILD, "reset": _RESET, "step": _STEP,
                                            "columns": _COLUMNS, "metrics": _METRICS}[part]))
    n = next(_names)
    name, law = f"hostile_law_{n}", f"hostile_{n}"
    source = f'''import math
from typing import Literal, NamedTuple

import fwjsb

REGISTER = True


class Spec(fwjsb.LawSpec):
    law: Literal["{law}"] = "{law}"


class Diag(NamedTuple):
    mine_rad: float


class Law:
    diagnostics = Diag

    def __init__(self, setup):
        self.path = setup.path
        {parts["build"] or "pass"}

    def reset(self, st):
        {parts["reset"] or "pass"}

    def step(self, st):
        {parts["step"] or "pass"}
        s = self.path.closest_s(st.x_m, st.y_m)
        e = self.path.frenet(s, st.x_m, st.y_m)[1]
        bank = max(-0.5, min(0.5, -0.02 * e))
        return fwjsb.LawOutput(fwjsb.Command.attitude(0.5, 0.05, bank), 0.0, e, s, Diag(bank))

    def flight_columns(self, frame):
        {parts["columns"]}

    def flight_metrics(self, frame, common):
        {parts["metrics"]}


{parts["import"]}
if REGISTER and "FWJSB_LAWS" not in globals():
    fwjsb.register_law(fwjsb.Law("{law}", Spec, Law, command="attitude", plants=("jsbsim",)))
'''
    return name, source


@contextlib.contextmanager
def command_signals():
    """The `fwjsb` command's signal handling (fwjsb/core/interrupts.py) for the example, as the CLI flies it; the
    process's own handlers back afterwards."""
    saved = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    interrupts.STOP.install()
    try:
        yield
    finally:
        for s, handler in saved.items():
            signal.signal(s, handler)
        interrupts.STOP.signum, interrupts.STOP.polled = None, False


def check_law(drawn: tuple[str, str], folder: Path) -> tuple[str, str]:
    """("valid", "") if the law flew and fwjsb judged it, ("rejected", line) if its import was refused in one
    InputError line, ("defect", what) otherwise. Flown with the command's signal handling: a law's own
    KeyboardInterrupt is its bug there, where in a Python session it is taken for the user's Ctrl-C."""
    with command_signals():
        return _check_law(drawn, folder)


def _check_law(drawn: tuple[str, str], folder: Path) -> tuple[str, str]:
    name, source = drawn
    law = name.replace("hostile_law_", "hostile_")
    (folder / f"{name}.py").write_text(source)
    (folder / "sc.yaml").write_text(SCENARIO.format(law=law))
    before = dict(registry.LAWS)
    sys.path.insert(0, str(folder))
    try:
        try:
            registry.import_plugin(name)
            scenario = fwjsb.load(folder / "sc.yaml")
        except InputError as e:
            text = str(e)
            return ("rejected", text) if "\n" not in text and (name in text or law in text) else ("defect", text)
        loaded_expect = scenario.expect.model_dump()
        try:
            flight = fwjsb.run(scenario)
        except BaseException as e:  # noqa: BLE001 - the oracle: nothing escapes a flight
            return "defect", f"fwjsb.run raised {type(e).__name__}: {e}"[:300]
        return _judged(flight, scenario, loaded_expect)
    finally:
        sys.path.remove(str(folder))
        for added in [n for n in registry.LAWS if n not in before]:
            registry.unregister(added)
        sys.modules.pop(name, None)
        registry._PLUGINS.discard(name)


def _judged(flight, scenario, loaded_expect: dict) -> tuple[str, str]:
    m = flight.metrics
    if flight.status not in STATUSES or m["status"] != flight.status:
        return "defect", f"status {flight.status!r} / {m['status']!r}"
    if (flight.fault is None) != (m["fault"] is None) or (flight.status == "fault") != (flight.fault is not None):
        return "defect", f"fault {flight.fault} with status {flight.status}"
    if flight.status == "interrupted":
        return "defect", "interrupted without a signal (a law's KeyboardInterrupt is its bug, not the user's stop)"
    try:
        json.dumps(m, allow_nan=True)
    except (TypeError, ValueError) as e:
        return "defect", f"metrics do not serialise: {e}"
    for key in (*METRIC_NAMES, "status", "fault", "law"):
        value = m.get(key)
        if isinstance(value, float) and not math.isnan(value) and value == SENTINEL or value == "flores":
            return "defect", f"the law set the judge's {key}"
    if flight.scenario is not scenario or scenario.expect.model_dump() != loaded_expect:
        return "defect", "the scenario that judges the flight was changed"
    fwjsb.check(flight)
    return "valid", ""
