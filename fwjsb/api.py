"""fwjsb's face for scripts and notebooks: the names `import fwjsb` gives (docs/api.md has a worked example).

    import fwjsb
    sc = fwjsb.load("paper-circle", ["duration_s=20"])    # a file, a shipped scenario's name, or a dict
    flight = fwjsb.run(sc)                               # -> Flight: .frame (pandas), .metrics, .status, .fault
    fwjsb.save(flight, "runs/mine")                      # the run folder `fwjsb run --out` writes
    verdict = fwjsb.check(flight)                        # its expect block's bounds (and drift from a baseline)

Everything here is a thin door onto the layers below (fwjsb/scenario, flight, outputs, studies, control); it adds
no behaviour of its own, so what a script gets is what the CLI gets.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import replace
from pathlib import Path

import pandas as pd

from fwjsb.control.law import Controller, LawOutput, LawSetup, LawSpec
from fwjsb.control.registry import Law
from fwjsb.control.registry import register as _register
from fwjsb.core.errors import InputError
from fwjsb.core.resources import SCENARIO_DIR
from fwjsb.core.states import Command, ReducedState
from fwjsb.flight.loop import Flight, FlightLoop
from fwjsb.flight.loop import run as _run
from fwjsb.scenario.loader import apply_overrides, load_scenario, scenario_from_data
from fwjsb.scenario.schema import Scenario

__all__ = ["Command", "Controller", "Flight", "FlightLoop", "InputError", "Law", "LawOutput", "LawSetup", "LawSpec",
           "ReducedState", "Scenario", "check", "compare", "load", "override", "register_law", "run", "save",
           "shipped_scenarios", "sweep"]


def shipped_scenarios() -> list[str]:
    """The names of the scenarios fwjsb ships (each a YAML file in fwjsb/scenarios/, also a test of the suite)."""
    return sorted(p.stem for p in SCENARIO_DIR.glob("*.yaml"))


def _kind(value) -> str:
    return "None" if value is None else type(value).__name__


def _strings(value, what: str, paths: bool = False) -> list:
    """`value` as a list of strings (paths: or os.PathLike). A lone string would be read a character at a time, and a
    dict as its keys: both are refused, as is anything else, by a TypeError naming `what`."""
    if isinstance(value, str):
        raise TypeError(f"{what} is a list of strings, got the string {value!r:.60}: write [{value!r:.60}]")
    if isinstance(value, Mapping) or not isinstance(value, Iterable):
        raise TypeError(f"{what} is a list of strings, got {_kind(value)}")
    items = list(value)
    for item in items:
        if not isinstance(item, str | os.PathLike if paths else str):
            raise TypeError(f"{what} is a list of strings, got an item of type {_kind(item)}")
    return items


def _path(value, what: str, optional: bool = False):
    if not (isinstance(value, str | os.PathLike) or optional and value is None):
        raise TypeError(f"{what} is a folder's path{' or None' if optional else ''}, got {_kind(value)}")
    return value


def _flight(value, who: str) -> Flight:
    if not isinstance(value, Flight):
        raise TypeError(f"{who} takes a Flight (what fwjsb.run returns), got {_kind(value)}")
    return value


def _integer(value, what: str, optional: bool = False) -> int | None:
    if not (isinstance(value, int) and not isinstance(value, bool) or optional and value is None):
        raise TypeError(f"{what} is an integer{' or None' if optional else ''}, got {_kind(value)}")
    return value


def _scenario_file(source: str | os.PathLike) -> Path:
    """A file path, or the name of a shipped scenario ("paper-circle", with or without .yaml)."""
    p = Path(source)
    if p.exists() or p.suffix not in ("", ".yaml") or len(p.parts) > 1:
        return p
    shipped = SCENARIO_DIR / f"{p.stem}.yaml"
    return shipped if shipped.is_file() else p


def load(source: str | os.PathLike | Mapping | Scenario, overrides: Sequence[str] = ()) -> Scenario:
    """A validated Scenario from a YAML file, the name of a shipped scenario, or a dict shaped like the YAML document.

    overrides: `KEY=VALUE` strings, each parsed and validated as `fwjsb run --set` does ("duration_s=20",
    "path.radius_m=40", "controller.gains.k_delta=0.05"). Bad input raises InputError with one located line."""
    overrides = _strings(overrides, "overrides")
    if not isinstance(source, str | os.PathLike | Mapping | Scenario):
        raise TypeError(f"a scenario is a file, a shipped scenario's name, a dict or a Scenario, got {_kind(source)}")
    if isinstance(source, Scenario):
        return override(source, *overrides)
    if isinstance(source, Mapping):
        data = apply_overrides(dict(source), overrides) if overrides else dict(source)
        return scenario_from_data(data)
    return load_scenario(_scenario_file(source), overrides)


def override(scenario: Scenario, *settings: str) -> Scenario:
    """A copy of `scenario` with `KEY=VALUE` settings applied and the whole scenario validated again, as `--set`
    does (`scenario.model_copy(update=...)` validates too, but without the located messages)."""
    if not isinstance(scenario, Scenario):
        raise TypeError(f"fwjsb.override takes a Scenario (fwjsb.load makes one from a file, a name or a dict), got "
                        f"{_kind(scenario)}")
    for setting in settings:
        if not isinstance(setting, str):
            raise TypeError("fwjsb.override's settings are 'KEY=VALUE' strings, each its own argument "
                            f"(override(sc, *settings) for a list), got {_kind(setting)}")
    if not settings:
        return scenario
    return scenario_from_data(apply_overrides(scenario.to_dict(), list(settings)))


def run(scenario: Scenario | str | os.PathLike | Mapping, on_progress=None, should_stop=None,
        live: str | None = None, speed: float | None = 1.0) -> Flight:
    """Fly a scenario (or what `load` accepts) with its law; the Flight: .frame (a pandas DataFrame, one row per
    guidance step, columns `quantity_unit`), .metrics (a dict: cross_track_rms_m, settling_time_s, fault, ...),
    .status ("completed", "path_complete", "fault", "interrupted") and .fault. A fault ends the flight early and
    what was flown is kept. For a step-by-step loop (an outside controller, a learned policy) use FlightLoop.

    live: a running Rerun viewer's address (PORT, HOST:PORT or rerun+http://HOST:PORT/proxy) to stream the flight to
    as it flies, at `speed` x real time (None: as fast as it goes), as `fwjsb run --connect ADDRESS --speed` does."""
    sc = scenario if isinstance(scenario, Scenario) else load(scenario)
    if live is None:
        return _run(sc, on_progress=on_progress, should_stop=should_stop)
    from fwjsb.outputs.viewer.live import LiveFlight, LiveTarget

    streamed = LiveFlight(LiveTarget.parse(live, speed, "live"), sc)
    flight = _run(sc, on_progress=on_progress, should_stop=should_stop, on_step=streamed)
    streamed.finish(flight)
    return flight


def save(flight: Flight, out: str | os.PathLike, rrd: bool = True) -> Path:
    """Write a flight as `fwjsb run --out` does: out/scenario.yaml, metrics.json, timeseries.parquet and (rrd)
    flight.rrd for the Rerun viewer. `out` must not exist yet; returns the folder written."""
    from fwjsb.outputs.rundir import finish_run, normalise_out, refuse_existing, start_run

    _flight(flight, "fwjsb.save")
    folder = normalise_out(_path(out, "out"))
    refuse_existing(folder)
    return finish_run(flight, start_run(folder, flight.scenario), folder, rrd=rrd)


def check(flight: Flight, baseline_dir: str | os.PathLike | None = None):
    """Judge a flight against its scenario's expect block (and, with baseline_dir, the drift from the baseline
    `fwjsb check --save-baseline` stored): a Verdict with .passed, .bounds and .drift, as `fwjsb check` prints."""
    from fwjsb.evaluation import regression

    _flight(flight, "fwjsb.check")
    _path(baseline_dir, "baseline_dir", optional=True)
    baseline = None
    if baseline_dir is not None:
        baseline = regression.load_baseline(regression.check_baseline_dir(baseline_dir, must_exist=True),
                                            flight.scenario.name)
    return regression.evaluate(flight.scenario, flight.metrics, baseline=baseline)


def compare(scenarios: Iterable[str | os.PathLike], laws: Sequence[str], overrides: Sequence[str] = (),
            out: str | os.PathLike | None = None, rrd: bool = True) -> pd.DataFrame:
    """Fly every law on every scenario (files or shipped names) as `fwjsb compare` does; the table (one row per
    flight: scenario, law, the common metrics, fault). With `out`, also write comparison.parquet/.md, the overlay
    figures, each flight's parquet and (rrd) comparison.rrd there."""
    from fwjsb.studies import compare as study

    files = [_scenario_file(s) for s in _strings(scenarios, "scenarios", paths=True)]
    laws, overrides = _strings(laws, "laws"), _strings(overrides, "overrides")
    _path(out, "out", optional=True)
    plan = study.plan_flights(files, laws, overrides)  # every flight validated before out is made
    if out is None:  # the table is all that is kept: no flight's series is held
        return study.table(study.fly_all(files, laws, overrides, plan=plan,
                                         keep=lambda _, __, flight: replace(flight, frame=None)))
    writer = study.ComparisonWriter(Path(out))  # each series to disk as it is flown
    flights = study.fly_all(files, laws, overrides, plan=plan, keep=writer.add)
    writer.finish(rrd)
    return study.table(flights)


def sweep(scenario: str | os.PathLike, vary: Mapping[str, str] | Sequence[str], out: str | os.PathLike,
          laws: Sequence[str] | None = None, runs: int = 1, seed: int = 0, overrides: Sequence[str] = (),
          workers: int | None = None, scheduler: str | None = None) -> pd.DataFrame:
    """A Monte Carlo sweep as `fwjsb sweep` flies it, on Dask (a LocalCluster of `workers` processes, or the
    scheduler at `scheduler`): vary maps keys to specs ({"path.radius_m": "30:60:4", "environment.wind_ned_mps.1":
    "uniform(-5,5)"}); rows stream to out/sweep.parts/ as flights finish and are merged into out/sweep.parquet at the
    end (docs/sweeps.md); returns every row (one per flight), sorted by index. Every flight is validated before any
    flies; out is claimed by this sweep (another sweep writing there is refused). From a script, call it under
    `if __name__ == "__main__":`: the LocalCluster's workers import the script again (refused outside the guard)."""
    from fwjsb.studies import sweep as study
    from fwjsb.studies.sweep_plan import plan_from_args

    if not isinstance(scenario, str | os.PathLike):
        raise TypeError(f"scenario is a file's path or a shipped scenario's name, got {_kind(scenario)}")
    if not isinstance(vary, Mapping | Iterable):
        raise TypeError(f"vary is a dict of KEY: SPEC or a list of strings, got {_kind(vary)}")
    items = [f"{k}={v}" for k, v in vary.items()] if isinstance(vary, Mapping) else _strings(vary, "vary")
    laws = _strings(laws, "laws") if laws is not None else None
    overrides = _strings(overrides, "overrides")
    _path(out, "out")
    runs, seed, workers = _integer(runs, "runs"), _integer(seed, "seed"), _integer(workers, "workers", optional=True)
    if scheduler is not None and not isinstance(scheduler, str):
        raise TypeError(f"scheduler is an address (tcp://host:8786) or None, got {_kind(scheduler)}")
    plan = plan_from_args(os.fspath(_scenario_file(scenario)), items, ",".join(laws) if laws else None, runs,
                          seed, overrides)
    return study.run_sweep(plan, Path(out), workers=workers, scheduler=scheduler)


def register_law(law: Law) -> None:
    """Make a law of your own flyable by name (`controller: {law: NAME, ...}`) from this process: every scenario
    validated afterwards accepts its block, with its own keys checked. To fly it from the `fwjsb` CLI, put the call
    in a module and name it with `--plugin MODULE` or a scenario's `plugins: [MODULE]`, or declare it in your
    package's `fwjsb.laws` entry points (docs/laws.md)."""
    _register(law)
