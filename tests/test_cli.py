"""The fwjsb command, by subprocess: exit codes, files written, one-line errors."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

ROOT = Path(__file__).resolve().parents[1]
SHORT_JSBSIM = """
name: short-circle
plant: jsbsim
duration_s: 6
initial: {x_m: 0, y_m: -40, heading_deg: 90, s0_m: null}
references: {gamma_deg: 0, altitude_hold_m: 100}
path: {type: circle, radius_m: 40}
controller: {mode: practical}
expect:
  after_s: 0
  max: {cross_track_max_m: 50}
"""


def fwjsb(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "fwjsb.cli", *args], capture_output=True, text=True, cwd=cwd)


@pytest.fixture(scope="module")
def flown(tmp_path_factory):
    d = tmp_path_factory.mktemp("cli")
    (d / "s.yaml").write_text(SHORT_JSBSIM)
    r = fwjsb("run", str(d / "s.yaml"), "--out", str(d / "run"))
    return d, r


def test_run_exits_0_and_writes_the_four_files(flown):
    d, r = flown
    assert r.returncode == 0, r.stderr
    out = d / "run"
    assert sorted(p.name for p in out.iterdir()) == ["flight.rrd", "metrics.json", "scenario.yaml",
                                                     "timeseries.parquet"]
    assert not (d / "run.incomplete").exists()
    df = pd.read_parquet(out / "timeseries.parquet")
    assert df.columns[0] == "t_s" and {"x_m", "cross_track_m"} <= set(df.columns)
    assert len(df) == 6 * 40  # recorded at the 40 Hz guidance rate
    metrics = json.loads((out / "metrics.json").read_text())
    for key in ("cross_track_rms_m", "cross_track_max_m", "along_track_rms_m", "airspeed_rms_mps", "gamma_rms_rad",
                "altitude_change_m", "settling_time_s", "bank_saturation_fraction", "throttle_saturation_fraction",
                "omega_total_variation", "steps", "sim_time_s", "wall_time_s", "fault", "after_s"):
        assert key in metrics, key
    assert metrics["fault"] is None and metrics["steps"] == 240
    assert "short-circle (jsbsim, flores, practical mode): completed" in r.stdout


def test_run_never_overwrites_a_run_directory(flown):
    d, _ = flown
    r = fwjsb("run", str(d / "s.yaml"), "--out", str(d / "run"))
    assert r.returncode == 2 and "never overwrites" in r.stderr and "Traceback" not in r.stderr


def test_rrd_airspeed_equals_the_parquet_column(flown):
    from rerun.chunk import RrdReader

    d, _ = flown
    df = pd.read_parquet(d / "run" / "timeseries.parquet")
    store = RrdReader(str(d / "run" / "flight.rrd")).stream().collect()
    times, values = [], []
    for chunk in store.stream():
        if chunk.entity_path != "/telemetry/airspeed" or chunk.is_static:
            continue
        batch = chunk.to_record_batch()
        names = batch.schema.names
        tcol = next(n for n in names if "sim_time" in n)
        scol = next(n for n in names if "Scalars:scalars" in n or n.endswith("scalars"))
        times.extend(batch.column(tcol).to_pylist())
        values.extend(v[0] for v in batch.column(scol).to_pylist())
    assert len(values) == len(df)
    order = np.argsort([t.total_seconds() if hasattr(t, "total_seconds") else t for t in times])
    np.testing.assert_allclose(np.array(values)[order], df["airspeed_mps"].to_numpy(), rtol=1e-12)


def test_check_prints_the_table_and_exits_1_on_a_miss(flown):
    d, _ = flown
    r = fwjsb("check", str(d / "s.yaml"), "--set", "expect.max.cross_track_max_m=0.001")
    assert r.returncode == 1, r.stdout + r.stderr
    assert "MISS" in r.stdout and "cross_track_max_m" in r.stdout and "1 bound(s) missed" in r.stdout
    ok = fwjsb("check", str(d / "s.yaml"))
    assert ok.returncode == 0 and "all bounds met" in ok.stdout


def test_a_flight_fault_exits_3_and_still_writes_the_flight(tmp_path):
    (tmp_path / "dive.yaml").write_text(
        "name: dive\nduration_s: 30\ninitial: {altitude_m: 15, s0_m: null}\nreferences: {gamma_deg: -15}\n"
        "path: {type: line}\ncontroller: {mode: practical}\n")
    r = fwjsb("run", str(tmp_path / "dive.yaml"), "--out", str(tmp_path / "run"), "--no-rrd")
    assert r.returncode == 3, r.stdout + r.stderr
    metrics = json.loads((tmp_path / "run" / "metrics.json").read_text())
    assert metrics["fault"] == "ground_contact"
    assert len(pd.read_parquet(tmp_path / "run" / "timeseries.parquet")) > 0


def test_bad_input_is_exit_2_with_one_line(tmp_path):
    (tmp_path / "bad.yaml").write_text("name: x\npath: {type: circle, radius_m: -3}\n")
    r = fwjsb("run", str(tmp_path / "bad.yaml"))
    assert r.returncode == 2
    assert r.stderr.strip() == f"fwjsb: {tmp_path / 'bad.yaml'}: line 2: path.radius_m: must be >= 1, got -3"
    missing = fwjsb("run", str(tmp_path / "nope.yaml"))
    assert missing.returncode == 2 and "no such scenario file" in missing.stderr


@pytest.mark.parametrize("command", ["run", "check", "validate", "list", "view", "report"])
def test_every_command_has_help(command):
    r = fwjsb(command, "--help")
    assert r.returncode == 0 and "usage: fwjsb" in r.stdout


def test_list_shows_shipped_scenarios_and_aircraft():
    r = fwjsb("list")
    assert r.returncode == 0
    assert "paper-circle.yaml" in r.stdout and "paper-sec4-reduced.yaml" in r.stdout and "uav3kg" in r.stdout


def test_report_writes_the_papers_figures(flown, tmp_path):
    d, _ = flown
    r = fwjsb("report", str(d / "run"), "--out", str(tmp_path / "rep"))
    assert r.returncode == 0, r.stderr
    names = {p.name for p in (tmp_path / "rep").iterdir()}
    assert {"airspeed.png", "thrust.png", "angles.png", "tau.png", "omega.png", "path.png"} <= names


def test_compare_off_a_terminal_names_each_flight_by_scenario_and_law_in_its_progress_lines(tmp_path, monkeypatch,
                                                                                            capsys):
    """Progress lines (fwjsb/cli/progress.py: every LINE_EVERY_S off a terminal, here every update) name the flight
    and the law, and the command's own task counts the flights."""
    from fwjsb.cli import main as cli
    from fwjsb.cli import progress
    from fwjsb.core.resources import SCENARIO_DIR

    monkeypatch.setattr(progress, "LINE_EVERY_S", 0.0)
    scenario = str(SCENARIO_DIR / "circle-r40-calm.yaml")
    code = cli.main(["compare", scenario, "--laws", "flores,l1_tecs", "--set", "duration_s=2", "--out",
                     str(tmp_path / "cmp"), "--no-rrd"])
    err = capsys.readouterr().err
    assert code == 0, err
    assert "circle-r40-calm / l1_tecs: 2/2 s flown (100 %)" in err and "compare: 2/2 flights (100 %)" in err



@pytest.mark.parametrize(("scenario", "sets", "flown", "how"), [
    ("fwjsb/scenarios/waypoints.yaml", ["duration_s=20", "path.points_m=[[0, 0], [100, 0]]"], "9/20 s flown (47 %)",
     "path complete"),
    ("tests/fault_scenarios/ground.yaml", [], "/30 s flown", "fault ground_contact"),
])
def test_a_flight_that_ends_early_says_what_was_flown_and_why_in_its_last_progress_line(tmp_path, monkeypatch, capsys,
                                                                                          scenario, sets, flown, how):
    from fwjsb.cli import main as cli
    from fwjsb.cli import progress

    monkeypatch.setattr(progress, "LINE_EVERY_S", 0.0)
    cli.main(["run", str(ROOT / scenario), *(a for s in sets for a in ("--set", s)), "--out", str(tmp_path / "r"),
              "--no-rrd"])
    lines = [line for line in capsys.readouterr().err.splitlines() if " s flown (" in line]
    assert lines and flown in lines[-1] and lines[-1].endswith(how) and "left" not in lines[-1], lines[-3:]
    assert not any(line.split(": ")[1].startswith(("20/20", "30/30")) for line in lines), lines[-3:]

def test_live_progress_on_a_terminal_draws_rich_bars_and_leaves_no_line(monkeypatch):
    import io

    from fwjsb.cli.progress import Progress

    stream = io.StringIO()
    with Progress(stream, live=True) as bars:
        task = bars.add("a flight", 10.0, "s flown")
        for k in range(11):
            task.update(float(k))
    assert "a flight: " not in stream.getvalue()  # no plain lines: the bars are rich's, removed at the end
