"""Scenario fuzzing (needs the test extra: hypothesis): generators of documents and mutations, and the oracle.

The oracle: loading a document must either succeed or raise InputError with a single located line.
Any other exception is a defect. Used by tests/test_fuzz_scenarios.py and benchmarks/fuzz_scenarios.py.
"""

from __future__ import annotations

import yaml
from hypothesis import strategies as st

from fwjsb.errors import InputError
from fwjsb.scenario import parse_yaml_text, scenario_from_data

BASE = {
    "name": "fuzz", "plant": "jsbsim", "duration_s": 30, "rate_hz": 120,
    "initial": {"x_m": 0, "y_m": -50, "altitude_m": 100, "airspeed_mps": 13, "heading_deg": 0, "s0_m": None},
    "references": {"gamma_deg": 0, "altitude_hold_m": 100},
    "path": {"type": "circle", "centre_m": [0, 0], "radius_m": 40},
    "controller": {"mode": "practical", "gains": {"k_v": 2}},
    "limits": {"bank_deg": 45},
    "environment": {"wind_ned_mps": [0, 3, 0], "turbulence": "light", "seed": 1},
    "expect": {"after_s": 30, "max": {"cross_track_rms_m": 1.0}},
}

_scalars = st.one_of(
    st.none(), st.booleans(), st.integers(-10**12, 10**12), st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=30), st.sampled_from(["circle", "line", "paper", "practical", "exact", "tanh", "light", ""]))
_values = st.recursive(_scalars, lambda inner: st.one_of(st.lists(inner, max_size=4),
                                                        st.dictionaries(st.text(max_size=12), inner, max_size=4)),
                       max_leaves=12)


def _paths(doc, prefix=()):
    out = [prefix] if prefix else []
    if isinstance(doc, dict):
        for k, v in doc.items():
            out += _paths(v, prefix + (k,))
    return out


@st.composite
def scenario_documents(draw):
    """YAML text (bytes): a valid document, or one with 1-3 mutations (wrong types, bad values, missing and
    unknown keys, NaN/inf, huge numbers, deep nesting, wrong encodings)."""
    import copy

    doc = copy.deepcopy(BASE)
    for _ in range(draw(st.integers(0, 3))):
        paths = _paths(doc)
        target = draw(st.sampled_from(paths))
        parent = doc
        for key in target[:-1]:
            parent = parent[key]
        kind = draw(st.sampled_from(["replace", "delete", "unknown_key", "deep", "huge"]))
        if not isinstance(parent, dict) or target[-1] not in parent:
            continue
        if kind == "replace":
            parent[target[-1]] = draw(_values)
        elif kind == "delete":
            del parent[target[-1]]
        elif kind == "unknown_key":
            parent[draw(st.text(min_size=1, max_size=12))] = draw(_values)
        elif kind == "deep":
            value = 1
            for _ in range(draw(st.integers(10, 60))):
                value = [value]
            parent[target[-1]] = value
        else:
            parent[target[-1]] = draw(st.sampled_from([1e308, -1e308, 10**30, 2**63]))
    text = yaml.safe_dump(doc, allow_unicode=True).encode("utf-8")
    encoding = draw(st.sampled_from(["utf-8"] * 8 + ["latin-1", "utf-16", "garbage"]))
    if encoding == "garbage":
        pos = draw(st.integers(0, len(text)))
        text = text[:pos] + draw(st.binary(min_size=1, max_size=8)) + text[pos:]
    elif encoding != "utf-8":
        text = text.decode("utf-8").encode(encoding, errors="replace")
    return text


def check_document(raw: bytes, fly_s: float = 0.0) -> tuple[str, str]:
    """('valid', name) or ('rejected', the one-line message); anything else raises.

    With fly_s > 0 a valid document is also flown for that long: it must complete or end in a named fault.
    """
    try:
        sc = scenario_from_data(parse_yaml_text(raw), "fuzz.yaml")
    except InputError as e:
        return "rejected", str(e)
    if fly_s > 0:
        from fwjsb.sim import run

        flight = run(sc.model_copy(update={"duration_s": min(sc.duration_s, fly_s)}))
        if flight.status not in ("completed", "fault"):
            raise AssertionError(f"flight ended {flight.status}")
    return "valid", sc.name
