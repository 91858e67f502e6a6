"""Scaling: flights of 60, 600 and 3600 s (JSBSim, 120 Hz): wall time and peak RSS must grow linearly.
Each flight runs in its own process (peak RSS is per process); the .rrd and parquet sizes are reported.
The guidance law and the recorder run at 120 Hz too (every JSBSim step is a row): the most memory a
flight of that length can take (at the 40 Hz default a flight records a third of the rows).

    python benchmarks/scaling.py [--readme]
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
from pathlib import Path

from machine import Load

ROOT = Path(__file__).resolve().parents[1]
DURATIONS = (60, 600, 3600)

CHILD = r"""
import json, resource, sys, time
from pathlib import Path
from fwjsb.outputs.rundir import finish_run, start_run
from fwjsb.scenario.loader import load_scenario
from fwjsb.flight.loop import run
out = Path(sys.argv[2])
sc = load_scenario(sys.argv[1], [f"duration_s={sys.argv[3]}", "controller.guidance_rate_hz=120"])
t0 = time.perf_counter()
tmp = start_run(out, sc)
finish_run(run(sc), tmp, out)
wall = time.perf_counter() - t0
rss_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(json.dumps({"wall_s": wall, "rss_mb": rss_mb, "rrd_mb": (out / "flight.rrd").stat().st_size / 1e6,
                  "parquet_mb": (out / "timeseries.parquet").stat().st_size / 1e6}))
"""


def main() -> None:
    scenario = str(ROOT / "scenarios" / "circle-r40-calm.yaml")
    rows = []
    load = Load()
    with tempfile.TemporaryDirectory() as d:
        for dur in DURATIONS:
            r = subprocess.run([sys.executable, "-c", CHILD, scenario, f"{d}/r{dur}", str(dur)],
                               capture_output=True, text=True, check=True)
            rows.append((dur, json.loads(r.stdout.strip().splitlines()[-1])))
    (d0, a), (d1, b) = rows[0], rows[-1]
    wall_slope = (b["wall_s"] - a["wall_s"]) / (d1 - d0)
    rss_slope = (b["rss_mb"] - a["rss_mb"]) / (d1 - d0)
    load.sample()
    lines = [f"one process per flight ({load}):",
             "flight (s) | wall (s) | peak RSS (MB) | flight.rrd (MB) | parquet (MB)"]
    for dur, m in rows:
        lines.append(f"{dur:10} | {m['wall_s']:8.2f} | {m['rss_mb']:13.0f} | {m['rrd_mb']:15.1f} | "
                     f"{m['parquet_mb']:.1f}")
    lines.append(f"slopes 60 -> 3600 s: wall {1000 * wall_slope:.2f} ms per flight second, "
                 f"RSS {1000 * rss_slope:.0f} kB per flight second")
    print("\n".join(lines))
    if "--readme" in sys.argv:
        from fwjsb.outputs.markdown import replace_block

        replace_block(ROOT / "README.md", "scaling", "```\n" + "\n".join(lines) + "\n```")


if __name__ == "__main__":
    main()
