"""Flight metrics from the recorded time series (metrics.json, `fwjsb check`, the expect blocks).

Every law gets these, computed the same way: the tracking metrics from the recorded position and the path's
geometry (the signed distance to the closest point of the path, the `cross_track_m` column:
fwjsb.core.paths.track_errors),
not from a law's own error estimate. A law adds its own figures (Controller.flight_metrics: the paper's law reports
its errors at the virtual particle, omega's chattering and the Lyapunov function's rises).

Tracking metrics count from `after_s` on (the scenario's expect.after_s): the approach to the path is
a transient, the tracking after it is what a bound should hold.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # only named in a signature: the CLI imports this module before it knows it needs pandas
    import pandas as pd

from fwjsb.core.numerics import max_abs, rms

METRIC_NAMES = [
    "cross_track_rms_m", "cross_track_max_m",
    "airspeed_rms_mps", "airspeed_min_mps", "stall_margin_min", "gamma_rms_rad", "altitude_change_m",
    "altitude_min_m", "altitude_rms_m", "settling_time_s", "bank_saturation_fraction", "throttle_saturation_fraction",
    "throttle_variation_per_s", "aileron_variation_per_s", "bank_weave_deg", "cross_track_weave_m",
    "path_speed_mps", "alpha_max_deg", "beta_max_deg", "steps", "sim_time_s", "wall_time_s",
    "band_entry_time_s", "time_in_band_fraction", "band_excursions",
    "energy_wh", "power_mean_w", "power_max_w", "current_max_a", "load_factor_max", "load_factor_min",
]
# the metrics of the samples from after_s on: nan for a flight that ends before after_s
COUNTED_FROM_AFTER_S = ("cross_track_rms_m", "cross_track_max_m", "airspeed_rms_mps", "gamma_rms_rad",
                        "altitude_rms_m", "bank_saturation_fraction", "throttle_saturation_fraction", "path_speed_mps",
                        "time_in_band_fraction", "bank_weave_deg", "cross_track_weave_m")
SETTLE_BAND_M = 2.0  # default band of |e_d| for settling (ExpectSpec.settle_band_m)
# A weave is what oscillates faster than this (weave_amplitude). Measured on the shipped flights and the baselines on
# them (docs/laws.md, "A weave is a result"): every path here asks its bank to change at its lap period and the
# first harmonics (10-30 s), while the loops' limit cycles sit at 2-3 s (l1_tecs on the figure-eight 2.3 s, the
# paper's law as printed on the circle 2.4-2.8 s).
WEAVE_PERIOD_MAX_S = 4.0
WEAVE_METRICS = ("bank_weave_deg", "cross_track_weave_m")  # the metrics weave_amplitude gives


def _variation_per_s(x: np.ndarray, duration: float) -> float:
    """Total variation per second (sum of |steps| / duration): how busy a command is (control effort)."""
    if duration <= 0 or x.size < 2 or not np.isfinite(x).all():
        return math.nan
    return float(np.sum(np.abs(np.diff(x))) / duration)


def weave_amplitude(x: np.ndarray, dt: float) -> float:
    """The sustained oscillation in `x` faster than WEAVE_PERIOD_MAX_S: the amplitude of the sinusoid with the RMS of
    x's content at periods shorter than that (its Fourier components below 1 / WEAVE_PERIOD_MAX_S removed, the mean
    among them). A limit cycle that lasts the window shows at its amplitude; a single transient of the same size is
    diluted by the time it lasts; turbulence shows as the broadband motion it causes (1-4 deg of bank in moderate
    turbulence on the 40 m circle). NaN when the window holds less than one such period or x is not finite."""
    if x.size < 2 or not dt > 0 or x.size * dt < WEAVE_PERIOD_MAX_S or not np.isfinite(x).all():
        return math.nan
    spectrum = np.fft.rfft(x - np.mean(x))
    spectrum[np.fft.rfftfreq(x.size, dt) < 1.0 / WEAVE_PERIOD_MAX_S] = 0.0
    return math.sqrt(2.0) * float(np.std(np.fft.irfft(spectrum, x.size)))


def band_metrics(t: np.ndarray, error: np.ndarray, band: float, after_s: float) -> dict:
    """How |error| sits in a band, as control engineers count it.

    settling_time_s: the first time after which |error| stays inside the band to the end of the flight (0 if it
    never leaves it; NaN if the flight ends outside). One late gust excursion moves it to after that excursion,
    by definition, so gusty flights also get band_entry_time_s (the first time inside), time_in_band_fraction
    (of the samples from after_s on) and band_excursions (exits from the band after the first entry).
    """
    inside = np.abs(error) <= band
    if len(t) == 0:
        return {"settling_time_s": math.nan, "band_entry_time_s": math.nan, "time_in_band_fraction": math.nan,
                "band_excursions": 0, "settle_band_m": band}
    outside = np.nonzero(~inside)[0]
    if outside.size == 0:
        settling = float(t[0])
    elif outside[-1] + 1 < len(t):
        settling = float(t[outside[-1] + 1])
    else:
        settling = math.nan  # ends outside: never settled
    entries = np.nonzero(inside)[0]
    entry = float(t[entries[0]]) if entries.size else math.nan
    after_entry = inside[entries[0]:] if entries.size else inside[:0]
    excursions = int(np.sum(after_entry[:-1] & ~after_entry[1:]))
    late = inside[t >= after_s]
    return {"settling_time_s": settling, "band_entry_time_s": entry,
            "time_in_band_fraction": float(np.mean(late)) if late.size else math.nan,
            "band_excursions": excursions, "settle_band_m": band}


def power_metrics(t: np.ndarray, power_w: np.ndarray, current_a: np.ndarray, load_factor: np.ndarray) -> dict:
    """Electrical energy drawn from the battery (trapezoid over the recorded power where positive, Wh), power,
    current and load-factor extremes. JSBSim's motor current (V - rpm / Kv) / R turns negative when the propeller
    drives the motor (throttle cut at speed): power_w keeps that sign; energy_wh counts only what is drawn, as a
    hobby ESC without regenerative braking does."""
    finite = np.isfinite(power_w)
    drawn = np.maximum(power_w, 0.0)  # a braking motor (negative power) is not counted as charging the battery
    energy = (float(np.sum(0.5 * (drawn[1:] + drawn[:-1]) * np.diff(t))) / 3600.0
              if len(t) > 1 and finite.all() else math.nan)
    return {
        "energy_wh": energy,
        "power_mean_w": float(np.mean(power_w)) if power_w.size and finite.all() else math.nan,
        "power_max_w": float(np.max(power_w)) if power_w.size and finite.all() else math.nan,
        "current_max_a": float(np.max(current_a)) if current_a.size and np.isfinite(current_a).all() else math.nan,
        "load_factor_max": float(np.max(load_factor)) if load_factor.size else math.nan,
        "load_factor_min": float(np.min(load_factor)) if load_factor.size else math.nan,
    }


def path_speed_mps(t: np.ndarray, s: np.ndarray, late: np.ndarray, closed_length_m: float | None) -> float:
    """The mean speed of the closest point along the path after the settling window: how fast the flight gets round.
    A cross-track error alone does not show an airplane that holds the path but stands still on it (flying into a
    wind as strong as its airspeed). On a closed path the arc length is unwrapped across the start (a step moves the
    closest point far less than half the path)."""
    idx = np.flatnonzero(late)
    if idx.size < 2 or not t[idx[-1]] > t[idx[0]]:
        return math.nan
    ds = np.diff(s[idx])
    if closed_length_m:
        ds = (ds + 0.5 * closed_length_m) % closed_length_m - 0.5 * closed_length_m
    return float(np.sum(ds) / (t[idx[-1]] - t[idx[0]]))


class _Columns:
    """A frame's or a mapping's columns as numpy arrays, each looked up once."""

    def __init__(self, source):
        self._source, self._arrays = source, {}

    def __getitem__(self, name: str) -> np.ndarray:
        if name not in self._arrays:
            self._arrays[name] = np.asarray(self._source[name], dtype=float)
        return self._arrays[name]


def compute_metrics(df: Mapping[str, np.ndarray] | pd.DataFrame, after_s: float, bank_limit_rad: float,
                    stall_speed_mps: float, throttle_limits: tuple[float, float] | None, wall_time_s: float,
                    settle_band_m: float = SETTLE_BAND_M, last_row_flown: bool = True,
                    altitude_ref_m: np.ndarray | None = None, closed_length_m: float | None = None) -> dict:
    """Metrics of a recorded flight. last_row_flown: False when the flight ended on its last row without flying
    the guidance step after it (path_complete): then the flight lasted t[-1] - t[0], not one step more.
    altitude_ref_m: the altitude the flight is to hold at each row (altitude_rms_m;
    fwjsb.control.references.altitude_demand_m); None: its starting altitude. closed_length_m: the path's length when
    it is closed (path_speed_mps unwraps its arc length), None for an open path. `df`: the recorded columns, a frame
    or a mapping of arrays (the loop passes the recorder's arrays: a frame's column lookups cost ~20 us each)."""
    df = _Columns(df)
    t = df["t_s"]
    late = t >= after_s
    e_d = df["cross_track_m"]
    v = df["airspeed_mps"]
    v_ref = df["airspeed_ref_mps"]
    h = df["h_m"]
    dt = float(np.median(np.diff(t))) if len(t) > 1 else math.nan
    duration = float(t[-1] - t[0] + (dt if last_row_flown else 0.0)) if len(t) > 1 else 0.0
    bank_sat = np.abs(df["phi_cmd_rad"][late]) >= bank_limit_rad * 0.999
    has_bank = bool(np.isfinite(df["phi_cmd_rad"]).any())  # the point-mass plant has no bank
    h_ref = altitude_ref_m if altitude_ref_m is not None else (h[0] if h.size else math.nan)
    m = {
        "after_s": after_s,
        "cross_track_rms_m": rms(e_d[late]),
        "cross_track_max_m": max_abs(e_d[late]),
        "airspeed_rms_mps": rms((v - v_ref)[late]),
        "airspeed_min_mps": float(np.min(v)) if v.size else math.nan,
        "stall_margin_min": float(np.min(v) / stall_speed_mps) if v.size else math.nan,
        "gamma_rms_rad": rms((df["gamma_rad"] - df["gamma_ref_rad"])[late]),
        "altitude_change_m": float(h[-1] - h[0]) if len(t) else math.nan,
        "altitude_min_m": float(np.min(h)) if len(t) else math.nan,
        "altitude_rms_m": rms((h - h_ref)[late]),
        "bank_saturation_fraction": float(np.mean(bank_sat)) if has_bank and bank_sat.size else math.nan,
        "throttle_saturation_fraction": math.nan,
        "throttle_variation_per_s": _variation_per_s(df["throttle"], duration),
        "aileron_variation_per_s": _variation_per_s(df["aileron"], duration),
        "bank_weave_deg": (math.degrees(weave_amplitude(df["phi_rad"][late], dt)) if has_bank else math.nan),
        "cross_track_weave_m": weave_amplitude(e_d[late], dt),
        "path_speed_mps": path_speed_mps(t, df["path_s_m"], late, closed_length_m),
        "alpha_max_deg": math.degrees(max_abs(df["alpha_rad"])),
        "beta_max_deg": math.degrees(max_abs(df["beta_rad"])),
        "steps": int(len(t)),
        "sim_time_s": duration,
        "wall_time_s": wall_time_s,
        **band_metrics(t, e_d, settle_band_m, after_s),
        **power_metrics(t, df["power_w"], df["current_a"], df["load_factor"]),
    }
    if throttle_limits is not None:
        thr = df["throttle"][late]
        lo, hi = throttle_limits
        pinned = (thr <= lo + 1e-6) | (thr >= hi - 1e-6)
        m["throttle_saturation_fraction"] = float(np.mean(pinned)) if thr.size else math.nan
    return m


def check_expectations(metrics: dict, fault: str | None, expect) -> list[tuple[str, str, float | str, bool]]:
    """Rows (metric, bound, value, passed) for an expect block."""
    rows = []
    for name, bound in (expect.max or {}).items():
        value = metrics.get(name, math.nan)
        rows.append((name, f"<= {bound:g}", value, bool(value <= bound)))
    for name, bound in (expect.min or {}).items():
        value = metrics.get(name, math.nan)
        rows.append((name, f">= {bound:g}", value, bool(value >= bound)))
    expected = expect.fault
    rows.append(("fault", str(expected) if expected else "none", fault or "none", (fault or None) == expected))
    return rows
