"""The `fwjsb` console script's first code: SIGINT/SIGTERM are caught from here on, before any module import.

`fwjsb.cli.main.main` installs the real handlers (a flag the flight loop polls); a signal that arrives while Python
imports fwjsb.cli.main, pandas or JSBSim is remembered here and handed over, so the command still ends with 130/143 and
no traceback. (A signal in the interpreter's own first milliseconds, before this file runs, cannot be caught.)
"""

import signal

_early: list[int] = []


def _remember(signum, _frame):
    _early.append(signum)


signal.signal(signal.SIGINT, _remember)
signal.signal(signal.SIGTERM, _remember)


def main() -> int:
    from fwjsb.cli import main as cli

    if _early:
        cli.STOP.signum = _early[0]
    return cli.main()
