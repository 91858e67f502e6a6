"""The README's sensor study: every law's tracking against the sensors' noise level and the GPS delay.

    python -m tools.sensor_study           # fly both sweeps on a LocalCluster (~1-2 min), print
    python -m tools.sensor_study --write   # and rewrite README.md's block and docs/sensors/*.png

Both fly scenarios/circle-r40-wind-3mps.yaml (a 40 m circle in a 3 m/s wind) against its expect block, the
library's bounds for that flight (cross-track RMS <= 0.4 m, max <= 0.7 m, bank limit <= 5 %):
- noise: PX4 SIH's figures (fwjsb/sensors/models.py) times 0 to 2 (sensors.scale), 3 sensor seeds each;
- GPS delay: ArduPilot SITL's figures with the GPS 0 to 300 ms late (sensors.overrides.gps_delay_s), 3 seeds.
The sentences under the tables are written from the numbers: where each law stops meeting the bounds in at least
90 % of the flights.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

from fwjsb.core.resources import SCENARIO_DIR
from fwjsb.outputs.markdown import replace_block
from fwjsb.studies import sweep, sweep_plan
from tools import study
from tools.study import stops, table

ROOT = Path(__file__).resolve().parents[1]
FIGURES = ROOT / "docs" / "sensors"
BASE = str(SCENARIO_DIR / "circle-r40-wind-3mps.yaml")
LAWS = "flores,l1_tecs,npfg_tecs"
NOISE = sweep_plan.plan_from_args(BASE, ["sensors.scale=0:2:5", "sensors.seed=1:3:3"], LAWS, 1, 0,
                             ["sensors.preset=px4_sih"])
DELAY = sweep_plan.plan_from_args(BASE, ["sensors.overrides.gps_delay_s=0:0.3:4", "sensors.seed=1:3:3"], LAWS, 1, 0,
                             ["sensors.preset=ardupilot_sitl"])
def main(argv: list[str]) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        noise = sweep.run_sweep(NOISE, Path(tmp) / "noise")
        delay = sweep.run_sweep(DELAY, Path(tmp) / "delay")
        study.keep_figures([("noise", noise, NOISE), ("delay", delay, DELAY)], Path(tmp),
                           FIGURES if "--write" in argv else None, skip_key="sensors.seed")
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
