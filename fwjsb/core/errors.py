"""Errors a user can cause, and faults a flight can end with.

`InputError` is bad input (a scenario, an aircraft name, an impossible value): the CLI prints its one
line and exits 2. `FlightFault` ends a flight; what was recorded is kept and the CLI exits 3.
"""


class InputError(ValueError):
    """Bad input, reported as one located line (`where: what`)."""

    def __init__(self, where: str, what: str):
        self.where = _one_line(where)
        self.what = _one_line(what)
        super().__init__(f"{self.where}: {self.what}" if self.where else self.what)


def _one_line(text: str) -> str:
    """User text (keys, values, file names) may hold newlines or control characters: escape them."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in str(text))


class TrimError(InputError):
    """JSBSim could not trim the airplane at the requested condition."""


class FlightFault(RuntimeError):
    """A named fault that ends a flight (stall, ground contact, non-finite state, ...)."""

    def __init__(self, name: str, detail: str, t_s: float):
        self.name = name
        self.detail = detail
        self.t_s = t_s
        super().__init__(f"{name} at t = {t_s:.2f} s: {detail}")
