"""Guidance rate: does the tracking depend on how often the guidance law runs? The evidence for the default.

Every shipped practical-mode JSBSim scenario, flown with the guidance law (and the recorder) at 10, 20, 40 and
120 Hz; JSBSim and the inner loops stay at 120 Hz. Metrics are the scenario's own (after its expect.after_s),
from rows recorded at the guidance rate (so a lower rate may also miss a peak of the cross-track error between two
rows).

    python benchmarks/guidance_rate.py [--readme]
"""

from __future__ import annotations

import sys
from pathlib import Path

from fwjsb.core.resources import SCENARIO_DIR
from fwjsb.flight.loop import run
from fwjsb.scenario.loader import load_scenario

RATES_HZ = (10.0, 20.0, 40.0, 120.0)


def main() -> None:
    scenarios = [sc for sc in (load_scenario(p) for p in sorted(SCENARIO_DIR.glob("*.yaml")))
                 if sc.plant == "jsbsim" and getattr(sc.controller, "mode", None) == "practical"]
    rates = " / ".join(f"{hz:g}" for hz in RATES_HZ)
    lines = [f"| scenario | cross-track RMS (m) at {rates} Hz | cross-track max (m) | airspeed RMS (m/s) | faults |",
             "|---|---|---|---|---|"]
    rms: dict[tuple[str, float], float] = {}
    for sc in scenarios:
        metrics = [run(load_scenario(SCENARIO_DIR / f"{sc.name}.yaml", [f"controller.guidance_rate_hz={hz:g}"])).metrics
                   for hz in RATES_HZ]
        for hz, m in zip(RATES_HZ, metrics, strict=True):
            rms[sc.name, hz] = m["cross_track_rms_m"]

        def cells(key: str, m=metrics) -> str:
            return " / ".join(f"{x[key]:.3g}" for x in m)

        faults = ", ".join(sorted({x["fault"] for x in metrics if x["fault"]})) or "none"
        lines.append(f"| {sc.name} | {cells('cross_track_rms_m')} | {cells('cross_track_max_m')} | "
                     f"{cells('airspeed_rms_mps')} | {faults} |")
    lines.append("")
    for hz in RATES_HZ[:-1]:
        change = max(abs(rms[sc.name, hz] / rms[sc.name, RATES_HZ[-1]] - 1.0) for sc in scenarios)
        lines.append(f"largest change of cross-track RMS, {hz:g} Hz against {RATES_HZ[-1]:g} Hz guidance: "
                     f"{100 * change:.1f} %")
    print("\n".join(lines))
    if "--readme" in sys.argv:
        from fwjsb.outputs.markdown import replace_block

        replace_block(Path(__file__).resolve().parents[1] / "README.md", "guidance-rate", "\n".join(lines))


if __name__ == "__main__":
    main()
