"""Scenario fuzzing (needs the test extra: hypothesis): generators of YAML documents, and the oracle.

The oracle (`check_document`): loading a document must either succeed or raise InputError with a single
located line naming the file. Any other exception, a hang or a multi-line message is a defect.

`scenario_documents()` is the union of three classes, each also exported (and in `CLASSES`) so a test can
run it on its own:

- `mutated_documents`: the shipped scenarios (fwjsb.core.resources.scenario_files()) with 0-3 mutations:
  wrong types, deletions, unknown keys, NaN/inf, huge numbers, deep nesting, line edits, encodings.
- `grammar_documents`: YAML written as text (never yaml.safe_dump): block and flow styles mixed, random
  indentation, anchors/aliases and alias bombs, explicit tags, duplicate and non-string keys, scalars YAML
  resolves oddly, huge integers, deep nesting, multi-document streams, comments, tabs, CRLF, BOMs, control
  characters.
- `hostile_documents`: well-typed documents with hostile values: swapped limits, degenerate paths, rates
  that do not divide, tiny and huge radii and durations, memory bombs.

Every draw is cheap: nothing bigger than the document is built, and documents stay below MAX_DOC_BYTES.
Used by tests/test_fuzz_scenarios.py.
"""

from __future__ import annotations

import copy
import json
import math
import random
import re

import yaml
from hypothesis import strategies as st

from fwjsb.core.errors import InputError
from fwjsb.scenario.loader import parse_yaml_text, scenario_from_data

FILE = "fuzz.yaml"  # the file name the oracle loads documents as; every rejection must name it
MAX_DOC_BYTES = 1_200_000

FALLBACK_BASE = {
    "name": "fuzz", "plant": "jsbsim", "duration_s": 30, "rate_hz": 120,
    "initial": {"x_m": 0, "y_m": -50, "altitude_m": 100, "airspeed_mps": 13, "heading_deg": 0, "s0_m": None},
    "references": {"gamma_deg": 0, "altitude_hold_m": 100},
    "path": {"type": "circle", "centre_m": [0, 0], "radius_m": 40},
    "controller": {"mode": "practical", "gains": {"k_v": 2}},
    "limits": {"bank_deg": 45},
    "environment": {"wind_ned_mps": [0, 3, 0], "turbulence": "light", "seed": 1},
    "expect": {"after_s": 30, "max": {"cross_track_rms_m": 1.0}},
}


def _load_bases() -> tuple[tuple[bytes, ...], tuple[dict, ...]]:
    texts, docs = [], []
    try:
        from fwjsb.core.resources import scenario_files

        for p in scenario_files():
            try:
                raw = p.read_bytes()
                data = yaml.safe_load(raw)
            except Exception:  # noqa: BLE001, S112 - a broken shipped file is simply not a base
                continue
            if isinstance(data, dict) and "name" in data:
                texts.append(raw)
                docs.append(data)
    except Exception:  # noqa: BLE001, S110 - no resources: the built-in document
        pass
    if not docs:
        docs, texts = [FALLBACK_BASE], [yaml.safe_dump(FALLBACK_BASE, sort_keys=False).encode()]
    return tuple(texts), tuple(docs)


BASE_TEXTS, BASE_DOCS = _load_bases()
BASE = BASE_DOCS[0]  # the first shipped scenario

try:
    from fwjsb.evaluation.metrics import METRIC_NAMES as _METRICS
except Exception:  # noqa: BLE001
    _METRICS = ["cross_track_rms_m", "cross_track_max_m", "stall_margin_min"]
try:
    from fwjsb.evaluation.faults import FAULT_NAMES as _FAULTS
except Exception:  # noqa: BLE001
    _FAULTS = ("non_finite", "stall")


def _cap(text: bytes) -> bytes:
    return text[:MAX_DOC_BYTES]


def _encode(draw, text: str) -> bytes:
    """Mostly UTF-8; sometimes another encoding, a BOM, or invalid bytes spliced in."""
    kind = draw(st.sampled_from(["utf-8"] * 40 + ["utf-8-sig", "latin-1", "utf-16", "utf-16-le", "utf-32",
                                                   "cp1252", "bad-bytes"]))
    if kind == "bad-bytes":
        raw = text.encode("utf-8", "surrogatepass")
        pos = draw(st.integers(0, len(raw)))
        bad = draw(st.sampled_from([b"\xff", b"\xc3\x28", b"\xed\xa0\x80", b"\xf4\x90\x80\x80", b"\x80",
                                    b"\xe2\x82", b"\xc0\xaf"]) | st.binary(min_size=1, max_size=8))
        return _cap(raw[:pos] + bad + raw[pos:])
    try:
        return _cap(text.encode(kind, "surrogatepass" if kind.startswith("utf") else "replace"))
    except (UnicodeEncodeError, LookupError):
        return _cap(text.encode("utf-8", "surrogatepass"))


# --- 1. mutations of the shipped documents ----------------------------------------------------------
_scalars = st.one_of(
    st.none(), st.booleans(), st.integers(-10**12, 10**12), st.integers(-10**300, 10**300),
    st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=30),
    st.sampled_from(["circle", "line", "waypoints", "figure_eight", "paper", "practical", "exact", "tanh",
                     "light", "severe", "jsbsim", "reduced", "uav3kg", "", " ", "null", "1e3", "0x10"]))
_values = st.recursive(_scalars, lambda inner: st.one_of(st.lists(inner, max_size=4),
                                                        st.dictionaries(st.text(max_size=12), inner, max_size=4)),
                       max_leaves=12)
_HUGE = [1e308, -1e308, 5e-324, -5e-324, 10**30, 2**63, -(2**63), 2**64, 10**400, -(10**400), 10**4000]
_NONFINITE = [math.nan, math.inf, -math.inf]


def _paths(doc, prefix=()):
    out = [prefix] if prefix else []
    if isinstance(doc, dict):
        for k, v in doc.items():
            out += _paths(v, prefix + (k,))
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            out += _paths(v, prefix + (i,))
    return out


def _line_edit(draw, text: str) -> str:
    lines = text.split("\n")
    i = draw(st.integers(0, max(len(lines) - 1, 0)))
    kind = draw(st.sampled_from(["truncate", "delete", "duplicate", "swap", "indent", "dedent", "insert"]))
    if kind == "truncate":
        return text[:draw(st.integers(0, len(text)))]
    if kind == "delete":
        del lines[i]
    elif kind == "duplicate":
        lines.insert(i, lines[i])
    elif kind == "swap" and len(lines) > 1:
        j = draw(st.integers(0, len(lines) - 1))
        lines[i], lines[j] = lines[j], lines[i]
    elif kind == "indent":
        lines[i] = " " * draw(st.integers(1, 9)) + lines[i]
    elif kind == "dedent":
        lines[i] = lines[i].lstrip()
    else:
        lines.insert(i, draw(st.text(max_size=20)))
    return "\n".join(lines)


@st.composite
def mutated_documents(draw):
    """A shipped scenario, valid or with 1-3 mutations (wrong types, bad values, missing and unknown keys,
    NaN/inf, huge numbers, deep nesting), dumped by yaml.safe_dump or line-edited as text, in some encoding."""
    if draw(st.integers(0, 5)) == 0:  # text-level edits of the shipped file itself
        text = draw(st.sampled_from(BASE_TEXTS)).decode("utf-8", "replace")
        for _ in range(draw(st.integers(1, 3))):
            text = _line_edit(draw, text)
        return _encode(draw, text)
    doc = copy.deepcopy(draw(st.sampled_from(BASE_DOCS)))
    for _ in range(draw(st.integers(0, 3))):
        paths = _paths(doc)
        if not paths:
            break
        target = draw(st.sampled_from(paths))
        parent = doc
        for key in target[:-1]:
            parent = parent[key]
        key = target[-1]
        kind = draw(st.sampled_from(["replace", "delete", "unknown_key", "deep", "deep_map", "huge", "nonfinite",
                                     "stringify", "wrap", "rename"]))
        if isinstance(parent, list):
            if kind in ("delete", "unknown_key", "rename"):
                kind = "replace"
        if kind == "replace":
            parent[key] = draw(_values)
        elif kind == "delete":
            del parent[key]
        elif kind == "unknown_key":
            parent[draw(st.text(min_size=1, max_size=12))] = draw(_values)
        elif kind == "deep":
            value = draw(_scalars)
            for _ in range(draw(st.integers(10, 60))):
                value = [value]
            parent[key] = value
        elif kind == "deep_map":
            value = draw(_scalars)
            for _ in range(draw(st.integers(10, 60))):
                value = {"k": value}
            parent[key] = value
        elif kind == "huge":
            parent[key] = draw(st.sampled_from(_HUGE))
        elif kind == "nonfinite":
            parent[key] = draw(st.sampled_from(_NONFINITE))
        elif kind == "stringify":
            parent[key] = str(parent[key])
        elif kind == "wrap":
            parent[key] = draw(st.sampled_from([[parent[key]], {"value": parent[key]}]))
        else:  # a typo of the key
            new = draw(st.sampled_from([str(key).upper(), str(key)[:-1], str(key) + "s", str(key).replace("_", "-"),
                                        " " + str(key), str(key) + " "]))
            parent[new] = parent.pop(key)
    try:
        text = yaml.safe_dump(doc, allow_unicode=True, sort_keys=False,
                              default_flow_style=draw(st.sampled_from([False, None, True])))
    except ValueError:  # an int past Python's str limit
        text = yaml.safe_dump(FALLBACK_BASE)
    return _encode(draw, text)


# --- 2. YAML grammar, written as text ---------------------------------------------------------------
# A document is a small tree of nodes, rendered to text with a style drawn per node:
#   ("s", text)                  a scalar, already in YAML syntax (plain, quoted, tagged, ...)
#   ("a", name)                  an alias *name
#   ("q", text)                  only as a key: an explicit key written "? text"
#   ("blk", lines, flow_text)    pre-rendered block lines (deep nesting), or its flow form
#   ("seq", [node], props)       props: "" or "&anchor " or "!tag " prefixes
#   ("map", [(key, node)], props)
_PLAIN_SAFE = re.compile(r"[A-Za-z_][A-Za-z0-9_.\-]*\Z")
_RESERVED = {"null", "true", "false", "yes", "no", "on", "off", "y", "n", "~", "nan", "inf"}


def _scalar_text(v) -> str:
    if v is None:
        return "null"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return ".nan"
        if math.isinf(v):
            return ".inf" if v > 0 else "-.inf"
        return repr(v)
    if isinstance(v, _Raw):
        return v.text
    s = str(v)
    if _PLAIN_SAFE.match(s) and s.lower() not in _RESERVED:
        return s
    return json.dumps(s)


class _Raw:
    """A scalar given as YAML text (for values Python cannot write, or must be written one exact way)."""

    def __init__(self, text: str):
        self.text = text


def _to_node(v):
    if isinstance(v, dict):
        return ("map", [(("s", _scalar_text(k)), _to_node(x)) for k, x in v.items()], "")
    if isinstance(v, list | tuple):
        return ("seq", [_to_node(x) for x in v], "")
    return ("s", _scalar_text(v))


def _flow(node) -> str:
    kind = node[0]
    if kind == "s":
        return node[1]
    if kind == "a":
        return "*" + node[1]
    if kind == "q":
        return node[1]
    if kind == "blk":
        return node[2]
    items = node[1]
    if kind == "seq":
        return node[2] + "[" + ", ".join(_flow(c) for c in items) + "]"
    return node[2] + "{" + ", ".join(_flow_key(k) + ": " + _flow(v) for k, v in items) + "}"


def _flow_key(k) -> str:
    return _flow(k) if k[0] in ("s", "a") else "? " + _flow(k)


_STEPS = st.sampled_from([1, 2, 2, 2, 2, 3, 4, 8])


def _block_value(draw, v, indent: int, head: str, out: list[str]) -> None:
    kind = v[0]
    if kind in ("s", "a", "q"):
        out.append(head + " " + _flow(v))
        return
    if kind == "blk":
        out.append(head)
        pad = " " * (indent + draw(_STEPS))
        out.extend(pad + line for line in v[1])
        return
    items, props = v[1], v[2]
    if not items or draw(st.integers(0, 3)) == 0:
        out.append(head + " " + _flow(v))
        return
    out.append(head + (" " + props.strip() if props else ""))
    step = draw(_STEPS)
    if kind == "map":
        _block_map(draw, items, indent + step, out)
    else:
        _block_seq(draw, items, indent + step, out)


def _block_map(draw, entries, indent: int, out: list[str]) -> None:
    pad = " " * indent
    for k, v in entries:
        if k[0] in ("s", "a") and len(_flow(k)) < 1000:
            _block_value(draw, v, indent, pad + _flow(k) + ":", out)
        else:
            out.append(pad + "? " + _flow(k))
            _block_value(draw, v, indent, pad + ":", out)


def _block_seq(draw, items, indent: int, out: list[str]) -> None:
    for item in items:
        _block_value(draw, item, indent, " " * indent + "-", out)


def _render(draw, node, style: str = "random") -> str:
    """A node as a YAML document: block, flow, or (per node) a mix."""
    if node[0] != "map" or style == "flow" or (style == "random" and draw(st.integers(0, 5)) == 0):
        return _flow(node) + "\n"
    out: list[str] = []
    if node[2]:
        out.append("--- " + node[2].strip())
    _block_map(draw, node[1], draw(st.sampled_from([0, 0, 0, 1, 2])) if style == "random" else 0, out)
    return "\n".join(out) + "\n"


_ODD_PLAIN = [
    "1e3", "1E3", "-1e-3", "+1e+3", "1e400", "-1e400", "1e-400", "4.9e-324", "0x1F", "0X1f", "-0x1F", "0o17",
    "0b101", "-0b1", "017", "08", "0_", "0x_", "0b_", "+0x_", "-0b__", "._", "-._", "1_000", "1_000.5", "1__0",
    ".inf", "-.inf", "+.inf", ".Inf", ".INF", ".nan", "-.nan", ".NaN", "nan", "inf", "~", "null", "Null", "NULL",
    "yes", "no", "on", "off", "y", "n", "Yes", "ON", "Off", "true", "True", "FALSE", "2020-01-01",
    "2020-01-01T12:00:00Z", "2001-12-14 21:59:43.10 -5", "2020-1-1", "12:30:00", "190:20:30.15", "-1:30",
    "1:60", "+12", "-0", "0.", ".5", "5.", "-.5", "1.0e+3", "1.e3", ".e3", "1e", "e3", "0x", "0o", "--1", "1..2",
    "=", "<<", "-", "?", ":", "--- x", "...", "a: b", "- a", "a #b", "a#b", "'", '"', "[", "]", "{", "}",
    "&", "*", "!", "|", ">", "%", "@", "`", "\\", "-x", "+x", "x:", "ümlaut", "名前", "😀",
]
_TAGGED = [
    "!!float abc", "!!float ''", "!!float 1e999", "!!float .nan", "!!float 1_0", "!!float 0x10", "!!float 1:2",
    "!!int abc", "!!int ''", "!!int 0x", "!!int 0xZZ", "!!int 0x1F", "!!int 0b102", "!!int 1e3", "!!int 12:30",
    "!!int -", "!!int 1.5", "!!int 0o17", "!!timestamp 2020-13-45", "!!timestamp 2020-02-30",
    "!!timestamp 2020-01-01T25:61:61", "!!timestamp abc", "!!timestamp ''", "!!bool maybe", "!!bool ''",
    "!!bool yes", "!!null x", "!!null ''", "!!str 1", "!!str", "!!binary '!!!'", "!!binary aGVsbG8=",
    "!!binary ''", "!!set {a, b}", "!!set [a]", "!!set 1", "!!omap [a: 1, b: 2]", "!!omap [1, 2]",
    "!!omap {a: 1}", "!!omap [{a: 1, b: 2}]", "!!pairs [a: 1, a: 2]", "!!pairs 3", "!!seq {a: 1}", "!!map [1]",
    "!!str [1]", "!!merge x", "!!value x", "!!yaml x", "!!python/object:os.system {}",
    "!!python/object/apply:os.system ['true']", "!!python/name:os.system ''", "!!python/tuple [1, 2]",
    "!foo bar", "!foo [1]", "!<tag:yaml.org,2002:int> 12", "!<!> 1", "!<tag:yaml.org,2002:float> x", "! 1",
    "!!int", "!!float", "!e!x 1", "!<> 1",
]
_QUOTED = [
    '"\\x00"', '"\\0"', '"\\N"', '"\\_"', '"\\L"', '"\\P"', '"\\e"', '"\\U0010FFFF"', '"\\U00110000"', '"\\q"',
    '"\\ud800"', '"\\udfff\\ud800"', '"a\\nb"', '"\\t"', "'it''s'", "''", '""', "'a\nb'", '"\\u202e"',
    '"\\x85"', '"\\u2028"', '"\\uFEFF"', '"x\\', "'unterminated", '"1e3"', "'null'", '"\\r\\n"',
]
_KEYS = [
    "? [a, b]", "? {a: 1}", "? [name]", "1", "-1", "1.5", "null", "~", "true", "no", ".nan", ".inf",
    "2020-01-01", "12:30", "0x10", "!!binary aGk=", "!!int 1", "!!float 1", "'name'", '"name"', "''", "? ''",
    "<<", "? !!set {a}", "? &k name", "*undefined", "[a]", "{a: 1}", "name ", " name", "Name", "na\\me",
    '"na\\u0000me"', "? ~",
]


@st.composite
def _huge_number(draw) -> str:
    n = draw(st.integers(400, 5000))
    form = draw(st.sampled_from(["dec", "dec", "neg", "hex", "bin", "oct", "sexa", "float", "tiny", "exp",
                                 "underscore", "tag_int"]))
    if form == "dec":
        return "1" + "0" * n
    if form == "neg":
        return "-9" + "9" * n
    if form == "hex":
        return "0x" + "f" * n
    if form == "bin":
        return "0b1" + "0" * n
    if form == "oct":
        return "0" + "7" * n
    if form == "sexa":
        return "1" + ":59" * min(n, 3000)
    if form == "float":
        return "1." + "3" * n
    if form == "tiny":
        return "0." + "0" * n + "1"
    if form == "exp":
        return "1e" + "9" * min(n, 50)
    if form == "underscore":
        return "1" + "_0" * n
    return "!!int " + "7" * n


_ODD_SCALAR = st.one_of(st.sampled_from(_ODD_PLAIN), st.sampled_from(_TAGGED), st.sampled_from(_QUOTED),
                        _huge_number(), st.text(max_size=20).map(json.dumps),
                        st.floats().map(repr), st.integers().map(str))


def _positions(node, out=None):
    """Pre-order (document order) value positions: (list, index, is_map)."""
    out = [] if out is None else out
    if node[0] in ("map", "seq"):
        for i, item in enumerate(node[1]):
            out.append((node[1], i, node[0] == "map"))
            _positions(item[1] if node[0] == "map" else item, out)
    return out


def _get(pos):
    lst, i, is_map = pos
    return lst[i][1] if is_map else lst[i]


def _set(pos, node) -> None:
    lst, i, is_map = pos
    if is_map:
        lst[i] = (lst[i][0], node)
    else:
        lst[i] = node


def _with_props(node, props: str):
    if node[0] in ("map", "seq"):
        return (node[0], node[1], props + node[2])
    if node[0] == "s":
        return ("s", props + node[1])
    return node


@st.composite
def _alias_bomb(draw) -> str:
    """[&b0 [x, x, ...], &b1 [*b0, *b0, ...], ...]: width**levels leaves from width*levels aliases."""
    levels = draw(st.integers(1, 12))
    width = draw(st.sampled_from([2, 3, 12, min(12, 100 // levels), min(12, 100 // levels)]))  # mostly <= 100
    leaf = draw(st.sampled_from(["1", "lol", "{a: 1}", "[]", '"x"']))
    parts = ["&b0 [" + ", ".join([leaf] * width) + "]"]
    for k in range(1, levels + 1):
        parts.append(f"&b{k} [" + ", ".join([f"*b{k - 1}"] * width) + "]")
    if draw(st.booleans()):
        return "[" + ", ".join(parts) + "]"
    return "{" + ", ".join(f"l{k}: {p}" for k, p in enumerate(parts)) + "}"


@st.composite
def _deep_flow(draw) -> str:
    n = draw(st.integers(1, 3000))
    kind = draw(st.sampled_from(["seq", "map", "mixed", "unbalanced"]))
    if kind == "seq":
        return "[" * n + "1" + "]" * n
    if kind == "map":
        return "{a: " * n + "1" + "}" * n
    if kind == "mixed":
        return "[{a: " * (n // 2) + "1" + "}]" * (n // 2)
    return "[" * n + "1" + "]" * draw(st.integers(0, n))


@st.composite
def _deep_block(draw):
    n = draw(st.integers(1, 1000))
    if draw(st.booleans()):
        lines = ["- " * min(3 * n, 3000) + "1"]
        return ("blk", lines, "[" * min(3 * n, 3000) + "1" + "]" * min(3 * n, 3000))
    step = 1 if n > 600 else draw(st.sampled_from([1, 2]))
    lines = [" " * (i * step) + f"k{i % 10}:" for i in range(n)] + [" " * (n * step) + "1"]
    return ("blk", lines, "{k: " * n + "1" + "}" * n)


_TARGET_KEYS = ["name", "description", "plant", "duration_s", "rate_hz", "path", "initial", "expect", "aircraft"]


def _grammar_edit(draw, tree) -> None:
    positions = _positions(tree)
    kind = draw(st.sampled_from(["odd", "odd", "odd", "huge", "anchor", "undefined_alias", "merge", "duplicate",
                                 "nonstring_key", "long_key", "deep_flow", "deep_block", "bomb", "tag", "delete",
                                 "to_seq", "recursive"]))
    if not positions:
        return
    pos = draw(st.sampled_from(positions))
    maps = [n for n in [tree] + [_get(p) for p in positions] if n[0] == "map"]
    if kind == "odd":
        _set(pos, ("s", draw(_ODD_SCALAR)))
    elif kind == "huge":
        _set(pos, ("s", draw(_huge_number())))
    elif kind == "anchor":
        i = positions.index(pos)
        name = draw(st.sampled_from(["a", "a1", "x-y", "ü", "a:b", "&", "x" * 200]))
        _set(pos, _with_props(_get(pos), f"&{name} "))
        later = positions[i + 1:]
        for q in draw(st.lists(st.sampled_from(later), max_size=3)) if later else []:
            _set(q, ("a", name))
    elif kind == "undefined_alias":
        _set(pos, ("a", draw(st.sampled_from(["nowhere", "a", "*", ""]))))
    elif kind == "merge":
        m = draw(st.sampled_from(maps))
        value = draw(st.sampled_from([("a", "nowhere"), ("s", "1"), ("s", "[]"), ("s", "{radius_m: 3}"),
                                      ("s", "[{a: 1}, 2]"), ("s", "{name: merged}")]))
        m[1].insert(draw(st.integers(0, len(m[1]))), (("s", "<<"), value))
    elif kind == "duplicate":
        m = draw(st.sampled_from(maps))
        if m[1]:
            k, v = draw(st.sampled_from(m[1]))
            other = draw(st.sampled_from([v, ("s", draw(_ODD_SCALAR)), ("map", [], ""),
                                          _to_node(draw(st.sampled_from(BASE_DOCS)).get("path", {}))]))
            m[1].insert(draw(st.integers(0, len(m[1]))), (k, copy.deepcopy(other)))
    elif kind == "nonstring_key":
        m = draw(st.sampled_from(maps))
        key = draw(st.sampled_from(_KEYS))
        k = ("q", key[2:]) if key.startswith("? ") else ("s", key)
        m[1].insert(draw(st.integers(0, len(m[1]))), (k, ("s", draw(st.sampled_from(["1", "x", "null", "[1]"])))))
    elif kind == "long_key":
        m = draw(st.sampled_from(maps))
        n = draw(st.sampled_from([41, 1000, 1025, 5000, 100_000, 500_000]))
        text = draw(st.sampled_from(["k", "name", "é", "_"])) * (n // 4 + 1)
        k = ("q", text) if draw(st.booleans()) else ("s", text)
        m[1].insert(draw(st.integers(0, len(m[1]))), (k, ("s", "1")))
    elif kind == "deep_flow":
        _set(pos, ("s", draw(_deep_flow())))
    elif kind == "deep_block":
        _set(pos, draw(_deep_block()))
    elif kind == "bomb":
        target = draw(st.sampled_from(positions[:1] + [p for p in positions if p[2] and p[0][p[1]][0][1]
                                                       in _TARGET_KEYS] + [pos]))
        _set(target, ("s", draw(_alias_bomb())))
    elif kind == "tag":
        tag = draw(st.sampled_from(["!!omap ", "!!set ", "!!pairs ", "!foo ", "!!python/object:os.system ", "!!seq ",
                                    "!!map ", "!!str ", "!!binary ", "!!float ", "!!int ", "!!null ", "!!bool "]))
        _set(pos, _with_props(_get(pos), tag))
    elif kind == "delete":
        del pos[0][pos[1]]
    elif kind == "to_seq":
        node = _get(pos)
        if node[0] == "map":
            _set(pos, ("seq", [v for _, v in node[1]], node[2]))
        elif node[0] == "seq":
            _set(pos, ("map", [(("s", str(i)), v) for i, v in enumerate(node[1])], node[2]))
    else:  # a node holding an alias of itself
        node = _get(pos)
        if node[0] in ("map", "seq"):
            inner = node[1] + ([(("s", "self"), ("a", "r"))] if node[0] == "map" else [("a", "r")])
            _set(pos, (node[0], inner, "&r " + node[2]))


_SPECIAL_DOCS = [
    "", "\n", "---", "---\n...", "...", "~", "null", "[]", "{}", "- a", "a", "1", "!!map {}", "*a", "&a", "? ", ":",
    "{", "[", "'", '"', "%YAML", "%YAML 1.1\n---\n{}", "# only a comment", "--- !!str\nname: x", "!!python/none ''",
    "--- |\n  text", "--- >\n  folded", "-\n-\n-", "? a\n? b", "name: a\nname: b\npath: {}",
    "&a [*a]", "&a {x: *a}", "<<: {name: a}", "\t", "\ufeff", "\x00", "name: fuzz\n\x00",
]


def _text_transform(draw, text: str) -> str:
    kind = draw(st.sampled_from(["multi_doc", "end_marker", "directive", "comments", "tabs", "crlf", "bom",
                                 "control", "unicode", "pad", "trailing"]))
    lines = text.split("\n")
    if kind == "multi_doc":
        other = draw(st.sampled_from(["", "name: other\n", text, "...\n", "---\n"]))
        return draw(st.sampled_from(["", "---\n", "--- "])) + text + "---\n" + other
    if kind == "end_marker":
        return text + "...\n" + draw(st.sampled_from(["", "name: after\n", "---\n", "garbage: [", "# c\n"]))
    if kind == "directive":
        return draw(st.sampled_from(["%YAML 1.1\n", "%YAML 1.2\n", "%YAML 2.0\n", "%YAML 1.1\n%YAML 1.1\n",
                                     "%TAG !e! tag:e.com,2000:\n", "%FOO bar\n", "%YAML\n"])) + "---\n" + text
    if kind == "comments":
        for _ in range(draw(st.integers(1, 5))):
            i = draw(st.integers(0, len(lines) - 1))
            c = draw(st.sampled_from([" # c", "#c", " #", " # ---", " # : [", "\n# line", "\n  # indented",
                                      " #\x85x", " # \u2028"]))
            lines[i] = lines[i] + c
        return "\n".join(lines)
    if kind == "tabs":
        for _ in range(draw(st.integers(1, 3))):
            i = draw(st.integers(0, len(lines) - 1))
            stripped = lines[i].lstrip(" ")
            lines[i] = draw(st.sampled_from(["\t", "\t\t", " \t", "\t "])) + stripped if draw(st.booleans()) else \
                lines[i].replace(": ", ":\t", 1)
        return "\n".join(lines)
    if kind == "crlf":
        nl = draw(st.sampled_from(["\r\n", "\r", "\x85", "\u2028", "\n\r", "mixed"]))
        if nl == "mixed":
            return "".join(line + ("\r\n" if i % 2 else "\n") for i, line in enumerate(lines))
        return nl.join(lines)
    if kind == "bom":
        pos = draw(st.sampled_from([0, 0, len(text), draw(st.integers(0, len(text)))]))
        return text[:pos] + "\ufeff" + text[pos:]
    if kind in ("control", "unicode"):
        pool = (["\x00", "\x01", "\x07", "\x08", "\x0b", "\x0c", "\x1b", "\x7f", "\x80", "\x9f", "\ufffe", "\uffff"]
                if kind == "control" else ["\u200b", "\u202e", "\u00a0", "\u3000", "\U0001F600", "\u0301", "\ud800"])
        for _ in range(draw(st.integers(1, 3))):
            pos = draw(st.integers(0, len(text)))
            text = text[:pos] + draw(st.sampled_from(pool)) + text[pos:]
        return text
    if kind == "pad":  # just below, at and above the 1 MB limit
        target = draw(st.sampled_from([999_990, 1_000_000, 1_000_001, 1_100_000]))
        return text + "#" + "x" * max(0, target - len(text.encode("utf-8", "surrogatepass")) - 2) + "\n"
    return text.rstrip("\n") if draw(st.booleans()) else text + "\n" * draw(st.integers(2, 50))


@st.composite
def grammar_documents(draw):
    """YAML written as text: shipped scenarios as node trees, 0-4 grammar edits (odd scalars, tags, anchors,
    aliases and alias bombs, duplicate/non-string/long keys, deep flow and block nesting, merges,
    self-references), rendered in mixed block/flow style, then 0-3 text transforms (multiple documents,
    directives, comments, tabs, line endings, BOMs, control characters, padding to the size limit)."""
    if draw(st.integers(0, 9)) == 0:
        text = draw(st.sampled_from(_SPECIAL_DOCS))
    else:
        tree = _to_node(draw(st.sampled_from(BASE_DOCS)))
        for _ in range(draw(st.sampled_from([0, 1, 1, 1, 2, 3, 4]))):  # mostly one edit: it reaches deeper
            _grammar_edit(draw, tree)
        text = _render(draw, tree)
    for _ in range(draw(st.integers(0, 3))):
        text = _text_transform(draw, text)
    return _encode(draw, text)


# --- 3. semantically hostile, well-typed documents -------------------------------------------------
def _waypoints(draw) -> list:
    n = draw(st.integers(2, 1000))
    pattern = draw(st.sampled_from(["same", "consecutive_dup", "closed", "collinear", "reversal", "far_corners",
                                    "far_random", "tiny_steps", "spiral"]))
    rnd = random.Random(draw(st.integers(0, 2**32 - 1)))
    if pattern == "same":
        p = [rnd.uniform(-1e5, 1e5), rnd.uniform(-1e5, 1e5)]
        return [list(p) for _ in range(n)]
    if pattern == "consecutive_dup":
        pts = [[0.0, 0.0], [300.0, 0.0], [300.0, 0.0], [300.0, 300.0]]
        return pts + [[300.0, 300.0]] * min(n, 10)
    if pattern == "closed":
        return [[0.0, 0.0], [300.0, 0.0], [300.0, 300.0], [0.0, 0.0]]
    if pattern == "collinear":
        return [[float(i * 100), 0.0] for i in range(n)]
    if pattern == "reversal":
        return [[0.0, 0.0], [300.0, 0.0], [0.0, 0.0], [300.0, 0.0]][: max(n, 3)]
    if pattern == "far_corners":
        corners = [[-1e5, -1e5], [1e5, 1e5], [-1e5, 1e5], [1e5, -1e5]]
        return [corners[i % 4] for i in range(n)]
    if pattern == "far_random":
        return [[round(rnd.uniform(-1e5, 1e5), 3), round(rnd.uniform(-1e5, 1e5), 3)] for _ in range(n)]
    if pattern == "tiny_steps":
        return [[i * 1e-9, (i % 2) * 1e-9] for i in range(n)]
    return [[1000 * math.cos(i) * i / n, 1000 * math.sin(i) * i / n] for i in range(n)]


def _set_in(doc: dict, dotted: str, value) -> None:
    parts = dotted.split(".")
    node = doc
    for p in parts[:-1]:
        if not isinstance(node.get(p), dict):
            node[p] = {}
        node = node[p]
    node[parts[-1]] = value


_NAMES = ["1e3", "1E3", "0x10", "null", "true", "no", "-x", "_x", ".x", "x", "a" * 64, "a" * 65, "ñame", "名前",
          "Ⅻ", "a\u0301", "١٢٣", "x y", "x/../y", "", " ", "CON", "a.b-c_d"]


def _hostile_edit(draw, doc: dict) -> None:
    kind = draw(st.sampled_from(["alpha", "throttle", "waypoints", "circle", "line", "figure_eight", "duration",
                                 "rate", "guidance", "expect", "s0", "name", "wind", "memory_bomb", "initial",
                                 "gains", "faults", "references", "reduced_disturbance", "seed", "aircraft",
                                 "law", "description"]))
    tiny_or_huge = st.sampled_from([5e-324, 1e-300, 1e-9, 1e-3, 1.0, 1e3, 1e4, 1e5, 1e6, 1e300])
    if kind == "alpha":
        a = draw(st.floats(-90, 90))
        b = draw(st.sampled_from([a, -a, a - 1e-9, draw(st.floats(-90, 90))]))
        _set_in(doc, "limits.alpha_min_deg", max(a, b))
        _set_in(doc, "limits.alpha_max_deg", min(a, b))
    elif kind == "throttle":
        lo = draw(st.sampled_from([0.0, 0.5, 1.0, 1e-9]))
        _set_in(doc, "limits.throttle_min", lo)
        _set_in(doc, "limits.throttle_max", draw(st.sampled_from([lo, min(1.0, lo + 1e-12), 1.0])))
    elif kind == "waypoints":
        doc["path"] = {"type": "waypoints", "points_m": _waypoints(draw),
                       "fillet_radius_m": draw(st.sampled_from([1e-9, 1e-6, 1.0, 50.0, 1e4]))}
    elif kind == "circle":
        doc["path"] = {"type": "circle", "radius_m": draw(tiny_or_huge),
                       "centre_m": draw(st.sampled_from([[0, 0], [1e5, -1e5], [-1e5, 1e5]])),
                       "start_angle_deg": draw(st.sampled_from([0, 360, -360, 359.999])),
                       "clockwise": draw(st.booleans())}
    elif kind == "line":
        doc["path"] = {"type": "line", "length_m": draw(tiny_or_huge),
                       "heading_deg": draw(st.sampled_from([0, 360, -360])),
                       "start_m": draw(st.sampled_from([[0, 0], [1e5, 1e5], [-1e5, -1e5]]))}
    elif kind == "figure_eight":
        doc["path"] = {"type": "figure_eight", "half_length_m": draw(tiny_or_huge),
                       "centre_m": draw(st.sampled_from([[0, 0], [1e5, 1e5]]))}
    elif kind == "duration":
        doc["duration_s"] = draw(st.sampled_from([5e-324, 1e-300, 1e-9, 1e-3, 0.0124, 0.0125, 1 / 120, 7200,
                                                  7200.000001]))
    elif kind == "rate":
        doc["rate_hz"] = draw(st.sampled_from([20, 19.999999, 2000, 2000.000001, 10000, 1e-300]))
    elif kind == "guidance":
        rate = doc.get("rate_hz", 120)
        g = draw(st.sampled_from([7, 33.3, 1e-300, 5e-324, 1e-5, 0.001, 10000, rate, rate * (1 + 1e-12),
                                  rate / 3, rate / 7, rate * 2]))
        _set_in(doc, "controller.guidance_rate_hz", g)
    elif kind == "expect":
        metric = draw(st.sampled_from(_METRICS))
        bound = draw(st.sampled_from(["max", "min"]))
        value = draw(st.sampled_from([10**400, -(10**400), 10**4000, 2**1024, 2**1023, 1e308, -0.0, 0,
                                      _Raw("0x" + "f" * 300), _Raw("0x" + "f" * 5000)]))
        _set_in(doc, f"expect.{bound}", {metric: value})
        if draw(st.booleans()):
            _set_in(doc, "expect.after_s", draw(st.sampled_from([0, 1e300, 10**400, 7200, 1e-300])))
        if draw(st.booleans()):
            _set_in(doc, "expect.fault", draw(st.sampled_from([*_FAULTS, "none", ""])))
    elif kind == "s0":
        _set_in(doc, "initial.s0_m", draw(st.sampled_from([1e6, 1e15, 1e300, -1e300, 5e-324, -1e6, 1.7e308,
                                                           10**300])))
    elif kind == "name":
        name = draw(st.sampled_from(_NAMES))
        doc["name"] = draw(st.sampled_from([name, _Raw(name) if name and _PLAIN_SAFE.match(name) else name]))
    elif kind == "wind":
        doc["plant"] = "jsbsim"
        _set_in(doc, "environment.wind_ned_mps", [draw(st.sampled_from([50, -50, 49.999, 0])) for _ in range(3)])
        _set_in(doc, "environment.turbulence", draw(st.sampled_from(["severe", "moderate", "none"])))
    elif kind == "memory_bomb":
        doc.update(plant="reduced", rate_hz=10000, duration_s=draw(st.sampled_from([2000, 1999.9999, 7200])))
        doc.pop("environment", None)
        if draw(st.booleans()):
            doc.update(plant="jsbsim", rate_hz=2000, duration_s=7200)
            _set_in(doc, "controller.guidance_rate_hz", 2000)
    elif kind == "initial":
        key, values = draw(st.sampled_from([
            ("altitude_m", [0, 5000, 1e-300]), ("airspeed_mps", [5e-324, 1e-9, 60]), ("heading_deg", [360, -360]),
            ("gamma_deg", [45, -45]), ("pitch_deg", [60, -60]), ("throttle", [0, 1]), ("trimmed", [False]),
            ("x_m", [1e5, -1e5]), ("y_m", [1e5, -1e5])]))
        _set_in(doc, f"initial.{key}", draw(st.sampled_from(values)))
    elif kind == "gains":
        key = draw(st.sampled_from(["k_v", "k_gamma", "k_theta1", "k_theta2", "k_s", "k_omega", "psi_a_deg",
                                    "k_delta_per_m"]))
        _set_in(doc, f"controller.gains.{key}", draw(st.sampled_from([5e-324, 1e-300, 90, 100, 1e4])))
        if draw(st.booleans()):
            _set_in(doc, "controller.sign_epsilon", draw(st.sampled_from([5e-324, 10])))
    elif kind == "law":  # an autopilot's law with its gains at their bounds (and keys of the wrong law)
        law = draw(st.sampled_from(["l1_tecs", "npfg_tecs", "flores", "l1tecs", ""]))
        key = draw(st.sampled_from(["l1_period_s", "l1_damping", "l1_xtrack_i", "npfg_period_s", "npfg_damping",
                                    "npfg_roll_time_constant_s", "tecs_time_const_s", "tecs_spd_weight",
                                    "tecs_climb_max_mps", "tecs_sink_min_mps", "tecs_throttle_cruise", "k_v"]))
        doc["controller"] = {"law": law, "tuning": draw(st.sampled_from(["published", "retuned", "tuned"])),
                             "gains": {key: draw(st.sampled_from([5e-324, 0, 1e-3, 0.3, 1, 2, 30, 60, 100]))}}
    elif kind == "faults":
        key = draw(st.sampled_from(["stall_time_s", "overspeed_mps", "max_bank_deg", "max_pitch_deg",
                                    "max_body_rate_rad_s", "max_cross_track_m"]))
        _set_in(doc, f"faults.{key}", draw(st.sampled_from([5e-324, 1e-300, 1e-9])))
    elif kind == "references":
        key, values = draw(st.sampled_from([
            ("airspeed_mps", [5e-324, 1e-9, 60]), ("cl_design", [5e-324, 3]), ("gamma_limit_deg", [5e-324, 30]),
            ("altitude_gain_deg_per_m", [5e-324, 20]), ("altitude_hold_m", [0, 5000]), ("gamma_deg", [20, -20])]))
        _set_in(doc, f"references.{key}", draw(st.sampled_from(values)))
    elif kind == "reduced_disturbance":
        doc["plant"] = "reduced"
        doc.pop("environment", None)
        _set_in(doc, "environment.psi_disturbance_amplitude", draw(st.sampled_from([1000, 5e-324])))
        _set_in(doc, "environment.psi_disturbance_frequency_rad_s", draw(st.sampled_from([1000, 5e-324])))
    elif kind == "seed":
        _set_in(doc, "environment.seed", draw(st.sampled_from([0, 2**31 - 1, 2**31, _Raw("0x" + "f" * 1200)])))
    elif kind == "aircraft":
        doc["aircraft"] = draw(st.sampled_from(["uav3kg", "UAV3KG", "../uav3kg", "", ".", "uav3kg/", "a" * 300]))
    else:
        doc["description"] = draw(st.sampled_from(["x" * 2000, "x" * 2001, "\x00", "\ud800", "é" * 2000]))


@st.composite
def hostile_documents(draw):
    """A shipped scenario with 1-3 well-typed but hostile values, rendered as plain YAML (block style)."""
    doc = copy.deepcopy(draw(st.sampled_from(BASE_DOCS)))
    for _ in range(draw(st.integers(1, 3))):
        _hostile_edit(draw, doc)
    text = _render(draw, _to_node(doc), style=draw(st.sampled_from(["block", "block", "random"])))
    return _cap(text.encode("utf-8", "surrogatepass"))


CLASSES = {"mutation": mutated_documents(), "grammar": grammar_documents(), "hostile": hostile_documents()}


def scenario_documents():
    """YAML text (bytes) from any class: mutations of the shipped scenarios, grammar-level YAML text, and
    hostile well-typed documents."""
    return st.one_of(*CLASSES.values())


# --- the oracle -------------------------------------------------------------------------------------
def _checked(message: str) -> str:
    if not message.isprintable() or ": " not in message or FILE not in message:
        raise AssertionError(f"rejection is not one located line naming {FILE}: {message!r:.300}")
    return message


def check_document(raw: bytes, fly_s: float = 0.0) -> tuple[str, str]:
    """('valid', name) or ('rejected', the one-line message); anything else raises.

    The document is loaded as the file `fuzz.yaml` (as load_scenario would: parse errors get the file
    prefixed). With fly_s > 0 a valid document is also flown for that long: it must complete or end in a
    named fault.
    """
    try:
        data = parse_yaml_text(raw)
    except InputError as e:
        return "rejected", _checked(str(InputError(f"{FILE}: {e.where}" if e.where else FILE, e.what)))
    try:
        sc = scenario_from_data(data, FILE)
    except InputError as e:
        return "rejected", _checked(str(e))
    if fly_s > 0:
        from fwjsb.flight.loop import run

        flight = run(sc.model_copy(update={"duration_s": min(sc.duration_s, fly_s)}))
        if flight.status not in ("completed", "path_complete", "fault"):
            raise AssertionError(f"flight ended {flight.status}")
        if flight.fault is not None and flight.fault.name == "internal_error":  # a bug, not a named fault
            raise AssertionError(f"valid scenario crashed in flight: {flight.fault.detail}")
    return "valid", sc.name
