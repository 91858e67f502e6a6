"""Guidance rate: does the tracking depend on how often the guidance law runs? The evidence for the default.

Every shipped practical-mode JSBSim scenario, flown with the guidance law (and the recorder) at 10, 20, 40 and
120 Hz; JSBSim and the inner loops stay at 120 Hz. Metrics are the scenario's own (after its expect.after_s),
from rows recorded at the guidance rate.

    python benchmarks/guidance_rate.py [--readme]
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

from fwjsb.resources import SCENARIO_DIR
from fwjsb.scenario import load_scenario
from fwjsb.sim import run

RATES_HZ = (10.0, 20.0, 40.0, 120.0)


def main() -> None:
    scenarios = [sc for sc in (load_scenario(p) for p in sorted(SCENARIO_DIR.glob("*.yaml")))
                 if sc.plant == "jsbsim" and sc.controller.mode == "practical"]
    lines = ["| scenario | guidance (Hz) | e_d RMS (m) | e_d max (m) | airspeed RMS (m/s) | gamma RMS (deg) | "
             "max \\|bank cmd\\| (deg) | fault |", "|---|---:|---:|---:|---:|---:|---:|---|"]
    e_d_rms: dict[tuple[str, float], float] = {}
    for sc in scenarios:
        for hz in RATES_HZ:
            flight = run(load_scenario(SCENARIO_DIR / f"{sc.name}.yaml", [f"controller.guidance_rate_hz={hz:g}"]))
            m, f = flight.metrics, flight.frame
            bank_cmd = math.degrees(float(f.phi_cmd_rad[f.t_s >= sc.expect.after_s].abs().max()))
            e_d_rms[sc.name, hz] = m["cross_track_rms_m"]
            lines.append(f"| {sc.name} | {hz:g} | {m['cross_track_rms_m']:.3g} | {m['cross_track_max_m']:.3g} | "
                         f"{m['airspeed_rms_mps']:.3g} | {math.degrees(m['gamma_rms_rad']):.3g} | {bank_cmd:.3g} | "
                         f"{m['fault'] or 'none'} |")
    lines.append("")
    for hz in RATES_HZ[:-1]:
        change = max(abs(e_d_rms[sc.name, hz] / e_d_rms[sc.name, 120.0] - 1.0) for sc in scenarios)
        lines.append(f"largest change of e_d RMS, {hz:g} Hz against 120 Hz guidance: {100 * change:.1f} %")
    print("\n".join(lines))
    if "--readme" in sys.argv:
        from fwjsb.tools.markdown import replace_block

        replace_block(Path(__file__).resolve().parents[1] / "README.md", "guidance-rate", "\n".join(lines))


if __name__ == "__main__":
    main()
