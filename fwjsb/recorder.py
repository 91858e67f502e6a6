"""The flight recorder: preallocated numpy columns, filled row by row, handed to pandas once.

Column names are `t_s` then `quantity_unit` (DESIGN.md). One row per guidance step. Stored column-major
(one contiguous array per column), so pandas and pyarrow take the columns without copying them: a 1-hour
flight recorded at 120 Hz is 125 MB of data and is held once.

A row arrives as a tuple of floats. Writing it across 36 column arrays costs ~0.85 us; packing it into one
contiguous row (struct.pack_into) costs ~0.35 us. So rows are packed into a small row-major block, and the
block is transposed into the columns when it is full (and when the frame is taken).
"""

from __future__ import annotations

import struct

import numpy as np
import pandas as pd

COLUMNS = (
    "t_s", "x_m", "y_m", "h_m", "airspeed_mps", "ground_speed_mps", "gamma_rad", "theta_rad", "alpha_rad",
    "q_rad_s", "phi_rad", "beta_rad", "p_rad_s", "r_rad_s", "psi_rad", "course_rad", "thrust_n",
    "e_s_m", "e_d_m", "s_m", "psi_tilde_rad", "delta_rad", "s_dot_mps",
    "thrust_cmd_n", "alpha_cmd_rad", "theta_cmd_rad", "q_cmd_rad_s", "tau_cmd_n_m", "omega_cmd_rad_s",
    "phi_cmd_rad", "throttle", "elevator", "aileron", "rudder",
    "airspeed_ref_mps", "gamma_ref_rad",
    "power_w", "current_a", "propeller_rpm", "load_factor",
)  # sim.run appends the Lyapunov columns (control/lyapunov.LYAPUNOV_COLUMNS), computed after the flight

BLOCK_ROWS = 1024  # ~290 kB: stays in cache while it fills


INITIAL_ROWS = 16_384  # columns start this long (or the planned length, if shorter) and double as needed


class Recorder:
    """Rows of COLUMNS. Memory grows with what is flown, not with what was planned: a flight that faults after
    a second holds a second of rows (scenario.MAX_RECORDED_ROWS caps the plan at validation)."""

    def __init__(self, rows: int):
        self._data = np.full((len(COLUMNS), max(1, min(rows, INITIAL_ROWS))), np.nan)
        self._block = np.empty((BLOCK_ROWS, len(COLUMNS)))
        self._pack = struct.Struct(f"={len(COLUMNS)}d").pack_into
        self._row_bytes = 8 * len(COLUMNS)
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
            grown = np.full((len(COLUMNS), max(start + n, 2 * self._data.shape[1])), np.nan)
            grown[:, :start] = self._data[:, :start]
            self._data = grown
        self._data[:, start:start + n] = self._block[:n].T
        self._stored += n
        self._in_block = 0

    def last_t_s(self) -> float:
        """Time of the last recorded row (0 before the first)."""
        if self._in_block:
            return float(self._block[self._in_block - 1, 0])
        return float(self._data[0, self._stored - 1]) if self._stored else 0.0

    def frame(self) -> pd.DataFrame:
        """The recorded rows as a DataFrame over the same memory (no copy)."""
        self._flush()
        n = self._stored
        return pd.DataFrame({name: self._data[j, :n] for j, name in enumerate(COLUMNS)}, copy=False)
