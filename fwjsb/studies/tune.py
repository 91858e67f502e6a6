"""`fwjsb tune`: one law's gains searched (Optuna) to minimise a cost over a training set of flights, then judged on
flights it was not tuned on.

    spec = load_tune_file("tune/flores.yaml")
    result = tune(spec, Path("runs/tune-flores"))      # DIR/tuned.yaml: a gains file a scenario names (gains_from)

The search space is what the law declares: every gain of its gains section marked num(..., tune=(low, high, scale))
(fwjsb/core/spec.py), optionally fewer (`gains:`) or narrower (`ranges:`, never wider). A trial is one set of gains,
flown on every training case in order; after each case its mean cost so far is reported, and a trial the median
pruner finds hopeless flies no more cases. The budget is counted in flights, so that every law gets the same. The
study lives in DIR/study.log (Optuna's journal storage): `--resume` continues it where it stopped. Trials are
asked `batch` at a time and flown on Dask (a LocalCluster, or --scheduler), and told in trial order: for a seed, the
same trials, the same flights, the same result.

The cost of a flight: the metric (cross_track_rms_m by default) plus weight x bank and throttle saturation fractions
plus weight x aileron total variation (control effort); a flight that faults costs `fault` instead. A trial's cost is
the mean over the training cases. A study where no training flight had a cost tuned nothing: it writes no tuned.yaml.

The result (held_out.parquet, the figures, summary.md, tuned.yaml) is written after the judging flights, each file
through a temporary renamed into place, tuned.yaml last: a stopped study writes none of it, a failed write no gains
file.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
from pathlib import Path
from typing import Literal

import numpy as np
import pandas as pd
from pydantic import Field, ValidationError

from fwjsb.control.law import LOOP_KEYS
from fwjsb.core import yamlio
from fwjsb.core.errors import InputError
from fwjsb.core.spec import Flag, Integer, Number, Section, Text, Tunable, num, tunables

STUDY = "fwjsb-tune"
RESULT = ("held_out.parquet", "cost_vs_trial.png", "importances.png", "summary.md", "tuned.yaml")  # in writing order
TUNED_KEYS = {"law": "the tune file's law: names the law", "gains": "the gains are what is tuned (narrow them with "
              "ranges:)", "gains_from": "the gains are what is tuned"}  # controller keys the tune file owns


class CaseSpec(Section):
    """A flight of the training or held-out set: a scenario file (relative to the tune file) or a shipped scenario's
    name, and --set overrides (seeds, sensor presets, wind)."""

    scenario: Text
    set: list[Text] = Field(default_factory=list, max_length=100)


class CostSpec(Section):
    """The cost's parts; each at most 1e6, so that a trial's mean over its flights stays a finite number."""

    metric: Text = num("cross_track_rms_m", doc="the metric to minimise (any metric a flight reports)")
    fault: Number = num(100.0, ge=0.0, le=1e6, doc="the cost of a flight that faults (or whose metric is NaN)")
    bank_saturation: Number = num(10.0, ge=0.0, le=1e6, doc="x bank_saturation_fraction")
    throttle_saturation: Number = num(10.0, ge=0.0, le=1e6, doc="x throttle_saturation_fraction")
    effort: Number = num(0.0, ge=0.0, le=1e6, doc="x aileron_variation_per_s (control effort)")


class TuneSpec(Section):
    law: Text
    controller: dict = Field(default_factory=dict, description="the law's other controller keys (mode, tuning, ...)")
    gains: list[Text] | None = Field(None, min_length=1, description="the declared gains to search (null: all)")
    ranges: dict[str, tuple[Number, Number]] = Field(default_factory=dict)
    train: list[CaseSpec] = Field(min_length=1, max_length=100)
    held_out: list[CaseSpec] = Field(default_factory=list, max_length=100)
    budget_flights: Integer = num(100, ge=1, le=1_000_000)
    sampler: Literal["tpe", "cmaes"] = "tpe"
    seed: Integer = num(0, ge=0, le=2**32 - 1)
    batch: Integer = num(4, ge=1, le=256, doc="trials flown at once")
    pruning: Flag = True
    cost: CostSpec = Field(default_factory=CostSpec)


def load_tune_file(path) -> tuple[TuneSpec, Path]:
    """The validated tune file and its folder; bad input is one InputError naming the file and the key."""
    from fwjsb.scenario.loader import _located, parse_yaml_text

    name = str(path)
    raw = yamlio.read_input_file(path, "tune file")
    try:
        doc = parse_yaml_text(raw)
        if not isinstance(doc.data, dict):
            raise InputError("document", "must be a mapping of keys to values")
        try:
            spec = TuneSpec.model_validate(doc.data)
        except ValidationError as e:
            raise _located(e, doc, TuneSpec) from None
        space(spec)  # the law, its gains and the ranges
        check_spec(spec, Path(path).parent)
    except InputError as e:
        raise InputError(f"{name}: {e.where}", e.what) from None
    return spec, Path(path).parent


def check_spec(spec: TuneSpec, folder: Path) -> None:
    """What the schema cannot see: a metric flights report, a budget that flies at least one trial, a controller
    block and cases' `set:` that do not contradict the file, and every case flyable, long enough to have a cost."""
    from fwjsb.control.registry import LAWS
    from fwjsb.evaluation.metrics import COUNTED_FROM_AFTER_S, METRIC_NAMES

    known = [*METRIC_NAMES, *LAWS[spec.law].metrics]
    if spec.cost.metric not in known:
        raise InputError("cost.metric", f"{spec.cost.metric!r:.40} is not a metric {spec.law}'s flights report (e.g. "
                         f"{', '.join(known[:6])}, ...: docs/scenarios.md)")
    if spec.budget_flights < len(spec.train):
        raise InputError("budget_flights", f"{spec.budget_flights} flies no trial: a trial flies the {len(spec.train)} "
                         "training cases")
    for key, why in TUNED_KEYS.items():
        if key in spec.controller:
            raise InputError(f"controller.{key}", why)
    if spec.gains is not None and len(set(spec.gains)) < len(spec.gains):
        raise InputError("gains", f"{next(g for g in spec.gains if spec.gains.count(g) > 1)} is named twice")
    searched = space(spec)
    for i, case in enumerate([*spec.train, *spec.held_out]):  # every flight valid before anything flies
        kind, k = ("train", i) if i < len(spec.train) else ("held_out", i - len(spec.train))
        check_case_set(case, searched, f"{kind}.{k}")
        sc = case_scenario(case, folder, spec.law, spec.controller, {}, f"{kind}.{k}")
        if spec.cost.metric in COUNTED_FROM_AFTER_S and sc.duration_s <= sc.expect.after_s:
            raise InputError(f"{kind}.{k}", f"flies {sc.duration_s:g} s, and {spec.cost.metric} counts from "
                             f"expect.after_s = {sc.expect.after_s:g} s: no flight of it has a cost (fly longer, or "
                             "lower expect.after_s)")


def check_case_set(case: CaseSpec, searched: dict[str, Tunable], where: str) -> None:
    """A case's `set:` may set the law's controller keys for its flights (over the tune file's controller:), one by
    one, but not the law, a gains file or a searched gain: the search sets those."""
    for j, item in enumerate(case.set):
        key = item.split("=", 1)[0].strip().split(".")
        if key[0] != "controller":
            continue
        if len(key) == 1:
            why = "set its keys one by one (controller.KEY=VALUE): a whole block would replace the tuned law's"
        elif key[1] == "gains" and len(key) == 2:
            why = "name each gain (controller.gains.NAME=VALUE): a mapping would replace the searched ones"
        elif key[1] == "gains" and key[2] in searched:
            why = "a searched gain: the search sets it (leave it out, or out of the tune file's gains:)"
        elif key[1] in ("law", "gains_from"):
            why = TUNED_KEYS[key[1]]
        else:
            continue
        raise InputError(f"{where}.set.{j}", f"{'.'.join(key)}: {why}")


def declared(law: str) -> dict[str, Tunable]:
    """The gains a law declares tunable, by name."""
    from fwjsb.control.registry import LAWS, load_entry_points

    load_entry_points()
    if law not in LAWS:
        raise InputError("law", f"unknown law {law!r:.40} (registered: {', '.join(LAWS)})")
    field = LAWS[law].spec.model_fields.get("gains")
    return tunables(field.annotation) if field is not None and isinstance(field.annotation, type) else {}


def space(spec: TuneSpec) -> dict[str, Tunable]:
    """The search space: the declared gains, those named in `gains:`, narrowed by `ranges:` (never widened)."""
    found = declared(spec.law)
    if not found:
        raise InputError("law", f"{spec.law} declares no tunable gains (num(..., tune=...) in its gains section)")
    names = spec.gains if spec.gains is not None else list(found)
    for i, name in enumerate(names):
        if name not in found:
            raise InputError(f"gains.{i}", f"{name!r:.40} is not a tunable gain of {spec.law} (declared: "
                             f"{', '.join(found)})")
    chosen = {n: found[n] for n in names}
    for name, (low, high) in spec.ranges.items():
        if name not in chosen:
            raise InputError(f"ranges.{name}", f"not among the gains searched ({', '.join(chosen)})")
        t = chosen[name]
        if not (t.low <= low < high <= t.high):
            raise InputError(f"ranges.{name}", f"[{low:g}, {high:g}] is outside the declared range [{t.low:g}, "
                             f"{t.high:g}] (or empty)")
        if t.log and low <= 0:
            raise InputError(f"ranges.{name}", "a log-scale range must be > 0")
        chosen[name] = Tunable(name, float(low), float(high), t.log)
    return chosen


def case_scenario(case: CaseSpec, folder: Path, law: str, controller: dict, gains: dict, where: str):
    """The scenario a case flies with `gains`: its file's, with the tuned law's controller block (the keys of the file's
    block that define the loops kept: compare.law_block), the tune file's controller keys over it, and the case's
    `set:` over those."""
    from fwjsb.core.resources import SCENARIO_DIR
    from fwjsb.scenario.loader import load_scenario
    from fwjsb.studies.compare import law_block

    source = Path(case.scenario)
    candidate = source if source.is_absolute() else folder / source
    shipped = SCENARIO_DIR / f"{source.stem}.yaml"
    path = candidate if candidate.exists() or len(source.parts) > 1 or not shipped.is_file() else shipped
    plain = [o for o in case.set if not o.startswith("controller")]
    try:
        own = load_scenario(path, plain)
        block = {**law_block(law, own.controller), **controller, "law": law}
        block["gains"] = {**block.get("gains", {}), **gains}
        return load_scenario(path, [f"controller={json.dumps(block)}", *case.set])
    except InputError as e:
        raise InputError(where, f"{e.where}: {e.what}") from None


def has_cost(metrics: dict, cost: CostSpec) -> bool:
    """A flight has a cost when it did not fault and reports a number for the metric."""
    value = metrics.get(cost.metric, math.nan)
    return not metrics.get("fault") and value is not None and math.isfinite(value)


def flight_cost(metrics: dict, cost: CostSpec) -> float:
    """One flight's cost (module docstring)."""
    if not has_cost(metrics, cost):
        return cost.fault
    value = metrics[cost.metric]
    extra = 0.0
    for weight, name in ((cost.bank_saturation, "bank_saturation_fraction"),
                         (cost.throttle_saturation, "throttle_saturation_fraction"),
                         (cost.effort, "aileron_variation_per_s")):
        v = metrics.get(name, math.nan)
        if weight and v is not None and math.isfinite(v):
            extra += weight * v
    return float(value) + extra


def fly_for_cost(scenario) -> dict:
    """A worker's flight: its metrics (numbers and the fault), not its frame."""
    from fwjsb.flight.loop import run

    m = run(scenario).metrics
    return {k: v for k, v in m.items() if isinstance(v, int | float | type(None)) or k == "fault"}


def _sampler(spec: TuneSpec):
    import optuna

    if spec.sampler == "cmaes":
        return optuna.samplers.CmaEsSampler(seed=spec.seed, warn_independent_sampling=False)
    return optuna.samplers.TPESampler(seed=spec.seed)


def _study(spec: TuneSpec, folder: Path, resume: bool):
    import optuna
    from optuna.storages import JournalStorage
    from optuna.storages.journal import JournalFileBackend

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    check_out(folder, resume)
    log = folder / "study.log"

    class Journal(JournalFileBackend):
        """Optuna's journal file, whose failed write (a full disk) names study.log and takes back what it wrote of
        the entry, so that --resume reads whole entries."""

        def append_logs(self, logs):
            size = os.path.getsize(log)
            try:
                super().append_logs(logs)
            except OSError as e:
                with contextlib.suppress(OSError):
                    os.truncate(log, size)
                raise _write_error(log, e, "its entries before this one are kept") from None

    try:
        storage = JournalStorage(Journal(str(log)))  # replays every entry
    except (AssertionError, IndexError, KeyError, TypeError, ValueError) as e:  # Optuna's replay of an odd entry
        what = f"{type(e).__name__}: {e}"[:100]
        raise InputError(str(log), f"holds an entry Optuna cannot replay ({what}): not a study --resume can "
                         "continue") from None
    pruner = optuna.pruners.MedianPruner(n_startup_trials=max(4, spec.batch), n_warmup_steps=0) if spec.pruning \
        else optuna.pruners.NopPruner()
    study = optuna.create_study(study_name=STUDY, storage=storage, sampler=_sampler(spec), pruner=pruner,
                                direction="minimize", load_if_exists=True)
    what = json.dumps(spec.model_dump(exclude={"budget_flights"}), sort_keys=True, default=str)
    if "spec" not in study.user_attrs:
        study.set_user_attr("spec", what)
    elif study.user_attrs["spec"] != what:
        raise InputError("--resume", f"{folder} holds a study of another tune file (only budget_flights may change "
                         "between a study and its resumption)")
    for t in study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.RUNNING,)):
        study.tell(t.number, state=optuna.trial.TrialState.FAIL)  # flown when the study stopped: not counted
    return study


def check_out(folder: Path, resume: bool) -> None:
    """A new study into a folder without one; --resume into a folder with one whose study.log is whole."""
    log = folder / "study.log"
    if log.exists() and not resume:
        raise InputError("--out", f"{folder} holds a study already; --resume continues it")
    if resume and not log.exists():
        raise InputError("--resume", f"{folder} holds no study to resume (no study.log)")
    if resume:
        check_journal(log)


def check_journal(log: Path) -> None:
    """Every line of study.log a JSON object with an op_code, as Optuna's journal writes them. Refused before Optuna
    reads it: it raises on junk, and skips a last line cut short, then appends to it (every later read fails)."""
    try:
        with open(log, "rb") as f:
            for n, line in enumerate(f, 1):
                why = _not_an_entry(line)
                if why:
                    raise InputError(str(log), f"line {n}: {why}: not a study --resume can continue")
    except OSError as e:
        raise InputError(str(log), f"cannot be read ({e.strerror or e})") from None


def _not_an_entry(line: bytes) -> str | None:
    """Why a line of study.log is not an entry of Optuna's journal (None: it is one)."""
    if not line.endswith(b"\n"):
        return "cut short (no end of line)"
    try:
        entry = json.loads(line.decode("utf-8"))
    except ValueError as e:  # not UTF-8, not JSON
        return f"not a JSON line ({type(e).__name__})"
    return None if isinstance(entry, dict) and isinstance(entry.get("op_code"), int) else "not a journal entry"


def start_values(spec: TuneSpec, folder: Path, chosen: dict[str, Tunable]) -> dict[str, float]:
    """The gains the law flies untuned (LawSpec.gain_values, on the first training case), within the ranges: where the
    search starts, so that the tuned gains are never worse on the training set than the untuned ones."""
    from fwjsb.airframe.model import load_airframe
    from fwjsb.control.references import design_airspeed_mps

    sc = case_scenario(spec.train[0], folder, spec.law, spec.controller, {}, "train.0")
    airframe = load_airframe(sc.aircraft)
    values = sc.controller.gain_values(sc, airframe, design_airspeed_mps(sc, airframe))
    return {name: min(max(float(values[name]), t.low), t.high) for name, t in chosen.items() if name in values}


def _suggest(trial, chosen: dict[str, Tunable]) -> dict[str, float]:
    return {name: trial.suggest_float(name, t.low, t.high, log=t.log) for name, t in chosen.items()}


def flights_flown(study) -> int:
    import optuna

    done = (optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.PRUNED)
    return sum(int(t.user_attrs.get("flights", 0)) for t in study.get_trials(deepcopy=False, states=done))


def tune(spec: TuneSpec, folder: Path, out: Path, client=None, workers: int | None = None,
         scheduler: str | None = None, resume: bool = False, should_stop=None, progress=None) -> dict:
    """Run (or continue) the study into `out`; returns the summary (also in out/summary.md, tuned.yaml,
    history.parquet, held_out.parquet and the figures)."""
    from fwjsb.studies.sweep_cluster import close_client, start_client

    chosen = space(spec)
    check_spec(spec, folder)
    check_out(out, resume)
    own_client = client is None
    client = client or start_client(workers, scheduler, spec.batch * len(spec.train), should_stop)  # before DIR
    stopped = lambda: should_stop is not None and should_stop()  # noqa: E731
    try:
        out.mkdir(parents=True, exist_ok=True)
        study = _study(spec, out, resume)
        for name in RESULT:  # a result of the study before this --resume is not the result of the study it goes on to
            _remove(out / name)
        _write(out / "tune.yaml", lambda p: p.write_text(yamlio.dump(spec.model_dump())))
        if not study.get_trials(deepcopy=False):
            study.enqueue_trial(start_values(spec, folder, chosen))  # the first trial: the gains it flies untuned
        while not stopped():
            left = spec.budget_flights - flights_flown(study)
            n = min(spec.batch, left // len(spec.train))  # never past the budget: a batch's trials fly it whole
            if n < 1:
                break
            trials = [study.ask() for _ in range(n)]
            _fly_trials(study, trials, [_suggest(t, chosen) for t in trials], spec, folder, client, stopped)
            if progress is not None:
                progress(min(flights_flown(study), spec.budget_flights), spec.budget_flights)
        summary = None if stopped() else _report(study, spec, folder, out, client, stopped)
        if summary is None:  # the study is kept (--resume continues it); no gains file or summary from half a study
            _write(out / "history.parquet", lambda p: history(study).to_parquet(p, index=False))
            return {"law": spec.law, "interrupted": True, "flights": flights_flown(study),
                    "budget_flights": spec.budget_flights}
    finally:
        if own_client:
            close_client(client)
    return summary


def _fly_trials(study, trials, gains: list[dict], spec: TuneSpec, folder: Path, client, stopped) -> None:
    """The training cases in order for every trial of a batch; a pruned trial flies no more of them."""
    import optuna

    alive = list(range(len(trials)))
    costs: list[list[float]] = [[] for _ in trials]
    with_cost = [0] * len(trials)
    for k, case in enumerate(spec.train):
        if stopped():
            for i in alive:
                study.tell(trials[i], state=optuna.trial.TrialState.FAIL)
            return
        futures = {i: client.submit(fly_for_cost, case_scenario(case, folder, spec.law, spec.controller, gains[i],
                                                                f"train.{k}"), pure=False) for i in alive}
        for i in list(alive):
            metrics = _result(futures[i])
            costs[i].append(flight_cost(metrics, spec.cost))
            with_cost[i] += has_cost(metrics, spec.cost)
            trials[i].set_user_attr(f"cost_train_{k}", costs[i][-1])
            trials[i].set_user_attr(f"fault_train_{k}", metrics.get("fault") or "none")
            trials[i].set_user_attr("flights", len(costs[i]))
            trials[i].set_user_attr("flights_with_cost", with_cost[i])
            trials[i].report(float(np.mean(costs[i])), step=k)
            if k < len(spec.train) - 1 and trials[i].should_prune():
                study.tell(trials[i], state=optuna.trial.TrialState.PRUNED)
                alive.remove(i)
    for i in alive:
        study.tell(trials[i], float(np.mean(costs[i])))


def _result(future) -> dict:
    """A flight's metrics; a flight lost with its worker (or any error on the way) is a faulted flight."""
    try:
        return future.result()
    except Exception as e:  # noqa: BLE001 - one lost flight costs what a fault costs, the study goes on
        return {"fault": f"lost ({type(e).__name__})"}


def history(study) -> pd.DataFrame:
    rows = []
    for t in study.get_trials(deepcopy=False):
        rows.append({"trial": t.number, "state": t.state.name.lower(),
                     "cost": t.value if t.value is not None else math.nan,
                     **{f"gain_{k}": v for k, v in t.params.items()}, **t.user_attrs})
    return pd.DataFrame(rows)


def no_cost(study, spec: TuneSpec) -> str | None:
    """Why no training flight of the study had a cost (every trial then cost cost.fault: no gains were better than
    others), or None when one had."""
    import optuna

    done = study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.PRUNED))
    if any(t.user_attrs.get("flights_with_cost", 1) for t in done):  # a trial that did not count them: not evidence
        return None
    faults = [v for t in done for k, v in t.user_attrs.items() if k.startswith("fault_train_") and v != "none"]
    flown, names = flights_flown(study), ", ".join(sorted(set(faults)))
    if len(faults) == flown:
        why = f"all {flown} faulted ({names})"
    elif faults:
        why = f"{len(faults)} of the {flown} faulted ({names}), the others reported no {spec.cost.metric}"
    else:
        why = f"none of the {flown} reported a number for {spec.cost.metric}"
    return f"no training flight had a cost: {why}; every trial cost cost.fault ({spec.cost.fault:g}): nothing tuned"


def _report(study, spec: TuneSpec, folder: Path, out: Path, client, stopped) -> dict | None:
    """history.parquet, then the judging flights (the untuned and the tuned gains on the training and held-out sets),
    then the result (RESULT, tuned.yaml last). None when stopped while judging: no result from part of it."""
    import optuna

    df = history(study)
    _write(out / "history.parquet", lambda p: df.to_parquet(p, index=False))
    complete = [t for t in study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,))]
    summary: dict = {"law": spec.law, "trials": len(df), "complete": len(complete),
                     "flights": flights_flown(study), "budget_flights": spec.budget_flights}
    why = no_cost(study, spec) if complete else None
    if not complete or why:
        summary.update(best=None, no_cost=why)
        return summary
    best = study.best_trial
    tuned = {k: float(v) for k, v in best.params.items()}
    rows = []
    for kind, cases in (("train", spec.train), ("held_out", spec.held_out)):
        for k, case in enumerate(cases):
            for which, gains in (("default", {}), ("tuned", tuned)):
                if stopped():
                    return None
                sc = case_scenario(case, folder, spec.law, spec.controller, gains, f"{kind}.{k}")
                m = _result(client.submit(fly_for_cost, sc, pure=False))
                rows.append({"set": kind, "case": k, "scenario": sc.name, "gains": which,
                             "cost": flight_cost(m, spec.cost), spec.cost.metric: m.get(spec.cost.metric),
                             "fault": m.get("fault") or "none"})
    judged = pd.DataFrame(rows)
    summary.update(best=tuned, best_cost=float(best.value), best_trial=best.number, judged=judged)
    _write(out / "held_out.parquet", lambda p: judged.to_parquet(p, index=False))
    _figures(study, df, out)
    _write(out / "summary.md", lambda p: p.write_text(summary_markdown(summary)))
    _write(out / "tuned.yaml", lambda p: p.write_text(yamlio.dump({
        "law": spec.law, "gains": tuned,
        "tuned_by": {"cost": float(best.value), "trial": best.number, "trials": len(df),
                     "flights": summary["flights"], "metric": spec.cost.metric, "sampler": spec.sampler,
                     "seed": spec.seed, "train": [c.scenario for c in spec.train],
                     # the tune file's keys of the loops the gains were found on (attitude, roll_time_constant_s,
                     # ...): a scenario flying these gains on other loops flies gains tuned for another airplane
                     "loops": {k: v for k, v in spec.controller.items() if k in LOOP_KEYS}}})))
    return summary


def _write(path: Path, write) -> None:
    """write(a temporary beside path), renamed to path: a write that fails (a full disk) leaves no part of a file,
    and names it."""
    from fwjsb.outputs.rundir import remove_quietly

    tmp = path.with_name(f"{path.stem}.tmp{path.suffix}")  # the suffix kept: the writers take the format from it
    try:
        write(tmp)
        os.replace(tmp, path)
    except OSError as e:
        remove_quietly(tmp)
        raise _write_error(path, e) from None


def _write_error(path: Path, e: OSError, kept: str = "the study is kept in study.log") -> InputError:
    from fwjsb.outputs.rundir import OutputError, os_reason

    return OutputError(str(path), f"could not be written ({os_reason(e)}); {kept}: free space, then the same command "
                       "with --resume goes on")


def _remove(path: Path) -> None:
    try:
        path.unlink(missing_ok=True)
    except OSError as e:
        raise InputError(str(path), f"could not be removed ({e.strerror or e}); it is the result of the study "
                         "before this --resume") from None


def summary_markdown(summary: dict) -> str:
    if summary.get("interrupted"):
        return (f"# fwjsb tune: {summary['law']}\n\ninterrupted after {summary['flights']} of "
                f"{summary['budget_flights']} flights: --resume continues the study\n")
    lines = [f"# fwjsb tune: {summary['law']}", "",
             f"{summary['trials']} trials ({summary['complete']} complete), {summary['flights']} of "
             f"{summary['budget_flights']} flights", ""]
    if summary.get("no_cost"):
        return "\n".join([*lines, f"{summary['no_cost']}."]) + "\n"
    if summary.get("best") is None:
        return "\n".join([*lines, "No trial completed."]) + "\n"
    lines += [f"best: trial {summary['best_trial']}, cost {summary['best_cost']:.4g}", "",
              "| gain | tuned |", "|---|---|", *[f"| {k} | {v:.4g} |" for k, v in summary["best"].items()], ""]
    judged = summary["judged"]
    if len(judged):
        table = judged.groupby(["set", "gains"])["cost"].mean().unstack("gains")
        lines += ["mean cost per set (training: what it was tuned on; held_out: what it was not)", "",
                  "| set | default | tuned |", "|---|---|---|"]
        lines += [f"| {s} | {r.get('default', math.nan):.4g} | {r.get('tuned', math.nan):.4g} |"
                  for s, r in table.iterrows()]
    return "\n".join(lines) + "\n"


def _figures(study, df: pd.DataFrame, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    done = df[df["state"] == "complete"]
    ax.plot(done["trial"], done["cost"], "o", ms=3, label="trial")
    ax.plot(done["trial"], np.minimum.accumulate(done["cost"].to_numpy()), "-", label="best so far")
    ax.set_xlabel("trial")
    ax.set_ylabel("cost")
    ax.set_yscale("log" if (done["cost"] > 0).all() else "linear")
    ax.legend()
    fig.tight_layout()
    _write(out / "cost_vs_trial.png", lambda p: fig.savefig(p, dpi=110))
    plt.close(fig)
    try:
        import optuna

        importances = optuna.importance.get_param_importances(study)
    except (RuntimeError, ValueError, ZeroDivisionError):
        return  # too few complete trials, or one gain
    if importances:
        fig, ax = plt.subplots(figsize=(7, 0.4 * len(importances) + 1.2))
        names = list(importances)[::-1]
        ax.barh(names, [importances[n] for n in names])
        ax.set_xlabel("importance (Optuna's PED-ANOVA)")
        fig.tight_layout()
        _write(out / "importances.png", lambda p: fig.savefig(p, dpi=110))
        plt.close(fig)

