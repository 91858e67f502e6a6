"""Waiting in tests for the event they need, not for a guess of how long the machine takes.

A limit here only catches a hang: on a loaded 2-core machine (a laptop during a build: load 7-20) a sweep that
flies in 15 s idle took minutes, so every wait is bounded by HANG_S and says what it waited for when it gives up.
"""

from __future__ import annotations

import subprocess
import time
from collections.abc import Callable
from pathlib import Path

HANG_S = 900.0  # no step of a test takes this long unless it hangs


def wait_until(predicate: Callable[[], object], what: str, limit_s: float = HANG_S, every_s: float = 0.1,
               proc: subprocess.Popen | None = None):
    """predicate()'s first true value, polled every every_s; AssertionError naming `what` after limit_s (or when
    `proc`, the process that was to make it true, has exited first)."""
    deadline = time.monotonic() + limit_s
    while True:
        value = predicate()
        if value:
            return value
        if proc is not None and proc.poll() is not None:
            value = predicate()  # it may have happened just before the exit
            if value:
                return value
            raise AssertionError(f"the process exited ({proc.returncode}) before {what}")
        if time.monotonic() > deadline:
            raise AssertionError(f"waited {limit_s:.0f} s for {what}")
        time.sleep(every_s)


def finish(proc: subprocess.Popen, what: str, limit_s: float = HANG_S) -> tuple[str, str]:
    """proc.communicate() within limit_s, or AssertionError naming what the process was doing (and it is killed)."""
    try:
        return proc.communicate(timeout=limit_s)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.communicate()
        raise AssertionError(f"waited {limit_s:.0f} s for {what}") from None


def children(pid: int) -> list[int]:
    """The process's children (Linux: /proc/PID/task/PID/children)."""
    try:
        return [int(c) for c in Path(f"/proc/{pid}/task/{pid}/children").read_text().split()]
    except (FileNotFoundError, ProcessLookupError, ValueError):
        return []


def catches_stop_signals(pid: int) -> bool:
    """The process has installed its SIGINT and SIGTERM handlers (Linux: the SigCgt mask of /proc/PID/status): fwjsb's
    console script does it first thing (fwjsb/cli/entry.py); a signal before that lands in the interpreter's own
    start-up, which no program can catch. On a loaded machine that start-up alone takes over 0.15 s."""
    try:
        status = Path(f"/proc/{pid}/status").read_text()
    except (FileNotFoundError, ProcessLookupError):
        return False
    caught = next((int(line.split()[1], 16) for line in status.splitlines() if line.startswith("SigCgt:")), 0)
    return all(caught >> (signum - 1) & 1 for signum in (2, 15))  # SIGINT, SIGTERM


def parts_written(folder: Path) -> list[Path]:
    """A sweep's parts written so far (sweep.parts/part-*.parquet: each row as it arrives, every few seconds)."""
    return list((folder / "sweep.parts").glob("part-*.parquet"))
