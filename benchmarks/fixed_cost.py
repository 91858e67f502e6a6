"""What a flight costs outside its guidance loop (issue 27): warm, in a sweep worker, and in a fresh process.

    python benchmarks/fixed_cost.py [--readme]

- Warm: paper-circle flown again and again in this process, 5 s and 300 s flights interleaved (200 and 12,000 rows
  at 40 Hz), and likewise the figure-eight and the waypoint mission (90 s: it ends there), whose paths are tables;
  outside the loop = fwjsb.run's wall time minus its loop's (metrics loop_wall_time_s): the set-up (the JSBSim model
  taken back, the trim, the law built) and the finish (the track errors, the law's columns, the metrics, the frame).
  The two lengths give the fixed part and the part per recorded row.
- A sweep worker: `fwjsb sweep`'s own figure (setup_wall_s: the flight's wall time outside its loop) on one Dask
  worker flying 24 flights of 5 s (circle-r40-calm, a turbulence seed each): its first flight, and its later ones.
- A fresh process: `python -c` flying one 2 s flight, with the package's bytecode compiled (as pip installs it) and
  the modules it flies imported first (their import, once per process, is reported apart); with an empty trim cache
  (the trim twin trims) and with the cache that run left (plants/jsbsim/trim_cache.py).
Targets: warm and in a worker under 3 ms + 1 us a row; a fresh process's first flight under 40 ms.
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from machine import write_readme_block

ROOT = Path(__file__).resolve().parents[1]
ROUNDS = 7


def _load() -> str:
    return f"{os.getloadavg()[0]:.1f}"


def warm(name: str = "paper-circle", long_s: float = 300.0) -> tuple[float, float, str]:
    """(fixed ms, us per row, load) from flights of 5 s and long_s (200 and 40 long_s rows at 40 Hz) in this process."""
    import fwjsb
    from fwjsb.flight.loop import run

    short, long = (fwjsb.load(name, [f"duration_s={d}"]) for d in (5, long_s))

    def outside(sc) -> tuple[float, int]:
        t0 = time.perf_counter()
        flight = run(sc)
        return time.perf_counter() - t0 - flight.metrics["loop_wall_time_s"], len(flight.frame)

    outside(short), outside(long)  # the first flight of each: the process's one-time costs
    loads, fixed, per_row = [], [], []
    for _ in range(ROUNDS):
        loads.append(os.getloadavg()[0])
        (a, n_a), (b, n_b) = min(outside(short) for _ in range(3)), min(outside(long) for _ in range(2))
        slope = (b - a) / (n_b - n_a)
        per_row.append(slope)
        fixed.append(a - slope * n_a)
    return 1e3 * statistics.median(fixed), 1e6 * statistics.median(per_row), f"{min(loads):.1f}-{max(loads):.1f}"


def sweep_worker() -> tuple[float, float, float, str]:
    """(first flight's ms, later flights' median ms, rows a flight, load) outside the loop, on one Dask worker."""
    from distributed import Client, LocalCluster

    from fwjsb.core.resources import SCENARIO_DIR
    from fwjsb.studies import sweep, sweep_plan

    plan = sweep_plan.plan_from_args(str(SCENARIO_DIR / "circle-r40-calm.yaml"), ["environment.seed=1:24:24"], None,
                                     1, 0, ["duration_s=5", "environment.turbulence=light"])
    load = _load()
    cluster = LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address="127.0.0.1:0",
                           silence_logs=40)
    try:
        with Client(cluster) as client, tempfile.TemporaryDirectory() as folder:
            df = sweep.run_sweep(plan, Path(folder) / "sweep", scheduler=client.scheduler.address)
    finally:
        cluster.close()
    first = df[df.worker_flights_before == 0].setup_wall_s
    later = df[df.worker_flights_before > 0].setup_wall_s
    return 1e3 * float(first.median()), 1e3 * float(later.median()), float(df.steps.median()), load


FRESH = """
import time
import fwjsb
from fwjsb.flight.loop import run
sc = fwjsb.load("paper-circle", ["duration_s=2"])
t0 = time.perf_counter()
import fwjsb.plants.jsbsim.plant  # what the first flight imports (once per process)
t1 = time.perf_counter()
flight = run(sc)
t2 = time.perf_counter()
print(1e3 * (t1 - t0), 1e3 * (t2 - t1 - flight.metrics["loop_wall_time_s"]))
"""


def fresh_process() -> tuple[float, float, float, str]:
    """(import ms, first flight's ms outside the loop with an empty trim cache, with a warm one, load)."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    subprocess.run([sys.executable, "-m", "compileall", "-q", str(ROOT / "fwjsb")], env=env, check=True)
    cold, warm_, imports, loads = [], [], [], []
    for _ in range(5):
        with tempfile.TemporaryDirectory() as cache:
            env["FWJSB_CACHE_DIR"] = cache
            for into in (cold, warm_):
                loads.append(os.getloadavg()[0])
                out = subprocess.run([sys.executable, "-c", FRESH], env=env, cwd=ROOT, capture_output=True,
                                     text=True, check=True).stdout.split()
                imports.append(float(out[0]))
                into.append(float(out[1]))
    return (statistics.median(imports), statistics.median(cold), statistics.median(warm_),
            f"{min(loads):.1f}-{max(loads):.1f}")


def main() -> str:
    fixed, per_row, warm_load = warm()
    tabulated = [(name, *warm(name, long_s)) for name, long_s in (("figure-eight", 300.0), ("waypoints", 90.0))]
    first, later, rows, worker_load = sweep_worker()
    imports, cold, hot, fresh_load = fresh_process()

    def verdict(ok: bool) -> str:
        return "met" if ok else "NOT met"

    return "\n".join([
        "outside the guidance loop (set-up and finish), paper-circle at 40 Hz unless said:",
        f"  warm, in one process:   {fixed:.2f} ms + {per_row:.2f} us a row (load {warm_load} on {os.cpu_count()} "
        f"cores)   target 3 ms + 1 us a row: {verdict(fixed < 3.0 and per_row < 1.0)}",
        *(f"  warm, {name} (a tabulated path):   {f:.2f} ms + {r:.2f} us a row (load {load})   target 3 ms + 1 us a "
          f"row: {verdict(f < 3.0 and r < 1.0)}" for name, f, r, load in tabulated),
        f"  a sweep worker (circle-r40-calm, light turbulence, 5 s = {rows:.0f} rows): first flight {first:.1f} ms, "
        f"later ones {later:.2f} ms (load {worker_load})   target 3 ms + 1 us a row: "
        f"{verdict(later < 3.0 + 1e-3 * rows)}",
        f"  a fresh process's first flight: {cold:.1f} ms with an empty trim cache, {hot:.1f} ms with a warm one, "
        f"+ {imports:.0f} ms importing the plant's modules once (load {fresh_load})   target 40 ms: "
        f"{verdict(hot < 40.0)} (warm cache, modules imported), {verdict(hot + imports < 40.0)} (the imports counted)",
    ])


if __name__ == "__main__":
    text = main()
    print(text)
    if "--readme" in sys.argv:
        write_readme_block("fixed-cost", text)
