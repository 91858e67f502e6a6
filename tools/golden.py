"""The golden trajectories, short JSBSim flights stored as CSV and compared column by column by the tests:
circle-r40-calm's first 10 s (the paper's law, to tolerances across machines), and npfg_tecs's offboard path
following on the figure-eight (every recorded column, to the bit: path_mode offboard is the flight npfg_tecs flew
before PX4 missions, so a change to it is a change to that flight).

    python -m tools.golden   # re-record both after an intended change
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
OFFBOARD_GOLDEN = GOLDEN.parent / "figure-eight-npfg-tecs-offboard-4s.csv"
OFFBOARD_EVERY = 4  # rows: 10 Hz of the 40 Hz guidance, every column
OFFBOARD_SETS = ["controller={law: npfg_tecs, path_mode: offboard}", "duration_s=4"]


def golden_flight():
    flight = run(load_scenario(SCENARIO_DIR / "circle-r40-calm.yaml", ["duration_s=10"]))
    return flight.frame[COLUMNS].iloc[::EVERY].reset_index(drop=True)


def offboard_flight():
    flight = run(load_scenario(SCENARIO_DIR / "figure-eight.yaml", OFFBOARD_SETS))
    return flight.frame.iloc[::OFFBOARD_EVERY].reset_index(drop=True)


def main() -> None:
    GOLDEN.parent.mkdir(parents=True, exist_ok=True)
    golden_flight().to_csv(GOLDEN, index=False, float_format="%.9g")
    print(f"wrote {GOLDEN}")
    offboard_flight().to_csv(OFFBOARD_GOLDEN, index=False, float_format="%.17g")  # 17 digits: a float64 exactly
    print(f"wrote {OFFBOARD_GOLDEN}")


if __name__ == "__main__":
    main()
