"""SIGINT/SIGTERM and a user's code: the stop flag every command polls, and what ends code that never polls it.

The first signal only sets the flag (STOP): the flight loop polls it before every step and every command between its
stages, so the flight ends cleanly, what was flown is written, and the command exits 130/143. That promise holds
only while fwjsb's own code runs. A user's code (a plug-in law's step() that blocks, a module that blocks while it
is imported) never polls the flag, so two things end it:

- a second signal raises KeyboardInterrupt in the main thread, if it is inside a function marked `@interruptible`
  (one that calls a user's code and ends cleanly on KeyboardInterrupt: FlightLoop.step keeps the rows flown and
  ends the flight as interrupted);
- a bounded wait: if the flag has not been polled GRACE_S after the first signal and the main thread is inside an
  interruptible function, the watchdog sends the signal again (the same KeyboardInterrupt); after ESCALATIONS of
  them without the code returning (a law that swallows KeyboardInterrupt), it exits with the signal's code, saying
  that nothing could be saved.

Outside interruptible functions (writing a run's files, merging a sweep's rows) a second signal is only the flag:
every write there is bounded, and interrupting it would lose what it writes. Small and free of imports on purpose:
the console entry installs nothing heavy before it.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
import time

EXIT_SIGNAL = {signal.SIGINT: 130, signal.SIGTERM: 143}
GRACE_S = 5.0  # how long code may go without polling the flag after a signal before it is interrupted
ESCALATIONS = 3  # interruptions sent before giving up on a user's code that does not return

_INTERRUPTIBLE: set = set()  # the code objects of the functions marked @interruptible


def interruptible(func):
    """Mark a function that calls a user's code and ends cleanly when KeyboardInterrupt is raised inside it. The
    function itself is returned: marking costs nothing per call."""
    _INTERRUPTIBLE.add(func.__code__)
    return func


def in_interruptible(frame) -> bool:
    """Whether a frame is inside (called from) a function marked @interruptible."""
    while frame is not None:
        if frame.f_code in _INTERRUPTIBLE:
            return True
        frame = frame.f_back
    return False


class Stop:
    """The flag: set by the first SIGINT/SIGTERM once install() has run (the `fwjsb` command's first line)."""

    signum: int | None = None
    abandon: bool = False  # a Rerun writer thread is stuck: exit with os._exit, not through atexit
    polled: bool = False  # the flag has been read since it was set: fwjsb's own code is ending the command

    def __call__(self) -> bool:
        if self.signum is None:
            return False
        self.polled = True
        return True

    def install(self) -> None:
        """Called first in main(); a signal caught earlier (fwjsb/cli/entry.py) is already in signum."""

        def handler(signum, frame):
            if self.signum is None:
                self.signum = signum
                self._watch(threading.main_thread().ident)
            elif in_interruptible(frame):
                raise KeyboardInterrupt  # a second signal: the user's code in this frame did not return

        self._handler = handler
        signal.signal(signal.SIGINT, handler)
        signal.signal(signal.SIGTERM, handler)
        if self.signum is not None:
            self._watch(threading.main_thread().ident)

    def _watch(self, main_ident: int) -> None:
        def watch():
            stuck = 0
            while stuck < ESCALATIONS:
                time.sleep(GRACE_S)
                frame = sys._current_frames().get(main_ident)
                if self.polled or frame is None:
                    return
                if not in_interruptible(frame):
                    continue  # fwjsb's own code: it polls the flag soon
                stuck += 1
                signal.pthread_kill(main_ident, self.signum)
            os.write(2, f"fwjsb: a law's or plug-in's code did not return {ESCALATIONS * GRACE_S:.0f} s after the "
                        "interruption; exiting without saving\n".encode())
            os._exit(self.exit_code)

        threading.Thread(target=watch, name="fwjsb-stop-watchdog", daemon=True).start()

    _handler = None

    @property
    def installed(self) -> bool:
        """fwjsb's handler owns SIGINT (the `fwjsb` command); a library user's process keeps Python's own, whose
        KeyboardInterrupt is the user's Ctrl-C."""
        return self._handler is not None and signal.getsignal(signal.SIGINT) is self._handler

    @property
    def exit_code(self) -> int:
        return EXIT_SIGNAL.get(self.signum, 130)


STOP = Stop()


def signalled() -> bool:
    """Whether fwjsb's handlers are installed and a signal has arrived: a KeyboardInterrupt then is the stop's, not
    one a user's code raised on its own."""
    return STOP.installed and STOP.signum is not None

