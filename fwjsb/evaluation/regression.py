"""Regression checks of flights: the expect block's bounds, drift from a stored baseline, and the reports CI reads.

Shared by `fwjsb check` (--junit, --json, --save-baseline, --baseline) and the pytest plugin
(fwjsb/testing/pytest_plugin.py):
one `Verdict` per scenario, built by `evaluate` from the flight's metrics, its expect block and, if given, the
baseline's metrics.

Drift: a metric got worse than its baseline by more than a tolerance. Each watched metric has a direction (lower or
higher is better) and a default tolerance, relative with an absolute floor (so that a 1e-6 m error doubling is not
news); a scenario overrides the tolerance in `expect.drift: {cross_track_rms_m: 10%}` (relative) or
`{settling_time_s: 0.5}` (absolute, in the metric's unit). Improvements beyond the tolerance are reported too, and
never fail. A flight that faults where its baseline did not is a drift failure of the fault.
"""

from __future__ import annotations

import json
import math
import os
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

from fwjsb.core import yamlio
from fwjsb.core.errors import InputError
from fwjsb.evaluation.metrics import WEAVE_METRICS, WEAVE_PERIOD_MAX_S, check_expectations

# metric -> (better: "lower" or "higher", default relative tolerance, absolute floor in the metric's unit)
DRIFT_DEFAULTS: dict[str, tuple[str, float, float]] = {
    "cross_track_rms_m": ("lower", 0.10, 0.01),
    "cross_track_max_m": ("lower", 0.10, 0.02),
    "airspeed_rms_mps": ("lower", 0.20, 0.01),
    "altitude_rms_m": ("lower", 0.20, 0.02),
    "settling_time_s": ("lower", 0.20, 0.5),
    "bank_saturation_fraction": ("lower", 0.0, 0.02),
    "throttle_saturation_fraction": ("lower", 0.0, 0.02),
    "time_in_band_fraction": ("higher", 0.0, 0.02),
    "stall_margin_min": ("higher", 0.05, 0.01),
    "energy_wh": ("lower", 0.05, 0.01),
}
# metrics a scenario may give a drift tolerance for, and which way is better (the defaults' and a few more)
DIRECTIONS = {**{k: v[0] for k, v in DRIFT_DEFAULTS.items()}, "along_track_rms_m": "lower",
              "particle_cross_track_rms_m": "lower", "gamma_rms_rad": "lower", "alpha_max_deg": "lower",
              "beta_max_deg": "lower", "load_factor_max": "lower", "airspeed_min_mps": "higher",
              "altitude_min_m": "higher", "throttle_variation_per_s": "lower", "aileron_variation_per_s": "lower",
              "bank_weave_deg": "lower", "cross_track_weave_m": "lower", "band_excursions": "lower",
              "path_speed_mps": "higher", "current_max_a": "lower", "power_max_w": "lower"}
BASELINE_SUFFIX = ".json"
PERCENT = re.compile(r"^(\d+(?:\.\d+)?)\s*%$")


def parse_tolerance(value) -> tuple[float, float]:
    """'10%' -> (0.10, 0); 0.5 -> (0, 0.5): (relative, absolute)."""
    if isinstance(value, str):
        found = PERCENT.match(value.strip())
        if not found:
            raise ValueError(f"must be a percentage like '10%' or a number, got {value!r:.40}")
        return float(found.group(1)) / 100.0, 0.0
    return 0.0, float(value)


@dataclass(frozen=True)
class Drift:
    metric: str
    baseline: float | str | None
    value: float | str | None
    allowed: str  # the tolerance, as a user reads it
    worse: bool  # beyond the tolerance in the bad direction: fails
    better: bool  # beyond the tolerance in the good direction: reported

    @property
    def passed(self) -> bool:
        return not self.worse


@dataclass
class Verdict:
    name: str
    file: str
    law: str
    status: str
    fault: str | None
    bounds: list[tuple[str, str, object, bool]]  # (metric, bound, value, passed)
    drift: list[Drift] = field(default_factory=list)
    run_dir: str | None = None
    note: str = ""  # why bounds read nan: the flight ended before expect.after_s (check, pytest and reports say it)

    @property
    def bounds_passed(self) -> bool:
        return all(ok for *_, ok in self.bounds)

    @property
    def passed(self) -> bool:
        return self.bounds_passed and all(d.passed for d in self.drift)

    def table(self) -> str:
        """The failure message: metric, bound, value, result; then the drift rows."""
        lines = [f"{'metric':28} {'bound':>12} {'value':>12}  result"] + ([self.note] if self.note else [])
        for metric, bound, value, ok in self.bounds:
            lines.append(f"{metric:28} {bound:>12} {format_value(value):>12}  {'pass' if ok else 'MISS'}")
        if self.drift:
            lines.append(f"{'drift from the baseline':28} {'baseline':>12} {'now':>12}  allowed")
            for d in self.drift:
                mark = ("new" if d.baseline is None else "WORSE" if d.worse else "better" if d.better
                        else "same")
                lines.append(f"{d.metric:28} {format_value(d.baseline):>12} {format_value(d.value):>12}  "
                             f"{d.allowed}  {mark}")
        if self.run_dir:
            lines.append(f"flight kept in {self.run_dir}")
        return "\n".join(lines)


def format_value(value) -> str:
    """A metric for a table: 4 significant digits, nan, or - for none."""
    if value is None:
        return "-"
    if isinstance(value, float):
        return "nan" if math.isnan(value) else f"{value:.4g}"
    return str(value)


def evaluate(sc, metrics: dict, file: str = "", baseline: dict | None = None, run_dir: str | None = None) -> Verdict:
    bounds = check_expectations(metrics, metrics["fault"], sc.expect)
    drift = drift_rows(sc, metrics, baseline) if baseline is not None else []
    return Verdict(sc.name, file, sc.controller.law, metrics["status"], metrics["fault"], bounds, drift, run_dir,
                   no_samples_note(metrics, [b[0] for b in bounds] + [d.metric for d in drift]) if bounds else "")


def no_samples_note(metrics: dict, judged: list[str] = ()) -> str:
    """The reason tracking metrics are nan, when it is that the flight ended before expect.after_s (or, for the weave
    metrics among the `judged` ones, less than WEAVE_PERIOD_MAX_S after it)."""
    flown, after = metrics.get("sim_time_s", math.nan), metrics.get("after_s", math.nan)
    if flown <= after:
        return (f"the flight ended at {flown:g} s, before expect.after_s = {after:g} s: the tracking metrics have no "
                "samples (nan) and their bounds are missed; lower expect.after_s or fly longer")
    if flown - after < WEAVE_PERIOD_MAX_S and any(name in WEAVE_METRICS for name in judged):
        return (f"the flight ended {flown - after:g} s after expect.after_s = {after:g} s, less than the "
                f"{WEAVE_PERIOD_MAX_S:g} s the weave metrics need (nan: their bounds are missed); fly longer")
    return ""


def drift_rows(sc, metrics: dict, baseline: dict) -> list[Drift]:
    """Every watched metric (the defaults, and any the scenario names in expect.drift) against the baseline."""
    watched = {name: (better, rel, floor) for name, (better, rel, floor) in DRIFT_DEFAULTS.items()}
    for name, tolerance in (sc.expect.drift or {}).items():
        rel, absolute = parse_tolerance(tolerance)
        watched[name] = (DIRECTIONS[name], rel, absolute)
    old_metrics = baseline.get("metrics", {})
    rows = []
    if baseline.get("law") and baseline["law"] != sc.controller.law:
        rows.append(Drift("law", baseline["law"], sc.controller.law, "the same law", worse=True, better=False))
    old_fault, new_fault = old_metrics.get("fault"), metrics.get("fault")
    if old_fault != new_fault:
        rows.append(Drift("fault", old_fault or "none", new_fault or "none", "same fault",
                          worse=new_fault is not None, better=new_fault is None))
    for name, (better, rel, floor) in watched.items():
        if name not in old_metrics and name not in metrics:
            continue
        if name not in old_metrics:  # a baseline saved before the metric existed: nothing to compare with
            rows.append(Drift(name, None, _number(metrics.get(name)), "not in the baseline", worse=False,
                              better=False))
            continue
        old, new = _number(old_metrics.get(name)), _number(metrics.get(name))
        allowed = f"{rel:.0%}" if rel else ""
        allowed += (" or " if rel and floor else "") + (f"{floor:g}" if floor else "")
        if math.isnan(old) and math.isnan(new):
            continue
        if math.isnan(old) or math.isnan(new):  # settled before and not now (or the reverse): a change of kind
            rows.append(Drift(name, old, new, allowed or "0", worse=math.isnan(new), better=math.isnan(old)))
            continue
        margin = max(rel * abs(old), floor)
        change = (new - old) if better == "lower" else (old - new)  # > 0: worse
        rows.append(Drift(name, old, new, allowed or "0", worse=change > margin, better=-change > margin))
    return rows


def _number(value) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        return math.nan
    try:
        return float(value)
    except OverflowError:
        return math.nan


# --- baselines -----------------------------------------------------------------------------------------
MAX_BASELINE_BYTES = 1 << 20  # a baseline is ~2 kB of metrics
def baseline_path(folder: Path, name: str) -> Path:
    return Path(folder) / f"{name}{BASELINE_SUFFIX}"


def save_baseline(folder: Path, sc, metrics: dict) -> Path:
    """DIR/<scenario name>.json: the scenario's name, law and metrics (one file per scenario: reviewable diffs)."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    clean = {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in metrics.items()
             if k not in ("wall_time_s", "loop_wall_time_s")}  # the machine's speed is not the flight's
    path = baseline_path(folder, sc.name)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps({"scenario": sc.name, "law": sc.controller.law, "metrics": clean}, indent=2,
                              sort_keys=True) + "\n")
    os.replace(tmp, path)
    return path


def load_baseline(folder: Path, name: str) -> dict | None:
    """The stored baseline of a scenario, None if there is none; an unreadable one is an InputError."""
    path = baseline_path(folder, name)
    if not os.path.lexists(path):  # a link that leads nowhere is a baseline that cannot be read, not a missing one
        return None
    # the scenarios' hardened reader: a regular file of bounded size (never a FIFO or /dev/zero), parsed as YAML (a
    # superset of JSON) with bounded depth and numbers, so a hostile file is one line, not a traceback or a hang
    raw = yamlio.read_input_file(path, "baseline file", max_bytes=MAX_BASELINE_BYTES)
    try:
        data = yamlio.parse_document(raw, max_bytes=MAX_BASELINE_BYTES).data
    except InputError as e:
        raise InputError(str(path), f"not a readable baseline ({e})") from None
    if not isinstance(data, dict) or not isinstance(data.get("metrics"), dict):
        raise InputError(str(path), "not an fwjsb baseline (no metrics mapping)")
    metrics = {}
    for key, value in data["metrics"].items():
        if key == "fault":
            if value is not None and not isinstance(value, str):
                raise InputError(str(path), f"metrics.fault: must be a fault name or null, got {str(value)[:40]}")
            metrics[key] = value
        elif key in DRIFT_DEFAULTS or key in DIRECTIONS:
            ok = value is None or (isinstance(value, int | float) and not isinstance(value, bool)
                                   and abs(value) < 1e300 and value == value)
            if not ok:
                raise InputError(str(path), f"metrics.{key}: must be a number or null, got {str(value)[:40]}")
            metrics[key] = math.nan if value is None else float(value)
    missing = ([] if "fault" in metrics else ["fault"]) + [k for k in DRIFT_DEFAULTS if k not in metrics]
    if missing:
        raise InputError(str(path), "not a complete fwjsb baseline: no " + ", ".join(missing)[:200])
    return {"metrics": metrics, "law": data.get("law") if isinstance(data.get("law"), str) else None}


def check_baseline_dir(folder: str | Path, must_exist: bool) -> Path:
    path = Path(os.fsdecode(folder))
    if must_exist and not path.is_dir():
        raise InputError("--baseline", f"{path}: no such baseline directory")
    if not must_exist and path.exists() and not path.is_dir():
        raise InputError("--save-baseline", f"{path} exists and is not a directory")
    return path


# --- reports ---------------------------------------------------------------------------------------------
_XML_BAD = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ud800-\udfff\ufffe\uffff]")


def _xml_text(text: str) -> str:
    """Text XML can hold: undecodable bytes of a file name escaped, control characters shown as \\xNN."""
    text = text.encode("utf-8", "surrogateescape").decode("utf-8", "backslashreplace") if isinstance(text, str) else ""
    return _XML_BAD.sub(lambda m: f"\\x{ord(m.group()):02x}", text)


def junit_xml(verdicts: list[Verdict]) -> str:
    """JUnit XML: a testsuite per scenario; in it a testcase for the flight (named after the scenario: fails on a
    miss, a drift or an unexpected fault), one per bound and one per drift row, so CI shows which bound moved."""
    root = ET.Element("testsuites", name="fwjsb check")
    for v in verdicts:
        cases = [(v.name, v.passed, _summary(v), v.table())]
        cases += [(f"{v.name}: {metric} {bound}", ok, f"{metric} = {format_value(value)}, bound {bound}", "")
                  for metric, bound, value, ok in v.bounds]
        cases += [(f"{v.name}: drift {d.metric}", d.passed, f"{d.metric}: baseline {format_value(d.baseline)}, now "
                   f"{format_value(d.value)} (allowed {d.allowed})", "") for d in v.drift]
        suite = ET.SubElement(root, "testsuite", name=v.name, tests=str(len(cases)),
                              failures=str(sum(not ok for _, ok, _, _ in cases)), file=_xml_text(v.file))
        for name, ok, message, text in cases:
            case = ET.SubElement(suite, "testcase", classname=f"fwjsb.{v.name}", name=_xml_text(name))
            if not ok:
                failure = ET.SubElement(case, "failure", message=_xml_text(message))
                failure.text = _xml_text(text or message)
            else:
                ET.SubElement(case, "system-out").text = _xml_text(message)
    ET.indent(root)
    return ET.tostring(root, encoding="unicode", xml_declaration=True) + "\n"


def _summary(v: Verdict) -> str:
    missed = [f"{m} {b} (measured {format_value(x)})" for m, b, x, ok in v.bounds if not ok]
    worse = [f"{d.metric} {format_value(d.baseline)} -> {format_value(d.value)}" for d in v.drift if d.worse]
    parts = ([f"missed: {'; '.join(missed)}"] if missed else []) + ([f"worse: {'; '.join(worse)}"] if worse else [])
    return ", ".join(parts) or "all bounds met"


def json_report(verdicts: list[Verdict]) -> str:
    def value(x):
        return None if isinstance(x, float) and not math.isfinite(x) else x

    out = {"passed": all(v.passed for v in verdicts), "scenarios": [{
        "name": v.name, "file": _xml_text(v.file), "law": v.law, "status": v.status, "fault": v.fault,
        "passed": v.passed,
        "run_dir": v.run_dir,
        "note": v.note or None,
        "bounds": [{"metric": m, "bound": b, "value": value(x), "passed": ok} for m, b, x, ok in v.bounds],
        "drift": [{"metric": d.metric, "baseline": value(d.baseline), "value": value(d.value), "allowed": d.allowed,
                   "worse": d.worse, "better": d.better} for d in v.drift],
    } for v in verdicts]}
    return json.dumps(out, indent=2) + "\n"


def check_report_paths(reports: dict[str, str | None], scenarios: list, baseline_dirs: list) -> None:
    """Before anything flies: each report can be written where asked, and overwrites no input (a scenario file,
    the other report, a file in a baseline folder)."""
    inputs = {os.path.realpath(os.fsdecode(p)) for p in scenarios}
    folders = [os.path.realpath(os.fsdecode(d)) for d in baseline_dirs if d]
    seen: dict[str, str] = {}
    for option, path in reports.items():
        if not path:
            continue
        real = os.path.realpath(os.fsdecode(path))
        if real in inputs:
            raise InputError(option, f"{path} is one of the scenario files: it would be overwritten")
        if real in seen:
            raise InputError(option, f"{path} is also {seen[real]}'s file")
        if any(real.startswith(f + os.sep) for f in folders):
            raise InputError(option, f"{path} is inside a baseline folder")
        if os.path.isdir(real):
            raise InputError(option, f"{path} is a directory")
        parent = os.path.dirname(real) or "."
        if not os.path.isdir(parent):
            raise InputError(option, f"{parent}: no such directory")
        if not os.access(parent, os.W_OK) or (os.path.exists(real) and not os.access(real, os.W_OK)):
            raise InputError(option, f"{path}: permission denied")
        seen[real] = option


def check_baseline_targets(folder: Path, scenarios: list, files: list, run_dirs: list) -> None:
    """--save-baseline, before anything flies: no baseline file would overwrite a scenario file, and the folder is
    not one the flights are kept in (--out): each needs a folder of its own."""
    inputs = {os.path.realpath(os.fsdecode(f)): os.fsdecode(f) for f in files}
    for sc in scenarios:
        target = os.path.realpath(baseline_path(folder, sc.name))
        if target in inputs:
            raise InputError("--save-baseline", f"{baseline_path(folder, sc.name)} is the scenario file "
                             f"{inputs[target]}: saving its baseline would overwrite it")
    real = os.path.realpath(folder)
    for out in run_dirs:
        out_real = os.path.realpath(out)
        if real == out_real or real.startswith(out_real + os.sep) or out_real.startswith(real + os.sep):
            raise InputError("--save-baseline", f"{folder} and --out {out} overlap: the baselines and the kept "
                             "flights need folders of their own")


def check_baseline_writable(folder: Path) -> None:
    """--save-baseline: the folder can be made and written, checked before anything flies."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
        probe = folder / ".fwjsb-write-test"
        probe.write_text("")
        probe.unlink()
    except OSError as e:
        raise InputError("--save-baseline", f"cannot write in {folder}: {e.strerror or e}") from None


def write_report(path: str, text: str, option: str) -> None:
    p = Path(os.fsdecode(path))
    try:
        p.write_text(text, errors="backslashreplace")
    except OSError as e:
        raise InputError(option, f"cannot write {p}: {e.strerror or e}") from None
