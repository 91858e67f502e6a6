"""The flight recorder: preallocated numpy columns, filled row by row, handed to pandas once.

Column names are `t_s` then `quantity_unit` (DESIGN.md). One row per guidance step. Stored column-major
(one contiguous array per column), so pandas and pyarrow take the columns without copying them: a 1-hour
flight at 120 Hz is 150 MB of data and is held once.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

COLUMNS = (
    "t_s", "x_m", "y_m", "h_m", "airspeed_mps", "ground_speed_mps", "gamma_rad", "theta_rad", "alpha_rad",
    "q_rad_s", "phi_rad", "beta_rad", "p_rad_s", "r_rad_s", "psi_rad", "course_rad", "thrust_n",
    "e_s_m", "e_d_m", "s_m", "psi_tilde_rad", "delta_rad", "s_dot_mps",
    "thrust_cmd_n", "alpha_cmd_rad", "theta_cmd_rad", "q_cmd_rad_s", "tau_cmd_n_m", "omega_cmd_rad_s",
    "phi_cmd_rad", "throttle", "elevator", "aileron", "rudder",
    "airspeed_ref_mps", "gamma_ref_rad",
)  # sim.run appends the Lyapunov columns (control/lyapunov.LYAPUNOV_COLUMNS), computed after the flight


class Recorder:
    def __init__(self, rows: int):
        self._data = np.full((len(COLUMNS), max(rows, 1)), np.nan)
        self.count = 0

    def append(self, row: tuple[float, ...]) -> None:
        if self.count >= self._data.shape[1]:  # a flight may run a step longer than planned by rounding
            extra = np.full((len(COLUMNS), max(16, self._data.shape[1] // 4)), np.nan)
            self._data = np.hstack([self._data, extra])
        self._data[:, self.count] = row
        self.count += 1

    def frame(self) -> pd.DataFrame:
        """The recorded rows as a DataFrame over the same memory (no copy)."""
        n = self.count
        return pd.DataFrame({name: self._data[j, :n] for j, name in enumerate(COLUMNS)}, copy=False)
