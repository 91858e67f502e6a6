"""The sensed twins of shipped scenarios: the same flight on what an autopilot measures (sensors: preset).

    python -m tools.sensed_twins    # fly each base under each preset, (re)write fwjsb/scenarios/<twin>.yaml

Each twin keeps its base's expect block where it holds with the sensors; where the sensors cost more, the bound is
raised to 1.3x what is measured (rounded up to 0.05 m) and the description says so, with the numbers: a bound
set from what the law really achieves, not loosened until it passes (the base file keeps its own bounds).
"""

from __future__ import annotations

import math
from pathlib import Path

from fwjsb.core import yamlio
from fwjsb.core.resources import SCENARIO_DIR
from fwjsb.flight.loop import run
from fwjsb.scenario.loader import load_scenario

BASES = ("circle-r40-calm", "circle-r40-wind-3mps", "line-offset-30m", "figure-eight")
PRESETS = {
    "px4_sih": "PX4 SIH's (fwjsb/sensors/presets.py: IMU at 200 Hz, gyro 0.14/0.07/0.03 rad/s and accelerometer "
               "0.5/1.7/1.4 m/s^2 per sample, magnetometer 0.02 gauss at 50 Hz, GPS 8 Hz with 2.5 cm Markov error, "
               "pitot 1 Pa at 8 Hz, baro 0.08 m), read through the navigation filter (fwjsb/sensors/ekf.py)",
    "ardupilot_sitl": "ArduPilot SITL's (fwjsb/sensors/presets.py: IMU at 1 kHz, GPS 5 Hz, 100 ms late, pitot 2 Pa "
                      "uniform on V^2 / 1.99 at 10 Hz and low-passed, baro 0.2 m uniform), read through the navigation "
                      "filter (fwjsb/sensors/ekf.py)",
}
BOUNDED = ("cross_track_rms_m", "cross_track_max_m")


def _wrap(text: str, width: int = 116) -> list[str]:
    lines, cur = [], ""
    for word in text.split():
        if cur and len(cur) + 1 + len(word) > width:
            lines.append("  " + cur)
            cur = word
        else:
            cur = f"{cur} {word}" if cur else word
    return [*lines, "  " + cur] if cur else lines


def twin(base: str, preset: str) -> tuple[str, list[str]]:
    text = (SCENARIO_DIR / f"{base}.yaml").read_text()
    m = run(load_scenario(SCENARIO_DIR / f"{base}.yaml", [f"sensors.preset={preset}"])).metrics
    bounds = dict(yamlio.parse_document(text.encode()).data["expect"].get("max", {}))
    raised = []
    for key in BOUNDED:
        if key in bounds and m[key] > bounds[key]:
            new = math.ceil(1.3 * m[key] * 20) / 20
            raised.append(f"{key} {bounds[key]:g} -> {new:g} (measured {m[key]:.3g})")
            bounds[key] = new
    why = ("The base's bounds hold with these sensors" if not raised else
           "Bounds raised from the base's where the sensors cost more: " + "; ".join(raised))
    desc = (f"{base} flown on what an autopilot measures: the sensors and estimates of {PRESETS[preset]}, for the law "
            f"and its inner loops, instead of the true state. Measured: cross-track RMS {m['cross_track_rms_m']:.3g} "
            f"m, max {m['cross_track_max_m']:.3g} m, airspeed RMS {m['airspeed_rms_mps']:.3g} m/s. {why}.")
    out, in_description = [], False
    for line in text.splitlines():
        if in_description and line.startswith("  "):
            continue
        in_description = False
        if line.startswith("name:"):
            out.append(f"name: {base}-{preset.replace('_', '-')}")
        elif line.startswith("description:"):
            out += ["description: |", *_wrap(desc)]
            in_description = True
        elif line.startswith("expect:"):
            out += [f"sensors: {{preset: {preset}}}", line]
        elif line.startswith("  max:") and raised:
            out.append("  max: {" + ", ".join(f"{k}: {v:g}" for k, v in bounds.items()) + "}")
        else:
            out.append(line)
    return "\n".join(out) + "\n", raised


def main() -> None:
    for base in BASES:
        for preset in PRESETS:
            text, raised = twin(base, preset)
            path = SCENARIO_DIR / f"{base}-{preset.replace('_', '-')}.yaml"
            Path(path).write_text(text)
            print(f"wrote {path.name}" + (f" (raised: {'; '.join(raised)})" if raised else ""))


if __name__ == "__main__":
    main()
