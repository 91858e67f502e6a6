"""End to end: `fwjsb run scenarios/paper-circle.yaml` (60 s of flight) as a whole process, with and without
the .rrd, beside the import floor (`python -c "import fwjsb.cli.main"`). Medians of several runs.

    python benchmarks/end_to_end.py [--readme]
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from machine import Load

ROOT = Path(__file__).resolve().parents[1]
REPEATS = 5


def wall(cmd: list[str]) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True)
    return time.perf_counter() - t0


def main() -> None:
    scenario = str(ROOT / "scenarios" / "paper-circle.yaml")
    times: dict[str, list[float]] = {"import": [], "run": [], "run --no-rrd": []}
    load = Load()
    with tempfile.TemporaryDirectory() as d:
        for i in range(REPEATS):
            times["import"].append(wall([sys.executable, "-c", "import fwjsb.cli.main"]))
            times["run"].append(wall([sys.executable, "-m", "fwjsb.cli", "run", scenario, "--out", f"{d}/a{i}"]))
            times["run --no-rrd"].append(wall([sys.executable, "-m", "fwjsb.cli", "run", scenario, "--out", f"{d}/b{i}",
                                               "--no-rrd"]))
    med = {k: statistics.median(v) for k, v in times.items()}
    load.sample()
    lines = [f"fwjsb run scenarios/paper-circle.yaml (60 s of flight), medians of {REPEATS} ({load}):",
             f"  import floor (python -c 'import fwjsb.cli.main')  {med['import']:.2f} s",
             f"  run, writing flight.rrd + parquet + metrics  {med['run']:.2f} s",
             f"  run --no-rrd                                 {med['run --no-rrd']:.2f} s"]
    print("\n".join(lines))
    if "--readme" in sys.argv:
        from fwjsb.outputs.markdown import replace_block

        replace_block(ROOT / "README.md", "end-to-end", "```\n" + "\n".join(lines) + "\n```")


if __name__ == "__main__":
    main()
