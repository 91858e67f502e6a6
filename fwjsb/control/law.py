"""What a guidance law is to the loop: the Controller protocol, its output record, and its scenario block.

The loop (fwjsb/flight/loop.py) knows nothing of any law. It asks fwjsb/control/registry.py for the law a scenario's
`controller.law` names, builds it from a `LawSetup`, resets it on the first state and then, at the guidance rate,
hands it the state and the inner loops its `Command`. Every law records the same common columns
(fwjsb/flight/recorder.py)
plus its own diagnostics, declared as a NamedTuple type whose field names are the column names (with their unit
suffix): the names and the values come from the same file, so there is no positional contract between files.
docs/laws.md says how to add a law.
"""

from __future__ import annotations

from typing import Any, ClassVar, Literal, NamedTuple, Protocol

import numpy as np
import pandas as pd

from fwjsb.core.spec import Number, Section, Text, num
from fwjsb.core.states import Command, ReducedState


class LawOutput(NamedTuple):
    command: Command  # for the inner loops (fwjsb/core/states.py says which fields each family sets)
    gamma_ref_rad: float  # the flight-path angle the law wants now (recorded as gamma_ref_rad)
    cross_track_m: float  # the law's own cross-track estimate: the path_divergence fault watches it
    path_s_m: float  # how far along the path the law is: a flight on an open path ends when this reaches its end
    diagnostics: tuple  # an instance of the law's `diagnostics` NamedTuple type: recorded as those columns


class LawSetup(NamedTuple):
    """What a law is built from."""

    scenario: Any  # fwjsb.scenario.schema.Scenario (its controller block is the law's own spec)
    airframe: Any  # fwjsb.airframe.model.Airframe: the numbers of the aircraft XML JSBSim flies
    path: Any  # fwjsb.core.paths.Path
    airspeed_ref_mps: float  # the airspeed the flight is to hold (references.airspeed_mps or the paper's V_d)
    dt_s: float  # the guidance step


class Controller(Protocol):
    """A law's running part: built once per flight from a LawSetup, reset on the first state, stepped at the
    guidance rate (docs/api.md has a complete one)."""

    diagnostics: type  # a NamedTuple type: its _fields are the law's recorded columns
    # optional: the names flight_columns returns. Named, their rows are reserved in the recording and the flight's
    # frame stays one block (cheaper); unnamed ones are added to the frame after it.
    flight_column_names: tuple[str, ...]

    def reset(self, state: ReducedState) -> None:
        """Start from the first observed state (integrators, filters, a virtual particle's start)."""

    def step(self, state: ReducedState) -> LawOutput:
        """One guidance step."""

    def flight_columns(self, frame: pd.DataFrame) -> dict[str, np.ndarray]:
        """Columns computed after the flight from the recorded ones (the paper's Lyapunov function): {} for none.
        Each row from its own row: the live viewer calls this on each piece of rows as they are flown."""

    def flight_metrics(self, frame: pd.DataFrame, common: dict) -> dict[str, float]:
        """The law's own metrics, beside `common`, the ones every law gets (fwjsb/evaluation/metrics.py; after_s and
        sim_time_s
        among them): {} for none."""


class LawSpec(Section):
    """The keys every law's `controller:` block has. A law's block subclasses it, with `law: Literal["name"]`."""

    law: str
    # does the law start its reference at initial.s0_m (the paper's particle), or join the path at its closest point
    joins_at_s0: ClassVar[bool] = True
    guidance_rate_hz: Number | None = num(None, ge=0.1, le=10000.0,
                                          doc="null: 40 Hz on JSBSim (where rate_hz allows), every step on the "
                                          "point-mass model")
    inner_loops: Literal["python", "jsbsim"] | None = num(
        None, doc="6-DOF: the inner loops as JSBSim components inside fdm.run() (faster) or in Python between "
        "steps (the reference); the two fly identical series. null: jsbsim, or python with elevator: tau or an "
        "autopilot's attitude controllers (attitude: ardupilot or px4)")
    gains_from: Text | None = num(None, doc="a gains file (what fwjsb tune writes), relative to the scenario's "
                                  "folder: its gains fly, this block's gains over them (docs/tuning.md)")
    roll_time_constant_s: Number | None = num(
        None, ge=0.1, le=2.0, doc="6-DOF: the bank loop designed for this first-order time constant (ArduPlane's "
        "RLL2SRV_TCONST default 0.5, PX4's FW_R_TC 0.4); null: fwjsb's own loop (0.32 s, fwjsb/inner/design.py). With "
        "attitude ardupilot or px4: that autopilot's roll time constant (RLL2SRV_TCONST, FW_R_TC)")
    attitude: Literal["fwjsb", "ardupilot", "px4"] | None = num(
        None, doc="6-DOF: which attitude controllers turn every law's bank and pitch into aileron and elevator: "
        "fwjsb's own loops (fwjsb/inner/design.py), ArduPlane's AP_RollController and AP_PitchController "
        "(fwjsb/inner/ardupilot_attitude.py) or PX4's fw_att_control with its rate controller "
        "(fwjsb/inner/px4_attitude.py); the rudder and throttle paths are fwjsb's for all. The autopilots' "
        "controllers run in Python (inner_loops null resolves to python). null: fwjsb")

    def gain_values(self, scenario, airframe, airspeed_ref_mps: float) -> dict[str, float]:
        """The gains this block flies, by its gains section's names (fwjsb tune's first trial starts there; {}:
        unknown, the search starts anywhere)."""
        return {}

    @property
    def elevator_mode(self) -> str:
        """How the 6-DOF elevator loop reads the command: track theta_d and q_d ("theta"), or the paper's tau."""
        return "theta"

    @property
    def label(self) -> str:
        """A few words for tables and the CLI (the law's name, and its mode or tuning)."""
        return self.law


# The keys of LawSpec that are a law's own (its name, its gains file); every other one defines the airframe's loops
# (the guidance rate, where the inner loops run, the bank loop's design, which attitude controllers fly), and fwjsb
# compare, sweep and tune carry it from the scenario file to every law they fly (fwjsb.studies.compare.law_block)
LAW_OWN_KEYS = frozenset({"law", "gains_from"})
LOOP_KEYS = tuple(key for key in LawSpec.model_fields if key not in LAW_OWN_KEYS)
