"""Fuzzing the newer inputs (needs the test extra: hypothesis): sweep specs, baseline and tune files, and their oracles.

- `sweep_specs()`: the arguments of `fwjsb sweep` (--vary KEY=SPEC items, --runs, --seed, --laws) built from the
  shapes a spec has (lists, start:stop:count ranges, uniform/normal distributions) filled with hostile parts: keys
  that do not exist, list indices past the end, numbers beyond a float, NaN and inf, empty items, swapped bounds,
  nested brackets, YAML that parses to other types, plans of billions of flights.
- `sweep_files()`: the same as a sweep file (YAML with scenario: and vary:), written as text.
- `baseline_files()`: what `check --baseline` reads: valid baselines mutated (types, missing keys, NaN, huge
  numbers), deep nesting, long numbers, binary junk, YAML instead of JSON, other documents.
- `tune_files()`: what `fwjsb tune` reads: a valid tune file mutated (wrong types, strings for bools, huge numbers,
  NaN, unknown keys, missing sections, hostile cases and `set:` items), scalars spelled oddly, odd YAML documents.

Oracles: `check_sweep(args)` plans and builds every flight (flying none); `check_baseline(raw)` loads the file;
`check_tune_file(raw)` loads and checks the tune file (flying none; what it accepts is taken as written, no string
read as a bool), and runs `fwjsb tune` on a rejected one (exit 2, one line, nothing written, the file unchanged).
Each must succeed or raise one InputError line; anything else (another exception, a hang, a multi-line message)
is a defect. Plans are capped (the oracle builds at most MAX_BUILT flights of a valid plan) so a draw stays cheap.
"""

from __future__ import annotations

import copy
import json
import math

from hypothesis import strategies as st

from fwjsb.core.errors import InputError
from fwjsb.core.resources import SCENARIO_DIR

SCENARIO = str(SCENARIO_DIR / "circle-r40-calm.yaml")
MAX_BUILT = 64  # flights of a valid plan the oracle builds (a valid plan's first and last ones are always among them)

_KEYS = ["path.radius_m", "environment.seed", "environment.wind_ned_mps.1", "environment.wind_ned_mps.7",
         "environment.turbulence", "initial.airspeed_mps", "uncertainty.drag_scale", "uncertainty.mass_scale",
         "duration_s", "expect.after_s", "sensors.scale", "controller.law", "controller", "path", "path.radius",
         "", ".", "a..b", "path.0", "environment.wind_ned_mps.-1", "initial.altitude_m", "faults.max_cross_track_m",
         "path.centre_m.0", "environment.wind_ned_mps.1.2", "references.gamma_deg"]
_NUMBERS = ["0", "1", "-1", "40", "2.5", "1e308", "-1e308", "1e309", "5e-324", "nan", ".nan", ".inf", "-.inf", "inf",
            "1_000", "0x10", "9" * 400, "1e-400", "null", "~", "true", "a", "'1'", "[1]", "{a: 1}", "", " ", "1,",
            "(1)", "1:2"]


@st.composite
def _spec(draw) -> str:
    shape = draw(st.sampled_from(["list", "range", "uniform", "normal", "odd"]))
    n = st.sampled_from(_NUMBERS)
    if shape == "list":
        return ",".join(draw(st.lists(n, min_size=0, max_size=5)))
    if shape == "range":
        count = draw(st.sampled_from(["1", "2", "3", "5", "0", "-1", "2.5", "100000", "1000001", "1e9", "nan"]))
        return f"{draw(n)}:{draw(n)}:{count}"
    if shape in ("uniform", "normal"):
        return f"{shape}({draw(n)},{draw(n)})"
    return draw(st.sampled_from(["uniform(1)", "normal(1,2,3)", "uniform((1,2),3)", "lognormal(0,1)", "::", "1:2",
                                 "1:2:3:4", "uniform(1,2)x", "(", ")", ",,", "uniform(,)", "\x00", "é", "=",
                                 "1\n2"]))


_SANE = {"path.radius_m": ("30,40,50", "30:60:4", "uniform(35,60)", "normal(45,3)"),
         "environment.seed": ("1,2", "1:5:5", "7"),
         "environment.wind_ned_mps.1": ("0,2,4", "0:4:3", "uniform(-3,3)"),
         "uncertainty.drag_scale": ("0.9,1.1", "uniform(0.8,1.2)"),
         "initial.airspeed_mps": ("12,13", "uniform(12.5,13.5)")}


@st.composite
def sweep_specs(draw) -> dict:
    """{'vary': [KEY=SPEC, ...], 'runs', 'seed', 'laws'}: the command's arguments. Half start from a sensible
    sweep (then 0-2 of its parts made hostile), half are hostile throughout."""
    if draw(st.booleans()):
        keys = draw(st.lists(st.sampled_from(sorted(_SANE)), min_size=1, max_size=2, unique=True))
        vary = [f"{k}={draw(st.sampled_from(_SANE[k]))}" for k in keys]
        args = {"vary": vary, "runs": draw(st.sampled_from([1, 2, 3])), "seed": draw(st.sampled_from([0, 1, 42])),
                "laws": draw(st.sampled_from([None, "flores", "flores,npfg_tecs"]))}
        for _ in range(draw(st.sampled_from([0, 0, 1, 2]))):
            part = draw(st.sampled_from(["vary", "runs", "seed", "laws"]))
            hostile = draw(_hostile_specs())
            args[part] = hostile[part] if part != "vary" else [*vary[1:], *hostile["vary"][:1]] or vary
        return args
    return draw(_hostile_specs())


@st.composite
def _hostile_specs(draw) -> dict:
    vary = [f"{draw(st.sampled_from(_KEYS))}={draw(_spec())}" for _ in range(draw(st.integers(0, 3)))]
    if draw(st.booleans()):
        vary.append(draw(st.sampled_from(["noequals", "=1,2", "path.radius_m==1"])))
    return {"vary": vary,
            "runs": draw(st.sampled_from([1, 2, 3, 0, -1, 100_000, 1_000_000, 2**63])),
            "seed": draw(st.sampled_from([0, 1, 2**31 - 1, 2**31, -1])),
            "laws": draw(st.sampled_from([None, "flores", "flores,npfg_tecs", "l1_tecs", "nope", "flores,flores",
                                          ",", "flores,"]))}


@st.composite
def sweep_files(draw) -> bytes:
    """A sweep file as YAML text: its keys drawn, its values hostile."""
    lines = [f"scenario: {draw(st.sampled_from([SCENARIO, 'missing.yaml', '', '[a]', '.']))}"]
    vary = draw(st.lists(st.tuples(st.sampled_from(_KEYS), _spec()), min_size=0, max_size=3))
    lines.append("vary: {" + ", ".join(f"{json.dumps(k)}: {json.dumps(v)}" for k, v in vary) + "}"
                 if draw(st.booleans()) else f"vary: {draw(st.sampled_from(['null', '[]', '1', '{}', 'a']))}")
    for key, values in (("runs", ["1", "0", "2", "1e9", "'2'", "null"]), ("seed", ["0", "-1", "2147483648", "x"]),
                        ("laws", ["[flores]", "[]", "flores", "[nope]", "null"]), ("set", ["[]", "[duration_s=2]",
                                                                                         "[nonsense]", "x"]),
                        ("extra", ["1"])):
        if draw(st.booleans()):
            lines.append(f"{key}: {draw(st.sampled_from(values))}")
    return ("\n".join(lines) + "\n").encode()


def _one_line(e: InputError) -> str:
    message = str(e)
    if "\n" in message or "\r" in message or not message.isprintable() or not message.strip():
        raise AssertionError(f"rejection is not one printable line: {message!r:.300}")
    return message


def check_sweep(args: dict) -> tuple[str, str]:
    """('valid', N flights) or ('rejected', the line): plan the sweep, then build its first and last flights and a
    sample between (every flight when the plan is small). Anything else raises."""
    from fwjsb.studies import sweep, sweep_plan

    try:
        plan = sweep_plan.plan_from_args(SCENARIO, args["vary"], args["laws"], args["runs"], args["seed"],
                                    ["duration_s=2"])
        specs = sweep.flights(plan)
        n = len(specs)
        picks = range(n) if n <= MAX_BUILT else sorted({0, n - 1, *range(0, n, max(1, n // MAX_BUILT))})
        for i in picks:
            specs[i]
    except InputError as e:
        return "rejected", _one_line(e)
    return "valid", f"{n} flights"


def check_sweep_file(raw: bytes, folder) -> tuple[str, str]:
    from fwjsb.studies import sweep, sweep_plan

    path = folder / "fuzz-sweep.yaml"
    path.write_bytes(raw)
    try:
        plan = sweep_plan.plan_from_args(str(path), [], None, 1, 0, [])
        sweep.flights(plan)[0]
    except InputError as e:
        return "rejected", _one_line(e)
    return "valid", plan.scenario_file


# --- baselines -------------------------------------------------------------------------------------------
def _valid_baseline() -> dict:
    from fwjsb.evaluation.regression import DRIFT_DEFAULTS

    return {"scenario": "fuzz", "law": "flores", "metrics": {"fault": None, **{k: 0.5 for k in DRIFT_DEFAULTS}}}


_VALUES = [None, True, "x", "", [], {}, [1], 1e308, -1e308, 10**400, math.nan, math.inf, -1, 0, 2**63, "0.1", "nan"]


@st.composite
def baseline_files(draw) -> bytes:
    kind = draw(st.sampled_from(["mutated", "mutated", "nested", "number", "junk", "yaml", "other"]))
    if kind == "mutated":
        doc = _valid_baseline()
        for _ in range(draw(st.integers(0, 3))):
            where = draw(st.sampled_from(["top", "metrics"]))
            target = doc if where == "top" or not isinstance(doc.get("metrics"), dict) else doc["metrics"]
            keys = list(target) + ["extra", "fault", "metrics"]
            key = draw(st.sampled_from(keys))
            if draw(st.booleans()) and key in target:
                del target[key]
            else:
                target[key] = copy.deepcopy(draw(st.sampled_from(_VALUES)))  # not _VALUES' own {} or []: a later
                # draw that mutates it would change the strategy between examples (hypothesis: FlakyStrategyDefinition)
        text = json.dumps(doc, allow_nan=True, default=str)
        return text.encode()
    if kind == "nested":
        depth = draw(st.sampled_from([10, 100, 1000, 100_000]))
        opener = draw(st.sampled_from(["[", "{\"a\": "]))
        return (opener * depth).encode()
    if kind == "number":
        digits = draw(st.sampled_from([10, 400, 5001, 100_000]))
        return ('{"metrics": {"fault": null, "cross_track_rms_m": ' + "9" * digits + "}}").encode()
    if kind == "junk":
        return draw(st.binary(min_size=0, max_size=2000))
    if kind == "yaml":
        return draw(st.sampled_from([b"metrics: {fault: null}\n", b"- a\n- b\n", b"&a [*a]\n",
                                     b"!!python/object:os.system ls\n", b"metrics: &m {fault: null, x: *m}\n",
                                     b"\xef\xbb\xbf{}", b"null", b""]))
    return draw(st.sampled_from([b"[]", b"1", b"\"metrics\"", b'{"metrics": []}', b'{"metrics": {"fault": 3}}',
                                 b'{"metrics": null}']))


def check_baseline(raw: bytes, folder) -> tuple[str, str]:
    """('valid', law) or ('rejected', the line) for a baseline file holding `raw`."""
    from fwjsb.evaluation.regression import baseline_path, load_baseline

    path = baseline_path(folder, "fuzz")
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(raw)
    try:
        found = load_baseline(folder, "fuzz")
    except InputError as e:
        return "rejected", _one_line(e)
    if found is None:
        raise AssertionError("an existing baseline file was reported as missing")
    return "valid", str(found["law"])


# --- tune files ------------------------------------------------------------------------------------------
def _valid_tune() -> dict:
    case = {"scenario": "circle-r40-calm", "set": ["duration_s=20", "expect.after_s=5"]}
    return {"law": "flores", "controller": {"mode": "practical"}, "gains": ["k_delta_per_m", "psi_a_deg"],
            "ranges": {"k_delta_per_m": [0.01, 0.1]}, "train": [case],
            "held_out": [{**case, "scenario": "figure-eight"}], "budget_flights": 8, "sampler": "tpe", "seed": 0,
            "batch": 2, "pruning": True, "cost": {"metric": "cross_track_rms_m", "fault": 100, "bank_saturation": 10,
                                                   "throttle_saturation": 10, "effort": 0}}


_TUNE_PATHS = [("law",), ("controller",), ("controller", "mode"), ("controller", "guidance_rate_hz"),
               ("controller", "gains"), ("gains",), ("gains", 0), ("ranges",), ("ranges", "k_delta_per_m"),
               ("ranges", "k_delta_per_m", 1), ("ranges", "k_s"), ("train",), ("train", 0), ("train", 0, "scenario"),
               ("train", 0, "set"), ("train", 0, "set", 1), ("train", 0, "extra"), ("held_out",),
               ("held_out", 0, "set", 0), ("budget_flights",), ("sampler",), ("seed",), ("batch",), ("pruning",),
               ("cost",), ("cost", "metric"), ("cost", "fault"), ("cost", "bank_saturation"), ("cost", "effort"),
               ("cost", "extra"), ("extra",)]
_SET_ITEMS = ["duration_s=5", "expect.after_s=50", "duration_s=20", "controller.guidance_rate_hz=20",
              "controller.gains.k_s=3", "controller.gains.k_delta_per_m=0.1", "controller.law=l1_tecs",
              "controller.gains_from=g.yaml", "controller={mode: paper}", "controller.gains={k_s: 3}",
              "controller.nonsense=1", "faults.max_cross_track_m=1", "path.radius_m=-1", "nonsense", "=1", ""]
_TUNE_VALUES = [None, True, False, "yes", "true", "1", "", "x", "é\x00", [], {}, [1], {"a": 1}, 0, 1, -1, 2.5, 1e308,
                -1e308, 10**400, 2**63, 2**32, math.nan, math.inf, -math.inf, "flores", "l1_tecs", "nosuchlaw", "cmaes",
                "circle-r40-calm", "missing.yaml", ".", "/dev/null", "k_s", "sign_epsilon", ["k_s", "k_s"], [0.01],
                [0.1, 0.01], [0.01, 0.1, 1], [1e-300, 1e300], "x" * 3000, *_SET_ITEMS, *[[i] for i in _SET_ITEMS],
                [{"scenario": "circle-r40-calm"}], [{}]]
_TUNE_SCALARS = [("pruning", "yes"), ("pruning", "'yes'"), ("pruning", "~"), ("pruning", "'true'"), ("seed", "0x10"),
                 ("seed", "0o17"), ("seed", "'7'"), ("budget_flights", "1e400"), ("budget_flights", "1_000"),
                 ("budget_flights", "8.0"), ("batch", "!!str 4"), ("batch", "!!float 2"), ("law", "*a"),
                 ("law", "&a flores"), ("law", "!!python/name:os.system"), ("cost", "{fault: .nan}"),
                 ("cost", "{fault: -.inf}"), ("cost", "{fault: 1e6}"), ("sampler", "TPE"), ("gains", "[k_s, k_s]"),
                 ("train", "[{scenario: circle-r40-calm, set: [duration_s=5, expect.after_s=5]}]"),
                 ("ranges", "{k_delta_per_m: [.nan, 0.1]}"), ("controller", "{mode: paper, law: flores}")]
_ODD_TUNE = [b"", b"null", b"[]", b"- law: flores\n", b"law: flores\nlaw: l1_tecs\n", b"a: &x [*x]\n",
             b"law: !!python/object:os.system ls\n", b"\xef\xbb\xbflaw: flores\n", b"law:\tflores\n",
             b"law: flores\ntrain: *missing\n", b"[" * 1000, b"law: \xff\xfe\n", b"\x00" * 64,
             b"law: flores\n---\nx: 1\n"]


def _set_at(doc, path: tuple, value, delete: bool) -> None:
    """doc[path] = value (or deleted), where the path still leads through mappings and lists."""
    node = doc
    for key in path[:-1]:
        ok = isinstance(node, dict) and key in node or isinstance(node, list) and isinstance(key, int) and \
            key < len(node)
        if not ok:
            return
        node = node[key]
    key = path[-1]
    if isinstance(node, dict) and not isinstance(key, int):
        if delete:
            node.pop(key, None)
        else:
            node[key] = value
    elif isinstance(node, list) and isinstance(key, int):
        if delete and key < len(node):
            del node[key]
        elif not delete:
            node[key:key + 1] = [value]


@st.composite
def tune_files(draw) -> bytes:
    import yaml

    kind = draw(st.sampled_from(["mutated", "mutated", "mutated", "scalar", "odd"]))
    if kind == "odd":
        return draw(st.sampled_from(_ODD_TUNE))
    doc = _valid_tune()
    if kind == "scalar":
        key, text = draw(st.sampled_from(_TUNE_SCALARS))
        doc.pop(key)
        return (yaml.safe_dump(doc, sort_keys=False) + f"{key}: {text}\n").encode()
    for _ in range(draw(st.sampled_from([0, 1, 1, 2, 3]))):
        value = copy.deepcopy(draw(st.sampled_from(_TUNE_VALUES)))  # not the pool's own [] or {} (FlakyStrategy)
        _set_at(doc, draw(st.sampled_from(_TUNE_PATHS)), value, delete=draw(st.booleans()))
    return yaml.safe_dump(doc, sort_keys=False, allow_unicode=True).encode()


def check_tune_file(raw: bytes, folder) -> tuple[str, str]:
    """('valid', law) or ('rejected', the line naming the file) for a tune file holding `raw`. A rejected file also
    through `fwjsb tune` (in this process): exit 2, one line on stderr, no --out folder made, the file unchanged."""
    from fwjsb.studies import tune

    path = folder / "fuzz-tune.yaml"
    path.write_bytes(raw)
    try:
        spec, _ = tune.load_tune_file(path)
    except InputError as e:
        line = _one_line(e)
        if not line.startswith(f"{path}: "):
            raise AssertionError(f"the line does not name the tune file: {line!r:.300}") from None
        _cli_refuses(path, raw, folder / "fuzz-out")
        return "rejected", line
    if path.read_bytes() != raw:
        raise AssertionError("loading changed the tune file")
    from fwjsb.scenario.loader import parse_yaml_text

    where = _converted(parse_yaml_text(raw).data, json.loads(json.dumps(spec.model_dump())))
    if where is not None:
        raise AssertionError(f"accepted, but its value at {where} was converted (a strict type was lax)")
    return "valid", spec.law


def _converted(given, taken, where: str = "") -> str | None:
    """Where the validated value differs from the one in the file (a string or 1 taken for true, '4' for 4), or
    None. Only what the file gives is compared (the defaults it leaves out are not); an int may become a float."""
    if isinstance(given, dict) and isinstance(taken, dict):
        pairs = [(f"{where}.{k}", v, taken.get(k)) for k, v in given.items()]
    elif isinstance(given, list) and isinstance(taken, list) and len(given) == len(taken):
        pairs = [(f"{where}.{i}", v, taken[i]) for i, v in enumerate(given)]
    else:
        same = given == taken and isinstance(given, bool) == isinstance(taken, bool)
        return None if same else where.lstrip(".") or "document"
    for at, a, b in pairs:
        found = _converted(a, b, at)
        if found is not None:
            return found
    return None


def _cli_refuses(path, raw: bytes, out) -> None:
    import contextlib
    import io
    import os
    import signal

    from fwjsb.cli.main import main

    handlers = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}  # main() installs its own
    err = io.StringIO()
    try:
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            code = main(["tune", str(path), "--out", str(out)])
    finally:
        for signum, handler in handlers.items():
            signal.signal(signum, handler)
    said = err.getvalue()
    if code != 2 or len(said.strip().splitlines()) != 1 or not said.startswith("fwjsb: "):
        raise AssertionError(f"fwjsb tune on a refused file: exit {code}, stderr {said!r:.300}")
    if os.path.lexists(out) or path.read_bytes() != raw:
        raise AssertionError(f"fwjsb tune on a refused file wrote {out} or changed the file")


CLASSES = {"sweep specs": sweep_specs(), "baseline files": baseline_files(), "tune files": tune_files()}
