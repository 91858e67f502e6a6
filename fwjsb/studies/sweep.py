"""`fwjsb sweep`: many flights of one scenario over varied keys, on Dask (a LocalCluster, or a cluster's scheduler).

    fwjsb sweep scenarios/circle-r40-calm.yaml --vary environment.wind_ned_mps.1=0:8:5 --vary environment.seed=1:10:10
    fwjsb sweep scenarios/circle-r40-calm.yaml --vary uncertainty.drag_scale='uniform(0.8,1.2)' --runs 200
    fwjsb sweep my-sweep.yaml --scheduler tcp://10.0.0.5:8786 --out runs/study --resume

The stages: the plan and its flights (fwjsb/studies/sweep_plan.py: every law x grid point x run, each flight built
from its index), the cluster (sweep_cluster.py), and here the run: flights flown on the workers in batches, their
rows written as they arrive.

Output in DIR: sweep.parquet (one row per flight: index, law, the varied values, the seed, every metric, the fault,
pass/fail against the expect block, wall time, worker), written as results arrive (sweep.parts/ while the sweep
flies, merged into sweep.parquet when it ends: fwjsb/studies/sweep_store.py), so a killed sweep keeps what finished
and `--resume` flies only what is missing (and what was lost); sweep.yaml (the resolved plan); summary.md
(percentiles, pass rate, faults by name); and the figures (fwjsb/studies/sweep_report.py). A flight that faults is a
row with its fault. A worker that dies has its flight retried once (Dask's allowed-failures = 1), then the row is
recorded as lost.

Scale: a flight is built from its index by the worker that flies it, in tasks of about 1 s (batch_for), a few tasks
per worker thread at a time (window_for), and rows leave memory every few seconds, so a plan of 10^5-10^6 flights
runs in the memory of a few flights (benchmarks/sweep_memory.py); Ctrl-C cancels the few submitted and ends within
seconds.
"""

from __future__ import annotations

import math
import os
import time
import uuid
from collections import deque
from pathlib import Path

import numpy as np
import pandas as pd

from fwjsb.core import yamlio
from fwjsb.core.errors import InputError
from fwjsb.studies.sweep_cluster import close_client, refuse_unguarded_script, start_client
from fwjsb.studies.sweep_plan import Flights, FlightSpec, Plan, flights

KEEP_CHOICES = ("rrd", "parquet")


# --------------------------------------------------------------------------------------------------
# One flight (runs in a worker)
# --------------------------------------------------------------------------------------------------
_WORKER_FLIGHTS = {"count": 0}  # flights this process has flown (what a worker's caches have seen)


def fly_one(spec: FlightSpec, keep: tuple[str, ...] = (), keep_dir: str | None = None, track: bool = False) -> dict:
    """Fly one flight; its row. A fault is a row with its fault; an exception is a row with internal_error. track: the
    row also carries "_track", the flight's positions decimated (for a sweep streamed to a viewer; never stored)."""
    from fwjsb.evaluation.metrics import check_expectations
    from fwjsb.flight.loop import run

    started = time.perf_counter()
    before = _WORKER_FLIGHTS["count"]
    _WORKER_FLIGHTS["count"] += 1
    flight = run(spec.scenario)
    m = flight.metrics
    checks = check_expectations(m, m["fault"], spec.scenario.expect)
    row = {"index": spec.index, "law": spec.law, **{k: v for k, v in spec.values}, "seed": spec.seed,
           "status": m["status"], "fault": m["fault"] or "none", "passed": all(c[3] for c in checks),
           "missed": ", ".join(c[0] for c in checks if not c[3]), "lost": False,
           "worker": _worker_name(), "worker_flights_before": before,
           "setup_wall_s": m["wall_time_s"] - m["loop_wall_time_s"], "flight_wall_s": time.perf_counter() - started,
           "worker_peak_rss_mb": _peak_rss_mb()}
    for name, value in m.items():
        if name not in row and isinstance(value, int | float | type(None)) and not isinstance(value, bool):
            row[name] = math.nan if value is None else float(value)
    row["keep_error"] = ""
    if track:
        row["_track"] = decimated_track(flight.frame)
    if keep and keep_dir:
        from fwjsb.outputs.rundir import finish_run, start_run

        out = Path(keep_dir) / f"{spec.index:06d}"
        try:  # the flight's row is kept whatever happens to its run directory (a worker without the shared disk)
            finish_run(flight, start_run(out, spec.scenario), out, rrd="rrd" in keep)
        except (OSError, InputError) as e:
            row["keep_error"] = str(e)[:300]
    return row


TRACK_POINTS = 200  # a streamed sweep's tracks: enough to see a flight's shape, ~5 kB a flight


def decimated_track(frame, points: int = TRACK_POINTS) -> np.ndarray:
    """(x north, y east, h) at about `points` rows of a flight, the first and last included."""
    n = len(frame)
    idx = np.unique(np.linspace(0, n - 1, min(n, points)).astype(int)) if n else np.empty(0, dtype=int)
    return np.column_stack([frame["x_m"].to_numpy()[idx], frame["y_m"].to_numpy()[idx], frame["h_m"].to_numpy()[idx]])


def _peak_rss_mb() -> float:
    try:
        import resource

        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # kB on Linux
    except (ImportError, OSError):
        return math.nan


def _worker_name() -> str:
    try:
        from distributed import get_worker

        return get_worker().name if isinstance(get_worker().name, str) else str(get_worker().address)
    except (ImportError, ValueError):
        return f"local-{os.getpid()}"


def lost_row(spec: FlightSpec, why: str, lost: bool = True) -> dict:
    """A flight without a result: lost (its worker died twice: --resume flies it again) or internal_error (an
    exception in fwjsb itself: flying it again would fail again)."""
    return {"index": spec.index, "law": spec.law, **{k: v for k, v in spec.values}, "seed": spec.seed,
            "status": "lost" if lost else "fault", "fault": "lost" if lost else "internal_error", "passed": False,
            "missed": why[:200], "lost": lost, "worker": "", "worker_flights_before": -1}


# --------------------------------------------------------------------------------------------------
# The sweep
# --------------------------------------------------------------------------------------------------
def check_resume(plan: Plan, folder: Path) -> None:
    """That DIR holds this sweep (its fingerprint); its rows are checked when the sweep claims DIR."""
    plan_file = folder / "sweep.yaml"
    try:
        old = yamlio.parse_document(plan_file.read_bytes()).data
    except (OSError, InputError):
        old = None
    if not isinstance(old, dict) or old.get("fingerprint") != plan.fingerprint():
        raise InputError("--resume", f"{folder} holds a different sweep (its sweep.yaml differs from this plan)")


# Dask costs ~10 ms of scheduling per task on this 2-core machine (benchmarks/sweep_memory.py's control), as much
# as a short flight: flights go to the workers in batches sized so that a task lasts about TASK_S, from the flights'
# own measured times (one flight per task until some have finished).
TASK_S = 1.0
MAX_BATCH = 64
MAX_PENDING_FLIGHTS = 10_000  # the driver's window on a large cluster (each flight's scenario is ~20 kB in memory)


def window_for(threads: int) -> int:
    """Tasks submitted and not yet finished: enough to keep every worker thread busy while results travel, few
    enough that the scheduler holds a few per thread (memory flat in the plan's size; Ctrl-C cancels them at once)."""
    return max(8, 4 * threads)


def batch_for(flight_s: list[float], window: int) -> int:
    """Flights per task: about TASK_S of them at the median flight time seen, within 1..MAX_BATCH and the driver's
    window of MAX_PENDING_FLIGHTS."""
    if not flight_s:
        return 1
    by_time = int(TASK_S / max(float(np.median(flight_s)), 1e-3))
    return max(1, min(MAX_BATCH, MAX_PENDING_FLIGHTS // max(1, window), by_time))


def fly_batch(plan_flights: Flights, indices: list[int], keep: tuple[str, ...], keep_dir: str | None,
              fly=None, track: bool = False) -> list[dict]:
    """A task: several flights of the plan in a row on one worker, a row each. The worker builds each flight from
    its index (the plan travels with the task, a few kB, not each flight's scenario: the driver then holds nothing
    per flight, and a message stays small). An unexpected exception in one flight is that flight's internal_error
    row; the others still fly."""
    rows = []
    for index in indices:
        spec = plan_flights[index]
        try:
            rows.append(fly(spec, keep, keep_dir) if fly is not None else fly_one(spec, keep, keep_dir, track))
        except Exception as e:  # noqa: BLE001 - a bug in one flight is its row, not the batch's
            rows.append(lost_row(spec, f"{type(e).__name__}: {e}", lost=False))
    return rows


NO_WORKERS_NOTICE_S = 5.0  # say that the scheduler has no workers once it has had none this long


def run_sweep(plan: Plan, folder: Path, workers: int | None = None, scheduler: str | None = None,
              keep: tuple[str, ...] = (), resume: bool = False, should_stop=None, progress=None,
              fly=None, client=None, specs: Flights | None = None, columns: list[str] | None = None,
              notice=None, live=None) -> pd.DataFrame:
    """Fly what is missing from DIR (its sweep.parquet and parts); returns the rows, sorted by index (interrupted:
    those that finished), `columns` only if given.

    DIR is claimed first (sweep_store.FolderClaim): a second sweep into it is refused; without resume DIR must not
    hold a sweep already. Flights are built as they are submitted, in windows (window_for), and their rows written as
    they arrive (sweep_store.RowWriter), so memory does not grow with the plan. fly: the function a worker runs per
    flight (default fly_one; importable by the workers). client: a Dask client to use (else one is started from
    workers / scheduler, and closed at the end). specs: flights(plan), if the caller has it. notice(text): a line for
    the user (no workers on the scheduler). live: add(row, track) for every finished flight (the viewer: its tracks
    travel back with the rows, and are not stored). The returned frame's attrs["scheduler_lost"] says the scheduler
    went away mid-sweep."""
    from fwjsb.studies import sweep_store as store

    if client is None and not scheduler:
        refuse_unguarded_script()
    specs = specs if specs is not None else flights(plan)
    if not specs.validated and not specs.validate(should_stop):
        return store.read_rows(folder, columns) if (folder / "sweep.parquet").exists() else pd.DataFrame()
    claim = store.FolderClaim(folder)
    own_client = client is None
    lost_scheduler, ours = False, False
    try:
        if resume and (folder / "sweep.yaml").exists():
            check_resume(plan, folder)
            store.remove_leftovers(folder)
            store.merge(folder, drop_lost=True)  # the rows of a sweep killed outright, and no lost ones
        elif (folder / "sweep.yaml").exists() or store.has_rows(folder):
            raise InputError("--out", f"{folder} holds a sweep already; --resume completes it")
        ours = True  # from here on DIR is this sweep's: whatever happens, what arrived is merged
        store.remove_leftovers(folder)
        try:
            (folder / "sweep.yaml").write_text(yamlio.dump({**plan.describe(), "fingerprint": plan.fingerprint()}))
        except OSError as e:
            from fwjsb.outputs.rundir import os_reason

            raise store.SweepWriteError(str(folder / "sweep.yaml"), f"could not be written ({os_reason(e)})") from None
        done = store.done_flights(folder, plan.size)
        todo = np.flatnonzero(~done)
        if len(todo) and not (should_stop is not None and should_stop()):
            client = client or start_client(workers, scheduler, len(todo), should_stop)
            lost_scheduler = _fly(client, specs, todo, store.RowWriter(folder), folder, keep, should_stop, progress,
                                  fly, scheduler, notice, live)
    finally:
        try:
            if ours:
                store.merge(folder)
        finally:
            claim.release()
            if own_client and client is not None:
                close_client(client)
    df = store.read_rows(folder, columns)
    df.attrs["scheduler_lost"] = lost_scheduler
    return df


def _fly(client, specs: Flights, todo: np.ndarray, writer, folder: Path, keep, should_stop, progress, fly,
         scheduler, notice, live) -> bool:
    """Submit the flights of `todo` in windows, write their rows as they finish. Returns whether the scheduler was
    lost. Always writes what arrived (a full disk: the part that failed is named, with how to go on)."""
    from distributed import wait
    from distributed.client import FutureCancelledError
    from distributed.scheduler import KilledWorker

    keep_dir = str(folder / "flights") if keep else None
    token = uuid.uuid4().hex[:8]  # two sweeps of one plan on one scheduler must not share their tasks
    pending: dict = {}
    next_todo, failed, done_count, t0 = 0, 0, 0, time.monotonic()
    threads, threads_at, idle_since, told = 0, -math.inf, time.monotonic(), False
    stopped = lambda: should_stop is not None and should_stop()  # noqa: E731
    recent_s: deque = deque(maxlen=64)  # the last flights' wall times, for the batch size
    try:
        while next_todo < len(todo) or pending:
            if stopped():  # polled, not only between results: a Ctrl-C while no flight finishes still ends it
                break
            if time.monotonic() - threads_at > 2.0:  # workers come and go on a cluster
                try:
                    threads = sum(client.nthreads().values())
                except Exception:  # noqa: BLE001 - the scheduler went away
                    return True
                threads_at = time.monotonic()
                if threads:
                    idle_since = time.monotonic()
                elif not told and time.monotonic() - idle_since > NO_WORKERS_NOTICE_S and notice is not None:
                    where = getattr(getattr(client, "scheduler", None), "address", None) or scheduler
                    notice(f"the scheduler at {where} has no workers: waiting for one "
                           "(Ctrl-C stops the sweep; --resume continues it)")
                    told = True
            window = window_for(threads)
            while next_todo < len(todo) and len(pending) < window:
                batch = [int(i) for i in todo[next_todo:next_todo + batch_for(recent_s, window)]]
                pending[client.submit(fly_batch, specs, batch, keep, keep_dir, fly, live is not None, pure=False,
                                      key=f"fwjsb-flights-{token}-{batch[0]}")] = batch
                next_todo += len(batch)
            try:
                finished, _ = wait(list(pending), timeout=0.5, return_when="FIRST_COMPLETED")
            except TimeoutError:
                continue
            except Exception:  # noqa: BLE001 - the scheduler went away (cancelled futures, a closed comm)
                return True
            for future in finished:
                batch = pending.pop(future)
                try:
                    rows = future.result()
                except KilledWorker as e:
                    rows = [lost_row(specs[i], f"lost: its worker died twice ({e})") for i in batch]
                except FutureCancelledError:
                    if not stopped():
                        return True
                    continue
                except Exception as e:  # noqa: BLE001 - the task's unexpected error is its flights' rows
                    rows = [lost_row(specs[i], f"{type(e).__name__}: {e}", lost=False) for i in batch]
                for row in rows:
                    track = row.pop("_track", None)
                    writer.add(row)
                    if live is not None:
                        live.add(row, track)
                    failed += row["fault"] != "none"
                    if "flight_wall_s" in row:
                        recent_s.append(row["flight_wall_s"])
                done_count += len(rows)
                if progress is not None:
                    progress(done_count, len(todo), failed, time.monotonic() - t0)
        return False
    finally:
        for future in pending:
            future.cancel()
        writer.flush()
