"""`fwjsb view`: a flight in the Rerun viewer (the web viewer when there is no display)."""

from __future__ import annotations

import argparse
import os
import signal
import sys
from pathlib import Path

from fwjsb.cli.stop import EXIT_INPUT, EXIT_OK, STOP
from fwjsb.core.errors import InputError


def _rrd_of(target: Path) -> Path:
    if not target.exists():
        raise InputError(os.fsdecode(target), "no such file or directory")
    rrd = target / "flight.rrd" if target.is_dir() else target
    if not rrd.is_file():
        raise InputError(os.fsdecode(target), "no flight.rrd there (was the run made with --no-rrd?)")
    with open(rrd, "rb") as f:
        if f.read(4) != b"RRF2":
            raise InputError(os.fsdecode(rrd), "not a Rerun recording (.rrd)")
    return rrd


LOOPBACK = ("127.0.0.1", "localhost", "::1")


def open_viewer(rrd: Path, web: bool = False, bind: str = "127.0.0.1", port: int | None = None) -> int:
    """Start Rerun's viewer on `rrd`. The file is passed as an absolute path, so no file name can be read as
    a viewer option. Returns 0, or EXIT_INPUT when the viewer could not start (port in use, bad address)."""
    import subprocess
    import tempfile
    import time

    target = os.path.abspath(rrd)
    if web or not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
        command = [sys.executable, "-m", "rerun", "--serve-web", "--bind", bind]
        if port is not None:
            command += ["--web-viewer-port", str(port)]
        print(f"no display: serving the web viewer for {target} on {bind} (Ctrl-C to stop)")
        # the viewer's log goes to a file, not a pipe: a pipe nobody reads fills up and blocks the viewer
        with tempfile.TemporaryFile("w+", errors="backslashreplace") as log:
            code = _wait_forwarding_signals(subprocess.Popen([*command, target], stderr=log,
                                                             start_new_session=True))
            if code != 0 and not STOP():
                print(f"fwjsb: the Rerun web viewer exited with code {code}: {_last_line(log)}", file=sys.stderr)
                return EXIT_INPUT
        return EXIT_OK
    viewer = subprocess.Popen([sys.executable, "-m", "rerun", target])
    time.sleep(1.0)
    if viewer.poll() not in (None, 0):
        print(f"fwjsb: the Rerun viewer failed to start (exit code {viewer.returncode})", file=sys.stderr)
        return EXIT_INPUT
    return EXIT_OK


def _wait_forwarding_signals(viewer) -> int:
    """Wait for the viewer; on SIGINT/SIGTERM (our flag) stop it too, and give its exit code."""
    import subprocess

    while True:
        try:
            code = viewer.wait(timeout=0.2)
            break
        except subprocess.TimeoutExpired:
            if STOP():  # `python -m rerun` runs the viewer binary as its child: stop the whole process group
                _signal_group(viewer, signal.SIGTERM)
                try:
                    code = viewer.wait(timeout=5)
                except subprocess.TimeoutExpired:
                    _signal_group(viewer, signal.SIGKILL)
                    code = viewer.wait()
                break
    return code


def _last_line(log) -> str:
    log.seek(0)
    lines = [ln.strip() for ln in log.read().splitlines() if ln.strip()]
    return lines[-1][:200] if lines else "no message"


def _signal_group(proc, signum) -> None:
    try:
        os.killpg(proc.pid, signum)
    except (ProcessLookupError, PermissionError):
        pass


def port_number(text: str) -> int:
    try:
        port = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a port number: {text!r}") from None
    if not 1 <= port <= 65535:
        raise argparse.ArgumentTypeError(f"must be within 1-65535, got {port}")
    return port


def cmd_view(args) -> int:
    if args.bind not in LOOPBACK and not args.allow_remote:
        raise InputError("--bind", f"{args.bind} would serve the flight beyond this machine; add --allow-remote "
                         "if that is what you want")
    return open_viewer(_rrd_of(Path(args.target)), web=args.serve_web, bind=args.bind, port=args.port)
