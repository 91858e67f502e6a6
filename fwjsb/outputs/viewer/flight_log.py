"""One flight's entities in a Rerun recording, logged a piece at a time: the saved .rrd logs the finished flight in
pieces of CHUNK_ROWS rows, the live viewer logs each piece as it is flown, and both give the same entities with the
same values (a piece's values never depend on where the pieces were cut).

Under `prefix` (empty for a single flight, /<scenario>/<law> in a comparison):
- world/: the airplane (a stick model posed by phi, theta, psi, labelled with the law) and the track flown (a point
  per row, shown up to the time cursor); the desired path is the scenario's, at <scenario>/world (flight_log.desired).
- top/: the track seen from above, north up (it ends where the airplane is).
- telemetry/<panel>: one entity per panel of panels.PANELS, a series per column the flight has.
World coordinates are ENU (east, north, up), from the recorded NED (x north, y east, h up).
"""

from __future__ import annotations

import math

import numpy as np
import rerun as rr

from fwjsb.control.references import altitude_demand_m
from fwjsb.outputs.viewer.panels import DESIRED_COLOUR, TIMELINE, law_colour_name, panels_of, series_style

CHUNK_ROWS = 4096  # rows per send_columns when a finished flight is logged (never one rr.log per step: ~100x more)
DESIRED_POINTS_PER_LAP = 720
UI_LINE, UI_TRACK = -1.0, -1.5  # radii in screen points (Rerun: negative), so that a 1 km path reads like a 50 m one


def enu(x_north, y_east, h) -> np.ndarray:
    return np.column_stack([y_east, x_north, h]).astype(np.float32)


def top(points_enu: np.ndarray) -> np.ndarray:
    """ENU points -> the top view's 2D points (x east, y down the screen = south: north up)."""
    return np.column_stack([points_enu[:, 0], -points_enu[:, 1]])


def airplane_wireframe(span_m: float = 2.0) -> list[np.ndarray]:
    """A stick airplane in body axes (x forward, y right, z down), scaled 3x so it shows at path scale."""
    k = 3.0 * span_m / 2.0
    b = np.array
    return [k * b([[0.4, 0, 0], [-0.9, 0, 0]]),  # fuselage
            k * b([[0.05, -1, 0], [0.15, 0, 0], [0.05, 1, 0]]),  # wing (slight sweep for orientation)
            k * b([[-0.8, -0.3, 0], [-0.8, 0.3, 0]]),  # tailplane
            k * b([[-0.8, 0, 0], [-0.9, 0, -0.3]])]  # fin (up = -z)


def quaternions_enu_from_euler(phi, theta, psi) -> np.ndarray:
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


def desired_path_enu(scenario, path, airspeed_ref_mps: float, h0_m: float) -> np.ndarray:
    """The desired path in 3D at the altitude demanded (fwjsb.control.references.altitude_demand_m): flat at a held
    altitude; climbing at gamma_d, a closed path is a helix of the laps flown at the reference airspeed (in still
    air the demand reaches s along the path at t = s / (v_d cos gamma_d)), an open one a ramp."""
    ref = scenario.references
    climbing = ref.altitude_hold_m is None and ref.gamma_deg != 0.0
    length = float(path.length_m)
    gamma = math.radians(ref.gamma_deg)
    flown = airspeed_ref_mps * math.cos(gamma) * scenario.duration_s  # the arc length the demand covers
    total = min(flown, 50 * length) if climbing and path.closed else length  # at most 50 laps drawn
    s = np.linspace(0.0, total, max(2, int(DESIRED_POINTS_PER_LAP * total / length) + 1))
    xy = np.array([path.point(si % length if path.closed else si) for si in s.tolist()])
    t = s / (airspeed_ref_mps * math.cos(gamma)) if airspeed_ref_mps > 0 else np.zeros_like(s)
    h = np.asarray(altitude_demand_m(ref, h0_m, airspeed_ref_mps, t), dtype=float)
    return enu(xy[:, 0], xy[:, 1], h)


def log_desired(rec, prefix: str, scenario, path, airspeed_ref_mps: float, h0_m: float) -> None:
    desired = desired_path_enu(scenario, path, airspeed_ref_mps, h0_m)
    rec.log(f"{prefix}/world/desired_path", rr.LineStrips3D([desired], colors=[DESIRED_COLOUR], radii=[UI_LINE]),
            static=True)
    rec.log(f"{prefix}/top/desired_path", rr.LineStrips2D([top(desired)], colors=[DESIRED_COLOUR], radii=[UI_LINE],
                                                          draw_order=0.0), static=True)


class FlightLog:
    """A flight's entities under `prefix`: start(), then rows(piece) for each piece of rows in order, then end()."""

    def __init__(self, rec, prefix: str, scenario, columns, law: str | None, colour, airspeed_ref_mps: float):
        self.rec, self.prefix, self.scenario = rec, prefix, scenario
        self.law, self.colour = law, list(colour)
        self.v_ref = airspeed_ref_mps
        self.h0 = None  # the first row's altitude: the climbing demand starts there (as in the metrics)
        self._energy = (0.0, math.nan, math.nan)  # Wh so far, the previous row's time and power drawn
        wind = scenario.environment.wind_vector_ned_mps
        self._wind_mean = (float(wind[0]), float(wind[1]))
        self.panels = flight_panels(columns)

    def start(self, title: str) -> None:
        """The static parts: the airplane's shape and label, each panel's series names and colours, the legend."""
        rec, p = self.rec, self.prefix
        label = self.law or ""
        rec.log(f"{p}/world/airplane/shape", rr.LineStrips3D(airplane_wireframe(), colors=[self.colour],
                                                             labels=[label] if label else None), static=True)
        rec.log(f"{p}/world/track", rr.Points3D.from_fields(colors=[self.colour], radii=[UI_TRACK]), static=True)
        rec.log(f"{p}/top/track", rr.Points2D.from_fields(colors=[self.colour], radii=[UI_TRACK], draw_order=10.0),
                static=True)
        for panel, series in self.panels:
            names, colours, widths = series_style(series, self.law, self.colour)
            rec.log(f"{p}/telemetry/{panel.entity}", rr.SeriesLines(names=names, colors=colours, widths=widths),
                    static=True)
        if title:
            rec.log(f"{p}/legend", rr.TextDocument(title, media_type=rr.MediaType.MARKDOWN), static=True)

    def rows(self, cols: dict[str, np.ndarray]) -> None:
        """Log a piece of rows (column name -> array, every column of the flight)."""
        t = cols["t_s"]
        if not len(t):
            return
        if self.h0 is None:
            self.h0 = float(cols["h_m"][0])
        cols = {**cols, **self._derive(cols)}
        rec, p = self.rec, self.prefix
        times = [rr.TimeColumn(TIMELINE, duration=t)]
        pos = enu(cols["x_m"], cols["y_m"], cols["h_m"])
        pose = quaternions_enu_from_euler(cols["phi_rad"], cols["theta_rad"], cols["psi_rad"])
        rec.send_columns(f"{p}/world/airplane", indexes=times,
                         columns=rr.Transform3D.columns(translation=pos, quaternion=pose))
        rec.send_columns(f"{p}/world/track", indexes=times,
                         columns=rr.Points3D.columns(positions=pos).partition([1] * len(pos)))
        rec.send_columns(f"{p}/top/track", indexes=times,
                         columns=rr.Points2D.columns(positions=top(pos)).partition([1] * len(pos)))
        for panel, series in self.panels:
            values = np.column_stack([cols[s.column] for s in series]) * panel.scale
            rec.send_columns(f"{p}/telemetry/{panel.entity}", indexes=times,
                             columns=rr.Scalars.columns(scalars=values))

    def _derive(self, cols: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        """Columns the panels show that no row records, each row from its own row (and the running energy)."""
        t = cols["t_s"]
        out = {"altitude_demand_m": np.asarray(altitude_demand_m(self.scenario.references, self.h0, self.v_ref, t),
                                               dtype=float),
               "wind_north_mean_mps": np.full(len(t), self._wind_mean[0]),
               "wind_east_mean_mps": np.full(len(t), self._wind_mean[1])}
        # the energy drawn so far (trapezoids, braking not counted: metrics.energy_wh's rule), carried across pieces
        drawn = np.maximum(cols["power_w"], 0.0)
        wh, t_prev, d_prev = self._energy
        t_all, d_all = np.concatenate([[t_prev], t]), np.concatenate([[d_prev], drawn])
        steps = 0.5 * (d_all[1:] + d_all[:-1]) * np.diff(t_all) / 3600.0
        if math.isnan(t_prev):
            steps[0] = 0.0
        energy = np.add.accumulate(np.concatenate([[wh], steps]))[1:]  # sequential: the same bits however cut
        self._energy = (float(energy[-1]), float(t[-1]), float(drawn[-1]))
        out["energy_wh"] = energy
        if "x_m_meas" in cols:  # the filter's error, estimate - truth
            out["nav_error_north_m"] = cols["x_m_meas"] - cols["x_m"]
            out["nav_error_east_m"] = cols["y_m_meas"] - cols["y_m"]
            out["nav_error_down_m"] = -(cols["h_m_meas"] - cols["h_m"])
            out["nav_error_roll_rad"] = cols["phi_rad_meas"] - cols["phi_rad"]
            out["nav_error_pitch_rad"] = cols["theta_rad_meas"] - cols["theta_rad"]
            out["nav_error_yaw_rad"] = np.angle(np.exp(1j * (cols["psi_rad_meas"] - cols["psi_rad"])))
        return out

    def end(self, title: str) -> None:
        """The legend again, now with how the flight ended."""
        if title:
            self.rec.log(f"{self.prefix}/legend", rr.TextDocument(title, media_type=rr.MediaType.MARKDOWN),
                         static=True)


def flight_panels(columns) -> list:
    """The panels (with their series) of a flight recording these columns, the derived ones counted."""
    return panels_of(set(columns) | set(_derived_names(columns)))


def _derived_names(columns) -> tuple[str, ...]:
    names = ("altitude_demand_m", "wind_north_mean_mps", "wind_east_mean_mps", "energy_wh")
    if "x_m_meas" in columns:
        names += ("nav_error_north_m", "nav_error_east_m", "nav_error_down_m", "nav_error_roll_rad",
                  "nav_error_pitch_rad", "nav_error_yaw_rad")
    return names


def legend(scenario, laws: list[tuple[str, int]], status: str = "") -> str:
    """The legend's text (markdown): the scenario, each law (its index in the colours) in its colour's name."""
    lines = [f"**{scenario.name}** ({scenario.plant}, {scenario.duration_s:g} s)", ""]
    lines += [f"- {law}: {law_colour_name(k)}" for law, k in laws]
    lines.append("- the desired path: translucent green, at the altitude demanded")
    if status:
        lines += ["", status]
    return "\n".join(lines)
