"""SIGINT, SIGTERM and kill -9 mid-flight: what was flown is kept and valid; nothing looks complete that is not."""

import json
import signal

import pandas as pd
import pytest
from support.waiting import HANG_S

from tools.reliability import start_long_flight


@pytest.mark.parametrize("signum, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_signal_mid_flight_writes_the_flown_part_and_exits_128_plus_signal(tmp_path, signum, code):
    from rerun.chunk import RrdReader

    proc, out = start_long_flight(tmp_path, settle_s=1.5)
    proc.send_signal(signum)
    _, stderr = proc.communicate(timeout=HANG_S)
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
    proc, out = start_long_flight(tmp_path, settle_s=1.5)
    proc.kill()
    proc.communicate(timeout=HANG_S)
    assert not out.exists(), "a killed run must not look complete"
    assert (tmp_path / "run.incomplete" / "scenario.yaml").is_file()
