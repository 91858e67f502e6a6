"""The autopilots' own guidance and energy control as laws: `l1_tecs` (ArduPlane) and `npfg_tecs` (PX4's NPFG).

(being written)
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from fwjsb.control.law import LawSetup, LawSpec
from fwjsb.spec import Number, Section, num

METRICS: tuple[str, ...] = ()


class TecsGainsSpec(Section):
    tecs_time_const_s: Number | None = num(None, ge=0.5, le=60.0, doc="TECS_TIME_CONST")


class L1TecsGainsSpec(TecsGainsSpec):
    l1_period_s: Number | None = num(None, ge=1.0, le=60.0, doc="NAVL1_PERIOD")


class NpfgTecsGainsSpec(TecsGainsSpec):
    npfg_period_s: Number | None = num(None, ge=1.0, le=60.0, doc="NPFG_PERIOD")


class L1TecsSpec(LawSpec):
    law: Literal["l1_tecs"] = "l1_tecs"
    tuning: Literal["published", "retuned"] = "retuned"
    gains: L1TecsGainsSpec = Field(default_factory=L1TecsGainsSpec)


class NpfgTecsSpec(LawSpec):
    law: Literal["npfg_tecs"] = "npfg_tecs"
    tuning: Literal["published", "retuned"] = "retuned"
    gains: NpfgTecsGainsSpec = Field(default_factory=NpfgTecsGainsSpec)


def build_l1_tecs(setup: LawSetup):
    raise NotImplementedError


def build_npfg_tecs(setup: LawSetup):
    raise NotImplementedError
