"""The flight recorder: preallocated numpy columns, filled row by row, handed to pandas once.

Column names are `t_s` then `quantity_unit` (DESIGN.md). One row per guidance step.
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
    "airspeed_ref_mps", "gamma_ref_rad", "lyapunov_v",
    "lyapunov_speed", "lyapunov_gamma", "lyapunov_pitch", "lyapunov_along", "lyapunov_cross", "lyapunov_heading",
)


class Recorder:
    def __init__(self, rows: int):
        self._data = np.full((rows, len(COLUMNS)), np.nan)
        self.count = 0

    def append(self, row: tuple[float, ...]) -> None:
        if self.count >= len(self._data):  # a flight may run a step longer than planned by rounding
            self._data = np.vstack([self._data, np.full_like(self._data[: max(16, len(self._data) // 4)], np.nan)])
        self._data[self.count] = row
        self.count += 1

    def frame(self) -> pd.DataFrame:
        return pd.DataFrame(self._data[: self.count].copy(), columns=list(COLUMNS))
