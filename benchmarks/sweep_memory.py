"""A sweep of 100,000 short flights on this machine's workers: memory over time (flat, not growing with the flights),
rows per second, how fast Ctrl-C ends it, and on paper what the same plan needs on a cluster.

The sweep is the command a user runs (`fwjsb sweep ... --runs N --workers 2`), flights of 1 s of the 40 m circle on
JSBSim with a radius drawn per flight: short flights stress the sweep's own machinery (building, submitting, writing
rows) the most. The memory of the command's process tree (the driver, which holds the plan, the scheduler and the
rows; and the workers) is sampled from /proc every second.

    python benchmarks/sweep_memory.py [--flights N] [--readme]
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from fwjsb.core.resources import SCENARIO_DIR

SCENARIO = str(SCENARIO_DIR / "circle-r40-calm.yaml")
SETTINGS = ["--set", "duration_s=1", "--set", "expect.after_s=0.5", "--vary", "path.radius_m=uniform(40,50)"]


def _children(pid: int) -> list[int]:
    found, todo = [], [pid]
    while todo:
        p = todo.pop()
        try:
            for task in os.listdir(f"/proc/{p}/task"):
                with open(f"/proc/{p}/task/{task}/children") as f:
                    kids = [int(k) for k in f.read().split()]
                found += kids
                todo += kids
        except OSError:
            pass
    return found


def _rss_mb(pid: int) -> float:
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return 0.0


def _sweep(flights: int, out: Path) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "fwjsb.cli", "sweep", SCENARIO, *SETTINGS, "--runs", str(flights),
                             "--workers", "2", "--out", str(out)], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            text=True)


def memory_run(flights: int, folder: Path) -> dict:
    t0 = time.monotonic()
    proc = _sweep(flights, folder / "sweep")
    samples = []  # (t, driver MB, workers MB)
    while proc.poll() is None:
        kids = _children(proc.pid)
        samples.append((time.monotonic() - t0, _rss_mb(proc.pid), sum(_rss_mb(k) for k in kids)))
        time.sleep(1.0)
    wall = time.monotonic() - t0
    proc.stderr.read()
    import pandas as pd

    rows = pd.read_parquet(folder / "sweep" / "sweep.parquet", columns=["index", "fault", "flight_wall_s"])
    peak_workers = max(s[2] for s in samples)
    flying = [s for s in samples if s[2] > 0.5 * peak_workers]  # the workers up (before and after: start, report)
    n = max(1, len(flying) // 10)
    return {"flights": flights, "rows": len(rows), "faults": int((rows.fault != "none").sum()), "wall_s": wall,
            "exit": proc.returncode, "worker_flight_s": float(rows.flight_wall_s.median()),
            "driver_first_mb": max(s[1] for s in flying[:n]), "driver_last_mb": max(s[1] for s in flying[-n:]),
            "driver_peak_mb": max(s[1] for s in flying), "workers_first_mb": max(s[2] for s in flying[:n]),
            "driver_after_mb": max(s[1] for s in samples),
            "workers_last_mb": max(s[2] for s in flying[-n:]), "workers_peak_mb": peak_workers,
            "parquet_mb": (folder / "sweep" / "sweep.parquet").stat().st_size / 1e6,
            "samples": samples[:: max(1, len(samples) // 60)]}


def ctrl_c_latency(flights: int, folder: Path, fly_for_s: float = 20.0) -> dict:
    proc = _sweep(flights, folder / "interrupted")
    for line in proc.stderr:  # "sweep: N flights ... into DIR": the flights are being submitted
        if line.startswith("sweep:"):
            break
    time.sleep(fly_for_s)
    t0 = time.monotonic()
    proc.send_signal(signal.SIGINT)
    proc.wait(timeout=600)
    latency = time.monotonic() - t0
    import pandas as pd

    kept = len(pd.read_parquet(folder / "interrupted" / "sweep.parquet", columns=["index"]))
    return {"latency_s": latency, "exit": proc.returncode, "kept": kept}


def report(m: dict, c: dict) -> str:
    rate = m["rows"] / m["wall_s"]
    per_flight_core_s = 2 * m["wall_s"] / m["rows"]  # two workers, busy throughout
    flat = m["driver_last_mb"] <= 1.1 * m["driver_first_mb"] + 20 and m["workers_last_mb"] <= 1.1 * m[
        "workers_first_mb"] + 40
    lines = [
        f"{m['flights']:,} flights of 1 s (circle-r40-calm on JSBSim, radius uniform(40,50)), `fwjsb sweep --workers 2`:",
        f"  {m['rows']:,} rows ({m['faults']} faults) in {m['wall_s'] / 60:.1f} min: {rate:.1f} rows/s, "
        f"{1000 * per_flight_core_s:.0f} ms of a core per flight ({1000 * m['worker_flight_s']:.0f} ms of it the "
        "flight itself), exit " + str(m["exit"]),
        f"  driver (plan, scheduler, rows) RSS: {m['driver_first_mb']:.0f} MB in the first tenth of the flying, "
        f"{m['driver_last_mb']:.0f} MB in the last, peak {m['driver_peak_mb']:.0f} MB while flying, "
        f"{m['driver_after_mb']:.0f} MB writing the summary and figures",
        f"  workers (2 + nannies) RSS: {m['workers_first_mb']:.0f} MB first tenth, {m['workers_last_mb']:.0f} MB last, "
        f"peak {m['workers_peak_mb']:.0f} MB",
        f"  memory flat in the flights flown: {'yes' if flat else 'NO'} (last tenth within 10 % + 20/40 MB of the "
        "first)",
        f"  sweep.parquet: {m['parquet_mb']:.1f} MB ({1e6 * m['parquet_mb'] / max(1, m['rows']):.0f} bytes a row)",
        f"  Ctrl-C after 20 s of flying the same plan: exit {c['exit']} in {c['latency_s']:.1f} s, "
        f"{c['kept']:,} rows kept",
        "  on a cluster, on paper (the per-flight cost measured here; Dask's scheduler handles a few thousand "
        "tasks/s):",
    ]
    for flights, cores in ((1_000_000, 64), (1_000_000, 512)):
        hours = flights * per_flight_core_s / cores / 3600
        lines.append(f"    {flights:,} flights of 1 s on {cores} cores: ~{hours:.1f} h at "
                     f"{flights / (hours * 3600):,.0f} rows/s; the driver holds a window of {4 * cores:,} flights; "
                     f"sweep.parquet ~{flights * m['parquet_mb'] / max(1, m['rows']):,.0f} MB")
    return "\n".join(lines)


def main() -> str:
    parser = argparse.ArgumentParser()
    parser.add_argument("--flights", type=int, default=100_000)
    parser.add_argument("--readme", action="store_true")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        m = memory_run(args.flights, Path(tmp))
        c = ctrl_c_latency(args.flights, Path(tmp))
    results = Path(__file__).with_name("results")
    results.mkdir(exist_ok=True)
    (results / "sweep_memory.json").write_text(json.dumps({"memory": m, "ctrl_c": c}, indent=1))
    text = report(m, c)
    print(text)
    if args.readme:
        from fwjsb.outputs.markdown import replace_block

        readme = Path(__file__).resolve().parents[1] / "README.md"
        print(("updated " if replace_block(readme, "sweep-memory", "```\n" + text + "\n```") else "unchanged ")
              + str(readme))
    return text


if __name__ == "__main__":
    main()
