"""The peak memory of `fwjsb compare` on long flights (issue 27): it must be one flight's, however many it flies.

    python benchmarks/compare_memory.py [--readme] [--hours 2] [--ref TREE]

Runs, as a user does, `fwjsb compare scenarios/circle-r40-calm.yaml --laws flores,l1_tecs,npfg_tecs` with the flights
lasting --hours (2 by default: 7,200 s, 288,000 rows each at 40 Hz), writing everything (each flight's parquet,
comparison.rrd), and `fwjsb run` of one such flight (flores) for the peak of a single flight. A process's peak is the
kernel's count of its largest resident set (getrusage of the finished child, ru_maxrss), so no sample is missed.
With --ref TREE (a checkout of an older commit, e.g. `git worktree add /tmp/before 4c30dcc`), the same compare is run
on that tree's package too, side by side (before issue 27 it held every flight until it wrote them).
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from machine import Load, write_readme_block

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "scenarios" / "circle-r40-calm.yaml"
LAWS = "flores,l1_tecs,npfg_tecs"


def peak_mb(args: list[str], tree: Path = ROOT) -> tuple[float, float]:
    """(peak resident MB, wall s) of `fwjsb ARGS` (the package of `tree`) run to its end in a child process."""
    t0 = time.perf_counter()
    env = {**os.environ, "PYTHONPATH": str(tree)}
    with tempfile.TemporaryFile("w+") as err:
        child = subprocess.Popen([sys.executable, "-m", "fwjsb.cli", *args], cwd=tree, stdout=subprocess.DEVNULL,
                                 stderr=err, env=env)
        _, status, usage = os.wait4(child.pid, 0)  # this child's own resource use, its peak resident set among it
        child.returncode = code = os.waitstatus_to_exitcode(status)
        wall = time.perf_counter() - t0
        if code not in (0, 3):
            err.seek(0)
            raise SystemExit(f"fwjsb {' '.join(args)} failed ({code}): {err.read()[-400:]}")
    return usage.ru_maxrss / 1024.0, wall


def main(hours: float, ref: Path | None) -> str:
    duration = f"duration_s={3600 * hours:g}"
    load = Load()
    with tempfile.TemporaryDirectory() as d:
        one, one_wall = peak_mb(["run", str(SCENARIO), "--set", duration, "--out", f"{d}/run"])
        many, many_wall = peak_mb(["compare", str(SCENARIO), "--laws", LAWS, "--set", duration, "--out", f"{d}/cmp"])
        rrd = (Path(d) / "cmp" / "comparison.rrd").stat().st_size / 1e6
        before = peak_mb(["compare", str(SCENARIO), "--laws", LAWS, "--set", duration, "--out", f"{d}/before"],
                         ref) if ref is not None else None
        load.sample()
    lines = [
        f"{hours:g} h flights of circle-r40-calm at 40 Hz ({int(hours * 3600 * 40):,} rows each), everything written "
        f"({load}):",
        f"  fwjsb run, one flight (flores):               peak {one:5.0f} MB  {one_wall:5.0f} s",
        f"  fwjsb compare, 3 laws ({LAWS}): peak {many:5.0f} MB  {many_wall:5.0f} s  comparison.rrd {rrd:.0f} MB",
    ]
    if before is not None:
        lines.append(f"  the same compare before (holding every flight, {ref.name}): peak {before[0]:5.0f} MB  "
                     f"{before[1]:5.0f} s")
    lines.append(f"  compare's peak: {many / one:.2f} x one flight's")
    return "\n".join(lines)


if __name__ == "__main__":
    hours = float(sys.argv[sys.argv.index("--hours") + 1]) if "--hours" in sys.argv else 2.0
    ref = Path(sys.argv[sys.argv.index("--ref") + 1]).resolve() if "--ref" in sys.argv else None
    text = main(hours, ref)
    print(text)
    if "--readme" in sys.argv:
        write_readme_block("compare-memory", text)
