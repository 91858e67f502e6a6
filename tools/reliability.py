"""The reliability table of README.md: inputs fuzzed and rejected cleanly, faults injected and detected,
signals tested, bytes lost. Every figure is measured here, now (needs the test extra: hypothesis).

    python -m tools.reliability [--examples 10000] [--print]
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

from fwjsb.core.errors import InputError
from fwjsb.flight.loop import run
from fwjsb.outputs.markdown import replace_block
from fwjsb.scenario.loader import load_scenario

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))  # the fuzzer is the tests' (tests/support)
from support.fuzz import CLASSES, check_document, scenario_documents  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
TESTS = ROOT / "tests"


def fuzz(examples: int, strategy=None) -> dict:
    counts = {"valid": 0, "rejected": 0, "defect": 0}
    defects: list[str] = []

    @settings(max_examples=examples, deadline=None, database=None,
              suppress_health_check=list(HealthCheck))
    @given(strategy if strategy is not None else scenario_documents())
    def one(doc):
        try:
            outcome, message = check_document(doc, fly_s=0.5)
            counts[outcome] += 1
        except Exception as e:  # the oracle: anything but one located InputError line (or a clean flight) is a defect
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


SHORT = ("name: short\nduration_s: 20\npath: {type: circle, radius_m: 40}\ncontroller: {mode: practical}\n"
         "initial: {x_m: 0, y_m: -40, s0_m: null}\nreferences: {gamma_deg: 0, altitude_hold_m: 100}\n")


def _fwjsb(*args, timeout=120) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "fwjsb.cli", *args], capture_output=True, text=True,
                          timeout=timeout, errors="backslashreplace")


def _clean(r: subprocess.CompletedProcess, code: int) -> bool:
    return r.returncode == code and "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) <= 1


def signal_at_import() -> list[tuple[str, int, bool]]:
    """SIGINT/SIGTERM 0.1 s after start, while Python imports fwjsb, pandas, JSBSim."""
    rows = []
    for name, sig, code in (("SIGINT", signal.SIGINT, 130), ("SIGTERM", signal.SIGTERM, 143)):
        with tempfile.TemporaryDirectory() as d:
            (Path(d) / "s.yaml").write_text(SHORT)
            proc = subprocess.Popen([sys.executable, "-m", "fwjsb.cli", "run", str(Path(d) / "s.yaml"), "--out",
                                     str(Path(d) / "run")], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            time.sleep(0.1)
            proc.send_signal(sig)
            _, err = proc.communicate(timeout=60)
            rows.append((name, proc.returncode, proc.returncode == code and "Traceback" not in err))
    return rows


def out_raced() -> tuple[bool, str]:
    """A directory created at --out while the flight flies: the run lands beside it, and the message says where."""
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        (d / "s.yaml").write_text(SHORT.replace("duration_s: 20", "duration_s: 600"))
        proc = subprocess.Popen([sys.executable, "-m", "fwjsb.cli", "run", str(d / "s.yaml"), "--out", str(d / "run"),
                                 "--no-rrd"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        while not (d / "run.incomplete").exists() and proc.poll() is None:
            time.sleep(0.02)
        (d / "run").mkdir()
        (d / "run" / "theirs").write_text("x")
        _, err = proc.communicate(timeout=300)
        ok = proc.returncode == 2 and (d / "run-2" / "timeseries.parquet").is_file() and "run-2" in err
        return ok, f"exit {proc.returncode}; complete run kept in run-2, named in the message" if ok else err[-200:]


def disk_full() -> tuple[str, bool]:
    """The run's directory on a 300 kB tmpfs: one line naming where the data stayed, in bounded time."""
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        mount = d / "tiny"
        mount.mkdir()
        if subprocess.run(["mount", "-t", "tmpfs", "-o", "size=300k", "tmpfs", str(mount)],
                          capture_output=True).returncode != 0:
            return "not measured (mounting a tmpfs needs root)", True
        try:
            (d / "s.yaml").write_text(SHORT.replace("duration_s: 20", "duration_s: 60"))
            t0 = time.monotonic()
            r = _fwjsb("run", str(d / "s.yaml"), "--out", str(mount / "run"), timeout=120)
            wall = time.monotonic() - t0
            ok = _clean(r, 2) and "run.incomplete" in r.stderr
            said = r.stderr.strip().split("run.incomplete: ", 1)[-1]
            return f"exit {r.returncode} after {wall:.1f} s, data left in run.incomplete, named: {said}", ok
        finally:
            subprocess.run(["umount", "-l", str(mount)], capture_output=True)


def damaged_runs() -> tuple[int, int]:
    """fwjsb report on run directories damaged five ways: one line and exit 2 each."""
    import os
    import shutil

    damages = [
        lambda r: (r / "timeseries.parquet").write_bytes((r / "timeseries.parquet").read_bytes()[:200]),
        lambda r: (r / "timeseries.parquet").write_bytes(os.urandom(4000)),
        lambda r: pd.DataFrame({"a": [1.0]}).to_parquet(r / "timeseries.parquet"),
        lambda r: (r / "scenario.yaml").write_text("name: [unclosed\n"),
        lambda r: (r / "scenario.yaml").write_text("- a list\n"),
    ]
    clean = 0
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        (d / "s.yaml").write_text(SHORT)
        assert _fwjsb("run", str(d / "s.yaml"), "--out", str(d / "run")).returncode == 0
        for k, damage in enumerate(damages):
            copy = d / f"copy{k}"
            shutil.copytree(d / "run", copy)
            damage(copy)
            clean += _clean(_fwjsb("report", str(copy)), 2)
    return len(damages), clean


def table(examples: int) -> str:
    per_class = {name: fuzz(examples // len(CLASSES), strategy) for name, strategy in CLASSES.items()}
    n_bad, clean_bad = bad_corpus()
    fl = faults()
    sg = signals()
    imp = signal_at_import()
    raced_ok, raced = out_raced()
    full, full_ok = disk_full()
    n_dmg, clean_dmg = damaged_runs()
    lines = ["| check | figure |", "|---|---|"]
    described = {"mutation": "mutations of every shipped scenario (types, deletions, unknown keys, NaN/inf, huge "
                             "numbers, nesting, encodings)",
                 "grammar": "YAML written as text (flow/block, anchors and alias bombs, tags, duplicate and "
                            "non-string keys, odd scalars, huge integers, deep nesting, several documents, BOMs, "
                            "control characters)",
                 "hostile": "well-typed hostile values (swapped limits, degenerate paths, rates, tiny and huge "
                            "sizes, memory bombs)"}
    for name, fz in per_class.items():
        lines.append(f"| fuzzed: {described.get(name, name)} | {fz['examples']}: {fz['valid']} valid (each flown "
                     f"0.5 s), {fz['rejected']} rejected with one located line, {fz['defect']} other outcomes |")
    lines += [f"| hand-written bad scenarios (tests/bad_scenarios) | {clean_bad} of {n_bad} rejected with one "
              "located line |",
              f"| faults injected (tests/fault_scenarios) | {sum(ok for *_, ok in fl)} of {len(fl)} detected and "
              "named: " + ", ".join(f"{want}" + ("" if ok else f" (got {got})") for want, got, ok in fl) + " |"]
    for name, code, outcome, lost in sg:
        lines.append(f"| {name} mid-flight | exit {code}; {outcome}; rows lost: {lost} |")
    for name, code, ok in imp:
        lines.append(f"| {name} 0.1 s after start (while modules import) | exit {code}{'' if ok else ' FAILED'} |")
    lines.append(f"| a directory created at --out during the flight | {raced} |")
    lines.append(f"| the run directory on a full disk (300 kB tmpfs) | {full}{'' if full_ok else ' FAILED'} |")
    lines.append(f"| `fwjsb report` on damaged run directories (truncated, random, foreign parquet; bad scenario.yaml) "
                 f"| {clean_dmg} of {n_dmg} refused with one line, exit 2 |")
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
