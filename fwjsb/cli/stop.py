"""The stop flag every command polls (fwjsb/core/interrupts.py: set by SIGINT/SIGTERM, read by the flight loop and
between stages), the exit codes, and the exception raised between stages once a signal has arrived.

Small on purpose: the console entry (entry.py) imports it before anything heavy, so a signal during the imports
is kept, and the commands import it too; neither imports the other.
"""

from __future__ import annotations

from fwjsb.core.interrupts import EXIT_SIGNAL, STOP

EXIT_OK, EXIT_MISSED, EXIT_INPUT, EXIT_FAULT = 0, 1, 2, 3

__all__ = ["EXIT_FAULT", "EXIT_INPUT", "EXIT_MISSED", "EXIT_OK", "EXIT_SIGNAL", "STOP", "Interrupted", "check_stop"]


class Interrupted(Exception):
    """Raised between stages once a signal has arrived."""


def check_stop() -> None:
    if STOP():
        raise Interrupted
