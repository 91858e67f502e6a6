"""Sweep scaling: the same 40 flights of 60 s on 1 and on 2 Dask workers, in one run.

Reports the speed-up (target >= 1.8x on a 2-core machine), each worker's peak memory, the scheduler's overhead per
flight (wall time x workers minus the time the flights themselves took, over the flights), the cluster's start-up,
and what a worker's caches save: the set-up (JSBSim load and trim, the law's tables) of a worker's first flight
against its later ones (the parsed airframe, the thrust tables and the trim twin's solution stay in the process).

    python benchmarks/sweep_scaling.py [--readme]
"""

from __future__ import annotations

import statistics
import sys
import tempfile
import time
from pathlib import Path

from machine import Load, write_readme_block

from fwjsb.core.resources import SCENARIO_DIR
from fwjsb.studies import sweep, sweep_plan

FLIGHTS = 40
PLAN = sweep_plan.plan_from_args(str(SCENARIO_DIR / "circle-r40-calm.yaml"),
                                 [f"environment.seed=1:{FLIGHTS}:{FLIGHTS}"], None, 1, 0,
                                 ["duration_s=60", "environment.turbulence=light"])


def measure(workers: int, folder: Path) -> dict:
    from distributed import Client, LocalCluster

    t0 = time.perf_counter()
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address="127.0.0.1:0",
                           silence_logs=40)
    start = time.perf_counter() - t0
    try:
        with Client(cluster) as client:
            t1 = time.perf_counter()
            df = sweep.run_sweep(PLAN, folder, scheduler=client.scheduler.address)
            wall = time.perf_counter() - t1
    finally:
        cluster.close()
    first = df[df.worker_flights_before == 0].setup_wall_s
    later = df[df.worker_flights_before > 0].setup_wall_s
    return {"workers": workers, "wall_s": wall, "start_s": start,
            "overhead_per_flight_s": (wall * workers - df.flight_wall_s.sum()) / len(df),
            "peak_mb": df.groupby("worker").worker_peak_rss_mb.max().max(),
            "setup_first_s": statistics.median(first), "setup_later_s": statistics.median(later),
            "faults": int((df.fault != "none").sum()), "rows": len(df)}


def _fly(index: int) -> None:
    from fwjsb.flight.loop import run

    run(SPECS[index].scenario)


SPECS = sweep.flights(PLAN)


def bare(processes: int) -> float:
    """The same flights in plain forked processes, no Dask: what this machine's cores give two processes."""
    import multiprocessing

    t0 = time.perf_counter()
    with multiprocessing.get_context("fork").Pool(processes) as pool:
        pool.map(_fly, range(len(SPECS)), chunksize=1)
    return time.perf_counter() - t0


def main() -> str:
    load = Load()
    with tempfile.TemporaryDirectory() as tmp:
        bare_one, bare_two = bare(1), bare(2)
        one = measure(1, Path(tmp) / "w1")
        two = measure(2, Path(tmp) / "w2")
    load.sample()
    lines = [f"{FLIGHTS} flights of 60 s (circle-r40-calm, light turbulence, a seed each), one run ({load}):"]
    for r in (one, two):
        lines.append(f"  {r['workers']} worker(s): {r['wall_s']:6.1f} s for {r['rows']} flights ({r['faults']} "
                     f"faults); cluster start {r['start_s']:.1f} s; scheduler overhead "
                     f"{1000 * r['overhead_per_flight_s']:.0f} ms per flight; peak memory per worker "
                     f"{r['peak_mb']:.0f} MB")
    lines.append(f"  speed-up on 2 workers: {one['wall_s'] / two['wall_s']:.2f}x (target >= 1.8x on 2 cores)")
    lines.append(f"  the machine's own, without Dask (plain forked processes): {bare_one:.1f} s on 1, {bare_two:.1f} s "
                 f"on 2: {bare_one / bare_two:.2f}x")
    lines.append(f"  a worker's caches: set-up of its first flight {1000 * one['setup_first_s']:.0f} ms, of later ones "
                 f"{1000 * one['setup_later_s']:.1f} ms (median, outside the loop: the JSBSim model loaded or taken "
                 "back, the trim, the law's tables, the finish)")
    return "\n".join(lines)


if __name__ == "__main__":
    text = main()
    print(text)
    if "--readme" in sys.argv:
        write_readme_block("sweep-scaling", text)
