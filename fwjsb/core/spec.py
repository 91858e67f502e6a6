"""The building blocks of the scenario schema, shared by fwjsb.scenario.schema and by each law's own controller block.

A law (fwjsb/control/) describes its `controller:` keys with these, so the law's file, not scenario.py, owns
them: strict numbers (`true` or `"20"` is not a number), frozen sections, unknown keys refused.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field, Strict

Number = Annotated[float, Strict()]  # an int or float in YAML; never a bool or a string
Integer = Annotated[int, Strict()]
Flag = Annotated[bool, Strict()]
Text = Annotated[str, Strict(), Field(max_length=2000)]


def num(default, *, doc: str = "", tune: tuple[float, float, str] | None = None, **bounds):
    """A field with bounds and its meaning: num(20.0, gt=0, doc="..."). tune=(low, high, "log" or "linear"): a gain
    `fwjsb tune` may search, and the range it searches by default (within the bounds)."""
    extra = {"tune": {"low": tune[0], "high": tune[1], "scale": tune[2]}} if tune is not None else None
    return Field(default, description=doc or None, json_schema_extra=extra, **bounds)


@dataclass(frozen=True)
class Tunable:
    """A gain `fwjsb tune` searches: its range and whether it is searched on a log scale."""

    name: str
    low: float
    high: float
    log: bool


def tunables(section: type[BaseModel]) -> dict[str, Tunable]:
    """The tunable fields of a gains section (num(..., tune=...)), by name, in declaration order."""
    found = {}
    for name, field in section.model_fields.items():
        extra = field.json_schema_extra if isinstance(field.json_schema_extra, dict) else {}
        if "tune" in extra:
            t = extra["tune"]
            found[name] = Tunable(name, float(t["low"]), float(t["high"]), t["scale"] == "log")
    return found


class Section(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False, validate_default=False,
                              hide_input_in_errors=False)

    def model_copy(self, *, update=None, deep: bool = False):
        """A copy; with `update`, validated again like the YAML it stands for (pydantic's own model_copy skips
        validation: a scenario copied with duration_s=-5 would fly). Raises pydantic's ValidationError."""
        if not update:
            return super().model_copy(deep=deep)
        return type(self).model_validate({**self.model_dump(), **update})
