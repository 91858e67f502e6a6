"""The trim table of docs/aircraft.md: JSBSim's trim of uav3kg at every 1 m/s from 9 to 20 m/s.

    python -m tools.trim_table          # rewrite the table in docs/aircraft.md
    python -m tools.trim_table --print  # print it only
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

from fwjsb.outputs.markdown import replace_block
from fwjsb.plants.jsbsim.plant import InitialState, JSBSimPlant

DOC = Path(__file__).resolve().parents[1] / "docs" / "aircraft.md"


def trim_table(aircraft: str = "uav3kg") -> str:
    plant = JSBSimPlant(aircraft, 120)
    rows = ["| airspeed (m/s) | throttle | elevator (norm) | alpha (deg) | thrust (N) | L/D |",
            "|---:|---:|---:|---:|---:|---:|"]
    for v in range(9, 21):
        t = plant.reset(InitialState(airspeed_mps=float(v)))
        rows.append(f"| {v} | {t.throttle:.3f} | {t.elevator:+.3f} | {math.degrees(t.alpha_rad):.2f} | "
                    f"{t.thrust_n:.2f} | {t.lift_to_drag:.2f} |")
    return "\n".join(rows)


def main() -> None:
    table = trim_table()
    if "--print" in sys.argv:
        print(table)
    else:
        print(("updated " if replace_block(DOC, "trim-table", table) else "unchanged ") + str(DOC))


if __name__ == "__main__":
    main()
