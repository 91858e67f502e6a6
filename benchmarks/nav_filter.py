"""What the navigation filter costs: the same 40 Hz flight on the truth (preset none), on each preset's sensors with
the filter (estimator ekf) and with the fill-in, measured side by side in one process (best of several runs, the
order rotated so that a load change hits every case alike), and the filter's own cost per guidance step (the time
inside Sensors.measure, which samples the sensors and runs the filter).

    python benchmarks/nav_filter.py [--readme]

Target (issue 24): a flight with the filter at most 1.5x the same flight on preset none.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from fwjsb.core.resources import SCENARIO_DIR  # noqa: E402
from fwjsb.flight.loop import run  # noqa: E402
from fwjsb.scenario.loader import load_scenario  # noqa: E402
from fwjsb.sensors import models  # noqa: E402

SCENARIO = SCENARIO_DIR / "circle-r40-wind-3mps.yaml"  # 120 s at 40 Hz: 4800 guidance steps
REPEATS = 5
TARGET = 1.5  # issue 24
CASES = {"truth (preset none)": [],
         **{f"{p}, ekf": [f"sensors={{preset: {p}}}"] for p in ("px4_sih", "px4_gazebo", "ardupilot_sitl")},
         "px4_sih, fill_in": ["sensors={preset: px4_sih, estimator: fill_in}"]}


class _Timed:
    """Sensors.measure with a stopwatch around it."""

    def __init__(self):
        self.seconds, self.calls = 0.0, 0
        self._measure = models.Sensors.measure

    def __enter__(self):
        timed = self

        def measure(sensors, *args):
            t0 = time.perf_counter()
            out = timed._measure(sensors, *args)
            timed.seconds += time.perf_counter() - t0
            timed.calls += 1
            return out

        models.Sensors.measure = measure
        return self

    def __exit__(self, *exc):
        models.Sensors.measure = self._measure


def main() -> None:
    scenarios = {name: load_scenario(SCENARIO, sets) for name, sets in CASES.items()}
    best = {name: float("inf") for name in CASES}
    per_step = {name: float("inf") for name in CASES}
    names = list(CASES)
    for r in range(REPEATS):
        for name in names[r % len(names):] + names[:r % len(names)]:
            with _Timed() as timer:
                t0 = time.perf_counter()
                flight = run(scenarios[name])
                wall = time.perf_counter() - t0
            best[name] = min(best[name], wall)
            if timer.calls:
                per_step[name] = min(per_step[name], timer.seconds / timer.calls)
            assert flight.metrics["fault"] is None, (name, flight.metrics["fault"])
    base = best["truth (preset none)"]
    steps = scenarios["truth (preset none)"].guidance_steps
    lines = [f"{SCENARIO.name}: {steps} guidance steps at 40 Hz, best of {REPEATS}, one process:",
             f"  {'case':28s} {'flight':>8s} {'x truth':>8s} {'sensors + filter per step':>26s}"]
    for name in CASES:
        cost = "" if per_step[name] == float("inf") else f"{per_step[name] * 1e6:.0f} us"
        lines.append(f"  {name:28s} {best[name]:7.3f}s {best[name] / base:7.2f}x {cost:>26s}")
    lines.append(f"  the truth flight itself: {base / steps * 1e6:.0f} us per guidance step (JSBSim's 3 steps, the "
                 "inner loops, the law, the recorder)")
    ratios = [best[n] / base for n in CASES if n.endswith(", ekf")]
    met = "met" if max(ratios) <= TARGET else "NOT met"
    lines.append(f"  target: a flight with the filter at most {TARGET:g}x the truth flight: {met} "
                 f"({min(ratios):.2f}-{max(ratios):.2f}x)")
    print("\n".join(lines))
    if "--readme" in sys.argv:
        from fwjsb.outputs.markdown import replace_block

        replace_block(ROOT / "README.md", "nav-filter", "```\n" + "\n".join(lines) + "\n```")


if __name__ == "__main__":
    main()
