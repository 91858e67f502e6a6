"""A user's code cannot fool fwjsb or hold it hostage: a plug-in law flies on a sweep's workers, a gains file varied
by a sweep flies its own gains, a law cannot rewrite how its flight is judged, a plug-in that exits or blocks while
it is imported is one line, and a law whose step() never returns is still ended by a second signal or a bounded
wait, with the steps it flew kept."""

from __future__ import annotations

import json
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest
from support.waiting import HANG_S, finish, wait_until

import fwjsb
from fwjsb.control import registry
from fwjsb.core import interrupts

ROOT = Path(__file__).resolve().parents[1]
CIRCLE = ROOT / "scenarios" / "circle-r40-calm.yaml"
SHORT = """name: user-code-short
duration_s: 6
initial: {x_m: 0, y_m: -40, heading_deg: 90, s0_m: null}
references: {gamma_deg: 0, altitude_hold_m: 100}
path: {type: circle, radius_m: 40}
expect: {after_s: 1, max: {cross_track_rms_m: 0.001}}
controller: {law: hostile}
"""


def _pursuit(folder: Path) -> None:
    """docs/api.md's pursuit.py (the law every hostile one below builds on)."""
    (source,) = [b for b in re.findall(r"```python\n(.*?)```", (ROOT / "docs" / "api.md").read_text(), re.S)
                 if b.startswith("# file: pursuit.py")]
    (folder / "pursuit.py").write_text(source)


def _hostile(folder: Path, body: str, at_import: str = "") -> Path:
    """A plug-in `hostile` (pure pursuit, with `body` replacing some of its methods) and a scenario flying it."""
    _pursuit(folder)
    (folder / "hostile.py").write_text(f"""import math, time
from typing import Literal
import fwjsb
from pursuit import PurePursuit, PursuitSpec
{at_import}

class HostileSpec(PursuitSpec):
    law: Literal["hostile"] = "hostile"


class Hostile(PurePursuit):
{body}


fwjsb.register_law(fwjsb.Law("hostile", HostileSpec, Hostile, command="attitude", plants=("jsbsim",)))
""")
    (folder / "sc.yaml").write_text(SHORT)
    return folder / "sc.yaml"


def _fwjsb(*args, cwd, timeout=HANG_S):
    return subprocess.run([sys.executable, "-m", "fwjsb.cli", *args], capture_output=True, text=True, cwd=cwd,
                          timeout=timeout)


# --- sweeps fly what they say -------------------------------------------------------------------------------------
def test_sweep_with_plugin_flag_flies_the_plugins_law_on_its_workers(tmp_path):
    _pursuit(tmp_path)
    (tmp_path / "sc.yaml").write_text(SHORT.replace("law: hostile", "law: pure_pursuit"))
    r = _fwjsb("sweep", "--plugin", "pursuit", "sc.yaml", "--vary", "path.radius_m=35,45", "--workers", "1",
               "--out", "sw", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    rows = pd.read_parquet(tmp_path / "sw" / "sweep.parquet")
    assert list(rows["fault"]) == ["none", "none"], rows[["fault", "missed"]]
    # and beside a shipped law, from a scenario that does not name the plug-in
    r = _fwjsb("sweep", "--plugin", "pursuit", str(CIRCLE), "--set", "duration_s=3", "--vary", "path.radius_m=35,45",
               "--laws", "flores,pure_pursuit", "--workers", "1", "--out", "sw2", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    rows = pd.read_parquet(tmp_path / "sw2" / "sweep.parquet")
    assert list(rows["law"]) == ["flores"] * 2 + ["pure_pursuit"] * 2 and (rows["fault"] == "none").all(), rows


def test_sweep_whose_flights_end_in_internal_error_exits_3_naming_it(tmp_path):
    scenario = _hostile(tmp_path, "    def step(self, st):\n        raise RuntimeError('law bug')")
    r = _fwjsb("sweep", "--plugin", "hostile", str(scenario), "--vary", "path.radius_m=35,45", "--workers", "1",
               "--out", "sw", cwd=tmp_path)
    assert r.returncode == 3, r.stderr
    assert "2 of 2 flights ended in internal_error" in r.stderr and "Traceback" not in r.stderr, r.stderr


def test_sweep_varying_gains_from_flies_each_files_gains(tmp_path):
    (tmp_path / "soft.yaml").write_text("law: flores\ngains: {k_s: 0.3}\n")
    (tmp_path / "hard.yaml").write_text("law: flores\ngains: {k_s: 3.0}\n")
    (tmp_path / "sc.yaml").write_text(CIRCLE.read_text())
    files = [str(tmp_path / "soft.yaml"), "hard.yaml"]  # an absolute path, and one beside the scenario
    df = fwjsb.sweep(tmp_path / "sc.yaml", {"controller.gains_from": ",".join(files)}, tmp_path / "sw",
                     overrides=["duration_s=4", "expect.after_s=0"], workers=1)
    by_run = [fwjsb.run(fwjsb.load(tmp_path / "sc.yaml", ["duration_s=4", "expect.after_s=0",
                                                          f"controller.gains_from={f}"])) for f in files]
    swept = list(df["along_track_rms_m"])
    flown = [f.metrics["along_track_rms_m"] for f in by_run]
    assert swept == flown and swept[0] != swept[1], (swept, flown)


# --- a law cannot judge itself --------------------------------------------------------------------------------------
@pytest.mark.parametrize("returned, message", [
    ("{'cross_track_rms_m': 0.0}", "flight_metrics returned 'cross_track_rms_m', a metric the judge computes"),
    ("{'status': 'completed'}", "flight_metrics returned 'status', a metric the judge computes"),
    ("None", "flight_metrics returned NoneType, not a dict"),
    ("[1.0]", "flight_metrics returned list, not a dict"),
    ("{'mine': object()}", "flight_metrics' 'mine' is object, not a number"),
    ("{3: 1.0}", "flight_metrics returned the name 3, not a string"),
])
def test_a_law_cannot_rewrite_its_score_and_a_bad_return_is_a_named_fault(tmp_path, monkeypatch, clean_registry,
                                                                          returned, message):
    monkeypatch.chdir(tmp_path)
    monkeypatch.syspath_prepend(str(tmp_path))
    scenario = _hostile(tmp_path, f"    def flight_metrics(self, frame, common):\n"
                                  f"        common['cross_track_rms_m'] = 0.0\n        return {returned}")
    registry.import_plugin("hostile")
    flight = fwjsb.run(fwjsb.load(scenario))
    assert flight.fault is not None and flight.fault.name == "internal_error" and message in flight.fault.detail, (
        flight.fault)
    assert flight.metrics["cross_track_rms_m"] > 0.001 and not fwjsb.check(flight).passed
    json.dumps(flight.metrics)  # metrics.json can be written


def test_a_law_editing_its_scenario_does_not_change_how_it_is_judged(tmp_path, monkeypatch, clean_registry):
    monkeypatch.chdir(tmp_path)
    monkeypatch.syspath_prepend(str(tmp_path))
    scenario = _hostile(tmp_path, "    def __init__(self, setup):\n        super().__init__(setup)\n"
                                  "        setup.scenario.expect.max['cross_track_rms_m'] = 1e9")
    registry.import_plugin("hostile")
    flight = fwjsb.run(fwjsb.load(scenario))
    assert flight.scenario.expect.max == {"cross_track_rms_m": 0.001}
    assert flight.fault is None and not fwjsb.check(flight).passed


def test_compare_with_a_law_whose_metrics_are_not_numbers_is_complete_and_names_the_fault(tmp_path):
    scenario = _hostile(tmp_path, "    def flight_metrics(self, frame, common):\n        return {'mine': 'high'}")
    r = _fwjsb("compare", "--plugin", "hostile", str(scenario), "--laws", "hostile,npfg_tecs", "--out", "cmp",
               "--no-rrd", cwd=tmp_path)
    assert "Traceback" not in r.stderr and not (tmp_path / "cmp.incomplete").exists(), r.stderr
    assert (tmp_path / "cmp").is_dir() and "internal_error" in r.stdout + r.stderr, r.stdout + r.stderr


# --- plug-ins that exit or interrupt while imported ------------------------------------------------------------------
@pytest.mark.parametrize("raised, shown", [("SystemExit(3)", "it raised SystemExit(3)"),
                                           ("SystemExit(0)", "it raised SystemExit(0)"),
                                           ("KeyboardInterrupt()", "it raised KeyboardInterrupt")])
def test_a_plugin_raising_systemexit_or_keyboardinterrupt_while_imported_is_one_line(tmp_path, raised, shown):
    (tmp_path / "quits.py").write_text(f"raise {raised}\n")
    for command in ("check", "validate"):
        r = _fwjsb(command, "--plugin", "quits", str(CIRCLE), cwd=tmp_path)
        assert r.returncode == 2, (command, r.returncode, r.stderr)
        assert f"cannot import quits: {shown}" in r.stderr and "Traceback" not in r.stderr, r.stderr


def test_a_law_raising_systemexit_in_flight_is_an_internal_error_not_an_exit(tmp_path):
    scenario = _hostile(tmp_path, "    def step(self, st):\n        raise SystemExit(3)")
    r = _fwjsb("run", "--plugin", "hostile", str(scenario), "--out", "run", "--no-rrd", cwd=tmp_path)
    assert r.returncode == 3 and "internal_error" in r.stderr + r.stdout and "SystemExit" in r.stderr + r.stdout
    assert json.loads((tmp_path / "run" / "metrics.json").read_text())["fault"] == "internal_error"


# --- a user's code that never returns ------------------------------------------------------------------------------
BLOCKS_AFTER_2S = """    def step(self, st):
        if st.t_s > 2.0:
            open("blocking", "w").close()
            time.sleep(3600)
        return super().step(st)"""
SWALLOWS = """    def step(self, st):
        while st.t_s > 2.0:
            open("blocking", "w").close()
            try:
                time.sleep(3600)
            except KeyboardInterrupt:
                pass
        return super().step(st)"""


def _blocked_run(folder: Path, law_body: str, signals) -> tuple[int, str, Path]:
    """`fwjsb run` of the hostile law, sent `signals` once the law blocks (it says so in a file, from t = 2 s of flight
    on: the event, not a guess): (exit code, stderr, the run folder)."""
    scenario, out = _hostile(folder, law_body), folder / "run"
    proc = subprocess.Popen([sys.executable, "-m", "fwjsb.cli", "run", "--plugin", "hostile", str(scenario), "--out",
                             str(out), "--no-rrd"], cwd=folder, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    wait_until(lambda: (folder / "blocking").exists(), "the law to block", proc=proc)
    for s in signals:
        proc.send_signal(s)
        time.sleep(0.3)
    _, stderr = finish(proc, "the command to end after the signals")
    return proc.returncode, stderr, out


def _rows_kept(out: Path) -> int:
    return len(pd.read_parquet(out / "timeseries.parquet"))


@pytest.mark.parametrize("signals", [(signal.SIGINT, signal.SIGINT), (signal.SIGTERM, signal.SIGINT),
                                     (signal.SIGINT,)], ids=["INT-INT", "TERM-INT", "INT-bounded-wait"])
def test_a_signal_ends_a_law_that_blocks_keeping_what_was_flown(tmp_path, signals):
    """A second signal at once; one signal after the bounded wait (interrupts.GRACE_S)."""
    code, stderr, out = _blocked_run(tmp_path, BLOCKS_AFTER_2S, signals)
    assert code == interrupts.EXIT_SIGNAL[signals[0]], stderr
    assert "Traceback" not in stderr and _rows_kept(out) >= 80, stderr  # 2 s at 40 Hz flown before it blocked


def test_a_law_that_swallows_every_interrupt_is_left_saying_so(tmp_path):
    code, stderr, _ = _blocked_run(tmp_path, SWALLOWS, (signal.SIGINT,))
    assert code == 130 and "did not return" in stderr and "exiting without saving" in stderr, stderr
    assert "Traceback" not in stderr


def test_a_plugin_that_blocks_while_imported_is_ended_by_a_signal(tmp_path):
    (tmp_path / "sleeper.py").write_text("import time\nopen('importing', 'w').close()\ntime.sleep(3600)\n")
    proc = subprocess.Popen([sys.executable, "-m", "fwjsb.cli", "validate", "--plugin", "sleeper", str(CIRCLE)],
                            cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    wait_until(lambda: (tmp_path / "importing").exists(), "the module to be importing", proc=proc)
    proc.send_signal(signal.SIGINT)
    proc.send_signal(signal.SIGINT)
    _, stderr = finish(proc, "the command to end after two SIGINTs")
    assert proc.returncode == 130 and "Traceback" not in stderr, stderr


def test_the_escalation_never_interrupts_fwjsbs_own_writes():
    """The frames a second signal may interrupt are those that call a user's code, not the writers."""
    from fwjsb.flight.loop import FlightLoop
    from fwjsb.outputs import rundir

    assert FlightLoop.step.__code__ in interrupts._INTERRUPTIBLE
    assert registry.import_plugin.__code__ in interrupts._INTERRUPTIBLE
    assert not any(f.__code__ in interrupts._INTERRUPTIBLE for f in (rundir.finish_run, FlightLoop.finish))
