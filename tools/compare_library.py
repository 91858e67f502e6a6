"""The README's "paper's law against the autopilots" table: the whole 6-DOF scenario library flown by every law.

    python -m tools.compare_library           # fly it (~40 s) and print the tables
    python -m tools.compare_library --write   # and rewrite README.md's and docs/laws.md's blocks

Each row's verdict is written from the numbers by `verdict` below: the best law by the common cross-track RMS
(from the path's geometry, the same for every law), what separates the others, and a structural reason only
where one is known for that kind of path (named in REASONS). The paper's law flies each file's own controller
block (its practical mode, or the paper mode for the literal files); the autopilots fly their retuned gains.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

from fwjsb.core.resources import scenario_files
from fwjsb.outputs.markdown import replace_block
from fwjsb.scenario.loader import load_scenario
from fwjsb.studies.compare import TABLE, fly_all, table
from fwjsb.studies.compare import fault_name as _fault

ROOT = Path(__file__).resolve().parents[1]
LAWS = ["flores", "l1_tecs", "npfg_tecs"]
TIE = 0.15  # within 15 % of the best RMS counts as as good
NO_HEADWAY_MPS = 1.0  # a law whose closest point moves slower than this along the path is not getting round it
# a bank weave this large is named in the verdict: above every flight's broadband motion in the library's turbulence
# (2.4-4 deg) and its response to the fillets' curvature steps (5-9 deg); docs/laws.md, "A weave is a result"
WEAVE_NAMED_DEG = 10.0
PUBLISHED_SCENARIOS = ("circle-r40-calm", "line-offset-30m", "circle-r40-wind-3mps")

# Structural reasons, attached only when the numbers agree: to the best law when it wins alone, to the worst when it
# trails alone. (path type or "paper" for a file that flies the printed law, law) -> why.
BEST_REASONS = {
    ("circle", "flores"): "the practical mode's cross-track integral trims out the steady offset that NPFG (no "
                          "integrator on a curve) and L1's loiter keep",
}
WORST_REASONS = {
    ("figure_eight", "l1_tecs"): "ArduPlane flies a curve as a waypoint mission (legs of at most 1.5 L1, "
                                 "mission_waypoints): L1 flies each leg, a chord of the curve, with no curvature "
                                 "feed-forward, and turns at each switch (PX4's mission, npfg_tecs, flies the same "
                                 "kind of chords with NPFG)",
    ("waypoints", "l1_tecs"): "ArduPlane flies the fillets as mission legs of at most 1.5 L1, chords of each arc, "
                              "with no curvature feed-forward",
    ("line", "flores"): "its cross-track integral (there for the circles' steady offset) rings after the approach; "
                        "without it the paper's law flies the line at the autopilots' level "
                        "(docs/practical-changes.md, the ablation table)",
    ("paper", "flores"): "this file flies the law as printed (paper mode), which loses the airspeed and the path "
                         "(docs/practical-changes.md); the autopilots fly the same start",
}


def _fmt(x: float) -> str:
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.3g}"


def ranking(rows) -> tuple[list[str], list[str], list[str]]:
    """(the laws that fly, best first; the best with those that tie it; those that make no headway) from a
    scenario's rows (law -> metrics dict). A law that does not get round the path ranks behind every one that does,
    whatever its cross-track error."""
    flying = {law: m for law, m in rows.items() if _fault(m["fault"]) is None}
    stuck = [law for law in flying if flying[law]["path_speed_mps"] < NO_HEADWAY_MPS]
    # a law with no tracking figure (its flight ended before the settling window) ranks last, never best
    unknown = [law for law in flying if not math.isfinite(flying[law]["cross_track_rms_m"])]
    ranked = sorted(flying, key=lambda law: (law in unknown, law in stuck,
                                             flying[law]["cross_track_rms_m"] if law not in unknown else 0.0))
    if ranked and ranked[0] in unknown:
        return ranked, [], stuck
    if not ranked:
        return [], [], stuck
    b = flying[ranked[0]]["cross_track_rms_m"]
    ties = [law for law in ranked[1:] if law not in stuck and law not in unknown
            and flying[law]["cross_track_rms_m"] <= b * (1 + TIE) + 0.005]
    return ranked, [ranked[0], *ties], stuck


def verdict(rows, path_type: str, paper_mode: bool) -> str:
    """One line from a scenario's rows (law -> metrics dict)."""
    faulted = {law: _fault(m["fault"]) for law, m in rows.items() if _fault(m["fault"]) is not None}
    flying = {law: m for law, m in rows.items() if law not in faulted}
    if not flying:
        return "every law faults: " + ", ".join(f"{law} {f}" for law, f in faulted.items())
    ranked, winners, stuck = ranking(rows)
    if not winners:
        return "no law has a tracking figure (every flight ended before expect.after_s)"
    best, ties = winners[0], winners[1:]
    b = flying[best]["cross_track_rms_m"]
    others = ", ".join(f"{law} {_fmt(flying[law]['cross_track_rms_m'])}" for law in ranked[1:])
    text = (f"{' and '.join([best, *ties])} {'tie' if ties else 'best'} ({_fmt(b)} m RMS"
            + (f"; {others}" if others else "") + ")")
    if faulted:
        text += "; " + ", ".join(f"{law} faults ({f})" for law, f in faulted.items())
    if stuck:
        text += "; " + ", ".join(f"{law} {_fmt(flying[law]['path_speed_mps'])}" for law in stuck)
        text += " m/s along the path: no headway"
        if all(flying[law]["wind_speed_mps"] > flying[law]["airspeed_ref_mps"] for law in stuck):
            text += (" (they hold the reference airspeed, below the wind; NPFG raises its airspeed to keep "
                     "FW_GND_SPD_MIN over the ground)" if "npfg_tecs" in flying and "npfg_tecs" not in stuck else
                     " (the wind exceeds the reference airspeed)")
    worst = ranked[-1] if not faulted else next(iter(faulted))
    lagging = worst != best and worst not in ties
    if not ties and (path_type, best) in BEST_REASONS:
        text += f": {BEST_REASONS[(path_type, best)]}"
    elif lagging and ((("paper" if paper_mode else path_type), worst) in WORST_REASONS):
        text += f": {WORST_REASONS[(('paper' if paper_mode else path_type), worst)]}"
    weaving = [law for law in ranked if flying[law].get("bank_weave_deg", 0.0) >= WEAVE_NAMED_DEG]
    if weaving:
        text += "; " + ", ".join(f"{law} weaves ({_fmt(flying[law]['bank_weave_deg'])} deg of bank, "
                                 f"{_fmt(flying[law]['cross_track_weave_m'])} m across the track, faster than 4 s)"
                                 for law in weaving)
    if "flores" in flying and best != "flores" and "flores" not in ties and not paper_mode:
        mine, theirs = flying["flores"]["altitude_rms_m"], flying[best]["altitude_rms_m"]
        if mine > 2.0 * theirs and mine > 0.5:  # a visible part of the difference: the height loop
            text += (f"; the paper's law holds the height less tightly ({_fmt(mine)} m RMS against {_fmt(theirs)}: "
                     "its gamma_d comes from the height error through a fixed gain, TECS trades energy)")
    return text


def library_files() -> list:
    """The paper's law's 6-DOF files (the others are their twins with a baseline's controller block)."""
    return [p for p in scenario_files()
            if load_scenario(p).plant == "jsbsim" and load_scenario(p).controller.law == "flores"]


def library():
    files = library_files()
    return files, fly_all(files, LAWS, [])


def library_table(files, flights) -> str:
    df = table(flights)
    shown = ("cross_track_rms_m", "cross_track_max_m", "settling_time_s", "airspeed_rms_mps", "altitude_rms_m",
             "bank_saturation_fraction", "throttle_variation_per_s", "aileron_variation_per_s", "bank_weave_deg",
             "energy_wh", "path_speed_mps")
    heads = [h for k, h, _ in TABLE if k in shown]
    keys = [k for k, _, _ in TABLE if k in shown]
    lines = ["| scenario | law | " + " | ".join(heads) + " | fault |", "|---|---|" + "---:|" * len(heads) + "---|"]
    verdicts, groups = [], {}
    for p in files:
        sc = load_scenario(p)
        here = df[df.scenario == sc.name]
        for row in here.itertuples(index=False):
            cells = " | ".join(_fmt(getattr(row, k)) for k in keys)
            lines.append(f"| {row.scenario} | {row.label} | {cells} | {_fault(row.fault) or 'none'} |")
        rows = {r.law: r._asdict() for r in here.itertuples(index=False)}
        paper_mode = getattr(sc.controller, "mode", None) == "paper"
        # the structural reasons were shown on the truth; on measured states no reason is claimed
        kind = sc.path.type if sc.sensors.preset == "none" else "sensed"
        verdicts.append(f"- **{sc.name}**: {verdict(rows, kind, paper_mode)}.")
        groups.setdefault(group(sc), []).append(ranking(rows)[1])
    loops = " and ".join(f"the {loop} roll loop" for loop in sorted(set(df.roll_loop)))
    return ("\n".join(lines) + "\n\nVerdicts, from the numbers above (`tools.compare_library.verdict`), every "
            f"flight on {loops} and each law in the mode its label names "
            "(the roll-loop study in docs/laws.md flies the same library on the autopilots' own attitude "
            "controllers):\n\n" + "\n".join(verdicts) + "\n\n" + summary(groups))


GROUPS = ("calm circles", "circles in wind, gusts or turbulence", "the figure-eight", "the filleted waypoints",
          "the line", "on measured states (sensors)", "the printed law (paper mode)")


def group(sc) -> str:
    """The kind of flight a library file is, for the summary."""
    if getattr(sc.controller, "mode", None) == "paper":
        return GROUPS[6]
    if sc.sensors.preset != "none":
        return GROUPS[5]
    if sc.path.type == "circle":
        env = sc.environment
        calm = not any(env.wind_vector_ned_mps) and env.turbulence == "none" and env.gust is None
        return GROUPS[0] if calm else GROUPS[1]
    return GROUPS[{"figure_eight": 2, "waypoints": 3, "line": 4}[sc.path.type]]


def summary(groups: dict[str, list[list[str]]]) -> str:
    """In short: per kind of flight, how often each law is best or tied for best (counted from the verdicts)."""
    parts = []
    for name in (g for g in GROUPS if g in groups):
        winners = groups[name]
        counts = {law: sum(law in w for w in winners) for law in LAWS}
        ranked = sorted((law for law in LAWS if counts[law]), key=lambda law: -counts[law])
        parts.append(f"{name} ({len(winners)}): " + ", ".join(f"{law} {counts[law]}" for law in ranked))
    return ("In short, the laws best or tied for best (within 15 %) on each kind of flight, of the files of that kind: "
            + "; ".join(parts) + ".")


def published_table() -> str:
    from fwjsb.core.resources import SCENARIO_DIR
    from fwjsb.flight.loop import run

    lines = ["| scenario | law | tuning | cross-track RMS (m) | max (m) | settling (s) | bank limit | fault |",
             "|---|---|---|---:|---:|---:|---:|---|"]
    for name in PUBLISHED_SCENARIOS:
        for law in LAWS[1:]:
            for tuning in ("published", "retuned"):
                m = run(load_scenario(SCENARIO_DIR / f"{name}.yaml",
                                      [f"controller={{law: {law}, tuning: {tuning}}}"])).metrics
                lines.append(f"| {name} | {law} | {tuning} | {_fmt(m['cross_track_rms_m'])} | "
                             f"{_fmt(m['cross_track_max_m'])} | {_fmt(m['settling_time_s'])} | "
                             f"{_fmt(m['bank_saturation_fraction'])} | {m['fault'] or 'none'} |")
    return "\n".join(lines)


def main(argv: list[str]) -> None:
    files, flights = library()
    text = library_table(files, flights)
    published = published_table()
    print(text)
    print()
    print(published)
    if "--write" in argv:
        for doc, name, body in ((ROOT / "README.md", "laws", text),
                                (ROOT / "docs" / "laws.md", "published", published)):
            print(("updated " if replace_block(doc, name, body) else "unchanged ") + str(doc))


if __name__ == "__main__":
    main(sys.argv[1:])
