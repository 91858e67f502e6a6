"""Every flight in the Rerun viewer: columnar logging into a .rrd with a blueprint that opens ready to read.

One RecordingStream per flight (no global state). The whole time series is sent with `send_columns` in
chunks of `CHUNK_ROWS` rows: never one `rr.log` per step per channel (that costs ~100x more).
World view in ENU (east, north, up): the desired path (green), the flown path (blue) and the airplane as
a small wireframe posed by (phi, theta, psi) along the time line; the top view has north up.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
import pandas as pd
import rerun as rr
import rerun.blueprint as rrb

CHUNK_ROWS = 4096
FLUSH_CHUNKS = 8  # 32k rows (~14 min of flight at 40 Hz) between flushes
FLUSH_TIMEOUT_S = 20.0  # a flush holds at most 32k rows (~13 MB, well under a second); this late, it has failed
RRD_BYTES_PER_ROW = 400  # measured: 155 MB for 432k rows (README, scaling); checked against free space first


class RrdWriteError(OSError):
    """flight.rrd could not be written (disk full, I/O error, a write that never ended)."""

# Telemetry panels: entity -> (series names, columns, scale). Angles are shown in degrees.
DEG = 180.0 / math.pi
PANELS = {
    "airspeed": (("v", "v_d"), ("airspeed_mps", "airspeed_ref_mps"), 1.0),
    "thrust": (("T command", "T measured"), ("thrust_cmd_n", "thrust_n"), 1.0),
    "angles": (("alpha", "gamma", "theta", "theta_d"), ("alpha_rad", "gamma_rad", "theta_rad", "theta_cmd_rad"), DEG),
    "tau": (("tau",), ("tau_cmd_n_m",), 1.0),
    "omega": (("omega",), ("omega_cmd_rad_s",), 1.0),
    "cross_track": (("cross-track",), ("cross_track_m",), 1.0),  # to the path's closest point: every law's
    "errors": (("e_s", "e_d"), ("e_s_m", "e_d_m"), 1.0),  # the paper's, at its virtual particle
    "bank": (("phi", "phi_cmd"), ("phi_rad", "phi_cmd_rad"), DEG),
    "actuators": (("throttle", "elevator", "aileron", "rudder"), ("throttle", "elevator", "aileron", "rudder"), 1.0),
    "lyapunov": (("V",), ("lyapunov_v",), 1.0),
}  # a panel whose columns a law does not record is left out of its flight


def _enu(x_north, y_east, h):
    return np.column_stack([y_east, x_north, h]).astype(np.float32)


def _airplane_wireframe(span_m: float = 2.0) -> list[np.ndarray]:
    """A stick airplane in body axes (x forward, y right, z down), scaled 3x so it shows at path scale."""
    k = 3.0 * span_m / 2.0
    b = np.array
    return [k * b([[0.4, 0, 0], [-0.9, 0, 0]]),  # fuselage
            k * b([[0.05, -1, 0], [0.15, 0, 0], [0.05, 1, 0]]),  # wing (slight sweep for orientation)
            k * b([[-0.8, -0.3, 0], [-0.8, 0.3, 0]]),  # tailplane
            k * b([[-0.8, 0, 0], [-0.9, 0, -0.3]])]  # fin (up = -z)


def _quaternions_enu_from_euler(phi, theta, psi) -> np.ndarray:
    """xyzw quaternions rotating body axes into ENU, for arrays of Euler angles (ZYX, NED)."""
    cph, sph = np.cos(phi), np.sin(phi)
    cth, sth = np.cos(theta), np.sin(theta)
    cps, sps = np.cos(psi), np.sin(psi)
    n = len(phi)
    r = np.empty((n, 3, 3))
    r[:, 0, 0] = cth * cps
    r[:, 0, 1] = sph * sth * cps - cph * sps
    r[:, 0, 2] = cph * sth * cps + sph * sps
    r[:, 1, 0] = cth * sps
    r[:, 1, 1] = sph * sth * sps + cph * cps
    r[:, 1, 2] = cph * sth * sps - sph * cps
    r[:, 2, 0] = -sth
    r[:, 2, 1] = sph * cth
    r[:, 2, 2] = cph * cth
    ned_to_enu = np.array([[0.0, 1, 0], [1, 0, 0], [0, 0, -1]])
    m = ned_to_enu @ r  # body -> ENU; body points are also given in body axes (x fwd, y right, z down)
    return _matrix_to_quaternion(m)


def _matrix_to_quaternion(m: np.ndarray) -> np.ndarray:
    """xyzw quaternions of rotation matrices (Shepperd's method: robust at 180 deg, where w -> 0)."""
    n = len(m)
    q = np.empty((n, 4))
    tr = m[:, 0, 0] + m[:, 1, 1] + m[:, 2, 2]
    diag = np.stack([tr, m[:, 0, 0], m[:, 1, 1], m[:, 2, 2]], axis=1)
    pick = np.argmax(diag, axis=1)  # the largest of 4w^2-1, 4x^2-1, ... is computed directly
    for k in range(4):
        i = pick == k
        if not i.any():
            continue
        a = m[i]
        if k == 0:
            s = 2.0 * np.sqrt(1.0 + tr[i])
            q[i] = np.stack([(a[:, 2, 1] - a[:, 1, 2]) / s, (a[:, 0, 2] - a[:, 2, 0]) / s,
                             (a[:, 1, 0] - a[:, 0, 1]) / s, 0.25 * s], axis=1)
        elif k == 1:
            s = 2.0 * np.sqrt(1.0 + a[:, 0, 0] - a[:, 1, 1] - a[:, 2, 2])
            q[i] = np.stack([0.25 * s, (a[:, 0, 1] + a[:, 1, 0]) / s, (a[:, 0, 2] + a[:, 2, 0]) / s,
                             (a[:, 2, 1] - a[:, 1, 2]) / s], axis=1)
        elif k == 2:
            s = 2.0 * np.sqrt(1.0 + a[:, 1, 1] - a[:, 0, 0] - a[:, 2, 2])
            q[i] = np.stack([(a[:, 0, 1] + a[:, 1, 0]) / s, 0.25 * s, (a[:, 1, 2] + a[:, 2, 1]) / s,
                             (a[:, 0, 2] - a[:, 2, 0]) / s], axis=1)
        else:
            s = 2.0 * np.sqrt(1.0 + a[:, 2, 2] - a[:, 0, 0] - a[:, 1, 1])
            q[i] = np.stack([(a[:, 0, 2] + a[:, 2, 0]) / s, (a[:, 1, 2] + a[:, 2, 1]) / s, 0.25 * s,
                             (a[:, 1, 0] - a[:, 0, 1]) / s], axis=1)
    return (q / np.linalg.norm(q, axis=1, keepdims=True)).astype(np.float32)


def blueprint(panels=PANELS) -> rrb.Blueprint:
    series = [rrb.TimeSeriesView(origin=f"/telemetry/{name}", name=name) for name in panels]
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(rrb.Spatial3DView(origin="/world", name="3D"),
                         rrb.Spatial2DView(origin="/top", name="top view (north up)"), row_shares=[3, 2]),
            rrb.Grid(*series),
            column_shares=[2, 3],
        ),
        collapse_panels=True,
    )


def comparison_blueprint(scenarios: list[str], laws: list[str], panels: list[str]) -> rrb.Blueprint:
    """One tab per scenario: its laws' flights overlaid in 3D and in the top view, each panel with every law."""
    tabs = []
    for sc in scenarios:
        series = [rrb.TimeSeriesView(origin=f"/{sc}", name=name,
                                     contents=[f"/{sc}/{law}/telemetry/{name}/**" for law in laws])
                  for name in panels]
        tabs.append(rrb.Horizontal(
            rrb.Vertical(rrb.Spatial3DView(origin=f"/{sc}", name=f"{sc}: 3D",
                                           contents=[f"/{sc}/world/**"] + [f"/{sc}/{law}/world/**" for law in laws]),
                         rrb.Spatial2DView(origin=f"/{sc}", name="top view (north up)",
                                           contents=[f"/{sc}/top/**"] + [f"/{sc}/{law}/top/**" for law in laws]),
                         row_shares=[3, 2]),
            rrb.Grid(*series), column_shares=[2, 3], name=sc))
    return rrb.Blueprint(rrb.Tabs(*tabs), collapse_panels=True)


def _top(enu: np.ndarray) -> np.ndarray:
    """ENU points -> the top view's 2D points (x east, y down the screen = south: north up)."""
    return np.column_stack([enu[:, 0], -enu[:, 1]])


def _check_space(path: Path, rows: int) -> None:
    need = RRD_BYTES_PER_ROW * rows + 1_000_000
    free = _free_bytes(path.parent)
    if free is not None and free < 1.5 * need:
        raise RrdWriteError(f"{free / 1e6:.1f} MB free at {path.parent}, {path.name} needs about {need / 1e6:.1f} MB")


def write_rrd(path: Path, name: str, frame: pd.DataFrame, desired_path: np.ndarray, altitude_m: float) -> None:
    """Write one flight to `path` (.rrd), readable by `rerun path` and rerun.chunk.RrdReader.

    Raises RrdWriteError in bounded time when the write fails. Rerun writes from its own threads and, on a full
    disk, they block forever (so would disconnect() and the interpreter's exit): so free space is checked
    first, every flush has a timeout, and after a failed write the caller must leave with os._exit
    (`abandoned_streams` says whether one is left).
    """
    _check_space(path, len(frame))
    rec = rr.RecordingStream(application_id="fwjsb", recording_id=name)
    rec.save(str(path), default_blueprint=blueprint(_panels_of(frame)))
    rec.log("/world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    _log_desired(rec, "", desired_path, altitude_m)
    _log_flight(rec, "", frame, [40, 120, 230], path)
    _flush(rec, path)
    rec.disconnect()


LAW_COLOURS = ([40, 120, 230], [230, 120, 30], [150, 60, 200], [30, 170, 170], [200, 50, 90])


def write_comparison_rrd(path: Path, flights: dict[tuple[str, str], tuple[pd.DataFrame, np.ndarray, float]]) -> None:
    """Several flights in one recording, on one timeline: /<scenario>/<law>/... for each (scenario, law), the
    scenario's desired path at /<scenario>/world and /<scenario>/top, so the viewer overlays the laws."""
    _check_space(path, sum(len(frame) for frame, _, _ in flights.values()))
    scenarios = list(dict.fromkeys(sc for sc, _ in flights))
    laws = list(dict.fromkeys(law for _, law in flights))
    panels = list(dict.fromkeys(p for frame, _, _ in flights.values() for p in _panels_of(frame)))
    rec = rr.RecordingStream(application_id="fwjsb", recording_id="comparison")
    rec.save(str(path), default_blueprint=comparison_blueprint(scenarios, laws, panels))
    for sc in scenarios:
        rec.log(f"/{sc}", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    for (sc, law), (frame, desired, altitude) in flights.items():
        if law == laws[0]:
            _log_desired(rec, f"/{sc}", desired, altitude)
        _log_flight(rec, f"/{sc}/{law}", frame, LAW_COLOURS[laws.index(law) % len(LAW_COLOURS)], path)
    _flush(rec, path)
    rec.disconnect()


def _panels_of(frame: pd.DataFrame) -> dict:
    """The panels whose columns this flight has (the paper's errors and V only on its law's flights)."""
    return {name: spec for name, spec in PANELS.items() if all(c in frame for c in spec[1])}


def _log_desired(rec, prefix: str, desired_path: np.ndarray, altitude_m: float) -> None:
    desired = _enu(desired_path[:, 0], desired_path[:, 1], np.full(len(desired_path), altitude_m))
    green = [[60, 200, 60]]
    rec.log(f"{prefix}/world/desired_path", rr.LineStrips3D([desired], colors=green), static=True)
    rec.log(f"{prefix}/top/desired_path", rr.LineStrips2D([_top(desired)], colors=green), static=True)


def _log_flight(rec, prefix: str, frame: pd.DataFrame, colour: list[int], path: Path) -> None:
    """One flight's path, airplane and telemetry under `prefix` (world/, top/, telemetry/)."""
    flown = _enu(frame["x_m"].to_numpy(), frame["y_m"].to_numpy(), frame["h_m"].to_numpy())
    euler = (frame["phi_rad"].to_numpy(), frame["theta_rad"].to_numpy(), frame["psi_rad"].to_numpy())
    rec.log(f"{prefix}/world/flown_path", rr.LineStrips3D([flown], colors=[colour]), static=True)
    rec.log(f"{prefix}/top/flown_path", rr.LineStrips2D([_top(flown)], colors=[colour]), static=True)
    rec.log(f"{prefix}/world/airplane/shape", rr.LineStrips3D(_airplane_wireframe(), colors=[[230, 80, 40]]),
            static=True)
    panels_here = _panels_of(frame)
    for name_, (labels, _, _) in panels_here.items():
        rec.log(f"{prefix}/telemetry/{name_}", rr.SeriesLines(names=list(labels)), static=True)
    t = frame["t_s"].to_numpy()
    # The DataFrame is indexed once per column (per chunk it cost half of the write). Poses and panels are built
    # a chunk at a time and the stream is flushed every FLUSH_CHUNKS chunks, so that a long flight's .rrd never
    # sits in memory whole (a 1-hour flight recorded at 120 Hz took up to 165 MB more without it).
    panels = {name_: ([frame[c].to_numpy() for c in cols], scale) for name_, (_, cols, scale) in panels_here.items()}
    for k, lo in enumerate(range(0, len(t), CHUNK_ROWS)):
        rows = slice(lo, lo + CHUNK_ROWS)
        times = [rr.TimeColumn("sim_time", duration=t[rows])]
        pos = flown[rows]
        pose = _quaternions_enu_from_euler(*(angle[rows] for angle in euler))
        rec.send_columns(f"{prefix}/world/airplane", indexes=times,
                         columns=rr.Transform3D.columns(translation=pos, quaternion=pose))
        rec.send_columns(f"{prefix}/top/airplane", indexes=times,
                         columns=rr.Points2D.columns(positions=_top(pos)).partition([1] * len(pos)))
        for name_, (columns, scale) in panels.items():
            values = np.column_stack([c[rows] for c in columns]) * scale
            rec.send_columns(f"{prefix}/telemetry/{name_}", indexes=times, columns=rr.Scalars.columns(scalars=values))
        if k % FLUSH_CHUNKS == FLUSH_CHUNKS - 1:
            _flush(rec, path)


abandoned_streams: list = []  # recordings whose writer threads are stuck: never disconnected, never collected


def _flush(rec, path: Path) -> None:
    try:
        rec.flush(timeout_sec=FLUSH_TIMEOUT_S)
    except RuntimeError:  # "Flush timed out": the writer thread is stuck (seen on a full disk)
        abandoned_streams.append(rec)
        raise RrdWriteError(f"writing {path.name} did not finish within {FLUSH_TIMEOUT_S:g} s (disk full or "
                            "I/O error)") from None


def _free_bytes(folder: Path) -> int | None:
    try:
        st = os.statvfs(folder)
    except (OSError, AttributeError):
        return None
    return st.f_bavail * st.f_frsize
