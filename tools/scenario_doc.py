"""docs/scenarios.md's key reference and docs/scenario.schema.json, generated from the schema (the pydantic
models of fwjsb/scenario/schema.py) so that neither can drift.

    python -m tools.scenario_doc
"""

from __future__ import annotations

import json
import types
import typing
from pathlib import Path

from pydantic import BaseModel
from pydantic_core import PydanticUndefined

from fwjsb.outputs.markdown import replace_block
from fwjsb.scenario import schema as S

DOCS = Path(__file__).resolve().parents[1] / "docs"
DOC = DOCS / "scenarios.md"
SCHEMA = DOCS / "scenario.schema.json"


def type_name(tp) -> str:
    """A type as a scenario's author reads it: 'a number or null', 'paper / practical'."""
    origin = typing.get_origin(tp)
    if origin is typing.Annotated:
        return type_name(typing.get_args(tp)[0])
    if origin is typing.Literal:
        return " / ".join(repr(a) for a in typing.get_args(tp))
    if origin in (types.UnionType, typing.Union):
        return " or ".join(type_name(a) for a in typing.get_args(tp))
    if origin is tuple:
        args = typing.get_args(tp)
        if len(args) == 2 and args[1] is Ellipsis:
            return f"a list of ({type_name(args[0])})"
        return f"a list of {len(args)} numbers" if all(type_name(a) == "a number" for a in args) else "a list"
    if origin is dict:
        return "a mapping"
    if tp is type(None):
        return "null"
    return {float: "a number", int: "an integer", bool: "true/false", str: "a string"}.get(
        tp, getattr(tp, "__name__", str(tp)))


def _bounds(tp, metadata=()) -> str:
    """Bounds on the field, or on each item of a list of bounded numbers."""
    found, unit = [], "characters" if _base(tp) is str else "items"
    extra = typing.get_args(tp)[1:] if typing.get_origin(tp) is typing.Annotated else ()
    for meta in [*metadata, *(m for e in extra for m in getattr(e, "metadata", [e]))]:
        for attr, op in (("gt", ">"), ("ge", ">="), ("lt", "<"), ("le", "<="), ("min_length", f"{unit} >="),
                         ("max_length", f"{unit} <=")):
            value = getattr(meta, attr, None)
            if value is not None:
                found.append(f"{op} {value:g}")
    if not found and typing.get_origin(_base(tp)) is tuple:
        inner = [a for a in typing.get_args(_base(tp)) if a is not Ellipsis]
        each = _bounds(inner[0]) if inner else ""
        return f"each {each}" if each else ""
    return ", ".join(found)


def _base(tp):
    return typing.get_args(tp)[0] if typing.get_origin(tp) is typing.Annotated else tp


def _default(info) -> str:
    if info.default is not PydanticUndefined:
        return repr(info.default).replace("|", "\\|")
    if info.default_factory is not None:
        return "(section)"
    return "**required**"


def _rows(cls: type[BaseModel], prefix: str) -> list[str]:
    rows = []
    for name, info in cls.model_fields.items():
        key = f"{prefix}{name}"
        if name == "type" or key in ("path", "controller"):
            continue
        tp = info.annotation
        if isinstance(tp, type) and issubclass(tp, BaseModel):
            rows += _rows(tp, key + ".")
            continue
        kind = type_name(tp).replace("|", "/")
        meaning = info.description or ""
        rows.append(f"| `{key}` | {kind} | {_default(info)} | {_bounds(tp, info.metadata)} | {meaning} |")
        optional = [a for a in typing.get_args(tp) if isinstance(a, type) and issubclass(a, BaseModel)]
        if typing.get_origin(tp) in (types.UnionType, typing.Union) and len(optional) == 1:
            rows += _rows(optional[0], key + ".")  # an optional section (environment.wind, .gust): its keys too
    return rows


def reference() -> str:
    rows = ["| key | type | default | bounds | meaning |", "|---|---|---|---|---|"]
    rows += _rows(S.Scenario, "")
    for name, cls in S.PATH_TYPES.items():
        rows.append(f"| `path.type: {name}` | | | | **required**: one of the path types |")
        rows += _rows(cls, "path.")
    from fwjsb.control.registry import BUILT_IN

    for name, law in BUILT_IN.items():
        default = " (the default)" if name == "flores" else ""
        rows.append(f"| `controller.law: {name}` | | | | {law.description}{default}: docs/laws.md |")
        rows += [row for row in _rows(law.spec, "controller.") if not row.startswith("| `controller.law`")]
    return "\n".join(rows)


def schema_text() -> str:
    return json.dumps(S.json_schema(), indent=2, sort_keys=True) + "\n"


def main() -> None:
    print(("updated " if replace_block(DOC, "keys", reference()) else "unchanged ") + str(DOC))
    changed = not SCHEMA.exists() or SCHEMA.read_text() != schema_text()
    SCHEMA.write_text(schema_text())
    print(("updated " if changed else "unchanged ") + str(SCHEMA))


if __name__ == "__main__":
    main()
