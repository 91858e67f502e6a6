"""Finished flights into .rrd files: flight.rrd (one flight) and comparison.rrd (several laws on several scenarios),
each with the blueprint that opens it ready to read (panels.py), readable by `rerun FILE` and rerun.chunk.RrdReader.

One RecordingStream per file (no global state). Rerun writes from its own threads and, on a full disk, they block
forever (so would disconnect() and the interpreter's exit): free space is checked first, every flush has a timeout,
and after a failed write the caller must leave with os._exit (`abandoned_streams` says whether one is left).
"""

from __future__ import annotations

import os
from pathlib import Path

import rerun as rr

from fwjsb.outputs.viewer.flight_log import CHUNK_ROWS, FlightLog, flight_panels, legend, log_desired
from fwjsb.outputs.viewer.panels import (
    OUTCOME_COLOURS,
    SWEEP_METRICS,
    comparison_blueprint,
    flight_blueprint,
    law_colour,
    outcome,
    sweep_blueprint,
)

FLUSH_CHUNKS = 8  # 32k rows (~14 min of flight at 40 Hz) between flushes
FLUSH_TIMEOUT_S = 20.0  # a flush holds at most 32k rows (~13 MB, well under a second); this late, it has failed
RRD_BYTES_PER_ROW = 1500  # checked against the free space first (measured: benchmarks/step_rate.py, README's scaling)


class RrdWriteError(OSError):
    """An .rrd could not be written (disk full, I/O error, a write that never ended)."""


abandoned_streams: list = []  # recordings whose writer threads are stuck: never disconnected, never collected


def status_line(flight) -> str:
    """How a flight ended, for the legend."""
    m = flight.metrics
    if flight.fault is not None:
        return f"**fault** {flight.fault.name} at {flight.fault.t_s:.2f} s: {flight.fault.detail[:120]}"
    rms = m.get("cross_track_rms_m")
    return f"{flight.status}; cross-track RMS {rms:.3g} m after {m['after_s']:g} s" if rms == rms and rms is not None \
        else flight.status


def log_finished(rec, prefix: str, flight, law: str | None, colour, path: Path, title: str = "") -> FlightLog:
    """A finished flight under `prefix`, in pieces of CHUNK_ROWS rows, flushed every FLUSH_CHUNKS pieces (a long
    flight's recording never sits in memory whole: a 1-hour flight at 120 Hz took up to 165 MB more without it).
    A stored flight (compare's StoredFlight: its series on disk) is read back a piece at a time (its `pieces`)."""
    if hasattr(flight, "pieces"):
        names, pieces = flight.columns, flight.pieces(CHUNK_ROWS)
    else:
        frame = flight.frame
        names = frame.columns
        columns = {name: frame[name].to_numpy() for name in frame.columns}  # indexed once, not per piece
        pieces = ({name: c[lo:lo + CHUNK_ROWS] for name, c in columns.items()}
                  for lo in range(0, len(frame), CHUNK_ROWS))
    log = FlightLog(rec, prefix, flight.scenario, names, law, colour, flight.airspeed_ref_mps)
    log.start(title)
    for k, piece in enumerate(pieces):
        log.rows(piece)
        if k % FLUSH_CHUNKS == FLUSH_CHUNKS - 1:
            flush(rec, path)
    return log


def write_rrd(path: Path, flight) -> None:
    """One flight into `path`; raises RrdWriteError in bounded time when the write fails."""
    _check_space(path, len(flight.frame))
    rec = rr.RecordingStream(application_id="fwjsb", recording_id=flight.scenario.name)
    rec.save(str(path), default_blueprint=flight_blueprint([p for p, _ in _panels(flight)]))
    log_flight_file(rec, flight, path)
    flush(rec, path)
    rec.disconnect()


def log_flight_file(rec, flight, path: Path) -> None:
    """What write_rrd logs, into any stream (the live viewer logs the same, a piece at a time)."""
    sc = flight.scenario
    rec.log("/world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    log_desired(rec, "", sc, flight.path, flight.airspeed_ref_mps, _h0(flight))
    log = log_finished(rec, "", flight, None, law_colour(0), path)  # the legend once, with how the flight ended
    log.end(legend(sc, [(sc.controller.label, 0)], status_line(flight)))


def write_comparison_rrd(path: Path, flights: list[tuple[str, object]]) -> None:
    """Several flights, (law, flight) each, in one recording on one timeline: /<scenario>/<law>/... for each, the
    scenario's desired path at /<scenario>/world and /<scenario>/top, so the viewer overlays the laws. A flight may
    be compare's StoredFlight (its series on disk: `columns`, `rows`, `pieces()`): each is read back as it is
    logged, a piece at a time."""
    stored = [hasattr(f, "pieces") for _, f in flights]
    _check_space(path, sum(f.rows if s else len(f.frame) for (_, f), s in zip(flights, stored, strict=True)))
    laws = list(dict.fromkeys(law for law, _ in flights))  # a law's colour is the same in every scenario
    scenarios = list(dict.fromkeys(flight.scenario.name for _, flight in flights))
    laws_of = {sc: [law for law, f in flights if f.scenario.name == sc] for sc in scenarios}
    columns = [f.columns if s else f.frame.columns for (_, f), s in zip(flights, stored, strict=True)]
    panels_of_scenario = {sc: list(dict.fromkeys(p for (_, f), cols in zip(flights, columns, strict=True)
                                                 if f.scenario.name == sc for p, _ in flight_panels(cols)))
                          for sc in scenarios}
    rec = rr.RecordingStream(application_id="fwjsb", recording_id="comparison")
    rec.save(str(path), default_blueprint=comparison_blueprint(scenarios, laws_of, panels_of_scenario))
    first_of = {}
    for law, flight in flights:
        sc = flight.scenario.name
        if sc not in first_of:
            first_of[sc] = flight
            rec.log(f"/{sc}", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
            log_desired(rec, f"/{sc}", flight.scenario, flight.path, flight.airspeed_ref_mps, _h0(flight))
        log_finished(rec, f"/{sc}/{law}", flight, law, law_colour(laws.index(law)), path)
    for sc, first in first_of.items():
        lines = [f"{law}: {status_line(f)}" for law, f in flights if f.scenario.name == sc]
        rec.log(f"/{sc}/legend", rr.TextDocument(legend(first.scenario, [(law, laws.index(law)) for law in laws_of[sc]],
                                                        "\n".join(f"- {line}" for line in lines)),
                                                 media_type=rr.MediaType.MARKDOWN), static=True)
    flush(rec, path)
    rec.disconnect()


SWEEP_LEGEND = "\n\n- green: met its bounds\n- orange: missed one\n- red: faulted"


def log_sweep_styles(rec, title: str) -> None:
    """A sweep recording's legend and its metric series, one per outcome (the file's and the live view's)."""
    rec.log("/legend", rr.TextDocument(title + SWEEP_LEGEND, media_type=rr.MediaType.MARKDOWN), static=True)
    for name, _ in SWEEP_METRICS:
        for kind, colour in OUTCOME_COLOURS.items():
            rec.log(f"/metrics/{name}/{kind}", rr.SeriesPoints(colors=[colour], names=[kind], marker_sizes=[2.0]),
                    static=True)


def write_sweep_rrd(path: Path, rows, title: str) -> None:
    """A finished sweep's flights (sweep.parquet's rows) in one recording: each metric against the flight's index,
    by outcome, sent as columns (a million flights in seconds, not a log call each)."""
    import numpy as np

    _check_space(path, len(rows) // 20)
    rec = rr.RecordingStream(application_id="fwjsb", recording_id="sweep")
    rec.save(str(path), default_blueprint=sweep_blueprint(tracks=False))
    log_sweep_styles(rec, title)
    kinds = np.array([outcome(f, bool(p)) for f, p in zip(rows["fault"], rows["passed"], strict=True)])
    index = rows["index"].to_numpy().astype(np.int64)
    for name, _ in SWEEP_METRICS:
        if name not in rows:
            continue
        values = rows[name].to_numpy(dtype=float)
        for kind in OUTCOME_COLOURS:
            pick = (kinds == kind) & np.isfinite(values)
            if pick.any():
                rec.send_columns(f"/metrics/{name}/{kind}", indexes=[rr.TimeColumn("flight", sequence=index[pick])],
                                 columns=rr.Scalars.columns(scalars=values[pick]))
    flush(rec, path)
    rec.disconnect()


def _panels(flight):
    return flight_panels(flight.frame.columns)


def _h0(flight) -> float:
    return float(flight.frame["h_m"].iloc[0]) if len(flight.frame) else flight.scenario.initial.altitude_m


def flush(rec, path: Path) -> None:
    try:
        rec.flush(timeout_sec=FLUSH_TIMEOUT_S)
    except RuntimeError:  # "Flush timed out": the writer thread is stuck (seen on a full disk)
        abandoned_streams.append(rec)
        raise RrdWriteError(f"writing {path.name} did not finish within {FLUSH_TIMEOUT_S:g} s (disk full or "
                            "I/O error)") from None


def _check_space(path: Path, rows: int) -> None:
    need = RRD_BYTES_PER_ROW * rows + 1_000_000
    free = _free_bytes(path.parent)
    if free is not None and free < 1.5 * need:
        raise RrdWriteError(f"{free / 1e6:.1f} MB free at {path.parent}, {path.name} needs about {need / 1e6:.1f} MB")


def _free_bytes(folder: Path) -> int | None:
    try:
        st = os.statvfs(folder)
    except (OSError, AttributeError):
        return None
    return st.f_bavail * st.f_frsize
