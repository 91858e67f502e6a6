"""`fwjsb sweep`: many flights of one scenario over varied keys, on Dask (a LocalCluster, or a cluster's scheduler).

    fwjsb sweep scenarios/circle-r40-calm.yaml --vary environment.wind_ned_mps.1=0:8:5 --vary environment.seed=1:10:10
    fwjsb sweep scenarios/circle-r40-calm.yaml --vary uncertainty.drag_scale='uniform(0.8,1.2)' --runs 200
    fwjsb sweep my-sweep.yaml --scheduler tcp://10.0.0.5:8786 --out runs/study --resume

The plan: every law x every point of the grid axes (lists `0,2,4` and ranges `start:stop:count`, inclusive) x
`runs` draws of the distribution axes (`uniform(a,b)`, `normal(mean,sd)`). The random numbers of grid point g, run r
come from SeedSequence(seed).spawn(points x runs)[g x runs + r] (its distribution draws, then the turbulence seed
environment.seed unless that key is varied), the same for every law: a flight's values depend on the sweep seed
and its place in the plan only, never on the workers or the order flights finish. Every flight's scenario is
validated before any flies: a bad spec or a drawn value out of bounds is one located line, exit 2.

A key is any key `run --set` accepts, and a list element by its index (`environment.wind_ned_mps.1`, east).

Output in DIR: sweep.parquet (one row per flight: index, law, the varied values, the seed, every metric, the fault,
pass/fail against the expect block, wall time, worker), written as results arrive (sweep.parts/ while the sweep
flies, merged into sweep.parquet when it ends: fwjsb/studies/sweep_store.py), so a killed sweep keeps what finished
and `--resume` flies only what is missing (and what was lost); sweep.yaml (the resolved plan); summary.md
(percentiles, pass rate, faults by name); and the figures (fwjsb/studies/sweep_report.py). A flight that faults is a
row with its fault. A worker that dies has its flight retried once (Dask's allowed-failures = 1), then the row is
recorded as lost.

Scale: a flight is built from its index by the worker that flies it, in tasks of about 1 s (batch_for), a few tasks
per worker thread at a time (window_for), and rows leave memory every few seconds, so a plan of 10^5-10^6 flights
runs in the memory of a few flights (benchmarks/sweep_memory.py); Ctrl-C cancels the few submitted and ends within
seconds.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import re
import time
import uuid
from collections import deque
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from itertools import product
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from pydantic import Field, ValidationError, field_validator

from fwjsb.control import registry
from fwjsb.core import yamlio
from fwjsb.core.errors import InputError
from fwjsb.core.spec import Integer, Section, Text, num

SEED_MAX = 2**31 - 1
MAX_FLIGHTS = 1_000_000
DISTRIBUTION = re.compile(r"^\s*(uniform|normal)\s*\(\s*([^,()]+)\s*,\s*([^,()]+)\s*\)\s*$")
RANGE = re.compile(r"^\s*([^:]+):([^:]+):([^:]+)\s*$")
KEEP_CHOICES = ("rrd", "parquet")


# --------------------------------------------------------------------------------------------------
# The plan
# --------------------------------------------------------------------------------------------------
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


# --------------------------------------------------------------------------------------------------
# One flight (runs in a worker)
# --------------------------------------------------------------------------------------------------
_WORKER_FLIGHTS = {"count": 0}  # flights this process has flown (what a worker's caches have seen)


def fly_one(spec: FlightSpec, keep: tuple[str, ...] = (), keep_dir: str | None = None, track: bool = False) -> dict:
    """Fly one flight; its row. A fault is a row with its fault; an exception is a row with internal_error. track: the
    row also carries "_track", the flight's positions decimated (for a sweep streamed to a viewer; never stored)."""
    from fwjsb.evaluation.metrics import check_expectations
    from fwjsb.flight.loop import run

    started = time.perf_counter()
    before = _WORKER_FLIGHTS["count"]
    _WORKER_FLIGHTS["count"] += 1
    flight = run(spec.scenario)
    m = flight.metrics
    checks = check_expectations(m, m["fault"], spec.scenario.expect)
    row = {"index": spec.index, "law": spec.law, **{k: v for k, v in spec.values}, "seed": spec.seed,
           "status": m["status"], "fault": m["fault"] or "none", "passed": all(c[3] for c in checks),
           "missed": ", ".join(c[0] for c in checks if not c[3]), "lost": False,
           "worker": _worker_name(), "worker_flights_before": before,
           "setup_wall_s": m["wall_time_s"] - m["loop_wall_time_s"], "flight_wall_s": time.perf_counter() - started,
           "worker_peak_rss_mb": _peak_rss_mb()}
    for name, value in m.items():
        if name not in row and isinstance(value, int | float | type(None)) and not isinstance(value, bool):
            row[name] = math.nan if value is None else float(value)
    row["keep_error"] = ""
    if track:
        row["_track"] = decimated_track(flight.frame)
    if keep and keep_dir:
        from fwjsb.outputs.rundir import finish_run, start_run

        out = Path(keep_dir) / f"{spec.index:06d}"
        try:  # the flight's row is kept whatever happens to its run directory (a worker without the shared disk)
            finish_run(flight, start_run(out, spec.scenario), out, rrd="rrd" in keep)
        except (OSError, InputError) as e:
            row["keep_error"] = str(e)[:300]
    return row


TRACK_POINTS = 200  # a streamed sweep's tracks: enough to see a flight's shape, ~5 kB a flight


def decimated_track(frame, points: int = TRACK_POINTS) -> np.ndarray:
    """(x north, y east, h) at about `points` rows of a flight, the first and last included."""
    n = len(frame)
    idx = np.unique(np.linspace(0, n - 1, min(n, points)).astype(int)) if n else np.empty(0, dtype=int)
    return np.column_stack([frame["x_m"].to_numpy()[idx], frame["y_m"].to_numpy()[idx], frame["h_m"].to_numpy()[idx]])


def _peak_rss_mb() -> float:
    try:
        import resource

        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # kB on Linux
    except (ImportError, OSError):
        return math.nan


def _worker_name() -> str:
    try:
        from distributed import get_worker

        return get_worker().name if isinstance(get_worker().name, str) else str(get_worker().address)
    except (ImportError, ValueError):
        return f"local-{os.getpid()}"


def lost_row(spec: FlightSpec, why: str, lost: bool = True) -> dict:
    """A flight without a result: lost (its worker died twice: --resume flies it again) or internal_error (an
    exception in fwjsb itself: flying it again would fail again)."""
    return {"index": spec.index, "law": spec.law, **{k: v for k, v in spec.values}, "seed": spec.seed,
            "status": "lost" if lost else "fault", "fault": "lost" if lost else "internal_error", "passed": False,
            "missed": why[:200], "lost": lost, "worker": "", "worker_flights_before": -1}


# --------------------------------------------------------------------------------------------------
# The sweep
# --------------------------------------------------------------------------------------------------
SCHEDULER_ADDRESS = re.compile(r"(tcp|tls|inproc|ucx)://[^\s/:]+:(\d{1,5})")
CONNECT_DEADLINE_S = 20.0


def check_scheduler_address(address: str) -> None:
    found = SCHEDULER_ADDRESS.fullmatch(address or "")
    if not found or not 1 <= int(found.group(2)) <= 65535:
        raise InputError("--scheduler", f"expected an address like tcp://host:8786, got {address!r:.60}")


LOCAL_CLUSTER_CONFIG = {
    "distributed.scheduler.allowed-failures": 1,  # a dead worker's flight is retried once
    "distributed.worker.daemon": False,
    # A worker samples its own stack every 10 ms and keeps an hour of those profiles, and an hour of system-monitor
    # samples: 100+ MB per worker that grows for the first hour of a sweep (measured: +7 MB a minute each), and CPU
    # taken from the flights. Nobody reads them here (the dashboard's profile page would).
    "distributed.worker.profile.enabled": False,
    "distributed.admin.system-monitor.log-length": 120,
}


def start_client(workers: int | None, scheduler: str | None, flights_to_fly: int = 1, should_stop=None):
    """A Dask client: on an existing scheduler (the multi-machine path), or on a LocalCluster of `workers`
    single-threaded processes (JSBSim and the Python law are CPU-bound: one flight per process at a time), no
    more of them than there are flights. Connecting to a scheduler runs in a thread with a hard deadline, polled
    for Ctrl-C: an address that answers with something else must not hang the command."""
    import gc
    import threading

    import dask
    from distributed import Client, LocalCluster

    dask.config.set(LOCAL_CLUSTER_CONFIG)
    if scheduler:
        check_scheduler_address(scheduler)
        _probe(scheduler)
        result: dict = {}

        def connect():
            try:
                result["client"] = Client(scheduler, timeout="10s")
            except BaseException as e:  # noqa: BLE001 - any failure to connect is the same one line
                # Words, not the exception: its traceback holds the half-made Client, whose __del__, run by the
                # garbage collector inside another Client's start, deadlocks distributed's loop lock (seen in the
                # suite). Dropped here and collected in this thread, it closes where nothing else is starting.
                result["why"] = _why_not_connected(e)
                del e
                gc.collect()

        thread = threading.Thread(target=connect, daemon=True)
        thread.start()
        deadline = time.monotonic() + CONNECT_DEADLINE_S
        while thread.is_alive():
            thread.join(0.2)
            if (should_stop is not None and should_stop()) or time.monotonic() > deadline:
                break
        if "client" in result:
            return result["client"]
        why = result.get("why") or _why_not_connected(None)
        if should_stop is not None and should_stop():
            why = "interrupted"
        raise InputError("--scheduler", f"no Dask scheduler answers at {scheduler} ({why})")
    n = min(workers or os.cpu_count() or 1, max(1, flights_to_fly))
    # the scheduler's HTTP server on a free loopback port (a fixed :8787 collides with another cluster's)
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address="127.0.0.1:0",
                           silence_logs=40)
    return Client(cluster)


def refuse_unguarded_script() -> None:
    """A LocalCluster's workers are new processes that import the user's script again (multiprocessing's spawn, Dask's
    default): a sweep started by the script's top level outside `if __name__ == "__main__":` would start again in
    each of them, and fail as Dask's "Nanny failed to start" with a traceback per worker. Refused first, in one line."""
    import ast
    import inspect
    import sys

    import dask

    main = sys.modules.get("__main__")
    path = getattr(main, "__file__", None)
    name = getattr(getattr(main, "__spec__", None), "name", None) or ""
    # not imported again: an interactive session or a notebook (no file), a package's __main__.py (python -m fwjsb.cli,
    # python -m pytest), or workers forked instead of spawned
    if (path is None or name == "__main__" or name.endswith(".__main__")
            or dask.config.get("distributed.worker.multiprocessing-method", "spawn") == "fork"):
        return
    frame = inspect.currentframe()
    while frame is not None and not (frame.f_code.co_name == "<module>" and frame.f_globals is vars(main)):
        frame = frame.f_back
    if frame is None:  # not run by the script's top level (a thread, a callback)
        return
    try:
        statements = ast.parse(Path(path).read_bytes()).body
    except (OSError, SyntaxError, ValueError):
        return
    line = frame.f_lineno
    for statement in statements:  # the top-level statement running now: the guard, or not
        if statement.lineno <= line <= (statement.end_lineno or statement.lineno):
            if isinstance(statement, ast.If) and any(isinstance(n, ast.Name) and n.id == "__name__"
                                                     for n in ast.walk(statement.test)):
                return
            raise RuntimeError(f"{path}, line {line}, starts a sweep outside `if __name__ == \"__main__\":`: its "
                               "worker processes import the script again, and each would start the sweep again; put "
                               "the sweep under that guard")


def _probe(address: str) -> None:
    """A plain TCP connection first: nothing listening is said at once (Dask would retry it for 10 s and, on a busy
    machine, report only its timeout)."""
    import socket

    found = SCHEDULER_ADDRESS.fullmatch(address)
    if found.group(1) != "tcp":
        return
    host, port = address.split("://", 1)[1].rsplit(":", 1)
    try:
        socket.create_connection((host, int(port)), timeout=5).close()
    except ConnectionRefusedError:
        raise InputError("--scheduler", f"no Dask scheduler answers at {address} (nothing listens there: connection "
                         "refused)") from None
    except OSError:
        pass  # unreachable or slow: Dask's own attempt says which, within its deadline


def _why_not_connected(error: BaseException | None) -> str:
    """In words, for one line: what answered at the address, if anything (the causes Dask chains are read too)."""
    if error is None:
        return f"no answer within {CONNECT_DEADLINE_S:g} s"
    chain, seen = [], error
    while seen is not None and len(chain) < 10:
        chain.append(seen)
        seen = seen.__cause__ or seen.__context__
    names = {type(e).__name__ for e in chain}
    text = " ".join(str(e) for e in chain).lower()
    if "ConnectionRefusedError" in names or "refused" in text:
        return "nothing listens there: connection refused"
    if "CommClosedError" in names or "StreamClosedError" in names:
        return "it closed the connection without answering as a Dask scheduler"
    if isinstance(error, TimeoutError) or "timed out" in text:  # asyncio's TimeoutError is this one since 3.11
        return "no answer within 10 s"
    if isinstance(error, OSError):
        return f"it could not be reached ({error.strerror or type(error).__name__})"
    # a server that speaks another protocol: Dask reads its bytes as a frame length (MemoryError) or a header that
    # does not unpack (ValueError, msgpack's errors)
    return f"something answered, but not as a Dask scheduler ({type(error).__name__})"


def quiet_dask_logs() -> None:
    """Only Dask's critical messages in this process: its client logs a lost scheduler's every failed reconnection as
    a traceback, which the command reports in one line (and keeps the rows). Dask sets a level on each of its
    loggers when imported, so each is set here, after the import."""
    import logging

    import distributed  # noqa: F401 - configures Dask's loggers

    for name in list(logging.root.manager.loggerDict):
        if name == "distributed" or name.startswith(("distributed.", "tornado")):
            logging.getLogger(name).setLevel(logging.CRITICAL)


def close_client(client) -> None:
    """Close a client and the LocalCluster it started, if any. A lost scheduler cannot be closed cleanly: that is
    not an error here (the results are written already)."""
    try:
        client.close(timeout=10)
        cluster = getattr(client, "cluster", None)
        if cluster is not None:
            cluster.close()
    except Exception:  # noqa: BLE001 - see above
        pass


def check_resume(plan: Plan, folder: Path) -> None:
    """That DIR holds this sweep (its fingerprint); its rows are checked when the sweep claims DIR."""
    plan_file = folder / "sweep.yaml"
    try:
        old = yamlio.parse_document(plan_file.read_bytes()).data
    except (OSError, InputError):
        old = None
    if not isinstance(old, dict) or old.get("fingerprint") != plan.fingerprint():
        raise InputError("--resume", f"{folder} holds a different sweep (its sweep.yaml differs from this plan)")


# Dask costs ~10 ms of scheduling per task on this 2-core machine (benchmarks/sweep_memory.py's control), as much
# as a short flight: flights go to the workers in batches sized so that a task lasts about TASK_S, from the flights'
# own measured times (one flight per task until some have finished).
TASK_S = 1.0
MAX_BATCH = 64
MAX_PENDING_FLIGHTS = 10_000  # the driver's window on a large cluster (each flight's scenario is ~20 kB in memory)


def window_for(threads: int) -> int:
    """Tasks submitted and not yet finished: enough to keep every worker thread busy while results travel, few
    enough that the scheduler holds a few per thread (memory flat in the plan's size; Ctrl-C cancels them at once)."""
    return max(8, 4 * threads)


def batch_for(flight_s: list[float], window: int) -> int:
    """Flights per task: about TASK_S of them at the median flight time seen, within 1..MAX_BATCH and the driver's
    window of MAX_PENDING_FLIGHTS."""
    if not flight_s:
        return 1
    by_time = int(TASK_S / max(float(np.median(flight_s)), 1e-3))
    return max(1, min(MAX_BATCH, MAX_PENDING_FLIGHTS // max(1, window), by_time))


def fly_batch(plan_flights: Flights, indices: list[int], keep: tuple[str, ...], keep_dir: str | None,
              fly=None, track: bool = False) -> list[dict]:
    """A task: several flights of the plan in a row on one worker, a row each. The worker builds each flight from
    its index (the plan travels with the task, a few kB, not each flight's scenario: the driver then holds nothing
    per flight, and a message stays small). An unexpected exception in one flight is that flight's internal_error
    row; the others still fly."""
    rows = []
    for index in indices:
        spec = plan_flights[index]
        try:
            rows.append(fly(spec, keep, keep_dir) if fly is not None else fly_one(spec, keep, keep_dir, track))
        except Exception as e:  # noqa: BLE001 - a bug in one flight is its row, not the batch's
            rows.append(lost_row(spec, f"{type(e).__name__}: {e}", lost=False))
    return rows


NO_WORKERS_NOTICE_S = 5.0  # say that the scheduler has no workers once it has had none this long


def run_sweep(plan: Plan, folder: Path, workers: int | None = None, scheduler: str | None = None,
              keep: tuple[str, ...] = (), resume: bool = False, should_stop=None, progress=None,
              fly=None, client=None, specs: Flights | None = None, columns: list[str] | None = None,
              notice=None, live=None) -> pd.DataFrame:
    """Fly what is missing from DIR (its sweep.parquet and parts); returns the rows, sorted by index (interrupted:
    those that finished), `columns` only if given.

    DIR is claimed first (sweep_store.FolderClaim): a second sweep into it is refused; without resume DIR must not
    hold a sweep already. Flights are built as they are submitted, in windows (window_for), and their rows written as
    they arrive (sweep_store.RowWriter), so memory does not grow with the plan. fly: the function a worker runs per
    flight (default fly_one; importable by the workers). client: a Dask client to use (else one is started from
    workers / scheduler, and closed at the end). specs: flights(plan), if the caller has it. notice(text): a line for
    the user (no workers on the scheduler). live: add(row, track) for every finished flight (the viewer: its tracks
    travel back with the rows, and are not stored). The returned frame's attrs["scheduler_lost"] says the scheduler
    went away mid-sweep."""
    from fwjsb.studies import sweep_store as store

    if client is None and not scheduler:
        refuse_unguarded_script()
    specs = specs if specs is not None else flights(plan)
    if not specs.validated and not specs.validate(should_stop):
        return store.read_rows(folder, columns) if (folder / "sweep.parquet").exists() else pd.DataFrame()
    claim = store.FolderClaim(folder)
    own_client = client is None
    lost_scheduler, ours = False, False
    try:
        if resume and (folder / "sweep.yaml").exists():
            check_resume(plan, folder)
            store.remove_leftovers(folder)
            store.merge(folder, drop_lost=True)  # the rows of a sweep killed outright, and no lost ones
        elif (folder / "sweep.yaml").exists() or store.has_rows(folder):
            raise InputError("--out", f"{folder} holds a sweep already; --resume completes it")
        ours = True  # from here on DIR is this sweep's: whatever happens, what arrived is merged
        store.remove_leftovers(folder)
        try:
            (folder / "sweep.yaml").write_text(yamlio.dump({**plan.describe(), "fingerprint": plan.fingerprint()}))
        except OSError as e:
            from fwjsb.outputs.rundir import os_reason

            raise store.SweepWriteError(str(folder / "sweep.yaml"), f"could not be written ({os_reason(e)})") from None
        done = store.done_flights(folder, plan.size)
        todo = np.flatnonzero(~done)
        if len(todo) and not (should_stop is not None and should_stop()):
            client = client or start_client(workers, scheduler, len(todo), should_stop)
            lost_scheduler = _fly(client, specs, todo, store.RowWriter(folder), folder, keep, should_stop, progress,
                                  fly, scheduler, notice, live)
    finally:
        try:
            if ours:
                store.merge(folder)
        finally:
            claim.release()
            if own_client and client is not None:
                close_client(client)
    df = store.read_rows(folder, columns)
    df.attrs["scheduler_lost"] = lost_scheduler
    return df


def _fly(client, specs: Flights, todo: np.ndarray, writer, folder: Path, keep, should_stop, progress, fly,
         scheduler, notice, live) -> bool:
    """Submit the flights of `todo` in windows, write their rows as they finish. Returns whether the scheduler was
    lost. Always writes what arrived (a full disk: the part that failed is named, with how to go on)."""
    from distributed import wait
    from distributed.client import FutureCancelledError
    from distributed.scheduler import KilledWorker

    keep_dir = str(folder / "flights") if keep else None
    token = uuid.uuid4().hex[:8]  # two sweeps of one plan on one scheduler must not share their tasks
    pending: dict = {}
    next_todo, failed, done_count, t0 = 0, 0, 0, time.monotonic()
    threads, threads_at, idle_since, told = 0, -math.inf, time.monotonic(), False
    stopped = lambda: should_stop is not None and should_stop()  # noqa: E731
    recent_s: deque = deque(maxlen=64)  # the last flights' wall times, for the batch size
    try:
        while next_todo < len(todo) or pending:
            if stopped():  # polled, not only between results: a Ctrl-C while no flight finishes still ends it
                break
            if time.monotonic() - threads_at > 2.0:  # workers come and go on a cluster
                try:
                    threads = sum(client.nthreads().values())
                except Exception:  # noqa: BLE001 - the scheduler went away
                    return True
                threads_at = time.monotonic()
                if threads:
                    idle_since = time.monotonic()
                elif not told and time.monotonic() - idle_since > NO_WORKERS_NOTICE_S and notice is not None:
                    where = getattr(getattr(client, "scheduler", None), "address", None) or scheduler
                    notice(f"the scheduler at {where} has no workers: waiting for one "
                           "(Ctrl-C stops the sweep; --resume continues it)")
                    told = True
            window = window_for(threads)
            while next_todo < len(todo) and len(pending) < window:
                batch = [int(i) for i in todo[next_todo:next_todo + batch_for(recent_s, window)]]
                pending[client.submit(fly_batch, specs, batch, keep, keep_dir, fly, live is not None, pure=False,
                                      key=f"fwjsb-flights-{token}-{batch[0]}")] = batch
                next_todo += len(batch)
            try:
                finished, _ = wait(list(pending), timeout=0.5, return_when="FIRST_COMPLETED")
            except TimeoutError:
                continue
            except Exception:  # noqa: BLE001 - the scheduler went away (cancelled futures, a closed comm)
                return True
            for future in finished:
                batch = pending.pop(future)
                try:
                    rows = future.result()
                except KilledWorker as e:
                    rows = [lost_row(specs[i], f"lost: its worker died twice ({e})") for i in batch]
                except FutureCancelledError:
                    if not stopped():
                        return True
                    continue
                except Exception as e:  # noqa: BLE001 - the task's unexpected error is its flights' rows
                    rows = [lost_row(specs[i], f"{type(e).__name__}: {e}", lost=False) for i in batch]
                for row in rows:
                    track = row.pop("_track", None)
                    writer.add(row)
                    if live is not None:
                        live.add(row, track)
                    failed += row["fault"] != "none"
                    if "flight_wall_s" in row:
                        recent_s.append(row["flight_wall_s"])
                done_count += len(rows)
                if progress is not None:
                    progress(done_count, len(todo), failed, time.monotonic() - t0)
        return False
    finally:
        for future in pending:
            future.cancel()
        writer.flush()
