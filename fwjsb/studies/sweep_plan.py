"""A sweep's plan: what `fwjsb sweep` flies, and every flight of it built from its index.

The plan: every law x every point of the grid axes (lists `0,2,4` and ranges `start:stop:count`, inclusive) x
`runs` draws of the distribution axes (`uniform(a,b)`, `normal(mean,sd)`). The random numbers of grid point g, run r
come from SeedSequence(seed).spawn(points x runs)[g x runs + r] (its distribution draws, then the turbulence seed
environment.seed unless that key is varied), the same for every law: a flight's values depend on the sweep seed
and its place in the plan only, never on the workers or the order flights finish. Every flight's scenario is
validated before any flies: a bad spec or a drawn value out of bounds is one located line, exit 2.

A key is any key `run --set` accepts, and a list element by its index (`environment.wind_ned_mps.1`, east).
The sweep itself (flying the plan on Dask) is fwjsb/studies/sweep.py; its cluster, sweep_cluster.py.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import re
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from itertools import product
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import Field, ValidationError, field_validator

from fwjsb.control import registry
from fwjsb.core import yamlio
from fwjsb.core.errors import InputError
from fwjsb.core.spec import Integer, Section, Text, num

SEED_MAX = 2**31 - 1
MAX_FLIGHTS = 1_000_000
DISTRIBUTION = re.compile(r"^\s*(uniform|normal)\s*\(\s*([^,()]+)\s*,\s*([^,()]+)\s*\)\s*$")
RANGE = re.compile(r"^\s*([^:]+):([^:]+):([^:]+)\s*$")


@dataclass(frozen=True)
class Axis:
    key: str
    kind: str  # "grid" or "uniform" / "normal"
    values: tuple = ()  # grid values
    a: float = 0.0  # uniform: low, high; normal: mean, standard deviation
    b: float = 0.0

    @property
    def is_grid(self) -> bool:
        return self.kind == "grid"

    def draw(self, rng: np.random.Generator) -> float:
        return float(rng.uniform(self.a, self.b) if self.kind == "uniform" else rng.normal(self.a, self.b))

    def describe(self) -> str:
        return ", ".join(map(str, self.values)) if self.is_grid else f"{self.kind}({self.a:g}, {self.b:g})"


def _number(text: str, where: str) -> float:
    value = yamlio.parse_value(text.strip(), where)
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise InputError(where, f"expected a number, got {text.strip()!r:.40}")
    return float(value)


def parse_axis(key: str, spec) -> Axis:
    """A list (`0,2,4` or a YAML list), a range `start:stop:count` (inclusive), or `uniform(a,b)` / `normal(m,s)`."""
    where = f"--vary {key}"
    if key in ("controller", "controller.law"):
        raise InputError(where, "the law is chosen with --laws (several laws: their product with the plan)")
    if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*(\.([A-Za-z_][A-Za-z0-9_]*|\d+))*", key or ""):
        raise InputError(where, "not a dotted key (list elements by index: environment.wind_ned_mps.1)")
    if isinstance(spec, list):
        if not spec:
            raise InputError(where, "an empty list")
        return Axis(key, "grid", tuple(spec))
    if isinstance(spec, int | float) and not isinstance(spec, bool):  # one value (a sweep file's `key: 40`)
        return Axis(key, "grid", (spec,))
    if not isinstance(spec, str) or not spec.strip():
        raise InputError(where, f"expected a list, start:stop:count or uniform(a,b) / normal(m,s), got {spec!r:.40}")
    found = DISTRIBUTION.match(spec)
    if found:
        a, b = _number(found.group(2), where), _number(found.group(3), where)
        if found.group(1) == "uniform" and not a < b:
            raise InputError(where, f"uniform(a, b) needs a < b, got {a:g}, {b:g}")
        # numpy's uniform draw overflows past a float's span; a normal's six-sigma draws would reach infinity
        reach = (b - a,) if found.group(1) == "uniform" else (a + 6 * b, a - 6 * b)
        if not all(map(math.isfinite, reach)):
            raise InputError(where, f"{found.group(1)}({a:g}, {b:g}) spans more than a float holds")
        if found.group(1) == "normal" and not b > 0:
            raise InputError(where, f"normal(mean, sd) needs sd > 0, got {b:g}")
        return Axis(key, found.group(1), a=a, b=b)
    found = RANGE.match(spec)
    if found:
        start, stop, count = (_number(g, where) for g in found.groups())
        if count != int(count) or not 1 <= count <= MAX_FLIGHTS:
            raise InputError(where, f"start:stop:count needs a whole count of 1-{MAX_FLIGHTS}, got {count:g}")
        with np.errstate(over="ignore", invalid="ignore"):
            values = np.linspace(start, stop, int(count))
        if not np.isfinite(values).all():
            raise InputError(where, f"{start:g}:{stop:g}:{count:g} spans more than a float holds")
        ints = start == int(start) and stop == int(stop) and all(v == int(v) for v in values)
        return Axis(key, "grid", tuple(int(v) if ints else float(v) for v in values))
    if any(c in spec for c in "():"):
        raise InputError(where, f"not a list (0,2,4), a range (start:stop:count) or a distribution (uniform(a,b), "
                         f"normal(m,s)): {spec!r:.60}")
    if any(part.strip() == "" for part in spec.split(",")):
        raise InputError(where, f"an empty item in {spec!r:.60}")
    items = [yamlio.parse_value(part.strip(), where) for part in spec.split(",")]
    return Axis(key, "grid", tuple(items))


class SweepFile(Section):
    """A sweep as a YAML file (`fwjsb sweep my-sweep.yaml`): the same as the command's options."""

    scenario: Text = Field(description="the scenario file, relative to this file")
    vary: dict[str, Any] = num(None, doc="key -> a list, 'start:stop:count' or 'uniform(a,b)' / 'normal(m,s)'")
    laws: list[Text] | None = num(None, doc="null: the scenario's own law")
    runs: Integer = num(1, ge=1, le=MAX_FLIGHTS, doc="draws of the distribution axes per grid point")
    seed: Integer = num(0, ge=0, le=SEED_MAX)
    set: list[Text] = num([], doc="fixed overrides, as run --set")

    @field_validator("vary")
    @classmethod
    def _axes(cls, table):
        if not isinstance(table, dict) or not table:
            raise InputError("", "must be a mapping of keys to specs, with at least one key")
        for key, spec in table.items():
            try:
                parse_axis(key, spec)
            except InputError as e:
                raise InputError("", f"{key}: {e.what}") from None
        return table


@dataclass(frozen=True)
class Plan:
    scenario_file: str
    axes: tuple[Axis, ...]
    laws: tuple[str, ...]
    runs: int
    seed: int
    overrides: tuple[str, ...]

    @property
    def grid(self) -> list[tuple]:
        return list(product(*(a.values for a in self.axes if a.is_grid)))

    @property
    def size(self) -> int:
        """Without building the grid (a 10^10-point product must be refused, not built)."""
        return len(self.laws) * math.prod(len(a.values) for a in self.axes if a.is_grid) * self.runs

    def describe(self) -> dict:
        """sweep.yaml: what was asked, resolved (and what --resume compares)."""
        return {"scenario": self.scenario_file, "laws": list(self.laws), "runs": self.runs, "seed": self.seed,
                "set": list(self.overrides), "vary": {a.key: a.describe() for a in self.axes}, "flights": self.size}

    def fingerprint(self) -> str:
        """Of what is flown: the plan and the resolved base scenario (an edited scenario file is another sweep, the
        same one reached by another path is not)."""
        from fwjsb.scenario.loader import load_scenario

        base = load_scenario(self.scenario_file, list(self.overrides)).to_dict()
        what = {k: v for k, v in self.describe().items() if k != "scenario"}
        return hashlib.sha256(json.dumps([what, base], sort_keys=True, default=str).encode()).hexdigest()[:16]


def plan_from_args(scenario: str, vary: list[str], laws: str | None, runs: int, seed: int,
                   overrides: list[str]) -> Plan:
    """The plan from the command line; a sweep file (`.yaml` with a `scenario:` key) is read instead."""
    if not vary and _is_sweep_file(scenario):
        return plan_from_file(Path(scenario), laws, overrides)
    axes = []
    for item in vary:
        if "=" not in item:
            raise InputError("--vary", f"expected KEY=SPEC, got {item!r:.60}")
        key, spec = item.split("=", 1)
        axes.append(parse_axis(key.strip(), spec))
    return _plan(scenario, axes, laws.split(",") if laws else None, runs, seed, overrides)


def _is_sweep_file(path: str) -> bool:
    """A YAML mapping with scenario: and vary:. A file that does not parse is reported as what it is (one located
    line), not taken for a scenario with nothing varied."""
    from fwjsb.core.yamlio import read_input_file

    raw = read_input_file(Path(path), "sweep or scenario file")
    try:
        data = yamlio.parse_document(raw).data
    except InputError as e:
        raise InputError(f"{os.fsdecode(path)}: {e.where}" if e.where else os.fsdecode(path), e.what) from None
    return isinstance(data, dict) and "scenario" in data and "vary" in data


def plan_from_file(path: Path, laws: str | None, overrides: list[str]) -> Plan:
    from fwjsb.core.yamlio import read_input_file
    from fwjsb.scenario.loader import _located

    doc = yamlio.parse_document(read_input_file(path, "sweep file"))
    try:
        spec = SweepFile.model_validate(doc.data)
    except ValidationError as e:
        located = _located(e, doc, SweepFile)
        raise InputError(f"{path}: {located.where}", located.what) from None
    scenario = (path.parent / spec.scenario) if not os.path.isabs(spec.scenario) else Path(spec.scenario)
    if scenario.resolve() == path.resolve():
        raise InputError(f"{path}: scenario", "names this sweep file itself, not a scenario")
    if spec.laws is not None and not spec.laws:
        raise InputError(f"{path}: laws", "an empty list (leave it out for the scenario's own law)")
    axes = [parse_axis(k, v) for k, v in spec.vary.items()]
    chosen = laws.split(",") if laws else spec.laws
    return _plan(str(scenario), axes, chosen, spec.runs, spec.seed, [*spec.set, *overrides])


def _plan(scenario: str, axes: list[Axis], laws: list[str] | None, runs: int, seed: int,
          overrides: list[str]) -> Plan:
    from fwjsb.scenario.loader import load_scenario
    from fwjsb.studies.compare import parse_laws

    if not axes:
        raise InputError("--vary", "name at least one key to vary (KEY=SPEC)")
    keys = [a.key for a in axes]
    if len(set(keys)) < len(keys):
        raise InputError("--vary", f"a key is varied twice: {sorted(k for k in keys if keys.count(k) > 1)[0]}")
    if not 1 <= runs <= MAX_FLIGHTS:
        raise InputError("--runs", f"must be within 1-{MAX_FLIGHTS}, got {runs}")
    if not 0 <= seed <= SEED_MAX:
        raise InputError("--seed", f"must be within 0-{SEED_MAX}, got {seed}")
    base = load_scenario(scenario, list(overrides))
    chosen = tuple(parse_laws(",".join(laws))) if laws else (base.controller.law,)
    plan = Plan(os.fsdecode(scenario), tuple(axes), chosen, runs, seed, tuple(overrides))
    if plan.size > MAX_FLIGHTS:
        raise InputError("--vary", f"{plan.size:,} flights; at most {MAX_FLIGHTS:,} in one sweep")
    return plan


# --------------------------------------------------------------------------------------------------
# Flights: their values and their scenarios
# --------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class FlightSpec:
    index: int
    law: str
    values: tuple[tuple[str, Any], ...]  # (key, value) of every varied key
    seed: int  # the turbulence seed (environment.seed), from the flight's SeedSequence unless varied
    scenario: Any  # the validated Scenario


class Flights(Sequence):
    """Every flight of the plan, each built (and validated) when asked for: flights(plan)[i] costs the same for
    any i, and nothing is kept, so a plan of a million flights takes no memory until it flies. Index order: law,
    then grid point, then run.

    The random numbers belong to the condition, not to the law: the flights of every law at grid point g, run r
    draw from the same stream, SeedSequence(seed).spawn(points x runs)[g x runs + r] (its distribution values, then
    its turbulence seed), so the laws are compared on the same draws and the same air. That stream is built on its
    own, as SeedSequence(seed, spawn_key=(g x runs + r,)), which is what spawn() makes (numpy's definition)."""

    def __init__(self, plan: Plan):
        from fwjsb.scenario.loader import load_scenario
        from fwjsb.studies.compare import law_block

        self.plan = plan
        base = load_scenario(plan.scenario_file, list(plan.overrides))
        self._grid_axes = [a for a in plan.axes if a.is_grid]
        self._draw_axes = [a for a in plan.axes if not a.is_grid]
        self._points = math.prod(len(a.values) for a in self._grid_axes)
        self._conditions = self._points * plan.runs
        self._seed_varied = "environment.seed" in [a.key for a in plan.axes]
        self.validated = False  # every flight built once (validate)
        self._law_data = []  # the base scenario's data for each law, as JSON text (each flight parses its own copy)
        gains_file_varied = "controller.gains_from" in [a.key for a in plan.axes]
        for law in plan.laws:
            data = base.to_dict()
            if law != base.controller.law:
                data["controller"] = law_block(law, base.controller)
            elif gains_file_varied:  # the varied file's gains fly, under those the scenario writes itself only
                data["controller"].pop("gains", None)
                data["controller"].update(_explicit_gains(plan))
            # the workers import what this process imported to know the law (--plugin: its module, named in the
            # flight's scenario, so that a kept flight's scenario.yaml flies again with it)
            data["plugins"] = list(dict.fromkeys([*data.get("plugins", ()), *registry.modules_for([law])]))
            self._law_data.append(json.dumps(data, default=list))
        self._scenario_folder = Path(plan.scenario_file).parent.resolve()

    def __len__(self) -> int:
        return len(self.plan.laws) * self._conditions

    def __iter__(self) -> Iterator[FlightSpec]:
        return (self[i] for i in range(len(self)))

    def __getitem__(self, index):
        if isinstance(index, slice):
            return [self[i] for i in range(*index.indices(len(self)))]
        if not 0 <= index < len(self):
            raise IndexError(index)
        law_index, condition = divmod(index, self._conditions)
        point, _run = divmod(condition, self.plan.runs)
        grid_values = []
        for axis in reversed(self._grid_axes):  # itertools.product order: the last axis varies fastest
            point, k = divmod(point, len(axis.values))
            grid_values.append((axis.key, axis.values[k]))
        rng = np.random.default_rng(np.random.SeedSequence(self.plan.seed, spawn_key=(condition,)))
        values = grid_values[::-1] + [(a.key, a.draw(rng)) for a in self._draw_axes]
        seed = int(rng.integers(0, SEED_MAX)) if not self._seed_varied else None  # varied: read once validated
        flight_data = json.loads(self._law_data[law_index])  # a fresh copy, tuples as lists
        if not self._seed_varied:
            _set_key(flight_data, "environment.seed", seed, "environment.seed")
        for key, value in values:
            if key == "controller.gains_from" and isinstance(value, str) and not os.path.isabs(value):
                value = str(self._scenario_folder / value)  # as `run --set` reads it: beside the scenario
            _set_key(flight_data, key, value, f"--vary {key}")
        from fwjsb.scenario.loader import scenario_from_data

        try:
            sc = scenario_from_data(flight_data)
        except InputError as e:
            shown = ", ".join(f"{k}={_show(v)}" for k, v in values)
            raise InputError(f"--vary ({shown})", f"flight {index}: {e}") from None
        return FlightSpec(index, self.plan.laws[law_index], tuple(values),
                          sc.environment.seed if seed is None else seed, sc)

    def validate(self, should_stop=None, progress=None) -> bool:
        """Build every flight once and keep none: a bad spec or a drawn value out of bounds is one located line
        before anything flies. Polls should_stop (False: stopped before the end); progress(done, total) every 2 s."""
        shown_at = time.monotonic()
        for i in range(len(self)):
            self[i]
            if i % 256 == 0:
                if should_stop is not None and should_stop():
                    return False
                if progress is not None and time.monotonic() - shown_at > 2.0:
                    progress(i, len(self))
                    shown_at = time.monotonic()
        self.validated = True
        return True


def _explicit_gains(plan: Plan) -> dict:
    """{"gains": the gains the plan's scenario file (with its overrides) writes itself}, before any gains_from is
    resolved, or {} if it writes none: what flies over a varied gains file (the resolved base scenario holds every
    gain, and would hide the file's)."""
    from fwjsb.core.yamlio import read_input_file
    from fwjsb.scenario.loader import apply_overrides, parse_yaml_text

    data = parse_yaml_text(read_input_file(Path(plan.scenario_file))).data
    data = apply_overrides(data, list(plan.overrides)) if plan.overrides else data
    ctl = data.get("controller") if isinstance(data, dict) else None
    gains = ctl.get("gains") if isinstance(ctl, dict) else None
    return {"gains": dict(gains)} if isinstance(gains, dict) else {}


def flights(plan: Plan) -> Flights:
    """Every flight of the plan (a lazy sequence: see Flights)."""
    return Flights(plan)


def _show(value) -> str:
    return repr(value) if isinstance(value, float) else str(value)  # exactly: 0.1000001 must not print as 0.1


def _set_key(data: dict, key: str, value, where: str) -> None:
    """Set a dotted key in the scenario's data; a numeric part indexes a list (environment.wind_ned_mps.1)."""
    parts = key.split(".")
    node: Any = data
    for i, part in enumerate(parts):
        last = i == len(parts) - 1
        if isinstance(node, list):
            if not part.isdigit() or int(part) >= len(node):
                raise InputError(where, f"{'.'.join(parts[:i]) or 'document'} is a list of {len(node)}: "
                                 f"no element {part}")
            if last:
                node[int(part)] = value
                return
            node = node[int(part)]
            continue
        if not isinstance(node, dict):
            raise InputError(where, f"{'.'.join(parts[:i])} is not a mapping")
        if part.isdigit():
            raise InputError(where, f"{'.'.join(parts[:i])} is not a list")
        if last:
            node[part] = value
            return
        if node.get(part) is None:
            node[part] = {}
        node = node[part]
