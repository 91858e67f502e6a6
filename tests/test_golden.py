"""A golden trajectory: the first 10 s of circle-r40-calm, column by column against a stored baseline.

An intended behaviour change re-records it (python -m tools.golden) in the same commit.
"""

import numpy as np
import pandas as pd

from tools.golden import GOLDEN, golden_flight

# Absolute tolerances per column: well above floating-point noise across machines, well below any real change.
TOLERANCE = {"t_s": 1e-9, "x_m": 1e-3, "y_m": 1e-3, "h_m": 1e-3, "airspeed_mps": 1e-4, "e_s_m": 1e-3,
             "e_d_m": 1e-3, "thrust_cmd_n": 1e-3}
DEFAULT_TOLERANCE = 1e-5  # angles (rad), normalised actuators
HEADINGS = {"psi_rad"}  # JSBSim's heading is in [0, 2 pi): a heading of -1e-16 is recorded as 6.28318, and equals 0


def test_circle_r40_calm_first_10s_matches_the_golden_trajectory():
    baseline = pd.read_csv(GOLDEN)
    now = golden_flight()
    assert list(now.columns) == list(baseline.columns)
    assert len(now) == len(baseline), f"{len(now)} rows, baseline {len(baseline)}"
    problems = []
    for col in baseline.columns:
        diff = np.abs(now[col].to_numpy() - baseline[col].to_numpy())
        if col in HEADINGS:
            diff = np.abs(np.remainder(diff + np.pi, 2.0 * np.pi) - np.pi)  # the angle between the two headings
        tol = TOLERANCE.get(col, DEFAULT_TOLERANCE)
        if np.any(diff > tol):
            i = int(np.argmax(diff))
            problems.append(f"{col}: differs by {diff[i]:.3g} (tolerance {tol:g}) at t = {baseline.t_s[i]:.3f} s "
                            f"(now {now[col][i]:.6g}, baseline {baseline[col][i]:.6g})")
    assert not problems, "golden trajectory changed:\n" + "\n".join(problems)
