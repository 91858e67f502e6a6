"""The README's sensor study: every law's tracking against the sensors' noise level and the GPS delay.

    python -m fwjsb.tools.sensor_study           # fly both sweeps on a LocalCluster (~1-2 min), print
    python -m fwjsb.tools.sensor_study --write   # and rewrite README.md's block and docs/sensors/*.png

Both fly scenarios/circle-r40-wind-3mps.yaml (a 40 m circle in a 3 m/s wind) against its expect block, the
library's bounds for that flight (cross-track RMS <= 0.4 m, max <= 0.7 m, bank limit <= 5 %):
- noise: PX4 SIH's figures (fwjsb/sensors.py) times 0 to 2 (sensors.scale), 3 sensor seeds each;
- GPS delay: ArduPilot SITL's figures with the GPS 0 to 300 ms late (sensors.overrides.gps_delay_s), 3 seeds.
The sentences under the tables are written from the numbers: where each law stops meeting the bounds in at least
90 % of the flights.
"""

from __future__ import annotations

import shutil
import sys
import tempfile
from pathlib import Path

import pandas as pd

from fwjsb import sweep, sweep_report
from fwjsb.resources import SCENARIO_DIR
from fwjsb.tools.markdown import replace_block
from fwjsb.tools.robustness import table

ROOT = Path(__file__).resolve().parents[2]
FIGURES = ROOT / "docs" / "sensors"
BASE = str(SCENARIO_DIR / "circle-r40-wind-3mps.yaml")
LAWS = "flores,l1_tecs,npfg_tecs"
NOISE = sweep.plan_from_args(BASE, ["sensors.scale=0:2:5", "sensors.seed=1:3:3"], LAWS, 1, 0,
                             ["sensors.preset=px4_sih"])
DELAY = sweep.plan_from_args(BASE, ["sensors.overrides.gps_delay_s=0:0.3:4", "sensors.seed=1:3:3"], LAWS, 1, 0,
                             ["sensors.preset=ardupilot_sitl"])
PASS_RATE = 0.9


def stops(df: pd.DataFrame, key: str, unit: str) -> str:
    parts = []
    for law, g in df.groupby("law", sort=False):
        rates = g.groupby(key)["passed"].mean()
        failing = [v for v, r in rates.items() if r < PASS_RATE]
        missed = g[~g["passed"]]["missed"].str.split(", ").explode().value_counts()
        why = f" (most missed: {', '.join(missed.index[:2])})" if len(missed) else ""
        parts.append(f"{law} meets them over the whole range" if not failing else
                     f"{law} stops at {failing[0]:g}{unit} ({rates[failing[0]]:.0%} of the seeds){why}")
    return "; ".join(parts)


def main(argv: list[str]) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        noise = sweep.run_sweep(NOISE, Path(tmp) / "noise")
        delay = sweep.run_sweep(DELAY, Path(tmp) / "delay")
        figs = [f for f in sweep_report.figures(noise, NOISE, Path(tmp) / "noise") +
                sweep_report.figures(delay, DELAY, Path(tmp) / "delay") if "sensors.seed" not in f.name]
        if "--write" in argv:
            FIGURES.mkdir(parents=True, exist_ok=True)
            for f in figs:
                shutil.copy(f, FIGURES / f"{f.parent.name}-{f.name}")
    text = "\n".join([
        f"Sensor noise, PX4 SIH's figures times 0-2, 3 seeds each ({len(noise)} flights):", "",
        table(noise, ["sensors.scale"]), "",
        f"Where each law stops meeting the bounds: {stops(noise, 'sensors.scale', 'x the preset')}.", "",
        "![cross-track RMS against the noise level](docs/sensors/noise-cross_track_rms_m_vs_sensors.scale.png)", "",
        f"GPS delay, ArduPilot SITL's figures with the GPS 0-300 ms late, 3 seeds each ({len(delay)} flights):", "",
        table(delay, ["sensors.overrides.gps_delay_s"]), "",
        f"Where each law stops meeting the bounds: {stops(delay, 'sensors.overrides.gps_delay_s', ' s')}.", "",
        "![cross-track RMS against the GPS delay]"
        "(docs/sensors/delay-cross_track_rms_m_vs_sensors.overrides.gps_delay_s.png)"])
    print(text)
    if "--write" in argv:
        print(("updated " if replace_block(ROOT / "README.md", "sensors", text) else "unchanged ")
              + str(ROOT / "README.md"))


if __name__ == "__main__":
    main(sys.argv[1:])
