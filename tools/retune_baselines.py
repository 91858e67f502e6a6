"""The baselines' one retune: the guidance period, searched on the calm R = 40 m circle only.

    python -m tools.retune_baselines           # fly the grid, print the table and the choice
    python -m tools.retune_baselines --write   # and rewrite docs/laws.md's table

ArduPilot's tuning guide lowers NAVL1_PERIOD on small, agile airframes until the track weaves, and PX4's NPFG_PERIOD
is tuned the same way. With `tuning: retuned`'s airframe figures set (fwjsb/control/baselines.py), each period of the
grid flies scenarios/circle-r40-calm.yaml. The best is the lowest cross-track RMS among flights without a fault that
keep the bank limit under 5 % of the time (a period short enough to ride the limit is weaving, not tracking); the
choice is the next longer period of the grid, the guide's margin ("reduce until it weaves, then raise it by 1-2 s"):
the best sits next to the period where the loop goes unstable, and wind and turbulence only shorten that margin.
It is then held fixed for every other scenario (baselines.RETUNED_*_PERIOD_S); tests/test_baselines.py checks that
the constants are what this search picks.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from fwjsb.core.resources import SCENARIO_DIR
from fwjsb.flight.loop import run
from fwjsb.outputs.markdown import replace_block
from fwjsb.scenario.loader import load_scenario

DOC = Path(__file__).resolve().parents[1] / "docs" / "laws.md"
SCENARIO = SCENARIO_DIR / "circle-r40-calm.yaml"
GRID = {"l1_tecs": ("l1_period_s", (17.0, 14.0, 12.0, 10.0, 8.0, 6.0, 5.0, 4.0)),
        "npfg_tecs": ("npfg_period_s", (10.0, 8.0, 6.0, 5.0, 4.0, 3.0, 2.0))}
MAX_BANK_LIMIT_FRACTION = 0.05


def fly(law: str, key: str, period: float, loop: dict | None = None) -> dict:
    block = {"law": law, "tuning": "retuned", **(loop or {}), "gains": {key: period}}
    return run(load_scenario(SCENARIO, [f"controller={json.dumps(block)}"])).metrics


def search(law: str, loop: dict | None = None) -> tuple[float, float, list[tuple[float, dict]]]:
    """(best period, chosen period, the flights), on fwjsb's roll loop or on the one `loop`'s controller keys name
    (controller.attitude, roll_time_constant_s: tools/roll_loop_study.py)."""
    key, periods = GRID[law]
    rows = [(p, fly(law, key, p, loop)) for p in periods]
    ok = [(m["cross_track_rms_m"], p) for p, m in rows if m["fault"] is None
          and not m["bank_saturation_fraction"] > MAX_BANK_LIMIT_FRACTION]
    best = min(ok)[1]
    longer = [p for p in periods if p > best]
    return best, (min(longer) if longer else best), rows


def table() -> str:
    out = ["| law | period (s) | cross-track RMS (m) | max (m) | bank limit hit | aileron TV (1/s) | fault | |",
           "|---|---:|---:|---:|---:|---:|---|---|"]
    for law in GRID:
        best, chosen, rows = search(law)
        for p, m in rows:
            marks = ["published default"] if p == GRID[law][1][0] else []
            marks += ["lowest RMS"] if p == best else []
            marks += ["**chosen**"] if p == chosen else []
            mark = ", ".join(marks)
            out.append(f"| {law} | {p:g} | {m['cross_track_rms_m']:.3f} | {m['cross_track_max_m']:.3f} | "
                       f"{m['bank_saturation_fraction']:.3f} | {m['aileron_variation_per_s']:.3f} | "
                       f"{m['fault'] or 'none'} | {mark} |")
    return "\n".join(out)


def main(argv: list[str]) -> None:
    text = table()
    print(text)
    if "--write" in argv:
        print(("updated " if replace_block(DOC, "retune", text) else "unchanged ") + str(DOC))


if __name__ == "__main__":
    main(sys.argv[1:])
