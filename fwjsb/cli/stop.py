"""The stop flag every command polls: set by SIGINT/SIGTERM, read by the flight loop and between stages.

Small on purpose: the console entry (entry.py) imports it before anything heavy, so a signal during the imports
is kept, and the commands import it too; neither imports the other.
"""

from __future__ import annotations

import signal

EXIT_OK, EXIT_MISSED, EXIT_INPUT, EXIT_FAULT = 0, 1, 2, 3
EXIT_SIGNAL = {signal.SIGINT: 130, signal.SIGTERM: 143}


class _Stop:
    """Set by SIGINT/SIGTERM from the first line of main() on: the flight loop polls it and ends cleanly, and
    every command checks it between stages (loading, flying, writing), so an interruption at any point ends
    with 130/143 and keeps what was flown."""

    signum: int | None = None
    abandon: bool = False  # a Rerun writer thread is stuck: exit with os._exit, not through atexit

    def __call__(self) -> bool:
        return self.signum is not None

    def install(self) -> None:
        """Called first in main(); a signal caught earlier (fwjsb/cli/entry.py) is already in signum."""

        def handler(signum, _frame):
            # Only a flag, also for a second Ctrl-C: what was flown is written first (every write is bounded).
            self.signum = self.signum or signum

        signal.signal(signal.SIGINT, handler)
        signal.signal(signal.SIGTERM, handler)

    @property
    def exit_code(self) -> int:
        return EXIT_SIGNAL.get(self.signum, 130)


STOP = _Stop()


class Interrupted(Exception):
    """Raised between stages once a signal has arrived."""


def check_stop() -> None:
    if STOP():
        raise Interrupted
