"""Progress for the commands that fly (run, check, compare, sweep), on standard error.

On a terminal: a live bar per task (rich's), removed when the command ends. Elsewhere (CI, a notebook, a log): a
line per task every LINE_EVERY_S seconds while it runs (done/total, elapsed, time left), and a last one when a task
that printed ends; a task shorter than that prints nothing. Worker processes (check --jobs) draw nothing: their
parent shows one task for the whole command.
"""

from __future__ import annotations

import contextlib
import math
import sys
import time

LINE_EVERY_S = 5.0

_current: list[Progress] = []  # the innermost open Progress, which tasks of nested calls join
_disabled: list[bool] = [False]


def _duration(seconds: float) -> str:
    if not math.isfinite(seconds):
        return "?"
    seconds = int(round(seconds))
    h, rest = divmod(seconds, 3600)
    return f"{h}h{rest // 60:02d}m" if h else (f"{rest // 60}m{rest % 60:02d}s" if rest >= 60 else f"{rest}s")


class Task:
    """One thing being done: update(done) with done out of total."""

    def __init__(self, progress: Progress, label: str, total: float, unit: str):
        self.progress, self.label, self.total, self.unit = progress, label, float(total), unit
        self.t0 = time.monotonic()
        self.printed_at: float | None = None
        self.done = 0.0
        self.ended = False
        self.rich_id = progress.rich.add_task(label, total=self.total) if progress.rich is not None else None

    def update(self, done: float, note: str = "") -> None:
        self.done = done
        p = self.progress
        if p.rich is not None:
            p.rich.update(self.rich_id, completed=done, description=f"{self.label} {note}".rstrip())
            return
        now = time.monotonic()
        last = self.printed_at if self.printed_at is not None else self.t0
        finished = done >= self.total
        if now - last >= p.every_s or (finished and self.printed_at is not None):
            self.printed_at = now
            p.line(self, note)

    def finish(self, done: float, note: str = "") -> None:
        """The task has ended at `done`, which may be short of total (a flight ended by its path's end, a fault or
        Ctrl-C: `note` says which); a task that printed prints its last line, with no time left in it."""
        self.done, self.ended = done, True
        p = self.progress
        if p.rich is not None:
            p.rich.update(self.rich_id, completed=done, description=f"{self.label} {note}".rstrip())
        elif self.printed_at is not None:
            p.line(self, note)

    def text(self, note: str = "") -> str:
        elapsed = time.monotonic() - self.t0
        rate = self.done / elapsed if elapsed > 0 else math.nan
        left = (self.total - self.done) / rate if rate > 0 else math.nan
        share = 100.0 * self.done / self.total if self.total > 0 else 100.0
        digits = 0 if self.total >= 10 or self.total == int(self.total) else 1  # a 0.5 s flight is not "0/0 s"
        done = f"{self.done:,.{digits}f}/{self.total:,.{digits}f}" + (f" {self.unit}" if self.unit else "")
        return (f"{self.label}: {done} ({share:.0f} %), {_duration(elapsed)} elapsed"
                + ("" if self.ended else f", ~{_duration(left)} left") + (f", {note}" if note else ""))


class Progress:
    """`with Progress() as p: task = p.add(label, total, unit); task.update(done)`."""

    def __init__(self, stream=None, every_s: float | None = None, live: bool | None = None):
        self.stream = stream if stream is not None else sys.stderr
        self.live = (hasattr(self.stream, "isatty") and self.stream.isatty()) if live is None else live
        self.every_s = LINE_EVERY_S if every_s is None else every_s
        self.rich = None

    def __enter__(self) -> Progress:
        if self.live:
            from rich.console import Console
            from rich.progress import BarColumn, TaskProgressColumn, TextColumn, TimeElapsedColumn, TimeRemainingColumn
            from rich.progress import Progress as RichProgress

            self.rich = RichProgress(TextColumn("{task.description}"), BarColumn(), TaskProgressColumn(),
                                     TimeElapsedColumn(), TimeRemainingColumn(), console=Console(file=self.stream),
                                     transient=True)
            self.rich.__enter__()
        _current.append(self)
        return self

    def __exit__(self, *exc) -> None:
        _current.remove(self)
        if self.rich is not None:
            self.rich.__exit__(*exc)

    def add(self, label: str, total: float, unit: str = "") -> Task:
        return Task(self, label, total, unit)

    def line(self, task: Task, note: str = "") -> None:
        self.stream.write(task.text(note) + "\n")
        self.stream.flush()


@contextlib.contextmanager
def joined(stream=None):
    """The open Progress (so that a command's flights share its bars), or a new one for this call."""
    if _current:
        yield _current[-1]
    else:
        with Progress(stream) as p:
            yield p


def disabled() -> bool:
    return _disabled[0]


@contextlib.contextmanager
def silenced():
    """No progress in here (a worker process of check --jobs: its parent draws for it)."""
    before, _disabled[0] = _disabled[0], True
    try:
        yield
    finally:
        _disabled[0] = before
