"""Flights streamed to a Rerun viewer while they fly (`--live`, `--connect ADDRESS`, `--speed`).

    target = LiveTarget.parse("localhost:9876", speed=10.0)   # a running viewer; LiveTarget.start() starts one
    live = LiveFlight(target, scenario)                        # one recording, the flight's blueprint
    flight = run(scenario, on_step=live)                       # streamed as it flies, paced at 10x real time
    live.finish(flight)

The recording streamed is the one flight.rrd holds (flight_log.FlightLog logs both, a piece at a time): the same
entities, rows and values. Pieces go out every SEND_EVERY_S of wall time. A viewer that goes away mid-flight is said
once and then left alone: the flight goes on, and its files are written as without a viewer. Nothing here runs for a
flight that is not streamed (run()'s on_step is None).
"""

from __future__ import annotations

import os
import socket
import sys
import time
from dataclasses import dataclass
from urllib.parse import urlsplit

import numpy as np
import pandas as pd

os.environ.setdefault("RUST_LOG", "off")  # Rerun's Rust side would print a line per failed send to a viewer gone
import rerun as rr  # noqa: E402

from fwjsb.core import interrupts  # noqa: E402
from fwjsb.core.errors import InputError  # noqa: E402
from fwjsb.core.paths import TrackErrors  # noqa: E402
from fwjsb.outputs.viewer import SPEEDS  # noqa: E402
from fwjsb.outputs.viewer.files import log_sweep_styles, status_line  # noqa: E402
from fwjsb.outputs.viewer.flight_log import UI_LINE, FlightLog, legend, log_desired, top  # noqa: E402
from fwjsb.outputs.viewer.panels import (  # noqa: E402
    OUTCOME_COLOURS,
    SWEEP_METRICS,
    comparison_blueprint,
    flight_blueprint,
    law_colour,
    outcome,
    sweep_blueprint,
)

SEND_EVERY_S = 0.1  # wall time between pieces: smooth at real time, ~2 % of a flight flown as fast as it goes
ALIVE_EVERY_S = 1.0  # how often the stream is asked whether the viewer is still there
SILENT_FOR_S = 5.0  # a viewer that takes nothing for this long is not responding: nothing more is sent to it
FINAL_FLUSH_S = 5.0  # at the end, what is still queued has this long to go out
DISCONNECT_WAIT_S = 3.0  # then the connection this long to close; past it, it is left behind (see _Stream.close)
# How long a viewer has to accept the probe and answer it: a viewer on a loaded machine may wait seconds for a core.
# Nothing listening is refused by the system at once, whatever this is.
PROBE_S = 30.0
_abandoned: list = []  # streams whose connection would not close: kept, never dropped (dropping one blocks)


def check_speed(speed, option: str = "--speed") -> float | None:
    """None (as fast as it goes) or a multiple of real time within SPEEDS."""
    if speed is None:
        return None
    if isinstance(speed, bool) or not isinstance(speed, int | float) or not SPEEDS[0] <= speed <= SPEEDS[1]:
        raise InputError(option, f"must be None (as fast as it goes) or a number within {SPEEDS[0]:g}-{SPEEDS[1]:g} "
                         f"(x real time), got {speed!r:.40}")
    return float(speed)


@dataclass(frozen=True)
class LiveTarget:
    """Where the flights go (a viewer's gRPC address, rerun+http://HOST:PORT/proxy) and how fast they fly there:
    `speed` x real time, None as fast as they go. Picklable: check --jobs workers stream on their own."""

    url: str
    speed: float | None = None

    @staticmethod
    def parse(address, speed: float | None = None, option: str = "--connect") -> LiveTarget:
        """A viewer's address: PORT, HOST:PORT, or a rerun+http:// URL; checked to answer as a Rerun viewer now (one
        line naming `option` if not)."""
        if isinstance(address, int) and not isinstance(address, bool):
            address = str(address)
        if not isinstance(address, str) or not address.strip():
            raise InputError(option, f"a viewer's address is PORT, HOST:PORT or rerun+http://HOST:PORT/proxy, got "
                             f"{address!r:.60}")
        speed = check_speed(speed, "speed" if option == "live" else "--speed")
        text = address.strip()
        if text.isdigit():
            text = f"127.0.0.1:{text}"
        if "://" not in text:
            text = f"rerun+http://{text}/proxy"
        parts = urlsplit(text)
        try:
            host, port = parts.hostname, parts.port
        except ValueError:
            raise InputError(option, f"{address!r:.80}: the port is not a number within 1-65535") from None
        if parts.scheme not in ("rerun", "rerun+http", "rerun+https") or not host:
            raise InputError(option, f"{address!r:.80} is not a viewer address (PORT, HOST:PORT or "
                             "rerun+http://HOST:PORT/proxy)")
        port = 9876 if port is None else port
        if not 1 <= port <= 65535:
            raise InputError(option, f"{address!r:.80}: the port is not a number within 1-65535")
        netloc = f"[{host}]:{port}" if ":" in host else f"{host}:{port}"
        _probe(host, port, parts.scheme == "rerun+https", option)
        return LiveTarget(f"{parts.scheme}://{netloc}/proxy", speed)


HTTP2_PREFACE = b"PRI * HTTP/2.0\r\n\r\nSM\r\n\r\n" + b"\x00\x00\x00\x04\x00\x00\x00\x00\x00"  # + empty SETTINGS


@interrupts.interruptible  # it waits up to PROBE_S on a socket: a Ctrl-C then ends it, before anything flies
def _probe(host: str, port: int, tls: bool, option: str) -> None:
    """The address answers as a gRPC server: an HTTP/2 SETTINGS frame within PROBE_S of the client's preface. A
    listener that accepts and says nothing (or speaks HTTP/1) is refused here: once streaming, Rerun would wait on it
    for ever at the end."""
    where = f"{host}:{port}"
    deadline = time.monotonic() + PROBE_S
    connected = False
    try:
        with socket.create_connection((host, port), timeout=PROBE_S) as raw:
            connected = True
            conn = raw
            if tls:
                import ssl

                context = ssl.create_default_context()
                context.set_alpn_protocols(["h2"])
                conn = context.wrap_socket(raw, server_hostname=host)
            conn.settimeout(max(0.01, deadline - time.monotonic()))
            conn.sendall(HTTP2_PREFACE)
            head = b""
            while len(head) < 9:
                conn.settimeout(max(0.01, deadline - time.monotonic()))  # the whole answer within the bound
                got = conn.recv(9 - len(head))
                if not got:
                    break
                head += got
    except (UnicodeError, ValueError):
        raise InputError(option, f"{host!r:.80} is not a host name") from None
    except TimeoutError:
        if not connected:
            raise InputError(option, f"nothing at {where} accepted the connection within {PROBE_S:g} s (a host down, "
                             "or a firewall dropping it?)") from None
        raise InputError(option, f"something at {where} accepted the connection but did not answer as a Rerun viewer "
                         f"(an HTTP/2 SETTINGS frame) within {PROBE_S:g} s") from None
    except OSError as e:
        what = "TLS failed" if type(e).__module__ == "ssl" else (e.strerror or type(e).__name__)
        raise InputError(option, f"no viewer answers at {where} ({what}); start one with `rerun` (or use --live "
                         "to have fwjsb start one)") from None
    if len(head) < 9 or head[3] != 0x04:  # a frame header: 3 bytes of length, then the type; 0x04 is SETTINGS
        raise InputError(option, f"something answers at {where}, but not as a Rerun viewer (no gRPC there)")


class _Stream:
    """A recording streamed to the target, which may go away or stop answering: then it is said once and nothing
    more is sent."""

    def __init__(self, target: LiveTarget, recording_id: str, blueprint, say=None):
        self.target, self.say = target, say or (lambda text: print(f"fwjsb: {text}", file=sys.stderr, flush=True))
        self.rec = rr.RecordingStream(application_id="fwjsb", recording_id=recording_id)
        self.rec.connect_grpc(target.url, default_blueprint=blueprint)
        self.gone = False
        self._asked = self._answered = time.perf_counter()

    def alive(self, where: str) -> bool:
        """False once the viewer is gone, or has taken nothing for SILENT_FOR_S (asked every ALIVE_EVERY_S)."""
        now = time.perf_counter()
        if not self.gone and now - self._asked >= ALIVE_EVERY_S:
            self._asked = now
            self._check(where, 0.05)
        return not self.gone

    def _check(self, where: str, timeout_s: float) -> None:
        try:
            self.rec.flush(timeout_sec=timeout_s)
            self._answered = time.perf_counter()
        except RuntimeError as e:
            if "timed out" not in str(e).lower():
                self.drop(f"the viewer at {self.target.url} went away {where}")
            elif time.perf_counter() - self._answered > SILENT_FOR_S:
                self.drop(f"the viewer at {self.target.url} has taken nothing for {SILENT_FOR_S:g} s {where}")

    def drop(self, why: str) -> None:
        if not self.gone:
            self.gone = True
            self.say(f"{why}: the flights go on without it, and their files are written as usual")

    def close(self, where: str) -> None:
        """What is queued gets FINAL_FLUSH_S to go out and the connection DISCONNECT_WAIT_S to close. A connection that
        does not close (a viewer stopped, not gone) is left behind, and Rerun's exit handler, which would wait on it
        for ever, is unregistered: the program ends on time, and that viewer misses the end."""
        import threading

        if not self.gone:
            self._check(where, FINAL_FLUSH_S)
        closing = threading.Thread(target=self.rec.disconnect, daemon=True, name="fwjsb-viewer-disconnect")
        closing.start()
        closing.join(DISCONNECT_WAIT_S)
        if closing.is_alive():
            _abandoned.append(self.rec)
            rr.unregister_shutdown()
            if not self.gone:
                self.drop(f"the viewer at {self.target.url} did not take the end of the stream {where}")


class LiveFlight:
    """run()'s on_step: streams the rows as they are recorded, paced at the target's speed. finish(flight) after."""

    def __init__(self, target: LiveTarget, scenario, stream: _Stream | None = None, prefix: str = "",
                 law: str | None = None, colour_index: int = 0, on_start=None):
        self.target, self.scenario = target, scenario
        self.stream = stream or _Stream(target, f"{scenario.name}-{time.strftime('%H%M%S')}", None)
        self.own_stream = stream is None
        self.prefix, self.law, self.colour_index = prefix, law, colour_index
        self.on_start = on_start  # on_start(self, loop, first piece): a comparison's blueprint grows with its flights
        self.log: FlightLog | None = None
        self.sent = 0  # rows streamed
        self._tracker = None
        self._wall0 = self._last_send = None

    def __call__(self, loop) -> None:
        try:
            self._step(loop)
        except Exception as e:  # noqa: BLE001 - the viewer's trouble never ends a flight
            self.stream.drop(f"streaming failed at t = {loop.t_s:.1f} s ({type(e).__name__}: {str(e)[:120]})")

    def _step(self, loop) -> None:
        now = time.perf_counter()
        if self._wall0 is None:
            self._wall0 = self._last_send = now
            self._tracker = TrackErrors(loop.path)
        if self.target.speed is not None:  # paced: never ahead of speed x real time
            ahead = loop.t_s / self.target.speed - (now - self._wall0)
            if ahead > 0.002:
                time.sleep(ahead)
                now = time.perf_counter()
        if now - self._last_send >= SEND_EVERY_S or loop.done:
            self._last_send = now
            self._send(loop)

    def _send(self, loop) -> None:
        if not self.stream.alive(f"at t = {loop.t_s:.1f} s of {self.scenario.name}"):
            return
        cols = loop.recorder.columns_since(self.sent)
        n = len(cols["t_s"])
        if not n:
            return
        cols["path_s_m"], cols["cross_track_m"] = self._tracker(cols["x_m"], cols["y_m"])
        if loop.ctl is not None:  # the law's post-flight columns, each row from its own (Controller.flight_columns)
            try:
                cols.update(loop.ctl.flight_columns(pd.DataFrame(cols, copy=False)))
            except Exception:  # noqa: BLE001 - the panel is missing live; the flight and its files are not
                pass
        if self.log is None:
            self._start(loop, cols)
        self.log.rows(cols)
        self.sent += n

    def _start(self, loop, cols) -> None:
        rec, sc = self.stream.rec, self.scenario
        colour = law_colour(self.colour_index)
        self.log = FlightLog(rec, self.prefix, sc, cols.keys(), self.law, colour, loop.v_ref)
        if self.own_stream:
            rec.send_blueprint(flight_blueprint([p for p, _ in self.log.panels]))
            rec.log("/world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
            log_desired(rec, "", sc, loop.path, loop.v_ref, float(cols["h_m"][0]))
            self.log.start(legend(sc, [(sc.controller.label, 0)]))
        else:
            self.log.start("")
        if self.on_start is not None:
            self.on_start(self, loop, cols)

    def finish(self, flight) -> None:
        """The rows not yet sent and how the flight ended; the stream closed if it is this flight's own."""
        try:
            self._finish(flight)
        except Exception as e:  # noqa: BLE001 - the flight is kept whatever the viewer does
            self.stream.drop(f"streaming the end of {flight.scenario.name} failed ({type(e).__name__})")

    def _finish(self, flight) -> None:
        if self.log is not None and not self.stream.gone and self.sent < len(flight.frame):
            cols = {name: flight.frame[name].to_numpy()[self.sent:] for name in flight.frame.columns}
            self.log.rows(cols)
            self.sent = len(flight.frame)
        if self.log is not None and self.own_stream and not self.stream.gone:
            sc = flight.scenario
            self.log.end(legend(sc, [(sc.controller.label, 0)], status_line(flight)))
        if self.own_stream:
            self.stream.close(f"before the end of {flight.scenario.name}")


class LiveRuns:
    """run's and check's flights: a recording each, with the flight's blueprint. Picklable (check --jobs workers)."""

    def __init__(self, target: LiveTarget):
        self.target = target

    def flight(self, scenario) -> LiveFlight:
        return LiveFlight(self.target, scenario)

    def finished(self, flight, live: LiveFlight) -> None:
        live.finish(flight)


class LiveComparison:
    """compare's flights into one recording, /<scenario>/<law>/..., its blueprint grown as each flight starts."""

    def __init__(self, target: LiveTarget, laws: list[str]):
        self.target, self.laws = target, laws
        self.stream = _Stream(target, f"comparison-{time.strftime('%H%M%S')}", None)
        self.flights: dict[str, list[tuple[str, list]]] = {}  # scenario -> (law, panels) as they started
        self.done: list = []

    def flight(self, scenario) -> LiveFlight:
        law = scenario.controller.law
        return LiveFlight(self.target, scenario, self.stream, f"/{scenario.name}/{law}", law, self.laws.index(law),
                          on_start=lambda live, loop, cols: self._started(live, loop, cols, law))

    def _started(self, live: LiveFlight, loop, cols, law: str) -> None:
        sc, rec = live.scenario, self.stream.rec
        if sc.name not in self.flights:
            self.flights[sc.name] = []
            rec.log(f"/{sc.name}", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
            log_desired(rec, f"/{sc.name}", sc, loop.path, loop.v_ref, float(cols["h_m"][0]))
        self.flights[sc.name].append((law, [p for p, _ in live.log.panels]))
        names = list(self.flights)
        rec.send_blueprint(comparison_blueprint(
            names, {n: [law for law, _ in self.flights[n]] for n in names},
            {n: list(dict.fromkeys(p for _, panels in self.flights[n] for p in panels)) for n in names}))

    def finished(self, flight, live: LiveFlight) -> None:
        live.finish(flight)
        sc = flight.scenario
        self.done.append((sc.controller.law, sc.name, status_line(flight)))  # not the flight: compare holds none
        if not self.stream.gone:
            mine = [(lw, line) for lw, name, line in self.done if name == sc.name]
            status = "\n".join(f"- {lw}: {line}" for lw, line in mine)
            self.stream.rec.log(f"/{sc.name}/legend", rr.TextDocument(
                legend(sc, [(lw, self.laws.index(lw)) for lw, _ in mine], status),
                media_type=rr.MediaType.MARKDOWN), static=True)

    def close(self) -> None:
        self.stream.close("before the comparison's end")


MAX_TRACKS = 2000  # then only their metrics (a viewer slows down with tens of thousands of entities)


class LiveSweep:
    """A sweep's finished flights as they arrive: each track coloured by outcome, its metrics against its index."""

    def __init__(self, target: LiveTarget, title: str):
        self.stream = _Stream(target, "sweep", sweep_blueprint())
        self.tracks = 0
        rec = self.stream.rec
        rec.log("/world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        log_sweep_styles(rec, title)

    def add(self, row: dict, track: np.ndarray | None) -> None:
        if not self.stream.alive(f"after {self.tracks} flights"):
            return
        rec = self.stream.rec
        kind = outcome(row.get("fault", "none"), bool(row.get("passed")))
        rec.set_time("flight", sequence=int(row["index"]))
        for name, _ in SWEEP_METRICS:
            value = row.get(name)
            if isinstance(value, float) and value == value:
                rec.log(f"/metrics/{name}/{kind}", rr.Scalars(value))
        if track is not None and len(track) > 1 and self.tracks < MAX_TRACKS:
            self.tracks += 1
            pts = np.column_stack([track[:, 1], track[:, 0], track[:, 2]]).astype(np.float32)  # NED + h -> ENU
            colour = [OUTCOME_COLOURS[kind]]
            rec.log(f"/world/flights/{row['index']:06d}", rr.LineStrips3D([pts], colors=colour, radii=[UI_LINE]),
                    static=True)
            rec.log(f"/top/flights/{row['index']:06d}", rr.LineStrips2D([top(pts)], colors=colour, radii=[UI_LINE]),
                    static=True)

    def close(self) -> None:
        self.stream.close("before the sweep's end")
