"""docs/sensors.md's navigation-filter tables: each preset's estimate errors with the filter and with the fill-in, and
the filter's consistency (its NEES over 20 seeds).

    python -m tools.nav_filter_table           # fly them (~1 min) and print
    python -m tools.nav_filter_table --write   # and rewrite docs/sensors.md's blocks
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

from fwjsb.core.resources import SCENARIO_DIR
from fwjsb.flight.loop import FlightLoop, run
from fwjsb.outputs.markdown import replace_block
from fwjsb.scenario.loader import load_scenario
from fwjsb.sensors.models import filter_errors

DOC = Path(__file__).resolve().parents[1] / "docs" / "sensors.md"
SCENARIO = SCENARIO_DIR / "circle-r40-wind-3mps.yaml"
PRESETS = ("px4_sih", "px4_gazebo", "ardupilot_sitl")
SETTLED_S = 20.0  # after the start's own errors (drawn from the filter's initial covariance) have gone


def _rms(x) -> float:
    return float(np.sqrt(np.mean(np.square(x))))


def error_table() -> str:
    out = ["| preset | estimator | roll RMS / max (deg) | pitch RMS / max (deg) | heading RMS (deg) | position RMS "
           "(m) | velocity RMS (m/s) | wind error RMS (m/s) | cross-track RMS (m) |",
           "|---|---|---|---|---:|---:|---:|---:|---:|"]
    for preset in PRESETS:
        for estimator in ("ekf", "fill_in"):
            flight = run(load_scenario(SCENARIO, [f"sensors={{preset: {preset}, estimator: {estimator}}}"]))
            df = flight.frame.query(f"t_s > {SETTLED_S}")
            roll, pitch, yaw = (np.degrees(df[f"{c}_meas"] - df[c]) for c in ("phi_rad", "theta_rad", "psi_rad"))
            pos = np.hypot(df.x_m_meas - df.x_m, df.y_m_meas - df.y_m)
            vel = df.ground_speed_mps_meas - df.ground_speed_mps
            wind = flight.scenario.environment.wind_vector_ned_mps
            wind_err = (_rms(np.hypot(df.nav_wind_north_mps - wind[0], df.nav_wind_east_mps - wind[1]))
                        if "nav_wind_north_mps" in df else math.nan)
            wind_cell = "truth" if math.isnan(wind_err) else f"{wind_err:.3f}"
            out.append(f"| {preset} | {estimator} | {_rms(roll):.3f} / {roll.abs().max():.2f} | {_rms(pitch):.3f} / "
                       f"{pitch.abs().max():.2f} | {_rms(yaw):.3f} | {_rms(pos):.3f} | {_rms(vel):.3f} | {wind_cell} | "
                       f"{flight.metrics['cross_track_rms_m']:.3f} |")
    return "\n".join(out)


def anees_samples(path: Path, sets: list[str], seeds: int = 20, duration_s: float = 30.0,
                  every: int = 8) -> np.ndarray:
    """The average NEES over the seeds of attitude, velocity and position (3 dof each: 3 when consistent) on PX4
    SIH's sensors, at every `every` guidance steps from 5 s on: an array (samples, 3)."""
    runs = []
    for seed in range(1, seeds + 1):
        loop = FlightLoop(load_scenario(path, [f"sensors={{preset: px4_sih, seed: {seed}}}",
                                               f"duration_s={duration_s}", *sets]))
        loop.reset()
        rows, k = [], 0
        while not loop.done:
            st, _ = loop.observe()
            f = loop.sensors.filter
            if k % every == 0 and st.t_s >= 5.0:
                rows.append([float(e @ np.linalg.solve(f.P[s, s], e)) for e, s in zip(
                    filter_errors(st, f), (slice(0, 3), slice(3, 6), slice(6, 9)), strict=True)])
            loop.step()
            k += 1
        runs.append(rows)
    return np.mean(np.array(runs), axis=0)


def anees(sets: list[str]) -> tuple[float, float, float]:
    """anees_samples on the R = 40 m calm circle, averaged over time."""
    return tuple(float(x) for x in anees_samples(SCENARIO_DIR / "circle-r40-calm.yaml", sets).mean(axis=0))


def consistency_table() -> str:
    out = ["| PX4 SIH's sensors, R = 40 m circle, 20 seeds | attitude | velocity | position |", "|---|---:|---:|---:|"]
    for name, sets in (("GPS errors made white", ["sensors.overrides={gps_pos_tau_s: 0, gps_vel_tau_s: 0}"]),
                       ("GPS errors as SensorGpsSim's (Markov)", [])):
        out.append(f"| {name} | " + " | ".join(f"{x:.2f}" for x in anees(sets)) + " |")
    return "\n".join(out) + "\n\n(3 is consistent; the 95 % band of a 20-seed average is 2.02-4.17.)"


def main(argv: list[str]) -> None:
    errors, nees = error_table(), consistency_table()
    print(errors, "", nees, sep="\n")
    if "--write" in argv:
        for name, body in (("nav-errors", errors), ("nav-nees", nees)):
            print(("updated " if replace_block(DOC, name, body) else "unchanged ") + f"{DOC} ({name})")


if __name__ == "__main__":
    main(sys.argv[1:])
