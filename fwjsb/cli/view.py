"""`fwjsb view`: a flight in the Rerun viewer (the web viewer when there is no display)."""

from __future__ import annotations

import argparse
import os
import re
import signal
import sys
from pathlib import Path

from fwjsb.cli.stop import EXIT_INPUT, EXIT_OK, STOP
from fwjsb.core.errors import InputError

# what a folder's recording is called, by what wrote the folder
RECORDINGS = (("flight.rrd", "the flight"), ("comparison.rrd", "the comparison"), ("sweep.rrd", "the sweep"))


def _rrd_of(target: Path) -> tuple[Path, str]:
    """(the recording, what it is): a .rrd file, a run folder (flight.rrd) or a compare folder (comparison.rrd)."""
    if not target.exists():
        raise InputError(os.fsdecode(target), "no such file or directory")
    what = "the recording"
    rrd = target
    if target.is_dir():
        found = [(target / name, kind) for name, kind in RECORDINGS if (target / name).is_file()]
        if not found:
            if (target / "sweep.parquet").is_file() or (target / "sweep.parts").is_dir():
                raise InputError(os.fsdecode(target), "this sweep folder holds no sweep.rrd (a sweep writes it when "
                                 "it ends: this one has not, or is older); fly one of its flights with fwjsb run")
            raise InputError(os.fsdecode(target), "no flight.rrd, comparison.rrd or sweep.rrd there (was it made with "
                             "--no-rrd?)")
        rrd, what = found[0]
    if not rrd.is_file():
        raise InputError(os.fsdecode(target), "no flight.rrd there (was the run made with --no-rrd?)")
    with open(rrd, "rb") as f:
        if f.read(4) != b"RRF2":
            raise InputError(os.fsdecode(rrd), "not a Rerun recording (.rrd)")
    return rrd, what


LOOPBACK = ("127.0.0.1", "localhost", "::1")


def open_viewer(rrd: Path, web: bool = False, bind: str = "127.0.0.1", port: int | None = None,
                what: str = "the recording") -> int:
    """Start Rerun's viewer on `rrd`. The file is passed as an absolute path, so no file name can be read as
    a viewer option. Returns 0, or EXIT_INPUT when the viewer could not start (port in use, bad address)."""
    import subprocess
    import tempfile
    import time

    target = os.path.abspath(rrd)
    if web or not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
        # Two ports: the page (--port, else a free one) and Rerun's gRPC server, which serves the recording to the
        # page (its default, 9876, is taken by any other viewer: always a free one). Both are tried on `bind` first,
        # so a bad address or a port in use is one line here, not Rerun's usage text.
        web_port = _free_port(bind, "--port" if port is not None else "--bind", port or 0)
        grpc_port = _free_port(bind, "--bind", 0)
        command = [sys.executable, "-m", "rerun", "--serve-web", "--bind", bind, "--web-viewer-port", str(web_port),
                   "--port", str(grpc_port)]
        host = f"[{bind}]" if ":" in bind else bind
        url = viewer_url(host, web_port, grpc_port)
        print(f"serving {what}, {target}, in the web viewer (Ctrl-C to stop): open\n  {url}\n  from another "
              f"machine, forward both ports, the page's and the recording's: ssh -L {web_port}:localhost:{web_port} "
              f"-L {grpc_port}:localhost:{grpc_port} <this machine>", flush=True)
        # the viewer's log goes to a file, not a pipe: a pipe nobody reads fills up and blocks the viewer
        with tempfile.TemporaryFile("w+", errors="backslashreplace") as log:
            code = _wait_forwarding_signals(subprocess.Popen([*command, target], stderr=log,
                                                             start_new_session=True))
            if code != 0 and not STOP():
                print(f"fwjsb: the Rerun web viewer exited with code {code}: {_last_line(log)}", file=sys.stderr)
                return EXIT_INPUT
        return EXIT_OK
    print(f"opening {what}, {target}, in the Rerun viewer", flush=True)
    viewer = subprocess.Popen([sys.executable, "-m", "rerun", target])
    time.sleep(1.0)
    if viewer.poll() not in (None, 0):
        print(f"fwjsb: the Rerun viewer failed to start (exit code {viewer.returncode})", file=sys.stderr)
        return EXIT_INPUT
    return EXIT_OK


class LiveViewer:
    """A viewer a command started for its live flights (`--live`): the native one with a display, else the web viewer,
    whose URL is printed. After the flights, a web viewer serves them until Ctrl-C (serve_until_stopped())."""

    def __init__(self, bind: str = "127.0.0.1", web: bool = False):
        import subprocess
        import tempfile

        grpc_port = _free_port(bind, "--bind", 0)
        self.web = web or not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY")
        self.log = tempfile.TemporaryFile("w+", errors="backslashreplace")
        host = f"[{bind}]" if ":" in bind else bind
        if self.web:
            web_port = _free_port(bind, "--bind", 0)
            command = [sys.executable, "-m", "rerun", "--serve-web", "--bind", bind, "--web-viewer-port",
                       str(web_port), "--port", str(grpc_port)]
        else:
            command = [sys.executable, "-m", "rerun", "--bind", bind, "--port", str(grpc_port)]
        self.process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=self.log, start_new_session=True)
        self.address = f"{host}:{grpc_port}"
        _wait_listening(bind, grpc_port, self.process, self.log)
        if self.web:
            url = viewer_url(host, web_port, grpc_port)
            print(f"streaming to the web viewer: open\n  {url}\n  from another machine, forward both ports: ssh -L "
                  f"{web_port}:localhost:{web_port} -L {grpc_port}:localhost:{grpc_port} <this machine>", flush=True)
        else:
            print(f"streaming to the Rerun viewer (started, listening on {self.address})", flush=True)

    def serve_until_stopped(self) -> None:
        """A web viewer serves what was streamed until Ctrl-C (stopped at once if the command was); a native one is
        the user's window to close."""
        if not self.web or self.process.poll() is not None:
            return
        if not STOP() and sys.exc_info()[0] is None:
            print("the flights are done; the web viewer keeps serving them (Ctrl-C to stop)", flush=True)
            _wait_forwarding_signals(self.process)
        else:
            _signal_group(self.process, signal.SIGTERM)


def _wait_listening(bind: str, port: int, process, log, wait_s: float = 15.0) -> None:
    """Until the viewer started listens on `port` (one line if it exits or never does)."""
    import socket
    import time

    deadline = time.monotonic() + wait_s
    while time.monotonic() < deadline:
        if process.poll() is not None:
            raise InputError("--live", f"the Rerun viewer exited with code {process.returncode}: {_last_line(log)}")
        try:
            with socket.create_connection((bind, port), timeout=0.5):
                return
        except OSError:
            time.sleep(0.1)
    _signal_group(process, signal.SIGTERM)
    raise InputError("--live", f"the Rerun viewer started did not listen on port {port} within {wait_s:g} s")


def viewer_url(host: str, web_port: int, grpc_port: int) -> str:
    """The page with the address of the recording's gRPC relay in it (`?url=`), as Rerun prints it: the page alone
    does not know where the recording is."""
    from urllib.parse import quote

    return f"http://{host}:{web_port}?url={quote(f'rerun+http://{host}:{grpc_port}/relay', safe='')}"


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


def _free_port(bind: str, option: str, port: int = 0) -> int:
    """`port` (0: any free one) if it can be listened on at `bind`; else one line naming the option."""
    import socket

    try:
        family = socket.getaddrinfo(bind, None, type=socket.SOCK_STREAM)[0][0]
    except (OSError, UnicodeError):
        raise InputError("--bind", f"{bind!r:.60} is not an address or a host name this machine resolves") from None
    with socket.socket(family, socket.SOCK_STREAM) as s:
        try:
            s.bind((bind, port))
        except OSError as e:
            what = f"port {port} on {bind}" if port else bind
            raise InputError(option, f"cannot listen on {what} ({e.strerror or e})") from None
        return s.getsockname()[1]


ANSI_CODE = re.compile(r"\x1b\[[0-9;?]*[A-Za-z]")


def _last_line(log) -> str:
    """The viewer's last words, without its terminal colour codes."""
    log.seek(0)
    lines = [ANSI_CODE.sub("", ln).strip() for ln in log.read().splitlines()]
    lines = [ln for ln in lines if ln]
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
    rrd, what = _rrd_of(Path(args.target))
    return open_viewer(rrd, web=args.serve_web, bind=args.bind, port=args.port, what=what)
