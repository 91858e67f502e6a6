"""The flight recorder: preallocated numpy columns, filled row by row, handed to pandas once.

Column names are `t_s` then `quantity_unit` (DESIGN.md). One row per guidance step: the COLUMNS every law records
(the state, the command, the actuators, the references, the motor), then the law's own diagnostics, named by the
law (its `diagnostics` NamedTuple type, fwjsb/control/law.py). Stored column-major
(one contiguous array per column), so pandas and pyarrow take the columns without copying them: a 1-hour
flight recorded at 120 Hz is 125 MB of data and is held once.

A row arrives as a tuple of floats. Writing it across ~40 column arrays costs ~0.85 us; packing it into one
contiguous row (struct.pack_into) costs ~0.35 us. So rows are packed into a small row-major block, and the
block is transposed into the columns when it is full (and when the frame is taken).

The columns computed after the flight (the path's geometry, a law's flight_columns) have their rows reserved in the
same array (`post`), so the frame is one 2-D block over the recording, built in ~0.1 ms, where adding each column to a
frame costs ~0.2 ms (issue 27).
"""

from __future__ import annotations

import math
import struct

import numpy as np
import pandas as pd

from fwjsb.core.states import Command, ReducedState

# The state's columns are ReducedState's fields, in its order (a row starts with *state), under their names
STATE_COLUMNS = tuple({"v_mps": "airspeed_mps"}.get(name, name) for name in ReducedState._fields)
COLUMNS = (
    *STATE_COLUMNS,
    "thrust_cmd_n", "theta_cmd_rad", "q_cmd_rad_s", "tau_cmd_n_m", "omega_cmd_rad_s",  # the command
    "phi_cmd_rad", "throttle", "elevator", "aileron", "rudder",  # what the inner loops sent (NaN: point mass)
    "airspeed_ref_mps", "gamma_ref_rad",
    "power_w", "current_a", "propeller_rpm", "load_factor",
)  # every law's; then the law's diagnostics; with sensors on (scenario sensors:), MEASURED_COLUMNS; after the
# flight sim.run adds the path's geometry (path_s_m, cross_track_m: fwjsb.core.paths.track_errors) and the law's own
# post-flight columns (Controller.flight_columns)

# With sensors on, what the law read: `<state column>_meas` for every ReducedState field but the clock and the thrust
# (the unsuffixed state columns are always the truth). In ReducedState order, fields 1 to 15.
MEASURED_COLUMNS = tuple(f"{name}_meas" for name in STATE_COLUMNS[1:16])
NO_ACTUATORS = (math.nan,) * 5  # the point-mass plant has no bank command, throttle or surfaces


def common_row(st: ReducedState, cmd: Command, actuators, v_ref: float, gamma_ref: float,
               power: tuple[float, float, float, float]) -> tuple[float, ...]:
    """The COLUMNS part of a row. actuators: the plant's Actuators (None on the point-mass plant)."""
    act = (actuators.phi_cmd_rad, actuators.throttle, actuators.elevator, actuators.aileron,
           actuators.rudder) if actuators is not None else NO_ACTUATORS
    return (*st, cmd.thrust_n, cmd.theta_d_rad, cmd.q_d_rad_s, cmd.tau_n_m, cmd.omega_rad_s, *act, v_ref, gamma_ref,
            *power)


BLOCK_ROWS = 1024  # ~290 kB: stays in cache while it fills


INITIAL_ROWS = 16_384  # columns start this long (or the planned length, if shorter) and double as needed


class Recorder:
    """Rows of `columns` (COLUMNS and a law's diagnostics). Memory grows with what is flown, not with what was
    planned: a flight that faults after a second holds a second of rows (scenario.MAX_RECORDED_ROWS caps the plan
    at validation)."""

    def __init__(self, rows: int, columns: tuple[str, ...] = COLUMNS, post: tuple[str, ...] = ()):
        names = (*columns, *post)
        if len(set(names)) != len(names):
            raise ValueError(f"recorder columns repeat a name: {sorted(c for c in names if names.count(c) > 1)}")
        self.columns = tuple(columns)  # what append() takes, in a row's order
        self.post = tuple(post)  # filled after the flight (set_post), NaN until then
        self._names = pd.Index(names, dtype=object)
        self._data = np.full((len(names), max(1, min(rows, INITIAL_ROWS))), np.nan)
        self._block = np.empty((BLOCK_ROWS, len(columns)))
        self._pack = struct.Struct(f"={len(columns)}d").pack_into
        self._row_bytes = 8 * len(columns)
        self._in_block = 0  # rows packed in the block, not yet in the columns
        self._stored = 0  # rows in the columns

    @property
    def count(self) -> int:
        return self._stored + self._in_block

    def append(self, row: tuple[float, ...]) -> None:
        self._pack(self._block, self._in_block * self._row_bytes, *row)
        self._in_block += 1
        if self._in_block == BLOCK_ROWS:
            self._flush()

    def _flush(self) -> None:
        n, start = self._in_block, self._stored
        if start + n > self._data.shape[1]:  # double (amortised: each row is copied about once)
            grown = np.full((len(self._names), max(start + n, 2 * self._data.shape[1])), np.nan)
            grown[:, :start] = self._data[:, :start]
            self._data = grown
        self._data[:len(self.columns), start:start + n] = self._block[:n].T
        self._stored += n
        self._in_block = 0

    def last_t_s(self) -> float:
        """Time of the last recorded row (0 before the first)."""
        if self._in_block:
            return float(self._block[self._in_block - 1, 0])
        return float(self._data[0, self._stored - 1]) if self._stored else 0.0

    def columns_since(self, start: int) -> dict[str, np.ndarray]:
        """The rows from `start` on, a view of each column (the live viewer's next piece; valid until the next
        append). Moving the packed rows into the columns early changes no value."""
        self._flush()
        return {name: self._data[j, start:self._stored] for j, name in enumerate(self.columns)}

    def set_post(self, name: str, values: np.ndarray) -> None:
        """A post-flight column's values for every recorded row."""
        self._flush()
        self._data[len(self.columns) + self.post.index(name), :self._stored] = values

    def arrays(self) -> dict[str, np.ndarray]:
        """Every column (the post-flight ones too) as a view of its recorded rows."""
        self._flush()
        return {name: self._data[j, :self._stored] for j, name in enumerate(self._names)}

    def frame(self) -> pd.DataFrame:
        """The recorded rows, the post-flight columns after them, as a DataFrame over the same memory (no copy)."""
        self._flush()
        return pd.DataFrame(self._data[:, :self._stored].T, columns=self._names, copy=False)
