"""Step rate: bare JSBSim fdm.run() vs the plant with adapter and inner loops vs the full closed loop.

All in one process, on the same aircraft. Each repeat measures the bare rate and then every variant, and each
variant's ratio is taken against the bare rate of its own repeat (the machine is shared: its speed drifts
between repeats, much less within one); the figures are medians over the repeats.

The closed loop is a whole flight: JSBSim load and trim, controller, inner loops, recorder, metrics, and the
Rerun recording written to a .rrd. For context, the same run measures bare fdm.run() on JSBSim's own c172p at
60 Hz, the set-up jsbgym integrates its ~1,400 simulated seconds per wall second on (its agent acts at 5 Hz,
every 12th step).

    python benchmarks/step_rate.py [--readme]
"""

from __future__ import annotations

import math
import statistics
import sys
import tempfile
import time
from pathlib import Path

import jsbsim
from machine import Load

from fwjsb.core.states import Command
from fwjsb.flight.loop import run
from fwjsb.outputs.viewer.files import write_rrd
from fwjsb.plants.jsbsim.plant import InitialState, InnerLoopSettings, JSBSimPlant
from fwjsb.scenario.loader import scenario_from_data

STEPS = 12_000  # 100 s at 120 Hz
REPEATS = 7
GUIDANCE_HZ = (120.0, 40.0, 20.0)
WHERE = ("python", "jsbsim")


def bare(plant: JSBSimPlant) -> float:
    plant.reset(InitialState(airspeed_mps=13.0))
    fdm_run = plant.fdm.run
    t0 = time.perf_counter()
    for _ in range(STEPS):
        fdm_run()
    return STEPS / (time.perf_counter() - t0)


def bare_c172p() -> float:
    """JSBSim's c172p at 60 Hz, cruising: the aircraft and rate of jsbgym's figure."""
    fdm = jsbsim.FGFDMExec(jsbsim.get_default_root_dir(), None)
    fdm.load_model("c172p")
    fdm.set_dt(1.0 / 60.0)
    fdm["ic/h-sl-ft"], fdm["ic/vc-kts"] = 5000.0, 100.0
    fdm.run_ic()
    fdm["propulsion/set-running"] = -1
    fdm_run = fdm.run
    t0 = time.perf_counter()
    for _ in range(STEPS):
        fdm_run()
    return STEPS / (time.perf_counter() - t0)


def inner_loops(plant: JSBSimPlant) -> float:
    """Plant + adapter + inner loops, wherever the plant runs them."""
    trim = plant.reset(InitialState(airspeed_mps=13.0))
    plant.apply(Command(trim.thrust_n, trim.theta_rad, 0.0, 0.1))
    t0 = time.perf_counter()
    plant.advance(STEPS)
    return STEPS / (time.perf_counter() - t0)


def io_floor(plant: JSBSimPlant) -> float:
    """The floor under any guidance law at 40 Hz: read the state, write a (constant) command, three JSBSim steps
    with the inner loops - no law, no recorder, no fault checks."""
    trim = plant.reset(InitialState(airspeed_mps=13.0))
    command = Command(trim.thrust_n, trim.theta_rad, 0.0, 0.0)
    observe, apply, advance = plant.observe, plant.apply, plant.advance
    t0 = time.perf_counter()
    for _ in range(STEPS // 3):
        observe()
        apply(command)
        advance(3)
    return STEPS / (time.perf_counter() - t0)


SCENARIO = scenario_from_data({
    "name": "bench", "plant": "jsbsim", "duration_s": STEPS / 120, "rate_hz": 120,
    "initial": {"x_m": 0, "y_m": -40, "heading_deg": 90, "s0_m": None},
    "references": {"gamma_deg": 0, "altitude_hold_m": 100}, "path": {"type": "circle", "radius_m": 40},
    "controller": {"mode": "practical"}})


def closed_loop(guidance_hz: float, inner: str, out_dir: str, rate_hz: float = 120.0) -> tuple[float, float]:
    """(steps/s of the whole flight, steps/s of its guidance loop alone)."""
    controller = SCENARIO.controller.model_copy(update={"guidance_rate_hz": guidance_hz, "inner_loops": inner})
    t0 = time.perf_counter()
    flight = run(SCENARIO.model_copy(update={"controller": controller, "rate_hz": rate_hz}))
    assert flight.status == "completed", f"the benchmark flight ended early: {flight.fault}"
    write_rrd(Path(out_dir) / "bench.rrd", flight)
    steps = SCENARIO.duration_s * rate_hz
    return steps / (time.perf_counter() - t0), steps / flight.metrics["loop_wall_time_s"]


def guidance_cycle_us() -> float:
    """The Python part of one 40 Hz guidance cycle alone (observe, law, apply, record, fault checks): sim.run with
    JSBSim's steps skipped, so the airplane stands still. Fastest of a few flights (a floor, not a median)."""
    real_advance = JSBSimPlant.advance
    JSBSimPlant.advance = lambda self, steps: True
    try:
        times = []
        for _ in range(5):
            flight = run(SCENARIO.model_copy(update={"controller": SCENARIO.controller.model_copy(
                update={"guidance_rate_hz": 40.0})}))
            times.append(flight.metrics["loop_wall_time_s"] / len(flight.frame))
    finally:
        JSBSimPlant.advance = real_advance
    return 1e6 * min(times)


def main() -> None:
    plants = {w: JSBSimPlant("uav3kg", 120, InnerLoopSettings(where=w)) for w in WHERE}
    rates: dict[str, list[float]] = {}
    ratios: dict[str, list[float]] = {}

    def record(key: str, rate: float, bare_rate: float) -> None:
        rates.setdefault(key, []).append(rate)
        ratios.setdefault(key, []).append(rate / bare_rate)

    load = Load()
    with tempfile.TemporaryDirectory() as d:
        for _ in range(REPEATS):
            load.sample()
            b = bare(plants["python"])  # the inner-loop channel is off in this plant: JSBSim alone
            record("bare", b, b)
            record("c172p", bare_c172p(), b)
            record("io floor", io_floor(plants["jsbsim"]), b)
            for w in WHERE:
                record(f"inner {w}", inner_loops(plants[w]), b)
                for g in GUIDANCE_HZ:
                    whole, loop = closed_loop(g, w, d)
                    record(f"closed {w} {g:g}", whole, b)
                    record(f"loop {w} {g:g}", loop, b)
            whole, _ = closed_loop(5.0, "jsbsim", d, rate_hz=60.0)
            record("jsbgym set-up", whole, b)
    rate = {k: statistics.median(v) for k, v in rates.items()}
    ratio = {k: statistics.median(v) for k, v in ratios.items()}

    def line(label: str, key: str, hz: float = 120.0, show_ratio: bool = True) -> str:
        r = f"ratio {ratio[key]:.2f}" if show_ratio else " " * 10
        return f"{label:72}{rate[key]:8.0f} steps/s  {r}  {rate[key] / hz:6.0f} x real time"

    load.sample()
    lines = [f"{STEPS} JSBSim steps (100 s of flight at 120 Hz) per run; medians of {REPEATS} repeats, each ratio "
             f"against the bare rate of its own repeat ({load})",
             line("bare fdm.run(), uav3kg", "bare", show_ratio=False)]
    for w in WHERE:
        lines.append(line(f"plant + adapter + inner loops in {w}", f"inner {w}"))
    lines.append(line("floor at 40 Hz: observe, apply, 3 steps (no law, recorder, checks)", "io floor"))
    for w in WHERE:
        for g in GUIDANCE_HZ:
            lines.append(line(f"closed loop, inner loops in {w}, guidance {g:g} Hz ({120 / g:g} steps/action)",
                              f"closed {w} {g:g}"))
            lines.append(line("    of which the guidance loop alone", f"loop {w} {g:g}"))
    lines.append("(closed loop: a whole flight - load, trim, controller, inner loops, recorder, metrics, .rrd;")
    lines.append(" the loop alone: without JSBSim's load and trim, the metrics and the .rrd)")
    lines.append(f"the Python guidance cycle alone (no JSBSim step between cycles): {guidance_cycle_us():.1f} us")
    lines.append("jsbgym's set-up, for comparison (its figure: ~1,400 x real time on its C172):")
    lines.append(line("  bare fdm.run(), JSBSim's c172p at 60 Hz", "c172p", hz=60.0))
    lines.append(line("  fwjsb closed loop at 60 Hz, guidance 5 Hz (12 steps/action)", "jsbgym set-up", hz=60.0))
    print("\n".join(lines))
    if "--readme" in sys.argv:
        from fwjsb.outputs.markdown import replace_block

        readme = Path(__file__).resolve().parents[1] / "README.md"
        replace_block(readme, "step-rate", "```\n" + "\n".join(lines) + "\n```")
    assert all(math.isfinite(v) for v in rate.values())


if __name__ == "__main__":
    main()
