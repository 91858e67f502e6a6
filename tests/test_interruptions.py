"""SIGINT, SIGTERM and kill -9 mid-flight: what was flown is kept and valid; nothing looks complete that is not."""

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

LONG = """
name: long
duration_s: 3000
initial: {x_m: 0, y_m: -40, heading_deg: 0, s0_m: null}
references: {gamma_deg: 0, altitude_hold_m: 100}
path: {type: circle, radius_m: 40}
controller: {mode: practical}
"""


def _start(tmp_path: Path) -> tuple[subprocess.Popen, Path]:
    (tmp_path / "long.yaml").write_text(LONG)
    out = tmp_path / "run"
    proc = subprocess.Popen([sys.executable, "-m", "fwjsb.cli", "run", str(tmp_path / "long.yaml"), "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 60
    while not (tmp_path / "run.incomplete").exists():  # flying once the directory is claimed
        assert time.time() < deadline and proc.poll() is None, proc.communicate()
        time.sleep(0.05)
    time.sleep(1.5)
    return proc, out


@pytest.mark.parametrize("signum, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_signal_mid_flight_writes_the_flown_part_and_exits_128_plus_signal(tmp_path, signum, code):
    from rerun.chunk import RrdReader

    proc, out = _start(tmp_path)
    proc.send_signal(signum)
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == code, stderr
    assert "Traceback" not in stderr
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["status"] == "interrupted"
    df = pd.read_parquet(out / "timeseries.parquet")
    assert 0 < len(df) < 3000 * 120, len(df)
    assert df.t_s.is_monotonic_increasing
    chunks = list(RrdReader(str(out / "flight.rrd")).stream().collect().stream())
    assert any(c.entity_path == "/telemetry/airspeed" for c in chunks)


def test_kill_9_leaves_a_directory_marked_incomplete(tmp_path):
    proc, out = _start(tmp_path)
    proc.kill()
    proc.communicate(timeout=60)
    assert not out.exists(), "a killed run must not look complete"
    assert (tmp_path / "run.incomplete" / "scenario.yaml").is_file()
