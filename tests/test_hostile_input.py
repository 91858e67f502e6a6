"""Hostile input and broken environments (issue 11): one located line and exit 2, a named fault and exit 3, or
130/143 on a signal; never a traceback, a hang, or a lost flight. One test (or a few) per class of input."""

from __future__ import annotations

import errno
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest
from support.waiting import HANG_S, catches_stop_signals, wait_until

from fwjsb.core import yamlio
from fwjsb.core.errors import InputError
from fwjsb.outputs import rundir as output
from fwjsb.scenario.loader import dump_scenario, load_scenario, parse_yaml_text, scenario_from_data
from fwjsb.scenario.schema import MAX_RECORDED_ROWS

OK = "name: x\npath: {type: circle, radius_m: 40}\n"
SHORT = ("name: short\nduration_s: 2\npath: {type: circle, radius_m: 40}\ncontroller: {mode: practical}\n"
         "initial: {x_m: 0, y_m: -40, s0_m: null}\nreferences: {gamma_deg: 0, altitude_hold_m: 100}\n")


def fwjsb(*args, cwd=None, timeout=HANG_S):
    return subprocess.run([sys.executable, "-m", "fwjsb.cli", *args], capture_output=True, text=True, cwd=cwd,
                          timeout=timeout, errors="backslashreplace")


def rejected(text: str | bytes, *overrides: str, tmp_path: Path) -> str:
    """Load `text` as a file; it must be refused with one line that names the file. Returns the message."""
    f = tmp_path / "s.yaml"
    f.write_bytes(text.encode() if isinstance(text, str) else text)
    with pytest.raises(InputError) as e:
        load_scenario(f, list(overrides))
    message = str(e.value)
    assert "\n" not in message and message.startswith(str(f)), message
    return message


def assert_one_line_exit_2(r):
    assert r.returncode == 2, (r.returncode, r.stdout, r.stderr)
    assert "Traceback" not in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1, r.stderr


# --- numbers ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("value", ["1" + "0" * 400, "1" + "0" * 5000, "0x" + "f" * 3000, "-1" + "0" * 30])
def test_integers_too_large_for_a_float_are_one_located_line(tmp_path, value):
    message = rejected(OK + f"duration_s: {value}\n", tmp_path=tmp_path)
    assert "line 3" in message and "too large" in message, message
    message = rejected(OK + f"expect: {{max: {{cross_track_rms_m: {value}}}}}\n", tmp_path=tmp_path)
    assert "too large" in message, message
    message = rejected(OK, f"duration_s={value}", tmp_path=tmp_path)
    assert "--set duration_s" in message and "too large" in message, message


def test_a_tiny_guidance_rate_is_refused_not_overflowed(tmp_path):
    assert "controller.guidance_rate_hz: must be >= 0.1" in rejected(
        OK + "controller: {guidance_rate_hz: 5.0e-324}\n", tmp_path=tmp_path)


# --- YAML values whose construction raises, tags, duplicate keys ----------------------------------------
@pytest.mark.parametrize("value, fragment", [
    ("!!float abc", "'abc' is not a valid float"), ("!!int abc", "'abc' is not a valid int"),
    ("!!int ''", "is not a valid int"), ("!!bool maybe", "'maybe' is not a valid bool"),
    ("!!timestamp 2020-13-45", "tag '!!timestamp' is not allowed"), ("!!binary aGk=", "not allowed"),
    ("!!python/object:os.system x", "not allowed"), ("!custom x", "not allowed"), ("0x_", "not a valid int"),
])
def test_values_whose_construction_raises_are_located(tmp_path, value, fragment):
    message = rejected(OK + f"description: {value}\n", tmp_path=tmp_path)
    assert "line 3" in message and fragment in message, message


def test_an_impossible_date_is_a_plain_string_not_a_crash(tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text(OK + "description: 2020-13-45\n")
    assert load_scenario(f).description == "2020-13-45"


def test_duplicate_keys_are_refused_with_both_lines(tmp_path):
    message = rejected("name: x\nduration_s: 10\npath: {type: circle}\nduration_s: 20\n", tmp_path=tmp_path)
    assert "line 4: duration_s: duplicate key (first at line 2)" in message, message
    message = rejected("name: x\npath:\n  type: circle\npath:\n  type: line\n", tmp_path=tmp_path)
    assert "line 4: path: duplicate key (first at line 2)" in message, message
    message = rejected("name: x\npath: {type: circle, radius_m: 3, radius_m: 40}\n", tmp_path=tmp_path)
    assert "path.radius_m: duplicate key (first at line 2)" in message, message


def test_a_second_document_and_merge_keys_are_refused(tmp_path):
    assert "a second YAML document" in rejected(OK + "---\nname: y\n", tmp_path=tmp_path)
    assert "merge keys" in rejected("base: &b {radius_m: 40}\nname: x\npath: {<<: *b}\n", tmp_path=tmp_path)


# --- size and depth, files and --set alike; bounded validation ---------------------------------------------
def test_set_values_obey_the_file_limits(tmp_path):
    assert "nested deeper than 20" in rejected(OK, "description=" + "[" * 3000 + "]" * 3000, tmp_path=tmp_path)
    bomb = "[" + ",".join(["&a [1,1,1,1,1,1,1,1,1,1]"] + ["*a"] * 150) + "]"
    assert "YAML aliases" in rejected(OK, "description=" + bomb, tmp_path=tmp_path)
    assert "20000 bytes; at most 10000 are allowed" in rejected(OK, "description=" + "x" * 20_000, tmp_path=tmp_path)


def test_an_alias_bomb_within_the_alias_limit_is_bounded_by_the_value_count(tmp_path):
    levels = ["&a [1,1,1,1,1,1,1,1,1,1]"]
    levels += [f"&{c} [{','.join(['*' + p] * 10)}]" for p, c in zip("abcdefgh", "bcdefghi", strict=True)]
    message = rejected(f"name: {'[' + ', '.join(levels) + ']'}\npath: {{type: circle}}\n", tmp_path=tmp_path)
    assert "more than 100000 values" in message or "YAML aliases" in message, message


def test_a_thousand_far_waypoints_validate_quickly_with_a_bounded_table(tmp_path):
    points = ", ".join(f"[{(-1) ** i * 99_000}, {-99_000 + 198 * i}]" for i in range(1000))
    f = tmp_path / "w.yaml"
    f.write_text(f"name: w\npath: {{type: waypoints, fillet_radius_m: 1, points_m: [{points}]}}\n")
    with pytest.raises(InputError, match="path: is .* m long; at most"):
        load_scenario(f)
    points = ", ".join(f"[{(-1) ** i * 400}, {-99_000 + 198 * i}]" for i in range(1000))
    f.write_text(f"name: w\npath: {{type: waypoints, fillet_radius_m: 1, points_m: [{points}]}}\n")
    path = load_scenario(f).path.build()
    from fwjsb.core.paths import TABLE_MAX

    assert len(path._s) <= TABLE_MAX and path.length_m > 1e5


# --- values that used to validate and then crash in flight --------------------------------------------------
@pytest.mark.parametrize("limits, fragment", [
    ("{alpha_min_deg: 10, alpha_max_deg: 2}", "limits.alpha_min_deg: must be below limits.alpha_max_deg"),
    ("{alpha_min_deg: 3, alpha_max_deg: 3}", "limits.alpha_min_deg: must be below limits.alpha_max_deg"),
    ("{throttle_min: 0.5, throttle_max: 0.5}", "limits.throttle_min: must be below limits.throttle_max"),
])
def test_swapped_or_equal_limits_are_refused(tmp_path, limits, fragment):
    assert fragment in rejected(OK + f"limits: {limits}\n", tmp_path=tmp_path)


def test_degenerate_waypoints_are_refused(tmp_path):
    assert "path.points_m[2]: coincides with points_m[1]" in rejected(
        "name: x\npath: {type: waypoints, points_m: [[0, 0], [100, 0], [100, 0], [100, 100]]}\n", tmp_path=tmp_path)
    assert "path.fillet_radius_m: must be >= 1" in rejected(
        "name: x\npath: {type: waypoints, fillet_radius_m: 1.0e-9}\n", tmp_path=tmp_path)
    assert "does not fit" in rejected(
        "name: x\npath: {type: waypoints, points_m: [[0, 0], [10, 0], [10, 10]], fillet_radius_m: 40}\n",
        tmp_path=tmp_path)


@pytest.mark.parametrize("path", ["{type: waypoints}", "{type: figure_eight, half_length_m: 5}",
                                  "{type: circle, radius_m: 1}", "{type: line, length_m: 1}"])
def test_what_validates_flies_or_faults_by_name(tmp_path, path):
    from fwjsb.flight.loop import run

    f = tmp_path / "s.yaml"
    f.write_text(f"name: x\nduration_s: 2\npath: {path}\n")
    flight = run(load_scenario(f))
    assert flight.fault is None or flight.fault.name != "internal_error", flight.fault


# --- files that cannot be read --------------------------------------------------------------------------
def test_a_directory_is_not_a_missing_file(tmp_path):
    r = fwjsb("validate", str(tmp_path))
    assert_one_line_exit_2(r)
    assert "is a directory" in r.stderr


def test_a_fifo_is_refused_without_blocking(tmp_path):
    fifo = tmp_path / "pipe.yaml"
    os.mkfifo(fifo)
    r = fwjsb("validate", str(fifo), timeout=HANG_S)
    assert_one_line_exit_2(r)
    assert "not a regular file" in r.stderr


@pytest.mark.skipif(os.geteuid() == 0, reason="root reads any file: permissions cannot be denied to it")
def test_permission_denied_is_said(tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text(OK)
    f.chmod(0)
    r = fwjsb("validate", str(f))
    assert_one_line_exit_2(r)
    assert "permission denied" in r.stderr


def test_an_io_error_while_reading_is_one_line(monkeypatch, tmp_path):
    from fwjsb.core import yamlio as S

    f = tmp_path / "s.yaml"
    f.write_text(OK)

    def broken_read(fd, n):
        raise OSError(errno.EIO, "Input/output error")

    monkeypatch.setattr(S.os, "read", broken_read)
    with pytest.raises(InputError, match="cannot read: Input/output error"):
        load_scenario(f)


def test_names_that_are_not_utf8_are_printed_escaped(tmp_path):
    raw = os.fsencode(tmp_path) + b"/caf\xe9.yaml"
    with open(raw, "wb") as f:
        f.write(SHORT.encode())
    r = subprocess.run([sys.executable, "-m", "fwjsb.cli", "validate", raw], capture_output=True)
    assert r.returncode == 0 and b"Traceback" not in r.stderr, r.stderr
    out = os.fsencode(tmp_path) + b"/out\xff"  # parquet and Rerun need UTF-8 file names: refused up front
    r = subprocess.run([sys.executable, "-m", "fwjsb.cli", "run", raw, "--out", out, "--no-rrd"], capture_output=True)
    assert r.returncode == 2 and b"Traceback" not in r.stderr, r.stderr
    assert b"--out: not valid UTF-8" in r.stderr and len(r.stderr.splitlines()) == 1, r.stderr
    r = subprocess.run([sys.executable, "-m", "fwjsb.cli", "run", raw, "--out", os.fsencode(tmp_path) + b"/ok",
                        "--no-rrd"], capture_output=True)
    assert r.returncode == 0 and b"Traceback" not in r.stderr, r.stderr


# --- output places that change under the run ------------------------------------------------------------
def test_out_as_a_dangling_symlink_is_refused(tmp_path):
    (tmp_path / "s.yaml").write_text(SHORT)
    os.symlink(tmp_path / "nowhere", tmp_path / "link")
    r = fwjsb("run", str(tmp_path / "s.yaml"), "--out", str(tmp_path / "link"))
    assert_one_line_exit_2(r)
    assert "dangling symlink" in r.stderr


def test_out_with_dot_dot_is_resolved_not_crashed(tmp_path):
    (tmp_path / "s.yaml").write_text(SHORT)
    r = fwjsb("run", str(tmp_path / "s.yaml"), "--out", "nothere/..", cwd=tmp_path)
    assert_one_line_exit_2(r)
    assert "exists" in r.stderr  # nothere/.. is the current directory
    r = fwjsb("run", str(tmp_path / "s.yaml"), "--out", "nothere/../fresh", "--no-rrd", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "fresh" / "timeseries.parquet").is_file()


def test_a_directory_made_at_the_target_during_the_flight_keeps_the_run_beside_it(tmp_path):
    from fwjsb.flight.loop import run

    sc = scenario_from_data({"name": "x", "plant": "reduced", "duration_s": 0.5, "rate_hz": 100,
                             "path": {"type": "circle"}})
    out = tmp_path / "run"
    tmp = output.start_run(out, sc)
    flight = run(sc)
    out.mkdir()
    (out / "theirs.txt").write_text("not ours")
    with pytest.raises(output.OutputError, match=r"the complete run is in .*run-2"):
        output.finish_run(flight, tmp, out, rrd=False)
    assert (tmp_path / "run-2" / "timeseries.parquet").is_file()
    assert (out / "theirs.txt").read_text() == "not ours"


def test_a_full_disk_while_writing_keeps_what_was_written_and_names_it(tmp_path, monkeypatch):
    from fwjsb.flight.loop import run

    sc = scenario_from_data({"name": "x", "plant": "reduced", "duration_s": 0.5, "rate_hz": 100,
                             "path": {"type": "circle"}})
    flight = run(sc)
    out = tmp_path / "run"
    tmp = output.start_run(out, sc)

    def full(*args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr("fwjsb.outputs.viewer.files.write_rrd", full)
    with pytest.raises(output.OutputError) as e:
        output.finish_run(flight, tmp, out, rrd=True)
    assert str(tmp) in str(e.value) and "could not write flight.rrd (No space left on device)" in str(e.value)
    assert "kept there: scenario.yaml, metrics.json, timeseries.parquet" in str(e.value)
    assert len(pd.read_parquet(tmp / "timeseries.parquet")) == len(flight.frame)
    assert not out.exists()


def _tiny_tmpfs(tmp_path: Path) -> Path:
    mount = tmp_path / "tiny"
    mount.mkdir()
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=300k", "tmpfs", str(mount)], capture_output=True)
    if r.returncode != 0:
        pytest.skip("cannot mount a tmpfs here (needs root): the full-disk write is tested by the monkeypatch above")
    return mount


def test_a_real_full_disk_ends_in_bounded_time_with_the_data_named(tmp_path):
    mount = _tiny_tmpfs(tmp_path)
    try:
        (tmp_path / "s.yaml").write_text("name: full\nduration_s: 60\npath: {type: circle, radius_m: 40}\n"
                                         "initial: {x_m: 0, y_m: -40, s0_m: null}\ncontroller: {mode: practical}\n"
                                         "references: {gamma_deg: 0, altitude_hold_m: 100}\n")
        # bounded: the Rerun write on a full disk ends (2.1 s idle); 300 s catches a hang on a loaded machine
        r = fwjsb("run", str(tmp_path / "s.yaml"), "--out", str(mount / "run"), timeout=HANG_S)
        assert_one_line_exit_2(r)
        assert "run.incomplete" in r.stderr and ("could not write" in r.stderr or "MB free" in r.stderr), r.stderr
    finally:
        subprocess.run(["umount", "-l", str(mount)], capture_output=True)


# --- damaged run directories ---------------------------------------------------------------------------
@pytest.fixture(scope="module")
def a_run(tmp_path_factory):
    d = tmp_path_factory.mktemp("run")
    (d / "s.yaml").write_text(SHORT)
    r = fwjsb("run", str(d / "s.yaml"), "--out", str(d / "run"))
    assert r.returncode == 0, r.stderr
    return d / "run"


@pytest.mark.parametrize("damage, fragment", [
    (lambda d: (d / "timeseries.parquet").write_bytes((d / "timeseries.parquet").read_bytes()[:200]),
     "not a readable parquet file"),
    (lambda d: (d / "timeseries.parquet").write_bytes(os.urandom(5000)), "not a readable parquet file"),
    (lambda d: pd.DataFrame({"a": [1.0]}).to_parquet(d / "timeseries.parquet"), "missing column(s) t_s, x_m, y_m"),
    (lambda d: (d / "scenario.yaml").write_text("name: [unclosed\n"), "YAML syntax error"),
    (lambda d: (d / "scenario.yaml").write_text("- a list\n"), "must be a mapping"),
])
def test_report_on_a_damaged_run_directory_is_one_line(a_run, tmp_path, damage, fragment):
    import shutil

    d = tmp_path / "copy"
    shutil.copytree(a_run, d)
    damage(d)
    r = fwjsb("report", str(d))
    assert_one_line_exit_2(r)
    assert fragment in r.stderr, r.stderr


def test_report_out_at_an_existing_file_and_view_of_a_non_recording(a_run, tmp_path):
    (tmp_path / "file").write_text("x")
    r = fwjsb("report", str(a_run), "--out", str(tmp_path / "file"))
    assert_one_line_exit_2(r)
    assert "is not a directory" in r.stderr
    (tmp_path / "fake.rrd").write_text("not a recording")
    r = fwjsb("view", str(tmp_path / "fake.rrd"))
    assert_one_line_exit_2(r)
    assert "not a Rerun recording" in r.stderr


# --- memory ---------------------------------------------------------------------------------------------
def test_a_memory_bomb_that_used_to_validate_is_refused_at_validation(tmp_path):
    message = rejected("name: x\nplant: reduced\nrate_hz: 10000\nduration_s: 2000\npath: {type: circle}\n",
                       tmp_path=tmp_path)
    assert f"recorded rows; at most {MAX_RECORDED_ROWS:,}" in message, message


def test_the_recorder_grows_with_what_is_flown():
    from fwjsb.flight.recorder import INITIAL_ROWS, Recorder

    rec = Recorder(MAX_RECORDED_ROWS)
    assert rec._data.shape[1] == INITIAL_ROWS
    for k in range(3 * INITIAL_ROWS):
        rec.append((float(k),) * len(rec._block[0]))
    frame = rec.frame()
    assert len(frame) == 3 * INITIAL_ROWS and frame.t_s.iloc[-1] == 3 * INITIAL_ROWS - 1


# --- signals at any point ------------------------------------------------------------------------------
@pytest.mark.parametrize("signum, code", [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_a_signal_while_modules_import_exits_128_plus_signal(tmp_path, signum, code):
    (tmp_path / "s.yaml").write_text(SHORT)
    proc = subprocess.Popen([sys.executable, "-m", "fwjsb.cli", "run", str(tmp_path / "s.yaml"), "--out",
                             str(tmp_path / "run")], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    # the console script's handlers are in (fwjsb/cli/entry.py, its first lines) and it goes on importing
    wait_until(lambda: catches_stop_signals(proc.pid), "the command to install its signal handlers", proc=proc)
    proc.send_signal(signum)
    _, stderr = proc.communicate(timeout=HANG_S)
    assert proc.returncode in (code, -signum) if proc.returncode < 0 else proc.returncode == code, stderr
    assert "Traceback" not in stderr
    if (tmp_path / "run").exists():  # the flight had started: it was written
        assert (tmp_path / "run" / "timeseries.parquet").is_file()


def test_a_signal_while_outputs_are_written_keeps_them_and_exits_143(tmp_path, monkeypatch):
    """The handler only sets a flag: writing goes on, and the command then ends with 143."""
    from fwjsb.cli import main as cli

    (tmp_path / "s.yaml").write_text(SHORT)
    real = output.write_metrics

    def write_then_signal(flight, folder):
        real(flight, folder)
        os.kill(os.getpid(), signal.SIGTERM)

    monkeypatch.setattr(output, "write_metrics", write_then_signal)
    monkeypatch.setattr(cli.STOP, "signum", None)
    code = cli.main(["run", str(tmp_path / "s.yaml"), "--out", str(tmp_path / "run"), "--no-rrd"])
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    signal.signal(signal.SIGINT, signal.default_int_handler)
    assert code == 143
    assert (tmp_path / "run" / "timeseries.parquet").is_file()


# --- fwjsb view -----------------------------------------------------------------------------------------
def test_view_refuses_a_remote_bind_unless_asked(a_run):
    r = fwjsb("view", str(a_run), "--bind", "0.0.0.0")
    assert_one_line_exit_2(r)
    assert "--allow-remote" in r.stderr


def test_view_passes_an_absolute_path_and_reports_a_viewer_that_fails(a_run, tmp_path, monkeypatch):
    import shutil

    from fwjsb.cli import main as cli

    odd = tmp_path / "--help.rrd"
    shutil.copy(a_run / "flight.rrd", odd)
    calls = []

    class FailedViewer:
        def __init__(self, cmd, **kwargs):
            calls.append(cmd)

        def wait(self, timeout=None):
            return 1

    monkeypatch.setattr(subprocess, "Popen", FailedViewer)
    monkeypatch.setattr(cli.STOP, "signum", None)
    code = cli.view.cmd_view(cli.build_parser().parse_args(["view", str(odd), "--serve-web"]))
    assert code == 2
    assert calls[0][-1] == str(odd) and os.path.isabs(calls[0][-1])


def test_view_stops_its_viewer_on_sigterm_and_checks_the_port(a_run):
    r = fwjsb("view", str(a_run), "--port", "99999")
    assert_one_line_exit_2(r)
    assert "must be within 1-65535" in r.stderr
    proc = subprocess.Popen([sys.executable, "-m", "fwjsb.cli", "view", str(a_run), "--serve-web", "--port", "9871"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    wait_until(lambda: catches_stop_signals(proc.pid), "view to install its signal handlers", proc=proc)
    time.sleep(3.0)  # and the viewer is starting
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=HANG_S)
    if proc.returncode == 2 and "in use" in err:
        pytest.skip("Rerun's ports are taken on this machine")
    assert proc.returncode == 143, err


def _listening(port: int) -> bool:
    import socket

    try:
        with socket.create_connection(("127.0.0.1", port), timeout=1.0):
            return True
    except OSError:
        return False


def _free_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_two_web_viewers_side_by_side_and_a_port_in_use_is_one_line(a_run):
    """Each viewer's page on its --port and its gRPC server on a free port of its own (Rerun's default 9876 would
    collide); a third asking for a port in use is refused before Rerun starts, in one line without colour codes."""
    # one after the other: a port picked for the second while the first starts could be the one the first's own
    # gRPC server then takes (seen once in CI: the second refused its port, "Address already in use")
    ports, procs = [], []
    try:
        for _ in range(2):
            port = _free_port()
            proc = subprocess.Popen([sys.executable, "-m", "fwjsb.cli", "view", str(a_run), "--serve-web", "--port",
                                     str(port)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            ports.append(port)
            procs.append(proc)
            # it serves its page (the event), however long the machine takes to start it
            wait_until(lambda port=port, proc=proc: _listening(port) or proc.poll() is not None,
                       f"a web viewer to listen on {port}")
            # a viewer that ended already says why; one that runs is stopped in `finally`, never waited on here
            assert proc.poll() is None, proc.communicate()[1]
        r = fwjsb("view", str(a_run), "--serve-web", "--port", str(ports[0]))
        assert_one_line_exit_2(r)
        assert f"--port: cannot listen on port {ports[0]} on 127.0.0.1" in r.stderr and "\x1b" not in r.stderr
    finally:
        for proc in procs:
            proc.send_signal(signal.SIGTERM)
        outs = [proc.communicate(timeout=HANG_S) for proc in procs]
    assert [proc.returncode for proc in procs] == [143, 143], outs
    assert f"open\n  http://127.0.0.1:{ports[0]}?url=rerun%2Bhttp%3A%2F%2F127.0.0.1%3A" in outs[0][0]
    assert f"ssh -L {ports[0]}:localhost:{ports[0]} -L " in outs[0][0]  # both ports to forward


def test_view_opens_a_compare_folder_and_a_sweep_folder_and_says_when_there_is_no_recording(tmp_path):
    from fwjsb.cli.view import _rrd_of

    (tmp_path / "cmp").mkdir()
    (tmp_path / "cmp" / "comparison.rrd").write_bytes(b"RRF2" + b"\0" * 16)
    assert _rrd_of(tmp_path / "cmp") == (tmp_path / "cmp" / "comparison.rrd", "the comparison")
    (tmp_path / "sw").mkdir()
    (tmp_path / "sw" / "sweep.parquet").write_bytes(b"PAR1")
    r = fwjsb("view", str(tmp_path / "sw"))
    assert_one_line_exit_2(r)
    assert "this sweep folder holds no sweep.rrd" in r.stderr
    (tmp_path / "sw" / "sweep.rrd").write_bytes(b"RRF2" + b"\0" * 16)
    assert _rrd_of(tmp_path / "sw") == (tmp_path / "sw" / "sweep.rrd", "the sweep")


@pytest.mark.parametrize("bind, expected", [
    ("999.1.1.1", "is not an address or a host name this machine resolves"),
    ("no-such-host.invalid", "is not an address or a host name this machine resolves"),
    ("192.0.2.1", "cannot listen on 192.0.2.1"),  # a valid address (TEST-NET-1) that is not this machine's
])
def test_view_on_an_address_it_cannot_listen_on_is_one_line(a_run, bind, expected):
    r = fwjsb("view", str(a_run), "--serve-web", "--bind", bind, "--allow-remote")
    assert_one_line_exit_2(r)
    assert expected in r.stderr and "--help" not in r.stderr


def test_the_viewers_last_words_lose_their_colour_codes():
    import io

    from fwjsb.cli.view import _last_line

    log = io.StringIO("starting\n\x1b[31mError:\x1b[0m address in use\n\n")
    assert _last_line(log) == "Error: address in use"


# --- round trip, zero-step flights, check without expect --------------------------------------------------
@pytest.mark.parametrize("name", ["1e3", "yes", "null", "2020-01-01", "0x1F", "1_000", "12.5", "on"])
def test_a_runs_scenario_yaml_loads_back_to_the_same_scenario(tmp_path, name):
    sc = scenario_from_data({"name": name, "description": name, "path": {"type": "circle"}})
    again = tmp_path / "again.yaml"
    again.write_text(dump_scenario(sc))
    assert load_scenario(again) == sc


def test_a_flight_of_zero_guidance_steps_is_refused(tmp_path):
    assert "is no guidance step" in rejected("name: x\nduration_s: 0.001\npath: {type: circle}\n",
                                             tmp_path=tmp_path)


def test_check_without_expect_says_it_checked_only_for_faults(tmp_path):
    (tmp_path / "s.yaml").write_text(SHORT)
    r = fwjsb("check", str(tmp_path / "s.yaml"))
    assert r.returncode == 0, r.stderr
    assert "checked only that the flight ends without a fault" in r.stdout


# --- an exception inside a flight ------------------------------------------------------------------------
def test_an_exception_in_flight_is_the_fault_internal_error_and_the_flight_is_kept(tmp_path, monkeypatch):
    from fwjsb.control import flores

    real = flores.FloresController.step
    calls = {"n": 0}

    def failing(self, st):
        calls["n"] += 1
        if calls["n"] > 50:
            raise ZeroDivisionError("injected")
        return real(self, st)

    monkeypatch.setattr(flores.FloresController, "step", failing)
    from fwjsb.cli import main as cli

    (tmp_path / "s.yaml").write_text(SHORT)
    monkeypatch.setattr(cli.STOP, "signum", None)
    code = cli.main(["run", str(tmp_path / "s.yaml"), "--out", str(tmp_path / "run"), "--no-rrd"])
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    signal.signal(signal.SIGINT, signal.default_int_handler)
    assert code == 3
    metrics = json.loads((tmp_path / "run" / "metrics.json").read_text())
    assert metrics["fault"] == "internal_error" and "ZeroDivisionError: injected" in metrics["fault_detail"]
    assert len(pd.read_parquet(tmp_path / "run" / "timeseries.parquet")) == 50


def test_the_loader_reports_lines_for_nested_keys():
    doc = parse_yaml_text(b"name: x\npath:\n  type: circle\n  radius_m: -3\n")
    assert doc.lines[("path", "radius_m")] == 4
    with pytest.raises(InputError, match=r"line 4: path.radius_m: must be >= 1, got -3"):
        scenario_from_data(doc)
    assert yamlio.dump({"a": "1e3"}).strip() == "a: '1e3'"
