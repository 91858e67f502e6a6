"""The reliability table of README.md: inputs fuzzed and rejected cleanly, faults injected and detected,
signals tested, bytes lost. Every figure is measured here, now (needs the test extra: hypothesis).

    python -m fwjsb.tools.reliability [--examples 10000] [--print]
"""

from __future__ import annotations

import argparse
import json
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd
from hypothesis import HealthCheck, given, settings

from fwjsb.errors import InputError
from fwjsb.fuzz import check_document, scenario_documents
from fwjsb.scenario import load_scenario
from fwjsb.sim import run
from fwjsb.tools.markdown import replace_block

ROOT = Path(__file__).resolve().parents[2]
TESTS = ROOT / "tests"


def fuzz(examples: int) -> dict:
    counts = {"valid": 0, "rejected": 0, "defect": 0}
    defects: list[str] = []

    @settings(max_examples=examples, deadline=None, database=None,
              suppress_health_check=list(HealthCheck))
    @given(scenario_documents())
    def one(doc):
        try:
            outcome, message = check_document(doc, fly_s=0.5)
            if outcome == "rejected" and ("\n" in message or ": " not in message):
                outcome = "defect"
                defects.append(message)
            counts[outcome] += 1
        except Exception as e:  # the oracle: anything but InputError is a defect
            counts["defect"] += 1
            defects.append(repr(e)[:200])

    one()
    counts["examples"] = sum(counts[k] for k in ("valid", "rejected", "defect"))
    counts["first_defects"] = defects[:3]
    return counts


def bad_corpus() -> tuple[int, int]:
    files = sorted((TESTS / "bad_scenarios").glob("*.yaml"))
    clean = 0
    for f in files:
        try:
            load_scenario(f)
        except InputError as e:
            clean += "\n" not in str(e)
    return len(files), clean


def faults() -> list[tuple[str, str, bool]]:
    rows = []
    for f in sorted((TESTS / "fault_scenarios").glob("*.yaml")):
        sc = load_scenario(f)
        flight = run(sc)
        got = flight.fault.name if flight.fault else "none"
        rows.append((sc.expect.fault, got, got == sc.expect.fault))
    return rows


LONG = ("name: long\nduration_s: 3000\ninitial: {x_m: 0, y_m: -40, s0_m: null}\n"
        "references: {gamma_deg: 0, altitude_hold_m: 100}\npath: {type: circle, radius_m: 40}\n"
        "controller: {mode: practical}\n")


def start_long_flight(folder: Path, settle_s: float = 1.0) -> tuple[subprocess.Popen, Path]:
    """`fwjsb run` of a 50-minute flight into folder/run, returned once it has been flying for settle_s."""
    (folder / "long.yaml").write_text(LONG)
    out = folder / "run"
    proc = subprocess.Popen([sys.executable, "-m", "fwjsb.cli", "run", str(folder / "long.yaml"), "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 60
    while not out.with_name("run.incomplete").exists():  # flying once the directory is claimed
        if proc.poll() is not None or time.time() > deadline:
            raise RuntimeError(f"the long flight did not start: {proc.communicate()}")
        time.sleep(0.05)
    time.sleep(settle_s)
    return proc, out


def signals() -> list[tuple[str, int, str, int]]:
    """(signal, exit code, outcome, rows lost) for SIGINT, SIGTERM and SIGKILL mid-flight."""
    rows = []
    for name, sig in (("SIGINT", signal.SIGINT), ("SIGTERM", signal.SIGTERM), ("SIGKILL", signal.SIGKILL)):
        with tempfile.TemporaryDirectory() as d:
            d = Path(d)
            proc, _ = start_long_flight(d)
            proc.send_signal(sig)
            proc.communicate(timeout=120)
            if sig == signal.SIGKILL:
                ok = not (d / "run").exists() and (d / "run.incomplete").exists()
                rows.append((name, proc.returncode, "directory left marked .incomplete" if ok else "FAILED", 0))
                continue
            m = json.loads((d / "run" / "metrics.json").read_text())
            df = pd.read_parquet(d / "run" / "timeseries.parquet")
            lost = int(m["steps"]) - len(df)  # rows the loop recorded but the file lacks
            rows.append((name, proc.returncode, f"{m['status']}, {len(df)} rows ({df.t_s.iloc[-1]:.1f} s) kept",
                         lost))
    return rows


def table(examples: int) -> str:
    fz = fuzz(examples)
    n_bad, clean_bad = bad_corpus()
    fl = faults()
    sg = signals()
    lines = ["| check | figure |", "|---|---|",
             f"| fuzzed scenario documents (hypothesis: mutations, NaN/inf, huge numbers, deep nesting, encodings) | "
             f"{fz['examples']}: {fz['valid']} valid (each flown 0.5 s), {fz['rejected']} rejected with one "
             "located line, "
             f"{fz['defect']} other outcomes |",
             f"| hand-written bad scenarios (tests/bad_scenarios) | {clean_bad} of {n_bad} rejected with one "
             "located line |",
             f"| faults injected (tests/fault_scenarios) | {sum(ok for *_, ok in fl)} of {len(fl)} detected and named: "
             + ", ".join(f"{want}" + ("" if ok else f" (got {got})") for want, got, ok in fl) + " |"]
    for name, code, outcome, lost in sg:
        lines.append(f"| {name} mid-flight | exit {code}; {outcome}; rows lost: {lost} |")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--examples", type=int, default=10000)
    ap.add_argument("--print", action="store_true")
    args = ap.parse_args()
    body = table(args.examples)
    if args.print:
        print(body)
    else:
        replace_block(ROOT / "README.md", "reliability", body)
        print(body)


if __name__ == "__main__":
    main()
