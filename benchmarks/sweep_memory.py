"""A sweep of 100,000 short flights on this machine's workers: memory over time (flat, not growing with the flights),
rows per second, how fast Ctrl-C ends it, and on paper what the same plan needs on a cluster.

The sweeps are the command a user runs (`fwjsb sweep ... --runs N --workers 2`), with a value drawn per flight:
- memory: 100,000 flights of 1 s of the paper's point-mass model (paper-sec4-reduced at 100 Hz), the cheapest
  flight there is, so the sweep's own machinery (building, submitting, writing rows) works hardest: ~100 rows/s;
- rate: 3,000 flights of 1 s of the 40 m circle on JSBSim, the per-flight cost a cluster estimate needs;
- Ctrl-C: the 100,000-flight plan interrupted after 20 s of flying;
- the control: the same windowed submission of 100,000 trivial Dask tasks, no fwjsb at all, to tell Dask's own
  driver memory from fwjsb's.
The memory of the command's process tree (the driver, which holds the plan, the scheduler and the rows; and the
workers) is sampled from /proc every second.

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

CHEAP = [str(SCENARIO_DIR / "paper-sec4-reduced.yaml"), "--set", "duration_s=1", "--set", "rate_hz=100",
         "--set", "expect.after_s=0.5", "--vary", "path.radius_m=uniform(20,30)"]
JSBSIM = [str(SCENARIO_DIR / "circle-r40-calm.yaml"), "--set", "duration_s=1", "--set", "expect.after_s=0.5",
          "--vary", "path.radius_m=uniform(40,50)"]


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


def _sweep(flights: int, out: Path, plan=CHEAP) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "fwjsb.cli", "sweep", *plan, "--runs", str(flights),
                             "--workers", "2", "--out", str(out)], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            text=True)


def memory_run(flights: int, folder: Path, plan=CHEAP) -> dict:
    t0 = time.monotonic()
    proc = _sweep(flights, folder / "sweep", plan)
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
    for line in proc.stderr:  # "sweep: N flights (law) into DIR": checked, and now submitted (not "sweep: checking")
        if line.startswith(f"sweep: {flights:,} flights"):
            break
    time.sleep(fly_for_s)
    t0 = time.monotonic()
    proc.send_signal(signal.SIGINT)
    proc.wait(timeout=600)
    latency = time.monotonic() - t0
    import pandas as pd

    kept = len(pd.read_parquet(folder / "interrupted" / "sweep.parquet", columns=["index"]))
    return {"latency_s": latency, "exit": proc.returncode, "kept": kept}


def _task(i: int) -> dict:
    time.sleep(0.004)
    return {"index": i, **{f"m{k}": 0.5 for k in range(50)}}


WINDOW = 8


def dask_control(tasks: int) -> dict:
    """fwjsb's submission loop without fwjsb: windows of 8 trivial tasks on the same LocalCluster configuration."""
    import uuid

    import dask
    from distributed import Client, LocalCluster, wait

    from fwjsb.studies.sweep_cluster import LOCAL_CLUSTER_CONFIG

    dask.config.set(LOCAL_CLUSTER_CONFIG)
    marks = {}
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address="127.0.0.1:0",
                      silence_logs=40) as cluster, Client(cluster) as client:
        pending, submitted, done, token = set(), 0, 0, uuid.uuid4().hex[:8]
        while submitted < tasks or pending:
            while submitted < tasks and len(pending) < WINDOW:
                pending.add(client.submit(_task, submitted, key=f"control-{token}-{submitted}", pure=False))
                submitted += 1
            finished, _ = wait(list(pending), timeout=0.5, return_when="FIRST_COMPLETED")
            for future in finished:
                pending.discard(future)
                future.result()
                done += 1
                if done in (tasks // 10, tasks):
                    marks[done] = _rss_mb(os.getpid())
    return {"tasks": tasks, "first_tenth_mb": marks[tasks // 10], "end_mb": marks[tasks]}


def report(m: dict, r: dict, c: dict, control: dict) -> str:
    rate = r["rows"] / r["wall_s"]
    per_flight_core_s = 2 * r["wall_s"] / r["rows"]  # two workers, busy throughout
    grew = m["driver_last_mb"] - m["driver_first_mb"]
    dask_grew = control["end_mb"] - control["first_tenth_mb"]
    lines = [
        f"{m['flights']:,} flights of 1 s of the point-mass model (paper-sec4-reduced at 100 Hz, radius drawn), "
        "`fwjsb sweep --workers 2`:",
        f"  {m['rows']:,} rows ({m['faults']} faults) in {m['wall_s'] / 60:.1f} min: {m['rows'] / m['wall_s']:.0f} "
        f"rows/s, exit {m['exit']}; sweep.parquet {m['parquet_mb']:.1f} MB "
        f"({1e6 * m['parquet_mb'] / max(1, m['rows']):.0f} bytes a row)",
        f"  workers (2 + nannies) RSS: {m['workers_first_mb']:.0f} MB in the first tenth of the flying, "
        f"{m['workers_last_mb']:.0f} MB in the last (peak {m['workers_peak_mb']:.0f})",
        f"  driver (plan, scheduler, rows) RSS: {m['driver_first_mb']:.0f} MB in the first tenth, "
        f"{m['driver_last_mb']:.0f} MB in the last (+{grew:.0f} MB, {1024 * grew / (0.9 * m['rows']):.2f} kB a "
        "flight), "
        f"{m['driver_after_mb']:.0f} MB writing the summary and figures",
        f"  the control, Dask alone ({control['tasks']:,} trivial tasks in the same windows, no fwjsb): its driver "
        f"{control['first_tenth_mb']:.0f} -> {control['end_mb']:.0f} MB (+{dask_grew:.0f} MB, "
        f"{1024 * dask_grew / (0.9 * control['tasks']):.2f} kB a task)",
        f"  Ctrl-C after 20 s of flying the same plan: exit {c['exit']} in {c['latency_s']:.1f} s, {c['kept']:,} rows "
        "kept",
        f"{r['flights']:,} flights of 1 s of the 40 m circle on JSBSim (radius drawn): {rate:.1f} rows/s, "
        f"{1000 * per_flight_core_s:.0f} ms of a core per flight ({1000 * r['worker_flight_s']:.0f} ms of it the "
        "flight itself), workers "
        f"{r['workers_first_mb']:.0f} -> {r['workers_last_mb']:.0f} MB",
        "on a cluster, on paper (that per-flight cost; flights go in tasks of ~1 s, a window of 4 tasks per worker "
        "thread, at most 10,000 flights in flight):",
    ]
    from fwjsb.studies.sweep import MAX_BATCH, TASK_S

    per_task = max(1, min(MAX_BATCH, int(TASK_S / r["worker_flight_s"])))  # flights a task carries (batch_for)
    for flights, cores in ((1_000_000, 64), (1_000_000, 512)):
        hours = flights * per_flight_core_s / cores / 3600
        lines.append(f"  {flights:,} JSBSim flights of 1 s on {cores} cores: ~{60 * hours:.0f} min at "
                     f"{flights / (hours * 3600):,.0f} rows/s ({flights / (hours * 3600) / per_task:,.0f} tasks/s); "
                     "sweep.parquet "
                     f"~{flights * m['parquet_mb'] / max(1, m['rows']):,.0f} MB; the driver "
                     f"+{grew / (0.9 * m['rows']) * flights:,.0f} MB at this machine's growth per flight")
    return "\n".join(lines)


def main() -> str:
    parser = argparse.ArgumentParser()
    parser.add_argument("--flights", type=int, default=100_000)
    parser.add_argument("--readme", action="store_true")
    args = parser.parse_args()
    results = Path(__file__).with_name("results")
    results.mkdir(exist_ok=True)
    found = {}
    with tempfile.TemporaryDirectory() as tmp:
        found["memory"] = memory_run(args.flights, Path(tmp) / "m")
        (results / "sweep_memory.json").write_text(json.dumps(found, indent=1))  # kept if a later part fails
        found["rate"] = memory_run(min(args.flights, 3000), Path(tmp) / "r", JSBSIM)
        found["ctrl_c"] = ctrl_c_latency(args.flights, Path(tmp) / "c")
        found["control"] = dask_control(min(args.flights, 20_000))  # one task each: Dask's own cost per task
    (results / "sweep_memory.json").write_text(json.dumps(found, indent=1))
    text = report(found["memory"], found["rate"], found["ctrl_c"], found["control"])
    print(text)
    if args.readme:
        from fwjsb.outputs.markdown import replace_block

        readme = Path(__file__).resolve().parents[1] / "README.md"
        print(("updated " if replace_block(readme, "sweep-memory", "```\n" + text + "\n```") else "unchanged ")
              + str(readme))
    return text


if __name__ == "__main__":
    main()
