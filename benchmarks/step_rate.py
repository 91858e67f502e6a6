"""Step rate: bare JSBSim fdm.run() vs the plant with adapter and inner loops vs the full closed loop.

All in one process, on the same aircraft, alternating the variants and taking medians so that the
ratios are measured under the same machine load. Run: python benchmarks/step_rate.py
"""

from __future__ import annotations

import math
import statistics
import sys
import time
from dataclasses import replace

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


def closed_loop(guidance_hz: float) -> float:
    flight = run(replace(SCENARIO, controller=replace(SCENARIO.controller, guidance_rate_hz=guidance_hz)))
    return STEPS / flight.metrics["wall_time_s"]


def main() -> None:
    plant = JSBSimPlant("uav3kg", 120)
    guidance_rates = (120.0, 40.0, 20.0)
    results: dict[str, list[float]] = {"bare": [], "inner": [], **{f"closed {g:g}": [] for g in guidance_rates}}
    for _ in range(REPEATS):
        results["bare"].append(bare(plant))
        results["inner"].append(inner_loops(plant))
        for g in guidance_rates:
            results[f"closed {g:g}"].append(closed_loop(g))
    med = {k: statistics.median(v) for k, v in results.items()}
    bare_rate = med["bare"]
    lines = [f"{STEPS} JSBSim steps (100 s of flight at 120 Hz) per run, medians of {REPEATS} interleaved runs",
             f"{'bare fdm.run()':58}{bare_rate:9.0f} steps/s             {bare_rate / 120:6.0f} x real time",
             f"{'plant + adapter + inner loops (120 Hz)':58}{med['inner']:9.0f} steps/s  "
             f"ratio {med['inner'] / bare_rate:.2f}  {med['inner'] / 120:6.0f} x real time"]
    for g in guidance_rates:
        rate = med[f"closed {g:g}"]
        label = f"full closed loop, guidance {g:g} Hz (incl. trim, metrics)"
        lines.append(f"{label:58}{rate:9.0f} steps/s  ratio {rate / bare_rate:.2f}  {rate / 120:6.0f} x real time")
    print("\n".join(lines))
    if "--readme" in sys.argv:
        from pathlib import Path

        from fwjsb.tools.markdown import replace_block

        readme = Path(__file__).resolve().parents[1] / "README.md"
        replace_block(readme, "step-rate", "```\n" + "\n".join(lines) + "\n```")
    assert all(math.isfinite(v) for v in med.values())


if __name__ == "__main__":
    main()
