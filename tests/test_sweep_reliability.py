"""Sweeps under hostile conditions (issue 22): a plan of a million flights, signals before the first flight, two sweeps
into one folder, a scheduler with no workers, one that is lost, one that speaks another protocol, and a full disk.
Each ends with its promised result: one line, the right exit code, what was flown kept, never a traceback or a hang."""

from __future__ import annotations

import errno
import io
import os
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pandas as pd
import pytest
from support.waiting import HANG_S, catches_stop_signals, finish, parts_written, wait_until

from fwjsb.core.errors import InputError
from fwjsb.core.resources import SCENARIO_DIR
from fwjsb.studies import sweep, sweep_cluster, sweep_plan, sweep_store

CIRCLE = str(SCENARIO_DIR / "circle-r40-calm.yaml")
SHORT = ["duration_s=3", "expect.after_s=1"]


def plan(*vary, runs=1, seed=0, sets=SHORT):
    return sweep_plan.plan_from_args(CIRCLE, list(vary), None, runs, seed, list(sets))


def _cli(*args, **kw):
    return subprocess.Popen([sys.executable, "-m", "fwjsb.cli", "sweep", CIRCLE, *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, **kw)


def test_a_plan_of_a_million_flights_is_built_flight_by_flight():
    """Counted, indexed and built one at a time: flight 999,999 costs what flight 0 does, nothing else is built."""
    big = plan("path.radius_m=uniform(40,50)", runs=1_000_000)
    specs = sweep.flights(big)
    assert len(specs) == 1_000_000
    last = specs[999_999]
    assert last.index == 999_999 and 40 <= last.scenario.path.radius_m <= 50
    small = sweep.flights(plan("path.radius_m=uniform(40,50)", runs=4))
    assert [f.values for f in small] == [specs[i].values for i in range(4)]  # a flight's draw: its place, not the plan
    with pytest.raises(InputError, match="1,000,002 flights; at most 1,000,000"):
        plan("path.radius_m=uniform(40,50)", "environment.seed=1,2", runs=500_001)


class CountingClient:
    """A Dask client that records how many flights were submitted and unfinished at each submission."""

    def __init__(self, client):
        self.client, self.outstanding, self.submitted = client, [], []

    def submit(self, *args, **kw):
        self.outstanding.append(sum(not f.done() for f in self.submitted))
        future = self.client.submit(*args, **kw)
        self.submitted.append(future)
        return future

    def __getattr__(self, name):
        return getattr(self.client, name)


def test_flights_are_submitted_in_windows_and_rows_written_as_they_come(tmp_path, monkeypatch):
    monkeypatch.setattr(sweep_store, "WRITE_EVERY_S", 0.0)  # a part per row
    monkeypatch.setattr(sweep, "window_for", lambda threads: 2)
    p = plan("path.radius_m=uniform(40,50)", runs=8)
    client = sweep_cluster.start_client(1, None, 8)
    try:
        counting = CountingClient(client)
        df = sweep.run_sweep(p, tmp_path / "w", client=counting)
    finally:
        sweep_cluster.close_client(client)
    assert sorted(df["index"]) == list(range(8)) and (df["fault"] == "none").all()
    assert max(counting.outstanding) <= 2  # never more than the window in flight
    assert not (tmp_path / "w" / "sweep.parts").exists()  # merged at the end
    assert list(df.columns[:2]) == ["index", "law"] and df["index"].is_monotonic_increasing


def test_a_sweep_killed_outright_keeps_its_parts_and_resume_merges_them(tmp_path):
    """SIGKILL: no merge ran. --resume counts the parts' rows as flown (and ignores a half-written part)."""
    out = tmp_path / "k"
    # 20 flights of 600 s: ~14 s on an idle machine (200 s flights, 0.24 s each, could end before the first part,
    # written after 5 s), so that the kill comes mid-sweep
    proc = _cli("--vary", "environment.seed=1:20:20", "--set", "duration_s=600", "--workers", "1", "--out", str(out))
    wait_until(lambda: parts_written(out), "the sweep's first part", proc=proc)
    proc.kill()
    proc.communicate()
    parts = list((out / "sweep.parts").glob("part-*.parquet"))
    assert parts and not (out / "sweep.parquet").exists()
    kept = pd.concat([pd.read_parquet(p) for p in parts])
    (out / "sweep.parts" / "part-999999.parquet.tmp").write_bytes(b"half a file")  # killed while writing a part
    done = _cli("--vary", "environment.seed=1:20:20", "--set", "duration_s=600", "--workers", "1", "--out", str(out),
                "--resume")
    _, err = finish(done, "the resumed sweep to fly the rest")
    assert done.returncode == 0, err
    final = pd.read_parquet(out / "sweep.parquet")
    assert sorted(final["index"]) == list(range(20)) and not (out / "sweep.parts").exists()
    again = final.set_index("index").loc[kept["index"], "worker_flights_before"]
    assert again.tolist() == kept["worker_flights_before"].tolist()  # the killed sweep's rows, not flown again


@pytest.mark.parametrize("when", ["after 1.5 s", "at the sweep: line"])
def test_a_signal_before_the_first_flight_ends_with_130_and_one_line(tmp_path, when):
    """The issue's two moments: while the cluster starts, and right after the command says it starts flying."""
    out = tmp_path / "s"
    proc = _cli("--vary", "environment.seed=1:20:20", "--workers", "2", "--out", str(out))
    if when == "after 1.5 s":
        wait_until(lambda: catches_stop_signals(proc.pid), "the sweep to install its signal handlers", proc=proc)
        time.sleep(1.5)
        head = ""
    else:
        head = proc.stderr.readline()
        assert head.startswith("sweep: 20 flights"), head
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=HANG_S)
    assert proc.returncode == 130, head + err
    assert "Traceback" not in err and "KeyError" not in err, err
    assert len(err.strip().splitlines()) <= 3, err  # the line it stopped at, and the progress it had


def test_run_sweep_stopped_at_once_writes_the_plan_and_no_rows(tmp_path):
    from fwjsb.studies import sweep_report

    p = plan("environment.seed=1,2")
    df = sweep.run_sweep(p, tmp_path / "x", workers=1, should_stop=lambda: True)
    assert len(df) == 0
    assert "No flight finished." in sweep_report.summary(df, p) and sweep_report.figures(df, p, tmp_path) == []


def test_a_folder_is_claimed_by_one_sweep_at_a_time(tmp_path):
    p = plan("environment.seed=1,2")
    folder = tmp_path / "one"
    claim = sweep_store.FolderClaim(folder)  # another sweep writing here
    try:
        with pytest.raises(InputError, match="is being written by another sweep"):
            sweep.run_sweep(p, folder, workers=1)
    finally:
        claim.release()
    sweep.run_sweep(p, folder, workers=1)
    with pytest.raises(InputError, match="holds a sweep already; --resume completes it"):
        sweep.run_sweep(plan("environment.seed=3,4"), folder, workers=1)


def test_two_sweeps_started_together_into_one_folder_one_is_refused(tmp_path):
    out = tmp_path / "both"
    procs = [_cli("--vary", "environment.seed=1:6:6", "--seed", str(seed), "--workers", "1", "--out", str(out))
             for seed in (1, 2)]
    results = [(proc.wait(timeout=HANG_S), proc.communicate()[1]) for proc in procs]
    codes = sorted(code for code, _ in results)
    assert codes == [0, 2], results
    refused = next(err for code, err in results if code == 2)
    assert "another sweep" in refused or "exists" in refused or "holds a sweep" in refused
    assert len(pd.read_parquet(out / "sweep.parquet")) == 6


def test_a_scheduler_with_no_workers_is_said_and_ctrl_c_ends_it(tmp_path, monkeypatch):
    from distributed import Client, LocalCluster

    monkeypatch.setattr(sweep, "NO_WORKERS_NOTICE_S", 0.5)
    notices, t0 = [], time.monotonic()
    with LocalCluster(n_workers=0, processes=False, dashboard_address=None) as cluster, Client(cluster) as client:
        df = sweep.run_sweep(plan("environment.seed=1,2"), tmp_path / "idle", client=client, notice=notices.append,
                             should_stop=lambda: time.monotonic() - t0 > 4.0)
    assert len(df) == 0 and len(notices) == 1 and "has no workers: waiting for one" in notices[0]


class FakeScheduler:
    """A TCP server on loopback that is not a Dask scheduler: it sends bytes, closes, or says nothing."""

    def __init__(self, mode: str):
        self.server = socket.create_server(("127.0.0.1", 0))
        self.address = f"tcp://127.0.0.1:{self.server.getsockname()[1]}"
        self.mode = mode
        threading.Thread(target=self._serve, daemon=True).start()

    def _serve(self):
        while True:
            try:
                conn, _ = self.server.accept()
            except OSError:
                return
            if self.mode == "junk":
                conn.sendall(os.urandom(4096))
            elif self.mode == "http":
                conn.sendall(b"HTTP/1.1 400 Bad Request\r\nContent-Length: 0\r\n\r\n")
            conn.close()

    def close(self):
        self.server.close()


@pytest.mark.parametrize("mode, expected", [
    ("junk", "something answered, but not as a Dask scheduler"),
    ("http", "something answered, but not as a Dask scheduler"),
    ("close", "it closed the connection without answering as a Dask scheduler"),
])
def test_a_scheduler_that_is_not_dask_is_named_as_such(mode, expected):
    fake = FakeScheduler(mode)
    try:
        with pytest.raises(InputError, match=expected) as e:
            sweep_cluster.start_client(None, fake.address)
        assert "MemoryError" not in str(e.value).split("(")[1][:12] or mode == "junk"
    finally:
        fake.close()


def test_nothing_listening_is_a_refused_connection():
    with socket.create_server(("127.0.0.1", 0)) as s:
        port = s.getsockname()[1]  # closed when the block ends: nothing listens there afterwards
    with pytest.raises(InputError, match="nothing listens there: connection refused"):
        sweep_cluster.start_client(None, f"tcp://127.0.0.1:{port}")


def test_a_lost_scheduler_is_one_line_and_keeps_the_rows(tmp_path):
    dask = shutil.which("dask") or str(Path(sys.executable).parent / "dask")
    with socket.create_server(("127.0.0.1", 0)) as s:
        port = s.getsockname()[1]
    address = f"tcp://127.0.0.1:{port}"
    scheduler = subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--dashboard-address",
                                  ":0"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    worker = None
    try:
        time.sleep(2.0)
        worker = subprocess.Popen([dask, "worker", address, "--nthreads", "1", "--no-dashboard"],
                                  stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
        out = tmp_path / "lost"
        # 200 flights of 60 s: ~30 s of work on an idle machine, so that the scheduler dies mid-sweep, after the first
        # part (written after 5 s)
        proc = _cli("--vary", "environment.seed=1:200:200", "--set", "duration_s=60", "--scheduler", address,
                    "--out", str(out))
        wait_until(lambda: parts_written(out), "the sweep's first part", proc=proc)
        os.killpg(scheduler.pid, signal.SIGKILL)
        _, err = finish(proc, "the sweep to end after its scheduler was killed")
    finally:
        for p in (scheduler, worker):
            if p is not None:
                try:
                    os.killpg(p.pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
                p.wait(timeout=HANG_S)
    assert proc.returncode == 3, err
    assert "Traceback" not in err and "CommClosedError" not in err, err
    assert "the scheduler was lost" in err and "--resume" in err
    assert len(pd.read_parquet(out / "sweep.parquet")) >= 1


def test_a_full_disk_mid_sweep_names_the_file_says_resume_and_leaves_no_temporary(tmp_path, monkeypatch):
    monkeypatch.setattr(sweep_store, "WRITE_EVERY_S", 0.0)  # a part per row
    real, calls = pd.DataFrame.to_parquet, {"n": 0}

    def fills_up(self, path, *args, **kw):
        calls["n"] += 1
        if calls["n"] > 2:  # the third part meets a full disk
            Path(path).write_bytes(b"partial")
            raise OSError(errno.ENOSPC, "No space left on device")
        return real(self, path, *args, **kw)

    monkeypatch.setattr(pd.DataFrame, "to_parquet", fills_up)
    p = plan("environment.seed=1:6:6")
    folder = tmp_path / "full"
    with pytest.raises(sweep_store.SweepWriteError) as e:
        sweep.run_sweep(p, folder, workers=1)
    message = str(e.value)
    assert "part-000002.parquet: could not be written (No space left on device)" in message
    assert "--resume" in message and "\n" not in message
    assert not list(folder.rglob("*.tmp"))
    assert len(pd.read_parquet(folder / "sweep.parquet")) == 2  # the two rows written before
    monkeypatch.setattr(pd.DataFrame, "to_parquet", real)
    done = sweep.run_sweep(p, folder, workers=1, resume=True)
    assert sorted(done["index"]) == list(range(6))


def test_progress_off_a_terminal_is_a_line_every_few_seconds_with_done_total_elapsed_and_time_left(monkeypatch):
    from fwjsb.cli import progress
    from fwjsb.cli.sweep import flights_progress

    clock = [1000.0]
    monkeypatch.setattr(progress.time, "monotonic", lambda: clock[0])
    stream = io.StringIO()  # not a terminal
    with progress.Progress(stream) as bars:
        show = flights_progress(bars)
        show(1, 1000, 0, 1.0)
        clock[0] += 2.0
        show(100, 1000, 0, 2.0)  # within the 5 s: nothing
        assert stream.getvalue() == ""
        clock[0] += 48.0
        show(250, 1000, 3, 50.0)
        show(1000, 1000, 3, 200.0)  # the end of a task that printed: a last line
    lines = stream.getvalue().splitlines()
    assert lines[0] == "sweep: 250/1,000 flights (25 %), 50s elapsed, ~2m30s left, 3 with a fault"
    assert lines[1].startswith("sweep: 1,000/1,000 flights (100 %)") and len(lines) == 2


def test_parts_with_different_columns_and_kinds_merge_into_one_table(tmp_path):
    """A lost flight has no metrics, a law its own columns, a varied key may be 1 in one part and 'a' in another:
    the merge takes the union of the columns, promotes mixed kinds (to text) and fills what is absent with null."""
    parts = tmp_path / sweep_store.PARTS
    parts.mkdir()
    pd.DataFrame([{"index": 0, "lost": False, "k": 1, "m": None}]).to_parquet(parts / "part-000000.parquet")
    pd.DataFrame([{"index": 1, "lost": False, "k": "a", "m": 2.5, "x": 1}]).to_parquet(parts / "part-000001.parquet")
    pd.DataFrame([{"index": 2, "lost": True, "k": 2.5}]).to_parquet(parts / "part-000002.parquet")
    sweep_store.merge(tmp_path)
    rows = sweep_store.read_rows(tmp_path)
    assert rows["k"].tolist() == ["1", "a", "2.5"] and rows["m"].tolist()[1] == 2.5 and rows["x"].isna().tolist() == [
        True, False, True]
    assert not parts.exists() and sweep_store.done_flights(tmp_path, 3).tolist() == [True, True, False]


def test_resume_on_a_damaged_results_file_is_one_line_naming_it_exit_2_and_keeps_every_file_as_it_was(tmp_path,
                                                                                                        capsys):
    """A truncated sweep.parquet (a copy cut short, a full disk outside fwjsb), then a part that is not parquet: the
    merge --resume starts with must not replace or remove anything it cannot read."""
    from fwjsb.cli import main as cli

    out = tmp_path / "t"
    args = ["sweep", CIRCLE, "--vary", "path.radius_m=35,45", *(a for s in SHORT for a in ("--set", s)), "--workers",
            "1", "--out", str(out)]
    assert cli.main(args) == 0, capsys.readouterr().err
    results = out / sweep_store.RESULTS
    whole = results.read_bytes()
    results.write_bytes(whole[: len(whole) // 2])
    part = out / sweep_store.PARTS / "part-000007.parquet"
    for damaged in (results, part):
        if damaged == part:
            results.write_bytes(whole)
            part.parent.mkdir()
            part.write_bytes(b"not a parquet file")
        before = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
        capsys.readouterr()
        assert cli.main([*args, "--resume"]) == 2
        err = capsys.readouterr().err.strip()
        assert err.splitlines()[-1].startswith(f"fwjsb: --resume: {damaged} is not readable"), err
        assert err.count("fwjsb: ") == 1 and "Traceback" not in err, err  # below the sweep's heading, one line
        assert {p: p.read_bytes() for p in out.rglob("*") if p.is_file()} == before  # nothing replaced or removed
