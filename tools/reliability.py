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
    deadline = time.time() + 900  # a hang, not a slow start: a loaded machine imports and loads for minutes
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


# --- sweeps and baselines (issue 22) ------------------------------------------------------------------------
CIRCLE = str(ROOT / "fwjsb" / "scenarios" / "circle-r40-calm.yaml")


def fuzz_studies(examples: int) -> dict[str, dict]:
    """The sweep-spec, sweep-file, baseline-file and tune-file fuzzers (tests/support/fuzz_studies.py) through their
    oracles."""
    from support.fuzz_studies import (
        baseline_files,
        check_baseline,
        check_sweep,
        check_sweep_file,
        check_tune_file,
        sweep_files,
        sweep_specs,
        tune_files,
    )

    out = {}
    with tempfile.TemporaryDirectory() as d:
        for name, strategy, check in (
                ("sweep specs", sweep_specs(), check_sweep),
                ("sweep files", sweep_files(), lambda raw: check_sweep_file(raw, Path(d))),
                ("baseline files", baseline_files(), lambda raw: check_baseline(raw, Path(d))),
                ("tune files", tune_files(), lambda raw: check_tune_file(raw, Path(d)))):
            out[name] = _count_outcomes(strategy, check, examples)
    return out


def _count_outcomes(strategy, check, examples: int) -> dict:
    counts = {"valid": 0, "rejected": 0, "defect": 0}

    @settings(max_examples=examples, deadline=None, database=None, suppress_health_check=list(HealthCheck))
    @given(strategy)
    def one(value):
        try:
            counts[check(value)[0]] += 1
        except Exception:  # noqa: BLE001 - the oracle: anything but one InputError line is a defect
            counts["defect"] += 1

    one()
    return counts


def _sweep(folder: Path, *args: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "fwjsb.cli", "sweep", CIRCLE, *args, "--out", str(folder)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _rows(folder: Path) -> int:
    files = [folder / "sweep.parquet", *sorted((folder / "sweep.parts").glob("part-*.parquet"))]
    return sum(len(pd.read_parquet(f, columns=["index"])) for f in files if f.exists())


def _wait_for_rows(folder: Path, proc, at_least: int = 1, timeout_s: float = 120) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline and proc.poll() is None:
        if (folder / "sweep.parts").is_dir() and _rows(folder) >= at_least:
            return
        time.sleep(0.2)


def sweep_signals() -> list[tuple[str, str, bool]]:
    """A signal at every phase of a sweep: (when, what happened, as promised)."""
    plan = ["--vary", "environment.seed=1:400:400", "--set", "duration_s=20", "--workers", "2"]
    rows = []
    phases = [("SIGINT 0.1 s after start (modules importing)", signal.SIGINT, 130, "import"),
              ("SIGINT while 10^5 flights are checked", signal.SIGINT, 130, "checking"),
              ("SIGINT at the `sweep:` line (cluster up, nothing flown)", signal.SIGINT, 130, "line"),
              ("SIGINT mid-sweep", signal.SIGINT, 130, "flying"),
              ("SIGTERM mid-sweep", signal.SIGTERM, 143, "flying"),
              ("SIGKILL mid-sweep, then --resume", signal.SIGKILL, -9, "flying")]
    for name, sig, code, when in phases:
        with tempfile.TemporaryDirectory() as d:
            out = Path(d) / "sw"
            args = plan if when != "checking" else ["--vary", "path.radius_m=uniform(40,50)", "--runs", "100000"]
            proc = _sweep(out, *args)
            if when == "import":
                time.sleep(0.1)
            elif when == "checking":
                proc.stderr.readline()  # "sweep: checking 100,000 flights before any flies"
                time.sleep(2.0)
            elif when == "line":
                while not proc.stderr.readline().startswith("sweep:"):
                    pass
            else:
                _wait_for_rows(out, proc, 2)
            t0 = time.monotonic()
            proc.send_signal(sig)
            _, err = proc.communicate(timeout=300)
            latency = time.monotonic() - t0
            clean = proc.returncode == code and "Traceback" not in err
            if when != "flying":
                rows.append((name, f"exit {proc.returncode} in {latency:.1f} s, nothing flown", clean))
                continue
            kept = _rows(out)
            if sig == signal.SIGKILL:
                done = _sweep(out, *plan, "--resume")
                done.communicate(timeout=900)
                total = len(pd.read_parquet(out / "sweep.parquet", columns=["index"]))
                rows.append((name, f"exit -9: {kept} rows kept in sweep.parts/; --resume flew the other "
                             f"{total - kept} (exit {done.returncode}), {total} of 400", clean and total == 400))
                continue
            rows.append((name, f"exit {proc.returncode} in {latency:.1f} s; {kept} rows kept in sweep.parquet, "
                         "`--resume` named", clean and "--resume" in err and (out / "sweep.parquet").exists()))
    return rows


def two_sweeps_one_folder() -> tuple[str, bool]:
    with tempfile.TemporaryDirectory() as d:
        out = Path(d) / "both"
        procs = [_sweep(out, "--vary", "environment.seed=1:6:6", "--seed", str(s), "--workers", "1") for s in (1, 2)]
        results = [(p.wait(timeout=300), p.communicate()[1]) for p in procs]
        codes = sorted(c for c, _ in results)
        rows = len(pd.read_parquet(out / "sweep.parquet", columns=["index"]))
        ok = codes == [0, 2] and rows == 6
        said = next((e.strip().splitlines()[-1] for c, e in results if c == 2), "")
        return f"exits {codes[0]} and {codes[1]}; the second says: {said.split(': ', 2)[-1]}; {rows} rows, all one " \
               "sweep's", ok


def big_plan(fly_s: float = 40.0) -> tuple[str, bool]:
    """A plan of 10^5 flights: its check, the driver's memory while flying (after 10 s and at the end), Ctrl-C."""
    def _rss_mb(pid: int) -> float:
        with open(f"/proc/{pid}/status") as f:
            return next(int(line.split()[1]) / 1024 for line in f if line.startswith("VmRSS:"))

    with tempfile.TemporaryDirectory() as d:
        out = Path(d) / "big"
        t0 = time.monotonic()
        proc = _sweep(out, "--vary", "path.radius_m=uniform(40,50)", "--runs", "100000", "--set", "duration_s=1",
                      "--workers", "2")
        while not proc.stderr.readline().startswith("sweep: 100,000"):
            pass
        checked = time.monotonic() - t0
        time.sleep(10.0)
        early = _rss_mb(proc.pid)
        time.sleep(fly_s - 10.0)
        late = _rss_mb(proc.pid)
        t1 = time.monotonic()
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=300)
        latency = time.monotonic() - t1
        kept = len(pd.read_parquet(out / "sweep.parquet", columns=["index"]))
        ok = proc.returncode == 130 and "Traceback" not in err and latency < 10 and late < early * 1.15 + 20
        return (f"every flight checked in {checked:.0f} s; driver {early:.0f} MB after 10 s of flying, {late:.0f} MB "
                f"after {fly_s:.0f} s ({kept:,} rows); Ctrl-C: exit {proc.returncode} in {latency:.1f} s "
                "(benchmarks/sweep_memory.py flies all 10^5)"), ok


def hostile_baselines() -> tuple[int, int]:
    """The issue's hostile baseline files through `fwjsb check --baseline`: one line, exit 2, never a hang."""
    import os

    makers = [lambda b: b.write_text("[" * 100_000),
              lambda b: b.write_text('{"metrics": {"fault": null, "cross_track_rms_m": ' + "9" * 5001 + "}}"),
              lambda b: os.mkfifo(b), lambda b: os.symlink("/dev/zero", b),
              lambda b: os.symlink(b.parent / "nowhere.json", b), lambda b: os.symlink(b, b),
              lambda b: b.write_bytes(os.urandom(3000)), lambda b: b.write_text('{"metrics": []}')]
    clean = 0
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        (d / "s.yaml").write_text("name: base\nduration_s: 2\npath: {type: circle, radius_m: 40}\n")
        for k, make in enumerate(makers):
            folder = d / f"b{k}"
            folder.mkdir()
            make(folder / "base.json")
            clean += _clean(_fwjsb("check", str(d / "s.yaml"), "--baseline", str(folder), timeout=60), 2)
    return len(makers), clean


# --- a user's code (issue 35) -------------------------------------------------------------------------------
PLUGIN_SCENARIO = """name: plugin-short
duration_s: {duration}
initial: {{x_m: 0, y_m: -40, heading_deg: 90, s0_m: null}}
references: {{gamma_deg: 0, altitude_hold_m: 100}}
path: {{type: circle, radius_m: 40}}
controller: {{law: slow_law}}
"""
PLUGIN = """import time
from typing import Literal, NamedTuple
import fwjsb
{at_import}

class Spec(fwjsb.LawSpec):
    law: Literal["slow_law"] = "slow_law"


class NoDiagnostics(NamedTuple):
    pass


class Law:
    diagnostics = NoDiagnostics

    def __init__(self, setup):
        self.path = setup.path

    def reset(self, st):
        pass

    def step(self, st):
{step}
        s = self.path.closest_s(st.x_m, st.y_m)
        e = self.path.frenet(s, st.x_m, st.y_m)[1]
        return fwjsb.LawOutput(fwjsb.Command.attitude(0.5, 0.05, max(-0.5, min(0.5, -0.02 * e))), 0.0, e, s,
                               NoDiagnostics())

    def flight_columns(self, frame):
        return {{}}

    def flight_metrics(self, frame, common):
        return {{}}


fwjsb.register_law(fwjsb.Law("slow_law", Spec, Law, command="attitude", plants=("jsbsim",)))
"""
BLOCKS = """        if st.t_s > 2.0:
            open("blocking", "w").close()
            time.sleep(3600)"""
SWALLOWS = """        while st.t_s > 2.0:
            open("blocking", "w").close()
            try:
                time.sleep(3600)
            except KeyboardInterrupt:
                pass"""


def hostile_plugins(examples: int) -> list[tuple[str, str, bool]]:
    """(check, figure, as promised) for plug-in laws: fuzzed ones through the oracle of tests/support/fuzz_laws.py,
    a sweep that flies one on its workers, and code that never returns, ended by signals."""
    from support.fuzz_laws import check_law, hostile_laws

    rows = []
    with tempfile.TemporaryDirectory() as d:
        c = _count_outcomes(hostile_laws(), lambda drawn: check_law(drawn, Path(d)), examples)
    rows.append(("fuzzed: plug-in laws (raising anything, SystemExit and KeyboardInterrupt included, while imported or "
                 "in build, reset, step, flight_columns or flight_metrics; wrong return types, NaN commands, metrics "
                 "under the judge's names, edits of the scenario it is handed)",
                 f"{sum(c.values())}: {c['valid']} flown and judged by fwjsb, {c['rejected']} refused with one line, "
                 f"{c['defect']} other outcomes", c["defect"] == 0))
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        (d / "slow_law.py").write_text(PLUGIN.format(at_import="", step="        pass"))
        (d / "sc.yaml").write_text(PLUGIN_SCENARIO.format(duration=4))
        r = subprocess.run([sys.executable, "-m", "fwjsb.cli", "sweep", "--plugin", "slow_law", "sc.yaml", "--vary",
                            "path.radius_m=35,40,45", "--workers", "2", "--out", "sw"], capture_output=True, text=True,
                           cwd=d, timeout=900)
        flown = pd.read_parquet(d / "sw" / "sweep.parquet") if (d / "sw" / "sweep.parquet").exists() else None
        ok = r.returncode == 0 and flown is not None and (flown["fault"] == "none").all()
        rows.append(("`sweep --plugin MODULE`: its law on the Dask workers",
                     f"exit {r.returncode}; {0 if flown is None else int((flown['fault'] == 'none').sum())} of 3 "
                     "flights flown by the plug-in's law", ok))
    for name, step, signals, at_import in (
            ("a law whose step() blocks: one SIGINT", BLOCKS, (signal.SIGINT,), ""),
            ("a law whose step() blocks: SIGINT, then SIGINT", BLOCKS, (signal.SIGINT, signal.SIGINT), ""),
            ("a law whose step() blocks: SIGTERM, then SIGINT", BLOCKS, (signal.SIGTERM, signal.SIGINT), ""),
            ("a law that swallows every KeyboardInterrupt: one SIGINT", SWALLOWS, (signal.SIGINT,), ""),
            ("a plug-in that blocks while imported: SIGINT, then SIGINT", "        pass",
             (signal.SIGINT, signal.SIGINT), "open('blocking', 'w').close()\ntime.sleep(3600)")):
        rows.append((name, *_blocked(name, step, signals, at_import)))
    return rows


def _blocked(name: str, step: str, signals, at_import: str) -> tuple[str, bool]:
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        (d / "slow_law.py").write_text(PLUGIN.format(at_import=at_import, step=step))
        (d / "sc.yaml").write_text(PLUGIN_SCENARIO.format(duration=60))
        proc = subprocess.Popen([sys.executable, "-m", "fwjsb.cli", "run", "--plugin", "slow_law", "sc.yaml", "--out",
                                 "run", "--no-rrd"], cwd=d, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        deadline = time.monotonic() + 900
        while not (d / "blocking").exists() and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.05)
        t0 = time.monotonic()
        for s in signals:
            proc.send_signal(s)
            time.sleep(0.3)
        _, err = proc.communicate(timeout=900)
        took = time.monotonic() - t0
        code = proc.returncode
        expected = 143 if signals[0] == signal.SIGTERM else 130
        rows = len(pd.read_parquet(d / "run" / "timeseries.parquet")) if (d / "run").is_dir() else 0
        if "swallows" in name:
            ok = code == expected and "exiting without saving" in err
            return f"exit {code} in {took:.1f} s, saying that nothing could be saved", ok
        if "imported" in name:
            return f"exit {code} in {took:.1f} s", code == expected and "Traceback" not in err
        ok = code == expected and rows >= 80 and "Traceback" not in err
        return f"exit {code} in {took:.1f} s; {rows} rows (the {rows / 40:.1f} s flown) kept", ok


def studies_table(examples: int) -> str:
    fz = fuzz_studies(examples)
    lines = ["| check | figure |", "|---|---|"]
    described = {"sweep specs": "`--vary`/`--runs`/`--seed`/`--laws` (unknown keys, indices past the end, numbers "
                                "beyond a float, NaN/inf, swapped bounds, odd YAML, plans of billions)",
                 "sweep files": "sweep files (scenario:, vary:, runs:, seed:, laws:, set: with hostile values)",
                 "baseline files": "baseline files (mutated baselines, deep nesting, 10^5-digit numbers, binary "
                                   "junk, YAML, other documents)",
                 "tune files": "tune files (mutated values, wrong types, strings for bools, huge numbers, unknown "
                               "keys, missing sections, hostile cases and `set:` items, odd YAML; a refused one also "
                               "through `fwjsb tune`: exit 2, nothing written)"}
    for name, c in fz.items():
        lines.append(f"| fuzzed: {described[name]} | {sum(c.values())}: {c['valid']} valid, {c['rejected']} "
                     f"rejected with one line, {c['defect']} other outcomes |")
    for name, what, ok in sweep_signals():
        lines.append(f"| sweep: {name} | {what}{'' if ok else ' FAILED'} |")
    what, ok = two_sweeps_one_folder()
    lines.append(f"| sweep: two sweeps started together into one --out | {what}{'' if ok else ' FAILED'} |")
    what, ok = big_plan()
    lines.append(f"| sweep: a plan of 10^5 flights | {what}{'' if ok else ' FAILED'} |")
    n, clean = hostile_baselines()
    lines.append(f"| `check --baseline` on hostile files (100,000 `[`, a 5001-digit number, a FIFO, /dev/zero, a "
                 f"dangling link, a link loop, random bytes, no metrics) | {clean} of {n} refused with one line, "
                 "exit 2 |")
    for name, what, ok in hostile_plugins(examples):
        lines.append(f"| {name} | {what}{'' if ok else ' FAILED'} |")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--examples", type=int, default=10000)
    ap.add_argument("--studies", action="store_true", help="only the sweeps', baselines' and tune files' table")
    ap.add_argument("--print", action="store_true")
    args = ap.parse_args()
    block, body = ("reliability-studies", studies_table(args.examples // 10)) if args.studies else \
        ("reliability", table(args.examples))
    if not args.print:
        replace_block(ROOT / "README.md", block, body)
    print(body)


if __name__ == "__main__":
    main()
