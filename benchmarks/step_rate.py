"""Step rate: bare JSBSim fdm.run() vs the plant with adapter and inner loops vs the full closed loop.

All in one process, on the same aircraft, alternating the variants and taking medians so that the
ratios are measured under the same machine load. Run: python benchmarks/step_rate.py
"""

from __future__ import annotations

import math
import statistics
import time

from fwjsb.plants.jsbsim_plant import InitialState, JSBSimPlant
from fwjsb.scenario import scenario_from_data
from fwjsb.sim import run
from fwjsb.states import Command

STEPS = 12_000  # 100 s at 120 Hz
REPEATS = 5


def bare(plant: JSBSimPlant) -> float:
    plant.reset(InitialState(airspeed_mps=13.0))
    fdm_run = plant.fdm.run
    t0 = time.perf_counter()
    for _ in range(STEPS):
        fdm_run()
    return STEPS / (time.perf_counter() - t0)


def inner_loops(plant: JSBSimPlant) -> float:
    trim = plant.reset(InitialState(airspeed_mps=13.0))
    plant.apply(Command(trim.thrust_n, trim.theta_rad, 0.0, 0.1))
    step = plant.step
    t0 = time.perf_counter()
    for _ in range(STEPS):
        step()
    return STEPS / (time.perf_counter() - t0)


SCENARIO = scenario_from_data({
    "name": "bench", "plant": "jsbsim", "duration_s": STEPS / 120, "rate_hz": 120,
    "initial": {"x_m": 0, "y_m": -40, "heading_deg": 90, "s0_m": None},
    "references": {"gamma_deg": 0, "altitude_hold_m": 100}, "path": {"type": "circle", "radius_m": 40},
    "controller": {"mode": "practical"}})


def closed_loop() -> float:
    flight = run(SCENARIO)
    return STEPS / flight.metrics["wall_time_s"]


def main() -> None:
    plant = JSBSimPlant("uav3kg", 120)
    results = {"bare": [], "inner": [], "closed": []}
    for _ in range(REPEATS):
        results["bare"].append(bare(plant))
        results["inner"].append(inner_loops(plant))
        results["closed"].append(closed_loop())
    med = {k: statistics.median(v) for k, v in results.items()}
    print(f"steps per run: {STEPS} (100 s of flight at 120 Hz), medians of {REPEATS} interleaved runs")
    bare_rate = med["bare"]
    print(f"bare fdm.run():                          {bare_rate:10.0f} steps/s")
    for label, key in (("plant + adapter + inner loops:", "inner"), ("full closed loop, guidance at 120 Hz", "closed")):
        print(f"{label:41}{med[key]:10.0f} steps/s   ratio {med[key] / bare_rate:.2f}")
    print(f"  (trim, controller, recorder, metrics)  = {med['closed'] / 120:.0f}x real time")
    assert math.isfinite(med["closed"])


if __name__ == "__main__":
    main()
