"""controller.law -> the law: its scenario block, how it is built, what it commands.

Adding a law is one file (its `controller:` block as a LawSpec subclass, a `build(setup)` returning a Controller,
fwjsb/control/law.py) and one `register(Law(...))`, here for a shipped law or from a user's own code (a test, a
plugin). Registering rebuilds the scenario schema's `controller` union, so `controller.law: <name>` validates with
that law's keys at once. docs/laws.md walks through an example.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

from fwjsb.control.law import Controller, LawSetup, LawSpec

# Which Command fields a family of laws sets (fwjsb/states.py); the fault monitor checks those for NaN.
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


def register(law: Law) -> None:
    """Add a law (or replace one of your own); the scenario schema learns its controller block."""
    if law.name in BUILT_IN:
        raise ValueError(f"{law.name} is a shipped law: register yours under another name")
    if law.spec.model_fields["law"].default != law.name:
        raise ValueError(f"{law.spec.__name__}.law must default to {law.name!r}")
    LAWS[law.name] = law
    from fwjsb import scenario  # here: scenario imports this module

    scenario.rebuild_controller_union()


def unregister(name: str) -> None:
    if name in BUILT_IN:
        raise ValueError(f"{name} is a shipped law")
    LAWS.pop(name, None)
    from fwjsb import scenario

    scenario.rebuild_controller_union()


def get(name: str) -> Law:
    return LAWS[name]


def all_metric_names() -> tuple[str, ...]:
    return tuple(dict.fromkeys(m for law in LAWS.values() for m in law.metrics))


def _built_in() -> dict[str, Law]:
    from fwjsb.control import baselines, modes

    return {law.name: law for law in (
        Law("flores", modes.FloresSpec, modes.build, "paper", metrics=modes.METRICS, check=modes.check,
            description="the paper's full controller (Flores, Flores, Montes de Oca)"),
        Law("l1_tecs", baselines.L1TecsSpec, baselines.build_l1_tecs, "attitude", plants=("jsbsim",),
            metrics=baselines.METRICS, check=baselines.check, description="ArduPlane's L1 guidance and TECS"),
        Law("npfg_tecs", baselines.NpfgTecsSpec, baselines.build_npfg_tecs, "attitude", plants=("jsbsim",),
            metrics=baselines.METRICS, check=baselines.check,
            description="PX4's NPFG guidance and ArduPilot's TECS"),
    )}


BUILT_IN = _built_in()
LAWS.update(BUILT_IN)
