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

from fwjsb.plants.jsbsim_plant import InitialState, InnerLoopSettings, JSBSimPlant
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
    """Plant + adapter + inner loops, wherever the plant runs them."""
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


def closed_loop(guidance_hz: float, inner: str) -> float:
    controller = replace(SCENARIO.controller, guidance_rate_hz=guidance_hz, inner_loops=inner)
    flight = run(replace(SCENARIO, controller=controller))
    return STEPS / flight.metrics["wall_time_s"]


def main() -> None:
    plants = {where: JSBSimPlant("uav3kg", 120, InnerLoopSettings(where=where)) for where in ("python", "jsbsim")}
    guidance_rates = (120.0, 40.0, 20.0)
    keys = ["bare"] + [f"inner {w}" for w in plants] + [f"closed {w} {g:g}" for w in plants for g in guidance_rates]
    results: dict[str, list[float]] = {k: [] for k in keys}
    for _ in range(REPEATS):
        results["bare"].append(bare(plants["python"]))
        for w, plant in plants.items():
            results[f"inner {w}"].append(inner_loops(plant))
            for g in guidance_rates:
                results[f"closed {w} {g:g}"].append(closed_loop(g, w))
    med = {k: statistics.median(v) for k, v in results.items()}
    bare_rate = med["bare"]

    def line(label: str, rate: float, ratio: bool = True) -> str:
        r = f"ratio {rate / bare_rate:.2f}" if ratio else " " * 10
        return f"{label:62}{rate:9.0f} steps/s  {r}  {rate / 120:6.0f} x real time"

    lines = [f"{STEPS} JSBSim steps (100 s of flight at 120 Hz) per run, medians of {REPEATS} interleaved runs",
             line("bare fdm.run()", bare_rate, ratio=False)]
    for w in plants:
        lines.append(line(f"plant + adapter + inner loops in {w} (120 Hz)", med[f"inner {w}"]))
    for w in plants:
        for g in guidance_rates:
            lines.append(line(f"closed loop, inner loops in {w}, guidance {g:g} Hz", med[f"closed {w} {g:g}"]))
    lines.append("(closed loop: trim, controller, recorder and metrics included)")
    print("\n".join(lines))
    if "--readme" in sys.argv:
        from pathlib import Path

        from fwjsb.tools.markdown import replace_block

        readme = Path(__file__).resolve().parents[1] / "README.md"
        replace_block(readme, "step-rate", "```\n" + "\n".join(lines) + "\n```")
    assert all(math.isfinite(v) for v in med.values())


if __name__ == "__main__":
    main()
