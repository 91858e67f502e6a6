"""A sweep's cluster: a LocalCluster of worker processes, or an existing Dask scheduler, connected to within a
bounded time (an address that answers with something else does not hang the command), and closed quietly.
"""

from __future__ import annotations

import os
import re
import time
from pathlib import Path

from fwjsb.core.errors import InputError

SCHEDULER_ADDRESS = re.compile(r"(tcp|tls|inproc|ucx)://[^\s/:]+:(\d{1,5})")
CONNECT_DEADLINE_S = 20.0


def check_scheduler_address(address: str) -> None:
    found = SCHEDULER_ADDRESS.fullmatch(address or "")
    if not found or not 1 <= int(found.group(2)) <= 65535:
        raise InputError("--scheduler", f"expected an address like tcp://host:8786, got {address!r:.60}")


LOCAL_CLUSTER_CONFIG = {
    "distributed.scheduler.allowed-failures": 1,  # a dead worker's flight is retried once
    "distributed.worker.daemon": False,
    # A worker samples its own stack every 10 ms and keeps an hour of those profiles, and an hour of system-monitor
    # samples: 100+ MB per worker that grows for the first hour of a sweep (measured: +7 MB a minute each), and CPU
    # taken from the flights. Nobody reads them here (the dashboard's profile page would).
    "distributed.worker.profile.enabled": False,
    "distributed.admin.system-monitor.log-length": 120,
}


def start_client(workers: int | None, scheduler: str | None, flights_to_fly: int = 1, should_stop=None):
    """A Dask client: on an existing scheduler (the multi-machine path), or on a LocalCluster of `workers`
    single-threaded processes (JSBSim and the Python law are CPU-bound: one flight per process at a time), no
    more of them than there are flights. Connecting to a scheduler runs in a thread with a hard deadline, polled
    for Ctrl-C: an address that answers with something else must not hang the command."""
    import gc
    import threading

    import dask
    from distributed import Client, LocalCluster

    dask.config.set(LOCAL_CLUSTER_CONFIG)
    if scheduler:
        check_scheduler_address(scheduler)
        _probe(scheduler)
        result: dict = {}

        def connect():
            try:
                result["client"] = Client(scheduler, timeout="10s")
            except BaseException as e:  # noqa: BLE001 - any failure to connect is the same one line
                # Words, not the exception: its traceback holds the half-made Client, whose __del__, run by the
                # garbage collector inside another Client's start, deadlocks distributed's loop lock (seen in the
                # suite). Dropped here and collected in this thread, it closes where nothing else is starting.
                result["why"] = _why_not_connected(e)
                del e
                gc.collect()

        thread = threading.Thread(target=connect, daemon=True)
        thread.start()
        deadline = time.monotonic() + CONNECT_DEADLINE_S
        while thread.is_alive():
            thread.join(0.2)
            if (should_stop is not None and should_stop()) or time.monotonic() > deadline:
                break
        if "client" in result:
            return result["client"]
        why = result.get("why") or _why_not_connected(None)
        if should_stop is not None and should_stop():
            why = "interrupted"
        raise InputError("--scheduler", f"no Dask scheduler answers at {scheduler} ({why})")
    n = min(workers or os.cpu_count() or 1, max(1, flights_to_fly))
    # the scheduler's HTTP server on a free loopback port (a fixed :8787 collides with another cluster's)
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address="127.0.0.1:0",
                           silence_logs=40)
    return Client(cluster)


def refuse_unguarded_script() -> None:
    """A LocalCluster's workers are new processes that import the user's script again (multiprocessing's spawn, Dask's
    default): a sweep started by the script's top level outside `if __name__ == "__main__":` would start again in
    each of them, and fail as Dask's "Nanny failed to start" with a traceback per worker. Refused first, in one line."""
    import ast
    import inspect
    import sys

    import dask

    main = sys.modules.get("__main__")
    path = getattr(main, "__file__", None)
    name = getattr(getattr(main, "__spec__", None), "name", None) or ""
    # not imported again: an interactive session or a notebook (no file), a package's __main__.py (python -m fwjsb.cli,
    # python -m pytest), or workers forked instead of spawned
    if (path is None or name == "__main__" or name.endswith(".__main__")
            or dask.config.get("distributed.worker.multiprocessing-method", "spawn") == "fork"):
        return
    frame = inspect.currentframe()
    while frame is not None and not (frame.f_code.co_name == "<module>" and frame.f_globals is vars(main)):
        frame = frame.f_back
    if frame is None:  # not run by the script's top level (a thread, a callback)
        return
    try:
        statements = ast.parse(Path(path).read_bytes()).body
    except (OSError, SyntaxError, ValueError):
        return
    line = frame.f_lineno
    for statement in statements:  # the top-level statement running now: the guard, or not
        if statement.lineno <= line <= (statement.end_lineno or statement.lineno):
            if isinstance(statement, ast.If) and any(isinstance(n, ast.Name) and n.id == "__name__"
                                                     for n in ast.walk(statement.test)):
                return
            raise RuntimeError(f"{path}, line {line}, starts a sweep outside `if __name__ == \"__main__\":`: its "
                               "worker processes import the script again, and each would start the sweep again; put "
                               "the sweep under that guard")


def _probe(address: str) -> None:
    """A plain TCP connection first: nothing listening is said at once (Dask would retry it for 10 s and, on a busy
    machine, report only its timeout)."""
    import socket

    found = SCHEDULER_ADDRESS.fullmatch(address)
    if found.group(1) != "tcp":
        return
    host, port = address.split("://", 1)[1].rsplit(":", 1)
    try:
        socket.create_connection((host, int(port)), timeout=5).close()
    except ConnectionRefusedError:
        raise InputError("--scheduler", f"no Dask scheduler answers at {address} (nothing listens there: connection "
                         "refused)") from None
    except OSError:
        pass  # unreachable or slow: Dask's own attempt says which, within its deadline


def _why_not_connected(error: BaseException | None) -> str:
    """In words, for one line: what answered at the address, if anything (the causes Dask chains are read too)."""
    if error is None:
        return f"no answer within {CONNECT_DEADLINE_S:g} s"
    chain, seen = [], error
    while seen is not None and len(chain) < 10:
        chain.append(seen)
        seen = seen.__cause__ or seen.__context__
    names = {type(e).__name__ for e in chain}
    text = " ".join(str(e) for e in chain).lower()
    if "ConnectionRefusedError" in names or "refused" in text:
        return "nothing listens there: connection refused"
    if "CommClosedError" in names or "StreamClosedError" in names:
        return "it closed the connection without answering as a Dask scheduler"
    if isinstance(error, TimeoutError) or "timed out" in text:  # asyncio's TimeoutError is this one since 3.11
        return "no answer within 10 s"
    if isinstance(error, OSError):
        return f"it could not be reached ({error.strerror or type(error).__name__})"
    # a server that speaks another protocol: Dask reads its bytes as a frame length (MemoryError) or a header that
    # does not unpack (ValueError, msgpack's errors)
    return f"something answered, but not as a Dask scheduler ({type(error).__name__})"


def quiet_dask_logs() -> None:
    """Only Dask's critical messages in this process: its client logs a lost scheduler's every failed reconnection as
    a traceback, which the command reports in one line (and keeps the rows). Dask sets a level on each of its
    loggers when imported, so each is set here, after the import."""
    import logging

    import distributed  # noqa: F401 - configures Dask's loggers

    for name in list(logging.root.manager.loggerDict):
        if name == "distributed" or name.startswith(("distributed.", "tornado")):
            logging.getLogger(name).setLevel(logging.CRITICAL)


def close_client(client) -> None:
    """Close a client and the LocalCluster it started, if any. A lost scheduler cannot be closed cleanly: that is
    not an error here (the results are written already)."""
    try:
        client.close(timeout=10)
        cluster = getattr(client, "cluster", None)
        if cluster is not None:
            cluster.close()
    except Exception:  # noqa: BLE001 - see above
        pass
