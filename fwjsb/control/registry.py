"""controller.law -> the law: its scenario block, how it is built, what it commands.

Adding a law is one file (its `controller:` block as a LawSpec subclass, a `build(setup)` returning a Controller,
fwjsb/control/law.py) and one `register(Law(...))`, here for a shipped law or from a user's own code. Registering
rebuilds the scenario schema's `controller` union, so `controller.law: <name>` validates with that law's keys at once.

A user's law reaches every command (run, check, compare, sweep, the pytest plugin) in one of three ways:
- an installed package declares it in the entry-point group `fwjsb.laws` (the entry point is a Law, a list of Laws,
  or a module that registers its laws when imported): loaded on the first scenario validated;
- `--plugin MODULE` on the command line, or `plugins: [MODULE]` in a scenario file: the module is imported (from the
  environment, or the current directory) and registers its laws when imported;
- `register()` from the user's own Python.
docs/laws.md walks through an example.
"""

from __future__ import annotations

import importlib
import importlib.metadata
import os
import re
import sys
from collections.abc import Callable
from dataclasses import dataclass
from types import ModuleType
from typing import Literal

from fwjsb.control.law import Controller, LawSetup, LawSpec
from fwjsb.core import interrupts
from fwjsb.core.errors import InputError

ENTRY_POINT_GROUP = "fwjsb.laws"
MODULE_NAME = re.compile(r"[A-Za-z_]\w*(\.[A-Za-z_]\w*)*")

# Which Command fields a family of laws sets (fwjsb/core/states.py); the fault monitor checks those for NaN.
COMMAND_FIELDS = {
    "paper": ("thrust_n", "theta_d_rad", "tau_n_m", "omega_rad_s"),  # thrust, pitch (or torque), yaw rate
    "attitude": ("throttle", "theta_d_rad", "bank_rad"),  # an autopilot's: throttle, pitch, bank
}


@dataclass(frozen=True)
class Law:
    name: str
    spec: type[LawSpec]  # the controller block; its `law` field is Literal[name]
    build: Callable[[LawSetup], Controller]
    command: Literal["paper", "attitude"] = "paper"
    plants: tuple[str, ...] = ("jsbsim", "reduced")  # "attitude" laws need the 6-DOF plant's roll and motor
    metrics: tuple[str, ...] = ()  # the law's own metric names (an expect bound may name them under this law)
    check: Callable | None = None  # check(scenario): cross-key rules of this law, raising InputError
    description: str = ""


LAWS: dict[str, Law] = {}
# Called after every register/unregister: the scenario schema (fwjsb/scenario/schema.py) adds one on import to
# rebuild its `controller` union. The registry never imports the scenario package (it sits above control/).
ON_CHANGE: list[Callable[[], None]] = []


def _changed() -> None:
    for listener in ON_CHANGE:
        listener()


def register(law: Law) -> None:
    """Add a law (or replace one of your own); the scenario schema learns its controller block."""
    if not isinstance(law, Law):
        raise TypeError(f"register() takes a fwjsb Law, got {type(law).__name__}")
    if not isinstance(law.name, str) or not MODULE_NAME.fullmatch(law.name) or "." in law.name:
        raise ValueError(f"a law's name is a word of letters, digits and _, got {law.name!r}")
    # a LawSpec subclass has every key of the airframe's loops (LOOP_KEYS), which compare, sweep and tune carry to it
    if not (isinstance(law.spec, type) and issubclass(law.spec, LawSpec)):
        raise ValueError(f"{getattr(law.spec, '__name__', law.spec)!s:.60} must subclass fwjsb.LawSpec with "
                         f"law: Literal[{law.name!r}] = {law.name!r}")
    if law.command not in COMMAND_FIELDS:
        raise ValueError(f"{law.name}: command must be one of {', '.join(COMMAND_FIELDS)}, got {law.command!r}")
    if law.name in BUILT_IN:
        raise ValueError(f"{law.name} is a shipped law: register yours under another name")
    if law.spec.model_fields["law"].default != law.name:
        raise ValueError(f"{law.spec.__name__}.law must default to {law.name!r}")
    LAWS[law.name] = law
    _changed()


def unregister(name: str) -> None:
    if name in BUILT_IN:
        raise ValueError(f"{name} is a shipped law")
    LAWS.pop(name, None)
    _changed()


def get(name: str) -> Law:
    load_entry_points()
    return LAWS[name]


_entry_points_loaded = False


@interrupts.interruptible
def load_entry_points() -> None:
    """Register the laws installed packages declare (group fwjsb.laws), once per process. A broken entry point is
    one InputError naming it."""
    global _entry_points_loaded
    if _entry_points_loaded:
        return
    _entry_points_loaded = True
    for ep in importlib.metadata.entry_points(group=ENTRY_POINT_GROUP):
        where = f"entry point {ep.name} ({ep.value}, group {ENTRY_POINT_GROUP})"
        try:
            found = ep.load()
        except BaseException as e:  # noqa: BLE001 - a user's package: any failure is one line, SystemExit included
            _entry_points_loaded = False
            if isinstance(e, KeyboardInterrupt) and interrupts.signalled():
                raise
            raise InputError(where, f"cannot load it: {_raised(e)}") from None
        for law in _register_found(found, where):
            _ENTRY_POINT_LAWS[law.name] = law


_ENTRY_POINT_LAWS: dict[str, Law] = {}  # the laws installed packages declare: every process loads them itself


@interrupts.interruptible
def import_plugin(name: str, where: str = "--plugin") -> None:
    """Import a module that registers laws when imported (a plugin named by --plugin or a scenario's plugins:).
    A module in the current directory is found as `python -m` finds it. Importing twice is harmless."""
    if not isinstance(name, str) or not MODULE_NAME.fullmatch(name):
        raise InputError(where, f"must be a module name like mypkg.mylaw, got {name!r}")
    if name in _PLUGINS:
        return
    cwd = os.getcwd()
    if cwd not in sys.path:
        sys.path.append(cwd)  # after the environment's packages: a local file never shadows an installed one
    before = set(LAWS)
    try:
        module = importlib.import_module(name)
    except BaseException as e:  # noqa: BLE001 - a user's module: any failure is one line, SystemExit included
        sys.modules.pop(name, None)
        if isinstance(e, KeyboardInterrupt) and interrupts.signalled():
            raise  # a real Ctrl-C (or the stop's escalation) while the module was importing: the command stops
        raise InputError(where, f"cannot import {name}: {_raised(e)}") from None
    # its laws: registered by this import, or by an earlier one of the same module (a script imported it first)
    own = set(LAWS) != before or any(law.spec.__module__ == name for law in LAWS.values())
    if not own:
        found = getattr(module, "FWJSB_LAWS", None)
        if found is None:
            raise InputError(where, f"{name} registered no law (call fwjsb.register_law(...) in it, or list them in "
                             "FWJSB_LAWS)")
        _register_found(found, where)
    for law_name in set(LAWS) - before:
        _ORIGIN[law_name] = name
    _PLUGINS.add(name)


_PLUGINS: set[str] = set()  # the plug-in modules imported (and checked) in this process
_ORIGIN: dict[str, str] = {}  # a plug-in's law -> the module whose import registered it


def _raised(e: BaseException) -> str:
    """What a user's module raised, in a few words: SystemExit(3) and KeyboardInterrupt are named as raised, not
    obeyed (a module that exits while imported must not end fwjsb, or read as a flight's fault)."""
    if isinstance(e, SystemExit):
        return f"it raised SystemExit({e.code!r:.60})"
    if isinstance(e, KeyboardInterrupt):
        return "it raised KeyboardInterrupt"
    return f"{type(e).__name__}: {e}"


def modules_for(names) -> tuple[str, ...]:
    """The modules another process (a sweep's Dask worker) must import to know these laws: the plug-in module that
    registered each (--plugin), else the module that defines its controller block (a law registered from a user's
    module). Shipped laws and entry points need none: every process loads those itself. A law defined in a running
    script (__main__) has no module to import by name; a worker that is not started from that script cannot fly it."""
    modules = []
    for name in names:
        law = LAWS.get(name)
        if law is None or name in BUILT_IN or LAWS.get(name) is _ENTRY_POINT_LAWS.get(name):
            continue
        module = _ORIGIN.get(name, law.spec.__module__)
        if module != "__main__" and MODULE_NAME.fullmatch(module):
            modules.append(module)
    return tuple(dict.fromkeys(modules))


def _register_found(found, where: str) -> list[Law]:
    """An entry point's or a plugin's object: a Law, a list of Laws, or a module that registered its own. Returns
    the Laws it gave."""
    if isinstance(found, ModuleType):
        found = getattr(found, "FWJSB_LAWS", ())
    laws = found if isinstance(found, list | tuple) else [found]
    for law in laws:
        if not isinstance(law, Law):
            raise InputError(where, f"must give fwjsb Law objects, got {type(law).__name__}")
        if LAWS.get(law.name) is not law:
            try:
                register(law)
            except (TypeError, ValueError) as e:
                raise InputError(where, str(e)) from None
    return list(laws)


def all_metric_names() -> tuple[str, ...]:
    return tuple(dict.fromkeys(m for law in LAWS.values() for m in law.metrics))


def _built_in() -> dict[str, Law]:
    from fwjsb.control import baselines, modes

    return {law.name: law for law in (
        Law("flores", modes.FloresSpec, modes.build, "paper", metrics=modes.METRICS, check=modes.check,
            description="the paper's full controller (Flores, Flores, Montes de Oca)"),
        Law("l1_tecs", baselines.L1TecsSpec, baselines.build_l1_tecs, "attitude", plants=("jsbsim",),
            metrics=baselines.METRICS, check=baselines.check,
            description="ArduPlane in AUTO: L1 on loiters and waypoint missions, AP_TECS, 10 Hz"),
        Law("npfg_tecs", baselines.NpfgTecsSpec, baselines.build_npfg_tecs, "attitude", plants=("jsbsim",),
            metrics=baselines.METRICS, check=baselines.check,
            description="PX4 in mission mode (or offboard): NPFG guidance, PX4's TECS, setpoint slews"),
    )}


BUILT_IN = _built_in()
LAWS.update(BUILT_IN)
