"""A small typed-record loader: YAML mappings -> frozen dataclasses, with located one-line errors.

The dataclass is the schema: field names are the YAML keys, annotations are the types, defaults are the
defaults, and `spec(...)` metadata adds bounds and choices. Errors name the place (`path.radius_m`),
what was wrong and, for unknown keys, the nearest valid name.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import types
import typing
from dataclasses import MISSING, fields
from typing import Any, Literal, get_args, get_origin

from fwjsb.errors import InputError


def spec(default=MISSING, *, gt=None, ge=None, lt=None, le=None, doc: str = "", max_items: int = 1000,
         default_factory=MISSING):
    """A dataclass field with bounds: spec(20.0, gt=0, doc="...")."""
    meta = {"gt": gt, "ge": ge, "lt": lt, "le": le, "doc": doc, "max_items": max_items}
    if default_factory is not MISSING:
        return dataclasses.field(default_factory=default_factory, metadata=meta)
    return dataclasses.field(default=default, metadata=meta)


def _type_name(tp) -> str:
    origin = get_origin(tp)
    if origin is Literal:
        return " | ".join(repr(a) for a in get_args(tp))
    if origin in (types.UnionType, typing.Union):
        return " or ".join(_type_name(a) for a in get_args(tp))
    if origin in (tuple, list):
        return "a list"
    if tp is type(None):
        return "null"
    if dataclasses.is_dataclass(tp):
        return "a mapping"
    return {float: "a number", int: "an integer", bool: "true/false", str: "a string", dict: "a mapping"}.get(
        tp, getattr(tp, "__name__", str(tp)))


def _show(value) -> str:
    if isinstance(value, float):
        return f"{value:g}"
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _check_bounds(value: float, meta: dict, where: str) -> None:
    if meta.get("gt") is not None and not value > meta["gt"]:
        raise InputError(where, f"must be > {meta['gt']:g}, got {_show(value)}")
    if meta.get("ge") is not None and not value >= meta["ge"]:
        raise InputError(where, f"must be >= {meta['ge']:g}, got {_show(value)}")
    if meta.get("lt") is not None and not value < meta["lt"]:
        raise InputError(where, f"must be < {meta['lt']:g}, got {_show(value)}")
    if meta.get("le") is not None and not value <= meta["le"]:
        raise InputError(where, f"must be <= {meta['le']:g}, got {_show(value)}")


def convert(tp, value, where: str, meta: dict | None = None):
    """Check and convert one YAML value to the annotated type."""
    meta = meta or {}
    origin = get_origin(tp)
    if origin in (types.UnionType, typing.Union):
        options = get_args(tp)
        if value is None and type(None) in options:
            return None
        errors = []
        for option in options:
            if option is type(None):
                continue
            try:
                return convert(option, value, where, meta)
            except InputError as e:
                errors.append(e)
        if len(errors) == 1:
            raise errors[0]
        raise InputError(where, f"must be {_type_name(tp)}, got {_show(value)}")
    if origin is Literal:
        if value not in get_args(tp) or isinstance(value, bool):
            choices = ", ".join(str(a) for a in get_args(tp))
            close = difflib.get_close_matches(str(value), [str(a) for a in get_args(tp)], n=1)
            hint = f" (did you mean {close[0]}?)" if close else ""
            raise InputError(where, f"must be one of {choices}, got {_show(value)}{hint}")
        return value
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise InputError(where, f"must be a number, got {_show(value)}")
        value = float(value)
        if not math.isfinite(value):
            raise InputError(where, f"must be a finite number, got {value}")
        _check_bounds(value, meta, where)
        return value
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise InputError(where, f"must be an integer, got {_show(value)}")
        _check_bounds(value, meta, where)
        return value
    if tp is bool:
        if not isinstance(value, bool):
            raise InputError(where, f"must be true or false, got {_show(value)}")
        return value
    if tp is str:
        if not isinstance(value, str):
            raise InputError(where, f"must be a string, got {_show(value)}")
        if len(value) > 2000:
            raise InputError(where, f"must be at most 2000 characters, got {len(value)}")
        return value
    if origin is tuple:
        args = get_args(tp)
        if not isinstance(value, list | tuple):
            raise InputError(where, f"must be a list, got {_show(value)}")
        if len(args) == 2 and args[1] is Ellipsis:
            if len(value) > meta.get("max_items", 1000):
                raise InputError(where, f"must have at most {meta.get('max_items', 1000)} items, got {len(value)}")
            return tuple(convert(args[0], v, f"{where}[{i}]", meta) for i, v in enumerate(value))
        if len(value) != len(args):
            raise InputError(where, f"must be a list of {len(args)} items, got {len(value)}")
        return tuple(convert(a, v, f"{where}[{i}]", meta) for i, (a, v) in enumerate(zip(args, value, strict=True)))
    if dataclasses.is_dataclass(tp):
        return load_record(tp, value, where)
    if tp is dict:
        if not isinstance(value, dict):
            raise InputError(where, f"must be a mapping, got {_show(value)}")
        if len(value) > 200:
            raise InputError(where, f"must have at most 200 keys, got {len(value)}")
        return dict(value)
    raise TypeError(f"schema: unsupported type {tp!r} at {where}")


def load_record(cls, data, where: str = ""):
    """Build the frozen dataclass `cls` from a YAML mapping, checking every key."""
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise InputError(where or "document", f"must be a mapping of keys to values, got {_show(data)}")
    hints = typing.get_type_hints(cls)
    known = {f.name: f for f in fields(cls) if f.init and not f.name.startswith("_")}
    for key in data:
        if not isinstance(key, str) or key not in known:
            close = difflib.get_close_matches(str(key), list(known), n=1)
            hint = f" (did you mean {close[0]}?)" if close else f" (valid: {', '.join(known)})"
            raise InputError(_join(where, str(key)), f"unknown key{hint}")
    values = {}
    for name, f in known.items():
        here = _join(where, name)
        if name in data:
            values[name] = convert(hints[name], data[name], here, dict(f.metadata))
        elif f.default is MISSING and f.default_factory is MISSING:
            raise InputError(here, "missing (required)")
    try:
        return cls(**values)
    except InputError:
        raise
    except (ValueError, TypeError) as e:
        raise InputError(where or "document", str(e)) from None


def _join(where: str, key: str) -> str:
    if not key.isprintable() or len(key) > 40:
        key = repr(key[:40])
    return f"{where}.{key}" if where else key


def dump_record(record) -> Any:
    """A dataclass back to plain YAML-able data (tuples as lists)."""
    if dataclasses.is_dataclass(record):
        return {f.name: dump_record(getattr(record, f.name)) for f in fields(record) if not f.name.startswith("_")}
    if isinstance(record, tuple | list):
        return [dump_record(v) for v in record]
    if isinstance(record, dict):
        return {k: dump_record(v) for k, v in record.items()}
    return record
