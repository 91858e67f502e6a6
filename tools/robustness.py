"""The README's robustness study: every law over steady wind and turbulence seeds, and over drag and mass.

    python -m tools.robustness           # fly both sweeps on a LocalCluster (~2-4 min on 2 cores), print
    python -m tools.robustness --write   # and rewrite README.md's block and docs/robustness/*.png

Both sweeps fly scenarios/circle-r40-wind-3mps-turbulence-seed1.yaml (a 40 m circle, light Dryden turbulence) with
its expect block, the library's bounds for a circle in wind and turbulence (cross-track RMS <= 0.8 m, max <= 2.5 m,
airspeed RMS <= 0.6 m/s, bank limit <= 5 % of the time, stall margin >= 1.2):
- wind: the steady wind 0-8 m/s from the west (environment.wind_ned_mps.1), 10 turbulence seeds each;
- airframe: drag x 0.8-1.2 and mass x 0.9-1.1 (uncertainty.*, realised inside JSBSim), 3 seeds each, at 3 m/s.
The sentence under each table is written from the numbers: the lowest wind (or the drag and mass) at which a law
stops meeting the bounds in at least 90 % of the flights.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import pandas as pd

from fwjsb.core.resources import SCENARIO_DIR
from fwjsb.outputs.markdown import replace_block
from fwjsb.studies import sweep, sweep_plan
from tools import study
from tools.study import stops, table

ROOT = Path(__file__).resolve().parents[1]
FIGURES = ROOT / "docs" / "robustness"
BASE = str(SCENARIO_DIR / "circle-r40-wind-3mps-turbulence-seed1.yaml")
LAWS = "flores,l1_tecs,npfg_tecs"
WIND = sweep_plan.plan_from_args(BASE, ["environment.wind_ned_mps.1=0:8:5", "environment.seed=1:10:10"], LAWS, 1, 0, [])
AIRFRAME = sweep_plan.plan_from_args(BASE, ["uncertainty.drag_scale=0.8:1.2:5", "uncertainty.mass_scale=0.9:1.1:3",
                                       "environment.seed=1:3:3"], LAWS, 1, 0, [])
def wind_sentence(df: pd.DataFrame) -> str:
    return "Where each law stops meeting the bounds: " + stops(df, "environment.wind_ned_mps.1", " m/s") + "."


def airframe_sentence(df: pd.DataFrame) -> str:
    parts = []
    for law, g in df.groupby("law", sort=False):
        rates = g.groupby(["uncertainty.drag_scale", "uncertainty.mass_scale"])["passed"].mean()
        failing = [k for k, r in rates.items() if r < study.PASS_RATE]
        if not failing:
            parts.append(f"{law} meets them over the whole range")
        else:
            shown = ", ".join(f"drag x{d:g} mass x{m:g}" for d, m in failing[:3])
            parts.append(f"{law} misses them at {shown}" + (" ..." if len(failing) > 3 else ""))
    return "Over the airframe's uncertainty: " + "; ".join(parts) + "."


def main(argv: list[str]) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        wind = sweep.run_sweep(WIND, Path(tmp) / "wind")
        airframe = sweep.run_sweep(AIRFRAME, Path(tmp) / "airframe")
        study.keep_figures([("wind", wind, WIND), ("airframe", airframe, AIRFRAME)], Path(tmp),
                           FIGURES if "--write" in argv else None, skip_key="environment.seed")
    wind_keys = ["environment.wind_ned_mps.1"]
    airframe_keys = ["uncertainty.drag_scale", "uncertainty.mass_scale"]
    text = "\n".join([
        f"Steady wind from the west, 10 light-turbulence seeds per speed ({len(wind)} flights):", "",
        table(wind, wind_keys), "", wind_sentence(wind), "",
        "![cross-track RMS against the wind](docs/robustness/wind-cross_track_rms_m_vs_environment.wind_ned_mps.1.png)",
        "", f"Drag and mass, 3 seeds each, in the 3 m/s wind ({len(airframe)} flights):", "",
        table(airframe, airframe_keys), "", airframe_sentence(airframe), "",
        "![the failure envelope over drag and mass]"
        "(docs/robustness/airframe-envelope_uncertainty.drag_scale_uncertainty.mass_scale.png)"])
    print(text)
    if "--write" in argv:
        print(("updated " if replace_block(ROOT / "README.md", "robustness", text) else "unchanged ")
              + str(ROOT / "README.md"))


if __name__ == "__main__":
    main(sys.argv[1:])
