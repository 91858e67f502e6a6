"""Reading scenarios: the hardened YAML file reader, `--set` overrides, and pydantic's errors as one located line.

`load_scenario(path, overrides)` reads a file through fwjsb.core.yamlio, applies `--set KEY=VALUE` overrides (each
value parsed as YAML through the same reader) and validates the result against the schema (schema.py). Every
mistake is an `InputError` naming the file, the YAML line and the key:
`scenarios/x.yaml: line 7: path.radius_m: must be > 0, got -3`.
"""

from __future__ import annotations

import difflib
import os
import re
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ValidationError

from fwjsb.control import registry
from fwjsb.core import yamlio
from fwjsb.core.errors import InputError
from fwjsb.core.yamlio import read_input_file
from fwjsb.scenario.schema import PATH_TYPES, Scenario, show_value

_TYPE_WORDS = {"float": "a number", "int": "an integer", "bool": "true or false", "string": "a string",
               "dict": "a mapping", "model": "a mapping", "tuple": "a list", "list": "a list"}


def _model_at(raw_loc: tuple, root: type[BaseModel] | None = None) -> type[BaseModel] | None:
    """The model whose fields live at `raw_loc` (pydantic's location, path tags included), for 'did you mean'."""
    model: Any = root or Scenario
    parts = list(raw_loc)
    while parts:
        part = parts.pop(0)
        if model is None or isinstance(part, int):
            return None
        if part == "path" and model is Scenario:
            model = PATH_TYPES.get(parts.pop(0)) if parts else None
            continue
        if part == "controller" and model is Scenario:
            from fwjsb.control.registry import LAWS

            law = LAWS.get(parts.pop(0)) if parts else None
            model = law.spec if law is not None else None
            continue
        info = model.model_fields.get(part)
        ann = info.annotation if info is not None else None
        model = ann if isinstance(ann, type) and issubclass(ann, BaseModel) else None
    return model


def _key(loc: tuple) -> str:
    text = ""
    for part in loc:
        if isinstance(part, int):
            text += f"[{part}]"
        else:
            part = str(part)
            if not part.isprintable() or len(part) > 40 or not part:
                part = repr(part[:40])
            text += f".{part}" if text else part
    return text


def _strip_tags(loc: tuple) -> tuple:
    """pydantic adds the unions' tags to the location (path.circle.radius_m, controller.flores.mode): drop them."""
    from fwjsb.control.registry import LAWS

    out = []
    for i, part in enumerate(loc):
        if i == 1 and loc[0] == "path" and part in PATH_TYPES:
            continue
        if i == 1 and loc[0] == "controller" and part in LAWS:
            continue
        out.append(part)
    return tuple(out)


def _translate(err: dict, root: type[BaseModel] | None = None) -> tuple[tuple, str]:
    """(location in YAML keys, what is wrong) for one pydantic error."""
    loc, kind, ctx, value = _strip_tags(tuple(err["loc"])), err["type"], err.get("ctx") or {}, err.get("input")
    cause = ctx.get("error")
    if isinstance(cause, InputError):  # our own validators: the key they name is relative to the model
        sub = tuple(p for p in re.split(r"\.|(?=\[)", cause.where) if p) if cause.where else ()
        sub = tuple(int(p[1:-1]) if p.startswith("[") else p for p in sub)
        return loc + sub, cause.what
    if kind == "missing":
        return loc, "missing (required)"
    if kind == "extra_forbidden":
        model = _model_at(tuple(err["loc"])[:-1], root)
        known = list(model.model_fields) if model else []
        close = difflib.get_close_matches(str(loc[-1]), known, n=1)
        hint = f" (did you mean {close[0]}?)" if close else (f" (valid: {', '.join(known)})" if known else "")
        return loc, f"unknown key{hint}"
    if kind == "path_type":
        kind_value = value.get("type") if isinstance(value, dict) else value
        if value is None:
            return loc, "missing (required: a mapping with a type)"
        if not isinstance(value, dict):
            return loc, f"must be a mapping with a type ({', '.join(PATH_TYPES)}), got {show_value(value)}"
        close = difflib.get_close_matches(str(kind_value), list(PATH_TYPES), n=1)
        return loc + ("type",), (f"must be one of {', '.join(PATH_TYPES)}, got {show_value(kind_value)}"
                                 + (f" (did you mean {close[0]}?)" if close else ""))
    if kind == "law_name":
        from fwjsb.control.registry import LAWS

        if not isinstance(value, dict):
            return loc, f"must be a mapping (with law: {', '.join(LAWS)}), got {show_value(value)}"
        name = value.get("law")
        close = difflib.get_close_matches(str(name).lower(), list(LAWS), n=1)
        return loc + ("law",), (f"must be one of {', '.join(LAWS)}, got {show_value(name)}"
                                + (f" (did you mean {close[0]}?)" if close else ""))
    if kind in ("greater_than", "greater_than_equal", "less_than", "less_than_equal"):
        op = {"greater_than": ">", "greater_than_equal": ">=", "less_than": "<", "less_than_equal": "<="}[kind]
        bound = next(iter(v for k, v in ctx.items() if k in ("gt", "ge", "lt", "le")))
        shown = str(bound) if isinstance(bound, int) else f"{bound:g}"
        return loc, f"must be {op} {shown}, got {show_value(value)}"
    if kind == "finite_number":
        return loc, f"must be a finite number, got {show_value(value)}"
    if kind == "literal_error":
        choices = [c.strip(" '") for c in ctx.get("expected", "").replace(" or ", ", ").split(",")]
        close = difflib.get_close_matches(str(value), choices, n=1) if isinstance(value, str) else []
        return loc, (f"must be one of {', '.join(choices)}, got {show_value(value)}"
                     + (f" (did you mean {close[0]}?)" if close else ""))
    if kind.endswith("_type") or kind.endswith("_parsing"):
        word = _TYPE_WORDS.get(kind.split("_")[0], kind.split("_")[0])
        return loc, f"must be {word}, got {show_value(value)}"
    if kind in ("too_long", "too_short"):
        if ctx.get("field_type") == "Tuple" and "max_length" in ctx and "min_length" not in ctx:
            return loc, f"must be a list of {ctx['max_length']} items, got {ctx.get('actual_length')}"
        if kind == "too_long":
            return loc, f"must have at most {ctx.get('max_length')} items, got {ctx.get('actual_length')}"
        return loc, f"must have at least {ctx.get('min_length')} items, got {ctx.get('actual_length')}"
    if kind == "string_too_long":
        return loc, f"must be at most {ctx.get('max_length')} characters, got {len(value)}"
    return loc, err["msg"]


def _located(e: ValidationError, doc: yamlio.Document | None, root: type[BaseModel] | None = None) -> InputError:
    """The first error in document order, with its YAML line. root: the model validated (default Scenario)."""
    found = [(*_translate(err, root), i) for i, err in enumerate(e.errors(include_url=False))]

    def line(item):
        n = doc.line_of(item[0]) if doc is not None else None
        return (n if n is not None else 10**9, item[2])

    loc, what, _ = min(found, key=line)
    key = _key(loc) or "document"
    if doc is not None and any(loc[:len(o)] == o for o in doc.overridden):
        return InputError(f"--set {key}", what)
    if doc is not None and loc[:1] and any(o[:1] == loc[:1] for o in doc.overridden) and loc not in doc.lines:
        return InputError(f"{key} (after --set)", what)
    n = doc.line_of(loc) if doc is not None and (loc in doc.lines or len(loc) > 1) else None
    return InputError(f"line {n}: {key}" if n is not None else key, what)


# --- loading ----------------------------------------------------------------------------------------
def parse_yaml_text(raw: bytes) -> yamlio.Document:
    """Bytes -> a YAML document (data and lines), through the hardened loader."""
    return yamlio.parse_document(raw)


def apply_overrides(data: dict, overrides: list[str]) -> dict:
    """`--set a.b=value`: value parsed as YAML by the same hardened loader (never evaluated). Returns a copy."""
    import copy

    data = copy.deepcopy(data)
    for item in overrides:
        if "=" not in item:
            raise InputError("--set", f"expected key=value, got {item!r:.60}")
        key, text = item.split("=", 1)
        parts = key.strip().split(".")
        if not all(re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]{0,63}", p) for p in parts) or len(parts) > yamlio.MAX_DEPTH:
            raise InputError("--set", f"not a dotted key: {key!r:.60}")
        value = yamlio.parse_value(text, f"--set {key}") if text.strip() else None
        node = data
        for p in parts[:-1]:
            child = node.get(p)
            if child is None:
                child = node[p] = {}
            if not isinstance(child, dict):
                raise InputError(f"--set {key}", f"{p} is not a mapping")
            node = child
        node[parts[-1]] = value
    return data


def scenario_from_data(data: yamlio.Document | dict | Any, where_file: str = "") -> Scenario:
    """Validate parsed YAML (a Document keeps line numbers; plain data works too) into a Scenario."""
    doc = data if isinstance(data, yamlio.Document) else None
    payload = doc.data if doc is not None else data
    try:
        if not isinstance(payload, dict):
            raise InputError("document", f"must be a mapping of keys to values, got {show_value(payload)}")
        load_plugins(payload.get("plugins", ()))
        payload = with_gains_from(payload, Path(where_file).parent if where_file else Path.cwd())
        try:
            return Scenario.model_validate(payload)
        except ValidationError as e:
            raise _located(e, doc) from None
        except RecursionError:
            raise InputError("document", f"nested deeper than {yamlio.MAX_DEPTH} levels") from None
    except InputError as e:
        if where_file:
            raise InputError(f"{where_file}: {e.where}", e.what) from None
        raise


def with_gains_from(payload: dict, folder: Path) -> dict:
    """controller.gains_from: a gains file (what `fwjsb tune` writes: `law:` and a `gains:` mapping), relative to the
    scenario's folder. Its gains fly, the scenario's own controller.gains over them; the resolved scenario carries
    the gains themselves, not the file's name (a run folder's scenario.yaml flies without the file)."""
    ctl = payload.get("controller")
    if not isinstance(ctl, dict) or "gains_from" not in ctl:
        return payload
    ref = ctl["gains_from"]
    if ref is None:  # null: none (a resolved scenario says so)
        return payload
    if not isinstance(ref, str) or not ref.strip():
        raise InputError("controller.gains_from", f"must name a gains file, got {show_value(ref)}")
    path = Path(ref) if Path(ref).is_absolute() else folder / ref
    try:
        data = parse_yaml_text(read_input_file(path, "gains file")).data
    except InputError as e:
        raise InputError("controller.gains_from", f"{e.where}: {e.what}") from None
    if not isinstance(data, dict) or not isinstance(data.get("gains"), dict):
        raise InputError("controller.gains_from", f"{path}: must hold law: and a gains: mapping (what fwjsb tune "
                         "writes)")
    law = ctl.get("law", "flores")
    if data.get("law") != law:
        raise InputError("controller.gains_from", f"{path} holds gains of {show_value(data.get('law'))}, and this "
                         f"controller is {show_value(law)}")
    own = ctl.get("gains")
    merged = {**data["gains"], **own} if isinstance(own, dict) else (data["gains"] if own is None else own)
    return {**payload, "controller": {**{k: v for k, v in ctl.items() if k != "gains_from"}, "gains": merged}}


def load_plugins(names) -> None:
    """The laws a scenario needs before it can be validated: the installed ones (entry points) and those of the
    modules its `plugins:` key names (fwjsb/control/registry.py)."""
    registry.load_entry_points()
    if not isinstance(names, list | tuple):
        raise InputError("plugins", f"must be a list of module names, got {show_value(names)}")
    for i, name in enumerate(names):
        registry.import_plugin(name, f"plugins.{i}")


def load_scenario(path: str | Path, overrides: list[str] | None = None) -> Scenario:
    p = Path(path) if os.fsdecode(path) else ""
    name = os.fsdecode(p)
    raw = read_input_file(p)
    try:
        doc = parse_yaml_text(raw)
        if overrides:
            if not isinstance(doc.data, dict):
                raise InputError("document", "must be a mapping of keys to values")
            doc = yamlio.Document(apply_overrides(doc.data, overrides), doc.lines,
                                  {tuple(o.split("=", 1)[0].strip().split(".")) for o in overrides})
    except InputError as e:
        raise InputError(f"{name}: {e.where}" if e.where else name, e.what) from None
    return scenario_from_data(doc, name)


def dump_scenario(sc: Scenario) -> str:
    """The resolved scenario as YAML that loads back to an equal Scenario (ambiguous strings quoted)."""
    return yamlio.dump(sc.to_dict())
