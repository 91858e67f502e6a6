"""Regenerate the results tables of README.md and docs/practical-changes.md from real flights.

    python -m tools.results            # fly everything (~1 min) and rewrite the tables
    python -m tools.results --print    # print them only

Tables: every shipped scenario against its expect block; the paper's circle flown four ways (paper vs
practical mode, point-mass vs JSBSim); and each practical change switched off on its own.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

from fwjsb.core.resources import SCENARIO_DIR, scenario_files
from fwjsb.evaluation.metrics import check_expectations
from fwjsb.flight.loop import run
from fwjsb.outputs.markdown import replace_block
from fwjsb.scenario.loader import load_scenario

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
CHANGES_DOC = ROOT / "docs" / "practical-changes.md"


def _f(x, digits=3) -> str:
    if x is None:
        return "-"
    if isinstance(x, float):
        return "-" if math.isnan(x) else f"{x:.{digits}g}"
    return str(x)


def _fault(m) -> str:
    return m["fault"] or "none"


def scenario_table() -> str:
    rows = ["| scenario | plant | law | cross-track RMS (m) | cross-track max (m) | particle e_s RMS (m) | "
            "airspeed RMS (m/s) | "
            "settling (s) | time in 2 m band | bank limit hit | energy (Wh) | peak load factor | fault | expect |",
            "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---|"]
    for path, sets in _with_paper_inertia_twins(scenario_files()):
        sc = load_scenario(path, sets)
        m = run(sc).metrics
        checks = check_expectations(m, m["fault"], sc.expect)
        missed = [c[0] for c in checks if not c[3]]
        verdict = "met" if not missed else "MISSED: " + ", ".join(missed)
        label = sc.name + (" (paper I_y)" if sets else "")
        rows.append(f"| {label} | {sc.plant} | {sc.controller.label} | {_f(m['cross_track_rms_m'])} | "
                    f"{_f(m['cross_track_max_m'])} | {_f(m.get('along_track_rms_m'))} | {_f(m['airspeed_rms_mps'])} | "
                    f"{_f(m['settling_time_s'])} | {_f(m['time_in_band_fraction'], 3)} | "
                    f"{_f(m['bank_saturation_fraction'], 2)} | {_f(m['energy_wh'], 3)} | "
                    f"{_f(m['load_factor_max'], 3)} | "
                    f"{_fault(m)} | {verdict} |")
    return "\n".join(rows) + ("\n\nRows marked (paper I_y) fly the same scenario with "
                              "`aircraft_variant: paper_inertia` "
                              "(I_y = 1 kg m^2, the paper's; checked against the same expect block). "
                              "Errors count after each scenario's `expect.after_s` (30 s for the JSBSim circles). "
                              "Cross-track: the distance to the path's closest point (the paper's own e_d, at its "
                              "virtual particle, is in metrics.json as particle_cross_track_*). "
                              "Settling: the time after which \\|cross-track\\| stays within 2 m "
                              "(`expect.settle_band_m`) to "
                              "the end; energy: electrical, from the motor model (JSBSim only); load factor: lift over "
                              "weight.")


def _with_paper_inertia_twins(files):
    """Each shipped scenario, and each JSBSim one on the realistic airframe again with the paper's inertia."""
    files = list(files)
    shipped = {p.stem for p in files}
    for path in files:
        yield path, []
        sc = load_scenario(path)
        has_own_twin = f"{path.stem}-paper-inertia" in shipped  # with its own expect block
        if sc.plant == "jsbsim" and sc.aircraft_variant is None and not has_own_twin:
            yield path, ["aircraft_variant=paper_inertia"]


FOUR_WAYS = [
    ("point-mass", "paper", "paper-sec4-reduced.yaml", []),
    ("point-mass", "practical", "paper-sec4-reduced.yaml", ["controller.mode=practical"]),
    ("JSBSim 6-DOF", "paper", "paper-circle-literal.yaml", []),
    ("JSBSim 6-DOF", "practical", "paper-circle.yaml", []),
    ("JSBSim 6-DOF, paper I_y", "paper", "paper-circle-literal.yaml", ["aircraft_variant=paper_inertia"]),
    ("JSBSim 6-DOF, paper I_y", "practical", "paper-circle.yaml", ["aircraft_variant=paper_inertia"]),
]


def four_ways_table() -> str:
    rows = ["| plant | mode | cross-track RMS after 30 s (m) | cross-track max (m) | particle e_d RMS (m) | "
            "airspeed RMS (m/s) | max thrust (N) | max \\|omega\\| (rad/s) | omega sign switches /s | fault |",
            "|---|---|---:|---:|---:|---:|---:|---:|---:|---|"]
    for plant, mode, file, sets in FOUR_WAYS:
        sc = load_scenario(SCENARIO_DIR / file, sets + ["expect.after_s=30"])
        flight = run(sc)
        m = flight.metrics
        thrust = float(flight.frame.thrust_cmd_n.max())
        rows.append(f"| {plant} | {mode} | {_f(m['cross_track_rms_m'])} | {_f(m['cross_track_max_m'])} | "
                    f"{_f(m['particle_cross_track_rms_m'])} | {_f(m['airspeed_rms_mps'])} | {_f(thrust)} | "
                    f"{_f(m['omega_max_rad_s'])} | "
                    f"{_f(m['omega_sign_switches_per_s'])} | {_fault(m)} |")
    return ("The paper's circle (R = 20 m, gamma_d = 1 deg, the paper's start x0 = 10, y0 = -5, psi0 = 0) flown four "
            "ways. Point-mass: V0 = 1 m/s and 1 kHz as in Sec. IV (the paper's I_y = 1); JSBSim: trimmed at 13 m/s, "
            "120 Hz, on the realistic airframe (I_y = 0.22 kg m^2) and with the paper's I_y.\n\n"
            + "\n".join(rows))


ABLATIONS = [
    ("practical mode, all changes", []),
    ("signed_thrust off (T = \\|u\\|, eq. T_control)", ["controller.changes.signed_thrust=false"]),
    ("alpha_from_lift_slope off (alpha_d = asin(u2/T), eq. alpha_comand)",
     ["controller.changes.alpha_from_lift_slope=false"]),
    ("turn_compensation off (planar longitudinal law)", ["controller.changes.turn_compensation=false"]),
    ("cross_term_weight 1 (the printed cross term)", ["controller.changes.cross_term_weight=1.0"]),
    ("heading_gain 0 (k_omega sign(psi~ - delta), boundary layer 0.05)", ["controller.changes.heading_gain=0"]),
    ("course_and_ground_speed off (heading and airspeed)", ["controller.changes.course_and_ground_speed=false"]),
    ("cross_track_integral 0", ["controller.changes.cross_track_integral=0"]),
    ("k_v = 50 (the paper's)", ["controller.gains.k_v=50"]),
    ("k_delta = 0.5 /m (paper mode's default)", ["controller.gains.k_delta_per_m=0.5"]),
]
ABLATION_SCENARIOS = ["paper-circle.yaml", "circle-r40-wind-3mps.yaml", "line-offset-30m.yaml"]


def ablation_table() -> str:
    head = ("| change | " + " | ".join(f"{s[:-5]}: cross-track RMS / max (m), gamma RMS (deg)"
                                       for s in ABLATION_SCENARIOS) + " |")
    rows = [head, "|---|" + "---:|" * len(ABLATION_SCENARIOS)]
    for label, sets in ABLATIONS:
        cells = []
        for file in ABLATION_SCENARIOS:
            m = run(load_scenario(SCENARIO_DIR / file, sets)).metrics
            cell = (f"{_f(m['cross_track_rms_m'])} / {_f(m['cross_track_max_m'])}, "
                    f"{_f(math.degrees(m['gamma_rms_rad']), 2)}")
            if m["fault"]:
                cell += f" ({m['fault']} at {m['fault_t_s']:.1f} s)"
            cells.append(cell)
        rows.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(rows)


def main() -> None:
    tables = {"scenario-results": scenario_table(), "four-ways": four_ways_table()}
    ablation = ablation_table()
    if "--print" in sys.argv:
        for name, body in (*tables.items(), ("ablation", ablation)):
            print(f"## {name}\n{body}\n")
        return
    for name, body in tables.items():
        replace_block(README, name, body)
    replace_block(CHANGES_DOC, "ablation", ablation)
    print(f"updated {README} and {CHANGES_DOC}")


if __name__ == "__main__":
    main()
