"""The golden trajectory: a short calm JSBSim flight stored as CSV, compared column by column by the tests.

    python -m tools.golden   # re-record tests/golden/circle-r40-calm-10s.csv after an intended change
"""

from __future__ import annotations

from pathlib import Path

from fwjsb.core.resources import SCENARIO_DIR
from fwjsb.flight.loop import run
from fwjsb.scenario.loader import load_scenario

GOLDEN = Path(__file__).resolve().parents[1] / "tests" / "golden" / "circle-r40-calm-10s.csv"
COLUMNS = ["t_s", "x_m", "y_m", "h_m", "airspeed_mps", "gamma_rad", "theta_rad", "phi_rad", "psi_rad", "e_s_m",
           "e_d_m", "thrust_cmd_n", "theta_cmd_rad", "omega_cmd_rad_s", "throttle", "elevator", "aileron", "rudder"]
EVERY = 2  # rows: 20 Hz of the 40 Hz guidance


def golden_flight():
    flight = run(load_scenario(SCENARIO_DIR / "circle-r40-calm.yaml", ["duration_s=10"]))
    return flight.frame[COLUMNS].iloc[::EVERY].reset_index(drop=True)


def main() -> None:
    GOLDEN.parent.mkdir(parents=True, exist_ok=True)
    golden_flight().to_csv(GOLDEN, index=False, float_format="%.9g")
    print(f"wrote {GOLDEN}")


if __name__ == "__main__":
    main()
