"""Flights streamed to a Rerun viewer while they fly (fwjsb/outputs/viewer/live.py): what arrives is what flight.rrd
holds, a viewer that goes away costs nothing but its view, and every streamed command sends what it promises.

The viewer here is Rerun's own gRPC server started by the test (`rerun --save FILE --port P`: it takes what an SDK
streams and writes it to FILE), so the test reads exactly what a viewer would have been sent.
"""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from support.waiting import HANG_S, finish, wait_until

from fwjsb.core.paths import TrackErrors, track_errors

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ROOT / "fwjsb" / "scenarios"
FWJSB = [sys.executable, "-m", "fwjsb.cli"]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Server:
    """Rerun's gRPC server writing what it receives to `path`."""

    def __init__(self, path: Path):
        self.path, self.port = path, _free_port()
        env = {**os.environ, "RUST_LOG": "off"}
        self.process = subprocess.Popen([sys.executable, "-m", "rerun", "--save", str(path), "--port", str(self.port)],
                                        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env,
                                        start_new_session=True)
        wait_until(self._listening, "the Rerun server to listen", proc=self.process)

    def _listening(self) -> bool:
        try:
            with socket.create_connection(("127.0.0.1", self.port), timeout=0.5):
                return True
        except OSError:
            return False

    def stop(self, sig=signal.SIGINT) -> None:
        """Stop the server (SIGINT: it writes what it has received and ends). On a loaded machine it was seen, in
        two clean CI runs of three, to outlive SIGINT by more than 20 s: then SIGTERM, then SIGKILL. What it wrote is
        judged by the test either way."""
        time.sleep(0.5)  # what the SDK flushed on disconnect is written by now
        for signal_now, wait_s in ((sig, 20), (signal.SIGTERM, 10), (signal.SIGKILL, 10)):
            try:
                os.killpg(self.process.pid, signal_now)
            except ProcessLookupError:
                return
            try:
                self.process.wait(timeout=wait_s)
                return
            except subprocess.TimeoutExpired:
                continue
        raise RuntimeError("the Rerun server outlived SIGKILL")


@pytest.fixture
def server(tmp_path):
    s = Server(tmp_path / "received.rrd")
    yield s
    if s.process.poll() is None:
        s.stop(signal.SIGKILL)


def fwjsb(*args, timeout=HANG_S):
    return subprocess.run([*FWJSB, *args], capture_output=True, text=True, timeout=timeout, cwd=ROOT)


def content(path: Path) -> dict:
    """entity -> component -> its rows, (time, value) sorted by time; a static component its last value logged."""
    import warnings

    from rerun.chunk import RrdReader

    found: dict = {}
    with warnings.catch_warnings():  # the server's file has no footer when it is stopped: read it whole
        warnings.simplefilter("ignore")
        chunks = list(RrdReader(str(path)).stream().collect().stream())
    for ch in chunks:
        if ch.entity_path.startswith("/__"):
            continue
        batch = ch.to_record_batch()
        names = batch.schema.names
        tcol = next((n for n in names if n.endswith("sim_time") or n.endswith("flight")), None)
        times = batch.column(tcol).to_pylist() if tcol else None
        for n in names:
            if ":" not in n or n.startswith("rerun."):
                continue
            values = [repr(v) for v in batch.column(n).to_pylist()]
            entry = found.setdefault(ch.entity_path, {})
            if ch.is_static:
                entry[n] = values[-1]
            else:
                entry.setdefault(n, []).extend(zip([str(t) for t in times], values, strict=True))
    return {e: {n: (sorted(v) if isinstance(v, list) else v) for n, v in comps.items()} for e, comps in found.items()}


def rows_of(c: dict, entity: str) -> int:
    return max((len(v) for v in c[entity].values() if isinstance(v, list)), default=0)


def test_a_streamed_flight_arrives_whole_and_is_what_flight_rrd_holds(server, tmp_path):
    r = fwjsb("run", str(SCENARIOS / "circle-r40-calm-px4-sih.yaml"), "--set", "duration_s=6", "--out",
              str(tmp_path / "run"), "--connect", str(server.port), "--speed", "max")
    assert r.returncode == 0, r.stdout + r.stderr
    server.stop()
    got, saved = content(server.path), content(tmp_path / "run" / "flight.rrd")
    frame = pd.read_parquet(tmp_path / "run" / "timeseries.parquet")
    assert len(frame) == 240
    # the entities: the airplane, its track, the desired path, a panel per quantity, the sensed flight's own
    for entity in ("/world/airplane", "/world/track", "/top/track", "/world/desired_path", "/telemetry/airspeed",
                   "/telemetry/altitude", "/telemetry/sideslip", "/telemetry/rates", "/telemetry/power",
                   "/telemetry/speeds", "/telemetry/wind", "/telemetry/particle_errors", "/telemetry/lyapunov",
                   "/telemetry/nav_position", "/legend"):
        assert entity in got, entity
    assert rows_of(got, "/telemetry/airspeed") == rows_of(got, "/world/track") == len(frame)
    assert "/telemetry/l1" not in got  # the autopilots' panels are not the paper's law's
    # the same content as the file, value for value (the cross-track and V computed piece by piece, live)
    assert got.keys() == saved.keys()
    for entity in got:
        assert got[entity] == saved[entity], entity
    assert "completed" in got["/legend"]["TextDocument:text"]


def test_a_viewer_killed_mid_flight_leaves_the_flight_and_its_files_whole(server, tmp_path):
    proc = subprocess.Popen([*FWJSB, "run", str(SCENARIOS / "paper-circle.yaml"), "--set", "duration_s=40", "--out",
                             str(tmp_path / "run"), "--connect", str(server.port), "--speed", "10"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT)
    # the flight is under way (its folder claimed after the viewer answered): 4 s of wall time at 10x from there
    wait_until(lambda: (tmp_path / "run.incomplete").exists(), "the flight to start", proc=proc)
    assert proc.poll() is None, "the flight ended before the viewer was killed"
    server.stop(signal.SIGKILL)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 0, out + err
    assert "went away at t = " in err and "the flights go on" in err and "Traceback" not in err
    frame = pd.read_parquet(tmp_path / "run" / "timeseries.parquet")
    metrics = json.loads((tmp_path / "run" / "metrics.json").read_text())
    assert len(frame) == 1600 and metrics["status"] == "completed" and metrics["sim_time_s"] == 40
    assert rows_of(content(tmp_path / "run" / "flight.rrd"), "/telemetry/airspeed") == 1600
    # paced at 10x real time until the end, viewer or not
    assert metrics["loop_wall_time_s"] >= 0.95 * 40 / 10


def test_compare_streams_every_law_into_one_recording_with_its_own_panels(server, tmp_path):
    r = fwjsb("compare", str(SCENARIOS / "circle-r40-calm.yaml"), "--set", "duration_s=4", "--laws",
              "flores,npfg_tecs", "--out", str(tmp_path / "cmp"), "--connect", str(server.port), "--speed", "max")
    assert r.returncode == 0, r.stdout + r.stderr
    server.stop()
    got = content(server.path)
    sc = "/circle-r40-calm"
    assert rows_of(got, f"{sc}/flores/telemetry/airspeed") == rows_of(got, f"{sc}/npfg_tecs/telemetry/airspeed") == 160
    assert f"{sc}/flores/telemetry/lyapunov" in got and f"{sc}/npfg_tecs/telemetry/lyapunov" not in got
    assert f"{sc}/npfg_tecs/telemetry/npfg" in got and f"{sc}/flores/telemetry/npfg" not in got
    names = got[f"{sc}/npfg_tecs/telemetry/airspeed"]["SeriesLines:names"]
    assert "npfg_tecs: v" in names  # each series named by its law
    assert got[f"{sc}/world/desired_path"] and "flores" in got[f"{sc}/legend"]["TextDocument:text"]
    assert got == {k: v for k, v in content(tmp_path / "cmp" / "comparison.rrd").items() if k in got}


def test_a_sweep_streams_each_finished_flight(server, tmp_path):
    r = fwjsb("sweep", str(SCENARIOS / "circle-r40-calm.yaml"), "--set", "duration_s=40", "--vary",
              "environment.wind_ned_mps.1=0:3:3", "--out", str(tmp_path / "sw"), "--workers", "1",
              "--connect", str(server.port))
    assert r.returncode == 0, r.stdout + r.stderr
    server.stop()
    got = content(server.path)
    tracks = [e for e in got if e.startswith("/world/flights/")]
    assert len(tracks) == 3
    rows = pd.read_parquet(tmp_path / "sw" / "sweep.parquet")
    assert "_track" not in rows.columns  # the tracks travel to the viewer, not to the table
    streamed = sum(rows_of(got, e) for e in got if e.startswith("/metrics/cross_track_rms_m/"))
    assert streamed == 3
    saved = content(tmp_path / "sw" / "sweep.rrd")  # written when the sweep ends: what `fwjsb view DIR` opens
    assert sum(rows_of(saved, e) for e in saved if e.startswith("/metrics/cross_track_rms_m/")) == 3
    for kind in ("passed", "missed", "fault"):  # the same outcome of each flight, streamed and saved
        entity = f"/metrics/cross_track_rms_m/{kind}"
        assert got.get(entity, {}).get("Scalars:scalars") == saved.get(entity, {}).get("Scalars:scalars")


def test_a_viewer_stopped_mid_flight_costs_a_bounded_wait_and_one_line(server, tmp_path):
    proc = subprocess.Popen([*FWJSB, "run", str(SCENARIOS / "paper-circle.yaml"), "--set", "duration_s=16", "--out",
                             str(tmp_path / "run"), "--connect", str(server.port), "--speed", "4"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT)
    wait_until(lambda: (tmp_path / "run.incomplete").exists(), "the flight to start", proc=proc)
    os.killpg(server.process.pid, signal.SIGSTOP)  # there, but taking nothing
    try:
        t0 = time.monotonic()
        out, err = finish(proc, "the flight to end with its viewer stopped")
        waited = time.monotonic() - t0
    finally:
        os.killpg(server.process.pid, signal.SIGCONT)
    assert proc.returncode == 0, out + err
    assert "has taken nothing for 5 s" in err or "did not take the end" in err, err
    # the flight's 4 s of wall time, then at most the final flush and the close (live.FINAL_FLUSH_S,
    # DISCONNECT_WAIT_S): 12 s idle, not Rerun's own wait, which had no end; 120 s leaves a loaded machine its slowness
    assert waited < 120.0, f"waited {waited:.0f} s for a flight whose viewer stopped"
    assert len(pd.read_parquet(tmp_path / "run" / "timeseries.parquet")) == 640


class _Listener:
    """A TCP listener that accepts and then says nothing (or answers `reply`, `delay_s` after the connection): not a
    Rerun viewer, or (a SETTINGS frame) a busy one."""

    def __init__(self, reply: bytes = b"", delay_s: float = 0.0):
        import threading

        self.sock = socket.socket()
        self.sock.bind(("127.0.0.1", 0))
        self.sock.listen(8)
        self.port, self.reply, self.delay_s, self.conns = self.sock.getsockname()[1], reply, delay_s, []
        threading.Thread(target=self._serve, daemon=True).start()

    def _serve(self):
        while True:
            try:
                conn, _ = self.sock.accept()
            except OSError:
                return
            self.conns.append(conn)
            if self.reply:
                time.sleep(self.delay_s)
                conn.sendall(self.reply)


def test_an_address_that_speaks_another_protocol_is_refused_before_flying(tmp_path):
    listener = _Listener(b"HTTP/1.0 400 Bad request\r\n\r\n")
    r = fwjsb("run", str(SCENARIOS / "paper-circle.yaml"), "--set", "duration_s=1", "--out", str(tmp_path / "r"),
              "--connect", str(listener.port), timeout=60)
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert "but not as a Rerun viewer (no gRPC there)" in r.stderr and not (tmp_path / "r").exists()


def test_a_listener_that_accepts_and_says_nothing_is_refused_once_the_probe_has_waited_its_bound(tmp_path, monkeypatch,
                                                                                                  capsys):
    from fwjsb.cli import main as cli
    from fwjsb.outputs.viewer import live

    monkeypatch.setattr(live, "PROBE_S", 1.0)  # the bound (30 s), shortened: the wait is the thing tested
    listener = _Listener()
    code = cli.main(["run", str(SCENARIOS / "paper-circle.yaml"), "--set", "duration_s=1", "--out",
                     str(tmp_path / "r"), "--connect", str(listener.port)])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1 and not (tmp_path / "r").exists(), err
    assert "accepted the connection but did not answer as a Rerun viewer (an HTTP/2 SETTINGS frame) within 1 s" in err


def test_a_slow_but_healthy_viewer_is_waited_for_and_nothing_listening_is_refused_at_once():
    from fwjsb.core.errors import InputError
    from fwjsb.outputs.viewer import live

    busy = _Listener(live.HTTP2_PREFACE[-9:], delay_s=4.0)  # a SETTINGS frame, later than a 3 s probe waited
    assert live.LiveTarget.parse(str(busy.port)).url == f"rerun+http://127.0.0.1:{busy.port}/proxy"
    nothing = _free_port()
    t0 = time.monotonic()
    with pytest.raises(InputError, match=f"--connect: no viewer answers at 127.0.0.1:{nothing} \\(Connection refused"):
        live.LiveTarget.parse(str(nothing))
    assert time.monotonic() - t0 < 5.0  # the system's refusal, not the probe's bound


@pytest.mark.parametrize(("args", "message"), [
    (["--connect", "1"], "--connect: no viewer answers at 127.0.0.1:1"),
    (["--connect", ""], "--connect: a viewer's address is PORT, HOST:PORT"),
    (["--connect", "0"], "--connect: '0': the port is not a number within 1-65535"),
    (["--connect", "a" * 70 + ".com:80"], "is not a host name"),
    (["--connect", "http://x/"], "is not a viewer address"),
    (["--speed", "10"], "--speed: paces a streamed flight"),
    (["--live", "--speed", "0"], "--speed: must be within 0.01-1000"),
    (["--live", "--spawn"], "--live: streams to a viewer already: leave out --spawn"),
    (["--connect", "localhost:99999"], "the port is not a number within 1-65535"),
])
def test_bad_live_options_are_one_line_and_exit_2(tmp_path, args, message):
    r = fwjsb("run", str(SCENARIOS / "paper-circle.yaml"), "--set", "duration_s=1", "--out", str(tmp_path / "r"),
              *args, timeout=60)
    assert r.returncode == 2 and message in r.stderr, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and not (tmp_path / "r").exists()


@pytest.mark.parametrize("name", ["figure-eight", "waypoints", "line-offset-30m", "circle-r40-calm"])
def test_track_errors_piece_by_piece_are_those_of_one_call_bit_for_bit(name):
    import fwjsb as api

    sc = api.load(name, ["duration_s=60"])
    flight = api.run(sc)
    x, y = flight.frame["x_m"].to_numpy(), flight.frame["y_m"].to_numpy()
    whole = track_errors(flight.path, x, y)
    pieces = TrackErrors(flight.path)
    cuts = np.unique(np.random.default_rng(1).integers(0, len(x), 12).tolist() + [0, len(x)])
    got = [pieces(x[a:b], y[a:b]) for a, b in zip(cuts[:-1], cuts[1:], strict=True)]
    assert np.array_equal(np.concatenate([g[0] for g in got]), whole[0])
    assert np.array_equal(np.concatenate([g[1] for g in got]), whole[1])


def test_a_script_streams_with_run_live_and_a_stepped_loop_the_same_way(server, tmp_path):
    import fwjsb as api
    from fwjsb.outputs.viewer.live import LiveFlight, LiveTarget

    sc = api.load("line-offset-30m", ["duration_s=3"])
    flight = api.run(sc, live=str(server.port), speed=None)
    server.stop()
    assert rows_of(content(server.path), "/telemetry/airspeed") == len(flight.frame) == 120
    other = Server(tmp_path / "stepped.rrd")  # one recording per server file: its reader keeps one
    try:
        loop = api.FlightLoop(api.load("circle-r40-calm", ["duration_s=2"]))
        live = LiveFlight(LiveTarget.parse(str(other.port)), loop.scenario)
        loop.reset()
        while not loop.done:
            loop.step()
            live(loop)
        live.finish(loop.finish())
        other.stop()
        assert rows_of(content(other.path), "/telemetry/airspeed") == 80
    finally:
        if other.process.poll() is None:
            other.stop(signal.SIGKILL)
    with pytest.raises(api.InputError, match="live: no viewer answers"):
        api.run(sc, live=1)
    with pytest.raises(api.InputError, match="live: a viewer's address is PORT"):
        api.run(sc, live=[9876])
    for bad in (0, -1, float("nan"), "10", 1e-6):
        with pytest.raises(api.InputError, match="speed: must be None"):
            api.run(sc, live="1", speed=bad)


def test_comparison_rrd_from_flights_on_disk_holds_what_it_holds_from_flights_in_memory(tmp_path):
    """Issue 27: compare logs each flight read back from its parquet a piece at a time; the recording is the one the
    flights held in memory give, entity for entity and value for value (4,800 rows: two pieces a flight)."""
    from fwjsb.core.resources import SCENARIO_DIR
    from fwjsb.outputs.viewer.files import write_comparison_rrd
    from fwjsb.studies import compare as study

    files = [SCENARIO_DIR / "circle-r40-calm.yaml"]
    held = study.fly_all(files, ["flores", "l1_tecs"], ["duration_s=120"])
    write_comparison_rrd(tmp_path / "held.rrd", [(law, flight) for _, law, flight in held])
    writer = study.ComparisonWriter(tmp_path / "stored")
    for path, law, flight in held:
        writer.add(path, law, flight)
    writer.finish(rrd=True)
    assert content(tmp_path / "stored" / "comparison.rrd") == content(tmp_path / "held.rrd")
